"""Rigid links by transformation: some nodes follow the rigid motion of a master point.

x = T x_r with x_r the kept DOFs plus the master's six DOFs [u_m, theta_m]; a linked node moves by
u_i = u_m + theta_m x (x_i - x_m) (and, if asked, rotates with theta_i = theta_m). The reduced system
K_r = T^T K T, f_r = T^T f stays symmetric positive definite (the tie by transformation; never
skfem.utils.mpc, which drops the slave equations). Used to load a section "rigidly" (a tip diaphragm,
the `tip-force:FZ@XC` named load of docs/conventions.md) without the local distortion of point loads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from fem3d.shells.mesh import DOFS_PER_NODE, ShellMesh
from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError

__all__ = ["RigidLink", "rigid_link"]


@dataclass(frozen=True)
class RigidLink:
    """The transformation x = T x_r of a rigid link.

    Attributes
    ----------
    transformation : (N, N_r) sparse
        T.
    reduced_index : (N,)
        Position in x_r of each full DOF that is kept, -1 for the linked (eliminated) DOFs.
    master_dofs : (6,)
        Positions in x_r of the master's [ux, uy, uz, rx, ry, rz].
    master_point : (3,)
        The master point, m.
    """

    transformation: sp.csr_matrix
    reduced_index: IntArray
    master_dofs: IntArray
    master_point: FloatArray

    def reduce(self, matrix: sp.spmatrix, load: ArrayLike) -> tuple[sp.csr_matrix, FloatArray]:
        """K_r = T^T K T and f_r = T^T f."""
        t = self.transformation
        return (t.T @ sp.csr_matrix(matrix) @ t).tocsr(), t.T @ np.asarray(load, dtype=float)

    def reduced_dofs(self, dofs: ArrayLike) -> IntArray:
        """Positions in x_r of kept full DOFs (e.g. supports); raises for a linked DOF."""
        positions = self.reduced_index[np.asarray(dofs, dtype=np.int64)]
        if np.any(positions < 0):
            raise InputError("dofs", "a prescribed DOF belongs to a linked node; prescribe the master instead")
        return positions

    def expand(self, reduced: ArrayLike) -> FloatArray:
        """X = T x_r."""
        return self.transformation @ np.asarray(reduced, dtype=float)


def rigid_link(mesh: ShellMesh, nodes: ArrayLike, master_point: ArrayLike, *, rotations: bool = False) -> RigidLink:
    """Link the translations (and optionally the rotations) of ``nodes`` to a master point.

    Parameters
    ----------
    mesh
        The shell mesh (for coordinates and DOF count).
    nodes : (k,)
        Linked nodes.
    master_point : (3,)
        Where the master sits (loads on the master act there), m.
    rotations
        Also set the linked nodes' rotations to the master's (a fully rigid link). By default only the
        translations follow, so the shell may still bend locally along the linked edge.
    """
    nodes = np.unique(np.asarray(nodes, dtype=np.int64))
    if nodes.size == 0 or nodes.min() < 0 or nodes.max() >= mesh.n_nodes:
        raise InputError("nodes", f"expected node indices in [0, {mesh.n_nodes - 1}]")
    master = np.asarray(master_point, dtype=float).reshape(3)
    components = np.arange(6 if rotations else 3)
    linked = (DOFS_PER_NODE * nodes[:, None] + components).ravel()
    keep = np.ones(mesh.n_dofs, dtype=bool)
    keep[linked] = False
    kept = np.flatnonzero(keep)
    reduced_index = np.full(mesh.n_dofs, -1, dtype=np.int64)
    reduced_index[kept] = np.arange(len(kept))
    first = len(kept)
    arm = mesh.nodes[nodes] - master
    rows, cols, values = [kept], [np.arange(len(kept))], [np.ones(len(kept))]
    ones = np.ones(len(nodes))
    for c in range(3):  # u_i = u_m + theta_m x arm
        rows.append(DOFS_PER_NODE * nodes + c)
        cols.append(np.full(len(nodes), first + c))
        values.append(ones)
    cross = ((0, 1, 2, 1.0), (0, 2, 1, -1.0), (1, 2, 0, 1.0), (1, 0, 2, -1.0), (2, 0, 1, 1.0), (2, 1, 0, -1.0))
    for component, rotation, lever, sign in cross:  # (theta x r)_c = sum sign theta_rotation r_lever
        rows.append(DOFS_PER_NODE * nodes + component)
        cols.append(np.full(len(nodes), first + 3 + rotation))
        values.append(sign * arm[:, lever])
    if rotations:
        for c in range(3):
            rows.append(DOFS_PER_NODE * nodes + 3 + c)
            cols.append(np.full(len(nodes), first + 3 + c))
            values.append(ones)
    transformation = sp.csr_matrix(
        (np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))), shape=(mesh.n_dofs, first + 6)
    )
    return RigidLink(transformation, reduced_index, first + np.arange(6), master)
