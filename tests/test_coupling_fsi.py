"""Coupled BEM + structure runs of the seed paper's foil: convergence, 1D vs 3D, the paper's findings.

References and tolerances
-------------------------
* Seed paper §3.4: the loop stops when eps_s and eps_f are both below 0.5 %; "a typical number of
  iterations to reach convergence ... is about 5". This test allows at most 10 at alpha = 4 deg,
  h/c = 2.76, U = 0.8 m/s, for both models, on the default meshes (the case's BEM panels with the
  Neumann-Kelvin free surface; the 3D model on its coarse level, see below).
* 1D vs 3D (paper §4.3, Figure 15: "the two numerical models give similar results"): relative station
  displacement and twist within 7 % (the structural models alone differ by up to 6 %), C_L
  within 2 % (the same BEM on shapes a few per cent apart).
* Transfers on the default meshes (the case's BEM panels and the 3D skin): RBF rigid motion to 1e-10
  (exact with the linear polynomial, round-off only); IDW of a smooth pressure field conserves the force
  within 1 % and the moment within 2 % (the IDW smoothing error).
* The paper's findings (§4.1, §4.3): at alpha = 0 the relative displacement and twist are not zero (the
  buoyancy-bent foil is twisted nose-up by the bend-twist coupling, so it lifts); the zero-lift angle is
  negative; C_L(4 deg) / C_L(3 deg) at 1.2 m/s exceeds the rigid foil's 4/3 (about 1.52 measured); the
  bend-twist ratio is printed beside Table 4 (31.6 deg/m Abaqus 3D, 35.2 deg/m Abaqus 1D, 24.7 deg/m
  measured), with and without the K45 x 0.74 correction. These are bend-twist effects, so to keep this
  file within its time budget they run on a coarser BEM (60 x 16 panels) in infinite fluid: at
  h/c = 2.76 the free surface changes C_L by about 4 % (measured on the default mesh), and the signs
  and ratios tested do not depend on it. `python -m benchmarks.fsi` gives the bend-twist ratios on
  the default meshes. The command-line runs (exit 0 and 3) are in test_coupling_cli.py, on a coarse BEM.

The 3D model runs on the coarse level (17 nodes per chord side, 16 span layers): under the same BEM
loads its station response is within 1 % (displacement) and 2.2 % (twist) of the fine level's.

Measured 1D/3D ratios of the station response (displacement / twist) at alpha = 4 deg on the coarse
level: with beam theory's free-warping clamp in the beam (before 2026-12-14) 1.064 / 1.070 under
identical BEM loads and 1.082 / 1.090 coupled, outside the 7 %; with the case's restrained-warping
clamp (`beam1d.section.end_effects`, the clamp's warping restraint computed from the section) 1.013 /
1.033 under identical loads and 1.004 / 1.026 coupled. The coupling multiplies a structural ratio s
by (1 - lambda_3) / (1 - lambda_1) (lambda ~ 0.17 here); the test after the 7 % one checks that the
coupling adds nothing beyond this amplification.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bem.settings import FreeSurfaceModel
from coupling.fsi import loads_at_rest
from coupling.interfaces import StructuralModelKind
from coupling.transfer.idw import pressure_conservation
from fem3d.settings import MeshLevel
from foil_meshes import smooth_pressure
from foilfsi.runs import prepared_fluid, prepared_structure, run_fsi
from foilfsi.setup import load_setup
from hydrofoil import fit_bend_twist
from hydrofoil.reference_data import PAPER_BEND_TWIST_CORRECTION

# Every test here runs on the default BEM meshes (module fixtures of about 100 s together): slow.
pytestmark = pytest.mark.slow

LEVEL_3D = MeshLevel.COARSE
BEAM, FOIL3D = StructuralModelKind.BEAM, StructuralModelKind.FOIL3D


@pytest.fixture(scope="module")
def setup():
    return load_setup("ifremer-naca0015")


def _condition(setup, alpha: float, speed: float = 0.8, depth_ratio: float = 2.76):
    case = setup.case
    return case.conditions.condition(case.foil.chord, speed, alpha, depth_ratio)


# --- the validation case on the default meshes ------------------------------------------------------


@pytest.fixture(scope="module")
def validation_fluid(setup):
    return prepared_fluid(setup, _condition(setup, 4.0))


@pytest.fixture(scope="module")
def structures(setup, validation_fluid):
    return {
        BEAM: prepared_structure(setup, BEAM, validation_fluid),
        FOIL3D: prepared_structure(setup, FOIL3D, validation_fluid, level=LEVEL_3D),
    }


@pytest.fixture(scope="module")
def validation_runs(setup, structures, validation_fluid):
    return {
        kind: run_fsi(
            setup, kind, _condition(setup, 4.0), structure=structures[kind], fluid=validation_fluid, archimede=False
        )
        for kind in (BEAM, FOIL3D)
    }


@pytest.mark.parametrize("kind", [BEAM, FOIL3D])
def test_loop_converges_within_ten_iterations(validation_runs, kind) -> None:
    result = validation_runs[kind]
    eps = ", ".join(f"{record['eps_s']:.2e}" for record in result.history)
    print(f"{kind.value}: {result.iterations} iterations, eps_s {eps}")
    assert result.iterations <= 10
    assert result.history[-1]["eps_s"] < 0.005 and result.history[-1]["eps_f"] < 0.005
    assert result.dominant_eigenvalue is not None and result.dominant_eigenvalue < 1.0
    # The tank ran this foil at 1.2 m/s: the linearised divergence speed must lie above that.
    print(f"{kind.value}: linearised divergence speed {result.divergence_speed_estimate:.3f} m/s")
    assert result.divergence_speed_estimate > 1.2


def test_1d_and_3d_lift_agree(validation_runs) -> None:
    one, three = validation_runs[BEAM], validation_runs[FOIL3D]
    print(f"C_L: 1D {one.cl:.4f}, 3D {three.cl:.4f}")
    assert one.cl == pytest.approx(three.cl, rel=0.02)


def test_1d_and_3d_station_response_agree(validation_runs) -> None:
    one, three = validation_runs[BEAM], validation_runs[FOIL3D]
    w1, w3 = one.relative.vertical_displacement, three.relative.vertical_displacement
    t1, t3 = one.relative.twist_deg, three.relative.twist_deg
    print(f"station w: 1D {w1 * 1e3:.3f} mm, 3D {w3 * 1e3:.3f} mm; twist: 1D {t1:.4f}, 3D {t3:.4f} deg")
    assert w1 == pytest.approx(w3, rel=0.07)
    assert t1 == pytest.approx(t3, rel=0.07)


def test_1d_3d_difference_is_the_structural_difference_amplified_by_the_coupling(
    setup, structures, validation_fluid, validation_runs
) -> None:
    """The coupling adds nothing of its own to the 1D/3D difference.

    Linearised, the coupled response is (I - J)^-1 u_0 with J = S A: a structure more flexible by a
    factor s under the same loads gives s (1 - lambda_3) / (1 - lambda_1) times the coupled response.
    The structural ratio s is measured here under the 3D run's converged BEM loads; the prediction
    matches the coupled ratio to 2 % (the rest is the nonlinearity of the BEM and beam).
    """
    condition = _condition(setup, 4.0)
    three_adapter = structures[FOIL3D].with_weight_and_buoyancy(condition, setup.case.water)
    one_adapter = structures[BEAM].with_weight_and_buoyancy(condition, setup.case.water)
    loads = validation_runs[FOIL3D].loads
    rest = loads_at_rest(validation_fluid)

    def relative(adapter):
        return adapter.station_motion(adapter.solve(loads), 1.19).relative_to(
            adapter.station_motion(adapter.solve(rest), 1.19)
        )

    one_static, three_static = relative(one_adapter), relative(three_adapter)
    one, three = validation_runs[BEAM], validation_runs[FOIL3D]
    amplification = (1.0 - three.dominant_eigenvalue) / (1.0 - one.dominant_eigenvalue)
    for name, static, coupled in (
        (
            "w",
            one_static.vertical_displacement / three_static.vertical_displacement,
            one.relative.vertical_displacement / three.relative.vertical_displacement,
        ),
        ("twist", one_static.twist_deg / three_static.twist_deg, one.relative.twist_deg / three.relative.twist_deg),
    ):
        print(
            f"{name}: 1D/3D under the same loads {static:.4f}, coupled {coupled:.4f}, predicted {static * amplification:.4f}"
        )
        assert coupled == pytest.approx(static * amplification, rel=0.02)


def test_transfers_on_the_default_meshes(setup, validation_fluid, structures) -> None:
    adapter = structures[FOIL3D]
    skin = adapter.wetted_points()
    vertices = validation_fluid.reference_vertices
    rotation = Rotation.from_rotvec([0.02, 0.1, -0.03]).as_matrix()
    motion = skin @ rotation.T + [0.001, 0.002, 0.05] - skin
    exact = vertices @ rotation.T + [0.001, 0.002, 0.05] - vertices
    mapped = adapter.displacement_transfer.apply(motion)
    assert np.abs(mapped - exact).max() <= 1e-10 * np.abs(exact).max()

    centers, areas = validation_fluid.reference_centers, validation_fluid.reference_area_vectors
    pressure = smooth_pressure(centers, setup.case.foil.span, setup.case.foil.chord)
    errors = pressure_conservation(
        centers,
        areas,
        pressure,
        adapter.skin_centers,
        adapter.skin_area_vectors,
        adapter.pressure_transfer.apply(pressure),
        adapter.moment_point,
    )
    print(f"IDW on the default meshes: {errors}")
    assert errors.force < 0.01
    assert errors.moment < 0.02


def test_conservation_errors_are_recorded_every_iteration(validation_runs) -> None:
    three = validation_runs[FOIL3D].history
    assert all(record["idw_force_error"] < 0.01 and record["idw_moment_error"] < 0.02 for record in three)
    one = validation_runs[BEAM].history
    # Eq. 7-11 conserve the force exactly: round-off of sums over the 5600 sub-faces, which stays far
    # below 1e-12 (measured 6e-15 with a smooth pressure field, tests/test_coupling_beam.py)
    assert all(record["projection_force_error"] < 1e-12 for record in one)


# --- the paper's findings (coarser BEM in infinite fluid, see the module docstring) -------------------


@pytest.fixture(scope="module")
def findings_setup(setup):
    settings = dataclasses.replace(
        setup.bem, free_surface=FreeSurfaceModel.NONE, chordwise_panels=60, spanwise_panels=16
    )
    return setup.replaced(bem=settings)


@pytest.fixture(scope="module")
def findings(findings_setup, structures):
    """(model label, speed, alpha) -> FsiResult."""
    setup = findings_setup
    foil_model = structures[FOIL3D].model
    beam_model = structures[BEAM].model  # uncorrected; the corrected beam is built anew
    fluids = {}
    prepared = {}
    results = {}
    plan = [
        ("1d", BEAM, None, 0.8, 0.0),
        ("1d", BEAM, None, 0.8, 4.0),
        ("3d", FOIL3D, None, 0.8, 0.0),
        ("3d", FOIL3D, None, 0.8, 4.0),
        ("1d K45x0.74", BEAM, PAPER_BEND_TWIST_CORRECTION, 0.8, 0.0),
        ("1d K45x0.74", BEAM, PAPER_BEND_TWIST_CORRECTION, 0.8, 4.0),
        ("1d", BEAM, None, 1.2, 3.0),
        ("1d", BEAM, None, 1.2, 4.0),
    ]
    for label, kind, scale, speed, alpha in plan:
        condition = _condition(setup, alpha, speed)
        key = (speed, alpha)
        if key not in fluids:
            fluids[key] = prepared_fluid(setup, condition)
        if label not in prepared:
            prepared[label] = prepared_structure(
                setup,
                kind,
                fluids[key],
                k45_scale=scale,
                built=foil_model if kind is FOIL3D else (beam_model if scale is None else None),
            )
        results[(label, speed, alpha)] = run_fsi(
            setup, kind, condition, structure=prepared[label], fluid=fluids[key], archimede=True
        )
    return results


def test_alpha_zero_bends_and_twists_because_of_buoyancy(findings) -> None:
    """Paper §4.1, Figure 11: displacement and twist at alpha = 0 are not null."""
    for label in ("1d", "3d"):
        result = findings[(label, 0.8, 0.0)]
        relative = result.relative
        print(
            f"{label} at alpha = 0: relative w {relative.vertical_displacement * 1e3:.3f} mm, twist "
            f"{relative.twist_deg:.4f} deg, C_L {result.cl:.4f} (Archimede shaped {result.archimede_cl:.4f}); "
            f"no-flow state: w {result.reference_station.vertical_displacement * 1e3:.3f} mm, twist "
            f"{result.reference_station.twist_deg:.4f} deg"
        )
        assert result.reference_station.vertical_displacement > 0.0  # the foil is lighter than water ...
        assert result.reference_station.twist_deg > 0.0  # ... and wash-in twists it nose-up
        assert result.archimede_cl > 0.0 and result.cl > result.archimede_cl  # so it lifts, more when coupled
        assert relative.vertical_displacement > 0.0 and relative.twist_deg > 0.0


def test_zero_lift_angle_is_negative(findings) -> None:
    """Paper §4.1 and §4.3: 'the zero-lift angle of attack are always negative'."""
    for label in ("1d", "3d", "1d K45x0.74"):
        cl0, cl4 = findings[(label, 0.8, 0.0)].cl, findings[(label, 0.8, 4.0)].cl
        zero_lift = -4.0 * cl0 / (cl4 - cl0)
        print(f"{label}: zero-lift angle {zero_lift:.3f} deg")
        assert zero_lift < 0.0


def test_bend_twist_coupling_steepens_the_lift_curve_more_at_1_2_m_s(findings) -> None:
    """Paper §4.3 (Figure 18): "the slope of the C_l curve is higher in the FSI simulations than in the
    Archimede shaped computations"; §4.1: the effect is "less clearly visible for the velocity of 0.8 m/s"."""
    gains = {}
    for speed, (low, high) in ((0.8, (0.0, 4.0)), (1.2, (3.0, 4.0))):
        coupled = findings[("1d", speed, high)].cl - findings[("1d", speed, low)].cl
        rigid = findings[("1d", speed, high)].archimede_cl - findings[("1d", speed, low)].archimede_cl
        gains[speed] = coupled / rigid
        print(f"{speed} m/s: lift slope coupled / Archimede-shaped rigid = {gains[speed]:.4f}")
    assert gains[0.8] > 1.0
    assert gains[1.2] > gains[0.8]


@pytest.mark.xfail(
    strict=True,
    reason="with C_L linear in alpha, C_L(4)/C_L(3) > 4/3 holds exactly when the zero-lift angle is positive; "
    "the model (like the paper's) has a negative one, so the tank's 1.52 needs effects a linear model lacks",
)
def test_lift_ratio_at_1_2_m_s_exceeds_the_rigid_foil(findings) -> None:
    """Paper §4.1: C_L(4)/C_L(3) at 1.2 m/s is about 1.52 in the tank, above the rigid 4/3.

    For C_L = k (alpha - alpha_0), C_L(4)/C_L(3) = (4 - alpha_0)/(3 - alpha_0) > 4/3 if and only if
    alpha_0 > 0. The coupled model is nearly linear in alpha (linear potential flow, small rotations)
    and its zero-lift angle is negative (the other finding), so its ratio is below 4/3; this test
    records that and fails loudly (XPASS) if the model ever changes in that respect.
    """
    ratio = findings[("1d", 1.2, 4.0)].cl / findings[("1d", 1.2, 3.0)].cl
    rigid = findings[("1d", 1.2, 4.0)].archimede_cl / findings[("1d", 1.2, 3.0)].archimede_cl
    print(f"1D at 1.2 m/s: C_L(4)/C_L(3) = {ratio:.4f}, Archimede-shaped {rigid:.4f} (4/3 = 1.3333, tank 1.52)")
    assert ratio > 4.0 / 3.0


def test_bend_twist_ratio_beside_the_paper(findings) -> None:
    """Paper Table 4: 31.6 (Abaqus 3D), 35.2 (Abaqus 1D), 24.7 (measured) deg/m."""
    ratios = {}
    for label in ("3d", "1d", "1d K45x0.74"):
        runs = [findings[(label, 0.8, alpha)] for alpha in (0.0, 4.0)]
        ratios[label] = fit_bend_twist(
            [r.relative.vertical_displacement for r in runs], [r.relative.twist_deg for r in runs]
        ).ratio_deg_per_m
    print(
        "bend-twist ratio at 1.19 m (deg/m): "
        + ", ".join(f"{name} {value:.2f}" for name, value in ratios.items())
        + "; paper Table 4: Abaqus 3D 31.6, Abaqus 1D 35.2, measured 24.7"
    )
    assert all(value > 0.0 for value in ratios.values())  # upward bending twists nose-up
    assert ratios["1d K45x0.74"] < ratios["1d"]
