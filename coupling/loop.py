"""The quasi-static partitioned FSI loop (seed paper §3.4), one pure function over the two protocols.

    loads_0 = fluid(x_0)                                  initial fluid solve on the undeformed foil
    for I = 1, 2, ...
        state_I  = structure(loads_(I-1))                 always from the undeformed structure
        x~_I     = displaced(state_I) - reference         fluid-vertex displacement the structure asks for
        x_I      = acceleration(x_(I-1), x~_I, r_I)       r_I = x~_I - x_(I-1); plain iterations: x_I = x~_I
        loads_I  = fluid(reference + x_I)
        stop when I >= I_min, eps_s < tol_s and eps_f < tol_f
        raise StaticDivergenceError when the fixed-point map's dominant eigenvalue exceeds 1

eps_s = |u_I - u_(I-1)| / |u_I| with u the tip displacement vector, eps_f = |F_I - F_(I-1)| / |F_I| with
F the magnitude of the hydrodynamic force (paper §3.4: 0.5 % each).

The loop composes three strategy objects, bundled in a `CouplingScheme`: the acceleration
(`coupling.acceleration`: `ConstantRelaxation`, `AitkenRelaxation` of Küttler & Wall 2008 or the
interface quasi-Newton `InterfaceQuasiNewton`, IQN-ILS of Degroote, Bathe & Vierendeels 2009), the
`ConvergenceCriterion` (eps_s, eps_f, I_min) and the `DivergenceMonitor` (`coupling.convergence`: the
secant estimate of the dominant eigenvalue and the static-divergence rule). `coupling_scheme` maps the
``[coupling]`` settings to them, as `coupling.transfer.strategies.transfer_strategies` does for the
transfers; `couple` takes either.

References
----------
J. Degroote, K.-J. Bathe and J. Vierendeels, "Performance of a new partitioned procedure versus a
monolithic procedure in fluid-structure interaction", Comput. Struct. 87 (2009) 793-801.
U. Küttler and W. A. Wall, "Fixed-point fluid-structure interaction solvers with dynamic relaxation",
Comput. Mech. 43 (2008) 61-72.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from coupling.acceleration import Acceleration, AitkenRelaxation, ConstantRelaxation, InterfaceQuasiNewton
from coupling.convergence import (
    ConvergenceCriterion,
    DivergenceMonitor,
    StaticDivergenceError,
    dominant_eigenvalue,
    is_beyond_divergence,
    relative_change,
)
from coupling.interfaces import FloatArray, FluidLoads, FluidModel, StructuralModel, StructuralState
from coupling.records import CouplingResult, IterationRecord
from coupling.secants import Iterate, SecantHistory
from coupling.settings import CouplingSettings, Relaxation
from foiltools.errors import ConvergenceError, InputError
from foiltools.timing import Timer

__all__ = [
    "CouplingResult",
    "CouplingScheme",
    "IterationRecord",
    "StaticDivergenceError",
    "couple",
    "coupling_scheme",
    "dominant_eigenvalue",
]

STEPS = ("structure", "deform", "fluid")  # the timed steps of one iteration (IterationRecord.time_s)


@dataclass(frozen=True)
class CouplingScheme:
    """The strategies the partitioned loop composes.

    Attributes
    ----------
    acceleration
        The next interface shape from the iterates (`ConstantRelaxation`, `AitkenRelaxation`,
        `InterfaceQuasiNewton`).
    criterion
        When the loop has converged.
    monitor
        The dominant-eigenvalue estimate and the static-divergence rule.
    max_iterations
        Give up (`ConvergenceError`) after this many iterations.
    """

    acceleration: Acceleration = ConstantRelaxation()
    criterion: ConvergenceCriterion = ConvergenceCriterion()
    monitor: DivergenceMonitor = DivergenceMonitor()
    max_iterations: int = 30

    def __post_init__(self) -> None:
        if self.max_iterations < 1:
            raise InputError("max_iterations", f"expected at least 1 iteration, got {self.max_iterations}")


def coupling_scheme(settings: CouplingSettings) -> CouplingScheme:
    """The strategy objects the ``[coupling]`` settings describe (enums at the boundary, objects inside)."""
    accelerations: Mapping[Relaxation, Acceleration] = {
        Relaxation.NONE: ConstantRelaxation(1.0),  # the seed paper's plain iterations
        Relaxation.AITKEN: AitkenRelaxation(settings.initial_relaxation),
        Relaxation.IQN_ILS: InterfaceQuasiNewton(settings.initial_relaxation),
    }
    return CouplingScheme(
        acceleration=accelerations[settings.relaxation],
        criterion=ConvergenceCriterion(settings.eps_structure, settings.eps_force, settings.min_iterations),
        # Aitken's factor overshoots: its residual grows for a few iterations and falls back, also on
        # the way to a fixed point, so its iterations are judged when they converge or at the limit.
        monitor=DivergenceMonitor(detect_runaway=settings.relaxation is not Relaxation.AITKEN),
        max_iterations=settings.max_iterations,
    )


def couple(
    structure: StructuralModel,
    fluid: FluidModel,
    scheme: CouplingScheme | CouplingSettings,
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
    scheme
        The acceleration, convergence criterion, divergence monitor and iteration limit, or the
        ``[coupling]`` settings that describe them (`coupling_scheme`).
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
        Not converged within the iteration limit; carries the history.
    """
    if isinstance(scheme, CouplingSettings):
        scheme = coupling_scheme(scheme)
    timer = Timer()
    with timer("total"):
        reference = np.asarray(fluid.reference_vertices, dtype=float)
        shape = _starting_shape(reference, initial_vertices)
        with timer("initial_fluid"):
            loads = fluid.solve(reference + shape)
        result = _iterate(structure, fluid, scheme, reference, shape, loads, on_iteration)
    steps = {step: sum(record.time_s[step] for record in result.history) for step in STEPS}
    times = {"initial_fluid": timer.times["initial_fluid"], **steps, "total": timer.times["total"]}
    return replace(result, time_s=times)


def _iterate(
    structure: StructuralModel,
    fluid: FluidModel,
    scheme: CouplingScheme,
    reference: FloatArray,
    shape: FloatArray,
    loads: FluidLoads,
    on_iteration: Callable[[IterationRecord], None] | None,
) -> CouplingResult:
    """The iterations I = 1, 2, ... from the shape x_0 (m) and its loads (the module docstring's loop).

    The result's ``time_s`` is left empty for `couple` to fill.
    """
    initial_loads, acceleration, history = loads, scheme.acceleration, SecantHistory()
    records: list[IterationRecord] = []
    previous = (np.zeros(3), loads.force_magnitude)  # what eps_s and eps_f of the first iteration compare with
    for iteration in range(1, scheme.max_iterations + 1):
        timer = Timer()
        with timer("structure"):
            state = structure.solve(loads)
        with timer("deform"):
            target = np.asarray(structure.displaced(state, reference), dtype=float) - reference
        iterate = Iterate(shape, target, _finite_residual(target, shape, iteration, records))
        history = history.extended(iterate)
        step = acceleration.next_shape(history)
        shape, acceleration = step.shape, step.acceleration
        eigenvalue = scheme.monitor.eigenvalue(history)
        with timer("fluid"):
            loads = fluid.solve(reference + shape)

        record = _record(iteration, state, loads, iterate, step.relaxation, eigenvalue, timer.times, previous)
        records.append(record)
        if on_iteration is not None:
            on_iteration(record)
        previous = (np.asarray(record.tip_vector_m), record.force_n)
        converged = scheme.criterion.is_met(record)
        scheme.monitor.check(records, converged)
        if converged:
            return CouplingResult(
                iterations=iteration,
                state=state,
                loads=loads,
                initial_loads=initial_loads,
                vertices=reference + shape,
                history=tuple(records),
                dominant_eigenvalue=eigenvalue,
                time_s={},
            )
    raise _not_converged(records, scheme)


def _starting_shape(reference: FloatArray, initial_vertices: FloatArray | None) -> FloatArray:
    """x_0, the displacement (n_vertices, 3) of the starting fluid shape from the reference, m."""
    if initial_vertices is None:
        return np.zeros_like(reference)
    shape = np.asarray(initial_vertices, dtype=float) - reference
    if shape.shape != reference.shape:
        raise InputError("initial_vertices", f"expected shape {reference.shape}, got {shape.shape}")
    return shape


def _finite_residual(
    target: FloatArray, shape: FloatArray, iteration: int, records: Sequence[IterationRecord]
) -> FloatArray:
    """r_I = x~_I - x_(I-1), m; a `ConvergenceError` with the history when the structure gave non-finite values."""
    residual = target - shape
    if not np.all(np.isfinite(residual)):
        raise ConvergenceError(
            f"coupling iteration {iteration}: the structure returned non-finite displacements",
            [record.as_dict() for record in records],
        )
    return residual


def _record(
    iteration: int,
    state: StructuralState,
    loads: FluidLoads,
    iterate: Iterate,
    relaxation: float | None,
    eigenvalue: float | None,
    times: Mapping[str, float],
    previous: tuple[FloatArray, float],
) -> IterationRecord:
    """The record of iteration I; ``previous`` is the tip displacement (3,) (m) and force (N) of I - 1."""
    tip, force = np.asarray(state.tip_displacement, dtype=float), loads.force_magnitude
    previous_tip, previous_force = previous
    return IterationRecord(
        iteration=iteration,
        tip_displacement_m=float(np.linalg.norm(tip)),
        tip_vector_m=(float(tip[0]), float(tip[1]), float(tip[2])),
        force_n=force,
        eps_s=relative_change(tip, previous_tip),
        eps_f=relative_change(force, previous_force),
        cl=float(loads.lift_coefficient),
        relaxation=relaxation,
        residual_m=float(np.linalg.norm(iterate.residual, axis=1).max()),
        dominant_eigenvalue=eigenvalue,
        time_s=times,
        diagnostics=dict(state.diagnostics),
    )


def _not_converged(records: Sequence[IterationRecord], scheme: CouplingScheme) -> ConvergenceError:
    """The error at the iteration limit: `StaticDivergenceError` beyond divergence, else `ConvergenceError`."""
    last, criterion = records[-1], scheme.criterion
    eigenvalue = last.dominant_eigenvalue
    message = (
        f"coupling not converged after {scheme.max_iterations} iterations: eps_s = {last.eps_s:.3g} "
        f"(tolerance {criterion.eps_structure:g}), eps_f = {last.eps_f:.3g} (tolerance {criterion.eps_force:g})"
    )
    history = [record.as_dict() for record in records]
    if is_beyond_divergence(eigenvalue):
        return StaticDivergenceError(
            f"static divergence: {message}; the dominant eigenvalue of the coupled fixed-point map is "
            f"estimated at {eigenvalue:.4g} > 1",
            history,
            eigenvalue,
        )
    hint = f"; the dominant eigenvalue is estimated at {eigenvalue:.4g} (stable)" if eigenvalue is not None else ""
    return ConvergenceError(message + hint, history)
