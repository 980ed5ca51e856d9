"""Acceleration strategies of the partitioned loop: the next interface shape from the iterates so far.

With the residual r_I = x~_I - x_(I-1) (`coupling.secants.Iterate`):

* `ConstantRelaxation(omega)`: x_I = x_(I-1) + omega r_I; omega = 1 is the seed paper's plain
  (Gauss-Seidel) iteration x_I = x~_I.
* `AitkenRelaxation(omega)` (Küttler & Wall 2008): the same step with Aitken's dynamic factor,
  omega_1 = omega_0, omega_(I+1) = -omega_I r_I.(r_(I+1) - r_I) / |r_(I+1) - r_I|^2. Its single secant
  depends on how the interface vector is scaled: fluid-vertex displacements mix the bending (large)
  with the twist times the chord (small), and near divergence Aitken then converges slowly or not at all.
* `InterfaceQuasiNewton(initial_omega, filter_limit)`, IQN-ILS (Degroote, Bathe & Vierendeels 2009): a
  least-squares model of the inverse Jacobian from all previous iterations. With V = [Delta r_i] and
  W = [Delta x~_i] (filtered), c = argmin |V c + r_I| and x_I = x~_I + W c.

The strategies are frozen: each step returns the shape, the relaxation factor it applied and the
strategy for the next iteration (Aitken's carries its new factor), so one object can serve many runs.

References
----------
U. Küttler and W. A. Wall, "Fixed-point fluid-structure interaction solvers with dynamic relaxation",
Comput. Mech. 43 (2008) 61-72.
J. Degroote, K.-J. Bathe and J. Vierendeels, "Performance of a new partitioned procedure versus a
monolithic procedure in fluid-structure interaction", Comput. Struct. 87 (2009) 793-801.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol, runtime_checkable

import numpy as np

from coupling.interfaces import FloatArray
from coupling.secants import Iterate, SecantHistory, filtered_columns

__all__ = [
    "QUASI_NEWTON_FILTER_LIMIT",
    "Acceleration",
    "AitkenRelaxation",
    "ConstantRelaxation",
    "InterfaceQuasiNewton",
    "Step",
]

# QR2 filter of the quasi-Newton columns (preCICE's recommended range is 1e-3 to 1e-2).
QUASI_NEWTON_FILTER_LIMIT = 1.0e-3


@dataclass(frozen=True)
class Step:
    """The outcome of one acceleration step.

    Attributes
    ----------
    shape : (n_vertices, 3)
        x_I, the next interface shape (displacement of the fluid vertices from the reference), m.
    relaxation
        omega_I applied to this iteration's residual (None for a quasi-Newton step).
    acceleration
        The strategy for the next iteration.
    """

    shape: FloatArray
    relaxation: float | None
    acceleration: Acceleration


@runtime_checkable
class Acceleration(Protocol):
    """What the loop needs from an acceleration strategy."""

    def next_shape(self, history: SecantHistory) -> Step:
        """The next shape x_I from the iterates so far (``history.newest`` is the current one)."""
        ...


def _relaxed(iterate: Iterate, omega: float) -> FloatArray:
    """x_(I-1) + omega r_I, m."""
    return iterate.shape + omega * iterate.residual


def _newest(history: SecantHistory) -> Iterate:
    if history.newest is None:
        raise ValueError("an acceleration step needs at least one iterate")
    return history.newest


@dataclass(frozen=True)
class ConstantRelaxation:
    """x_I = x_(I-1) + omega r_I with a fixed omega (1: plain iterations, the seed paper's).

    Attributes
    ----------
    omega
        Relaxation factor, 0 < omega <= 1.
    """

    omega: float = 1.0

    def next_shape(self, history: SecantHistory) -> Step:
        """The relaxed step (omega = 1 takes x~_I itself, which x_(I-1) + r_I only rounds to)."""
        iterate = _newest(history)
        shape = iterate.target if self.omega == 1.0 else _relaxed(iterate, self.omega)
        return Step(shape, self.omega, self)


@dataclass(frozen=True)
class AitkenRelaxation:
    """Aitken's dynamic relaxation (Küttler & Wall 2008).

    Attributes
    ----------
    omega
        The factor of the last step (before the first step: omega_0, the initial relaxation).
    """

    omega: float

    def next_shape(self, history: SecantHistory) -> Step:
        """x_(I-1) + omega_I r_I with omega_I = -omega_(I-1) r_(I-1).Delta r / |Delta r|^2."""
        iterate = _newest(history)
        omega = self.omega
        if history.previous is not None:
            step_r = history.residual_steps[-1]
            denominator = float(step_r @ step_r)
            if denominator > 0.0:  # the residual did not change: keep the factor
                omega = -omega * float(history.previous.residual.ravel() @ step_r) / denominator
        return Step(_relaxed(iterate, omega), omega, replace(self, omega=omega))


@dataclass(frozen=True)
class InterfaceQuasiNewton:
    """IQN-ILS (Degroote, Bathe & Vierendeels 2009) with a QR2 filter of its columns.

    Attributes
    ----------
    initial_omega
        Relaxation factor of the first step (before any secant pair exists).
    filter_limit
        A secant column is dropped when its part orthogonal to the newer kept columns is at most this
        fraction of its norm (Haelterman et al. 2016).
    """

    initial_omega: float = 1.0
    filter_limit: float = QUASI_NEWTON_FILTER_LIMIT

    def next_shape(self, history: SecantHistory) -> Step:
        """x~_I + W c with c = argmin |V c + r_I|; a relaxed step while no secant column is usable."""
        iterate = _newest(history)
        kept = filtered_columns(history.residual_steps, self.filter_limit)
        if not kept:
            return Step(_relaxed(iterate, self.initial_omega), self.initial_omega, self)
        differences = np.column_stack([history.residual_steps[i] for i in kept])
        coefficients = np.linalg.lstsq(differences, -iterate.residual.ravel(), rcond=None)[0]
        update = np.column_stack([history.target_steps[i] for i in kept]) @ coefficients
        return Step(iterate.target + update.reshape(iterate.target.shape), None, self)
