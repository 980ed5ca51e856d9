"""NACA geometry, foil placement and mass/buoyancy of the default case.

References
----------
Abbott & von Doenhoff, *Theory of Wing Sections*, Dover 1959, §6.4: NACA 4-digit thickness
y_t = 5 t (0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 - 0.1036 x^4) (closed trailing edge);
the integrals of y_t are elementary, which gives the exact area and centroid used below.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from foiltools.errors import InputError
from hydrofoil import FlowCondition, Foil, Profile, load_case, naca_profile, net_upward_force, section_summary
from round_off import EPS

COEFFICIENTS = (0.2969, -0.1260, -0.3516, 0.2843, -0.1036)
POWERS = (0.5, 1.0, 2.0, 3.0, 4.0)


def _exact_area_and_centroid(thickness: float, chord: float) -> tuple[float, float]:
    """A = 2 c^2 int_0^1 y_t dx and x_c = c int x y_t / int y_t, term by term."""
    integral = 5 * thickness * sum(a / (p + 1) for a, p in zip(COEFFICIENTS, POWERS, strict=True))
    moment = 5 * thickness * sum(a / (p + 2) for a, p in zip(COEFFICIENTS, POWERS, strict=True))
    return 2 * chord**2 * integral, chord * moment / integral


def test_naca0015_thickness_is_15_percent_near_30_percent_chord() -> None:
    """NACA 00xx sections have their maximum thickness t at x/c = 0.2998 (Abbott & von Doenhoff)."""
    profile = Profile.from_naca(naca_profile("0015"), 0.25, 400)
    t, x = profile.thickness()
    # the polygon's chords between cosine stations cut the curved surface: 400 panels -> < 1e-4 c
    assert abs(t - 0.15 * 0.25) < 1e-5 * 0.25 * 10
    assert abs(x / 0.25 - 0.30) < 0.005


def test_naca0015_closed_trailing_edge_and_orientation() -> None:
    """The contour closes at the TE (one vertex) and runs counter-clockwise with outward normals; the TE
    and LE vertices are the chord's ends to a few roundings (4 eps of the chord)."""
    profile = Profile.from_naca(naca_profile("0015"), 0.25, 100)
    te = profile.points[0]
    np.testing.assert_allclose(te, [0.25, 0.0], rtol=0, atol=4 * EPS * 0.25)
    assert len(profile.points) == 200  # 2 x 100 panels, TE and LE once each
    np.testing.assert_allclose(profile.points[profile.leading_edge_index], [0.0, 0.0], rtol=0, atol=4 * EPS * 0.25)
    normals = profile.outward_normals()
    mid = profile.segment_midpoints()
    centroid = profile.centroid
    # for this convex-ish section every normal points away from the area centroid
    assert np.all(np.sum(normals * (mid - centroid), axis=1) > 0)
    upper = mid[:, 1] > 0
    assert np.all(normals[upper & (mid[:, 0] > 0.05), 1] > 0)


@pytest.mark.parametrize("n_per_side", [200, 800])
def test_naca0015_area_and_centroid_against_exact_quadrature(n_per_side: int) -> None:
    """Polygon area and centroid converge to the exact integrals (O(1/n^2) with cosine spacing); the
    centroid lies on the chord by symmetry, to the round-off of a sum over the 2 n vertices (2 n eps of
    the chord; measured 0)."""
    chord = 0.25
    area, x_centroid = _exact_area_and_centroid(0.15, chord)
    profile = Profile.from_naca(naca_profile("0015"), chord, n_per_side)
    tolerance = 2.0 / n_per_side**2 * 10  # second-order chord error of the polygon, with margin
    assert abs(profile.area - area) / area < tolerance
    assert abs(profile.centroid[0] - x_centroid) / chord < tolerance
    assert abs(profile.centroid[1]) < 2 * n_per_side * EPS * chord


def test_cambered_profile_camber_line() -> None:
    """NACA 2412: max camber 2 % at 40 % chord; the mean of upper and lower surfaces follows it."""
    section = naca_profile("NACA 2412")
    assert (section.max_camber, section.camber_position, section.thickness) == (0.02, 0.4, 0.12)
    zc, _ = section.camber_line(np.array([0.4]))
    assert abs(zc[0] - 0.02) < 4 * EPS * 0.02  # the camber line's maximum: a few roundings
    profile = Profile.from_naca(section, 1.0, 300)
    assert profile.centroid[1] > 0  # camber lifts the centroid


@pytest.mark.parametrize("text", ["0A15", "001", "12345", "0415", "NACA"])
def test_bad_designations(text: str) -> None:
    with pytest.raises(InputError, match="profile"):
        naca_profile(text)


def test_taper_and_twist_place_sections_about_mid_chord() -> None:
    """A tapered, twisted foil keeps its mid-chord line straight at x = c_root / 2, z = 0 (a scaling, a
    rotation and an arctangent: 64 eps; the volume a sum over the 400 vertices, 400 eps)."""
    foil = Foil(naca_profile("0012"), chord=0.3, span=2.0, tip_chord_ratio=0.5, tip_twist_deg=4.0)
    tip = foil.profile_at(2.0, 50)
    np.testing.assert_allclose(tip.chord, 0.15, rtol=64 * EPS)
    placed = foil.section_to_global(2.0, tip.points)
    le, te = placed[tip.leading_edge_index], placed[0]
    np.testing.assert_allclose(0.5 * (le + te), [0.15, 2.0, 0.0], rtol=0, atol=64 * EPS * 2.0)
    twist = math.degrees(math.atan2(le[2] - te[2], te[0] - le[0]))
    np.testing.assert_allclose(twist, 4.0, rtol=64 * EPS)  # nose-up: the LE above the TE
    # exact volume of a linearly tapered prism: A1 L (1 + r + r^2) / 3
    area_root = Profile.from_naca(naca_profile("0012"), 0.3, 200).area
    np.testing.assert_allclose(foil.volume(), area_root * 2.0 * (1 + 0.5 + 0.25) / 3, rtol=400 * EPS)


def test_flow_frame_places_the_mid_chord_axis_at_depth() -> None:
    """alpha nose-up about the mid-chord axis; the axis goes to z = -h; the maps invert each other (a
    rotation and a shift each way: 16 eps of the coordinates)."""
    condition = FlowCondition(speed=0.8, alpha_deg=4.0, depth=0.69)
    foil_points = np.array([[0.0, 0.3, 0.0], [0.125, 0.3, 0.0], [0.25, 1.0, 0.0]])
    flow_points = condition.to_flow_frame(foil_points, chord=0.25)
    np.testing.assert_allclose(flow_points[1], [0.125, 0.3, -0.69], rtol=0, atol=16 * EPS)
    assert flow_points[0, 2] > -0.69 > flow_points[2, 2]  # LE up, TE down: nose-up
    np.testing.assert_allclose(condition.to_foil_frame(flow_points, chord=0.25), foil_points, rtol=0, atol=16 * EPS)
    np.testing.assert_allclose(condition.froude_chord(0.25), 0.8 / math.sqrt(9.81 * 0.25), rtol=4 * EPS)


def test_default_case_mass_and_buoyancy_hand_calculation() -> None:
    """Mass and buoyancy per metre of the paper's foil, by hand.

    Section: exact NACA0015 area A = 2 c^2 * 5 t * (0.2969*2/3 - 0.1260/2 - 0.3516/3 + 0.2843/4 - 0.1036/5)
    = 6.3832e-3 m^2 for c = 0.25 m. Perimeter P = 0.51425 m (arc length of the exact contour).
    Skin: t = 0.0945 + 0.327 = 0.4215 mm at 1625 kg/m^3 -> 0.68494 kg/m^2; area P t = 2.1676e-4 m^2.
    Foam: 60 kg/m^3 on A - P t. Water 1000 kg/m^3, g = 9.81 m/s^2.
    """
    case = load_case()
    summary = section_summary(case)
    area, _ = _exact_area_and_centroid(0.15, 0.25)
    perimeter = 0.51425
    skin_thickness = 0.0945e-3 + 0.327e-3
    mass = 1625.0 * skin_thickness * perimeter + 60.0 * (area - skin_thickness * perimeter)
    assert abs(summary.area - area) / area < 1e-4
    assert abs(summary.perimeter - perimeter) / perimeter < 1e-4
    assert abs(summary.mass_per_length - mass) / mass < 2e-4
    assert abs(summary.buoyancy_per_length - 1000.0 * 9.81 * area) / (1000.0 * 9.81 * area) < 1e-4
    # the foil is lighter than water: about 55.5 N/m net upward, 76 N over the 1.375 m span
    net = (1000.0 * area - mass) * 9.81
    assert abs(summary.net_upward_per_length - net) / net < 2e-4
    assert abs(net_upward_force(case) - net * 1.375) / (net * 1.375) < 2e-4
