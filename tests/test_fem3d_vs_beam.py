"""3D reference vs the 1D equivalent beam on the default case, same linear loads.

Reference: seed paper §4.3 (the Abaqus 3D and 1D models "give similar results"); the targets
are: station vertical displacement and twist within 6 % at the converged 3D level, bend-twist
ratio (twist over displacement) within 2 %. The beam has the case's restrained-warping clamp
(`beam1d.section.end_effects`, computed from the section, nothing taken from 3D); with it the models
agree within 2.5 % on every load and quantity (tolerance 3 %: the fine level's GCI is 1.2 %, and the
end compliance leaves out the root warping of a distributed load's shear gradient).

Level: ``fine``, the comparison level of ``benchmarks/fem3d.py`` (GCI of every station quantity below
2 %, 1.2 % at most); its build takes about 30 s, within the test budget. The beam is linear
(``[beam] nonlinear = false``), 40 elements, with the FE section analysis of the case.

Beam theory's clamp (free warping) leaves out the clamp's warping restraint, about 5 % of the
response here: the classical beam is then within 6 % only, and its tip-torque bend-twist ratio
differs by about 4 %. The last test checks that this is the clamp alone: the 3D model with beam
theory's clamp against the free-warping beam.
"""

from __future__ import annotations

import pytest

from beam1d import beam_from_case, named_loads, solve, station_motion
from beam1d.settings import BeamClamp, BeamSettings
from fem3d import build_foil_model
from fem3d.settings import MeshLevel, RootClamp
from hydrofoil import load_case, parse_load

# The fine 3D level's build (the module's fixture) is the heaviest single step of the suite: slow.
pytestmark = pytest.mark.slow

LOADS = ("reference", "tip-force:100@0.25", "tip-torque:5")


@pytest.fixture(scope="module")
def case():
    return load_case()


def _beam_stations(case, clamp: BeamClamp) -> dict:
    linear = BeamSettings(nonlinear=False, clamp=clamp)
    beam = beam_from_case(case, linear)
    out = {}
    for name in LOADS:
        solution = solve(beam, named_loads(beam, case, parse_load(name)), linear)
        station = station_motion(solution, case.station_y, case.foil.chord_midpoint(case.station_y))
        out[name] = (station.vertical_displacement, station.twist_deg)
    return out


@pytest.fixture(scope="module")
def beam_results(case):
    """The case's beam (restrained-warping clamp)."""
    return _beam_stations(case, BeamClamp.RESTRAINED_WARPING)


def _station(model, name):
    motion = model.station_motion(model.solve(model.load_vector(parse_load(name))))
    return motion.vertical_displacement, motion.twist_deg


@pytest.fixture(scope="module")
def fine_results(case):
    model = build_foil_model(case, level=MeshLevel.FINE)
    return {name: _station(model, name) for name in LOADS}


@pytest.mark.parametrize("load", LOADS)
def test_station_within_three_percent(fine_results, beam_results, load):
    w3, t3 = fine_results[load]
    w1, t1 = beam_results[load]
    print(f"{load}: 1D / 3D displacement {w1 / w3:.4f}, twist {t1 / t3:.4f}")
    assert w3 == pytest.approx(w1, rel=0.03)
    assert t3 == pytest.approx(t1, rel=0.03)


@pytest.mark.parametrize("load", LOADS)
def test_bend_twist_ratio_within_two_percent(fine_results, beam_results, load):
    w3, t3 = fine_results[load]
    w1, t1 = beam_results[load]
    assert t3 / w3 == pytest.approx(t1 / w1, rel=0.02)


def test_torque_with_beam_theory_clamp_in_both_models(case):
    """With beam theory's free-warping clamp in both models the tip torque agrees within 2 %: the
    clamp's restraint is the whole difference the restrained-warping end compliance represents."""
    model = build_foil_model(case, level=MeshLevel.MEDIUM, clamp=RootClamp.FREE_WARPING)
    w3, t3 = _station(model, "tip-torque:5")
    w1, t1 = _beam_stations(case, BeamClamp.FREE_WARPING)["tip-torque:5"]
    assert t3 / w3 == pytest.approx(t1 / w1, rel=0.02)
    assert w3 == pytest.approx(w1, rel=0.02) and t3 == pytest.approx(t1, rel=0.02)
