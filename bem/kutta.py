"""The Kutta condition at the trailing edge: the linear Morino jump and the pressure-equality correction.

The wake doublet of strip k is mu_w = mu_upper - mu_lower + delta_k (L. Morino and C.-C. Kuo, *AIAA
Journal* 12 (1974) 191-197). The linear Morino condition has delta = 0 (`impose_morino_jump` adds the
wake columns W to the trailing-edge panels' columns; `WakeUpdate` applies them as a rank-m update
instead). The pressure condition finds delta so that Cp_upper = Cp_lower on every strip:

* cold solve: x(delta) = x_0 + X delta with the sensitivities X = -A^-1 W, and Newton iterations on
  delta with the exact Jacobian (`solve_pressure_kutta`); the trailing-edge velocities are affine in
  delta (`trailing_edge_velocities`), so the iterations need no further solve;
* re-solve: the condition linearised at the previous solution (`KuttaRows`, J_x) borders the system
  (`bem.krylov.BorderedSystem`), and what remains, second order in the shape change, is removed by
  quasi-Newton steps with the stale Jacobian (`quasi_newton_kutta`), each followed by a re-solve.

Cp = 1 - |v|^2 / U0^2, so Cp_upper - Cp_lower = (|v_lower|^2 - |v_upper|^2) / U0^2, with v the total
surface velocity: the free stream's tangential part plus the surface gradient of the doublets
(`bem.gradient.SurfaceGradient`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from bem.gradient import SurfaceGradient
from bem.krylov import KrylovSolution
from bem.mesh import PanelMesh, TrailingEdge
from bem.settings import BemSettings, KuttaCondition
from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import ConvergenceError, InputError

if TYPE_CHECKING:  # scipy.sparse is imported where a matrix is built
    from scipy.sparse import csr_matrix

__all__ = [
    "KuttaRows",
    "KuttaSolution",
    "QuasiNewtonSolution",
    "TrailingEdgeVelocities",
    "WakeUpdate",
    "impose_morino_jump",
    "pressure_jump",
    "pressure_jump_at",
    "quasi_newton_kutta",
    "solve_pressure_kutta",
    "trailing_edge_velocities",
    "wake_doublets",
]


# --- the linear Morino jump ---------------------------------------------------------------------


def wake_doublets(doublet: FloatArray, trailing: TrailingEdge, delta: FloatArray) -> FloatArray:
    """mu_w (m,) of the wake strips from the body doublets (n_body,) and the corrections delta (m,)."""
    return doublet[trailing.upper_panels] - doublet[trailing.lower_panels] + delta


def impose_morino_jump(matrix: FloatArray, wake_columns: FloatArray, trailing: TrailingEdge) -> None:
    """Add the wake columns W (N, m) to the upper and subtract them from the lower trailing-edge columns."""
    matrix[:, trailing.upper_panels] += wake_columns
    matrix[:, trailing.lower_panels] -= wake_columns


@dataclass(frozen=True)
class WakeUpdate:
    """The wake columns kept out of the matrix: A x = A_body x + W (x_upper - x_lower).

    Applying W as a rank-m update spares the scattered update of 2 m full matrix columns at every
    re-assembly.

    Attributes
    ----------
    columns : (N, m)
        W.
    upper, lower : (m,)
        The trailing-edge panels of each strip.
    """

    columns: FloatArray
    upper: IntArray
    lower: IntArray

    def product(self, vector: FloatArray) -> FloatArray:
        """W (x_upper - x_lower) (N,) for x (N,)."""
        return self.columns @ (vector[self.upper] - vector[self.lower])


# --- the pressure-equality correction -------------------------------------------------------------


@dataclass(frozen=True)
class TrailingEdgeVelocities:
    """Velocities at the upper and lower trailing-edge panels as offset + slope @ delta, m/s.

    Attributes
    ----------
    upper_offset, lower_offset : (m, 3)
        The velocities at delta = 0 (relative to the solution they were built from).
    upper_slope, lower_slope : (m, 3, m)
        Their derivatives with respect to delta, through the sensitivities.
    """

    upper_offset: FloatArray
    upper_slope: FloatArray
    lower_offset: FloatArray
    lower_slope: FloatArray


def _trailing_edge(body: PanelMesh) -> TrailingEdge:
    """The body's trailing edge: the Kutta condition holds on lifting bodies only."""
    if body.trailing_edge is None:
        raise InputError(f"{body.name}.trailing_edge", "the Kutta condition needs a lifting body (a TrailingEdge)")
    return body.trailing_edge


def _side_velocity(body, gradient, free_stream, panels, solution, sensitivity) -> tuple[FloatArray, FloatArray]:
    n_body = body.n_panels
    normals = body.normals[panels]
    base = free_stream[None, :] - (normals @ free_stream)[:, None] * normals
    rows = gradient.rows(panels)
    normal_derivative = -(normals @ free_stream)
    offset = base + (rows @ solution[:n_body]).reshape(-1, 3)
    offset += gradient.normal_rows(panels) * normal_derivative[:, None]
    slope = (rows @ sensitivity[:n_body]).reshape(len(panels), 3, -1)
    return offset, slope


def trailing_edge_velocities(
    body: PanelMesh, gradient: SurfaceGradient, speed: float, solution: FloatArray, sensitivity: FloatArray
) -> TrailingEdgeVelocities:
    """The trailing-edge velocities of x = solution + sensitivity delta.

    Parameters
    ----------
    body
        The (possibly deformed) body with its `TrailingEdge`.
    gradient
        Its surface gradient.
    speed
        Free-stream speed U0, m/s (along +x).
    solution : (N,)
        Unknowns at delta = 0 (the body doublets first).
    sensitivity : (N, m)
        d solution / d delta.
    """
    free_stream = np.array([speed, 0.0, 0.0])
    trailing = _trailing_edge(body)
    upper = _side_velocity(body, gradient, free_stream, trailing.upper_panels, solution, sensitivity)
    lower = _side_velocity(body, gradient, free_stream, trailing.lower_panels, solution, sensitivity)
    return TrailingEdgeVelocities(*upper, *lower)


def pressure_jump(velocities: TrailingEdgeVelocities, delta: FloatArray, speed: float) -> tuple[FloatArray, FloatArray]:
    """Cp_upper - Cp_lower (m,) at delta (m,) and its Jacobian with respect to delta (m, m)."""
    speed2 = speed**2
    velocity_u = velocities.upper_offset + velocities.upper_slope @ delta
    velocity_l = velocities.lower_offset + velocities.lower_slope @ delta
    jump = (np.einsum("ij,ij->i", velocity_l, velocity_l) - np.einsum("ij,ij->i", velocity_u, velocity_u)) / speed2
    jacobian = (
        2.0
        * (
            np.einsum("ij,ijk->ik", velocity_l, velocities.lower_slope)
            - np.einsum("ij,ijk->ik", velocity_u, velocities.upper_slope)
        )
        / speed2
    )
    return jump, jacobian


def pressure_jump_at(body: PanelMesh, gradient: SurfaceGradient, speed: float, solution: FloatArray) -> FloatArray:
    """Cp_upper - Cp_lower (m,) of a solution (N,) (the wake corrections are already in it)."""
    n_strips = _trailing_edge(body).n_strips
    velocities = trailing_edge_velocities(body, gradient, speed, solution, np.zeros((len(solution), n_strips)))
    return pressure_jump(velocities, np.zeros(n_strips), speed)[0]


@dataclass(frozen=True)
class KuttaSolution:
    """The wake corrections of a cold solve.

    Attributes
    ----------
    delta : (m,)
        Corrections of the wake doublets (zero with the linear condition).
    jacobian : (m, m)
        d(Cp_upper - Cp_lower) / d delta at the solution.
    iterations
        Newton iterations taken.
    history
        Max |Cp_upper - Cp_lower| before each iteration and at the end.
    """

    delta: FloatArray
    jacobian: FloatArray
    iterations: int
    history: tuple[float, ...]


def _too_many_iterations(what: str, history: list[float], settings: BemSettings) -> ConvergenceError:
    return ConvergenceError(
        f"{what}: max |Cp_upper - Cp_lower| = {history[-1]:.3g} after {len(history) - 1} iterations "
        f"(tolerance {settings.kutta_tolerance:g})",
        [{"iteration": i, "max_pressure_jump": value} for i, value in enumerate(history)],
    )


def solve_pressure_kutta(
    velocities: TrailingEdgeVelocities, delta: FloatArray, speed: float, settings: BemSettings
) -> KuttaSolution:
    """Newton iterations on delta, starting at delta, with x = base + X (delta - start); exact Jacobian.

    With the linear condition (``settings.kutta``) only the jump at the start is measured. Raises
    `ConvergenceError` after ``settings.kutta_max_iterations`` iterations above ``kutta_tolerance``.
    """
    start = delta.copy()
    history = []
    jump, jacobian = pressure_jump(velocities, delta - start, speed)
    history.append(float(np.max(np.abs(jump))))
    iterations = 0
    while settings.kutta is KuttaCondition.PRESSURE and history[-1] > settings.kutta_tolerance:
        if iterations >= settings.kutta_max_iterations:
            raise _too_many_iterations("pressure Kutta condition", history, settings)
        delta = delta - np.linalg.solve(jacobian, jump)
        iterations += 1
        jump, jacobian = pressure_jump(velocities, delta - start, speed)
        history.append(float(np.max(np.abs(jump))))
    return KuttaSolution(delta, jacobian, iterations, tuple(history))


@dataclass(frozen=True)
class KuttaRows:
    """J_x: the derivative of Cp_upper - Cp_lower (m,) with respect to the unknowns, at a solution x0.

    d(|v_l|^2 - |v_u|^2) / U0^2 = 2 (v_l . dv_l - v_u . dv_u) / U0^2, with dv = G dx the surface
    gradient of the change of the trailing-edge doublets.

    Attributes
    ----------
    upper_velocity, lower_velocity : (m, 3)
        Trailing-edge velocities at x0, m/s.
    upper_rows, lower_rows
        The surface-gradient rows (CSR, 3 m x n_body) of the trailing-edge panels.
    factor
        2 / U0^2, s^2/m^2.
    """

    upper_velocity: FloatArray
    lower_velocity: FloatArray
    upper_rows: csr_matrix
    lower_rows: csr_matrix
    factor: float

    @classmethod
    def at(
        cls, velocities: TrailingEdgeVelocities, gradient: SurfaceGradient, trailing: TrailingEdge, speed: float
    ) -> KuttaRows:
        """J_x at the solution the velocities were built from (their offsets)."""
        return cls(
            velocities.upper_offset,
            velocities.lower_offset,
            gradient.rows(trailing.upper_panels),
            gradient.rows(trailing.lower_panels),
            2.0 / speed**2,
        )

    def __call__(self, vector: FloatArray) -> FloatArray:
        """J_x vector (m,) for a vector whose first n_body entries are body doublets."""
        body_part = vector[: self.upper_rows.shape[1]]
        change_upper = (self.upper_rows @ body_part).reshape(-1, 3)
        change_lower = (self.lower_rows @ body_part).reshape(-1, 3)
        return self.factor * (
            np.einsum("ij,ij->i", self.lower_velocity, change_lower)
            - np.einsum("ij,ij->i", self.upper_velocity, change_upper)
        )


@dataclass(frozen=True)
class QuasiNewtonSolution:
    """The end of the quasi-Newton Kutta steps of a re-solve.

    Attributes
    ----------
    solution : (N,), delta : (m,)
        Unknowns and wake corrections.
    iterations
        Quasi-Newton steps taken.
    history
        Max |Cp_upper - Cp_lower| after the first solve and after each step.
    gmres_iterations
        Krylov iterations of the re-solves after the steps (the first solve's are not counted).
    converged
        False when a re-solve did not converge (the caller factorizes afresh).
    time_s
        Time spent measuring the pressure jump, s.
    """

    solution: FloatArray
    delta: FloatArray
    iterations: int
    history: tuple[float, ...]
    gmres_iterations: int
    converged: bool
    time_s: float

    @classmethod
    def without_steps(cls, first: KrylovSolution, delta: FloatArray) -> QuasiNewtonSolution:
        """The first solution as it is (a body without a trailing edge)."""
        return cls(first.solution, delta, 0, (), 0, first.converged, 0.0)


def quasi_newton_kutta(
    jump_of: Callable[[FloatArray], FloatArray],
    resolve: Callable[[FloatArray, FloatArray], KrylovSolution],
    jacobian: FloatArray,
    sensitivity: FloatArray,
    first: KrylovSolution,
    delta: FloatArray,
    settings: BemSettings,
) -> QuasiNewtonSolution:
    """Quasi-Newton steps on delta with a stale Jacobian, each followed by a re-solve.

    Parameters
    ----------
    jump_of
        x (N,) -> Cp_upper - Cp_lower (m,).
    resolve
        (delta, start) -> the solution of A x = b - W delta from the iterate ``start``.
    jacobian : (m, m)
        d jump / d delta (stale); step = -jacobian^-1 jump.
    sensitivity : (N, m)
        Stale X = -A^-1 W: x + X step predicts the next solution (the re-solve's start).
    first
        The solution at ``delta`` (m,). Nothing is done if it did not converge.
    settings
        ``kutta`` (with the linear condition the jump is measured once), ``kutta_tolerance`` and
        ``kutta_max_iterations`` (then `ConvergenceError`).
    """
    solution, converged = first.solution, first.converged
    history: list[float] = []
    iterations = gmres_iterations = 0
    elapsed = 0.0
    while converged:
        tick = time.perf_counter()
        jump = jump_of(solution)
        history.append(float(np.max(np.abs(jump))))
        elapsed += time.perf_counter() - tick
        if settings.kutta is KuttaCondition.LINEAR or history[-1] <= settings.kutta_tolerance:
            break
        if iterations >= settings.kutta_max_iterations:
            raise _too_many_iterations("pressure Kutta condition (re-solve)", history, settings)
        step = -np.linalg.solve(jacobian, jump)
        delta = delta + step
        solution = solution + sensitivity @ step  # predictor for the re-solve
        iterations += 1
        solved = resolve(delta, solution)
        solution, converged = solved.solution, solved.converged
        gmres_iterations += solved.iterations
    return QuasiNewtonSolution(solution, delta, iterations, tuple(history), gmres_iterations, converged, elapsed)
