"""Static solvers of the beam: linear, and geometrically nonlinear by Newton-Raphson with load steps.

The nonlinear solver updates node positions additively and nodal rotations multiplicatively
(R <- exp(hat(d theta)) R with spatial increments d theta), so no rotation parameter becomes
singular (the pure-moment cantilever rolls into a full circle, its tip rotating by 2 pi). The tangent
is the complex-step derivative of the internal forces (`beam1d.elements.tangent_stiffness`) plus the
load stiffness of the rigid links. Loads are applied in ``load_steps`` equal increments; each is
iterated until the out-of-balance load is below ``tolerance`` times the applied load (forces and
moments in one Euclidean norm, N and N m), or until the correction is negligible (its energy below
tolerance^2 times the increment's first, or at round-off of the coordinates: the floor of very stiff
sections). An increment that fails is restarted with half the step (``max_bisections`` times at
most); then `ConvergenceError` carries the residual history.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from beam1d.elements import (
    assemble_matrix,
    assemble_vector,
    chain_positions,
    element_constitutive,
    element_strains,
    internal_forces,
    linear_element_stiffness,
    linear_strain_matrix,
    tangent_stiffness,
    to_section_order,
)
from beam1d.loads import BeamLoads
from beam1d.model import DOFS_PER_NODE, BeamModel
from beam1d.rotations import exp_map, hat, log_map
from beam1d.settings import BeamSettings
from foiltools.arrays import FloatArray
from foiltools.errors import ConvergenceError, InputError

__all__ = [
    "BeamSolution",
    "Kinematics",
    "Predictor",
    "solve",
    "solve_linear",
    "solve_nonlinear",
]


class Kinematics(enum.Enum):
    """Small displacements (linear) or finite displacements and rotations (geometrically exact)."""

    LINEAR = "linear"
    NONLINEAR = "nonlinear"


class Predictor(enum.Enum):
    """First iteration of each load increment.

    ``NEWTON``: the plain tangent step. ``CHAIN``: the tangent step's rotations with the positions
    rebuilt from the root along the rotated elements, keeping their converged axial and shear
    strains (`beam1d.elements.chain_positions`). The plain step moves the nodes of a rotating
    element only perpendicular to it, stretching it by theta^2/2; for slender beams (EA L^2/EI ~ 1e5)
    the resulting axial forces throw Newton off for rotations beyond a few tens of degrees per
    increment. Both predictors converge to the same equilibrium.
    """

    NEWTON = "newton"
    CHAIN = "chain"


@dataclass(frozen=True)
class BeamSolution:
    """Static equilibrium of a beam under a load set.

    Attributes
    ----------
    model, loads
        What was solved.
    kinematics
        Linear or nonlinear.
    displacements : (n_nodes, 3)
        Nodal displacements, m.
    rotations : (n_nodes, 3, 3)
        Nodal rotation matrices (reference to current orientation). For the linear solution these are
        exp(hat(theta)) of the small rotations, kept for convenience; the linear kinematics use theta.
    rotation_vectors : (n_nodes, 3)
        The linear rotations theta (rad), or log(R) for the nonlinear solution (angle in [0, pi]).
    resultants : (n_elements, 6)
        Midpoint stress resultants, section order [F1, F2, F3, M1, M2, M3], section-frame components
        (material frame for the nonlinear solution), N and N m.
    strains : (n_elements, 6)
        Midpoint generalised strains S . resultants, section order (the exact section strains at the
        element midpoints for uniform elements).
    history
        One record per Newton iteration: step, iteration, load factor, residual norm (N, N m) and
        increment norm; empty for the linear solve.
    time_s
        Wall time of the assembly and of the linear solves, s.
    root_motion : (6,)
        Rigid root translation (m) and rotation (rad), global components, from the clamp's end
        compliance (applied after the solve); zero for beam theory's clamp.
    """

    model: BeamModel
    loads: BeamLoads
    kinematics: Kinematics
    displacements: FloatArray
    rotations: FloatArray
    rotation_vectors: FloatArray
    resultants: FloatArray
    strains: FloatArray
    history: tuple[dict, ...] = ()
    time_s: dict = field(default_factory=dict, compare=False)
    root_motion: FloatArray = field(default_factory=lambda: np.zeros(6))

    @property
    def positions(self) -> FloatArray:
        """Deformed reference line (n_nodes, 3), m."""
        return self.model.nodes + self.displacements

    @property
    def dof_vector(self) -> FloatArray:
        """Displacements and rotation vectors as one (n_dofs,) vector in DOF order."""
        return np.concatenate([self.displacements, self.rotation_vectors], axis=1).ravel()

    @property
    def reactions(self) -> FloatArray:
        """Support reaction [Fx, Fy, Fz, Mx, My, Mz] (6,) on the root node, N and N m.

        Internal minus applied load at the root node: in equilibrium it balances the applied loads,
        R + sum F = 0 and, about the root node in the deformed configuration, M_R + sum (x - x_0) x F
        + sum M = 0 (with the rigid-link arms turned with their nodes).
        """
        constitutive = element_constitutive(self.model)
        if self.kinematics is Kinematics.LINEAR:
            dofs = self.dof_vector[: 2 * DOFS_PER_NODE]
            element = linear_element_stiffness(self.model, constitutive)[0] @ dofs
            applied = self.loads.nodal_vector()[0]
        else:
            forces, _ = internal_forces(self.model, self.positions, self.rotations, constitutive)
            element = forces[0]
            applied = self.loads.nodal_vector(self.rotations)[0]
        return element[:DOFS_PER_NODE] - applied


# frame-local (x, y, z) <-> section order [y, x, z]: the swap is its own inverse
_SECTION_ORDER = np.array([1, 0, 2])


def _root_motion(model: BeamModel, reactions: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Rigid root translation and rotation (global, m and rad) of a clamp with an end compliance."""
    frame = model.frames[0]
    resultants = -reactions  # the root section carries the applied loads: R_root = -reaction
    local = (frame.T @ resultants.reshape(2, 3).T).T  # [force, moment] in the frame's (x, y, z)
    motion = model.root_compliance @ local[:, _SECTION_ORDER].ravel()
    return frame @ motion[:3][_SECTION_ORDER], frame @ motion[3:][_SECTION_ORDER]


def _strain_motion(model: BeamModel, resultants: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Nodal displacements and rotations (n_nodes, 3) from the extra strains ``strain_corrections @ R``.

    Integrated from the clamp along the undeformed reference line: theta' = kappa and
    u' = gamma + theta x t (the linear kinematics), each element's strains at its midpoint.
    """
    strains = np.einsum("eij,ej->ei", model.strain_corrections, resultants)  # section order
    lengths, tangents = model.lengths, model.tangents
    gamma = np.einsum("eij,ej->ei", model.frames, strains[:, :3][:, _SECTION_ORDER])
    kappa = np.einsum("eij,ej->ei", model.frames, strains[:, 3:][:, _SECTION_ORDER])
    rotations = np.vstack([np.zeros(3), np.cumsum(kappa * lengths[:, None], axis=0)])
    middle = rotations[:-1] + 0.5 * kappa * lengths[:, None]
    steps = lengths[:, None] * (gamma + np.cross(middle, tangents))
    return np.vstack([np.zeros(3), np.cumsum(steps, axis=0)]), rotations


def _clamp_corrected(solution: BeamSolution) -> BeamSolution:
    """The solution with the restrained-warping clamp's kinematics (`BeamModel.root_compliance`).

    The far field of a clamp that also holds the warping (`beam1d.section.end_effects`) is the
    section motion of the warping constraint's kinematics (the strains S R plus
    ``strain_corrections @ R``, nonzero for shear forces) plus the rigid root motion q = C R_root. Both
    are added after the solve (the equilibrium is that of S): exact for the linear solution; for the
    nonlinear one they are superposed on the undeformed reference line, first order in corrections of a
    few per cent (and in a root rotation below 1e-3 rad for the foils here). Resultants and strains are
    unchanged. A model without end compliance is returned unchanged.
    """
    model = solution.model
    if not np.any(model.root_compliance):
        return solution
    strain_displacements, strain_rotations = _strain_motion(model, solution.resultants)
    translation, rotation = _root_motion(model, solution.reactions)
    if solution.kinematics is Kinematics.LINEAR:
        displacements = (
            solution.displacements
            + strain_displacements
            + translation
            + np.cross(rotation, model.nodes - model.nodes[0])
        )
        rotation_vectors = solution.rotation_vectors + strain_rotations + rotation
        rotations = np.asarray(exp_map(rotation_vectors), dtype=float)
    else:
        turn = np.asarray(exp_map(rotation), dtype=float)
        positions = solution.positions + strain_displacements
        displacements = model.nodes[0] + translation + (positions - model.nodes[0]) @ turn.T - model.nodes
        rotations = turn @ np.asarray(exp_map(strain_rotations), dtype=float) @ solution.rotations
        rotation_vectors = np.asarray(log_map(rotations), dtype=float)
    return replace(
        solution,
        displacements=displacements,
        rotations=rotations,
        rotation_vectors=rotation_vectors,
        root_motion=np.concatenate([translation, rotation]),
    )


def _free_system(model: BeamModel, matrix: scipy.sparse.csr_matrix) -> scipy.sparse.csc_matrix:
    free = model.free_dofs
    return matrix[free][:, free].tocsc()


def _section_results(model: BeamModel, resultants_frame: FloatArray) -> tuple[FloatArray, FloatArray]:
    resultants = to_section_order(resultants_frame)
    strains = np.einsum("eij,ej->ei", model.compliance, resultants)
    return resultants, strains


def solve_linear(model: BeamModel, loads: BeamLoads | FloatArray) -> BeamSolution:
    """Small-displacement equilibrium K u = f with the root clamped.

    Parameters
    ----------
    loads
        A `BeamLoads`, or nodal loads (n_nodes, 6) in DOF order.
    """
    load_set = _as_loads(model, loads)
    start = time.perf_counter()
    constitutive = element_constitutive(model)
    element_matrices = linear_element_stiffness(model, constitutive)
    stiffness = _free_system(model, assemble_matrix(model, element_matrices))
    force = load_set.nodal_vector().ravel()[model.free_dofs]
    assembled = time.perf_counter()
    solution = np.zeros(model.n_dofs)
    solution[model.free_dofs] = scipy.sparse.linalg.spsolve(stiffness, force)
    solved = time.perf_counter()
    nodal = solution.reshape(model.n_nodes, DOFS_PER_NODE)
    element_dofs = np.concatenate([nodal[:-1], nodal[1:]], axis=1)
    midpoint = np.einsum("eij,ej->ei", linear_strain_matrix(model), element_dofs)
    resultants, strains = _section_results(model, np.einsum("eij,ej->ei", constitutive, midpoint))
    theta = nodal[:, 3:].copy()
    clamped = BeamSolution(
        model=model,
        loads=load_set,
        kinematics=Kinematics.LINEAR,
        displacements=nodal[:, :3].copy(),
        rotations=np.asarray(exp_map(theta), dtype=float),
        rotation_vectors=theta,
        resultants=resultants,
        strains=strains,
        time_s={"assemble": assembled - start, "solve": solved - assembled},
    )
    return _clamp_corrected(clamped)


def _as_loads(model: BeamModel, loads: BeamLoads | FloatArray) -> BeamLoads:
    if isinstance(loads, BeamLoads):
        if loads.n_nodes != model.n_nodes:
            raise InputError("loads", f"expected loads on {model.n_nodes} nodes, got {loads.n_nodes}")
        return loads
    nodal = np.asarray(loads, dtype=float)
    if nodal.shape != (model.n_nodes, DOFS_PER_NODE):
        raise InputError("loads", f"expected nodal loads of shape ({model.n_nodes}, 6), got {nodal.shape}")
    empty = BeamLoads.zero(model.n_nodes)
    return BeamLoads(nodal, empty.link_nodes, empty.link_offsets, empty.link_forces)


def _link_stiffness(model: BeamModel, loads: BeamLoads, rotations: FloatArray) -> scipy.sparse.csr_matrix:
    """Load stiffness of the rigid links: d(arm x F)/d theta = hat(F) hat(arm), per link."""
    blocks = hat(loads.link_forces) @ hat(loads.link_arms(rotations))
    rows = DOFS_PER_NODE * loads.link_nodes[:, None, None] + 3 + np.arange(3)[None, :, None]
    columns = DOFS_PER_NODE * loads.link_nodes[:, None, None] + 3 + np.arange(3)[None, None, :]
    rows, columns = np.broadcast_arrays(rows, columns)
    return scipy.sparse.coo_matrix(
        (blocks.ravel(), (rows.ravel(), columns.ravel())), shape=(model.n_dofs, model.n_dofs)
    ).tocsr()


_ROUND_OFF = 1e3 * np.finfo(float).eps  # relative to the largest coordinate (m) plus one radian


@dataclass
class _State:
    """Mutable Newton state: node positions (n_nodes, 3) and rotations (n_nodes, 3, 3)."""

    positions: FloatArray
    rotations: FloatArray


def _newton_increment(
    model: BeamModel,
    load_set: BeamLoads,
    constitutive: FloatArray,
    state: _State,
    factor: float,
    scale: float,
    options: dict,
    record_base: dict,
    history: list[dict],
    timing: dict,
) -> _State | None:
    """Iterate one load increment from ``state``; the converged state, or None."""
    free = model.free_dofs
    positions, rotations = state.positions, state.rotations
    has_links = len(load_set.link_nodes) > 0
    tolerance = options["tolerance"]
    first_energy = 0.0
    for iteration in range(options["max_iterations"] + 1):
        start = time.perf_counter()
        forces, _ = internal_forces(model, positions, rotations, constitutive)
        external = (load_set.nodal_vector(rotations) * factor).ravel()
        residual = (external - assemble_vector(model, forces).ravel())[free]
        norm = float(np.linalg.norm(residual))
        record = {**record_base, "iteration": iteration, "load_factor": factor, "residual_norm": norm}
        if not np.isfinite(norm):
            history.append({**record, "increment_norm": float("nan")})
            return None
        if norm <= tolerance * scale:
            history.append({**record, "increment_norm": 0.0})
            timing["assemble"] += time.perf_counter() - start
            return _State(positions, rotations)
        if iteration == options["max_iterations"]:
            history.append({**record, "increment_norm": float("nan")})
            return None
        tangent = assemble_matrix(model, tangent_stiffness(model, positions, rotations, constitutive))
        if has_links:
            tangent = tangent - factor * _link_stiffness(model, load_set, rotations)
        system = _free_system(model, tangent)
        assembled = time.perf_counter()
        increment = np.zeros(model.n_dofs)
        increment[free] = scipy.sparse.linalg.spsolve(system, residual)
        timing["assemble"] += assembled - start
        timing["solve"] += time.perf_counter() - assembled
        if not np.all(np.isfinite(increment)):
            history.append({**record, "increment_norm": float("nan")})
            return None
        nodal = increment.reshape(model.n_nodes, DOFS_PER_NODE)
        if iteration == 0 and options["predictor"] is Predictor.CHAIN:
            # the tangent step's rotations; positions that keep the converged axial and shear strains
            gamma = element_strains(model, positions, rotations)[:, :3]
            rotations = exp_map(nodal[:, 3:]) @ rotations
            positions = chain_positions(model, rotations, gamma)
        else:
            positions = positions + nodal[:, :3]
            rotations = exp_map(nodal[:, 3:]) @ rotations
        energy = abs(float(increment[free] @ residual))
        size = float(np.linalg.norm(increment))
        history.append({**record, "increment_norm": size, "energy": energy})
        if iteration == 0:
            first_energy = energy
        elif energy <= tolerance**2 * first_energy or size <= _ROUND_OFF * (float(np.abs(positions).max()) + 1.0):
            # round-off floor: the correction is negligible in the energy norm (Bathe, FE Procedures
            # §8.4.4) or at machine precision of the state itself
            return _State(positions, rotations)
    return None  # pragma: no cover - the loop returns on its last iteration


def solve_nonlinear(
    model: BeamModel,
    loads: BeamLoads | FloatArray,
    *,
    load_steps: int = 4,
    tolerance: float = 1e-9,
    max_iterations: int = 30,
    max_bisections: int = 4,
    predictor: Predictor = Predictor.CHAIN,
) -> BeamSolution:
    """Geometrically exact equilibrium by Newton-Raphson over ``load_steps`` equal load increments.

    Parameters
    ----------
    loads
        A `BeamLoads` (non-follower; rigid-link arms turn with their nodes) or nodal loads (n_nodes, 6).
    load_steps
        Number of equal load increments.
    tolerance
        Convergence when ||residual|| <= tolerance * ||applied load|| (free DOFs), or when the
        correction's energy falls below tolerance^2 times the increment's first.
    max_iterations
        Newton iterations allowed per increment.
    max_bisections
        An increment that does not converge is restarted from the last equilibrium with half the
        load step, at most this many times in a row.
    predictor
        First iteration of each increment (`Predictor`).

    Raises
    ------
    ConvergenceError
        When an increment does not converge after the bisections; ``history`` holds every
        iteration's residual (records of abandoned attempts have ``"abandoned": True``).
    """
    load_set = _as_loads(model, loads)
    if not (isinstance(load_steps, int) and load_steps >= 1):
        raise InputError("beam.load_steps", f"expected an integer >= 1, got {load_steps!r}")
    if not (0.0 < tolerance < 1.0):
        raise InputError("beam.newton_tolerance", f"expected a tolerance in (0, 1), got {tolerance}")
    if not (isinstance(max_iterations, int) and max_iterations >= 1):
        raise InputError("beam.max_iterations", f"expected an integer >= 1, got {max_iterations!r}")
    if not (isinstance(max_bisections, int) and max_bisections >= 0):
        raise InputError("max_bisections", f"expected an integer >= 0, got {max_bisections!r}")
    constitutive = element_constitutive(model)
    options = {"tolerance": tolerance, "max_iterations": max_iterations, "predictor": predictor}
    state = _State(model.nodes.copy(), np.broadcast_to(np.eye(3), (model.n_nodes, 3, 3)).copy())
    history: list[dict] = []
    timing = {"assemble": 0.0, "solve": 0.0}
    reference_norm = float(np.linalg.norm(load_set.nodal_vector().ravel()[model.free_dofs]))
    done, step_size, cuts, increment_count = 0.0, 1.0 / load_steps, 0, 0
    while done < 1.0 - 1e-12:
        factor = min(1.0, done + step_size)
        increment_count += 1
        first_record = len(history)
        scale = max(factor * reference_norm, np.finfo(float).tiny)
        converged = _newton_increment(
            model, load_set, constitutive, state, factor, scale, options, {"step": increment_count}, history, timing
        )
        if converged is not None:
            state, done, cuts = converged, factor, 0
            continue
        if cuts >= max_bisections:
            last = history[-1]
            raise ConvergenceError(
                f"beam Newton-Raphson: load factor {factor:.4g} not converged in {max_iterations} iterations "
                f"after {cuts} step bisections (residual {last['residual_norm']:.3e} > {tolerance:g} x {scale:.3e})",
                history,
            )
        for record in history[first_record:]:
            record["abandoned"] = True
        step_size, cuts = 0.5 * step_size, cuts + 1
    _, resultants = internal_forces(model, state.positions, state.rotations, constitutive)
    section_resultants, strains = _section_results(model, resultants)
    clamped = BeamSolution(
        model=model,
        loads=load_set,
        kinematics=Kinematics.NONLINEAR,
        displacements=state.positions - model.nodes,
        rotations=state.rotations,
        rotation_vectors=np.asarray(log_map(state.rotations), dtype=float),
        resultants=section_resultants,
        strains=strains,
        history=tuple(history),
        time_s=timing,
    )
    return _clamp_corrected(clamped)


def solve(model: BeamModel, loads: BeamLoads | FloatArray, settings: BeamSettings | None = None) -> BeamSolution:
    """Solve with the case's beam settings (nonlinear with ``load_steps`` increments, or linear)."""
    options = BeamSettings() if settings is None else settings
    if not options.nonlinear:
        return solve_linear(model, loads)
    return solve_nonlinear(
        model,
        loads,
        load_steps=options.load_steps,
        tolerance=options.newton_tolerance,
        max_iterations=options.max_iterations,
    )
