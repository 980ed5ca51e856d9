"""Strain recovery: reference-surface strains, curvatures and transverse shear of each cell.

Values are taken at the cell centroid (triangles) or center (quadrilaterals), in the cell frame
(e1, e2): where both element fields are linear, the centroid value is also the cell mean. Ply stresses
follow from these with `fem3d.shells.laminate.ply_stresses`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from fem3d.shells.assembly import _check_frames, local_coordinates
from fem3d.shells.mesh import ShellMesh
from fem3d.shells.quadrilateral import apply_warping, shell4_strain_matrices
from fem3d.shells.triangle import shell3_strain_matrices
from foiltools.arrays import FloatArray
from foiltools.errors import InputError

__all__ = ["RigidMotion", "ShellStrains", "local_displacements", "recover_strains", "rigid_motion_fit"]


@dataclass(frozen=True)
class ShellStrains:
    """Generalized strains of each cell in its frame.

    Attributes
    ----------
    membrane : (m, 3)
        [eps_11, eps_22, gamma_12] of the reference surface (engineering shear).
    curvature : (m, 3)
        [kappa_11, kappa_22, kappa_12], 1/m; eps(z) = eps0 + z kappa, z along e3.
    transverse_shear : (m, 2)
        [gamma_13, gamma_23] (zero for the Kirchhoff triangle Shell3).
    """

    membrane: FloatArray
    curvature: FloatArray
    transverse_shear: FloatArray


def local_displacements(mesh: ShellMesh, frames: ArrayLike, displacement: ArrayLike) -> FloatArray:
    """Cell DOFs in the cell frames (m, 6 k): node by node [u, v, w, theta_1, theta_2, theta_3].

    Parameters
    ----------
    displacement : (6 n,)
        Global DOF vector, ``6 * node + [ux, uy, uz, rx, ry, rz]``.
    """
    frames = _check_frames(mesh, frames)
    values = np.asarray(displacement, dtype=float)
    if values.shape != (mesh.n_dofs,):
        raise InputError("displacement", f"expected a ({mesh.n_dofs},) DOF vector, got shape {values.shape}")
    cell_values = values[mesh.cell_dofs()].reshape(mesh.n_cells, -1, 3)  # blocks of 3 (translation, rotation)
    return np.einsum("mij,mbj->mbi", frames, cell_values).reshape(mesh.n_cells, -1)


def recover_strains(mesh: ShellMesh, frames: ArrayLike, displacement: ArrayLike) -> ShellStrains:
    """Membrane strains, curvatures and transverse shear of every cell (cell frame, at its center).

    Parameters
    ----------
    mesh
        The shell mesh.
    frames : (m, 3, 3)
        Cell frames used for the stiffness (`element_frames`).
    displacement : (6 n,)
        Global DOF vector.
    """
    frames = np.asarray(frames, dtype=float)
    local = local_displacements(mesh, frames, displacement)
    x, y, z = local_coordinates(mesh, frames)
    k = mesh.nodes_per_cell
    if k == 3:
        # Both the OPT strain and the DKT curvature are linear: the centroid is the mean of the mid-side values.
        strains, _ = shell3_strain_matrices(x, y, np.ones(mesh.n_cells))
        values = np.matmul(strains.mean(axis=1).reshape(mesh.n_cells, 6, 6 * k), local[:, :, None])[..., 0]
        shear = np.zeros((mesh.n_cells, 2))
    else:
        strains = apply_warping(shell4_strain_matrices(x, y, np.zeros((1, 2)))[0][:, 0], z)  # (m, 8, 4, 6)
        values = np.matmul(strains.reshape(mesh.n_cells, 8, 6 * k), local[:, :, None])[..., 0]
        shear = values[:, 6:8]
    return ShellStrains(membrane=values[:, 0:3], curvature=values[:, 3:6], transverse_shear=shear)


@dataclass(frozen=True)
class RigidMotion:
    """Best rigid motion of a node set (small rotations): u(x) = translation + rotation x (x - center)."""

    center: FloatArray
    translation: FloatArray
    rotation: FloatArray

    def displacement_at(self, point: ArrayLike) -> FloatArray:
        """Displacement (3,) of a point moving with the set, m."""
        return self.translation + np.cross(self.rotation, np.asarray(point, dtype=float) - self.center)


def rigid_motion_fit(
    mesh: ShellMesh, displacement: ArrayLike, nodes: ArrayLike, weights: ArrayLike | None = None
) -> RigidMotion:
    """Weighted least-squares rigid motion of the translations of some nodes (e.g. a section ring).

    Minimises sum w_i |u_i - (t + theta x (x_i - c))|^2 with c the weighted centroid: t is the weighted
    mean displacement and theta = J^-1 sum w_i r_i x u_i, J = sum w_i (|r_i|^2 I - r_i r_i^T). For a
    ring of a beam-like shell, theta_y is the section's twist about the span axis.

    Parameters
    ----------
    displacement : (6 n,)
        Global DOF vector.
    nodes : (k,)
        The node set (at least three nodes not on a line).
    weights : (k,), optional
        Weights (e.g. tributary lengths), default 1.
    """
    nodes = np.asarray(nodes, dtype=np.int64)
    w = np.ones(len(nodes)) if weights is None else np.asarray(weights, dtype=float)
    u = np.asarray(displacement, dtype=float).reshape(-1, 6)[nodes, :3]
    x = mesh.nodes[nodes]
    center = (w[:, None] * x).sum(axis=0) / w.sum()
    arm = x - center
    inertia = np.sum(w * np.sum(arm * arm, axis=1)) * np.eye(3) - np.einsum("i,ij,ik->jk", w, arm, arm)
    translation = (w[:, None] * u).sum(axis=0) / w.sum()
    rotation = np.linalg.solve(inertia, (w[:, None] * np.cross(arm, u)).sum(axis=0))
    return RigidMotion(center=center, translation=translation, rotation=rotation)
