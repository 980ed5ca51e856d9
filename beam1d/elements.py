"""Two-node Timoshenko elements with the full 6x6 section law, linear and geometrically exact.

Element law
-----------
Strains are sampled once, at the element midpoint (reduced integration: no shear locking). With
linear interpolation the stress resultants of the exact solution of a uniform, unloaded element
vary as F(s) = F and M(s) = M_mid - (s - L/2) t x F, so its complementary energy equals the midpoint
energy with the section compliance S replaced by

    S' = S + (L^2 / 12) [[ hat(t)^T S_MM hat(t), 0 ], [0, 0]]

(hat(t) the cross-product matrix of the beam axis, S_MM the moment block of S). The generalised
deformation conjugate to the midpoint resultants is L times the midpoint strain, so with S' the
reduced-integration element **is** the exact (flexibility-based) element of a uniform beam with any
coupled 6x6 section law: nodal values are exact under nodal loads. For an isotropic section it is the
exact Timoshenko beam element (Przemieniecki, Theory of Matrix Structural Analysis, 1968, §5.6; the
interdependent-interpolation element of Reddy, CMAME 149, 1997) and the correction is MacNeal's
residual bending flexibility (Comput. Struct. 8, 1978); it removes the PL^3/(12 EI N^2) error of the
plain reduced-integration element.

Geometrically exact element (Simo & Vu-Quoc, CMAME 58, 1986)
-------------------------------------------------------------
Nodes carry positions x_a and rotation matrices R_a (from the reference to the current orientation).
The rotation field is the geodesic between the nodes (Crisfield & Jelenic, Proc. R. Soc. A 455, 1999),
which keeps the element objective and path-independent: with phi = log(R1^T R2),

    Lambda_mid = R1 exp(phi / 2) E,   Gamma = Lambda_mid^T (x2 - x1) / L - e_y,   K = E^T phi / L

(E the section frame, e_y the beam axis in it). Gamma and K are the material strains; the element
energy is (L/2) [Gamma; K]^T C' [Gamma; K] with C' = S'^-1. Its variation under spatial spins
(dR_a = hat(d theta_a) R_a) gives the internal forces of `internal_forces`; the tangent is the
complex-step derivative of those forces (exact to round-off, see `beam1d.rotations`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse
from numpy.typing import NDArray

from beam1d.model import DOFS_PER_NODE, BeamModel
from beam1d.rotations import exp_map, hat, left_jacobian, left_jacobian_inverse, log_map
from foiltools.arrays import FloatArray

__all__ = [
    "ELEMENT_DOFS",
    "assemble_matrix",
    "assemble_vector",
    "chain_positions",
    "element_constitutive",
    "element_strains",
    "internal_forces",
    "linear_element_stiffness",
    "linear_stiffness",
    "linear_strain_matrix",
    "tangent_stiffness",
    "to_frame_order",
    "to_section_order",
]


ELEMENT_DOFS = 2 * DOFS_PER_NODE
_COMPLEX_STEP = 1e-30
# section order [y, x, z] of SectionProperties <-> frame order [x, y, z]
_SECTION_ORDER = np.array([1, 0, 2, 4, 3, 5])


def to_frame_order(matrix: FloatArray) -> FloatArray:
    """Permute (..., 6, 6) section-order matrices to frame order [Fx, Fy, Fz, Mx, My, Mz]."""
    inverse = np.argsort(_SECTION_ORDER)
    return matrix[..., inverse[:, None], inverse[None, :]]


def to_section_order(vectors: FloatArray) -> FloatArray:
    """Permute (..., 6) frame-order vectors to the section order [y, x, z, y, x, z]."""
    return vectors[..., _SECTION_ORDER]


def element_constitutive(model: BeamModel) -> FloatArray:
    """Element stiffness laws C' (n_elements, 6, 6) in frame order, with the exact-element correction."""
    compliance = to_frame_order(model.compliance)
    axis = hat(np.array([0.0, 1.0, 0.0]))
    moment_block = compliance[:, 3:, 3:]
    correction = np.einsum("ji,ejk,kl->eil", axis, moment_block, axis)
    corrected = compliance.copy()
    corrected[:, :3, :3] += (model.lengths**2 / 12.0)[:, None, None] * correction
    corrected = 0.5 * (corrected + np.swapaxes(corrected, 1, 2))
    return np.asarray(np.linalg.inv(corrected), dtype=np.float64)


def linear_strain_matrix(model: BeamModel) -> FloatArray:
    """B (n_elements, 6, 12): frame-order midpoint strains of the linear element from its 12 DOFs."""
    n = model.n_elements
    lengths = model.lengths[:, None, None]
    frames_t = np.swapaxes(model.frames, 1, 2)
    t_cross = hat(model.tangents)
    b = np.zeros((n, 6, ELEMENT_DOFS))
    identity = np.broadcast_to(np.eye(3), (n, 3, 3))
    # gamma = (u2 - u1)/L + t x (theta1 + theta2)/2 ; kappa = (theta2 - theta1)/L (global components)
    b[:, :3, 0:3] = -identity / lengths
    b[:, :3, 6:9] = identity / lengths
    b[:, :3, 3:6] = 0.5 * t_cross
    b[:, :3, 9:12] = 0.5 * t_cross
    b[:, 3:, 3:6] = -identity / lengths
    b[:, 3:, 9:12] = identity / lengths
    b[:, :3] = frames_t @ b[:, :3]
    b[:, 3:] = frames_t @ b[:, 3:]
    return b


def linear_element_stiffness(model: BeamModel, constitutive: FloatArray | None = None) -> FloatArray:
    """Element stiffness matrices (n_elements, 12, 12), global components, DOFs of nodes e and e + 1."""
    c = element_constitutive(model) if constitutive is None else constitutive
    b = linear_strain_matrix(model)
    return np.einsum("e,eai,eab,ebj->eij", model.lengths, b, c, b)


def _element_index(n_elements: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    local = np.arange(ELEMENT_DOFS)
    dofs = DOFS_PER_NODE * np.arange(n_elements)[:, None] + local[None, :]
    rows = np.broadcast_to(dofs[:, :, None], (n_elements, ELEMENT_DOFS, ELEMENT_DOFS))
    columns = np.broadcast_to(dofs[:, None, :], (n_elements, ELEMENT_DOFS, ELEMENT_DOFS))
    return rows.ravel(), columns.ravel()


def assemble_matrix(model: BeamModel, element_matrices: FloatArray) -> scipy.sparse.csr_matrix:
    """Assemble (n_elements, 12, 12) element matrices into a sparse (n_dofs, n_dofs) matrix."""
    rows, columns = _element_index(model.n_elements)
    return scipy.sparse.coo_matrix(
        (element_matrices.ravel(), (rows, columns)), shape=(model.n_dofs, model.n_dofs)
    ).tocsr()


def assemble_vector(model: BeamModel, element_vectors: FloatArray) -> FloatArray:
    """Assemble (n_elements, 12) element vectors into an (n_nodes, 6) nodal array."""
    result = np.zeros((model.n_nodes, DOFS_PER_NODE), dtype=element_vectors.dtype)
    result[:-1] += element_vectors[:, :DOFS_PER_NODE]
    result[1:] += element_vectors[:, DOFS_PER_NODE:]
    return result


def linear_stiffness(model: BeamModel, *, free_only: bool = False) -> scipy.sparse.csr_matrix:
    """The assembled linear stiffness, (n_dofs, n_dofs) or, with ``free_only``, restricted to
    `BeamModel.free_dofs` (the clamped root's six DOFs removed), DOF order of `beam1d.model`.
    """
    matrix = assemble_matrix(model, linear_element_stiffness(model))
    if free_only:
        free = model.free_dofs
        return matrix[free][:, free].tocsr()
    return matrix


def _pair_strains(
    model: BeamModel, x1: NDArray, x2: NDArray, r1: NDArray, r2: NDArray
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Material strains (..., n_elements, 6) of element node pairs and the kinematics the forces need.

    x1, x2 (..., n_elements, 3) and r1, r2 (..., n_elements, 3, 3) are the positions and rotations of
    each element's first and second node.
    """
    phi = log_map(np.swapaxes(r1, -1, -2) @ r2)  # relative rotation, node-1 body components
    triad = r1 @ exp_map(0.5 * phi) @ model.frames  # material triad at the midpoint
    chord = x2 - x1
    lengths = model.lengths[:, None]
    gamma = np.einsum("...ji,...j->...i", triad, chord) / lengths - np.array([0.0, 1.0, 0.0])
    kappa = np.einsum("eji,...ej->...ei", model.frames, phi) / lengths
    return np.concatenate([gamma, kappa], axis=-1), phi, triad, chord


def _pair_forces(
    model: BeamModel, x1: NDArray, x2: NDArray, r1: NDArray, r2: NDArray, constitutive: FloatArray
) -> tuple[NDArray, NDArray]:
    """Internal forces (..., n_elements, 12) and midpoint resultants (..., n_elements, 6) of node pairs."""
    strains, phi, triad, chord = _pair_strains(model, x1, x2, r1, r2)
    resultants = np.einsum("eij,...ej->...ei", constitutive, strains)
    force = np.einsum("...ij,...j->...i", triad, resultants[..., :3])  # spatial shear/axial force n
    moment_arm = np.cross(force, chord)  # g = n x (x2 - x1)
    pulled = np.einsum("...ji,...j->...i", r1, moment_arm)  # R1^T g
    inner = np.einsum("eij,...ej->...ei", model.frames, resultants[..., 3:]) + 0.5 * np.einsum(
        "...ji,...j->...i", left_jacobian(0.5 * phi), pulled
    )
    h = np.einsum("...ij,...kj,...k->...i", r1, left_jacobian_inverse(phi), inner)  # R1 J(phi)^-T inner
    return np.concatenate([-force, moment_arm - h, force, h], axis=-1), resultants


def chain_positions(model: BeamModel, rotations: FloatArray, axial_shear_strains: FloatArray) -> FloatArray:
    """Node positions (n_nodes, 3) of the chain from the clamped root with given rotations and Gamma.

    Element chords are L Lambda_mid (Gamma + e_y), summed from node 0: the positions that give the
    elements the material axial and shear strains ``axial_shear_strains`` (n_elements, 3) under the
    nodal ``rotations`` (n_nodes, 3, 3).
    """
    r1, r2 = rotations[:-1], rotations[1:]
    phi = log_map(np.swapaxes(r1, -1, -2) @ r2)
    triad = r1 @ exp_map(0.5 * phi) @ model.frames
    chords = model.lengths[:, None] * np.einsum("eij,ej->ei", triad, axial_shear_strains + np.array([0.0, 1.0, 0.0]))
    return model.nodes[0] + np.concatenate([np.zeros((1, 3)), np.cumsum(chords, axis=0)])


def element_strains(model: BeamModel, positions: FloatArray, rotations: FloatArray) -> FloatArray:
    """Midpoint material strains (n_elements, 6), frame order, of a configuration.

    Parameters
    ----------
    positions : (n_nodes, 3)
        Current node positions, m.
    rotations : (n_nodes, 3, 3)
        Current nodal rotations (reference to current).
    """
    return _pair_strains(model, positions[:-1], positions[1:], rotations[:-1], rotations[1:])[0]


def internal_forces(
    model: BeamModel, positions: FloatArray, rotations: FloatArray, constitutive: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Element internal forces (n_elements, 12) conjugate to nodal translations and spatial spins.

    The first variation of the element energy under dx_a and d R_a = hat(d theta_a) R_a:
    with n = Lambda_mid N (spatial force), g = n x (x2 - x1) and
    h = R1 J(phi)^-T [E M + J(phi/2)^T R1^T g / 2], the forces are [-n, g - h, n, h]. They balance
    exactly (sum of forces and of moments about any point vanish) in every configuration.

    Returns
    -------
    forces : (n_elements, 12)
    resultants : (n_elements, 6)
        Midpoint resultants [N; M] in the material frame, frame order.
    """
    return _pair_forces(model, positions[:-1], positions[1:], rotations[:-1], rotations[1:], constitutive)


def tangent_stiffness(
    model: BeamModel, positions: FloatArray, rotations: FloatArray, constitutive: FloatArray
) -> FloatArray:
    """Element tangent matrices (n_elements, 12, 12): derivative of `internal_forces` by complex step.

    Column j perturbs element DOF j: a translation by i*h, or a spatial spin (I + i*h hat(e_k)) R_a.
    The imaginary part of the forces divided by h is exact to round-off (no subtractive cancellation).
    The forces depend on the node positions through x2 - x1 only, so nine evaluations suffice.
    """
    n = model.n_elements
    step = _COMPLEX_STEP
    # 9 perturbations: the forces depend on x2 - x1 only, so the node-1 translation columns are the
    # negatives of the node-2 ones; then 3 spins of node 1 and 3 of node 2
    x1 = np.broadcast_to(positions[:-1], (9, n, 3)).astype(complex)
    x2 = np.broadcast_to(positions[1:], (9, n, 3)).astype(complex)
    r1 = np.broadcast_to(rotations[:-1], (9, n, 3, 3)).astype(complex)
    r2 = np.broadcast_to(rotations[1:], (9, n, 3, 3)).astype(complex)
    spins = np.eye(3) + 1j * step * hat(np.eye(3))  # (3, 3, 3): I + i h hat(e_k)
    for k in range(3):
        x2[k, :, k] += 1j * step
        r1[3 + k] = spins[k] @ r1[3 + k]
        r2[6 + k] = spins[k] @ r2[6 + k]
    forces, _ = _pair_forces(model, x1, x2, r1, r2, constitutive)
    columns = np.imag(forces) / step  # (9, n_elements, 12)
    translation = columns[0:3]
    ordered = np.concatenate([-translation, columns[3:6], translation, columns[6:9]])
    return np.moveaxis(ordered, 0, -1)
