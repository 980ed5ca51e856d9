"""When the partitioned loop stops: the convergence criterion and the static-divergence monitor.

**Convergence** (seed paper §3.4): eps_s = |u_I - u_(I-1)| / |u_I| with u the tip displacement vector
and eps_f = |F_I - F_(I-1)| / |F_I| with F the magnitude of the hydrodynamic force, both below their
tolerance (0.5 % each in the paper) after at least I_min iterations.

**Static divergence.** Near divergence the fixed-point map x -> G(x) has a real eigenvalue lambda of its
Jacobian close to 1 (for a linear model, lambda = q mu where K_a u = mu K_s u), and past divergence
lambda > 1: the equilibrium is unstable (K_s - q K_a is indefinite). Plain iterations then run away,
but Aitken (or any quasi-Newton) still converges, to the unstable equilibrium (tests/test_coupling_loop.py
shows it). The monitor therefore estimates the eigenvalues of the Jacobian from the secant pairs the
loop has anyway (Delta x_i, Delta r_i), as a quasi-Newton method would (least-squares Jacobian on the
span of the steps, filtered like IQN-ILS's QR2 filter, Haelterman et al. 2016), and raises
`StaticDivergenceError` when the largest real eigenvalue exceeds 1, whether the iterates diverge or
converge. With plain iterations the estimate is the power-iteration value and tends to q / q_D.

References
----------
R. Haelterman, A. Bogaers, K. Scheufele, B. Uekermann, M. Mehl, "Improving the performance of the
partitioned QN-ILS procedure for fluid-structure interaction problems: filtering", Comput. Struct.
171 (2016) 9-17.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, TypeGuard

import numpy as np

from coupling.interfaces import FloatArray
from coupling.records import IterationRecord
from coupling.secants import SecantHistory, filtered_columns
from foiltools.errors import ConvergenceError

__all__ = [
    "FILTER_LIMIT",
    "ConvergenceCriterion",
    "DivergenceMonitor",
    "StaticDivergenceError",
    "dominant_eigenvalue",
    "is_beyond_divergence",
    "relative_change",
]

# A secant step whose part orthogonal to the newer steps is below this fraction of its length carries
# no new direction and is dropped (QR2 filter).
FILTER_LIMIT = 1.0e-2
# Residual norms growing over this many consecutive iterations, with lambda > 1, are a run-away.
RUNAWAY_ITERATIONS = 3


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


def relative_change(new: float | FloatArray, old: float | FloatArray) -> float:
    """|new - old| / |new| (0 when both are equal, infinite when only ``new`` is zero)."""
    difference = float(np.linalg.norm(np.asarray(new) - np.asarray(old)))
    scale = float(np.linalg.norm(new))
    if scale == 0.0:
        return 0.0 if difference == 0.0 else math.inf
    return difference / scale


@dataclass(frozen=True)
class ConvergenceCriterion:
    """The seed paper's stopping rule (§3.4): eps_s < tol_s and eps_f < tol_f once I >= I_min.

    Attributes
    ----------
    eps_structure
        Tolerance on the relative change of the tip displacement vector.
    eps_force
        Tolerance on the relative change of the hydrodynamic force magnitude.
    min_iterations
        I_min, structural iterations before convergence may be declared.
    """

    eps_structure: float = 0.005
    eps_force: float = 0.005
    min_iterations: int = 2

    def is_met(self, record: IterationRecord) -> bool:
        """Whether the loop may stop after this iteration."""
        return (
            record.iteration >= self.min_iterations
            and record.eps_s < self.eps_structure
            and record.eps_f < self.eps_force
        )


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
    kept = [usable[i] for i in filtered_columns([displacement_steps[i] for i in usable], limit)]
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


@dataclass(frozen=True)
class DivergenceMonitor:
    """The secant estimate of the fixed-point map's dominant eigenvalue and the static-divergence rule.

    Beyond divergence (lambda > 1) the loop stops with `StaticDivergenceError` when it converges (to the
    unstable equilibrium) or, with ``detect_runaway``, as soon as the residual has grown over
    `RUNAWAY_ITERATIONS` iterations in a row.

    Attributes
    ----------
    filter_limit
        QR2 filter of the secant steps (`dominant_eigenvalue`).
    detect_runaway
        Stop iterates that run away. Off for Aitken's relaxation, whose iterations are judged when they
        converge or at the iteration limit (`coupling.loop.coupling_scheme`).
    """

    filter_limit: float = FILTER_LIMIT
    detect_runaway: bool = True

    def eigenvalue(self, history: SecantHistory) -> float | None:
        """The dominant eigenvalue estimated from the history's secant pairs (None before two iterations)."""
        if not history.shape_steps:
            return None
        return dominant_eigenvalue(history.shape_steps, history.residual_steps, self.filter_limit)

    def check(self, records: Sequence[IterationRecord], converged: bool) -> None:
        """Raise `StaticDivergenceError` when the newest record is beyond divergence and converged or running away."""
        newest = records[-1]
        eigenvalue = newest.dominant_eigenvalue
        if not is_beyond_divergence(eigenvalue):
            return
        if not (converged or (self.detect_runaway and _residuals_grow(records))):
            return
        what = "converged to an unstable equilibrium" if converged else "the iterates run away"
        raise StaticDivergenceError(
            f"static divergence: {what}; the dominant eigenvalue of the coupled fixed-point map is "
            f"estimated at {eigenvalue:.4g} > 1 (iteration {newest.iteration})",
            [record.as_dict() for record in records],
            eigenvalue,
        )


def is_beyond_divergence(eigenvalue: float | None) -> TypeGuard[float]:
    """Whether an estimated dominant eigenvalue is that of an unstable equilibrium (> 1; None: unknown)."""
    return eigenvalue is not None and eigenvalue > 1.0


def _residuals_grow(records: Sequence[IterationRecord]) -> bool:
    """Whether the residual norms of the last `RUNAWAY_ITERATIONS` records grow strictly."""
    norms = [record.residual_m for record in records[-RUNAWAY_ITERATIONS:]]
    return len(norms) == RUNAWAY_ITERATIONS and all(a < b for a, b in itertools.pairwise(norms))
