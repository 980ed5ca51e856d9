"""Surface gradient of panel values (the tangential perturbation velocity from the doublet strengths).

On a quadrilateral mesh each panel lies on two grid lines: the neighbours across its edges 0 and 2
form one, across edges 1 and 3 the other, and each line continues through the neighbour's opposite
edge. Along each line the derivative with respect to arc length (chords between centroids) comes from
a quadratic through three centroids: central where possible, one-sided next to a boundary or a feature
edge (the trailing edge, the tip-cap edges), two-point when only one neighbour exists. The same
weights applied to the centroid positions give the line's chord-wise tangent t; where the surface is
strongly curved (the nose) t leans out of the tangent plane, and the directional derivative then also
contains dphi/dn (n . t), which is known on the body (the source strength) and is removed exactly.
The two directional derivatives determine the tangential gradient (least-norm when only one line
exists, e.g. on tip caps). This is
the usual second-order doublet-differencing of Morino panel codes (Katz and Plotkin 2001, §12.4),
written for any quad mesh (cube-spheres, spheroids with polar triangles, deformed foils).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from bem.mesh import PanelMesh
from foiltools.arrays import FloatArray, IntArray

if TYPE_CHECKING:  # scipy.sparse is imported where a matrix is built
    from scipy.sparse import csr_matrix

__all__ = ["SurfaceGradient", "surface_gradient"]


@dataclass(frozen=True)
class SurfaceGradient:
    """Linear map from panel values (n,) to tangential gradients (n, 3).

    Attributes
    ----------
    matrix
        scipy CSR matrix (3 n, n): rows 3 i + c give component c (x, y, z) of the gradient on panel i.
    normal_coupling : (n, 3)
        Gradient change per unit normal derivative dphi/dn on the same panel.
    """

    matrix: csr_matrix
    normal_coupling: FloatArray

    def __call__(self, values: ArrayLike, normal_derivative: ArrayLike | None = None) -> FloatArray:
        """Tangential gradient (n, 3) of panel values (n,) (or (n, k) -> (n, 3, k)).

        ``normal_derivative`` (n,) is dphi/dn on each panel (the source strength on a body); it
        corrects the curvature error of the difference directions (zero when omitted).
        """
        values = np.asarray(values, dtype=float)
        result = self.matrix @ values
        if values.ndim == 1:
            result = result.reshape(-1, 3)
            if normal_derivative is not None:
                result = result + self.normal_coupling * np.asarray(normal_derivative, dtype=float)[:, None]
            return result
        return result.reshape(-1, 3, values.shape[1])

    def normal_rows(self, panels: IntArray) -> FloatArray:
        """The normal coupling (len(panels), 3) of some panels."""
        return self.normal_coupling[np.asarray(panels, dtype=np.int64)]

    def rows(self, panels: IntArray) -> csr_matrix:
        """The (3 len(panels), n) CSR block of some panels (component-major inside each panel)."""
        panels = np.asarray(panels, dtype=np.int64)
        index = (3 * panels[:, None] + np.arange(3)[None, :]).reshape(-1)
        return self.matrix[index]


def _neighbours(mesh: PanelMesh) -> tuple[IntArray, IntArray]:
    """Panel across each local edge (n, 4) and the local index of that edge in it (-1 where none)."""
    quads = mesh.quads
    n = len(quads)
    start = quads.reshape(-1)
    end = np.roll(quads, -1, axis=1).reshape(-1)
    n_vertices = len(mesh.vertices)
    key = np.minimum(start, end) * np.int64(n_vertices) + np.maximum(start, end)
    valid = start != end
    if len(mesh.feature_edges):
        feature = mesh.feature_edges
        feature_keys = np.minimum(feature[:, 0], feature[:, 1]) * np.int64(n_vertices) + np.maximum(
            feature[:, 0], feature[:, 1]
        )
        valid &= ~np.isin(key, feature_keys)
    neighbour = np.full(4 * n, -1, dtype=np.int64)
    neighbour_edge = np.full(4 * n, -1, dtype=np.int64)
    slots = np.flatnonzero(valid)
    order = slots[np.argsort(key[slots], kind="stable")]
    sorted_keys = key[order]
    pair = sorted_keys[:-1] == sorted_keys[1:]
    single = pair.copy()
    single[1:] &= ~pair[:-1]
    single[:-1] &= ~pair[1:]
    first, second = order[:-1][single], order[1:][single]
    neighbour[first], neighbour[second] = second // 4, first // 4
    neighbour_edge[first], neighbour_edge[second] = second % 4, first % 4
    return neighbour.reshape(n, 4), neighbour_edge.reshape(n, 4)


def _continue(neighbour: IntArray, neighbour_edge: IntArray, panel: IntArray, edge: IntArray) -> IntArray:
    """The panel beyond neighbour[panel, edge] on the same grid line (-1 where the line stops)."""
    result = np.full(len(panel), -1, dtype=np.int64)
    step = neighbour[panel, edge]
    ok = step >= 0
    entry = neighbour_edge[panel[ok], edge[ok]]
    result[ok] = neighbour[step[ok], (entry + 2) % 4]
    return result


def _derivative_weights(s: FloatArray, count: IntArray) -> FloatArray:
    """d/ds at s = 0 of the interpolant through (count) nodes s (n, 3) (unused nodes ignored)."""
    weights = np.zeros_like(s)
    three = count == 3
    if three.any():
        s0, s1, s2 = s[three, 0], s[three, 1], s[three, 2]
        weights[three, 0] = (-s1 - s2) / ((s0 - s1) * (s0 - s2))
        weights[three, 1] = (-s0 - s2) / ((s1 - s0) * (s1 - s2))
        weights[three, 2] = (-s0 - s1) / ((s2 - s0) * (s2 - s1))
    two = count == 2
    if two.any():
        delta = s[two, 1] - s[two, 0]
        weights[two, 0] = -1.0 / delta
        weights[two, 1] = 1.0 / delta
    return weights


def surface_gradient(mesh: PanelMesh) -> SurfaceGradient:
    """The `SurfaceGradient` operator of a mesh (geometry only; rebuild it for a deformed mesh)."""
    import scipy.sparse

    n = mesh.n_panels
    centers, normals = mesh.centers, mesh.normals
    neighbour, neighbour_edge = _neighbours(mesh)
    panel = np.arange(n)
    rows, cols, vals = [], [], []
    directions = np.zeros((n, 2, 3))
    leaning = np.zeros((n, 2))  # n . t of each difference direction
    line_weights = []
    line_nodes = []
    for a in (0, 1):
        back, front = neighbour[:, a], neighbour[:, a + 2]
        back2 = _continue(neighbour, neighbour_edge, panel, np.full(n, a))
        front2 = _continue(neighbour, neighbour_edge, panel, np.full(n, a + 2))
        nodes = np.full((n, 3), -1, dtype=np.int64)
        count = np.zeros(n, dtype=np.int64)
        central = (back >= 0) & (front >= 0)
        forward = ~central & (front >= 0) & (front2 >= 0)
        backward = ~central & ~forward & (back >= 0) & (back2 >= 0)
        forward_two = ~central & ~forward & ~backward & (front >= 0)
        backward_two = ~central & ~forward & ~backward & ~forward_two & (back >= 0)
        nodes[central] = np.column_stack([back[central], panel[central], front[central]])
        nodes[forward] = np.column_stack([panel[forward], front[forward], front2[forward]])
        nodes[backward] = np.column_stack([back2[backward], back[backward], panel[backward]])
        nodes[forward_two, :2] = np.column_stack([panel[forward_two], front[forward_two]])
        nodes[backward_two, :2] = np.column_stack([back[backward_two], panel[backward_two]])
        count[central | forward | backward] = 3
        count[forward_two | backward_two] = 2
        # Arc-length coordinates of the nodes, measured from the panel itself (chords between centroids).
        safe = np.where(nodes >= 0, nodes, 0)
        points = centers[safe]  # (n, 3, 3)
        gap01 = np.linalg.norm(points[:, 1] - points[:, 0], axis=1)
        gap12 = np.linalg.norm(points[:, 2] - points[:, 1], axis=1)
        s = np.zeros((n, 3))
        s[central] = np.column_stack([-gap01[central], np.zeros(central.sum()), gap12[central]])
        s[forward] = np.column_stack([np.zeros(forward.sum()), gap01[forward], gap01[forward] + gap12[forward]])
        s[backward] = np.column_stack(
            [-(gap01[backward] + gap12[backward]), -gap12[backward], np.zeros(backward.sum())]
        )
        s[forward_two, 1] = gap01[forward_two]
        s[backward_two, 0] = -gap01[backward_two]
        weights = _derivative_weights(s, count)
        weights[nodes < 0] = 0.0
        tangent = np.einsum("ik,ikj->ij", weights, points)
        leaning[:, a] = np.einsum("ij,ij->i", tangent, normals)
        tangent -= leaning[:, a, None] * normals
        directions[:, a] = tangent
        line_weights.append(weights)
        line_nodes.append(safe)
    # Tangential gradient g with g . direction_a = derivative_a (least-norm when a line is missing).
    inverse = np.linalg.pinv(directions, rcond=1e-8)  # (n, 3, 2)
    for a in (0, 1):
        for k in range(3):
            coefficient = inverse[:, :, a] * line_weights[a][:, k, None]  # (n, 3)
            for component in range(3):
                rows.append(3 * panel + component)
                cols.append(line_nodes[a][:, k])
                vals.append(coefficient[:, component])
    matrix = scipy.sparse.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(3 * n, n)
    )
    matrix.eliminate_zeros()
    # Directional derivative along t = (tangential part) + dphi/dn (n . t): move the known part over.
    coupling = -np.einsum("ija,ia->ij", inverse, leaning)
    coupling.flags.writeable = False
    return SurfaceGradient(matrix, coupling)
