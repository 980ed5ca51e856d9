"""Element matrices of all cells at once, rotation to global axes, sparse assembly and consistent loads.

Global DOFs: ``6 * node + [ux, uy, uz, rx, ry, rz]`` (translations and rotation-vector components in
global axes). Each cell is computed in its frame (rows e1, e2, e3 of `element_frames`) and rotated to
global axes with the block-diagonal rotation T (local = T global), K = T^T K_local T.

Drilling stiffness
------------------
`DrillingStiffness.factor` (default 1) scales the only stiffness that acts on the drilling rotations
theta_z relative to the in-plane rotation of the membrane field:

- Shell3 (OPT membrane): beta0 = factor * max((1 - 4 nu^2)/2, 0.01), Felippa's optimal value (2003,
  eq. 42) with nu = A12 / sqrt(A11 A22) of the cell. Factor 1 is the default because it is Felippa's
  published optimum (chosen for in-plane bending accuracy) and the drilling rotations are then true
  rotations of the membrane field, nothing fictitious. Measured (benchmarks.shells): the
  twisted beam (in-plane bending) is best at 1 (1.004 on the 12 x 2 mesh, 1.02 at 0.1); lower factors
  soften coarse curved meshes in inextensional bending (pinched hemisphere 16 x 16: 0.93 at 1, 0.99 at
  0.1; at 32 x 32: 0.99 at 1); 10 is too stiff (hemisphere 0.59).
- Shell4 (Allman-type quadrilateral): the Hughes-Brezzi penalty gamma (theta_z - omega)^2 with
  gamma = factor * G_eq, G_eq = (A11 + A22 - 2 A12 + 4 A66) / 8, the frame-invariant in-plane shear
  stiffness of the laminate (G t for an isotropic shell). Hughes & Brezzi (CMAME 72, 1989) and
  Ibrahimbegovic, Taylor & Wilson (IJNME 30, 1990) recommend gamma = G; measured, results change by
  less than 0.3 % between factors 0.1 and 10, while 0.01 leaves the 12 x 2 twisted beam 1.6 % soft.
A factor must be positive: at zero both elements have a spurious drilling mode.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from fem3d.shells.mesh import ShellMesh, cell_normals, element_frames
from fem3d.shells.quadrilateral import (
    QUAD_GAUSS_POINTS,
    QUAD_GAUSS_WEIGHTS,
    apply_warping,
    quad_geometry,
    quad_shape_functions,
    shell4_material,
    shell4_strain_matrices,
)
from fem3d.shells.triangle import opt_beta0, shell3_strain_matrices
from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.laminates import LaminateStiffness

__all__ = [
    "DEFAULT_DRILLING",
    "DrillingStiffness",
    "assemble_shell_stiffness",
    "local_coordinates",
    "shell_edge_load",
    "shell_gravity_load",
    "shell_pressure_load",
    "shell_traction_load",
]


@dataclass(frozen=True)
class DrillingStiffness:
    """Scale of the drilling stiffness (module docstring): 1 is the documented, recommended value."""

    factor: float = 1.0

    def __post_init__(self) -> None:
        if not (isinstance(self.factor, (int, float)) and np.isfinite(self.factor) and self.factor > 0.0):
            raise InputError("drilling.factor", f"expected a finite factor > 0, got {self.factor!r}")


DEFAULT_DRILLING = DrillingStiffness()


def _drilling(drilling: DrillingStiffness | float) -> DrillingStiffness:
    return drilling if isinstance(drilling, DrillingStiffness) else DrillingStiffness(float(drilling))


def _check_frames(mesh: ShellMesh, frames: ArrayLike) -> FloatArray:
    frames = np.asarray(frames, dtype=float)
    if frames.shape != (mesh.n_cells, 3, 3):
        raise InputError("frames", f"expected ({mesh.n_cells}, 3, 3) cell frames, got shape {frames.shape}")
    alignment = np.einsum("mj,mj->m", frames[:, 2], cell_normals(mesh))
    if np.any(alignment < 1.0 - 1e-6):
        first = int(np.argmin(alignment))
        raise InputError(
            "frames",
            f"e3 of cell {first} is not the cell normal by the node order (cos = {alignment[first]:.6f}); "
            "build the frames with element_frames(mesh)",
        )
    return frames


def _batched(stiffness: LaminateStiffness, n_cells: int) -> tuple[FloatArray, FloatArray]:
    a, b, d, h = (np.asarray(x, dtype=float) for x in (stiffness.a, stiffness.b, stiffness.d, stiffness.h))
    abd = np.empty((n_cells, 6, 6))
    try:
        abd[:, :3, :3] = a
        abd[:, :3, 3:] = b
        abd[:, 3:, :3] = np.swapaxes(b, -1, -2)
        abd[:, 3:, 3:] = d
        shear = np.broadcast_to(h, (n_cells, 2, 2))
    except ValueError:
        raise InputError(
            "stiffness", f"expected A, B, D of shape (3, 3) or ({n_cells}, 3, 3) and H (2, 2) or ({n_cells}, 2, 2)"
        ) from None
    return abd, shear


def local_coordinates(mesh: ShellMesh, frames: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Node coordinates of each cell in its frame, about the cell's node mean: x, y, z (m, k), m.

    z is zero for triangles and the warping offset of each node above the mean plane for quadrilaterals.
    """
    corners = mesh.nodes[mesh.cells]
    relative = corners - corners.mean(axis=1, keepdims=True)
    local = np.einsum("mkj,mij->mki", relative, frames)
    return local[..., 0], local[..., 1], local[..., 2]


# Cells per chunk: keeps the temporaries of the batched kernels small (a few MB) and in cache.
CHUNK = 4096
# Threads for the element kernels (the machine this was written for has 2 cores).
THREADS = min(2, os.cpu_count() or 1)


def _strain_factors(
    x: FloatArray, y: FloatArray, z: FloatArray, abd: FloatArray, shear: FloatArray, frames: FloatArray, factor: float
) -> FloatArray:
    """Factors F (c, r, k, 6) with K = F^T F for a chunk of cells, in global DOFs.

    Each cell's stiffness is sum_g w_g G_g^T C G_g (+ the drilling term); with C = L L^T (Cholesky) it
    is F^T F where F stacks sqrt(w_g) L^T G_g over the points. One batched matmul per chunk then gives
    the matrices, already split in node blocks.
    """
    c = len(x)
    if x.shape[1] == 3:
        poisson = abd[:, 0, 1] / np.sqrt(abd[:, 0, 0] * abd[:, 1, 1])
        strains, weights = shell3_strain_matrices(x, y, factor * opt_beta0(poisson))  # (c, 3, 6, 3, 6)
        material = abd
        extra = None
    else:
        strains, mismatch, weights = shell4_strain_matrices(x, y)  # (c, 4, 8, 4, 6), (c, 4, 4, 6)
        apply_warping(strains, z)
        apply_warping(mismatch, z)
        material = shell4_material(abd, shear)
        a = abd[:, :3, :3]
        g_eq = (a[:, 0, 0] + a[:, 1, 1] - 2.0 * a[:, 0, 1] + 4.0 * a[:, 2, 2]) / 8.0
        extra = mismatch * np.sqrt(factor * g_eq[:, None] * weights)[:, :, None, None]
    try:
        lower = np.linalg.cholesky(material)
    except np.linalg.LinAlgError:
        raise InputError("stiffness", "the laminate stiffness of some cell is not positive definite") from None
    g, r, k = strains.shape[1], strains.shape[2], strains.shape[3]
    factors = np.matmul(np.swapaxes(lower, 1, 2)[:, None], strains.reshape(c, g, r, 6 * k))
    factors *= np.sqrt(weights)[:, :, None, None]
    factors = factors.reshape(c, g * r, k, 6)
    if extra is not None:
        factors = np.concatenate([factors, extra], axis=1)
    # Local -> global: the translations and rotations of each node transform with the rows of the frame.
    rows = factors.shape[1]
    return np.matmul(factors.reshape(c, rows * k * 2, 3), frames).reshape(c, rows, k, 6)


def _block_matrices(factors: FloatArray) -> FloatArray:
    """Node-block stiffness (c, k, k, 6, 6) = F_a^T F_b of factors (c, r, k, 6)."""
    c, r, k, _ = factors.shape
    flat = factors.reshape(c, r, 6 * k)
    full = np.matmul(np.swapaxes(flat, 1, 2), flat)  # one small GEMM per cell
    return full.reshape(c, k, 6, k, 6).transpose(0, 1, 3, 2, 4)


def _cell_blocks(
    mesh: ShellMesh, stiffness: LaminateStiffness, frames: ArrayLike, drilling: DrillingStiffness | float
) -> FloatArray:
    """Stiffness of all cells as node blocks (m, k, k, 6, 6), global axes."""
    frames = _check_frames(mesh, frames)
    drill = _drilling(drilling)
    abd, shear = _batched(stiffness, mesh.n_cells)
    x, y, z = local_coordinates(mesh, frames)
    k = mesh.nodes_per_cell
    blocks = np.empty((mesh.n_cells, k, k, 6, 6))

    def compute(start: int) -> None:
        part = slice(start, min(start + CHUNK, mesh.n_cells))
        factors = _strain_factors(x[part], y[part], z[part], abd[part], shear[part], frames[part], drill.factor)
        blocks[part] = _block_matrices(factors)

    starts = range(0, mesh.n_cells, CHUNK)
    workers = min(THREADS, len(starts))
    if workers > 1:
        # numpy releases the GIL in its array loops and matmul: chunks run in parallel on the cores.
        with ThreadPoolExecutor(max_workers=workers) as pool:
            list(pool.map(compute, starts))
    else:
        for start in starts:
            compute(start)
    return blocks


def assemble_shell_stiffness(
    mesh: ShellMesh,
    stiffness: LaminateStiffness,
    frames: ArrayLike,
    *,
    drilling: DrillingStiffness | float = DEFAULT_DRILLING,
) -> sp.csr_matrix:
    """Global stiffness (6 n, 6 n) of the shell, scipy CSR, DOF ``6 * node + [ux, uy, uz, rx, ry, rz]``.

    The element matrices of all cells are computed at once (in chunks) as 6 x 6 node blocks; blocks
    sharing a node pair are summed by one sparse product (a COO-style scatter at block level) into a
    block-sparse matrix, which is then converted to CSR.

    Parameters
    ----------
    mesh
        Triangles (Shell3) or quadrilaterals (Shell4).
    stiffness
        Laminate stiffness about the reference surface, in each cell's frame: A, B, D (m, 3, 3) or
        (3, 3) and H (m, 2, 2) or (2, 2) (`shell_laminate_stiffness`).
    frames : (m, 3, 3)
        Cell frames (`element_frames`).
    drilling
        Drilling stiffness (module docstring), a `DrillingStiffness` or its factor.

    Returns
    -------
    (6 n, 6 n)
        N/m, N and N m per unit DOF.
    """
    blocks = _cell_blocks(mesh, stiffness, frames, drilling)
    n = mesh.n_nodes
    cells = mesh.cells.astype(np.int64)
    keys = (cells[:, :, None] * n + cells[:, None, :]).ravel()
    unique, inverse = np.unique(keys, return_inverse=True)
    entries = len(keys)
    scatter = sp.csr_matrix((np.ones(entries), (inverse.ravel(), np.arange(entries))), shape=(len(unique), entries))
    data = scatter @ blocks.reshape(entries, 36)  # (blocks, 36): the summed 6 x 6 node blocks
    return _blocks_to_csr(data.reshape(-1, 6, 6), unique // n, unique % n, n)


def _blocks_to_csr(data: FloatArray, block_rows: NDArray, block_cols: NDArray, n: int) -> sp.csr_matrix:
    """CSR (6 n, 6 n) from 6 x 6 blocks sorted by (block row, block column).

    Row 6 r + i of the result lists, block after block of block row r, the rows i of those blocks; the
    gather below puts the blocks' rows in that order (what scipy's bsr_tocsr does, but vectorised).
    """
    counts = np.bincount(block_rows, minlength=n)
    block_start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(counts, out=block_start[1:])
    lengths = np.repeat(counts, 6)  # blocks per scalar row
    row_start = np.zeros(6 * n + 1, dtype=np.int64)
    np.cumsum(lengths, out=row_start[1:])
    total = int(row_start[-1])
    scalar_row = np.repeat(np.arange(6 * n), lengths)
    offset = np.arange(total) - row_start[scalar_row]
    block = block_start[scalar_row // 6] + offset
    segments = 6 * block + scalar_row % 6  # row i of block b is segment 6 b + i of data.reshape(-1, 6)
    values = data.reshape(-1, 6)[segments].ravel()
    index_type: type[np.signedinteger] = np.int32 if 6 * total < 2**31 - 1 else np.int64
    indices = (6 * block_cols[block].astype(index_type)[:, None] + np.arange(6, dtype=index_type)).ravel()
    indptr = (6 * row_start).astype(index_type)
    return sp.csr_matrix((values, indices, indptr), shape=(6 * n, 6 * n))


# --- consistent loads --------------------------------------------------------------------------


def _nodal_weights(mesh: ShellMesh, frames: FloatArray) -> FloatArray:
    """Consistent mass-like integrals int N_i N_j dA of each cell (m, k, k), m^2 (linear interpolation)."""
    areas = mesh.cell_areas()
    if mesh.nodes_per_cell == 3:
        base = (np.ones((3, 3)) + np.eye(3)) / 12.0
        return areas[:, None, None] * base[None]
    x, y, _ = local_coordinates(mesh, frames)
    shapes = quad_shape_functions(QUAD_GAUSS_POINTS)  # (g, 4)
    det = quad_geometry(x, y, QUAD_GAUSS_POINTS)[1]  # (m, g)
    return np.einsum("g,mg,gi,gj->mij", QUAD_GAUSS_WEIGHTS, det, shapes, shapes)


def _assemble_nodal_forces(mesh: ShellMesh, frames: FloatArray, forces: FloatArray) -> FloatArray:
    """Add nodal forces (m, k, 3) of each cell's flat element (with the warping link) to a (6 n,) vector."""
    load = np.zeros(mesh.n_dofs)
    k = mesh.nodes_per_cell
    element = np.zeros((mesh.n_cells, k, 6))
    element[:, :, :3] = forces
    if k == 4:
        # Forces act on the projected (flat) nodes: moment (x_flat - x_node) x F = (-h e3) x F.
        _, _, z = local_coordinates(mesh, frames)
        offset = -z[:, :, None] * frames[:, None, 2, :]
        element[:, :, 3:] = np.cross(offset, forces)
    np.add.at(load, mesh.cell_dofs().ravel(), element.ravel())
    return load


def shell_traction_load(mesh: ShellMesh, traction: ArrayLike) -> FloatArray:
    """Consistent nodal loads (6 n,) of a traction per cell (m, 3) or per node (n, 3), Pa, global axes.

    The traction is interpolated linearly (bilinearly on quadrilaterals) and integrated exactly over the
    flat cell; no moments arise except the warping link of quadrilaterals.
    """
    traction = np.asarray(traction, dtype=float)
    frames = element_frames(mesh)
    weights = _nodal_weights(mesh, frames)
    if traction.shape == (mesh.n_cells, 3):
        forces = np.einsum("mij,mc->mic", weights, traction)
    elif traction.shape == (mesh.n_nodes, 3):
        forces = np.einsum("mij,mjc->mic", weights, traction[mesh.cells])
    else:
        raise InputError(
            "traction", f"expected ({mesh.n_cells}, 3) per cell or ({mesh.n_nodes}, 3) per node, got {traction.shape}"
        )
    return _assemble_nodal_forces(mesh, frames, forces)


def shell_pressure_load(mesh: ShellMesh, pressure: ArrayLike) -> FloatArray:
    """Consistent nodal loads (6 n,) of a pressure per cell (m,) or per node (n,), Pa.

    A positive pressure pushes against the cell normal: traction -p e3 (e3 by the node order).
    """
    pressure = np.asarray(pressure, dtype=float)
    normals = cell_normals(mesh)
    if pressure.shape == (mesh.n_cells,):
        return shell_traction_load(mesh, -pressure[:, None] * normals)
    if pressure.shape == (mesh.n_nodes,):
        frames = element_frames(mesh)
        weights = _nodal_weights(mesh, frames)
        forces = -np.einsum("mij,mj->mi", weights, pressure[mesh.cells])[:, :, None] * normals[:, None, :]
        return _assemble_nodal_forces(mesh, frames, forces)
    raise InputError(
        "pressure", f"expected ({mesh.n_cells},) per cell or ({mesh.n_nodes},) per node, got {pressure.shape}"
    )


def shell_edge_load(mesh: ShellMesh, edges: ArrayLike, force_per_length: ArrayLike) -> FloatArray:
    """Consistent nodal loads (6 n,) of a uniform line force on boundary edges.

    Parameters
    ----------
    edges : (k, 2)
        Node pairs of cell edges (for example part of `ShellMesh.boundary_edges`), in any direction.
    force_per_length : (3,) or (k, 3)
        Line force, N/m, global axes.

    Each edge end gets half the edge's force. The in-plane component normal to the edge also drives the
    Allman-type edge bubble of the membrane (alpha l (theta_j - theta_i) / 8 along the outward normal,
    alpha = 3/2 for OPT, 1 for Shell4), whose work gives the end nodes drilling moments
    -+ alpha f_n l^2 / 12 about the cell normal: without them a uniform traction would not reproduce a
    uniform stress state exactly (on a straight boundary they cancel except at its ends).
    """
    edges = np.atleast_2d(np.asarray(edges, dtype=np.int64))
    if edges.ndim != 2 or edges.shape[1] != 2:
        raise InputError("edges", f"expected (k, 2) node pairs, got shape {edges.shape}")
    force = np.broadcast_to(np.asarray(force_per_length, dtype=float), (len(edges), 3))
    k, n = mesh.nodes_per_cell, mesh.n_nodes
    cell_edges = np.stack([mesh.cells, np.roll(mesh.cells, -1, axis=1)], axis=2).reshape(-1, 2)  # cell order
    keys = cell_edges[:, 0] * n + cell_edges[:, 1]
    order = np.argsort(keys)
    found = np.full(len(edges), -1, dtype=np.int64)
    for first, second in ((0, 1), (1, 0)):  # the edge as given, or reversed
        wanted = edges[:, first] * n + edges[:, second]
        position = np.clip(np.searchsorted(keys[order], wanted), 0, len(keys) - 1)
        hit = (keys[order][position] == wanted) & (found < 0)
        found[hit] = order[position[hit]]
    if np.any(found < 0):
        bad = edges[int(np.flatnonzero(found < 0)[0])]
        raise InputError("edges", f"({bad[0]}, {bad[1]}) is not an edge of any cell")
    i, j = cell_edges[found, 0], cell_edges[found, 1]
    normals = element_frames(mesh)[found // k, 2]
    tangent = mesh.nodes[j] - mesh.nodes[i]
    length = np.linalg.norm(tangent, axis=1)
    outward = np.cross(tangent / length[:, None], normals)  # in-plane, outward for the cell's node order
    alpha = 1.5 if k == 3 else 1.0
    moment = (alpha * np.sum(force * outward, axis=1) * length**2 / 12.0)[:, None] * normals
    load = np.zeros((n, 6))
    nodal_forces, nodal_moments = load[:, :3], load[:, 3:]  # views: accumulated into load in place
    np.add.at(nodal_forces, i, 0.5 * length[:, None] * force)
    np.add.at(nodal_forces, j, 0.5 * length[:, None] * force)
    np.add.at(nodal_moments, j, moment)
    np.add.at(nodal_moments, i, -moment)
    return load.ravel()


def shell_gravity_load(mesh: ShellMesh, areal_mass: ArrayLike, gravity: ArrayLike) -> FloatArray:
    """Consistent nodal loads (6 n,) of the weight of the shell.

    Parameters
    ----------
    areal_mass : (m,) or scalar
        Mass per unit area of each cell, kg/m^2 (`Laminate.areal_mass`).
    gravity : (3,)
        Gravitational acceleration in global axes, m/s^2 (e.g. (0, 0, -9.81)).
    """
    mass = np.broadcast_to(np.asarray(areal_mass, dtype=float), (mesh.n_cells,))
    g = np.asarray(gravity, dtype=float)
    if g.shape != (3,):
        raise InputError("gravity", f"expected a (3,) acceleration vector, got shape {g.shape}")
    return shell_traction_load(mesh, mass[:, None] * g[None, :])
