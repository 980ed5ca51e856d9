"""Classical lamination theory against textbook laminates and closed forms.

References
----------
A. K. Kaw, *Mechanics of Composite Materials*, 2nd ed., CRC Press, 2006: Example 2.6 (Q of
graphite/epoxy), Example 2.7 (Q-bar at 60 deg) and the [0/30/-45] laminate example of chapter 4 (A, B, D
printed to four significant digits; values as quoted by the test suite of
madfam-org/hyperobjects-spec, tests/test_sheet_laminate.py).
S. P. C. Marques/P. T. R. Mendonça, *Materiais Compostos e Estruturas-sanduíche*, Manole, 2005, p. 201
([45/0/45] laminate; full-precision values as coded in rafaelpsilva07/composipy, tests/test_Laminate.py).
R. M. Jones, *Mechanics of Composite Materials*, 2nd ed., 1999, §2.6 (invariants U1-U5 of Q-bar).

Round-off: the identities checked against closed forms take a few tens of operations (rotations of a
3x3 or 6x6 matrix, sums over the plies), so they hold to 64 eps of the largest term (measured at most
1.5 eps); inverses of the 6x6 stiffness and compliance to 100 cond eps (`round_off.solve_tolerance`).
"""

from __future__ import annotations

import numpy as np
import pytest

from hydrofoil import (
    Laminate,
    Ply,
    bond_matrix,
    laminate_stiffness,
    load_case,
    local_ply_angles,
    planform_fibre_direction,
    rotated_stiffness,
    transformed_reduced_stiffness,
    transversely_isotropic_material,
)
from hydrofoil.materials import OrthotropicMaterial
from round_off import EPS, solve_tolerance

ROUND_OFF = 64 * EPS  # a few tens of operations (module doc)

# Kaw's graphite/epoxy (T300/5208): E1 = 181 GPa, E2 = 10.3 GPa, nu12 = 0.28, G12 = 7.17 GPa.
GRAPHITE_EPOXY = transversely_isotropic_material("graphite-epoxy", 181e9, 10.3e9, 0.28, 7.17e9, 0.3, 1600.0)

# Kaw prints four significant digits: a rounding error of up to half a unit in the fourth digit is
# 5e-4 relative on the smallest printed mantissa (1.000); 6e-4 leaves room for the rounding of Q.
KAW_TOLERANCE = 6e-4


def _rotation_about_z(angle_deg: float) -> np.ndarray:
    a = np.deg2rad(angle_deg)
    return np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])


def test_kaw_example_2_6_reduced_stiffness() -> None:
    """Q of graphite/epoxy: Q11 = 181.8, Q12 = 2.897, Q22 = 10.35, Q66 = 7.17 GPa (Kaw Ex. 2.6)."""
    q = GRAPHITE_EPOXY.reduced_stiffness() / 1e9
    published = np.array([[181.8, 2.897, 0.0], [2.897, 10.35, 0.0], [0.0, 0.0, 7.17]])
    np.testing.assert_allclose(q, published, rtol=KAW_TOLERANCE, atol=ROUND_OFF * 181.8)  # Q16 = Q26 = 0


def test_kaw_example_2_7_transformed_reduced_stiffness_60_degrees() -> None:
    """Q-bar at 60 deg (Kaw Ex. 2.7), GPa."""
    q_bar = transformed_reduced_stiffness(GRAPHITE_EPOXY.reduced_stiffness(), 60.0) / 1e9
    published = np.array([[23.65, 32.46, 20.05], [32.46, 109.4, 54.19], [20.05, 54.19, 36.74]])
    np.testing.assert_allclose(q_bar, published, rtol=KAW_TOLERANCE)


def test_kaw_unsymmetric_0_30_minus45_laminate_abd() -> None:
    """Kaw's [0/30/-45] laminate, 5 mm plies: A (Pa m), B (Pa m^2), D (Pa m^3) to the printed digits.

    Kaw's z axis points down with the 0 deg ply on top, i.e. the 0 deg ply spans z = -7.5 to -2.5 mm.
    In our convention (plies outermost first, z along the outward normal) the same geometry is the
    stack [-45, 30, 0] listed from the outer face inward.
    """
    laminate = Laminate(tuple(Ply(GRAPHITE_EPOXY, 5e-3, a) for a in (-45.0, 30.0, 0.0)))
    stiffness = laminate_stiffness(laminate)
    a_published = np.array([[1.739e9, 3.884e8, 5.663e7], [3.884e8, 4.533e8, -1.141e8], [5.663e7, -1.141e8, 4.525e8]])
    b_published = np.array([[-3.129e6, 9.855e5, -1.072e6], [9.855e5, 1.158e6, -1.072e6], [-1.072e6, -1.072e6, 9.855e5]])
    d_published = np.array([[3.343e4, 6.461e3, -5.240e3], [6.461e3, 9.320e3, -5.596e3], [-5.240e3, -5.596e3, 7.663e3]])
    np.testing.assert_allclose(stiffness.a, a_published, rtol=KAW_TOLERANCE)
    np.testing.assert_allclose(stiffness.b, b_published, rtol=KAW_TOLERANCE)
    np.testing.assert_allclose(stiffness.d, d_published, rtol=KAW_TOLERANCE)


def test_mendonca_symmetric_45_0_45_laminate_to_1e6() -> None:
    """Mendonça (2005) p. 201: [45/0/45], plies 3/6/3 mm, E1 = 54870, E2 = 18320, G12 = 8900 MPa, nu12 = 0.25.

    The reference values are full-precision (N/mm and N mm), so the comparison is to 1e-6.
    """
    glass = OrthotropicMaterial("glass", 54.87e9, 18.32e9, 18.32e9, 0.25, 0.25, 0.3, 8.9e9, 8.9e9, 7e9, 1800.0)
    laminate = Laminate((Ply(glass, 3e-3, 45.0), Ply(glass, 6e-3, 0.0), Ply(glass, 3e-3, 45.0)))
    stiffness = laminate_stiffness(laminate)
    a_published = np.array(
        [[515794.009, 100823.255, 55993.443], [100823.255, 291820.235, 55993.443], [55993.443, 55993.443, 151491.934]]
    )
    d_published = np.array(
        [
            [4779418.72, 1612106.46, 1175862.31],
            [1612106.46, 4107497.40, 1175862.31],
            [1175862.31, 1175862.31, 2220130.61],
        ]
    )
    np.testing.assert_allclose(stiffness.a / 1e3, a_published, rtol=1e-6)  # N/m -> N/mm
    np.testing.assert_allclose(stiffness.d * 1e3, d_published, rtol=1e-6)  # N m -> N mm
    np.testing.assert_allclose(stiffness.b, 0.0, atol=ROUND_OFF * np.abs(stiffness.a).max() * 12e-3)  # symmetric


def test_symmetric_cross_ply_closed_form() -> None:
    """[0/90]s of four equal plies: A11 = A22 = (Q11 + Q22) h / 2, D11 = h^3 (7 Q11 + Q22) / 96, B = 0.

    Also against Kaw's Table 4.7 (A/h of [0/90]s T300/5208: 96.08, 2.89, 7.17 GPa, printed to 3-4
    digits, hence the rounding tolerance 2.5e-3 on A12 = 2.89 vs 2.897).
    """
    h = 4e-3
    laminate = Laminate(tuple(Ply(GRAPHITE_EPOXY, h / 4, a) for a in (0.0, 90.0, 90.0, 0.0)))
    stiffness = laminate_stiffness(laminate)
    q = GRAPHITE_EPOXY.reduced_stiffness()
    np.testing.assert_allclose(stiffness.a[0, 0], (q[0, 0] + q[1, 1]) * h / 2, rtol=ROUND_OFF)
    np.testing.assert_allclose(stiffness.a[1, 1], (q[0, 0] + q[1, 1]) * h / 2, rtol=ROUND_OFF)
    # outer plies from h/4 to h/2: (h^3/8 - h^3/64)/3 = 7 h^3/192 each side; inner: h^3/192 each side
    np.testing.assert_allclose(stiffness.d[0, 0], h**3 * (7 * q[0, 0] + q[1, 1]) / 96, rtol=ROUND_OFF)
    np.testing.assert_allclose(stiffness.d[1, 1], h**3 * (7 * q[1, 1] + q[0, 0]) / 96, rtol=ROUND_OFF)
    assert laminate.is_symmetric()
    np.testing.assert_allclose(stiffness.b, 0.0, atol=ROUND_OFF * np.abs(stiffness.a).max() * h)
    a_over_h = stiffness.a / h / 1e9
    np.testing.assert_allclose([a_over_h[0, 0], a_over_h[0, 1], a_over_h[2, 2]], [96.08, 2.89, 7.17], rtol=2.5e-3)


@pytest.mark.parametrize("angle", [-75.0, -30.0, 0.0, 15.0, 45.0, 60.0, 90.0, 123.0])
def test_invariants_of_rotated_reduced_stiffness(angle: float) -> None:
    """Q-bar11 + Q-bar22 + 2 Q-bar12 and Q-bar66 - Q-bar12 do not depend on the angle (Jones §2.6), and
    Q-bar equals U1 + U2 cos 2a + U3 cos 4a etc."""
    q = GRAPHITE_EPOXY.reduced_stiffness()
    q_bar = transformed_reduced_stiffness(q, angle)
    scale = q[0, 0]  # the largest term
    np.testing.assert_allclose(
        q_bar[0, 0] + q_bar[1, 1] + 2 * q_bar[0, 1], q[0, 0] + q[1, 1] + 2 * q[0, 1], rtol=0, atol=ROUND_OFF * scale
    )
    np.testing.assert_allclose(q_bar[2, 2] - q_bar[0, 1], q[2, 2] - q[0, 1], rtol=0, atol=ROUND_OFF * scale)
    q11, q12, q22, q66 = q[0, 0], q[0, 1], q[1, 1], q[2, 2]
    u1 = (3 * q11 + 3 * q22 + 2 * q12 + 4 * q66) / 8
    u2 = (q11 - q22) / 2
    u3 = (q11 + q22 - 2 * q12 - 4 * q66) / 8
    a = np.deg2rad(angle)
    assert abs(q_bar[0, 0] - (u1 + u2 * np.cos(2 * a) + u3 * np.cos(4 * a))) < ROUND_OFF * scale
    assert abs(q_bar[0, 2] - (u2 * np.sin(2 * a) / 2 + u3 * np.sin(4 * a))) < ROUND_OFF * scale


def test_bond_rotation_agrees_with_plane_stress_transformation() -> None:
    """Rotating the 3D stiffness with the Bond matrix and condensing sigma33 = tau13 = tau23 = 0 gives Q-bar
    (two inverses: 100 cond eps of the Jacobi-scaled 6x6 stiffness, relative to the largest term)."""
    angle = 37.0
    c_rotated = rotated_stiffness(GRAPHITE_EPOXY.stiffness_matrix(), _rotation_about_z(angle))
    s_rotated = np.linalg.inv(c_rotated)
    in_plane = [0, 1, 5]  # Voigt 11, 22, 12
    q_from_3d = np.linalg.inv(s_rotated[np.ix_(in_plane, in_plane)])
    expected = transformed_reduced_stiffness(GRAPHITE_EPOXY.reduced_stiffness(), angle)
    inverses = solve_tolerance(c_rotated) * np.abs(expected).max()
    np.testing.assert_allclose(q_from_3d, expected, rtol=0, atol=inverses)
    # the inverse of a Bond matrix is the Bond matrix of the inverse rotation (an inverse of an
    # orthogonal-like 6x6: 100 cond eps, entries of order 1)
    rotation = _rotation_about_z(angle)
    m = bond_matrix(rotation)
    np.testing.assert_allclose(np.linalg.inv(m), bond_matrix(rotation.T), rtol=0, atol=100 * EPS * np.linalg.cond(m))


def test_default_skin_is_unsymmetric() -> None:
    """The paper's two-ply skin (taffeta 0 / UD -30) has B != 0; a mirrored stack has B = 0."""
    case = load_case()
    skin = case.laminates["skin"]
    stiffness = laminate_stiffness(skin)
    assert not skin.is_symmetric()
    assert np.abs(stiffness.b).max() > 1e-3 * np.abs(stiffness.a).max() * skin.thickness
    mirrored = Laminate(skin.plies + tuple(reversed(skin.plies)))
    assert mirrored.is_symmetric()
    np.testing.assert_allclose(
        laminate_stiffness(mirrored).b, 0.0, atol=ROUND_OFF * np.abs(stiffness.a).max() * mirrored.thickness
    )


def test_reference_offset_keeps_compliance_invariant() -> None:
    """Moving the reference surface changes A, B, D but not the laminate's physical response (to the
    round-off of the sums over the plies and of the transform, 64 eps of the largest term)."""
    skin = load_case().laminates["skin"]
    mid = laminate_stiffness(skin).abd()
    inner = laminate_stiffness(skin, reference_offset=-skin.thickness / 2).abd()
    # eps(z) = eps_mid + z kappa = eps_inner + (z - z0) kappa with z0 = -t/2, so
    # (eps_mid, kappa) = T (eps_inner, kappa) with T = [[I, (t/2) I], [0, I]] and K_inner = T^T K_mid T.
    t = np.eye(6)
    t[0:3, 3:6] = np.eye(3) * (skin.thickness / 2)
    np.testing.assert_allclose(inner, t.T @ mid @ t, rtol=0, atol=ROUND_OFF * np.abs(mid).max())


def test_planform_angles_mirror_on_the_lower_skin() -> None:
    """Planform rule: the same fibre on both skins gives local angles +a (upper, normal +z) and -a
    (lower, normal -z); -30 deg points from root to tip toward the trailing edge (+x)."""
    fibre = planform_fibre_direction(-30.0)
    assert fibre[0] > 0 and fibre[1] > 0
    axis = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    angles = local_ply_angles([0.0, -30.0], axis, normals)
    np.testing.assert_allclose(angles, [[0.0, -30.0], [0.0, 30.0]], rtol=0, atol=ROUND_OFF * 30.0)  # an arctangent


def test_batched_stiffness_equals_single_laminates() -> None:
    """laminate_stiffness over (m, n_plies) angle sets equals one call per set (the same operations
    batched: 64 eps of the largest term; measured 0)."""
    skin = load_case().laminates["skin"]
    rng = np.random.default_rng(3)
    sets = rng.uniform(-90, 90, size=(5, len(skin.plies)))
    batched = laminate_stiffness(skin, sets)
    for i, angles in enumerate(sets):
        single = laminate_stiffness(
            Laminate(tuple(Ply(p.material, p.thickness, a) for p, a in zip(skin.plies, angles, strict=False)))
        )
        np.testing.assert_allclose(batched.d[i], single.d, rtol=0, atol=ROUND_OFF * np.abs(single.d).max())
        np.testing.assert_allclose(batched.b[i], single.b, rtol=0, atol=ROUND_OFF * np.abs(single.b).max())
