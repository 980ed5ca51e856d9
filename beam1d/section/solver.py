"""Warping analysis of a cross-section mesh: the 6x6 Timoshenko compliance (Giavotto et al. 1983).

Formulation (the BECAS/GXBeam form, with the GXBeam corrections of the BECAS guide's signs). The
solver works internally in the BECAS frame, which keeps the right-handed global frame and only
relabels its axes: section coordinates (X, Y) = (our z, our x), beam axis Z = our y. Each node carries
three warping displacements u = (u_X, u_Y, u_Z); the strains, in the order
[e_XX, e_YY, g_XY, g_XZ, g_YZ, e_ZZ], are

    eps = B u + S_N u' + S_Z psi,     psi = [g_X, g_Y, e_Z, k_X, k_Y, k_Z]   (generalised strains)

with B the in-plane derivatives of the shape functions, S_N the shape functions in the three
out-of-plane rows and S_Z = [[0 ...], row g_XZ: (1, 0, 0, 0, 0, -Y), row g_YZ: (0, 1, 0, 0, 0, X),
row e_ZZ: (0, 0, 1, Y, -X, 0)]. With Q the element stiffness in that strain order, the element
matrices are E = int B'QB, C = int B'QS_N, R = int B'QS_Z, M = int S_N'QS_N, L = int S_N'QS_Z,
A = int S_Z'QS_Z. The Saint-Venant solution u = X theta, psi = Y theta for stress resultants theta
that vary linearly along the beam (theta' = T theta, T^2 = 0) satisfies

    [[E, R, D], [R', A, 0], [D', 0, 0]] [dX; dY; l] = [0; T; 0]
    [[E, R, D], [R', A, 0], [D', 0, 0]] [X;  Y;  l] = [(C' - C) dX + L dY; I - L' dX; 0]

where D (n_dofs x 6) removes the six rigid-body modes of the warping field (sum u_X, sum u_Y,
sum u_Z, sum Y u_Z, -sum X u_Z, sum (X u_Y - Y u_X) = 0) and T has T[k_X, g_Y] = 1,
T[k_Y, g_X] = -1 (beam equilibrium M' + e_Z x F = 0). The compliance is the strain energy of the
solution, F = [X; dX; Y]' [[E, C, R], [C', M, L], [R', L', A]] [X; dX; Y] (symmetrised).

Numerics: lengths are scaled by the section size and moduli by the largest element modulus before
assembly (the constraint rows are scaled to the mean diagonal of E), so the saddle-point system is
well conditioned; the sparse part [[E, D], [D', 0]] is factorized once (SuperLU) and the six dense
columns of R are handled by a 6x6 Schur complement. Element matrices are computed for all elements of a
group at once (einsum over (elements, Gauss points)) and assembled as COO triplets.

The result is mapped back to the section order of `beam1d.section.properties` ([y, x, z]
components): our index k is BECAS index [2, 1, 0, 5, 4, 3][k].

References
----------
V. Giavotto, M. Borri, P. Mantegazza, G. Ghiringhelli, V. Carmaschi, G. C. Maffioli, F. Mussi,
"Anisotropic beam theory and applications", Computers & Structures 16 (1983) 403-413.
J. P. Blasques, "User's manual for BECAS", Risø-R-1785(EN), DTU, 2012 (§3).
GXBeam.jl, src/section.jl (byuflowlab): the corrected right-hand side (C' - C) dX + L dY, I - L' dX.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse
import scipy.sparse.linalg as sparse_linalg
from numpy.typing import NDArray

from beam1d.section.mesh import ElementKind, SectionMesh, mesh_quality_errors
from beam1d.section.properties import SectionProperties
from foiltools.arrays import FloatArray
from foiltools.errors import InputError

__all__ = [
    "BECAS_ORDER",
    "WarpingSolver",
    "WarpingSystem",
    "analyze_mesh",
    "assemble_warping_system",
    "becas_stiffness_order",
]


#: our section order [F1..M3] = [Fy, Fx, Fz, My, Mx, Mz] as indices of the BECAS order
#: [F_X, F_Y, F_Z, M_X, M_Y, M_Z] with (X, Y, Z) = (z, x, y); the permutation is its own inverse.
BECAS_ORDER = np.array([2, 1, 0, 5, 4, 3])

# global Voigt [xx, yy, zz, yz, xz, xy] -> BECAS internal strain order [XX, YY, XY, XZ, YZ, ZZ]
# with X = z, Y = x, Z = y: XX = zz, YY = xx, XY = zx, XZ = zy, YZ = xy, ZZ = yy.
_GLOBAL_TO_INTERNAL = np.array([2, 0, 4, 3, 5, 1])


def becas_stiffness_order(matrix: FloatArray) -> FloatArray:
    """Re-order a 6x6 matrix between our section order and the BECAS order (the map is an involution)."""
    return np.asarray(matrix)[np.ix_(BECAS_ORDER, BECAS_ORDER)]


def _reference_element(kind: ElementKind) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Shape functions (n_gauss, n_nodes), their derivatives (n_gauss, 2, n_nodes) and weights (n_gauss,)."""
    if kind is ElementKind.QUAD4:
        g = 1.0 / np.sqrt(3.0)
        xi = np.array([-g, g, g, -g])
        eta = np.array([-g, -g, g, g])
        weights = np.ones(4)
        corner_xi = np.array([-1.0, 1.0, 1.0, -1.0])
        corner_eta = np.array([-1.0, -1.0, 1.0, 1.0])
        shape = 0.25 * (1 + xi[:, None] * corner_xi) * (1 + eta[:, None] * corner_eta)
        d_xi = 0.25 * corner_xi * (1 + eta[:, None] * corner_eta)
        d_eta = 0.25 * corner_eta * (1 + xi[:, None] * corner_xi)
        return shape, np.stack([d_xi, d_eta], axis=1), weights
    # linear triangle, 3-point rule of degree 2 (S_Z is linear in the coordinates, A and M are quadratic)
    xi = np.array([1 / 6, 2 / 3, 1 / 6])
    eta = np.array([1 / 6, 1 / 6, 2 / 3])
    shape = np.column_stack([1 - xi - eta, xi, eta])
    derivative = np.broadcast_to(np.array([[-1.0, 1.0, 0.0], [-1.0, 0.0, 1.0]]), (3, 2, 3)).copy()
    return shape, derivative, np.full(3, 1.0 / 6.0)


class _Assembly:
    """Global matrices E, C, M (sparse), R, L (dense columns), A (6x6) and the mass integrals."""

    def __init__(self, n_dofs: int) -> None:
        self.n_dofs = n_dofs
        self.rows: list[NDArray[np.int64]] = []
        self.cols: list[NDArray[np.int64]] = []
        self.e_values: list[FloatArray] = []
        self.c_values: list[FloatArray] = []
        self.m_values: list[FloatArray] = []
        self.r = np.zeros((n_dofs, 6))
        self.l = np.zeros((n_dofs, 6))
        self.a = np.zeros((6, 6))

    def add_group(self, coordinates: FloatArray, connectivity: NDArray[np.int64], q: FloatArray, kind: ElementKind):
        """Integrate and scatter one element group (coordinates (n_e, n_n, 2) in scaled units)."""
        shape, derivative, weights = _reference_element(kind)
        n_elements, n_nodes = connectivity.shape
        n_local = 3 * n_nodes
        e_el = np.zeros((n_elements, n_local, n_local))
        c_el = np.zeros_like(e_el)
        m_el = np.zeros_like(e_el)
        r_el = np.zeros((n_elements, n_local, 6))
        l_el = np.zeros_like(r_el)
        a_el = np.zeros((6, 6))
        for g, weight in enumerate(weights):
            jacobian = np.einsum("an,enb->eab", derivative[g], coordinates)  # J[a, b] = dX_b / dxi_a
            determinant = jacobian[:, 0, 0] * jacobian[:, 1, 1] - jacobian[:, 0, 1] * jacobian[:, 1, 0]
            inverse = np.empty_like(jacobian)
            inverse[:, 0, 0] = jacobian[:, 1, 1]
            inverse[:, 1, 1] = jacobian[:, 0, 0]
            inverse[:, 0, 1] = -jacobian[:, 0, 1]
            inverse[:, 1, 0] = -jacobian[:, 1, 0]
            inverse /= determinant[:, None, None]
            gradient = np.einsum("eba,an->ebn", inverse, derivative[g])  # dN/dX_b
            dx, dy = gradient[:, 0, :], gradient[:, 1, :]
            b = np.zeros((n_elements, 6, n_local))
            b[:, 0, 0::3] = dx
            b[:, 1, 1::3] = dy
            b[:, 2, 0::3] = dy
            b[:, 2, 1::3] = dx
            b[:, 3, 2::3] = dx
            b[:, 4, 2::3] = dy
            s_n = np.zeros((6, n_local))
            s_n[3, 0::3] = shape[g]
            s_n[4, 1::3] = shape[g]
            s_n[5, 2::3] = shape[g]
            point = np.einsum("n,enb->eb", shape[g], coordinates)
            s_z = np.zeros((n_elements, 6, 6))
            s_z[:, 3, 0] = 1.0
            s_z[:, 3, 5] = -point[:, 1]
            s_z[:, 4, 1] = 1.0
            s_z[:, 4, 5] = point[:, 0]
            s_z[:, 5, 2] = 1.0
            s_z[:, 5, 3] = point[:, 1]
            s_z[:, 5, 4] = -point[:, 0]
            w = (weight * np.abs(determinant))[:, None, None]
            b_transposed = b.transpose(0, 2, 1)
            qs_n = q @ s_n
            qs_z = q @ s_z
            e_el += w * (b_transposed @ (q @ b))
            c_el += w * (b_transposed @ qs_n)
            r_el += w * (b_transposed @ qs_z)
            m_el += w * (s_n.T @ qs_n)
            l_el += w * (s_n.T @ qs_z)
            a_el += np.sum(w * (s_z.transpose(0, 2, 1) @ qs_z), axis=0)
        dofs = (3 * connectivity[:, :, None] + np.arange(3)).reshape(n_elements, n_local)
        self.rows.append(np.broadcast_to(dofs[:, :, None], e_el.shape).ravel())
        self.cols.append(np.broadcast_to(dofs[:, None, :], e_el.shape).ravel())
        self.e_values.append(e_el.ravel())
        self.c_values.append(c_el.ravel())
        self.m_values.append(m_el.ravel())
        for target, values in ((self.r, r_el), (self.l, l_el)):
            for k in range(6):
                target[:, k] += np.bincount(dofs.ravel(), weights=values[:, :, k].ravel(), minlength=self.n_dofs)
        self.a += a_el

    def sparse_matrices(self) -> tuple[sparse.csc_matrix, sparse.csc_matrix, sparse.csc_matrix]:
        rows, cols = np.concatenate(self.rows), np.concatenate(self.cols)
        shape = (self.n_dofs, self.n_dofs)
        return tuple(
            sparse.coo_matrix((np.concatenate(values), (rows, cols)), shape=shape).tocsc()
            for values in (self.e_values, self.c_values, self.m_values)
        )


def _mass_properties(mesh: SectionMesh) -> tuple[float, FloatArray, FloatArray, float]:
    """Mass per length, mass center (x, z), moments [I_xx, I_zz, I_xz] about it, and the area."""
    mass = 0.0
    first = np.zeros(2)
    second = np.zeros(3)  # int rho z^2, int rho x^2, int rho x z about the origin
    area = 0.0
    for group in mesh.groups:
        shape, derivative, weights = _reference_element(group.kind)
        coordinates = mesh.nodes[group.connectivity]
        for g, weight in enumerate(weights):
            jacobian = np.einsum("an,enb->eab", derivative[g], coordinates)
            w = weight * np.abs(jacobian[:, 0, 0] * jacobian[:, 1, 1] - jacobian[:, 0, 1] * jacobian[:, 1, 0])
            point = np.einsum("n,enb->eb", shape[g], coordinates)
            rho_w = group.density * w
            area += w.sum()
            mass += rho_w.sum()
            first += rho_w @ point
            second += rho_w @ np.column_stack([point[:, 1] ** 2, point[:, 0] ** 2, point[:, 0] * point[:, 1]])
    if mass <= 0.0:
        return 0.0, np.full(2, np.nan), np.full(3, np.nan), float(area)
    center = first / mass
    moments = second - mass * np.array([center[1] ** 2, center[0] ** 2, center[0] * center[1]])
    return float(mass), center, moments, float(area)


@dataclass(frozen=True)
class WarpingSystem:
    """The assembled warping equations of a section mesh, in scaled units (module docstring).

    Lengths are divided by ``length`` (the mesh extent) and stiffnesses by ``modulus`` (the largest
    element modulus). ``coordinates`` (n_nodes, 2) are the scaled BECAS (X, Y) = (z, x) of the nodes;
    each node carries the warping DOFs (u_X, u_Y, u_Z) at 3 * node + (0, 1, 2).
    """

    e: sparse.csc_matrix
    c: sparse.csc_matrix
    m: sparse.csc_matrix
    r: FloatArray
    l: FloatArray
    a: FloatArray
    coordinates: FloatArray
    length: float
    modulus: float

    @property
    def n_dofs(self) -> int:
        """Three warping displacements per node."""
        return self.e.shape[0]

    def rigid_modes(self) -> FloatArray:
        """The six rigid motions of the section (n_dofs, 6) for [U_X, U_Y, U_Z, phi_X, phi_Y, phi_Z].

        Column k is the nodal displacement field of a unit translation or rotation about the scaled
        origin: u_X = U_X - phi_Z Y, u_Y = U_Y + phi_Z X, u_Z = U_Z + phi_X Y - phi_Y X.
        """
        node_x, node_y = self.coordinates[:, 0], self.coordinates[:, 1]
        modes = np.zeros((self.n_dofs, 6))
        modes[0::3, 0] = 1.0
        modes[1::3, 1] = 1.0
        modes[2::3, 2] = 1.0
        modes[2::3, 3] = node_y
        modes[2::3, 4] = -node_x
        modes[0::3, 5] = -node_y
        modes[1::3, 5] = node_x
        return modes


def assemble_warping_system(mesh: SectionMesh) -> WarpingSystem:
    """Assemble E, C, M, R, L, A of a section mesh in scaled units (batched over each element group)."""
    length = float(np.ptp(mesh.nodes, axis=0).max())
    coordinates = mesh.nodes[:, ::-1] / length
    modulus = max(float(np.abs(np.diagonal(group.stiffness, axis1=1, axis2=2)).max()) for group in mesh.groups)
    assembly = _Assembly(3 * mesh.n_nodes)
    for group in mesh.groups:
        q = group.stiffness[:, _GLOBAL_TO_INTERNAL][:, :, _GLOBAL_TO_INTERNAL] / modulus
        assembly.add_group(coordinates[group.connectivity], group.connectivity, q, group.kind)
    e, c, m = assembly.sparse_matrices()
    return WarpingSystem(e, c, m, assembly.r, assembly.l, assembly.a, coordinates, length, modulus)


class WarpingSolver:
    """The factorized saddle-point system [[E, D], [D', 0]] of a `WarpingSystem` and its solutions."""

    def __init__(self, system: WarpingSystem) -> None:
        self.system = system
        # rigid-mode constraints, scaled to the stiffness so the saddle-point system stays balanced
        constraint_scale = float(np.mean(np.abs(system.e.diagonal())))
        d = sparse.csc_matrix(constraint_scale * system.rigid_modes())
        saddle = sparse.bmat([[system.e, d], [d.T, None]], format="csc")
        try:
            # symmetric mode: diagonal pivots in a fill-reducing symmetric order, which puts the dense
            # constraint rows last (off-diagonal pivoting would destroy the ordering, 50x the fill)
            self._factor = sparse_linalg.splu(
                saddle, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
            )
        except RuntimeError as error:  # exactly singular: a mechanism the checks did not catch
            raise InputError("section mesh", f"the warping system is singular ({error}); check the mesh") from None

    def _solve(self, rhs: FloatArray) -> FloatArray:
        padded = np.vstack([rhs, np.zeros((6, rhs.shape[1]))])
        return self._factor.solve(padded)[: self.system.n_dofs]

    def saint_venant(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """X (n_dofs, 6), dX (n_dofs, 6) and Y (6, 6): warping and strains per unit scaled resultant."""
        system = self.system
        c, r, l, a = system.c, system.r, system.l, system.a
        z_columns = self._solve(r)  # K0^-1 [R; 0]
        schur = a - r.T @ z_columns
        tangent = np.zeros((6, 6))
        tangent[3, 1] = 1.0  # M_X' = F_Y
        tangent[4, 0] = -1.0  # M_Y' = -F_X
        d_y = np.linalg.solve(schur, tangent)
        d_x = -z_columns @ d_y
        rhs_u = (c.T @ d_x - c @ d_x) + l @ d_y
        w1 = self._solve(rhs_u)
        y = np.asarray(np.linalg.solve(schur, np.eye(6) - l.T @ d_x - r.T @ w1), dtype=np.float64)
        x = w1 - z_columns @ y
        return x, d_x, y


def analyze_mesh(mesh: SectionMesh, check: bool = True) -> SectionProperties:
    """The 6x6 compliance, centers and mass of a meshed section.

    Parameters
    ----------
    mesh
        Nodes (x, z) in m and elements with their global-frame stiffness (see `SectionMesh`).
    check
        Refuse meshes with orphan or duplicate nodes or inverted elements (`mesh_quality_errors`).

    Returns
    -------
    SectionProperties
        Compliance about the section origin in the section order [F1, F2, F3, M1, M2, M3] (global
        [y, x, z] components), mass per length, mass center and moments, area; ``info`` holds the mesh
        size and the time spent in each step.

    Raises
    ------
    InputError
        When the mesh is unusable (the message lists the problems).
    """
    start = time.perf_counter()
    if check:
        problems = mesh_quality_errors(mesh)
        if problems:
            raise InputError("section mesh", "; ".join(problems))
    system = assemble_warping_system(mesh)
    assembled = time.perf_counter()
    solver = WarpingSolver(system)
    factorized = time.perf_counter()
    x, d_x, y = solver.saint_venant()
    e, c, m, r, l, a = system.e, system.c, system.m, system.r, system.l, system.a
    ex, cdx = e @ x, c @ d_x
    compliance = (
        x.T @ ex
        + x.T @ cdx
        + cdx.T @ x
        + x.T @ r @ y
        + y.T @ r.T @ x
        + d_x.T @ (m @ d_x)
        + d_x.T @ l @ y
        + y.T @ l.T @ d_x
        + y.T @ a @ y
    )
    compliance = 0.5 * (compliance + compliance.T)
    solved = time.perf_counter()
    length, modulus = system.length, system.modulus
    n_dofs = system.n_dofs

    # back to physical units: strains are dimensionless, curvatures 1/length; forces modulus length^2
    scale = np.array([1.0, 1.0, 1.0, 1.0 / length, 1.0 / length, 1.0 / length]) / length
    compliance = compliance * np.outer(scale, scale) / modulus
    compliance = becas_stiffness_order(compliance)
    strain_map = becas_stiffness_order(y * np.outer(scale, scale) / modulus)
    mass, mass_center, moments, area = _mass_properties(mesh)
    info = {
        "n_nodes": mesh.n_nodes,
        "n_dofs": n_dofs,
        "n_elements": mesh.n_elements,
        "elements": {group.kind.value: len(group) for group in mesh.groups},
        "time_s": {
            "assemble": assembled - start,
            "factorize": factorized - assembled,
            "solve": solved - factorized,
            "analysis": time.perf_counter() - start,
        },
        "mesh": dict(mesh.info),
    }
    return SectionProperties(
        compliance=compliance,
        mass_per_length=mass,
        mass_center=mass_center,
        mass_moments=moments,
        area=area,
        n_elements=mesh.n_elements,
        info=info,
        strain_map=strain_map,
    )
