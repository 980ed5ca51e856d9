"""Shell4: the 4-node laminated shell quadrilateral (Allman-type membrane with drilling + MITC4 bending).

Batched over cells; every function works in the cells' frames (x along e1, y along e2, nodes
counter-clockwise at natural coordinates (-1, -1), (1, -1), (1, 1), (-1, 1)).

- Membrane: bilinear displacements enriched by Allman-type edge bubbles driven by the drilling rotations
  (edge ij bulges by l_ij (theta_j - theta_i) / 8 along its outward normal), with the Hughes-Brezzi
  penalty gamma (theta_z - omega)^2 tying theta_z to the in-plane rotation omega = (v,x - u,y)/2
  (A. Ibrahimbegovic, R. L. Taylor, E. L. Wilson, IJNME 30 (1990) 445-457; T. J. R. Hughes, F. Brezzi,
  CMAME 72 (1989) 105-121). 2 x 2 Gauss points for both terms.
- Bending and transverse shear: MITC4 (E. N. Dvorkin, K.-J. Bathe, Eng. Comput. 1 (1984) 77-88) in its
  flat-plate form: bilinear w and rotations, covariant transverse shear strains tied at the edge
  mid-points, which removes shear locking. Uses the laminate's H (transverse shear, with the 5/6
  correction of `hydrofoil.laminates`).
- Laminate coupling: [N; M] = [[A, B], [B, D]] [eps0; kappa] at each Gauss point, so B != 0 couples the
  membrane and bending fields of the element.
- Warping: the element is built on the projection of its nodes onto the mean plane (normal along the
  diagonals' cross product) and linked rigidly to the real nodes, which lie at heights h_i above that
  plane: u_flat = u - h theta_y, v_flat = v + h theta_x (the rigid-link warping correction of R. L. Taylor,
  "Finite element analysis of linear shell problems", 1987, and MacNeal's QUAD4).

Sign conventions are those of `fem3d.shells.triangle`: beta_x = theta_y, beta_y = -theta_x,
kappa = [beta_x,x, beta_y,y, beta_x,y + beta_y,x], transverse shear gamma = [w,x + beta_x, w,y + beta_y].
"""

from __future__ import annotations

import numpy as np

from foiltools.arrays import FloatArray

__all__ = [
    "QUAD_GAUSS_POINTS",
    "QUAD_GAUSS_WEIGHTS",
    "apply_warping",
    "quad_geometry",
    "quad_shape_derivatives",
    "quad_shape_functions",
    "shell4_material",
    "shell4_strain_matrices",
]


_GAUSS = 1.0 / np.sqrt(3.0)
QUAD_GAUSS_POINTS = np.array([[-_GAUSS, -_GAUSS], [_GAUSS, -_GAUSS], [_GAUSS, _GAUSS], [-_GAUSS, _GAUSS]])
"""2 x 2 Gauss points in natural coordinates (xi, eta)."""
QUAD_GAUSS_WEIGHTS = np.ones(4)

_CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
_EDGES = ((0, 1), (1, 2), (2, 3), (3, 0))


def quad_shape_functions(points: FloatArray) -> FloatArray:
    """Bilinear shape functions (g, 4) at natural points (g, 2)."""
    points = np.asarray(points, dtype=float)
    return 0.25 * (1.0 + points[:, None, 0] * _CORNERS[None, :, 0]) * (1.0 + points[:, None, 1] * _CORNERS[None, :, 1])


def quad_shape_derivatives(points: FloatArray) -> FloatArray:
    """Derivatives dN/dxi, dN/deta (g, 4, 2) of the bilinear shape functions at natural points (g, 2)."""
    points = np.asarray(points, dtype=float)
    xi, eta = points[:, None, 0], points[:, None, 1]
    d_xi = 0.25 * _CORNERS[None, :, 0] * (1.0 + eta * _CORNERS[None, :, 1])
    d_eta = 0.25 * _CORNERS[None, :, 1] * (1.0 + xi * _CORNERS[None, :, 0])
    return np.stack([d_xi, d_eta], axis=2)


def _bubble_functions(points: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Edge bubbles (g, 4) (value 1 at their edge's mid-point) and their natural derivatives (g, 4, 2)."""
    xi, eta = points[:, 0], points[:, 1]
    values = np.stack(
        [
            0.5 * (1 - xi**2) * (1 - eta),
            0.5 * (1 + xi) * (1 - eta**2),
            0.5 * (1 - xi**2) * (1 + eta),
            0.5 * (1 - xi) * (1 - eta**2),
        ],
        axis=1,
    )
    d_xi = np.stack([-xi * (1 - eta), 0.5 * (1 - eta**2), -xi * (1 + eta), -0.5 * (1 - eta**2)], axis=1)
    d_eta = np.stack([-0.5 * (1 - xi**2), -eta * (1 + xi), 0.5 * (1 - xi**2), -eta * (1 - xi)], axis=1)
    return values, np.stack([d_xi, d_eta], axis=2)


def quad_geometry(x: FloatArray, y: FloatArray, points: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Jacobian (m, g, 2, 2) [[x,xi, y,xi], [x,eta, y,eta]], its determinant (m, g) and its inverse."""
    derivatives = quad_shape_derivatives(points)  # (g, 4, 2)
    coordinates = np.stack([x, y], axis=2)  # (m, 4, 2)
    jacobian = np.matmul(np.swapaxes(derivatives, 1, 2)[None], coordinates[:, None])  # [m, g, natural r, cartesian c]
    det = jacobian[..., 0, 0] * jacobian[..., 1, 1] - jacobian[..., 0, 1] * jacobian[..., 1, 0]
    inverse = np.empty_like(jacobian)
    inverse[..., 0, 0] = jacobian[..., 1, 1] / det
    inverse[..., 1, 1] = jacobian[..., 0, 0] / det
    inverse[..., 0, 1] = -jacobian[..., 0, 1] / det
    inverse[..., 1, 0] = -jacobian[..., 1, 0] / det
    return jacobian, det, inverse


def _cartesian(derivatives: FloatArray, inverse: FloatArray) -> FloatArray:
    """Cartesian derivatives (m, g, 2, n) [d/dx, d/dy] from natural ones (g, n, 2) and J^-1 (m, g, 2, 2)."""
    return np.matmul(inverse, np.swapaxes(derivatives, 1, 2)[None])


def shell4_strain_matrices(
    x: FloatArray, y: FloatArray, points: FloatArray = QUAD_GAUSS_POINTS
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Generalized strains of the flat Shell4 at natural points.

    Parameters
    ----------
    x, y : (m, 4)
        Node coordinates on the mean plane, counter-clockwise, m.
    points : (g, 2)
        Natural coordinates.

    Returns
    -------
    strains : (m, g, 8, 4, 6)
        [point, (eps_xx, eps_yy, gamma_xy, kappa_xx, kappa_yy, kappa_xy, gamma_xz, gamma_yz), node,
        flat-element DOF (u, v, w, theta_x, theta_y, theta_z)].
    rotation_mismatch : (m, g, 4, 6)
        theta_z - (v,x - u,y)/2 (the Hughes-Brezzi term).
    det : (m, g)
        Jacobian determinants (area per unit natural area), m^2.
    """
    points = np.asarray(points, dtype=float)
    m, g = len(x), len(points)
    shapes = quad_shape_functions(points)  # (g, 4)
    _, det, inverse = quad_geometry(x, y, points)
    d_shape = _cartesian(quad_shape_derivatives(points), inverse)  # (m, g, 2, 4)
    d_bubble = _cartesian(_bubble_functions(points)[1], inverse)  # (m, g, 2, 4 edges)

    strains = np.zeros((m, g, 8, 4, 6))
    # Membrane: bilinear part.
    strains[:, :, 0, :, 0] = d_shape[:, :, 0]
    strains[:, :, 1, :, 1] = d_shape[:, :, 1]
    strains[:, :, 2, :, 0] = d_shape[:, :, 1]
    strains[:, :, 2, :, 1] = d_shape[:, :, 0]
    mismatch = np.zeros((m, g, 4, 6))
    mismatch[:, :, :, 0] = 0.5 * d_shape[:, :, 1]  # -(v,x - u,y)/2
    mismatch[:, :, :, 1] = -0.5 * d_shape[:, :, 0]
    mismatch[:, :, :, 5] = shapes[None]
    # Allman-type bubbles: edge k = (i, j) bulges by (y_j - y_i, x_i - x_j) (theta_j - theta_i) / 8.
    for k, (i, j) in enumerate(_EDGES):
        amp_u = ((y[:, j] - y[:, i]) / 8.0)[:, None]
        amp_v = ((x[:, i] - x[:, j]) / 8.0)[:, None]
        bx, by = d_bubble[:, :, 0, k], d_bubble[:, :, 1, k]  # (m, g)
        for node, sign in ((j, 1.0), (i, -1.0)):
            strains[:, :, 0, node, 5] += sign * amp_u * bx
            strains[:, :, 1, node, 5] += sign * amp_v * by
            strains[:, :, 2, node, 5] += sign * (amp_u * by + amp_v * bx)
            mismatch[:, :, node, 5] -= sign * 0.5 * (amp_v * bx - amp_u * by)

    # Bending: beta_x = theta_y (DOF 4), beta_y = -theta_x (DOF 3).
    strains[:, :, 3, :, 4] = d_shape[:, :, 0]
    strains[:, :, 4, :, 3] = -d_shape[:, :, 1]
    strains[:, :, 5, :, 4] = d_shape[:, :, 1]
    strains[:, :, 5, :, 3] = -d_shape[:, :, 0]

    # MITC4 transverse shear: covariant strains tied at the edge mid-points.
    tying = np.array([[0.0, -1.0], [0.0, 1.0], [-1.0, 0.0], [1.0, 0.0]])  # A, C (for xi); D, B (for eta)
    tie_shapes = quad_shape_functions(tying)  # (4 points, 4 nodes)
    tie_jacobian = quad_geometry(x, y, tying)[0]  # (m, 4, 2, 2)
    tie_derivatives = quad_shape_derivatives(tying)  # (4, 4, 2)
    covariant = np.zeros((m, 4, 4, 6))  # [tying point, node, DOF]: gamma_xi at A, C; gamma_eta at D, B
    for t in range(4):
        r = 0 if t < 2 else 1  # natural direction of the tied component
        covariant[:, t, :, 2] = tie_derivatives[t, :, r][None, :]
        # beta . x_,r = beta_x x_,r + beta_y y_,r
        covariant[:, t, :, 4] = tie_shapes[t][None, :] * tie_jacobian[:, t, r, 0][:, None]
        covariant[:, t, :, 3] = -tie_shapes[t][None, :] * tie_jacobian[:, t, r, 1][:, None]
    xi, eta = points[:, 0], points[:, 1]
    interpolation = np.zeros((g, 2, 4))  # natural component <- tying points
    interpolation[:, 0, 0], interpolation[:, 0, 1] = 0.5 * (1 - eta), 0.5 * (1 + eta)
    interpolation[:, 1, 2], interpolation[:, 1, 3] = 0.5 * (1 - xi), 0.5 * (1 + xi)
    cartesian = np.matmul(inverse, interpolation[None])  # (m, g, 2, 4 tying points)
    strains[:, :, 6:8] = np.matmul(cartesian, covariant.reshape(m, 1, 4, 24)).reshape(m, g, 2, 4, 6)
    return strains, mismatch, det


def shell4_material(abd: FloatArray, shear: FloatArray) -> FloatArray:
    """The (m, 8, 8) resultant-strain matrix [[A, B, 0], [B, D, 0], [0, 0, H]] for the Shell4 strain order.

    H comes ordered [yz, xz] from `hydrofoil.laminates`; the strains here are [xz, yz].
    """
    m = len(abd)
    material = np.zeros((m, 8, 8))
    material[:, :6, :6] = abd
    material[:, 6, 6] = shear[:, 1, 1]
    material[:, 7, 7] = shear[:, 0, 0]
    material[:, 6, 7] = shear[:, 1, 0]
    material[:, 7, 6] = shear[:, 0, 1]
    return material


def apply_warping(values: FloatArray, z: FloatArray) -> FloatArray:
    """Strain rows of the flat element (..., 4, 6) rewritten for the real (warped) nodes, in place.

    The flat DOFs are u_flat = u - h theta_y, v_flat = v + h theta_x (h = z of the node), so a row's
    coefficient of theta_x gains h times that of v, and of theta_y loses h times that of u.

    Parameters
    ----------
    values : (m, ..., 4, 6)
        Coefficients per node and flat DOF.
    z : (m, 4)
        Warping heights, m.
    """
    h = z.reshape(z.shape[:1] + (1,) * (values.ndim - 3) + z.shape[1:])
    values[..., 3] += h * values[..., 1]
    values[..., 4] -= h * values[..., 0]
    return values
