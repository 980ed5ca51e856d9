"""The foam core: linear elastic tetrahedra (4- or 10-node) with scikit-fem bases.

scikit-fem supplies the element (``ElementTetP1``/``ElementTetP2``), the affine mapping, the
quadrature and the DOF numbering; the element matrices K_e = sum_q w_q B_q^T C B_q are formed with
one einsum over all elements, for any anisotropic 6x6 stiffness C, and scattered into a COO matrix.
For an isotropic C this is exactly scikit-fem's ``linear_elasticity`` form (checked in the tests).

Degrees of freedom: a scalar DOF s of the element (the mesh nodes first, then one per mesh edge for the
quadratic element, in scikit-fem's edge numbering) carries the three translations 3 s + [0, 1, 2].

The orthotropic core's material axes are 1 = span (+y), 2 = chord (+x), 3 = thickness (+z) of the foil
frame (an orthotropic solid is mirror-symmetric, so the frame's handedness does not matter).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from fem3d.mesh import FoilMesh
from fem3d.settings import SolidElement
from foiltools.arrays import FloatArray, IntArray
from hydrofoil import OrthotropicMaterial, rotated_stiffness

if TYPE_CHECKING:  # scikit-fem is imported where a space is built (no work at import)
    from skfem import CellBasis, MeshTet

__all__ = ["CORE_MATERIAL_AXES", "FoamSpace", "core_stiffness", "foam_body_force", "foam_space", "foam_stiffness"]


# Columns: the material axes 1, 2, 3 of the core in the foil frame.
CORE_MATERIAL_AXES = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class FoamSpace:
    """The finite element space of the foam.

    Attributes
    ----------
    mesh
        The foil mesh.
    element
        TET4 or TET10.
    skfem_mesh
        The scikit-fem ``MeshTet`` built on the mesh nodes and tetrahedra.
    basis
        The scalar scikit-fem basis (gradients, quadrature weights, DOF numbering).
    n_scalar_dofs
        Nodes (+ edges for TET10).
    edges : (n_edges, 2)
        End nodes of each mesh edge (scikit-fem numbering; the TET10 edge DOFs follow this order).
    """

    mesh: FoilMesh
    element: SolidElement
    skfem_mesh: MeshTet
    basis: CellBasis
    n_scalar_dofs: int
    edges: IntArray

    @property
    def n_dofs(self) -> int:
        """Translational DOFs of the foam, 3 per scalar DOF."""
        return 3 * self.n_scalar_dofs

    def dof_points(self) -> FloatArray:
        """Position (n_scalar_dofs, 3) of every scalar DOF (nodes, then edge midpoints for TET10), m."""
        nodes = self.mesh.nodes
        if self.element is SolidElement.TET4:
            return nodes
        return np.vstack([nodes, 0.5 * (nodes[self.edges[:, 0]] + nodes[self.edges[:, 1]])])


def foam_space(mesh: FoilMesh, element: SolidElement = SolidElement.TET4) -> FoamSpace:
    """Build the scikit-fem mesh and scalar basis of the foam."""
    from skfem import Basis, ElementTetP1, ElementTetP2, MeshTet

    skfem_mesh = MeshTet(np.ascontiguousarray(mesh.nodes.T), np.ascontiguousarray(mesh.tetrahedra.T))
    if element is SolidElement.TET4:
        basis = Basis(skfem_mesh, ElementTetP1(), intorder=1)
    else:
        basis = Basis(skfem_mesh, ElementTetP2(), intorder=2)  # grad(P2) is linear: order 2 is exact
    return FoamSpace(
        mesh=mesh,
        element=element,
        skfem_mesh=skfem_mesh,
        basis=basis,
        n_scalar_dofs=int(basis.N),
        edges=np.ascontiguousarray(skfem_mesh.edges.T).astype(np.int64),
    )


def core_stiffness(material: OrthotropicMaterial, axes: FloatArray = CORE_MATERIAL_AXES) -> FloatArray:
    """The core's 6x6 stiffness in the foil frame, Voigt order [11, 22, 33, 23, 13, 12], Pa."""
    return rotated_stiffness(material.stiffness_matrix(), axes)


def _strain_operator(space: FoamSpace) -> tuple[FloatArray, IntArray]:
    """B (n_el, n_qp, 6, 3 n_local) and the element DOFs (n_el, 3 n_local)."""
    basis = space.basis
    n_local = basis.element_dofs.shape[0]
    gradients = np.stack([basis.basis[a][0].grad for a in range(n_local)])  # (n_local, 3, n_el, n_qp)
    g = np.transpose(gradients, (2, 3, 0, 1))  # (n_el, n_qp, n_local, 3)
    n_el, n_qp = g.shape[:2]
    b = np.zeros((n_el, n_qp, 6, n_local, 3))
    b[..., 0, :, 0] = g[..., 0]
    b[..., 1, :, 1] = g[..., 1]
    b[..., 2, :, 2] = g[..., 2]
    b[..., 3, :, 1] = g[..., 2]
    b[..., 3, :, 2] = g[..., 1]
    b[..., 4, :, 0] = g[..., 2]
    b[..., 4, :, 2] = g[..., 0]
    b[..., 5, :, 0] = g[..., 1]
    b[..., 5, :, 1] = g[..., 0]
    dofs = (3 * basis.element_dofs.T[:, :, None] + np.arange(3)).reshape(n_el, 3 * n_local)
    return b.reshape(n_el, n_qp, 6, 3 * n_local), dofs


def foam_stiffness(space: FoamSpace, stiffness: FloatArray) -> sp.csr_matrix:
    """Stiffness matrix (3 N, 3 N) of the foam for a uniform 6x6 stiffness C (foil frame, Pa).

    Parameters
    ----------
    space
        The foam space.
    stiffness : (6, 6) or (n_el, 6, 6)
        Voigt stiffness [11, 22, 33, 23, 13, 12] with engineering shear strains, Pa.
    """
    b, dofs = _strain_operator(space)
    weights = np.asarray(space.basis.dx)  # (n_el, n_qp): quadrature weight x |det J|
    c = np.asarray(stiffness, dtype=float)
    n_el, n_qp, _, n_local = b.shape
    # K_e = sum_q w_q B_q^T C B_q as one batched matrix product over (element, quadrature point) rows
    cb = (c @ b) if c.ndim == 2 else np.einsum("eij,eqjb->eqib", c, b)
    weighted = (b * weights[:, :, None, None]).reshape(n_el, n_qp * 6, n_local)
    element_matrices = np.matmul(weighted.transpose(0, 2, 1), cb.reshape(n_el, n_qp * 6, n_local))
    n = space.n_dofs
    index_type = np.int32 if n < 2**31 - 1 else np.int64
    dofs = dofs.astype(index_type)
    rows = np.broadcast_to(dofs[:, :, None], element_matrices.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], element_matrices.shape).ravel()
    matrix = sp.coo_matrix((element_matrices.ravel(), (rows, cols)), shape=(n, n)).tocsr()
    matrix.sum_duplicates()
    return matrix


def foam_body_force(space: FoamSpace, force_density: FloatArray) -> FloatArray:
    """Consistent load vector (3 N,) of a uniform body force (N/m^3) over the foam."""
    basis = space.basis
    n_local = basis.element_dofs.shape[0]
    values = np.stack([np.asarray(basis.basis[a][0]) for a in range(n_local)])  # (n_local, n_el, n_qp)
    integrals = np.einsum("aeq,eq->ea", values, np.asarray(basis.dx))  # (n_el, n_local)
    scalar = np.bincount(basis.element_dofs.T.ravel(), integrals.ravel(), minlength=space.n_scalar_dofs)
    return (scalar[:, None] * np.asarray(force_density, dtype=float)[None, :]).ravel()
