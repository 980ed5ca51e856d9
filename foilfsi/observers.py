"""Observers of a coupled run: what the loop solved, kept as it goes, for the recordings.

`coupling.fsi.run_fsi` sees an `ObservedFluid` as a `coupling.interfaces.FluidModel` and an
`ObservedStructure` as a `coupling.interfaces.HydrofoilStructure`; both pass every call through and
remember what was solved: the panels' vertices and loads of each fluid solve, the state of each
structural solve. `coupled_run_fields` turns them into the fields of every iteration (no solve is
repeated for the recording).

Order of the solves in one run (`coupling.fsi.run_fsi`, `coupling.loop.couple`): the structure's
no-flow reference state, the fluid's Archimede solve (when asked), the initial fluid solve on the
undeformed foil, then per iteration I = 1..N one structural solve (state_I = structure(loads_(I-1)))
and one fluid solve (loads_I on the relaxed shape). So the last N structural states and the last
N + 1 fluid solves are the coupled iterations.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from coupling.interfaces import FluidLoads, HydrofoilStructure, StationMotion, StructuralModelKind
from fem3d.settings import MeshLevel
from foilfsi.fields import FaceField, ModelFields, Spanwise
from foilfsi.setup import CaseSetup
from foiltools.arrays import FloatArray

__all__ = ["FluidSolve", "ObservedFluid", "ObservedStructure", "coupled_run_fields"]


@dataclass(frozen=True)
class FluidSolve:
    """One fluid solve of a coupled run: the foil-frame panel vertices (n_vertices, 3), m, and the loads."""

    vertices: FloatArray
    loads: FluidLoads


class ObservedFluid:
    """A prepared `coupling.adapters.panels.PanelMethodFluid` that remembers its solves.

    Parameters
    ----------
    fluid
        The panel method at one condition (shared between runs; only this run's solves are kept here).
    keep
        Keep the vertices and loads of every solve (False: pass through only).
    """

    def __init__(self, fluid: Any, *, keep: bool = True) -> None:
        self.fluid = fluid
        self.keep = keep
        self.solves: list[FluidSolve] = []

    @property
    def reference_vertices(self) -> FloatArray:
        """Undeformed panel vertices (n_vertices, 3), foil frame, m."""
        return self.fluid.reference_vertices

    @property
    def reference_centers(self) -> FloatArray:
        """Undeformed panel centers (n_panels, 3), foil frame, m."""
        return self.fluid.reference_centers

    @property
    def reference_area_vectors(self) -> FloatArray:
        """Undeformed panel area vectors (n_panels, 3), foil frame, m^2."""
        return self.fluid.reference_area_vectors

    @property
    def faces(self) -> NDArray[np.int64]:
        """Panel vertex indices (n_panels, 4)."""
        return self.fluid.faces

    @property
    def condition(self) -> Any:
        """The flow condition."""
        return self.fluid.condition

    def solve(self, vertices: FloatArray) -> FluidLoads:
        """Solve on these foil-frame vertices (n_vertices, 3) and remember the vertices and loads."""
        loads = self.fluid.solve(vertices)
        if self.keep:
            self.solves.append(FluidSolve(np.array(vertices, dtype=float), loads))
        return loads

    def free_surface(self) -> FaceField | None:
        """The free-surface elevation of the latest solve, flow frame (z = 0 the undisturbed surface), m per
        panel; None without a free surface or before any solve.
        """
        result = self.fluid.last_result
        grid = None if result is None else result.problem.free_surface_grid
        if grid is None or np.size(result.free_surface_elevation) == 0:
            return None
        mesh = grid.mesh
        return FaceField(
            np.asarray(mesh.vertices, dtype=float),
            np.asarray(mesh.quads, dtype=np.int64),
            np.asarray(result.free_surface_elevation, dtype=float),
        )


class ObservedStructure:
    """A `coupling.interfaces.HydrofoilStructure` that remembers the state of each structural solve.

    The model with weight and buoyancy (`with_weight_and_buoyancy`, what the run solves) is observed
    too and writes into the same list.
    """

    def __init__(self, structure: HydrofoilStructure, *, keep: bool = True, states: list[Any] | None = None) -> None:
        self.structure = structure
        self.keep = keep
        self.states: list[Any] = [] if states is None else states

    @property
    def kind(self) -> StructuralModelKind:
        """Which structural model this is."""
        return self.structure.kind

    @property
    def description(self) -> Mapping[str, Any]:
        """Sizes and settings of the model and its transfers."""
        return self.structure.description

    @property
    def time_s(self) -> Mapping[str, float]:
        """What preparing the model took, s."""
        return self.structure.time_s

    @property
    def model(self) -> Any:
        """The structural model itself (`beam1d.BeamModel` or `fem3d.FoilModel`)."""
        return self.structure.model

    def with_weight_and_buoyancy(self, condition: Any, water: Any) -> ObservedStructure:
        """The observed model with its weight and buoyancy at a condition, remembering into the same list."""
        return ObservedStructure(
            self.structure.with_weight_and_buoyancy(condition, water), keep=self.keep, states=self.states
        )

    def wetted_points(self) -> FloatArray:
        """Undeformed wetted points (n, 3), m."""
        return self.structure.wetted_points()

    def solve(self, loads: FluidLoads) -> Any:
        """Solve under the fluid loads and remember the state."""
        state = self.structure.solve(loads)
        if self.keep:
            self.states.append(state)
        return state

    def displaced(self, state: Any, points: FloatArray) -> FloatArray:
        """Points (n, 3) moved with the solved structure, m."""
        return self.structure.displaced(state, points)

    def station_motion(self, state: Any, y: float) -> StationMotion:
        """Vertical displacement and twist of the section at span station y (m)."""
        return self.structure.station_motion(state, y)


def coupled_run_fields(
    setup: CaseSetup,
    structure: ObservedStructure,
    fluid: ObservedFluid,
    iterations: int,
    level: MeshLevel,
) -> tuple[ModelFields, Spanwise]:
    """The fields of every iteration of a finished coupled run, from what its observers kept.

    Parameters
    ----------
    setup
        The case and its settings (the beam's surface grid, the spanwise stations).
    structure, fluid
        The run's observers (``keep=True``).
    iterations
        Coupling iterations N of the run (`coupling.fsi.FsiResult.iterations`).
    level
        The 3D mesh level whose node layers are the spanwise stations.

    Returns
    -------
    fields
        The final state's `ModelFields` (surface, centerline, pressure, free surface) with one snapshot
        per iteration in ``iterations``.
    spanwise
        Vertical displacement and twist along the span of the converged state (absolute: flow, weight
        and buoyancy), at the 3D mesh's node layers.
    """
    from foilfsi.structural_models import family, spanwise_stations

    if iterations < 1 or len(structure.states) < iterations or len(fluid.solves) < iterations + 1:
        raise ValueError(
            f"the observers hold {len(structure.states)} structural and {len(fluid.solves)} fluid solves, "
            f"fewer than a run of {iterations} iterations makes"
        )
    model_family = family(structure.kind)
    states = structure.states[-iterations:]
    fluid_solves = fluid.solves[-(iterations + 1) :]
    faces = np.asarray(fluid.faces, dtype=np.int64)
    chord = float(setup.case.foil.chord)
    snapshots = []
    for iteration, state in enumerate(states, start=1):
        solved = fluid_solves[iteration]
        # the panels in the flow frame (free surface z = 0), where the free surface is drawn too
        pressure = FaceField(
            fluid.condition.to_flow_frame(solved.vertices, chord), faces, np.asarray(solved.loads.pressure)
        )
        surface = model_family.coupled_fields(setup, structure, state, level)
        snapshots.append((iteration, surface.with_flow(pressure=pressure)))
    final = snapshots[-1][1]
    stations = spanwise_stations(setup, level)
    motions = [structure.station_motion(states[-1], float(y)) for y in stations]
    spanwise = Spanwise(
        tuple(stations.tolist()),
        tuple(m.vertical_displacement for m in motions),
        tuple(m.twist_deg for m in motions),
    )
    fields = final.with_flow(pressure=final.pressure, free_surface=fluid.free_surface(), iterations=tuple(snapshots))
    return fields, spanwise
