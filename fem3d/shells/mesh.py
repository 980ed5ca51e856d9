"""Shell meshes: flat triangles or quadrilaterals in 3D, their element frames, and the gmsh reader.

A `ShellMesh` holds node coordinates and one cell type (3-node triangles or 4-node quadrilaterals).
Each cell gets an orthonormal frame (`element_frames`): e3 is the unit normal given by the right-hand
rule of the cell's node order, e1 is a hint direction (by default the span axis +y) projected on the
cell, e2 = e3 x e1. The laminate of a cell is stacked along its e3 (its outer ply on the +e3 side), so
a skin mesh must list its nodes counter-clockwise seen from outside.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError

__all__ = [
    "DOFS_PER_NODE",
    "ShellMesh",
    "ShellMeshFile",
    "cell_normals",
    "element_frames",
    "read_shell_mesh",
]


DOFS_PER_NODE = 6
"""DOFs of a node, in the order [ux, uy, uz, rx, ry, rz] (global axes); DOF = 6 * node + component."""

# A cell is degenerate when its area is below this fraction of its longest edge squared.
_DEGENERATE_AREA_FRACTION = 1e-10


def _read_only(array: NDArray) -> NDArray:
    array = np.array(array, copy=True)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class ShellMesh:
    """A surface mesh of flat shell cells in 3D.

    Parameters
    ----------
    nodes : (n, 3)
        Node coordinates, m.
    cells : (m, 3) or (m, 4)
        Node indices of each triangle or quadrilateral, counter-clockwise seen from the side the
        cell normal e3 points to (outside, for a skin).

    Raises
    ------
    InputError
        When coordinates are not finite, an index is out of range, a cell repeats a node, a cell is
        degenerate (zero area) or a quadrilateral is not convex in its mean plane.
    """

    nodes: FloatArray
    cells: IntArray

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 3 or len(nodes) == 0:
            raise InputError(
                "mesh.nodes", f"expected an (n, 3) array of coordinates with n > 0, got shape {nodes.shape}"
            )
        if not np.all(np.isfinite(nodes)):
            raise InputError("mesh.nodes", "coordinates must be finite")
        raw_cells = np.asarray(self.cells)
        if raw_cells.ndim != 2 or raw_cells.shape[1] not in (3, 4) or len(raw_cells) == 0:
            raise InputError(
                "mesh.cells",
                f"expected an (m, 3) or (m, 4) array of node indices with m > 0, got shape {raw_cells.shape}",
            )
        if not np.issubdtype(raw_cells.dtype, np.integer):
            if not np.all(np.equal(np.mod(raw_cells, 1), 0)):
                raise InputError("mesh.cells", "node indices must be integers")
        cells = raw_cells.astype(np.int64)
        if cells.min() < 0 or cells.max() >= len(nodes):
            raise InputError(
                "mesh.cells", f"node indices must lie in [0, {len(nodes) - 1}], got [{cells.min()}, {cells.max()}]"
            )
        k = cells.shape[1]
        repeated = np.zeros(len(cells), dtype=bool)
        for a in range(k):
            for b in range(a + 1, k):
                repeated |= cells[:, a] == cells[:, b]
        if np.any(repeated):
            first = int(np.flatnonzero(repeated)[0])
            raise InputError("mesh.cells", f"cell {first} repeats a node: {cells[first].tolist()}")
        corners = nodes[cells]
        edges = np.roll(corners, -1, axis=1) - corners
        longest = np.max(np.sum(edges**2, axis=2), axis=1)
        area = cell_areas_of(corners)
        degenerate = area <= _DEGENERATE_AREA_FRACTION * longest
        if np.any(degenerate):
            first = int(np.flatnonzero(degenerate)[0])
            raise InputError("mesh.cells", f"cell {first} is degenerate (area {area[first]:.3g} m^2); remove or fix it")
        if k == 4:
            normal = _quad_normals(corners)
            # Convexity: the cross product of consecutive edges must point along the mean normal.
            turn = np.einsum("mkj,mj->mk", np.cross(edges, np.roll(edges, -1, axis=1)), normal)
            bad = np.any(turn <= 0.0, axis=1)
            if np.any(bad):
                first = int(np.flatnonzero(bad)[0])
                raise InputError(
                    "mesh.cells",
                    f"quadrilateral {first} is not convex in its mean plane (or its nodes are not in cyclic order)",
                )
        object.__setattr__(self, "nodes", _read_only(nodes))
        object.__setattr__(self, "cells", _read_only(cells))

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return int(self.nodes.shape[0])

    @property
    def n_cells(self) -> int:
        """Number of cells."""
        return int(self.cells.shape[0])

    @property
    def nodes_per_cell(self) -> int:
        """3 for triangles, 4 for quadrilaterals."""
        return int(self.cells.shape[1])

    @property
    def n_dofs(self) -> int:
        """Number of DOFs, 6 per node."""
        return DOFS_PER_NODE * self.n_nodes

    def cell_dofs(self) -> IntArray:
        """Global DOF numbers of each cell (m, 6 k), node by node in the order [ux, uy, uz, rx, ry, rz]."""
        return (DOFS_PER_NODE * self.cells[:, :, None] + np.arange(DOFS_PER_NODE)).reshape(self.n_cells, -1)

    def cell_areas(self) -> FloatArray:
        """Area of each cell (m,), m^2 (a warped quadrilateral: its projection on the mean plane)."""
        return cell_areas_of(self.nodes[self.cells])

    def boundary_edges(self) -> IntArray:
        """Edges used by exactly one cell (k, 2), node indices in the cell's order."""
        edges = np.stack([self.cells, np.roll(self.cells, -1, axis=1)], axis=2).reshape(-1, 2)
        key = np.sort(edges, axis=1)
        _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        return edges[counts[inverse.ravel()] == 1]


def _quad_normals(corners: FloatArray) -> FloatArray:
    normal = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
    return normal / np.linalg.norm(normal, axis=1, keepdims=True)


def cell_areas_of(corners: FloatArray) -> FloatArray:
    """Areas (m,) of triangles (m, 3, 3) or of quadrilaterals (m, 4, 3) projected on their mean plane."""
    if corners.shape[1] == 3:
        return 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
    return 0.5 * np.linalg.norm(np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1]), axis=1)


def cell_normals(mesh: ShellMesh) -> FloatArray:
    """Unit normal of each cell (m, 3) by the right-hand rule of its node order.

    Triangles: (x1 - x0) x (x2 - x0). Quadrilaterals: the mean-plane normal (x2 - x0) x (x3 - x1).
    """
    corners = mesh.nodes[mesh.cells]
    if mesh.nodes_per_cell == 3:
        normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        return normal / np.linalg.norm(normal, axis=1, keepdims=True)
    return _quad_normals(corners)


def element_frames(mesh: ShellMesh, axis_hint: ArrayLike = (0.0, 1.0, 0.0)) -> FloatArray:
    """Orthonormal frame of each cell (m, 3, 3), rows e1, e2, e3.

    Parameters
    ----------
    mesh
        The shell mesh.
    axis_hint : (3,) or (m, 3)
        Direction projected on each cell to give e1 (default: the span axis +y, the laminate axis 1 of
        a foil skin). Where the hint is (nearly) normal to a cell (|cos| > 0.999 999), the global x axis,
        then z, is projected instead, so every cell gets a frame.

    Returns
    -------
    (m, 3, 3)
        ``frames[c, 0] = e1``, ``frames[c, 1] = e2 = e3 x e1``, ``frames[c, 2] = e3`` (unit normal by the
        right-hand rule of the cell's node order, see `cell_normals`).
    """
    normal = cell_normals(mesh)
    hint = np.broadcast_to(np.asarray(axis_hint, dtype=float), normal.shape).copy()
    length = np.linalg.norm(hint, axis=1)
    if np.any(~np.isfinite(length)) or np.any(length == 0.0):
        raise InputError("axis_hint", "expected a non-zero, finite direction")
    hint /= length[:, None]
    for fallback in ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)):
        parallel = np.abs(np.sum(hint * normal, axis=1)) > 0.999999
        hint[parallel] = fallback
    e1 = hint - np.sum(hint * normal, axis=1, keepdims=True) * normal
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(normal, e1)
    return np.stack([e1, e2, normal], axis=1)


@dataclass(frozen=True)
class ShellMeshFile:
    """A shell mesh read from a file, with its physical groups.

    Attributes
    ----------
    mesh
        The surface cells (one cell type) and the nodes they use.
    cell_groups
        Physical surface name -> indices into ``mesh.cells``.
    node_groups
        Physical group name (curves, points and surfaces) -> indices into ``mesh.nodes``.
    node_ids : (n,)
        Index of each mesh node in the file's node list (nodes not used by a surface cell are dropped).
    """

    mesh: ShellMesh
    cell_groups: dict[str, IntArray] = field(default_factory=dict)
    node_groups: dict[str, IntArray] = field(default_factory=dict)
    node_ids: IntArray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))


_SURFACE_TYPES = {"triangle": 3, "quad": 4}


def read_shell_mesh(path: str | Path, cell_type: str | None = None) -> ShellMeshFile:
    """Read a triangle or quadrilateral surface mesh (gmsh .msh or any meshio format).

    Parameters
    ----------
    path
        Mesh file. gmsh physical groups (``gmsh:physical`` cell data and ``field_data`` names) become
        ``cell_groups`` (surfaces) and ``node_groups`` (every group, by the nodes of its cells).
    cell_type
        ``"triangle"`` or ``"quad"``: which surface cells to keep when the file holds both. By default
        the file must hold exactly one of them.

    Raises
    ------
    InputError
        When the file cannot be read, holds no surface cells, or mixes triangles and quads without
        ``cell_type``.
    """
    import meshio  # lazy: keeps `import fem3d` light

    try:
        data = meshio.read(path)
    except Exception as error:  # meshio raises many types (ReadError, KeyError, OSError)
        raise InputError("mesh.path", f"cannot read a mesh from {str(path)!r}: {error}") from None
    present = {block.type for block in data.cells if block.type in _SURFACE_TYPES}
    if cell_type is not None:
        if cell_type not in _SURFACE_TYPES:
            raise InputError("mesh.cell_type", f"expected 'triangle' or 'quad', got {cell_type!r}")
        chosen = cell_type
    elif len(present) == 1:
        chosen = present.pop()
    elif not present:
        raise InputError("mesh.path", f"{str(path)!r} holds no triangle or quad cells")
    else:
        raise InputError("mesh.cell_type", f"{str(path)!r} holds both triangles and quads; choose one with cell_type")
    physical = data.cell_data.get("gmsh:physical")
    names_by_tag: dict[tuple[int, int], str] = {}
    for name, (tag, dim) in getattr(data, "field_data", {}).items():
        names_by_tag[(int(dim), int(tag))] = name
    dims = {"vertex": 0, "line": 1, "triangle": 2, "quad": 2, "tetra": 3, "hexahedron": 3, "wedge": 3, "pyramid": 3}

    surface_blocks = [i for i, block in enumerate(data.cells) if block.type == chosen]
    if not surface_blocks:
        raise InputError("mesh.path", f"{str(path)!r} holds no {chosen} cells")
    cells_file = np.concatenate([data.cells[i].data for i in surface_blocks]).astype(np.int64)
    used = np.unique(cells_file)
    renumber = np.full(len(data.points), -1, dtype=np.int64)
    renumber[used] = np.arange(len(used))
    points = np.asarray(data.points, dtype=float)
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    mesh = ShellMesh(points[used], renumber[cells_file])

    cell_groups: dict[str, list[NDArray]] = {}
    node_groups: dict[str, list[NDArray]] = {}
    if physical is not None:
        offset = 0
        for i, block in enumerate(data.cells):
            tags = np.asarray(physical[i]).astype(np.int64)
            dim = dims.get(block.type, -1)
            for tag in np.unique(tags):
                name = names_by_tag.get((dim, int(tag)), f"{dim}:{int(tag)}")
                members = np.flatnonzero(tags == tag)
                nodes = renumber[np.unique(block.data[members])]
                node_groups.setdefault(name, []).append(nodes[nodes >= 0])
                if i in surface_blocks:
                    cell_groups.setdefault(name, []).append(members + offset)
            if i in surface_blocks:
                offset += len(block.data)
    return ShellMeshFile(
        mesh=mesh,
        cell_groups={name: np.unique(np.concatenate(parts)) for name, parts in cell_groups.items()},
        node_groups={name: np.unique(np.concatenate(parts)) for name, parts in node_groups.items()},
        node_ids=used,
    )
