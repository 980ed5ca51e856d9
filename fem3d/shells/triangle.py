"""Shell3: the flat 3-node laminated shell triangle (OPT membrane with drilling + DKT bending).

All functions work in each cell's local frame (x along e1, y along e2, nodes counter-clockwise) and are
batched over cells: coordinates come as (m, 3) arrays.

Membrane: Felippa's optimal triangle OPT (C. A. Felippa, "A study of optimal membrane triangles with
drilling freedoms", CMAME 192 (2003) 2125-2168), written as an assumed strain field that is linear in
the area coordinates L_i:

    eps(L) = B0 d + beta0~ Te (sum_i L_i Q_i) Ttheta d,

with B0 the mean strain of Allman's field scaled by alpha_b = 3/2 (eq. 22), Ttheta the hierarchical
(deviatoric) corner rotations theta_i - omega_CST (eq. 16), Te the strain-gauge rosette matrix
(eq. 12), Q_i the natural corner strains (eq. 29) with the optimal beta_1..9 = (1, 2, 1, 0, 1, -1, -1,
-1, -2) and beta0~ = 3/2 sqrt(beta0) so that integrating this field reproduces the higher-order
stiffness of eq. 32 (beta0 = max((1 - 4 nu^2)/2, 0.01), eq. 42). The constant part passes the patch
test; the drilling rotations are true rotations (no spurious mode), so a flat patch of cells is not
singular about its normal.

Bending: the discrete Kirchhoff triangle DKT (J.-L. Batoz, K.-J. Bathe, L.-W. Ho, IJNME 15 (1980)
1771-1812), built from its definition: the normal rotations beta are quadratic over the six-node
triangle; at the corners they are the nodal rotations; at the mid-sides the tangential component follows
from a cubic w along the edge and the normal component is linear along it.

Sign conventions (fixed, checked by the pure-moment patch test): a node rotates by (theta_x, theta_y,
theta_z) about (e1, e2, e3); a point at height z above the reference surface moves by theta x (z e3),
so u(z) = u + z beta_x, v(z) = v + z beta_y with beta_x = theta_y, beta_y = -theta_x. The curvatures
kappa = [beta_x,x, beta_y,y, beta_x,y + beta_y,x] are those of CLT (kappa_11 = -w,xx on a Kirchhoff
plate), so eps(z) = eps0 + z kappa with z along e3, the laminate's thickness coordinate.
"""

from __future__ import annotations

import numpy as np

from foiltools.arrays import FloatArray

__all__ = [
    "OPT_ALPHA_B",
    "OPT_BETAS",
    "TRIANGLE_GAUSS_POINTS",
    "dkt_curvature_matrices",
    "opt_beta0",
    "opt_strain_matrices",
    "shell3_strain_matrices",
]


OPT_ALPHA_B = 1.5
"""Felippa's optimal scaling of the Allman drilling field in the basic stiffness (2003, eq. 42)."""

OPT_BETAS = (1.0, 2.0, 1.0, 0.0, 1.0, -1.0, -1.0, -1.0, -2.0)
"""Felippa's optimal higher-order parameters beta_1..beta_9 (2003, eq. 42)."""

TRIANGLE_GAUSS_POINTS = np.array([[0.5, 0.5, 0.0], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5]])
"""Area coordinates of the three mid-side points; weight A/3 each, exact for quadratic integrands."""

_NEXT = np.array([1, 2, 0])
_PREVIOUS = np.array([2, 0, 1])


def _signed_area(x: FloatArray, y: FloatArray) -> FloatArray:
    return 0.5 * ((x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0]))


def opt_beta0(poisson_ratio: FloatArray) -> FloatArray:
    """Felippa's optimal higher-order coefficient beta0 = max((1 - 4 nu^2) / 2, 0.01) (2003, eq. 42)."""
    return np.maximum(0.5 * (1.0 - 4.0 * np.asarray(poisson_ratio, dtype=float) ** 2), 0.01)


def opt_strain_matrices(x: FloatArray, y: FloatArray, beta0: FloatArray) -> FloatArray:
    """Membrane strains of OPT at the three mid-side points.

    Parameters
    ----------
    x, y : (m, 3)
        Local node coordinates, counter-clockwise, m.
    beta0 : (m,)
        Higher-order coefficient of each cell (`opt_beta0`, times the drilling factor).

    Returns
    -------
    (m, 3, 3, 9)
        [point, strain (eps_xx, eps_yy, gamma_xy), DOF (u, v, theta_z per node)].
    """
    m = len(x)
    area = _signed_area(x, y)
    # Edge projections x_ij = x_i - x_j for (i, j, k) cyclic.
    xj, yj = x[:, _NEXT], y[:, _NEXT]
    xk, yk = x[:, _PREVIOUS], y[:, _PREVIOUS]
    y_jk, x_kj = yj - yk, xk - xj
    y_ik, y_ji = y - yk, yj - y
    x_ki, x_ij = xk - x, x - xj
    basic = np.zeros((m, 3, 3, 3))  # [strain, node, (u, v, theta)]
    basic[:, 0, :, 0] = y_jk
    basic[:, 2, :, 0] = x_kj
    basic[:, 1, :, 1] = x_kj
    basic[:, 2, :, 1] = y_jk
    # Mean strain of the Allman drilling field (alpha_b = 3/2): edge ij bulges by alpha_b l (theta_j - theta_i) / 8.
    basic[:, 0, :, 2] = OPT_ALPHA_B / 6.0 * y_jk * (y_ik - y_ji)
    basic[:, 1, :, 2] = OPT_ALPHA_B / 6.0 * x_kj * (x_ki - x_ij)
    basic[:, 2, :, 2] = OPT_ALPHA_B / 3.0 * (x_ki * y_ik - x_ij * y_ji)
    basic = basic.reshape(m, 3, 9) / (2.0 * area)[:, None, None]

    # Hierarchical rotations theta~_i = theta_i - omega_CST (3, 9).
    rotation = np.zeros((m, 3, 9))
    omega = np.zeros((m, 9))
    omega[:, 0::3] = (xk - xj) / (4.0 * area)[:, None]  # x_kj: coefficient of u_i in -omega_CST
    omega[:, 1::3] = (yk - yj) / (4.0 * area)[:, None]
    rotation[:] = omega[:, None, :]
    rotation[:, np.arange(3), 3 * np.arange(3) + 2] += 1.0

    # Natural strains along the edges 21, 32, 13 and the rosette matrix Te = inv(rows [dx^2, dy^2, dx dy] / l^2).
    edge_x = np.stack([x[:, 1] - x[:, 0], x[:, 2] - x[:, 1], x[:, 0] - x[:, 2]], axis=1)
    edge_y = np.stack([y[:, 1] - y[:, 0], y[:, 2] - y[:, 1], y[:, 0] - y[:, 2]], axis=1)
    length2 = edge_x**2 + edge_y**2
    rosette_inverse = np.stack([edge_x**2, edge_y**2, edge_x * edge_y], axis=2) / length2[:, :, None]
    rosette = np.linalg.inv(rosette_inverse)
    b = OPT_BETAS
    patterns = np.array(
        [
            [[b[0], b[1], b[2]], [b[3], b[4], b[5]], [b[6], b[7], b[8]]],
            [[b[8], b[6], b[7]], [b[2], b[0], b[1]], [b[5], b[3], b[4]]],
            [[b[4], b[5], b[3]], [b[7], b[8], b[6]], [b[1], b[2], b[0]]],
        ]
    )  # (corner, natural strain, hierarchical rotation)
    corner_q = (2.0 * area / 3.0)[:, None, None, None] * patterns[None] / length2[:, None, :, None]  # (m, 3, 3, 3)
    scale = 1.5 * np.sqrt(np.asarray(beta0, dtype=float))
    higher = np.matmul(np.matmul(rosette[:, None], corner_q), rotation[:, None])  # (m, corner, strain, dof)
    points = np.matmul(TRIANGLE_GAUSS_POINTS, higher.reshape(m, 3, 27)).reshape(m, 3, 3, 9)
    points *= scale[:, None, None, None]
    return basic[:, None, :, :] + points


def dkt_curvature_matrices(x: FloatArray, y: FloatArray, points: FloatArray = TRIANGLE_GAUSS_POINTS) -> FloatArray:
    """DKT curvatures at points given in area coordinates.

    Parameters
    ----------
    x, y : (m, 3)
        Local node coordinates, counter-clockwise, m.
    points : (g, 3)
        Area coordinates of the evaluation points (default: the three mid-side points).

    Returns
    -------
    (m, g, 3, 9)
        [point, curvature (kappa_xx, kappa_yy, kappa_xy), DOF (w, theta_x, theta_y per node)], 1/m per
        unit DOF.
    """
    m = len(x)
    area = _signed_area(x, y)
    # Rotations beta = (theta_y, -theta_x) at the corners.
    corner = np.zeros((2, 3))
    corner[0, 2] = 1.0
    corner[1, 1] = -1.0
    nodal = np.zeros((m, 6, 2, 9))
    for a in range(3):
        nodal[:, a, :, 3 * a : 3 * a + 3] = corner
    for k, (i, j) in enumerate(((0, 1), (1, 2), (2, 0))):
        dx, dy = x[:, j] - x[:, i], y[:, j] - y[:, i]
        length = np.sqrt(dx**2 + dy**2)
        s = np.stack([dx, dy], axis=1) / length[:, None]  # tangent
        n = np.stack([s[:, 1], -s[:, 0]], axis=1)  # outward normal
        # beta_s(mid) = -3 (w_j - w_i) / (2 l) - (beta_s,i + beta_s,j) / 4; beta_n(mid) = (beta_n,i + beta_n,j) / 2.
        projector = 0.5 * n[:, :, None] * n[:, None, :] - 0.25 * s[:, :, None] * s[:, None, :]
        mid = nodal[:, 3 + k]
        mid += np.matmul(projector, nodal[:, i] + nodal[:, j])
        mid[:, :, 3 * j] -= 1.5 * s / length[:, None]
        mid[:, :, 3 * i] += 1.5 * s / length[:, None]
    # Gradients of the quadratic shape functions (N_1..3 corners, N_4..6 on edges 12, 23, 31).
    b_coef = (y[:, _NEXT] - y[:, _PREVIOUS]) / (2.0 * area)[:, None]  # dL_a/dx
    c_coef = (x[:, _PREVIOUS] - x[:, _NEXT]) / (2.0 * area)[:, None]  # dL_a/dy
    points = np.asarray(points, dtype=float)
    g = len(points)
    d_shape = np.zeros((g, 6, 3))  # dN / dL
    for a in range(3):
        d_shape[:, a, a] = 4.0 * points[:, a] - 1.0
    for k, (i, j) in enumerate(((0, 1), (1, 2), (2, 0))):
        d_shape[:, 3 + k, i] = 4.0 * points[:, j]
        d_shape[:, 3 + k, j] = 4.0 * points[:, i]
    shape_x = np.matmul(b_coef, d_shape.reshape(g * 6, 3).T).reshape(m, g, 6)
    shape_y = np.matmul(c_coef, d_shape.reshape(g * 6, 3).T).reshape(m, g, 6)
    beta_x, beta_y = nodal[:, :, 0], nodal[:, :, 1]  # (m, 6, 9)
    curvature = np.empty((m, g, 3, 9))
    curvature[:, :, 0] = np.matmul(shape_x, beta_x)
    curvature[:, :, 1] = np.matmul(shape_y, beta_y)
    curvature[:, :, 2] = np.matmul(shape_y, beta_x) + np.matmul(shape_x, beta_y)
    return curvature


def shell3_strain_matrices(x: FloatArray, y: FloatArray, beta0: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Generalized strains [eps0; kappa] of Shell3 at the three mid-side points.

    Parameters
    ----------
    x, y : (m, 3)
        Local node coordinates, counter-clockwise, m.
    beta0 : (m,)
        OPT higher-order coefficient per cell.

    Returns
    -------
    strains : (m, 3, 6, 3, 6)
        [point, (eps_xx, eps_yy, gamma_xy, kappa_xx, kappa_yy, kappa_xy), node,
        local DOF (u, v, w, theta_x, theta_y, theta_z)].
    weights : (m, 3)
        Integration weights (A / 3), m^2.
    """
    m = len(x)
    membrane = opt_strain_matrices(x, y, beta0).reshape(m, 3, 3, 3, 3)  # [point, strain, node, (u, v, theta_z)]
    bending = dkt_curvature_matrices(x, y).reshape(m, 3, 3, 3, 3)  # [point, curvature, node, (w, theta_x, theta_y)]
    strains = np.zeros((m, 3, 6, 3, 6))
    strains[:, :, 0:3, :, 0:2] = membrane[..., 0:2]
    strains[:, :, 0:3, :, 5] = membrane[..., 2]
    strains[:, :, 3:6, :, 2:5] = bending
    area = _signed_area(x, y)
    return strains, np.repeat(area[:, None] / 3.0, 3, axis=1)
