"""The comparison's post-processing (`foilfsi.studies.comparison`): exact on what has an exact answer.

- The rigid section fit (Kabsch 1976, orthogonal Procrustes) recovers any rigid motion exactly,
  finite rotations included, and reports the twist with the beam's definition (change of the chord
  line's angle in the x-z plane, nose-up positive).
- Applied to the 1D model's reconstructed surface (rigid sections, paper §3.4.2), it must reproduce
  the beam's own `station_response` to round-off: two implementations of one definition.
- The bend-twist ratio is the least-squares slope (deg/m) of the paper's Figure 16.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from beam1d.settings import BeamSettings
from foilfsi.setup import load_setup
from foilfsi.studies.comparison import (
    PAPER_BEND_TWIST_RATIOS,
    SurfaceState,
    bend_twist_ratio,
    relative_difference,
    rigid_section_fit,
    spanwise_response,
)
from hydrofoil import load_case
from round_off import EPS


def test_rigid_fit_recovers_a_finite_rigid_motion() -> None:
    """Translation + a 25 deg rotation about a skew axis: the tracked point's motion and the twist, exact
    up to the round-off of the least-squares fit (64 eps of the coordinates, and of a radian)."""
    case = load_case(None)
    y = 0.7
    section = case.foil.section_to_global(y, case.profile(y, 30).points)
    rotation = Rotation.from_rotvec(np.radians(25.0) * np.array([0.3, 0.9, -0.2]) / np.linalg.norm([0.3, 0.9, -0.2]))
    pivot = np.array([0.1, y, 0.0])
    translation = np.array([0.01, -0.02, 0.15])
    moved = pivot + translation + rotation.apply(section - pivot)
    tracked = np.array([0.125, y, 0.0])
    displacement, twist = rigid_section_fit(section, moved - section, tracked)
    expected = pivot + translation + rotation.apply(tracked - pivot) - tracked
    np.testing.assert_allclose(displacement, expected, rtol=0, atol=64 * EPS * np.abs(section).max())
    chord = rotation.apply([1.0, 0.0, 0.0])
    assert twist == pytest.approx(math.atan2(-chord[2], chord[0]), abs=64 * EPS)


def test_nose_up_rotation_is_positive_twist() -> None:
    """docs/conventions.md: nose-up is a positive rotation about +y (the leading edge, x < c/2, goes up)."""
    points = np.array([[0.0, 0.0, 0.0], [0.25, 0.0, 0.0], [0.1, 0.0, 0.02], [0.1, 0.0, -0.02]])
    angle = np.radians(2.0)
    rotation = Rotation.from_rotvec([0.0, angle, 0.0])
    centre = np.array([0.125, 0.0, 0.0])
    moved = centre + rotation.apply(points - centre)
    assert moved[0, 2] > 0.0  # the leading edge went up
    _, twist = rigid_section_fit(points, moved - points, centre)
    assert twist == pytest.approx(angle, abs=64 * EPS)  # the fit's round-off (radians)


def test_spanwise_fit_of_the_reconstructed_beam_surface_equals_the_beam_station_response() -> None:
    """Beam under tip-force:100@0.25 (nonlinear): the fit of the rigid reconstructed sections gives the
    beam's station displacement and twist to round-off, at every station: that of a least-squares fit
    of the section's points, 64 eps of the chord (and of a radian); measured 1e-3 of it."""
    from beam1d import beam_from_case, displaced_points, named_loads, solve, station_response
    from fem3d.settings import MeshLevel
    from foilfsi.studies.compare_models import mid_chord_points, spanwise_stations, surface_grid
    from hydrofoil import parse_load

    case = load_case(None)
    settings = BeamSettings(n_elements=12)
    model = beam_from_case(case, settings)
    solution = solve(model, named_loads(model, case, parse_load("tip-force:100@0.25")), settings)
    stations = spanwise_stations(load_setup(), MeshLevel.COARSE)
    grid = surface_grid(case, stations)
    flat = grid.reshape(-1, 3)
    surface = SurfaceState(flat, np.zeros((0, 3), dtype=np.int64), displaced_points(solution, flat) - flat)
    tracked = mid_chord_points(case, stations)
    fitted = spanwise_response(surface, stations, tracked, min_points=grid.shape[1])
    for k in (3, len(stations) // 2, len(stations) - 1):
        own = station_response(solution, float(stations[k]), tracked[k])
        assert fitted["vertical_displacement_m"][k] == pytest.approx(
            own.vertical_displacement, abs=64 * EPS * case.foil.chord
        )
        assert fitted["twist_deg"][k] == pytest.approx(own.twist_deg, abs=np.degrees(64 * EPS))
    assert fitted["twist_deg"][-1] > 0.0  # the default lay-up twists nose-up when bent up


def test_bend_twist_ratio_is_the_least_squares_slope() -> None:
    """Points on twist = 35.2 w + 0.3 give beta = 35.2 deg/m (the paper's Abaqus 1D value) exactly (a
    least-squares line through 9 points: 64 eps; measured 2 eps)."""
    w = np.linspace(-0.01, 0.04, 9)
    fit = bend_twist_ratio(w, PAPER_BEND_TWIST_RATIOS["abaqus_1d"] * w + 0.3)
    assert fit["beta_deg_per_m"] == pytest.approx(35.2, rel=64 * EPS)
    assert fit["intercept_deg"] == pytest.approx(0.3, rel=64 * EPS)
    assert fit["r_squared"] == pytest.approx(1.0, abs=64 * EPS)
    assert math.isnan(bend_twist_ratio([0.01], [0.3])["beta_deg_per_m"])


def test_relative_difference_takes_the_3d_model_as_reference() -> None:
    assert relative_difference(1.05, 1.0) == pytest.approx(0.05)
    assert relative_difference(-1.05, -1.0) == pytest.approx(-0.05)
    assert math.isnan(relative_difference(1.0, 0.0))
    assert math.isnan(relative_difference(None, 1.0))
