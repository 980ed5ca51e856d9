"""The quasi-static partitioned FSI loop (seed paper §3.4), one pure function over the two protocols.

    loads_0 = fluid(x_0)                                  initial fluid solve on the undeformed foil
    for I = 1, 2, ...
        state_I  = structure(loads_(I-1))                 always from the undeformed structure
        x~_I     = displaced(state_I) - reference         fluid-vertex displacement the structure asks for
        x_I      = x_(I-1) + omega_I (x~_I - x_(I-1))     omega = 1, or Aitken's
        loads_I  = fluid(reference + x_I)
        stop when I >= I_min, eps_s < tol_s and eps_f < tol_f

eps_s = |u_I - u_(I-1)| / |u_I| with u the tip displacement vector, eps_f = |F_I - F_(I-1)| / |F_I| with
F the magnitude of the hydrodynamic force (paper §3.4: 0.5 % each).

Aitken's relaxation (Küttler & Wall 2008) with the residual r_I = x~_I - x_(I-1):
omega_1 = omega_0, omega_(I+1) = -omega_I r_I.(r_(I+1) - r_I) / |r_(I+1) - r_I|^2.
Aitken's single secant depends on how the interface vector is scaled: fluid-vertex displacements mix
the bending (large) with the twist times the chord (small), and near divergence Aitken then converges
slowly or not at all. IQN-ILS (Degroote, Bathe & Vierendeels 2009) builds a least-squares model of the
inverse Jacobian from all previous iterations: with V = [r_I - r_(I-1), ...] and W = [x~_I - x~_(I-1), ...]
(filtered), c = argmin |V c + r_I| and x_I = x~_I + W c.

**Static divergence.** Near divergence the fixed-point map x -> G(x) has a real eigenvalue lambda of its
Jacobian close to 1 (for a linear model, lambda = q mu where K_a u = mu K_s u), and past divergence
lambda > 1: the equilibrium is unstable (K_s - q K_a is indefinite). Plain iterations then run away,
but Aitken (or any quasi-Newton) still converges, to the unstable equilibrium (tests/test_coupling_loop.py
shows it). The loop therefore estimates the eigenvalues of the Jacobian from the secant pairs it has
anyway (Delta x_i, Delta r_i), as a quasi-Newton method would (least-squares Jacobian on the span of
the steps, filtered like IQN-ILS's QR2 filter, Haelterman et al. 2016), and raises
`StaticDivergenceError` when the largest real eigenvalue exceeds 1, whether the iterates diverge or
converge. With plain iterations the estimate is the power-iteration value and tends to q / q_D.

References
----------
J. Degroote, K.-J. Bathe and J. Vierendeels, "Performance of a new partitioned procedure versus a
monolithic procedure in fluid-structure interaction", Comput. Struct. 87 (2009) 793-801.
U. Küttler and W. A. Wall, "Fixed-point fluid-structure interaction solvers with dynamic relaxation",
Comput. Mech. 43 (2008) 61-72.
R. Haelterman, A. Bogaers, K. Scheufele, B. Uekermann, M. Mehl, "Improving the performance of the
partitioned QN-ILS procedure for fluid-structure interaction problems: filtering", Comput. Struct.
171 (2016) 9-17.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from coupling.interfaces import FloatArray, FluidLoads, FluidModel, StructuralModel, StructuralState
from coupling.settings import CouplingSettings, Relaxation
from foiltools.errors import ConvergenceError, InputError

__all__ = ["CouplingResult", "IterationRecord", "StaticDivergenceError", "couple", "dominant_eigenvalue"]

# A secant step whose part orthogonal to the newer steps is below this fraction of its length carries
# no new direction and is dropped (QR2 filter).
FILTER_LIMIT = 1.0e-2
# QR2 filter of the quasi-Newton columns (preCICE's recommended range is 1e-3 to 1e-2).
QUASI_NEWTON_FILTER_LIMIT = 1.0e-3


class StaticDivergenceError(ConvergenceError):
    """The coupled equilibrium is statically unstable (beyond the divergence dynamic pressure).

    Attributes
    ----------
    eigenvalue
        Estimated dominant eigenvalue of the fixed-point map (> 1).
    """

    def __init__(self, message: str, history: Sequence[dict[str, Any]], eigenvalue: float) -> None:
        super().__init__(message, history)
        self.eigenvalue = eigenvalue


@dataclass(frozen=True)
class IterationRecord:
    """One coupling iteration.

    Attributes
    ----------
    iteration
        I, from 1.
    tip_displacement_m
        |u_I^tip| of the structural solve of this iteration, m.
    tip_vector_m : (3,)
        u_I^tip, foil frame, m.
    force_n
        |F_I|, hydrodynamic force magnitude of the fluid solve that ends this iteration, N.
    eps_s, eps_f
        Relative changes of the tip displacement and of the force magnitude.
    cl
        Lift coefficient of that fluid solve.
    relaxation
        omega_I applied to this iteration's displacement (None for a quasi-Newton step).
    residual_m
        Largest fluid-vertex distance between what the structure asked for and the previous shape, m.
    dominant_eigenvalue
        Secant estimate of the fixed-point map's dominant real eigenvalue (None before two steps).
    time_s
        Wall times of this iteration's structure, deformation and fluid steps, s.
    diagnostics
        The structural state's diagnostics (e.g. transfer conservation errors).
    """

    iteration: int
    tip_displacement_m: float
    tip_vector_m: tuple[float, float, float]
    force_n: float
    eps_s: float
    eps_f: float
    cl: float
    relaxation: float | None
    residual_m: float
    dominant_eigenvalue: float | None
    time_s: Mapping[str, float] = field(default_factory=dict)
    diagnostics: Mapping[str, float] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-ready dict (the keys of docs/cli.md first)."""
        record: dict[str, Any] = {
            "iteration": self.iteration,
            "tip_displacement_m": self.tip_displacement_m,
            "force_n": self.force_n,
            "eps_s": self.eps_s,
            "eps_f": self.eps_f,
            "cl": self.cl,
            "tip_vector_m": list(self.tip_vector_m),
            "relaxation": self.relaxation,
            "residual_m": self.residual_m,
            "dominant_eigenvalue": self.dominant_eigenvalue,
            "time_s": dict(self.time_s),
        }
        record.update({key: float(value) for key, value in self.diagnostics.items()})
        return record


@dataclass(frozen=True)
class CouplingResult:
    """A converged coupled solution.

    Attributes
    ----------
    iterations
        Structural iterations I.
    state
        The last structural state.
    loads
        The last fluid loads (on the last deformed shape).
    initial_loads
        The fluid loads on the starting shape.
    vertices : (n_vertices, 3)
        The last fluid surface vertices (foil frame), m.
    history
        One record per iteration.
    dominant_eigenvalue
        Final secant estimate of the dominant eigenvalue of the fixed-point map (< 1: stable). For a
        linear model q / dominant_eigenvalue estimates the divergence dynamic pressure.
    time_s
        Total wall times: ``initial_fluid``, ``structure``, ``deform``, ``fluid``, ``total``, s.
    """

    iterations: int
    state: StructuralState
    loads: FluidLoads
    initial_loads: FluidLoads
    vertices: FloatArray
    history: tuple[IterationRecord, ...]
    dominant_eigenvalue: float | None
    time_s: Mapping[str, float]

    @property
    def converged(self) -> bool:
        """Always True: the loop raises when it does not converge."""
        return True

    def history_dicts(self) -> list[dict[str, Any]]:
        """The history as plain dicts."""
        return [record.as_dict() for record in self.history]


def dominant_eigenvalue(
    displacement_steps: Sequence[FloatArray], residual_steps: Sequence[FloatArray], limit: float = FILTER_LIMIT
) -> float | None:
    """Largest real eigenvalue of the fixed-point map's Jacobian, estimated from secant pairs.

    Parameters
    ----------
    displacement_steps
        Delta x_i = x_i - x_(i-1), each flattened (n,), oldest first.
    residual_steps
        Delta r_i = r_(i+1) - r_i, where r_i = G(x_(i-1)) - x_(i-1) (same order and size).
    limit
        Filter: a step is dropped when its component orthogonal to the newer kept steps is below
        ``limit`` times its norm.

    Returns
    -------
    float or None
        The largest real Ritz value of the Jacobian J of G on the span of the kept steps
        (Delta r ~ (J - I) Delta x), or None without a usable step or real value.
    """
    usable = [
        i
        for i, (step_x, step_r) in enumerate(zip(displacement_steps, residual_steps, strict=True))
        if np.all(np.isfinite(step_x)) and np.all(np.isfinite(step_r))
    ]
    kept = [usable[i] for i in _filtered([displacement_steps[i] for i in usable], limit)]
    kept_x = [displacement_steps[i] for i in kept]
    kept_r = [residual_steps[i] for i in kept]
    if not kept_x:
        return None
    steps = np.column_stack(kept_x)
    scale = np.linalg.norm(steps, axis=0)
    # Delta R = Delta X C: C is the Jacobian minus identity restricted to span(Delta X).
    reduced = np.linalg.lstsq(steps / scale, np.column_stack(kept_r) / scale, rcond=None)[0]
    eigenvalues = np.linalg.eigvals(reduced) + 1.0
    magnitude = max(float(np.abs(eigenvalues).max()), 1e-300)
    real = eigenvalues[np.abs(eigenvalues.imag) <= 1e-8 * magnitude].real
    return float(real.max()) if len(real) else None


def _filtered(columns: Sequence[FloatArray], limit: float) -> list[int]:
    """Indices of the columns kept by a QR2-type filter, newest (last) first.

    A column is dropped when its part orthogonal to the newer kept columns is at most ``limit`` times
    its norm (Haelterman et al. 2016).
    """
    kept: list[int] = []
    basis: list[FloatArray] = []
    for index in range(len(columns) - 1, -1, -1):
        column = np.asarray(columns[index], dtype=float)
        norm = float(np.linalg.norm(column))
        if norm == 0.0:
            continue
        orthogonal = column.copy()
        for vector in basis:
            orthogonal -= (vector @ orthogonal) * vector
        remainder = float(np.linalg.norm(orthogonal))
        if remainder > limit * norm:
            basis.append(orthogonal / remainder)
            kept.append(index)
    return kept


def _relative_change(new: float | FloatArray, old: float | FloatArray) -> float:
    difference = float(np.linalg.norm(np.asarray(new) - np.asarray(old)))
    scale = float(np.linalg.norm(new))
    if scale == 0.0:
        return 0.0 if difference == 0.0 else math.inf
    return difference / scale


def couple(
    structure: StructuralModel,
    fluid: FluidModel,
    settings: CouplingSettings,
    *,
    initial_vertices: FloatArray | None = None,
    on_iteration: Callable[[IterationRecord], None] | None = None,
) -> CouplingResult:
    """Solve the quasi-static FSI problem by partitioned fixed-point iterations.

    Parameters
    ----------
    structure
        The structural model with its transfers.
    fluid
        The fluid model.
    settings
        Tolerances eps_s and eps_f, I_min, the iteration limit and the relaxation.
    initial_vertices : (n_vertices, 3), optional
        Starting fluid shape (default: the undeformed ``fluid.reference_vertices``), m.
    on_iteration
        Called with each record as soon as it is complete (live logging).

    Returns
    -------
    CouplingResult

    Raises
    ------
    StaticDivergenceError
        The estimated dominant eigenvalue of the fixed-point map exceeds 1: beyond static divergence
        (raised as soon as plain iterations run away, when an accelerated iteration converges to the
        unstable equilibrium, or at the iteration limit).
    ConvergenceError
        Not converged within ``settings.max_iterations``; carries the history.
    """
    start = time.perf_counter()
    reference = np.asarray(fluid.reference_vertices, dtype=float)
    x = np.zeros_like(reference) if initial_vertices is None else np.asarray(initial_vertices, dtype=float) - reference
    if x.shape != reference.shape:
        raise InputError("initial_vertices", f"expected shape {reference.shape}, got {x.shape}")

    totals = {"initial_fluid": 0.0, "structure": 0.0, "deform": 0.0, "fluid": 0.0}
    clock = time.perf_counter()
    loads = fluid.solve(reference + x)
    totals["initial_fluid"] = time.perf_counter() - clock
    initial_loads = loads

    aitken = settings.relaxation is Relaxation.AITKEN
    quasi_newton = settings.relaxation is Relaxation.IQN_ILS
    omega = 1.0 if settings.relaxation is Relaxation.NONE else settings.initial_relaxation
    history: list[IterationRecord] = []
    previous_tip = np.zeros(3)
    previous_force = loads.force_magnitude
    previous_x: FloatArray | None = None
    previous_residual: FloatArray | None = None
    previous_target: FloatArray | None = None
    steps_x: list[FloatArray] = []
    steps_r: list[FloatArray] = []
    steps_target: list[FloatArray] = []
    residual_norms: list[float] = []
    eigenvalue: float | None = None

    def dicts() -> list[dict[str, Any]]:
        return [record.as_dict() for record in history]

    for iteration in range(1, settings.max_iterations + 1):
        times: dict[str, float] = {}
        clock = time.perf_counter()
        state = structure.solve(loads)
        times["structure"] = time.perf_counter() - clock
        clock = time.perf_counter()
        target = np.asarray(structure.displaced(state, reference), dtype=float) - reference
        times["deform"] = time.perf_counter() - clock
        residual = target - x
        if not np.all(np.isfinite(residual)):
            raise ConvergenceError(
                f"coupling iteration {iteration}: the structure returned non-finite displacements", dicts()
            )

        applied: float | None = omega
        if previous_residual is not None and previous_x is not None and previous_target is not None:
            step_r = (residual - previous_residual).ravel()
            steps_x.append((x - previous_x).ravel())
            steps_r.append(step_r)
            steps_target.append((target - previous_target).ravel())
            if aitken:
                denominator = float(step_r @ step_r)
                if denominator > 0.0:
                    omega = -omega * float(previous_residual.ravel() @ step_r) / denominator
                applied = omega
            eigenvalue = dominant_eigenvalue(steps_x, steps_r)
        previous_x, previous_residual, previous_target = x, residual, target
        if quasi_newton and steps_r:
            kept = _filtered(steps_r, QUASI_NEWTON_FILTER_LIMIT)
            differences = np.column_stack([steps_r[i] for i in kept])
            coefficients = np.linalg.lstsq(differences, -residual.ravel(), rcond=None)[0]
            update = np.column_stack([steps_target[i] for i in kept]) @ coefficients
            x = target + update.reshape(target.shape)
            applied = None
        elif settings.relaxation is Relaxation.NONE:
            x = target
        else:
            x = x + omega * residual

        clock = time.perf_counter()
        loads = fluid.solve(reference + x)
        times["fluid"] = time.perf_counter() - clock
        for key in ("structure", "deform", "fluid"):
            totals[key] += times[key]

        tip = np.asarray(state.tip_displacement, dtype=float)
        force = loads.force_magnitude
        eps_s = _relative_change(tip, previous_tip)
        eps_f = _relative_change(force, previous_force)
        residual_norm = float(np.linalg.norm(residual, axis=1).max())
        residual_norms.append(residual_norm)
        record = IterationRecord(
            iteration=iteration,
            tip_displacement_m=float(np.linalg.norm(tip)),
            tip_vector_m=(float(tip[0]), float(tip[1]), float(tip[2])),
            force_n=force,
            eps_s=eps_s,
            eps_f=eps_f,
            cl=float(loads.lift_coefficient),
            relaxation=applied,
            residual_m=residual_norm,
            dominant_eigenvalue=eigenvalue,
            time_s=times,
            diagnostics=dict(state.diagnostics),
        )
        history.append(record)
        if on_iteration is not None:
            on_iteration(record)
        previous_tip, previous_force = tip, force

        beyond = eigenvalue is not None and eigenvalue > 1.0
        converged = (
            iteration >= settings.min_iterations and eps_s < settings.eps_structure and eps_f < settings.eps_force
        )
        running_away = (
            not aitken
            and beyond
            and len(residual_norms) >= 3
            and residual_norms[-1] > residual_norms[-2] > residual_norms[-3]
        )
        if beyond and (converged or running_away):
            what = "converged to an unstable equilibrium" if converged else "the iterates run away"
            raise StaticDivergenceError(
                f"static divergence: {what}; the dominant eigenvalue of the coupled fixed-point map is "
                f"estimated at {eigenvalue:.4g} > 1 (iteration {iteration})",
                dicts(),
                float(eigenvalue),  # type: ignore[arg-type]
            )
        if converged:
            totals["total"] = time.perf_counter() - start
            return CouplingResult(
                iterations=iteration,
                state=state,
                loads=loads,
                initial_loads=initial_loads,
                vertices=reference + x,
                history=tuple(history),
                dominant_eigenvalue=eigenvalue,
                time_s=totals,
            )

    last = history[-1]
    message = (
        f"coupling not converged after {settings.max_iterations} iterations: eps_s = {last.eps_s:.3g} "
        f"(tolerance {settings.eps_structure:g}), eps_f = {last.eps_f:.3g} (tolerance {settings.eps_force:g})"
    )
    if eigenvalue is not None and eigenvalue > 1.0:
        raise StaticDivergenceError(
            f"static divergence: {message}; the dominant eigenvalue of the coupled fixed-point map is "
            f"estimated at {eigenvalue:.4g} > 1",
            dicts(),
            eigenvalue,
        )
    hint = f"; the dominant eigenvalue is estimated at {eigenvalue:.4g} (stable)" if eigenvalue is not None else ""
    raise ConvergenceError(message + hint, dicts())
