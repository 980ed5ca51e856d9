"""The comparison's measures (`foilfsi.studies.compare.analysis`, `hydrofoil.bend_twist`): exact where
the answer is exact.

- The bend-twist ratio is the least-squares slope (deg/m) of the seed paper's Figure 16 (Faye et al.
  2024, §4.3, Table 4); undefined below two distinct responses.
- Relative differences take the 3D model as the reference.
- The station motion of both models is the same measure: the 3D model's rigid fit of a section's
  points (`fem3d.station.fit_section_motion`, the laser sheet of the paper's §2.2) applied to the
  beam's reconstructed rigid sections gives the beam's own `station_motion` (two implementations of
  one definition).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from beam1d.settings import BeamSettings
from fem3d.settings import MeshLevel
from fem3d.station import fit_section_motion
from foilfsi.setup import load_setup
from foilfsi.structural_models import mid_chord_points, spanwise_stations
from foilfsi.studies.compare.analysis import FsiRow, relative_difference, speedup, worst
from foilfsi.studies.compare.outcomes import PerModel
from foiltools.errors import InputError
from hydrofoil import fit_bend_twist, load_case
from hydrofoil.reference_data import PAPER_BEND_TWIST_RATIOS
from round_off import EPS


def test_bend_twist_ratio_is_the_least_squares_slope() -> None:
    """Points on twist = 35.2 w + 0.3 give beta = 35.2 deg/m (the paper's Abaqus 1D value) exactly (a
    least-squares line through 9 points: 64 eps; measured 2 eps); with noise, the slope numpy's
    independent fit gives and r^2 < 1."""
    w = np.linspace(-0.01, 0.04, 9)
    fit = fit_bend_twist(w, PAPER_BEND_TWIST_RATIOS["abaqus_1d"] * w + 0.3)
    assert fit.ratio_deg_per_m == pytest.approx(35.2, rel=64 * EPS)
    assert fit.intercept_deg == pytest.approx(0.3, rel=64 * EPS)
    assert fit.r_squared == pytest.approx(1.0, abs=64 * EPS) and fit.n_points == 9
    noisy = 24.7 * w + 0.1 * np.sin(40.0 * w)
    scattered = fit_bend_twist(w, noisy)
    design = np.column_stack([w, np.ones_like(w)])
    expected = np.linalg.lstsq(design, noisy, rcond=None)[0][0]
    assert scattered.ratio_deg_per_m == pytest.approx(expected, rel=1e3 * EPS)  # two solvers of one problem
    assert scattered.r_squared < 1.0


@pytest.mark.parametrize(
    ("w", "twist"), [([0.01], [0.3]), ([0.01, 0.01], [0.3, 0.4]), ([0.01, math.nan], [0.3, 0.4]), ([0.0, 1.0], [1.0])]
)
def test_bend_twist_ratio_needs_two_distinct_responses(w: list[float], twist: list[float]) -> None:
    with pytest.raises(InputError, match="bend-twist ratio"):
        fit_bend_twist(w, twist)


def test_relative_difference_takes_the_3d_model_as_reference() -> None:
    assert relative_difference(1.05, 1.0) == pytest.approx(0.05)
    assert relative_difference(-1.05, -1.0) == pytest.approx(-0.05)
    assert math.isnan(relative_difference(1.0, 0.0))
    assert math.isnan(relative_difference(math.nan, 1.0))
    assert speedup(10.0, 2.0) == 5.0 and math.isnan(speedup(1.0, 0.0))
    assert worst([-0.3, 0.1, math.nan]) == 0.3 and math.isnan(worst([math.nan]))


def test_fsi_differences_relative_to_the_largest_response() -> None:
    """Near the angle of zero response the plain relative difference divides by almost nothing; the
    difference over the sweep's largest 3D response does not."""
    row = FsiRow(
        alpha_deg=0.0,
        vertical_displacement=PerModel(0.0011, 0.0010),
        twist_deg=PerModel(0.012, 0.010),
        cl=PerModel(0.11, 0.10),
        iterations=PerModel(4, 5),
        time_s=PerModel(1.0, 3.0),
        structure_time_s=PerModel(0.1, 2.0),
        largest_response=(0.05, 1.2),
    )
    assert row.relative_differences["twist"] == pytest.approx(0.2)
    assert row.differences_over_largest_response["twist"] == pytest.approx(0.002 / 1.2)
    assert row.differences_over_largest_response["vertical_displacement"] == pytest.approx(0.0001 / 0.05)
    assert row.speedup == pytest.approx(3.0)
    assert row.as_record()["iterations"] == {"1d": 4, "3d": 5}


def test_nose_up_rotation_is_positive_twist() -> None:
    """docs/conventions.md: nose-up is a positive rotation about +y (the leading edge, x < c/2, goes up).
    The section fit of a rigid rotation by theta returns sin(theta) exactly (its small-rotation
    least-squares solution; 64 eps of a radian)."""
    points = np.array([[0.0, 0.0, 0.0], [0.25, 0.0, 0.0], [0.1, 0.0, 0.02], [0.1, 0.0, -0.02]])
    angle = np.radians(2.0)
    center = np.array([0.125, 0.0, 0.0])
    moved = center + Rotation.from_rotvec([0.0, angle, 0.0]).apply(points - center)
    assert moved[0, 2] > 0.0  # the leading edge went up
    motion = fit_section_motion(points, moved - points, center, weights=np.ones(4))
    assert motion.twist == pytest.approx(math.sin(angle), abs=64 * EPS)


def test_section_fit_of_the_reconstructed_beam_equals_the_beam_station_response() -> None:
    """Linear beam under tip-force:100@0.25: the 3D model's section fit, applied to the beam's
    reconstructed rigid sections at the 3D mesh's layers, gives the beam's station displacement and
    twist (a linear rigid motion, which the fit recovers exactly: 64 eps of the chord and of a radian)."""
    from beam1d import beam_from_case, displaced_points, named_loads, solve, station_motion
    from hydrofoil import parse_load

    case = load_case(None)
    settings = BeamSettings(n_elements=12, nonlinear=False)
    model = beam_from_case(case, settings)
    solution = solve(model, named_loads(model, case, parse_load("tip-force:100@0.25")), settings)
    stations = spanwise_stations(load_setup(), MeshLevel.COARSE)
    tracked = mid_chord_points(case, stations)
    for k in (3, len(stations) // 2, len(stations) - 1):
        y = float(stations[k])
        section = case.foil.section_to_global(y, case.profile(y, 40).points)
        fitted = fit_section_motion(section, displaced_points(solution, section) - section, tracked[k])
        own = station_motion(solution, y, tracked[k])
        assert fitted.vertical_displacement == pytest.approx(own.vertical_displacement, abs=64 * EPS * case.foil.chord)
        assert fitted.twist == pytest.approx(own.twist, abs=64 * EPS)
    assert own.twist > 0.0  # the default lay-up twists nose-up when bent up
