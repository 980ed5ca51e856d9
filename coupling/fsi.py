"""Quasi-static FSI of a case with either structural model, reported as the experiment reports it.

For one flow condition (seed paper §3.4 and §4.1):

1. **Reference state**: the structure under its weight and buoyancy alone (no flow) at the condition's
   angle and depth. "A value of displacement relative to the reference configuration (where the foil
   is only subjected to its buoyancy) is obtained by subtracting the displacement computed with flow
   velocity with the displacement computed without flow velocity." (§4.1)
2. **Archimede shaped**: one rigid BEM solve on the buoyancy-deformed shape (§4.3, Figure 18): the lift
   the foil would have if the flow did not deform it further.
3. **Coupled solve** (`coupling.loop.couple`): initial BEM on the undeformed foil, then structure,
   deformation, BEM, ... with weight and buoyancy present in every structural solve.
4. **Outputs**: station (1.19 m) vertical displacement and twist, absolute and relative to the reference
   state; tip motion; C_L; forces; iterations; timings; settings.

`run_fsi` takes a prepared structure (`coupling.adapters`: the beam or the 3D foil with their
transfers, any `HydrofoilStructure`) and a prepared fluid model; the application builds them from a
case and its settings (`foilfsi.runs`). The bend-twist ratio of a sweep of runs is
`hydrofoil.fit_bend_twist` of their relative station responses (deg/m, paper Table 4).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from coupling.interfaces import (
    FloatArray,
    FluidLoads,
    HydrofoilFluid,
    HydrofoilStructure,
    StationMotion,
    StructuralModelKind,
)
from coupling.loop import CouplingResult, IterationRecord, couple
from coupling.settings import CouplingSettings
from foiltools.errors import InputError
from foiltools.timing import Timer
from hydrofoil.case import Case
from hydrofoil.flow import FlowCondition

__all__ = [
    "FsiResult",
    "loads_at_rest",
    "run_fsi",
]


@dataclass(frozen=True)
class FsiResult:
    """A converged quasi-static FSI solution at one condition.

    Attributes
    ----------
    model
        1D or 3D.
    condition
        Speed, angle of attack and depth.
    iterations
        Coupling iterations.
    station, reference_station
        Station response with flow (absolute: flow, weight and buoyancy) and in the no-flow reference
        state.
    tip_displacement, reference_tip_displacement : (3,)
        Tip (mid-chord) displacement with flow and in the reference state, foil frame, m.
    tip_twist_deg, reference_tip_twist_deg
        Tip twist with flow and in the reference state, deg, nose-up positive.
    cl
        Lift coefficient of the last fluid solve.
    initial_cl
        Lift coefficient on the undeformed foil (first fluid solve).
    archimede_cl
        Lift coefficient of the rigid foil with the buoyancy-deformed shape (None when not computed).
    force : (3,)
        Hydrodynamic force in the flow frame [drag, side, lift], N.
    dominant_eigenvalue
        Estimated dominant eigenvalue of the coupled fixed-point map (< 1: statically stable).
    history
        One record per iteration (plain dicts).
    time_s
        Wall times, s.
    settings
        Coupling settings and model sizes.
    loads
        The last fluid loads (foil frame; not part of `as_dict`).
    """

    model: StructuralModelKind
    condition: FlowCondition
    iterations: int
    station: StationMotion
    reference_station: StationMotion
    tip_displacement: FloatArray
    reference_tip_displacement: FloatArray
    tip_twist_deg: float
    reference_tip_twist_deg: float
    cl: float
    initial_cl: float
    archimede_cl: float | None
    force: FloatArray
    dominant_eigenvalue: float | None
    history: tuple[Mapping[str, Any], ...]
    time_s: Mapping[str, float]
    settings: Mapping[str, Any]
    loads: FluidLoads | None = field(default=None, repr=False, compare=False)

    @property
    def converged(self) -> bool:
        """Always True (a run that does not converge raises)."""
        return True

    @property
    def relative(self) -> StationMotion:
        """Station response relative to the reference state (what the laser sheet measures)."""
        return self.station.relative_to(self.reference_station)

    @property
    def divergence_speed_estimate(self) -> float | None:
        """U / sqrt(dominant eigenvalue), m/s: the static divergence speed of the linearised coupled model.

        The eigenvalue of a model linear in the dynamic pressure grows as q = rho U^2 / 2 and reaches 1
        at divergence. With the free surface the BEM also depends on the Froude number, so this is the
        divergence speed at the current Froude number's wave pattern, an estimate.
        """
        eigenvalue = self.dominant_eigenvalue
        if eigenvalue is None or eigenvalue <= 0.0:
            return None
        return float(self.condition.speed / np.sqrt(eigenvalue))

    @property
    def relative_tip_displacement(self) -> FloatArray:
        """Tip displacement relative to the reference state, m."""
        return self.tip_displacement - self.reference_tip_displacement

    def as_dict(self) -> dict[str, Any]:
        """The ``fsi`` JSON record of docs/cli.md, plus extras."""

        def station(response: StationMotion) -> dict[str, float]:
            return {
                "y_m": response.y,
                "vertical_displacement_m": response.vertical_displacement,
                "twist_deg": response.twist_deg,
            }

        return {
            "model": self.model.value,
            "converged": True,
            "iterations": self.iterations,
            "history": [dict(record) for record in self.history],
            "relative": {
                "station": station(self.relative),
                "tip": {
                    "displacement_m": self.relative_tip_displacement.tolist(),
                    "twist_deg": self.tip_twist_deg - self.reference_tip_twist_deg,
                },
            },
            "absolute": {
                "station": station(self.station),
                "tip": {"displacement_m": self.tip_displacement.tolist(), "twist_deg": self.tip_twist_deg},
            },
            "reference": {
                "station": station(self.reference_station),
                "tip": {
                    "displacement_m": self.reference_tip_displacement.tolist(),
                    "twist_deg": self.reference_tip_twist_deg,
                },
            },
            "cl": self.cl,
            "initial_cl": self.initial_cl,
            "archimede_cl": self.archimede_cl,
            "force_n": self.force.tolist(),
            "condition": {
                "speed_m_s": self.condition.speed,
                "alpha_deg": self.condition.alpha_deg,
                "depth_m": self.condition.depth,
            },
            "dominant_eigenvalue": self.dominant_eigenvalue,
            "divergence_speed_estimate_m_s": self.divergence_speed_estimate,
            "time_s": dict(self.time_s),
            "settings": dict(self.settings),
        }


def loads_at_rest(fluid: HydrofoilFluid) -> FluidLoads:
    """Zero fluid loads on the undeformed mesh of ``fluid``: the no-flow reference solve's input."""
    vertices = fluid.reference_vertices
    centers = fluid.reference_centers
    return FluidLoads(
        vertices=vertices,
        centers=centers,
        area_vectors=fluid.reference_area_vectors,
        forces=np.zeros_like(centers),
        total_force=np.zeros(3),
        lift_coefficient=0.0,
        pressure=np.zeros(len(centers)),
    )


def _settings_record(settings: CouplingSettings) -> dict[str, Any]:
    return {key: getattr(value, "value", value) for key, value in dataclasses.asdict(settings).items()}


def run_fsi(
    case: Case,
    structure: HydrofoilStructure,
    fluid: HydrofoilFluid,
    settings: CouplingSettings,
    *,
    archimede: bool = True,
    on_iteration: Callable[[IterationRecord], None] | None = None,
) -> FsiResult:
    """Quasi-static FSI of a case at the fluid model's condition (reference state, Archimede shape, coupled solve).

    Parameters
    ----------
    case
        The case: its water (weight and buoyancy), span and measurement station.
    structure
        The structural model prepared for ``fluid``'s mesh (without weight and buoyancy: they are added
        here for the condition).
    fluid
        The fluid model at one flow condition (its ``condition``), e.g. `coupling.adapters.panels.PanelMethodFluid`.
    settings
        The coupling loop's tolerances, iterations and relaxation.
    archimede
        Also solve the rigid foil on the buoyancy-deformed shape.
    on_iteration
        Called with each coupling iteration record.

    Raises
    ------
    ConvergenceError
        Not converged (or `coupling.loop.StaticDivergenceError`); carries the history.
    """
    condition = fluid.condition
    if condition.speed <= 0.0:
        raise InputError("--speed", f"expected a flow speed > 0 m/s for a coupled run, got {condition.speed}")
    timer = Timer()
    adapter = structure.with_weight_and_buoyancy(condition, case.water)
    station_y = case.station_y
    span = case.foil.span

    with timer("reference"):
        reference_state = adapter.solve(loads_at_rest(fluid))
        reference_station = adapter.station_motion(reference_state, station_y)
        reference_tip = adapter.station_motion(reference_state, span)

    archimede_cl = None
    if archimede:
        with timer("archimede"):
            shape = adapter.displaced(reference_state, fluid.reference_vertices)
            archimede_cl = float(fluid.solve(shape).lift_coefficient)

    result: CouplingResult = couple(adapter, fluid, settings, on_iteration=on_iteration)
    station = adapter.station_motion(result.state, station_y)
    tip = adapter.station_motion(result.state, span)
    force_flow = condition.vectors_to_flow_frame(result.loads.total_force[None, :])[0]
    times = {**timer.times, **{f"coupling_{key}": value for key, value in result.time_s.items()}}
    times["total"] = timer.total
    return FsiResult(
        model=structure.kind,
        condition=condition,
        iterations=result.iterations,
        station=station,
        reference_station=reference_station,
        tip_displacement=np.asarray(result.state.tip_displacement, dtype=float),
        reference_tip_displacement=np.asarray(reference_state.tip_displacement, dtype=float),
        tip_twist_deg=tip.twist_deg,
        reference_tip_twist_deg=reference_tip.twist_deg,
        cl=float(result.loads.lift_coefficient),
        initial_cl=float(result.initial_loads.lift_coefficient),
        archimede_cl=archimede_cl,
        force=force_flow,
        dominant_eigenvalue=result.dominant_eigenvalue,
        history=tuple(result.history_dicts()),
        time_s=times,
        settings={"coupling": _settings_record(settings), **structure.description},
        loads=result.loads,
    )
