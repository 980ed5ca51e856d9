"""The warping restraint of a clamp: the end compliance of a section, from an extruded prism.

Beam theory clamps the rigid motion of the root section and leaves its warping free. A real clamp
(and the 3D reference model) holds every point of the root section, which stiffens the root region
over a decay length of the order of the section size: for the default foil the classical beam is
about 6 % too flexible at the laser station under a distributed load (measured against the 3D model). The
far field of the clamped solution is the beam solution plus a rigid motion of the whole beam, linear
in the root stress resultants; this module computes that map, the *end compliance*

    q_root = C_end R_root,     q = [u1, u2, u3, theta1, theta2, theta3],  R = [F1, F2, F3, M1, M2, M3]

(section order, about the section origin), which the beam applies as a root motion
(`beam1d.BeamModel.root_compliance`). C_end is negative semidefinite in the directions that matter:
the restraint shortens the beam's effective length.

Kinematics: the section motion here is the rigid part of the nodal displacements as the warping
constraint defines it (their unweighted mean, `beam1d.section.solver`). Along a beam under shear
forces the Saint-Venant warping changes, and that motion's strains are Giavotto's Y R
(`SectionProperties.strain_map`), not the energy compliance S R; the two differ in the shear-force
columns (for the balanced +-45 deg foil the twist rate per unit vertical shear by 16 % of the scale).
C_end is defined in these kinematics (and is not symmetric, nor needs to be, for the same reason).
With `hydrofoil.BeamClamp.RESTRAINED_WARPING_SAINT_VENANT` the beam reports its motion with the
strains Y R (`BeamModel.strain_corrections`): beam and end compliance then reproduce the extruded
solid cantilever (`extruded_cantilever`) to 1e-4 under end loads. A distributed load adds warping
terms neither Y nor C_end holds (the strains of Giavotto's theory assume resultants linear along
the beam); under the default foil's FSI lift those kinematics give 1 % less lift than the
compliance's and 2.5 % less than the 3D model, so the default clamp (`RESTRAINED_WARPING`) keeps the
compliance's kinematics with C_end. That mixture is not exact anywhere: on the balanced +-45 deg lay-up,
whose twist under a tip force is a small difference of large terms, it doubles the twist (0.38 deg
against the solid's 0.21).

Method (the decaying, "extremity" solutions of Giavotto et al. 1983 §5, obtained here by direct
extrusion rather than by the quadratic eigenproblem): the section's own warping equations give the
exact strain energy of a prism whose 3D displacement is u(x, z, s) = N(x, z) w(s) for any nodal
field w(s) along the axis s (same notation as `beam1d.section.solver`),

    U = 1/2 int ( w' E w + 2 w' C w_s + w_s' M w_s ) ds

so quadratic Lagrange elements along s give the prism's stiffness as sums of Kronecker products
(K_00 x E + K_01 x C + K_01' x C' + K_11 x M), with the section mesh itself across. The Saint-Venant
solution for resultants R(0) has the root warping X R(0); the clamp removes it, so the correction
field c(s) solves the unloaded prism with c(0) = -X R(0) and a free far end. Beyond the decay length
c is a rigid motion of the prism: its value extrapolated to s = 0 is the column of C_end. The
rigidity of c over the outer half of the prism is reported (``rigidity_error``): it measures whether
the prism was long enough for the decaying modes to die out.

Assumptions: the root warping is that of resultants varying linearly along the beam (a distributed
load changes it by terms of order load x section size / root shear); the correction is superposed on
the clamped beam as a rigid motion (first order in the root rotation, which is below 1e-3 rad here).

References
----------
V. Giavotto et al., "Anisotropic beam theory and applications", Computers & Structures 16 (1983)
403-413 (the extremity solutions). V. Z. Vlasov,
"Thin-walled elastic beams" (1961): the restrained-torsion closed form used by the tests.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize
import scipy.sparse as sparse
from numpy.typing import ArrayLike

from beam1d.section.mesh import SectionMesh, mesh_quality_errors
from beam1d.section.properties import reference_transformation
from beam1d.section.solver import BECAS_ORDER, WarpingSolver, WarpingSystem, assemble_warping_system
from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from foiltools.sparse_solvers import SparseSolver, factorize

__all__ = ["EndCompliance", "PrismSettings", "end_compliance", "extruded_cantilever", "prism_stations"]


@dataclass(frozen=True)
class PrismSettings:
    """The extruded prism that measures a clamp's warping restraint.

    Attributes
    ----------
    length
        Prism length in section sizes (the largest extent of the section mesh: the chord of a foil).
        It must hold several decay lengths; the slowest mode of the default foil decays over about a
        quarter chord, so 3 chords leave a far field rigid to 1e-3.
    n_elements
        Quadratic elements along the prism.
    first_element
        Length of the element at the clamp, in section sizes; the others grow geometrically. On the
        default foil the defaults change the station response by < 0.05 % of it against a prism of
        4 chords with 16 elements (benchmarks.section).
    solver
        Sparse solver of the prism system (AUTO: PARDISO when it imports).
    """

    length: float = 3.0
    n_elements: int = 10
    first_element: float = 0.03
    solver: SparseSolver = SparseSolver.AUTO

    def __post_init__(self) -> None:
        if not (np.isfinite(self.length) and 0.5 <= self.length <= 100.0):
            raise InputError("prism.length", f"expected 0.5 to 100 section sizes, got {self.length}")
        if not (isinstance(self.n_elements, int) and 2 <= self.n_elements <= 400):
            raise InputError("prism.n_elements", f"expected an integer in [2, 400], got {self.n_elements!r}")
        if not (np.isfinite(self.first_element) and 0.0 < self.first_element <= self.length / self.n_elements):
            raise InputError(
                "prism.first_element",
                f"expected a length in (0, length / n_elements = {self.length / self.n_elements:g}], "
                f"got {self.first_element}",
            )


@dataclass(frozen=True)
class EndCompliance:
    """Rigid root motion per unit root resultant caused by a clamp that also holds the warping.

    Attributes
    ----------
    matrix : (6, 6)
        q = matrix @ R about the section origin: rows [u1, u2, u3, theta1, theta2, theta3] (m, rad),
        columns [F1, F2, F3, M1, M2, M3] (N, N m), section order (global [y, x, z] components).
    rigidity_error
        Largest relative departure of the far-field correction from a rigid motion (0 for a prism
        long enough; a few 1e-3 means the decaying modes were not quite extinct).
    info
        Prism size, solver and timings.
    """

    matrix: FloatArray
    rigidity_error: float
    info: dict = field(default_factory=dict, compare=False)

    def about(self, point: ArrayLike) -> FloatArray:
        """The end compliance (6, 6) for the root motion and resultants about the section point (x, z), m."""
        inverse = reference_transformation(-np.asarray(point, dtype=float))
        return inverse @ self.matrix @ inverse.T


def prism_stations(settings: PrismSettings) -> FloatArray:
    """Element ends (n_elements + 1,) along the prism in section sizes, geometrically graded from the clamp."""
    count, first, length = settings.n_elements, settings.first_element, settings.length
    if abs(count * first - length) <= 1e-12 * length:
        return np.linspace(0.0, length, count + 1)

    def excess(ratio: float) -> float:
        return first * (ratio**count - 1.0) / (ratio - 1.0) - length

    ratio = scipy.optimize.brentq(excess, 1.0 + 1e-12, 10.0)
    sizes = first * ratio ** np.arange(count)
    return np.concatenate([[0.0], np.cumsum(sizes) * length / sizes.sum()])


def _axial_matrices(stations: FloatArray) -> tuple[sparse.csr_matrix, sparse.csr_matrix, sparse.csr_matrix]:
    """Int N N, int N N', int N' N' of quadratic Lagrange elements between ``stations`` (all elements at once)."""
    points, weights = np.polynomial.legendre.leggauss(3)  # exact for the quartic N N
    shape = np.stack([0.5 * points * (points - 1.0), 1.0 - points**2, 0.5 * points * (points + 1.0)], axis=1)
    slope = np.stack([points - 0.5, -2.0 * points, points + 0.5], axis=1)  # dN / dxi
    sizes = np.diff(stations)
    n_nodes = 2 * len(sizes) + 1
    jacobian = 0.5 * sizes[:, None]  # (n_e, 1)
    w = weights[None, :] * jacobian  # (n_e, g)
    derivative = slope[None, :, :] / jacobian[:, :, None]  # (n_e, g, 3)
    k00 = np.einsum("eg,ga,gb->eab", w, shape, shape)
    k01 = np.einsum("eg,ga,egb->eab", w, shape, derivative)
    k11 = np.einsum("eg,ega,egb->eab", w, derivative, derivative)
    nodes = 2 * np.arange(len(sizes))[:, None] + np.arange(3)
    rows = np.broadcast_to(nodes[:, :, None], k00.shape).ravel()
    cols = np.broadcast_to(nodes[:, None, :], k00.shape).ravel()
    return tuple(
        sparse.coo_matrix((k.ravel(), (rows, cols)), shape=(n_nodes, n_nodes)).tocsr() for k in (k00, k01, k11)
    )


def _prism_stiffness(system: WarpingSystem, stations: FloatArray) -> sparse.csr_matrix:
    """Stiffness of the section extruded between ``stations`` (scaled units), axial-node-major DOFs."""
    k00, k01, k11 = _axial_matrices(stations)
    return (
        sparse.kron(k00, system.e)
        + sparse.kron(k01, system.c)
        + sparse.kron(k01.T, system.c.T)
        + sparse.kron(k11, system.m)
    ).tocsr()


def _axial_nodes(stations: FloatArray) -> FloatArray:
    """Positions of the quadratic elements' nodes (2 n_elements + 1,): ends and midpoints."""
    positions = np.empty(2 * len(stations) - 1)
    positions[0::2] = stations
    positions[1::2] = 0.5 * (stations[:-1] + stations[1:])
    return positions


def _rigid_fit(slices: FloatArray, positions: FloatArray, modes: FloatArray) -> tuple[FloatArray, float]:
    """Rigid motions (6, k) best fitting nodal fields (n_s, n_dofs, k) at axial positions (n_s,).

    Each slice's rigid part r = (Z'Z)^-1 Z' w (the constraint that defines the section's warping) is
    fitted by U(s) = U0 + theta x s e_Z, phi(s) = theta in least squares; returns [U0; theta] and the
    largest relative residual.
    """
    parts = np.einsum("ij,sjk->sik", np.linalg.solve(modes.T @ modes, modes.T), slices)  # (n_s, 6, k)
    design = np.zeros((len(positions), 6, 6))
    design[:, :3, :3] = np.eye(3)
    design[:, 3:, 3:] = np.eye(3)
    design[:, 0, 4] = positions  # U_X = U0_X + theta_Y s
    design[:, 1, 3] = -positions  # U_Y = U0_Y - theta_X s
    stacked = design.reshape(-1, 6)
    fitted, *_ = np.linalg.lstsq(stacked, parts.reshape(-1, parts.shape[2]), rcond=None)
    residual = stacked @ fitted - parts.reshape(-1, parts.shape[2])
    error = np.linalg.norm(residual, axis=0) / np.maximum(np.linalg.norm(stacked @ fitted, axis=0), 1e-300)
    return fitted, float(error.max())


def end_compliance(mesh: SectionMesh, settings: PrismSettings | None = None, check: bool = True) -> EndCompliance:
    """The end compliance of a fully clamped section (module docstring).

    Parameters
    ----------
    mesh
        The section mesh (the same kind `beam1d.section.analyze_mesh` takes).
    settings
        Prism length, elements and solver (default `PrismSettings()`).
    check
        Refuse unusable meshes (`mesh_quality_errors`).

    Returns
    -------
    EndCompliance
        About the section origin; ``info`` records the prism's DOFs, stations and times.
    """
    options = settings or PrismSettings()
    start = time.perf_counter()
    if check:
        problems = mesh_quality_errors(mesh)
        if problems:
            raise InputError("section mesh", "; ".join(problems))
    system: WarpingSystem = assemble_warping_system(mesh)
    warping, _, _ = WarpingSolver(system).saint_venant()  # root warping X per unit (scaled) resultant
    stations = prism_stations(options)
    stiffness = _prism_stiffness(system, stations)
    n = system.n_dofs
    free = stiffness[n:, n:]
    load = stiffness[n:, :n] @ warping  # -K_fr c0 with c0 = -X
    assembled = time.perf_counter()
    correction = factorize(free, options.solver).solve(np.asarray(load))
    solved = time.perf_counter()
    positions = _axial_nodes(stations)
    slices = correction.reshape(len(positions) - 1, n, 6)
    outer = positions[1:] >= 0.5 * options.length
    fitted, rigidity_error = _rigid_fit(slices[outer], positions[1:][outer], system.rigid_modes())
    # physical units: translations times length; resultants F / (modulus length^2), M / (modulus length^3)
    length, modulus = system.length, system.modulus
    kinematic_scale = np.array([length] * 3 + [1.0] * 3)
    resultant_scale = np.array([1.0 / length**2] * 3 + [1.0 / length**3] * 3) / modulus
    matrix = kinematic_scale[:, None] * fitted * resultant_scale[None, :]
    matrix = matrix[np.ix_(BECAS_ORDER, BECAS_ORDER)]
    return EndCompliance(
        matrix=matrix,
        rigidity_error=rigidity_error,
        info={
            "n_dofs": int(free.shape[0]),
            "n_section_elements": mesh.n_elements,
            "prism_length_m": options.length * length,
            "prism_elements": options.n_elements,
            "first_element_m": options.first_element * length,
            "time_s": {
                "assemble": assembled - start,
                "solve": solved - assembled,
                "total": time.perf_counter() - start,
            },
        },
    )


def extruded_cantilever(
    mesh: SectionMesh,
    length: float,
    tip_resultants: ArrayLike,
    stations: ArrayLike,
    settings: PrismSettings | None = None,
) -> FloatArray:
    """The section extruded into a fully clamped solid cantilever: section motions at span stations.

    The reference the end compliance is checked against (tests/test_section_end_effects.py): the same
    3D elasticity as the prism of `end_compliance`, over the whole span, loaded at the tip by the
    Saint-Venant tractions of ``tip_resultants`` (so the tip adds no end effect), every point of the
    root section held.

    Parameters
    ----------
    mesh
        The section mesh.
    length
        Span, m.
    tip_resultants : (6,)
        [F1, F2, F3, M1, M2, M3] at the tip about the section origin (section order), N and N m.
    stations : (k,)
        Distances from the clamp, m (within the span).
    settings
        Axial elements (``n_elements``, ``first_element``) and solver; ``length`` is ignored.

    Returns
    -------
    (k, 6)
        Section motion [u1, u2, u3, theta1, theta2, theta3] (section order, m and rad) at each station:
        the rigid part of the nodal displacements as the warping constraint defines it.
    """
    options = settings or PrismSettings()
    system = assemble_warping_system(mesh)
    warping, warping_rate, strains = WarpingSolver(system).saint_venant()
    scale = np.array([1.0 / system.length**2] * 3 + [1.0 / system.length**3] * 3) / system.modulus
    theta = (np.asarray(tip_resultants, dtype=float)[BECAS_ORDER] * scale)[:, None]
    span = length / system.length
    first = min(options.first_element, span / options.n_elements)
    sections = prism_stations(PrismSettings(span, options.n_elements, first, options.solver))
    stiffness = _prism_stiffness(system, sections)
    n = system.n_dofs
    modes = system.rigid_modes()
    # nodal tip load: the boundary term C' u + M u' of the Saint-Venant field (rigid part shifted to
    # zero at the tip, which leaves its stresses unchanged)
    tip = system.c.T @ (warping @ theta) + system.m @ (modes @ (strains @ theta) + warping_rate @ theta)
    load = np.zeros((stiffness.shape[0] - n, 1))
    load[-n:] = tip
    displacement = factorize(stiffness[n:, n:], options.solver).solve(load)
    slices = np.vstack([np.zeros((n, 1)), displacement]).reshape(-1, n)
    positions = _axial_nodes(sections)
    rigid = np.linalg.solve(modes.T @ modes, modes.T @ slices.T).T  # (n_axial, 6) BECAS kinematics
    at = np.asarray(stations, dtype=float) / system.length
    if np.any(at < 0.0) or np.any(at > span * (1 + 1e-12)):
        raise InputError("stations", f"expected distances in [0, {length:g}] m")
    motion = np.column_stack([np.interp(at, positions, rigid[:, k]) for k in range(6)])
    motion[:, :3] *= system.length
    return motion[:, BECAS_ORDER]
