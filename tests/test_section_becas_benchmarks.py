"""BECAS/VABS validation cases S1, S3 (0, 22.5, 90 deg) and C2 (half tube, shear and tension centers).

References
----------
J. P. Blasques, "User's manual for BECAS v2.0", Risø-R-1785(EN), DTU, 2012, validation cases S1 (isotropic
square), S3 (orthotropic square with the fibres rotated in the plane of the beam axis and the section's
X axis) and C2 (isotropic half tube); reference values computed with VABS (BECAS agrees to < 0.01 %), as
tabulated in the test suite of GXBeam.jl (byuflowlab, test/section.jl), which also fixes the meshes:
10 x 10 bilinear quadrilaterals on the 0.1 x 0.1 square and 3 x 59 quadrilaterals on the half tube
(R = 0.1, t = 0.01, theta from 90 to 270 deg). The references are mesh-specific (the S1 torsion
constant of this mesh is 0.86 % above the exact Saint-Venant value), so the tests use the same meshes.

Frames: the references are in the BECAS frame (section in X, Y; beam axis Z) and order
[F_X, F_Y, F_Z, M_X, M_Y, M_Z]. Our frame maps as X = our z, Y = our x, Z = our y (right-handed), so the
meshes are built in (X, Y) and handed to the solver as our (x, z) = (Y, X), and the stiffness is compared
after `becas_stiffness_order` (our index k is BECAS index [2, 1, 0, 5, 4, 3][k]). A BECAS shear center
(X, Y) is our (z, x).

Tolerance: 0.1 %; the references carry four significant digits (rounding <= 0.013 %). Terms and
centers that vanish by symmetry are round-off of the warping solve: `round_off.warping_solve_tolerance`,
100 cond eps of the section's warping system (4e-11 for the square, 3e-7 for the thin half tube;
measured at most 0.1 eps); the area is a sum over the n elements (n eps).
"""

from __future__ import annotations

import numpy as np
import pytest

from beam1d.section import ElementGroup, ElementKind, SectionMesh, analyze_mesh, becas_stiffness_order, global_stiffness
from hydrofoil import OrthotropicMaterial
from round_off import EPS, warping_solve_tolerance

ISOTROPIC = OrthotropicMaterial("S1 isotropic", 100.0, 100.0, 100.0, 0.2, 0.2, 0.2, 41.667, 41.667, 41.667, 1.0)
ORTHOTROPIC = OrthotropicMaterial("S3 orthotropic", 480.0, 120.0, 120.0, 0.19, 0.26, 0.19, 60.0, 50.0, 60.0, 1.0)

# BECAS frame axes in our global components: X = our z, Y = our x, Z = our y
AXIS_X = np.array([0.0, 0.0, 1.0])
AXIS_Y = np.array([1.0, 0.0, 0.0])
AXIS_Z = np.array([0.0, 1.0, 0.0])


def _mesh_from_becas_grid(grid: np.ndarray, stiffness: np.ndarray) -> SectionMesh:
    """Quadrilaterals of a structured (ni, nj, 2) grid of BECAS (X, Y) points, counter-clockwise in ours."""
    ni, nj, _ = grid.shape
    index = np.arange(ni * nj).reshape(ni, nj)
    quads = np.column_stack(
        [index[:-1, :-1].ravel(), index[1:, :-1].ravel(), index[1:, 1:].ravel(), index[:-1, 1:].ravel()]
    )
    nodes = grid.reshape(-1, 2)[:, ::-1]  # our (x, z) = (Y, X)
    p = nodes[quads]
    area = np.sum(p[..., 0] * np.roll(p[..., 1], -1, axis=1) - np.roll(p[..., 0], -1, axis=1) * p[..., 1], axis=1)
    quads[area < 0] = quads[area < 0, ::-1]
    return SectionMesh(nodes, (ElementGroup(ElementKind.QUAD4, quads, stiffness, 1.0, 0),))


def _square_grid() -> np.ndarray:
    coordinates = np.linspace(-0.05, 0.05, 11)
    x, y = np.meshgrid(coordinates, coordinates, indexing="ij")
    return np.stack([x, y], axis=-1)


def _becas_stiffness(mesh: SectionMesh) -> tuple[np.ndarray, object]:
    properties = analyze_mesh(mesh)
    return becas_stiffness_order(properties.stiffness), properties


def _s3_stiffness(theta_deg: float) -> np.ndarray:
    """S3: fibre (material axis 1) rotated from the beam axis Z toward X by theta; axis 3 = Y."""
    theta = np.deg2rad(theta_deg)
    fibre = np.cos(theta) * AXIS_Z + np.sin(theta) * AXIS_X
    transverse = -np.sin(theta) * AXIS_Z + np.cos(theta) * AXIS_X
    return global_stiffness(ORTHOTROPIC, np.column_stack([fibre, transverse, AXIS_Y]))


def test_becas_s1_isotropic_square() -> None:
    """S1: K11 = K22 = 0.34899, K33 = 1.0, K44 = K55 = 8.3384e-4, K66 = 5.9084e-4; centers at 0."""
    mesh = _mesh_from_becas_grid(_square_grid(), global_stiffness(ISOTROPIC, np.eye(3)))
    stiffness, properties = _becas_stiffness(mesh)
    reference = [3.4899e-1, 3.4899e-1, 1.0, 8.3384e-4, 8.3384e-4, 5.9084e-4]
    np.testing.assert_allclose(np.diag(stiffness), reference, rtol=1e-3)
    round_off = warping_solve_tolerance(mesh)
    off_diagonal = stiffness - np.diag(np.diag(stiffness))
    assert np.abs(off_diagonal).max() < round_off * np.abs(stiffness).max()
    np.testing.assert_allclose(properties.shear_center, 0.0, atol=round_off * 0.1)  # 0.1 m: the side
    np.testing.assert_allclose(properties.tension_center, 0.0, atol=round_off * 0.1)
    assert properties.area == pytest.approx(0.01, rel=mesh.n_elements * EPS)


@pytest.mark.parametrize(
    ("theta_deg", "diagonal", "k13", "k46"),
    [
        (0.0, [5.039e-1, 4.201e-1, 4.800, 4.001e-3, 4.001e-3, 7.737e-4], 0.0, 0.0),
        (22.5, [7.598e-1, 4.129e-1, 3.435, 2.489e-3, 2.274e-3, 9.499e-4], 7.387e-1, -4.613e-4),
        (90.0, [5.0202e-1, 5.0406e-1, 1.2, 1.0004e-3, 1.0002e-3, 8.5081e-4], 0.0, 0.0),
    ],
)
def test_becas_s3_orthotropic_square(theta_deg: float, diagonal: list[float], k13: float, k46: float) -> None:
    """S3 at 0, 22.5 and 90 deg: diagonal, shear-extension K13 and bend-twist K46 (signs included)."""
    mesh = _mesh_from_becas_grid(_square_grid(), _s3_stiffness(theta_deg))
    stiffness, _ = _becas_stiffness(mesh)
    np.testing.assert_allclose(np.diag(stiffness), diagonal, rtol=1e-3)
    if k13:
        assert stiffness[0, 2] == pytest.approx(k13, rel=1e-3)
        assert stiffness[3, 5] == pytest.approx(k46, rel=1e-3)
    else:  # no coupling for fibres along or across the beam axis
        round_off = warping_solve_tolerance(mesh)
        assert abs(stiffness[0, 2]) < round_off * stiffness[0, 0]
        assert abs(stiffness[3, 5]) < round_off * stiffness[3, 3]


def test_becas_c2_half_tube_with_shear_and_tension_centers() -> None:
    """C2: diagonal, K35, K26 and the centers (sc X = -0.1206 vs thin-wall -4r/pi; tc X = -0.06051)."""
    radii, angles = np.linspace(0.09, 0.1, 4), np.linspace(np.pi / 2, 3 * np.pi / 2, 60)
    angle, r = np.meshgrid(angles, radii, indexing="ij")
    grid = np.stack([r * np.cos(angle), r * np.sin(angle)], axis=-1)
    mesh = _mesh_from_becas_grid(grid, global_stiffness(ISOTROPIC, np.eye(3)))
    stiffness, properties = _becas_stiffness(mesh)
    reference = [4.964e-2, 6.244e-2, 2.982e-1, 1.349e-3, 1.349e-3, 9.120e-4]
    np.testing.assert_allclose(np.diag(stiffness), reference, rtol=1e-3)
    assert stiffness[2, 4] == pytest.approx(1.805e-2, rel=1e-3)
    assert stiffness[1, 5] == pytest.approx(-7.529e-3, rel=1e-3)
    # BECAS (X, Y) = our (z, x)
    shear_x_becas, shear_y_becas = properties.shear_center[1], properties.shear_center[0]
    tension_x_becas, tension_y_becas = properties.tension_center[1], properties.tension_center[0]
    assert shear_x_becas == pytest.approx(-1.206e-1, rel=1e-3)
    assert tension_x_becas == pytest.approx(-6.051e-2, rel=1e-3)
    round_off = warping_solve_tolerance(mesh) * 0.1  # 0.1 m: the radius; zero by symmetry
    assert abs(shear_y_becas) < round_off and abs(tension_y_becas) < round_off


def test_shear_center_formulas_of_section_properties_match_a_direct_load_check() -> None:
    """The C2 shear center from `SectionProperties` is where a transverse force causes no twist.

    Independent of the formula in properties.py: apply a unit vertical force F3 at the computed shear
    center through the compliance about the origin (force plus the moment r x F) and read kappa1: zero to
    the round-off of the solve (measured 0).
    """
    radii, angles = np.linspace(0.09, 0.1, 4), np.linspace(np.pi / 2, 3 * np.pi / 2, 60)
    angle, r = np.meshgrid(angles, radii, indexing="ij")
    grid = np.stack([r * np.cos(angle), r * np.sin(angle)], axis=-1)
    mesh = _mesh_from_becas_grid(grid, global_stiffness(ISOTROPIC, np.eye(3)))
    properties = analyze_mesh(mesh)
    round_off = warping_solve_tolerance(mesh)
    x, z = properties.shear_center
    for force in (np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])):  # global Fx, Fz
        moment = np.cross([x, 0.0, z], force)
        resultants = np.array([force[1], force[0], force[2], moment[1], moment[0], moment[2]])  # [y, x, z] order
        strains = properties.compliance @ resultants
        assert abs(strains[3]) < round_off * np.abs(strains).max()
    # and an axial force at the tension center causes no bending curvature
    x, z = properties.tension_center
    moment = np.cross([x, 0.0, z], [0.0, 1.0, 0.0])
    strains = properties.compliance @ np.array([1.0, 0.0, 0.0, moment[1], moment[0], moment[2]])
    assert np.abs(strains[4:]).max() < round_off * np.abs(strains).max()
