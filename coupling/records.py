"""The records of the partitioned loop: one per iteration, and the converged result."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from coupling.interfaces import FloatArray, FluidLoads, StructuralState

__all__ = ["CouplingResult", "IterationRecord"]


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
