"""Fluid faces cut at the planes normal to the beam through its nodes (seed paper §3.4.2).

Before the FSI loop the faces of the fluid mesh are cut by the planes through the beam nodes normal to
the beam, so that every sub-face lies between two consecutive planes and its force goes to one beam
element only. The panel method keeps solving on its own panels; a sub-face carries its parent
panel's (constant) pressure over its own area.

Every corner of a sub-face is a fixed linear combination of the fluid mesh vertices (a vertex, or a
point on an edge, or on an earlier cut line), stored as a sparse matrix. The sub-faces therefore follow
the fluid mesh when it deforms: `FaceSubdivision.geometry` gives their centers and area vectors on any
deformed mesh, and since the sub-faces of a face tile it with shared straight edges, their area vectors
sum exactly to the parent's polygon area vector (the interior edges cancel).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse

from coupling.interfaces import FloatArray
from foiltools.arrays import IntArray
from foiltools.errors import InputError

__all__ = ["FaceSubdivision", "cut_faces", "polygon_geometry"]


def polygon_geometry(corners: FloatArray, polygons: IntArray) -> tuple[FloatArray, FloatArray]:
    """Centers and area vectors of polygons, batched.

    Parameters
    ----------
    corners : (n_corners, 3)
        Corner positions, m.
    polygons : (n_polygons, max_corners) int
        Corner indices of each polygon in order (counter-clockwise seen from outside), padded at the
        end with -1.

    Returns
    -------
    centers : (n_polygons, 3)
        Area centroids of the fan of triangles from the corner mean, m.
    area_vectors : (n_polygons, 3)
        Vector areas 1/2 sum_i (c_i x c_(i+1)) (exact for any, also non-planar, closed polygon), m^2.
    """
    polygons = np.asarray(polygons)
    valid = polygons >= 0
    count = valid.sum(axis=1)
    rows = np.arange(len(polygons))
    # Padding positions point at corner 0 and so do their successors: degenerate, zero-area triangles.
    first = polygons[:, 0]
    current = np.where(valid, polygons, first[:, None])
    position = np.arange(polygons.shape[1])
    successor_index = np.where(position[None, :] + 1 < count[:, None], position[None, :] + 1, 0)
    successor = np.where(valid, current[rows[:, None], successor_index], first[:, None])
    corner_array = np.asarray(corners, dtype=float)
    points = corner_array[current]  # (n, m, 3)
    following = corner_array[successor]
    mean = (points * valid[..., None]).sum(axis=1) / count[:, None]
    a = points - mean[:, None, :]
    b = following - mean[:, None, :]
    triangle_areas = 0.5 * np.cross(a, b)  # (n, m, 3)
    area_vectors = triangle_areas.sum(axis=1)
    normal = area_vectors / np.maximum(np.linalg.norm(area_vectors, axis=1, keepdims=True), 1e-300)
    weights = np.einsum("nmk,nk->nm", triangle_areas, normal)
    triangle_centers = (mean[:, None, :] + points + following) / 3.0
    total = weights.sum(axis=1)
    safe = np.where(total > 0, total, 1.0)
    centers = np.where((total > 0)[:, None], np.einsum("nm,nmk->nk", weights, triangle_centers) / safe[:, None], mean)
    return centers, area_vectors


@dataclass(frozen=True)
class FaceSubdivision:
    """Sub-faces of a fluid surface mesh, defined on its vertices.

    Attributes
    ----------
    corner_weights : (n_corners, n_vertices) scipy.sparse.csr_array
        Each sub-face corner as a linear combination of the fluid mesh vertices.
    polygons : (n_subfaces, max_corners) int
        Corner indices of each sub-face, in the parent's orientation, padded with -1.
    parents : (n_subfaces,) int
        Fluid face of each sub-face.
    slabs : (n_subfaces,) int
        Slab of each sub-face: i when it lies between plane i - 1 and plane i (0 before the first
        plane, n_planes after the last).
    """

    corner_weights: sparse.csr_array
    polygons: IntArray
    parents: IntArray
    slabs: IntArray

    @property
    def n_subfaces(self) -> int:
        """Number of sub-faces."""
        return len(self.parents)

    def corners(self, vertices: FloatArray) -> FloatArray:
        """Sub-face corners (n_corners, 3) on a (deformed) fluid mesh with these vertices (n_vertices, 3)."""
        return np.asarray(self.corner_weights @ np.asarray(vertices, dtype=float))

    def geometry(self, vertices: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Sub-face centers and area vectors (n_subfaces, 3) on a fluid mesh with these vertices."""
        return polygon_geometry(self.corners(vertices), self.polygons)

    def pressure_forces(self, vertices: FloatArray, pressure: FloatArray) -> FloatArray:
        """Forces (n_subfaces, 3) of the parents' face pressures (n_faces,) (Pa) on the sub-faces, N."""
        _, area_vectors = self.geometry(vertices)
        return -np.asarray(pressure, dtype=float)[self.parents, None] * area_vectors


def cut_faces(
    vertices: FloatArray, faces: IntArray, plane_points: FloatArray, plane_normals: FloatArray
) -> FaceSubdivision:
    """Cut the faces of a surface mesh by a sequence of planes.

    Parameters
    ----------
    vertices : (n_vertices, 3)
        Undeformed fluid mesh vertices, m.
    faces : (n_faces, max_corners) int
        Vertex indices of each face (quadrilaterals or triangles, padded with -1).
    plane_points, plane_normals : (n_planes, 3)
        A point on each plane (the beam nodes) and its normal (the beam direction there). The planes
        must be ordered along the beam and must not cross each other inside the mesh.

    Returns
    -------
    FaceSubdivision
        Faces not crossed by any plane are kept whole; crossed faces are split into polygons.

    Notes
    -----
    Corners closer to a plane than 1e-9 of the mesh size count as lying on it, so faces whose edges
    already sit on a plane are not split into slivers.
    """
    points, face_array = _checked_mesh(vertices, faces)
    origins, normals = _checked_planes(plane_points, plane_normals)
    tolerance = 1e-9 * float(np.ptp(points, axis=0).max())
    corners = _Corners(points)
    subfaces = _Subfaces.of(face_array)
    # The planes in order: each splits the polygons it crosses, the part ahead of it is the next slab's.
    for plane, (origin, normal) in enumerate(zip(origins, normals, strict=True)):
        _cut_by_plane(subfaces, corners, origin, normal, plane + 1, tolerance)
    return FaceSubdivision(
        corners.weight_matrix(),
        _padded(subfaces.polygons),
        np.asarray(subfaces.parents, dtype=np.int64),
        np.asarray(subfaces.slabs, dtype=np.int64),
    )


def _checked_mesh(vertices: FloatArray, faces: IntArray) -> tuple[FloatArray, IntArray]:
    """The vertices (n_vertices, 3) and faces (n_faces, max_corners) as arrays; `InputError` if malformed."""
    points = np.asarray(vertices, dtype=float)
    face_array = np.asarray(faces)
    if points.ndim != 2 or points.shape[1] != 3:
        raise InputError("cut.vertices", f"expected (n, 3) vertices, got shape {points.shape}")
    if face_array.ndim != 2 or face_array.shape[1] < 3 or face_array.max() >= len(points):
        raise InputError(
            "cut.faces", f"expected (n, >= 3) vertex indices below {len(points)}, got shape {face_array.shape}"
        )
    return points, face_array


def _checked_planes(plane_points: FloatArray, plane_normals: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The plane points (n_planes, 3) and unit normals (n_planes, 3); `InputError` if their numbers differ."""
    origins = np.asarray(plane_points, dtype=float).reshape(-1, 3)
    normals = np.asarray(plane_normals, dtype=float).reshape(-1, 3)
    if origins.shape != normals.shape:
        raise InputError("cut.planes", "expected as many plane normals as plane points")
    return origins, normals / np.linalg.norm(normals, axis=1, keepdims=True)


class _Corners:
    """The sub-face corners while the planes cut: sparse rows over the mesh vertices, and their positions.

    Corner i < n_vertices is vertex i; every later corner is a point on an edge between two earlier
    corners, so its row is their rows' weighted sum. Positions (m) are kept in blocks (the vertices,
    then the corners added by each plane) for the signed distances to the next plane.
    """

    def __init__(self, points: FloatArray) -> None:
        self.points = points
        self.indices: list[np.ndarray] = [np.array([i]) for i in range(len(points))]
        self.weights: list[np.ndarray] = [np.array([1.0]) for _ in range(len(points))]
        self.position_blocks: list[FloatArray] = [points]
        self.new_positions: list[FloatArray] = []

    def signed_distances(self, origin: FloatArray, normal: FloatArray) -> FloatArray:
        """Signed distances (n_corners,) of every corner so far to the plane through ``origin``, m."""
        if self.new_positions:
            self.position_blocks.append(np.array(self.new_positions))
            self.new_positions = []
        return (np.vstack(self.position_blocks) - origin) @ normal

    def on_edge(self, a: int, b: int, fraction: float) -> int:
        """Add the corner (1 - fraction) c_a + fraction c_b and return its index."""
        merged: dict[int, float] = {}
        for i, w in zip(self.indices[a], self.weights[a], strict=True):
            merged[int(i)] = merged.get(int(i), 0.0) + (1.0 - fraction) * w
        for i, w in zip(self.indices[b], self.weights[b], strict=True):
            merged[int(i)] = merged.get(int(i), 0.0) + fraction * w
        self.indices.append(np.fromiter(merged.keys(), dtype=np.int64))
        self.weights.append(np.fromiter(merged.values(), dtype=float))
        self.new_positions.append(self.points[self.indices[-1]].T @ self.weights[-1])
        return len(self.indices) - 1

    def weight_matrix(self) -> sparse.csr_array:
        """The (n_corners, n_vertices) matrix of the rows."""
        rows = np.concatenate([np.full(len(ix), row) for row, ix in enumerate(self.indices)])
        columns = np.concatenate(self.indices)
        weights = np.concatenate(self.weights)
        return sparse.csr_array((weights, (rows, columns)), shape=(len(self.indices), len(self.points)))


@dataclass
class _Subfaces:
    """The sub-faces while the planes cut: corner indices of each polygon, its parent face and its slab."""

    polygons: list[list[int]]
    parents: list[int]
    slabs: list[int]

    @classmethod
    def of(cls, faces: IntArray) -> _Subfaces:
        """The faces themselves, uncut, all in slab 0."""
        polygons = [[int(v) for v in row if v >= 0] for row in faces]
        return cls(polygons, list(range(len(faces))), [0] * len(faces))


def _cut_by_plane(
    subfaces: _Subfaces, corners: _Corners, origin: FloatArray, normal: FloatArray, slab: int, tolerance: float
) -> None:
    """Split the polygons the plane crosses; the parts ahead of it, and polygons wholly ahead, go to ``slab``."""
    signed = corners.signed_distances(origin, normal)
    smallest, largest = _distance_ranges(signed, subfaces.polygons)
    for index in np.flatnonzero(smallest >= -tolerance):  # entirely ahead (or on): beyond this plane
        subfaces.slabs[index] = slab
    for index in np.flatnonzero((smallest < -tolerance) & (largest > tolerance)):
        polygon = subfaces.polygons[index]
        behind, ahead = _split_polygon(polygon, signed[polygon], corners, tolerance)
        subfaces.polygons[index] = behind
        subfaces.polygons.append(ahead)
        subfaces.parents.append(subfaces.parents[index])
        subfaces.slabs.append(slab)


def _distance_ranges(signed: FloatArray, polygons: list[list[int]]) -> tuple[FloatArray, FloatArray]:
    """Smallest and largest signed distance (n_polygons,) of each polygon's corners, m."""
    lengths = np.fromiter((len(p) for p in polygons), dtype=np.int64, count=len(polygons))
    offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    distance_flat = signed[np.concatenate(polygons)]
    return np.minimum.reduceat(distance_flat, offsets), np.maximum.reduceat(distance_flat, offsets)


def _split_polygon(
    polygon: list[int], distance: FloatArray, corners: _Corners, tolerance: float
) -> tuple[list[int], list[int]]:
    """The parts of a polygon behind and ahead of a plane, given its corners' signed distances (m).

    Corners within ``tolerance`` of the plane belong to both parts; an edge that crosses it gets a new
    corner, shared by both.
    """
    behind: list[int] = []
    ahead: list[int] = []
    for i, corner in enumerate(polygon):
        following = polygon[(i + 1) % len(polygon)]
        d0, d1 = distance[i], distance[(i + 1) % len(polygon)]
        if d0 <= tolerance:
            behind.append(corner)
        if d0 >= -tolerance:
            ahead.append(corner)
        if (d0 < -tolerance and d1 > tolerance) or (d0 > tolerance and d1 < -tolerance):
            new = corners.on_edge(corner, following, float(d0 / (d0 - d1)))
            behind.append(new)
            ahead.append(new)
    return behind, ahead


def _padded(polygons: list[list[int]]) -> IntArray:
    """The polygons as an (n_polygons, max_corners) array padded with -1."""
    width = max(len(p) for p in polygons)
    padded = np.full((len(polygons), width), -1, dtype=np.int64)
    for i, polygon in enumerate(polygons):
        padded[i, : len(polygon)] = polygon
    return padded
