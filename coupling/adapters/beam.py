"""The 1D equivalent beam as a coupled structural model (seed paper §3.4.2).

Loads: the fluid forces, computed on the current fluid mesh and applied at the undeformed (sub-)face
centers (`coupling.transfer.forces`), are projected on the beam nodes with the paper's Eq. 7-11
(`beam1d.projected_point_forces`), then added to the weight and buoyancy. Shape: every fluid vertex
moves with the section it belongs to (`beam1d.displaced_points`, rigid sections). The beam is solved
from its undeformed configuration every time, linear or geometrically nonlinear as the case says.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

import beam1d
from beam1d import BeamLoads, BeamModel, BeamSolution
from beam1d.settings import BeamSettings
from coupling.interfaces import FloatArray, FluidLoads, StationMotion, StructuralModelKind
from coupling.settings import CouplingSettings
from coupling.transfer.forces import FaceForces, PointForces, SubfaceForces
from foiltools.errors import InputError

__all__ = ["BeamState", "BeamStructure", "PointForceSource"]


class PointForceSource(Protocol):
    """Turns fluid loads into concentrated forces at fixed undeformed points (`FaceForces`, `SubfaceForces`)."""

    @property
    def reference_centers(self) -> FloatArray:
        """Undeformed application points (n, 3) of the fluid forces, m."""
        ...

    def point_forces(self, loads: FluidLoads) -> PointForces:
        """The fluid loads as concentrated forces at the application points."""
        ...


@dataclass(frozen=True)
class BeamState:
    """A solved beam.

    Attributes
    ----------
    solution
        The beam1d solution.
    tip_displacement : (3,)
        Displacement of the tracked tip point, m.
    point_forces
        The fluid forces this solve was given (undeformed application points).
    diagnostics
        ``projection_force_error``: |sum of the nodal forces - sum of the point forces| / |sum of the
        point forces| (Eq. 8-9 conserve it to round-off), ``projection_moment_error`` likewise about the
        root, and ``newton_iterations``.
    """

    solution: BeamSolution
    tip_displacement: FloatArray
    point_forces: PointForces
    diagnostics: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class BeamStructure:
    """A beam1d model with its load transfer, gravity and buoyancy: a `coupling.interfaces.StructuralModel`.

    Attributes
    ----------
    model
        The beam.
    forces
        How fluid loads become point forces (`SubfaceForces` for the panel method, `FaceForces` for strip theory).
    settings
        Linear or nonlinear solve (``settings.nonlinear``), load steps, Newton tolerance.
    static_loads
        Loads present in every solve (weight and buoyancy), or None.
    tracked_point : (2,)
        Section coordinates (x, z) of the point whose motion is reported at stations and at the tip
        (e.g. mid-chord on the chord line); default the reference line.
    """

    model: BeamModel
    forces: PointForceSource
    settings: BeamSettings = BeamSettings()
    static_loads: BeamLoads | None = None
    tracked_point: FloatArray | None = None
    description: Mapping[str, Any] = field(default_factory=dict)
    time_s: Mapping[str, float] = field(default_factory=dict)

    kind = StructuralModelKind.BEAM

    def __post_init__(self) -> None:
        if self.static_loads is not None and self.static_loads.n_nodes != self.model.n_nodes:
            raise InputError("static_loads", f"expected loads on {self.model.n_nodes} nodes")

    @classmethod
    def prepare(
        cls, model: BeamModel, fluid: Any, settings: BeamSettings, coupling: CouplingSettings, chord: float
    ) -> BeamStructure:
        """The beam coupled to a panel method's mesh (seed paper §3.4.2), tracking the mid-chord point.

        Parameters
        ----------
        model
            The beam (its K45 correction, ``k45_scale``, is recorded).
        fluid
            A fluid model with ``reference_vertices``, ``faces`` and ``reference_centers`` (foil frame).
        settings
            The beam's solver settings (linear or nonlinear).
        coupling
            ``cut_panels``: cut the panels at the planes through the beam nodes, or apply each panel's
            force at its center.
        chord
            Root chord, m: the tracked point is the mid-chord on the chord line.
        """
        start = time.perf_counter()
        description: dict[str, Any] = {"model": cls.kind.value, "n_fluid_panels": len(fluid.faces)}
        forces: PointForceSource
        if coupling.cut_panels:
            tangents = model.tangents
            normals = np.vstack([tangents[:1], 0.5 * (tangents[:-1] + tangents[1:]), tangents[-1:]])
            subfaces = SubfaceForces.from_mesh(fluid.reference_vertices, fluid.faces, model.nodes, normals)
            description["n_subfaces"] = subfaces.subdivision.n_subfaces
            forces = subfaces
        else:
            forces = FaceForces(fluid.reference_centers)
        description.update(
            n_beam_elements=model.n_elements,
            k45_scale=model.k45_scale,
            nonlinear=settings.nonlinear,
            cut_panels=coupling.cut_panels,
        )
        return cls(
            model,
            forces,
            settings,
            None,
            np.array([0.5 * float(chord), 0.0]),
            description=description,
            time_s={"transfer": time.perf_counter() - start},
        )

    def with_weight_and_buoyancy(self, condition: Any, water: Any) -> BeamStructure:
        """The beam with its weight and buoyancy at the condition's angle and depth."""
        gravity = condition.vectors_to_foil_frame(np.array([[0.0, 0.0, -water.gravity]]))[0]
        static = beam1d.weight_and_buoyancy(self.model, gravity, water.density)
        return dataclasses.replace(self, static_loads=static)

    def wetted_points(self) -> FloatArray:
        """The undeformed application points of the fluid forces, m."""
        return np.asarray(self.forces.reference_centers)

    def section_point(self, y: float) -> FloatArray:
        """The tracked point (3,) of the section at span station y, undeformed, m."""
        nodes = self.model.nodes
        element = int(np.clip(np.searchsorted(nodes[:, 1], y) - 1, 0, self.model.n_elements - 1))
        xi = (y - nodes[element, 1]) / (nodes[element + 1, 1] - nodes[element, 1])
        foot = nodes[element] + xi * (nodes[element + 1] - nodes[element])
        if self.tracked_point is None:
            return foot
        offset = self.model.section_offsets(np.asarray(self.tracked_point, dtype=float), np.array([element]))[0]
        return foot + offset

    def solve(self, loads: FluidLoads) -> BeamState:
        """Beam equilibrium under the fluid loads (carried to the undeformed centers) and the static loads."""
        point_forces = self.forces.point_forces(loads)
        projected = beam1d.projected_point_forces(self.model, point_forces.points, point_forces.forces)
        total = projected if self.static_loads is None else projected + self.static_loads
        solution = beam1d.solve(self.model, total, self.settings)
        tip = self.section_point(float(self.model.nodes[-1, 1]))
        tip_displacement = beam1d.displaced_points(solution, tip[None, :])[0] - tip
        root = self.model.nodes[0]
        resultant = projected.resultant(self.model, root)
        force, moment = point_forces.total_force, point_forces.moment(root)
        diagnostics = {
            "projection_force_error": _relative(resultant[:3] - force, force),
            "projection_moment_error": _relative(resultant[3:] - moment, moment),
            "newton_iterations": float(len(solution.history)),
        }
        return BeamState(solution, tip_displacement, point_forces, diagnostics)

    def displaced(self, state: BeamState, points: FloatArray) -> FloatArray:
        """Points of the undeformed foil moved rigidly with their sections (beam reconstruction)."""
        return beam1d.displaced_points(state.solution, points)

    def station_motion(self, state: BeamState, y: float) -> StationMotion:
        """Vertical displacement of the tracked point and twist of the section at y."""
        return beam1d.station_motion(state.solution, y, self.section_point(y))


def _relative(difference: FloatArray, reference: FloatArray) -> float:
    scale = float(np.linalg.norm(reference))
    return float(np.linalg.norm(difference)) / scale if scale > 0.0 else float(np.linalg.norm(difference))
