"""Closest-point projection of skin points on the foam surface: the weights of a node-to-surface tie.

Each skin point is projected on the nearest boundary triangle of the foam (candidates from a k-d tree
of the triangle centroids, exact closest point on each candidate: inside the triangle or on one of
its edges). The foam's displacement there is interpolated with the foam element's trace on that face:
the three corner values for TET4, the six-node quadratic triangle (corners and mid-edges) for TET10.
Linear and, for TET10, quadratic fields are interpolated exactly, so a rigid motion or a uniform strain
of the foam is carried exactly to the projection point (the patch tests).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from fem3d.foam import FoamSpace
from fem3d.settings import SolidElement
from foiltools.arrays import FloatArray, IntArray

__all__ = ["SurfaceProjection", "closest_points_on_triangles", "project_on_surface"]


@dataclass(frozen=True)
class SurfaceProjection:
    """Where skin points land on the foam surface and how the foam is interpolated there.

    Attributes
    ----------
    points : (n, 3)
        Projection points, m.
    faces : (n,)
        Index of the foam surface triangle of each projection.
    barycentric : (n, 3)
        Barycentric coordinates of the projection in that triangle.
    dofs : (n, n_w)
        Foam scalar DOFs of the interpolation (3 corners, + 3 mid-edges for TET10).
    weights : (n, n_w)
        Interpolation weights (they sum to 1).
    distance : (n,)
        Distance from each skin point to its projection (the normal gap), m.
    """

    points: FloatArray
    faces: IntArray
    barycentric: FloatArray
    dofs: IntArray
    weights: FloatArray
    distance: FloatArray


def closest_points_on_triangles(points: FloatArray, triangles: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Closest point of each point on its triangle, batched.

    Parameters
    ----------
    points : (..., 3)
    triangles : (..., 3, 3)
        Corner coordinates.

    Returns
    -------
    closest : (..., 3)
    barycentric : (..., 3)
    """
    a, b, c = triangles[..., 0, :], triangles[..., 1, :], triangles[..., 2, :]
    ab, ac = b - a, c - a
    normal = np.cross(ab, ac)
    n2 = np.einsum("...i,...i->...", normal, normal)
    ap = points - a
    # barycentric of the projection on the plane
    v = np.einsum("...i,...i->...", np.cross(ap, ac), normal) / n2
    w = np.einsum("...i,...i->...", np.cross(ab, ap), normal) / n2
    u = 1.0 - v - w
    best_bary = np.stack([u, v, w], axis=-1)
    best = a + v[..., None] * ab + w[..., None] * ac
    inside = (u >= 0) & (v >= 0) & (w >= 0)
    best_distance = np.where(inside, np.linalg.norm(points - best, axis=-1), np.inf)
    corners = (a, b, c)
    for i, j in ((0, 1), (1, 2), (2, 0)):
        start, edge = corners[i], corners[j] - corners[i]
        s = np.clip(
            np.einsum("...i,...i->...", points - start, edge) / np.einsum("...i,...i->...", edge, edge), 0.0, 1.0
        )
        candidate = start + s[..., None] * edge
        distance = np.linalg.norm(points - candidate, axis=-1)
        better = distance < best_distance
        bary = np.zeros(best_bary.shape)
        bary[..., i] = 1.0 - s
        bary[..., j] = s
        best = np.where(better[..., None], candidate, best)
        best_bary = np.where(better[..., None], bary, best_bary)
        best_distance = np.where(better, distance, best_distance)
    return best, best_bary


def project_on_surface(
    space: FoamSpace, faces: IntArray, points: FloatArray, n_candidates: int = 12
) -> SurfaceProjection:
    """Project points on the foam boundary triangles ``faces`` and build the interpolation weights."""
    nodes = space.mesh.nodes
    faces = np.asarray(faces, dtype=np.int64)
    points = np.asarray(points, dtype=float)
    corners = nodes[faces]  # (k, 3, 3)
    tree = cKDTree(corners.mean(axis=1))
    k = min(n_candidates, len(faces))
    _, candidates = tree.query(points, k=k)
    candidates = candidates.reshape(len(points), k)
    closest, bary = closest_points_on_triangles(points[:, None, :], corners[candidates])
    distance = np.linalg.norm(points[:, None, :] - closest, axis=-1)
    pick = np.argmin(distance, axis=1)
    rows = np.arange(len(points))
    face = candidates[rows, pick]
    barycentric = bary[rows, pick]
    projected = closest[rows, pick]
    corner_dofs = faces[face]
    if space.element is SolidElement.TET4:
        dofs, weights = corner_dofs, barycentric
    else:
        lam = barycentric
        n_nodes = space.mesh.n_nodes
        edge_keys = np.sort(space.edges, axis=1)
        keys = edge_keys[:, 0] * n_nodes + edge_keys[:, 1]
        order = np.argsort(keys)
        pairs = ((0, 1), (1, 2), (2, 0))
        edge_dofs = []
        for i, j in pairs:
            ends = np.sort(corner_dofs[:, [i, j]], axis=1)
            key = ends[:, 0] * n_nodes + ends[:, 1]
            edge_dofs.append(n_nodes + order[np.searchsorted(keys[order], key)])
        dofs = np.column_stack([corner_dofs, *edge_dofs])
        weights = np.column_stack([lam * (2.0 * lam - 1.0), *(4.0 * lam[:, i] * lam[:, j] for i, j in pairs)])
    return SurfaceProjection(
        points=projected,
        faces=face,
        barycentric=barycentric,
        dofs=dofs.astype(np.int64),
        weights=weights,
        distance=distance[rows, pick],
    )
