"""Sections meshed by `beam1d.section.mesher` against exact and thin-walled closed forms.

References
----------
L. Chen, W. Yu, R. Capellaro, "A critical assessment of computer tools for calculating composite wind
turbine blade properties", Wind Energy 13 (2010) 497-516: the aluminium tube (E = 73 GPa, nu = 0.33,
rho = 2800 kg/m^3, outer radius 0.3 m, wall 0.2 m) with VABS K22 = 4.682e9 N; the exact Saint-Venant
values EA = E pi (R^4 - r^4)..., GJ = G pi (R^4 - r^4) / 2 are used for EA, EI and GJ.
S. P. Timoshenko, J. N. Goodier, *Theory of Elasticity*, 2nd ed., 1951, §109: torsion constant of a
rectangle, J = a b^3 / 3 [1 - 192 b / (pi^5 a) sum_{n odd} tanh(n pi a / 2b) / n^5].
Thin circular tube (mean radius r, wall t): EA = 2 pi r t E, EI = pi r^3 t E, GJ = 2 pi r^3 t G (Bredt),
shear stiffness G A / 2 from the thin-wall shear flow q = V sin(theta) / (pi r).
Thin-walled single cell (`beam1d.section.thin_walled`; Berdichevsky, Armanios & Badir 1992): a box with
the same contour-convention ply angle on every wall (CUS), EA, GJ and extension-twist K14.

Round-off: quantities that vanish by the symmetry of the mesh (centers, couplings) or that the element
integrates exactly (EA of a rectangle) are checked to `round_off.warping_solve_tolerance`, 100 times
the condition of the section's warping system times eps (1e-9 for the solid sections, 1e-4 for the
thin walls, whose aspect ratios make the system ill-conditioned; measured 1e-16 to 3e-13); the mass
and area are sums over the n elements, exact to n eps.
"""

from __future__ import annotations

import numpy as np
import pytest

from beam1d.section import (
    Section,
    analyze_mesh,
    circle_contour,
    mesh_section,
    rectangle_contour,
    solid_section,
    thin_walled_stiffness,
    uniform_skin,
)
from beam1d.section.thin_walled import CLASSICAL_INDICES
from beam1d.settings import SectionMeshSettings
from hydrofoil import AngleReference, Laminate, OrthotropicMaterial, Ply, isotropic_material
from round_off import EPS, warping_solve_tolerance

ALUMINIUM = isotropic_material("aluminium", 73.0e9, 0.33, 2800.0)
# AS4/3501-6 graphite/epoxy as used for the CUS/CAS box beams of Chandra, Stemple & Chopra (1990): an
# anisotropic ply for the box; the reference here is the closed form, not their measurements.
GRAPHITE = OrthotropicMaterial("AS4/3501-6", 141.9e9, 9.79e9, 9.79e9, 0.42, 0.42, 0.5, 6.13e9, 6.13e9, 4.8e9, 1600.0)


def _classical(properties) -> np.ndarray:
    """Shear-free 4x4 stiffness [gamma11, kappa1, kappa2, kappa3] about the origin (Schur complement)."""
    return np.linalg.inv(properties.compliance[np.ix_(CLASSICAL_INDICES, CLASSICAL_INDICES)])


def test_chen_2010_aluminium_tube_against_exact_ea_ei_gj() -> None:
    """EA, both EI and GJ within 0.5 % of the exact values; K22 and the mass against Chen et al.'s VABS.

    Mesh: 0.015 m along the 0.3 m radius circle (126 stations), 10 elements through the 0.2 m wall; the
    remaining error is the inscribed polygon (about 0.03 % of the area).
    """
    outer, inner = 0.3, 0.1
    section = Section(circle_contour(outer), uniform_skin(Laminate((Ply(ALUMINIUM, outer - inner, 0.0),), "wall")))
    mesh = mesh_section(section, SectionMeshSettings(skin_element_size=0.015, elements_per_ply=10))
    properties = analyze_mesh(mesh)
    stiffness = properties.stiffness
    shear_modulus = ALUMINIUM.e1 / (2 * (1 + ALUMINIUM.nu12))
    polar = np.pi / 2 * (outer**4 - inner**4)
    assert stiffness[0, 0] == pytest.approx(ALUMINIUM.e1 * np.pi * (outer**2 - inner**2), rel=5e-3)
    assert stiffness[4, 4] == pytest.approx(ALUMINIUM.e1 * polar / 2, rel=5e-3)
    assert stiffness[5, 5] == pytest.approx(ALUMINIUM.e1 * polar / 2, rel=5e-3)
    assert stiffness[3, 3] == pytest.approx(shear_modulus * polar, rel=5e-3)
    # Chen et al. (2010) VABS: K22 = K33 = 4.682e9 N, M11 = rho A = 703.7 kg/m
    assert stiffness[1, 1] == pytest.approx(4.682e9, rel=5e-3)
    assert stiffness[2, 2] == pytest.approx(4.682e9, rel=5e-3)
    assert properties.mass_per_length == pytest.approx(703.7, rel=5e-3)
    # zero by the symmetry of the mesh: round-off of the solve (centers) and of the sums (mass center)
    round_off = warping_solve_tolerance(mesh) * outer
    np.testing.assert_allclose(properties.shear_center, 0.0, atol=round_off)
    np.testing.assert_allclose(properties.tension_center, 0.0, atol=round_off)
    np.testing.assert_allclose(properties.mass_center, 0.0, atol=mesh.n_elements * EPS * outer)


@pytest.mark.parametrize(("quadrilaterals", "tolerance"), [(True, 2.5e-3), (False, 5e-3)])
def test_timoshenko_goodier_rectangle_torsion_constant(quadrilaterals: bool, tolerance: float) -> None:
    """Solid 0.1 x 0.05 rectangle: GJ within 0.25 % of the series with quadrilaterals (bilinear elements
    overestimate J by O(h^2): 0.35 % at h = b/10, 0.08 % at h = b/20, the mesh used) and 0.5 % with
    linear triangles (0.18 % measured); EA, EI exact; centers at the center."""
    a, b = 0.1, 0.05
    material = isotropic_material("steel-like", 2.0e11, 0.3, 7800.0)
    center = np.array([0.03, -0.01])
    mesh = mesh_section(
        solid_section(rectangle_contour(a, b, center), material),
        SectionMeshSettings(skin_element_size=b / 20, core_element_size=b / 20, core_quadrilaterals=quadrilaterals),
    )
    properties = analyze_mesh(mesh)
    round_off = warping_solve_tolerance(mesh)  # EA and the tension center: exact up to the solve
    sums = mesh.n_elements * EPS  # mass, mass center and mass moments: sums over the elements
    n = np.arange(1, 400, 2)
    torsion_constant = a * b**3 / 3 * (1 - 192 / np.pi**5 * (b / a) * np.sum(np.tanh(n * np.pi * a / (2 * b)) / n**5))
    stiffness = properties.stiffness_about(properties.shear_center)
    assert stiffness[3, 3] == pytest.approx(material.g12 * torsion_constant, rel=tolerance)
    assert stiffness[3, 3] > material.g12 * torsion_constant  # displacement FE is stiff
    assert stiffness[0, 0] == pytest.approx(material.e1 * a * b, rel=round_off)
    assert stiffness[4, 4] == pytest.approx(material.e1 * a * b**3 / 12, rel=1e-3)
    assert stiffness[5, 5] == pytest.approx(material.e1 * b * a**3 / 12, rel=1e-3)
    np.testing.assert_allclose(properties.shear_center, center, atol=2e-4 * a)  # unsymmetric core mesh
    np.testing.assert_allclose(properties.tension_center, center, rtol=0, atol=round_off * a)
    np.testing.assert_allclose(properties.mass_center, center, rtol=0, atol=sums * a)
    assert properties.mass_per_length == pytest.approx(7800.0 * a * b, rel=sums)
    # mass moments about the mass center: rho b a^3 / 12 about the vertical axis, rho a b^3 / 12 about x
    moments = [7800 * a * b**3 / 12, 7800 * b * a**3 / 12, 0.0]
    np.testing.assert_allclose(properties.mass_moments, moments, rtol=0, atol=sums * np.abs(moments).max())


def test_thin_circular_tube_closed_forms() -> None:
    """R = 0.1, t = 1 mm: EA, EI, GJ (Bredt) within 0.1 %, shear stiffness G A / 2 within 0.5 %."""
    radius, wall = 0.1, 1.0e-3
    material = isotropic_material("isotropic", 70.0e9, 0.3, 2700.0)
    section = Section(circle_contour(radius), uniform_skin(Laminate((Ply(material, wall, 0.0),), "wall")))
    mesh = mesh_section(section, SectionMeshSettings(skin_element_size=2.0e-3))
    properties = analyze_mesh(mesh)
    r = radius - wall / 2
    stiffness = properties.stiffness
    shear_modulus = material.g12
    assert stiffness[0, 0] == pytest.approx(2 * np.pi * r * wall * material.e1, rel=1e-3)
    assert stiffness[4, 4] == pytest.approx(np.pi * r**3 * wall * material.e1, rel=1e-3)
    assert stiffness[5, 5] == pytest.approx(np.pi * r**3 * wall * material.e1, rel=1e-3)
    assert stiffness[3, 3] == pytest.approx(2 * np.pi * r**3 * wall * shear_modulus, rel=1e-3)
    area = 2 * np.pi * r * wall
    assert stiffness[1, 1] == pytest.approx(shear_modulus * area / 2, rel=5e-3)
    assert stiffness[2, 2] == pytest.approx(shear_modulus * area / 2, rel=5e-3)
    np.testing.assert_allclose(properties.shear_center, 0.0, atol=warping_solve_tolerance(mesh) * radius)  # symmetry


@pytest.mark.parametrize("angle_deg", [15.0, 30.0])
def test_thin_walled_cus_box_contour_convention(angle_deg: float) -> None:
    """100 x 50 mm box, [angle]_8 AS4/3501-6 (1 mm wall), contour convention: EA, GJ, K14 within 2 %.

    Measured: EA and K14 within 0.02 %, GJ within 0.9 % (the closed form neglects the wall's own
    bending and the corner material; the gap grows with t/b, 2.2 % for t/b = 0.056). The same angle
    on every wall gives extension-twist and no bend-twist (CUS): those couplings vanish by symmetry, to
    the round-off of the solve (measured 3e-13 of the coupling scale).
    """
    laminate = Laminate(tuple(Ply(GRAPHITE, 0.125e-3, angle_deg) for _ in range(8)), f"[{angle_deg:g}]8")
    section = Section(rectangle_contour(0.1, 0.05), uniform_skin(laminate, AngleReference.CONTOUR))
    mesh = mesh_section(section, SectionMeshSettings(skin_element_size=2.5e-3))
    properties = analyze_mesh(mesh)
    fe = _classical(properties)
    closed = thin_walled_stiffness(section).stiffness
    assert fe[0, 0] == pytest.approx(closed[0, 0], rel=0.02)
    assert fe[1, 1] == pytest.approx(closed[1, 1], rel=0.02)
    assert fe[0, 1] == pytest.approx(closed[0, 1], rel=0.02)
    assert fe[0, 1] < 0  # B_hat = A16 > 0 for a positive angle, K14 = -2 A_e B_hat
    round_off = warping_solve_tolerance(mesh)
    assert abs(fe[1, 2]) < round_off * np.sqrt(fe[1, 1] * fe[2, 2])
    assert abs(fe[1, 3]) < round_off * np.sqrt(fe[1, 1] * fe[3, 3])
