"""The beam of the default case (the seed paper's foil): reference load, bend-twist ratio, CLI record."""

from __future__ import annotations

import json

import numpy as np
import pytest

from beam1d import (
    beam_from_case,
    bend_twist_ratio,
    linear_stiffness,
    named_loads,
    solve,
    solve_linear,
    station_motion,
)
from beam1d.section import analyze, bend_twist_corrected, section_from_case
from beam1d.settings import BeamClamp, BeamSettings, SectionMeshSettings
from beam_reference import closed_form_cantilever
from hydrofoil import load_case, net_upward_force, parse_load
from round_off import EPS, solve_tolerance


@pytest.fixture(scope="module")
def case():
    return load_case("ifremer-naca0015")


@pytest.fixture(scope="module")
def section(case):
    """The section analysis of the default case at its own mesh settings (done once per module)."""
    return analyze(section_from_case(case, y=0.0), SectionMeshSettings())


@pytest.fixture(scope="module")
def end_compliance(case):
    """The root clamp's end compliance (a prism solve of a few seconds), computed once per module."""
    from beam1d.section import case_end_compliance

    return case_end_compliance(case)


def test_reference_load_bends_the_foil_up_and_twists_it_nose_up(case, section, end_compliance) -> None:
    """`reference` (weight + buoyancy): the foil is lighter than the water it displaces, so it bends
    up; its -30 deg lay-up (S45 > 0, docs/conventions.md) twists it nose-up although buoyancy, acting
    behind the shear center, alone would twist it nose-down: with K45 = 0 the twist is smaller.
    The lumped net force equals the case's thin-wall bookkeeping (hydrofoil.net_upward_force) to 1 %
    (the thin-wall skin area errs by about t/R; the section mesh gives the FE mass).
    """
    model = beam_from_case(case, sections=section, end_compliance=end_compliance)
    loads = named_loads(model, case, parse_load("reference"))
    assert loads.resultant(model)[2] == pytest.approx(net_upward_force(case), rel=0.01)
    point = case.foil.chord_midpoint(case.station_y)
    coupled = station_motion(solve(model, loads, BeamSettings()), case.station_y, point)
    assert coupled.vertical_displacement > 0.0
    assert coupled.twist > 0.0
    uncoupled_model = beam_from_case(case, sections=section, k45_scale=0.0, end_compliance=end_compliance)
    uncoupled = station_motion(solve(uncoupled_model, loads, BeamSettings()), case.station_y, point)
    assert uncoupled.twist < coupled.twist
    assert section.compliance_about(section.shear_center)[3, 4] > 0.0


def test_bend_twist_ratio_equals_the_coupled_closed_form(case, section) -> None:
    """The bend-twist ratio from tip forces (linear beam) equals the closed-form coupled cantilever
    (`closed_form_cantilever`, the section compliance about the shear center with the K45 correction),
    at the station's mid-chord point with rigid section motion.

    The element is exact at the nodes under end loads, and the station (1.19 m) lies inside an element
    where the beam interpolates linearly: against the closed form interpolated the same way between
    the element's nodes the tolerance is round-off, 100 cond(K) eps of the clamped stiffness (measured
    1.5e-14); against the exact closed form at the station it is the interpolation error, O(h^2) ~ 2e-4
    for 40 elements (tolerance 1e-3, measured 1.8e-4). The nonlinear solver's ratio differs by the
    geometric terms, of the order of the squared rotations at the 20 N tip force, (0.02 rad)^2 ~ 5e-4
    (measured 7.5e-4, deterministic: Newton converges to 1e-9; tolerance 1e-3). For information the
    seed paper's Abaqus 1D gave 35.2 deg/m. The closed form is beam theory's: the beam here has beam
    theory's free-warping clamp (the restrained one adds a rigid root motion,
    tests/test_section_end_effects.py).
    """
    linear = BeamSettings(nonlinear=False)
    model = beam_from_case(case, BeamSettings(clamp=BeamClamp.FREE_WARPING), sections=section)
    ratio = bend_twist_ratio(model, case, settings=linear)
    center = section.shear_center
    compliance = bend_twist_corrected(section, BeamSettings().k45_scale).compliance_about(center)
    span, chord, y = case.foil.span, case.foil.chord, case.station_y
    force = np.array([0.0, 0.0, 1.0])
    arm = np.array([0.25 * chord - center[0], 0.0, -center[1]])
    node_y = model.nodes[:, 1]
    element = int(np.searchsorted(node_y, y) - 1)
    xi = (y - node_y[element]) / (node_y[element + 1] - node_y[element])
    stations = np.array([node_y[element], node_y[element + 1], y])
    displacement, rotation = closed_form_cantilever(compliance, span, stations, force, np.cross(arm, force))
    offset = case.foil.chord_midpoint(y) - np.array([center[0], y, center[1]])

    def ratio_of(u, theta):
        return np.degrees(theta[1]) / (u[2] + np.cross(theta, offset)[2])

    interpolated = ratio_of(
        (1 - xi) * displacement[0] + xi * displacement[1], (1 - xi) * rotation[0] + xi * rotation[1]
    )
    tolerance = solve_tolerance(linear_stiffness(model, free_only=True))
    assert ratio.ratio_deg_per_m == pytest.approx(interpolated, rel=tolerance)
    assert ratio.ratio_deg_per_m == pytest.approx(ratio_of(displacement[2], rotation[2]), rel=1e-3)
    assert ratio.ratio_deg_per_m > 0.0
    nonlinear = bend_twist_ratio(model, case)  # the default (nonlinear) solver: small loads, same slope
    assert nonlinear.ratio_deg_per_m == pytest.approx(ratio.ratio_deg_per_m, rel=1e-3)


def test_cli_structure_1d_record(case, section, end_compliance, capsys, tmp_path, monkeypatch) -> None:
    """`foilfsi structure --model 1d --load ... --json` prints the keys of docs/cli.md, the extras
    (K45 factor, bend-twist ratio, section time apart) and writes the VTU; the text form prints the
    bend-twist ratio. The section analysis and the end compliance of the clamp are computed once (the
    fixtures) and reused by the command (monkeypatched), which keeps the test fast and the comparison deterministic:
    computed twice, the end compliance's multithreaded sparse solve (PARDISO) would differ by
    round-off that depends on the thread count (1e-11 measured under load). With the same inputs the
    record's numbers equal the direct API's (same code path, single-threaded beam solve, JSON floats
    round-trip exactly): 4 eps leaves room for a reordered sum only."""
    import foilfsi.structural_models
    from foilfsi.cli import main
    from foilfsi.commands.structure import _format

    def analysed(setup):  # the fixtures' section stage, timed 1.5 s
        count = setup.beam.n_elements
        return foilfsi.structural_models.SectionAnalysis((section,) * count, (0.0,), end_compliance, 1.5, 0.0)

    monkeypatch.setattr(foilfsi.structural_models, "analysed_sections", analysed)
    vtu = tmp_path / "beam.vtu"
    code = main(["structure", "--model", "1d", "--load", "tip-force:10@0.25", "--json", "--vtu", str(vtu)])
    assert code == 0
    record = json.loads(capsys.readouterr().out)
    assert {"model", "load", "station", "tip", "n_dofs", "time_s"} <= record.keys()
    assert {"y_m", "vertical_displacement_m", "twist_deg"} <= record["station"].keys()
    assert {"displacement_m", "twist_deg"} <= record["tip"].keys()
    assert {"mesh", "assemble", "solve", "total", "section"} <= record["time_s"].keys()
    assert record["model"] == "1d" and record["load"] == "tip-force:10@0.25" and record["time_s"]["section"] == 1.5
    assert record["station"]["y_m"] == pytest.approx(1.19)
    assert record["k45_scale"] == BeamSettings().k45_scale
    model = beam_from_case(case, sections=section, end_compliance=end_compliance)
    direct = station_motion(
        solve(model, named_loads(model, case, parse_load("tip-force:10@0.25")), BeamSettings()),
        case.station_y,
        case.foil.chord_midpoint(case.station_y),
    )
    assert record["station"]["vertical_displacement_m"] == pytest.approx(direct.vertical_displacement, rel=4 * EPS)
    assert record["station"]["twist_deg"] == pytest.approx(direct.twist_deg, rel=4 * EPS)
    assert record["bend_twist_ratio_deg_per_m"] > 0.0
    assert vtu.exists()
    assert "bend-twist ratio" in _format(record)
    linear = solve_linear(model, named_loads(model, case, parse_load("tip-force:10@0.25")))
    assert record["n_dofs"] == len(linear.dof_vector) - 6


def test_scaled_bend_twist_equals_building_with_the_factor(case, section, end_compliance) -> None:
    """Rescaling a built beam's K45 (`scaled_bend_twist`, relative factor) gives the beam built with the
    final factor: same stiffness to round-off (the stiffness is moved to the shear center and back, a few
    tens of products per entry: 64 eps of the largest term; measured 2.6 eps) and the cumulative factor
    in ``info``. The seed paper's correction 0.74 lowers the bend-twist ratio (K45 is the only change)."""
    from beam1d import scaled_bend_twist

    built = beam_from_case(case, sections=section, k45_scale=0.74, end_compliance=end_compliance)
    rescaled = scaled_bend_twist(
        beam_from_case(case, sections=section, k45_scale=0.5, end_compliance=end_compliance), 0.74 / 0.5
    )
    np.testing.assert_allclose(
        rescaled.stiffness, built.stiffness, rtol=0, atol=64 * EPS * np.abs(built.stiffness).max()
    )
    assert rescaled.k45_scale == pytest.approx(0.74)
    linear = BeamSettings(nonlinear=False)
    lower = bend_twist_ratio(built, case, settings=linear).ratio_deg_per_m
    full_model = beam_from_case(case, sections=section, end_compliance=end_compliance)
    full = bend_twist_ratio(full_model, case, settings=linear).ratio_deg_per_m
    assert 0.0 < lower < full
