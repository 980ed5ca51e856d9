"""The 3D foil (foam + laminated skin) as a coupled structural model (seed paper §3.4.1).

Loads: the pressure of each fluid face, computed on the current fluid mesh, is carried to the same face
of the **undeformed** fluid mesh ("the pressure values on each faces are transported to their
corresponding faces on the initial fluid mesh") and interpolated from there to the undeformed skin
faces by inverse distance weighting (`coupling.transfer.idw`); the force and moment conservation
errors of that step are recorded at every iteration. Shape: the skin-node displacements go to the
fluid vertices by RBF interpolation (`coupling.transfer.rbf`). Both transfer matrices are prepared
once, before the loop, because donors and receivers never move (the structure always starts from its
undeformed mesh).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from coupling.interfaces import FloatArray, FluidLoads, StationMotion, StructuralModelKind
from coupling.settings import CouplingSettings
from coupling.transfer.cutting import polygon_geometry
from coupling.transfer.idw import InverseDistanceWeighting, pressure_conservation
from coupling.transfer.linear import LinearTransfer
from coupling.transfer.rbf import RadialBasisTransfer
from coupling.transfer.strategies import transfer_strategies
from foiltools.errors import InputError

__all__ = ["Foil3dState", "Foil3dStructure"]


@dataclass(frozen=True)
class Foil3dState:
    """A solved 3D foil.

    Attributes
    ----------
    response
        The fem3d response (``skin_displacements`` at ``model.wetted_points``).
    tip_displacement : (3,)
        Displacement of the tip section's mid-chord point (least-squares rigid motion of the tip
        contour), m.
    skin_pressure : (n_skin_faces,)
        The pressure applied to the wetted skin faces, Pa.
    diagnostics
        ``idw_force_error``, ``idw_moment_error``, ``idw_torque_error`` (relative, resultants of the
        fluid faces' pressure against the skin faces' interpolated pressure, about the root mid-chord)
        and ``backward_error`` of the linear solve.
    """

    response: Any
    tip_displacement: FloatArray
    skin_pressure: FloatArray
    diagnostics: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Foil3dStructure:
    """A fem3d `FoilModel` with its IDW and RBF transfers: a `coupling.interfaces.StructuralModel`.

    Build it with `Foil3dStructure.prepare`.

    Attributes
    ----------
    model
        The assembled and factorized fem3d model.
    fluid_vertices : (n_vertices, 3)
        Undeformed fluid surface vertices (foil frame), m: the receivers of the RBF.
    fluid_centers, fluid_area_vectors : (n_faces, 3)
        Undeformed fluid face centers (m) and area vectors (m^2): the IDW donors.
    pressure_transfer
        IDW weights, fluid faces -> skin faces.
    displacement_transfer
        RBF weights, skin points -> fluid vertices.
    static_load : (n_full,) or None
        Load vector present in every solve (weight and buoyancy).
    skin_centers, skin_area_vectors : (n_skin_faces, 3)
        Undeformed wetted skin faces.
    moment_point : (3,)
        Reference point of the recorded moment errors (root mid-chord), m.
    """

    model: Any
    fluid_vertices: FloatArray
    fluid_centers: FloatArray
    fluid_area_vectors: FloatArray
    pressure_transfer: LinearTransfer
    displacement_transfer: LinearTransfer
    static_load: FloatArray | None
    skin_centers: FloatArray
    skin_area_vectors: FloatArray
    moment_point: FloatArray
    rbf: RadialBasisTransfer = RadialBasisTransfer()
    description: Mapping[str, Any] = field(default_factory=dict)
    time_s: Mapping[str, float] = field(default_factory=dict)

    kind = StructuralModelKind.FOIL3D

    @classmethod
    def from_fluid(cls, model: Any, fluid: Any, settings: CouplingSettings, level_name: str) -> Foil3dStructure:
        """`prepare` for a fluid model's undeformed mesh, with the description and times of the results.

        Parameters
        ----------
        model
            A `fem3d.FoilModel` (its ``times`` are recorded as ``fem3d_*``).
        fluid
            A fluid model with ``reference_vertices``, ``reference_centers``, ``reference_area_vectors``
            and ``faces`` (foil frame).
        settings
            The transfer strategies (`transfer_strategies`).
        level_name
            The mesh level, recorded.
        """
        idw, rbf = transfer_strategies(settings)
        start = time.perf_counter()
        adapter = cls.prepare(
            model, fluid.reference_vertices, fluid.reference_centers, fluid.reference_area_vectors, idw=idw, rbf=rbf
        )
        elapsed = time.perf_counter() - start
        description = {
            "model": cls.kind.value,
            "n_fluid_panels": len(fluid.faces),
            "n_dofs": int(model.n_dofs),
            "n_skin_points": len(model.wetted_points),
            "level": level_name,
            "idw": {"neighbours": idw.neighbours, "power": idw.power},
            "rbf": {"kernel": settings.rbf_kernel.value, "neighbours": rbf.neighbours},
        }
        times = {f"fem3d_{key}": value for key, value in model.times.items()}
        return dataclasses.replace(adapter, description=description, time_s={**times, "transfer": elapsed})

    def with_weight_and_buoyancy(self, condition: Any, water: Any) -> Foil3dStructure:
        """The foil with its weight and buoyancy at the condition's angle and depth (`fem3d.FoilModel`)."""
        del water  # the 3D model takes the water of its own case
        static = self.model.gravity_load(condition) + self.model.buoyancy_load(condition)
        return dataclasses.replace(self, static_load=static)

    @classmethod
    def prepare(
        cls,
        model: Any,
        fluid_vertices: FloatArray,
        fluid_centers: FloatArray,
        fluid_area_vectors: FloatArray,
        *,
        idw: InverseDistanceWeighting | None = None,
        rbf: RadialBasisTransfer | None = None,
        static_load: FloatArray | None = None,
    ) -> Foil3dStructure:
        """Prepare both transfers for the undeformed fluid mesh of the coupled fluid model.

        Parameters
        ----------
        model
            A `fem3d.FoilModel`.
        fluid_vertices : (n_vertices, 3)
            Undeformed fluid vertices, foil frame, m.
        fluid_centers, fluid_area_vectors : (n_faces, 3)
            Undeformed fluid faces, foil frame.
        idw, rbf
            Transfer strategies (defaults: 4 neighbours, p = 2, same-side donors; thin-plate spline
            with a linear polynomial over 64 neighbours).
        static_load : (n_full,), optional
            Gravity and buoyancy load vector of ``model``.
        """
        idw = InverseDistanceWeighting() if idw is None else idw
        rbf = RadialBasisTransfer() if rbf is None else rbf
        skin_points = np.asarray(model.wetted_points, dtype=float)
        skin_faces = np.asarray(model.wetted_faces)
        skin_centers, skin_areas = polygon_geometry(skin_points, skin_faces)
        centers = np.asarray(fluid_centers, dtype=float)
        areas = np.asarray(fluid_area_vectors, dtype=float)
        pressure_transfer = idw.prepared(centers, skin_centers, areas, skin_areas)
        displacement_transfer = rbf.prepared(skin_points, np.asarray(fluid_vertices, dtype=float))
        case = model.case
        root = case.foil.section_to_global(0.0, np.array([[0.5 * case.foil.chord, 0.0]]))[0]
        if static_load is not None and np.shape(static_load) != (model.layout.n_full,):
            raise InputError("static_load", f"expected a full load vector of length {model.layout.n_full}")
        return cls(
            model=model,
            fluid_vertices=np.asarray(fluid_vertices, dtype=float),
            fluid_centers=centers,
            fluid_area_vectors=areas,
            pressure_transfer=pressure_transfer,
            displacement_transfer=displacement_transfer,
            static_load=None if static_load is None else np.asarray(static_load, dtype=float),
            skin_centers=skin_centers,
            skin_area_vectors=skin_areas,
            moment_point=root,
            rbf=rbf,
        )

    def wetted_points(self) -> FloatArray:
        """The undeformed skin points, m."""
        return np.asarray(self.model.wetted_points)

    def solve(self, loads: FluidLoads) -> Foil3dState:
        """Foil equilibrium under the fluid pressure carried to the undeformed skin, plus weight and buoyancy."""
        if loads.pressure is None:
            raise InputError("loads.pressure", "the 3D model takes pressures; this fluid model gives forces only")
        if len(loads.pressure) != len(self.fluid_centers):
            raise InputError("loads.pressure", f"expected {len(self.fluid_centers)} face pressures")
        skin_pressure = self.pressure_transfer.apply(loads.pressure)
        load = self.model.pressure_load(skin_pressure)
        if self.static_load is not None:
            load = load + self.static_load
        response = self.model.solve(load)
        tip = self.model.tip_motion(response)
        errors = pressure_conservation(
            self.fluid_centers,
            self.fluid_area_vectors,
            loads.pressure,
            self.skin_centers,
            self.skin_area_vectors,
            skin_pressure,
            self.moment_point,
        )
        diagnostics = {**errors.as_dict("idw_"), "backward_error": float(response.backward_error)}
        return Foil3dState(response, np.asarray(tip.displacement, dtype=float), skin_pressure, diagnostics)

    def displaced(self, state: Foil3dState, points: FloatArray) -> FloatArray:
        """Points moved with the skin by RBF interpolation (prepared for the fluid vertices)."""
        targets = np.asarray(points, dtype=float)
        if targets.shape == self.fluid_vertices.shape and np.array_equal(targets, self.fluid_vertices):
            transfer = self.displacement_transfer
        else:
            transfer = self.rbf.prepared(self.wetted_points(), targets)
        return targets + transfer.apply(state.response.skin_displacements)

    def station_motion(self, state: Foil3dState, y: float) -> StationMotion:
        """Least-squares rigid motion of the section at y (a node layer of the mesh)."""
        return self.model.section_motion(state.response, y)
