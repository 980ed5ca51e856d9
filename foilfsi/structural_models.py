"""The two structural models of the application, each behind one object: the beam and the 3D foil.

`family(kind)` is the one place where the model kind a user names (``--model 1d`` / ``3d``,
`coupling.interfaces.StructuralModelKind`) becomes code. A `StructuralModelFamily` builds its model
from a case setup (`build`), solves it under a named load (`structure_result`: the record of
``foilfsi structure`` and of the compare study, one builder per model), samples it along the span and
draws its surface for the recordings (`spanwise`, `fields`), and prepares it for coupling (`prepared`).
Everything else (the commands, the compare study, the suite, the sweeps) asks the family and never
which model it is.

Signs and points (docs/conventions.md): displacements are those of the mid-chord point on the chord
line of a section, positive up; twist is the rotation of the chord line in the vertical plane,
nose-up positive.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from coupling.interfaces import HydrofoilStructure, StructuralModelKind
from fem3d.settings import MeshLevel
from foilfsi.fields import ModelFields, Spanwise, SurfaceState
from foilfsi.setup import CaseSetup
from foiltools.arrays import FloatArray
from foiltools.timing import Timer
from hydrofoil.case import Case
from hydrofoil.loads import LoadCase, LoadKind

__all__ = [
    "BEND_TWIST_FORCES_N",
    "BeamFamily",
    "Built",
    "FoilFamily",
    "SectionAnalysis",
    "StructuralModelFamily",
    "StructureResult",
    "analysed_sections",
    "family",
    "mid_chord_points",
    "spanwise_stations",
]


#: Tip forces of the beam's bend-twist ratio in ``foilfsi structure`` (two, N; small: the slope is linear).
BEND_TWIST_FORCES_N = (10.0, 20.0)
# The 1D reconstructed surface (and its VTU): sections along the span, points per side of each section.
SURFACE_SECTIONS, SURFACE_POINTS_PER_SIDE = 45, 40


def mid_chord_points(case: Case, stations: FloatArray) -> FloatArray:
    """The mid-chord point on the chord line of each station (k, 3), foil frame, m."""
    return np.array([case.foil.chord_midpoint(float(y)) for y in stations])


def spanwise_stations(setup: CaseSetup, level: MeshLevel) -> FloatArray:
    """Span stations (m) of the spanwise curves: the node layers of the 3D mesh at ``level`` (graded toward
    root and tip, one on the measurement station), where both models report their section motion.
    """
    from fem3d import span_layer_positions

    settings = setup.fem3d
    case = setup.case
    return span_layer_positions(
        case.foil.span, case.station_y, settings.sizes(level).span_layers, settings.span_grading
    )


def _surface_grid(case: Case, stations: FloatArray) -> FloatArray:
    """The 1D model's surface: the section contours (n_stations, n_contour, 3) at the given stations."""
    return np.stack(
        [
            case.foil.section_to_global(float(y), case.profile(float(y), SURFACE_POINTS_PER_SIDE).points)
            for y in stations
        ]
    )


@dataclass(frozen=True)
class Built:
    """A built structural model and what building it took.

    Attributes
    ----------
    model
        A `beam1d.BeamModel` or a `fem3d.FoilModel`.
    time_s
        The build's stages, s: the beam's ``section``, ``clamp`` and ``build``; the 3D model's ``mesh``,
        ``assemble``, ``factorize`` and ``build``.
    """

    model: Any
    time_s: Mapping[str, float] = field(default_factory=dict)

    @property
    def total_time(self) -> float:
        """Building the model from nothing, s: the section stage (beam) and the build (the 3D model's mesh,
        assembly and factorization are part of its build).
        """
        return float(sum(self.time_s.get(stage, 0.0) for stage in ("section", "clamp", "build")))


@dataclass(frozen=True)
class StructureResult:
    """One structural model under one named load: the record of ``foilfsi structure`` and of compare.

    Attributes
    ----------
    kind
        The model.
    load
        The named load.
    station, tip
        Vertical displacement (m) and twist (deg) of the measurement station and of the tip section,
        with the model's extras (`record` lists them).
    n_dofs
        Unknowns of the model (free degrees of freedom).
    time_s
        Wall times of the stages, s.
    details
        The model's own keys of the record (elements, kinematics, mesh, ...), JSON-ready.
    station_extras, tip_extras
        The model's own keys of the station and tip records.
    """

    kind: StructuralModelKind
    load: LoadCase
    station_y: float
    station_vertical_displacement: float
    station_twist_deg: float
    tip_displacement: tuple[float, float, float]
    tip_twist_deg: float
    n_dofs: int
    time_s: Mapping[str, float]
    details: Mapping[str, Any] = field(default_factory=dict)
    station_extras: Mapping[str, Any] = field(default_factory=dict)
    tip_extras: Mapping[str, Any] = field(default_factory=dict)

    @property
    def total_time(self) -> float:
        """What one more load costs on the built model, or the whole run from scratch (``time_s["total"]``), s."""
        return float(self.time_s["total"])

    def as_record(self) -> dict[str, Any]:
        """The ``structure`` record of docs/cli.md."""
        return {
            "model": self.kind.value,
            "load": self.load.name,
            "station": {
                "y_m": self.station_y,
                "vertical_displacement_m": self.station_vertical_displacement,
                "twist_deg": self.station_twist_deg,
                **self.station_extras,
            },
            "tip": {"displacement_m": list(self.tip_displacement), "twist_deg": self.tip_twist_deg, **self.tip_extras},
            "n_dofs": self.n_dofs,
            **self.details,
            "time_s": dict(self.time_s),
        }


class StructuralModelFamily(Protocol):
    """What the application does with a structural model, whichever it is."""

    @property
    def kind(self) -> StructuralModelKind:
        """The model."""
        ...

    @property
    def title(self) -> str:
        """Its name in tables, legends and views."""
        ...

    @property
    def surface_name(self) -> str:
        """The entity name of its surface in the recordings (the 3D ``skin``, the beam's ``surface``)."""
        ...

    def build(self, setup: CaseSetup, level: MeshLevel, *, sections: Any = None) -> Built:
        """Build the model of a setup (the beam from its section analysis, the 3D model meshed,
        assembled and factorized).
        """
        ...

    def structure_result(
        self,
        setup: CaseSetup,
        built: Built,
        load: LoadCase,
        *,
        vtu: str | Path | None = None,
        bend_twist: bool = False,
    ) -> tuple[StructureResult, Any]:
        """Solve under a named load: the result and the solved state (for `spanwise` and `fields`)."""
        ...

    def spanwise(self, setup: CaseSetup, built: Built, state: Any, level: MeshLevel) -> Spanwise:
        """Section motions along the span at the 3D mesh's node layers."""
        ...

    def fields(self, setup: CaseSetup, built: Built, state: Any, level: MeshLevel) -> ModelFields:
        """The surface (and the beam's centerline) for the recording."""
        ...

    def coupled_fields(self, setup: CaseSetup, structure: Any, state: Any, level: MeshLevel) -> ModelFields:
        """The structure fields of one coupled iteration's state (of the prepared ``structure``)."""
        ...

    def prepared(self, setup: CaseSetup, built: Built, fluid: Any, level: MeshLevel) -> HydrofoilStructure:
        """The model coupled to a fluid model's mesh (its transfers prepared)."""
        ...


# --- the 1D beam -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BeamFamily:
    """The 1D equivalent beam (beam1d): section analysis, end compliance of the clamp, Timoshenko beam."""

    kind: StructuralModelKind = StructuralModelKind.BEAM
    title: str = "1D beam"
    surface_name: str = "surface"

    def build(self, setup: CaseSetup, level: MeshLevel, *, sections: Any = None) -> Built:
        """The beam; ``sections`` (a `SectionAnalysis` of `analysed_sections`) reuses a section stage."""
        from beam1d import beam_from_case

        del level  # the beam has no mesh levels
        analysis = sections if sections is not None else analysed_sections(setup)
        timer = Timer()
        with timer("build"):
            model = beam_from_case(
                setup.case,
                setup.beam,
                setup.section_mesh,
                sections=analysis.per_element,
                end_compliance=analysis.end_compliance,
            )
        return Built(model, {"section": analysis.section_time, "clamp": analysis.clamp_time, **timer.times})

    def structure_result(
        self, setup: CaseSetup, built: Built, load: LoadCase, *, vtu: str | Path | None = None, bend_twist: bool = False
    ) -> tuple[StructureResult, Any]:
        """The beam under a named load (linear or nonlinear as ``setup.beam`` says); with ``bend_twist``
        the bend-twist ratio of two tip forces (`beam1d.bend_twist.bend_twist_ratio`) as well.
        """
        from beam1d import foil_surface_grid, named_loads, solve, station_motion, tip_motion, write_vtu
        from beam1d.bend_twist import bend_twist_ratio

        case, model = setup.case, built.model
        timer = Timer()
        with timer("solve"):
            loads = named_loads(model, case, load)
            solution = solve(model, loads, setup.beam)
        tracked = mid_chord_points(case, np.array([case.station_y, case.foil.span]))
        station = station_motion(solution, case.station_y, tracked[0])
        tip = tip_motion(solution, tracked[1])
        times = {**built.time_s, "mesh": float(built.time_s.get("build", 0.0))}
        times["assemble"] = float(solution.time_s.get("assemble", 0.0))
        details: dict[str, Any] = {
            "n_elements": int(model.n_elements),
            "kinematics": solution.kinematics.value,
            "newton_iterations": sum(1 for record in solution.history if record.get("increment_norm", 0.0) > 0.0),
            "k45_scale": model.k45_scale,
            "shear_center_m": model.reference_points[0].tolist(),  # the reference line at the root element
            "tracked_point": "mid-chord on the chord line",
        }
        notes = [
            f"beam: {model.n_elements} elements along the shear center, {solution.kinematics.value} solve, "
            f"K45 x {details['k45_scale']:g}",
        ]
        if bend_twist:
            with timer("bend_twist"):
                ratio = bend_twist_ratio(model, case, forces=BEND_TWIST_FORCES_N, settings=setup.beam)
            times["bend_twist"] = timer.times["bend_twist"]
            details["bend_twist_ratio_deg_per_m"] = ratio.ratio_deg_per_m
            details["bend_twist"] = {
                "method": ratio.method,
                "forces_n": list(ratio.forces),
                "vertical_displacements_m": list(ratio.vertical_displacements),
                "twists_deg": list(ratio.twists_deg),
                "paper_abaqus_1d_deg_per_m": 35.2,
            }
            notes.append(
                f"bend-twist ratio {ratio.ratio_deg_per_m:.4g} deg/m ({ratio.method}; the paper's Abaqus 1D: "
                "35.2 deg/m)"
            )
        notes.append(f"section analysis {times.get('section', 0.0):.3g} s (not in build/solve)")
        if load.kind is LoadKind.REFERENCE:
            details["net_upward_force_n"] = float(loads.resultant(model)[2])
        if vtu is not None:
            write_vtu(vtu, solution, foil_surface_grid(case, SURFACE_SECTIONS, SURFACE_POINTS_PER_SIDE))
            details["vtu"] = str(vtu)
        details["notes"] = notes
        times.update(solve=timer.times["solve"], total=float(built.time_s["build"]) + timer.times["solve"])
        result = StructureResult(
            kind=self.kind,
            load=load,
            station_y=float(case.station_y),
            station_vertical_displacement=station.vertical_displacement,
            station_twist_deg=station.twist_deg,
            tip_displacement=(float(tip.displacement[0]), float(tip.displacement[1]), float(tip.displacement[2])),
            tip_twist_deg=tip.twist_deg,
            n_dofs=len(model.free_dofs),
            time_s=times,
            details=details,
            station_extras={
                "point_m": station.point.tolist(),
                "shear_center_vertical_displacement_m": float(station.reference_displacement[2]),
            },
            tip_extras={"point_m": tip.point.tolist()},
        )
        return result, solution

    def spanwise(self, setup: CaseSetup, built: Built, state: Any, level: MeshLevel) -> Spanwise:
        """The beam's section motion at the 3D mesh's layers (rigid sections, mid-chord point)."""
        from beam1d import station_motion

        stations = spanwise_stations(setup, level)
        tracked = mid_chord_points(setup.case, stations)
        motions = [station_motion(state, float(y), point) for y, point in zip(stations, tracked, strict=True)]
        return Spanwise(
            tuple(stations.tolist()),
            tuple(m.vertical_displacement for m in motions),
            tuple(m.twist_deg for m in motions),
        )

    def fields(self, setup: CaseSetup, built: Built, state: Any, level: MeshLevel) -> ModelFields:
        """The reconstructed surface (rigid sections at the 3D mesh's layers) and the centerline."""
        from beam1d import displaced_points
        from beam1d.output import surface_quads
        from foilfsi.recording import triangulated

        grid = _surface_grid(setup.case, spanwise_stations(setup, level))
        flat = grid.reshape(-1, 3)
        surface = SurfaceState(
            flat, triangulated(surface_quads(grid.shape[0], grid.shape[1])), displaced_points(state, flat) - flat
        )
        return ModelFields(
            surface=surface, centerline=state.model.nodes.copy(), centerline_displacement=state.displacements.copy()
        )

    def coupled_fields(self, setup: CaseSetup, structure: Any, state: Any, level: MeshLevel) -> ModelFields:
        """The reconstructed surface and centerline of a `coupling.adapters.beam.BeamState`."""
        return self.fields(setup, Built(structure.model), state.solution, level)

    def prepared(self, setup: CaseSetup, built: Built, fluid: Any, level: MeshLevel) -> HydrofoilStructure:
        """The beam coupled to the panels (cut at the beam-node planes)."""
        from coupling.adapters.beam import BeamStructure

        del level
        return BeamStructure.prepare(built.model, fluid, setup.beam, setup.coupling, setup.case.foil.chord)


@dataclass(frozen=True)
class SectionAnalysis:
    """The section stage of the beam: one `SectionProperties` per element and the clamp's end compliance.

    Attributes
    ----------
    per_element
        One per beam element, root first (one analysis repeated for a prismatic foil).
    stations : (k,)
        Span stations analysed, m.
    end_compliance
        The root clamp's (None for beam theory's free-warping clamp).
    section_time, clamp_time
        Seconds of the analyses and of the end compliance.
    """

    per_element: tuple[Any, ...]
    stations: tuple[float, ...]
    end_compliance: Any
    section_time: float
    clamp_time: float

    @property
    def total_time(self) -> float:
        """The section stage, s."""
        return self.section_time + self.clamp_time


def analysed_sections(setup: CaseSetup) -> SectionAnalysis:
    """The section analyses the beam takes its stiffness from: once for a prismatic foil, else at every
    element's mid-span (the paper's cuts, Figure 7), and the clamp's end compliance.
    """
    from beam1d.section import analyze, case_end_compliance, section_from_case
    from beam1d.settings import BeamClamp

    case, count = setup.case, setup.beam.n_elements
    timer = Timer()
    if case.foil.is_prismatic:
        stations = np.array([0.0])
    else:
        y = np.linspace(0.0, case.foil.span, count + 1)
        stations = 0.5 * (y[:-1] + y[1:])
    with timer("section"):
        analysed = [analyze(section_from_case(case, float(s)), setup.section_mesh) for s in stations]
    restraint = None
    with timer("clamp"):
        if setup.beam.clamp is not BeamClamp.FREE_WARPING:
            restraint = case_end_compliance(case, setup.section_mesh)
    section_time, clamp_time = timer.times["section"], timer.times["clamp"]
    per_element = tuple(analysed * count if case.foil.is_prismatic else analysed)
    return SectionAnalysis(per_element, tuple(stations.tolist()), restraint, section_time, clamp_time)


# --- the 3D foil -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FoilFamily:
    """The 3D reference model (fem3d): foam solid, laminated shell skin, tie, clamped root."""

    kind: StructuralModelKind = StructuralModelKind.FOIL3D
    title: str = "3D model"
    surface_name: str = "skin"

    def build(self, setup: CaseSetup, level: MeshLevel, *, sections: Any = None) -> Built:
        """Mesh, assemble, tie, clamp and factorize the 3D model at ``level``."""
        from fem3d import build_foil_model

        del sections  # the 3D model has no section stage
        timer = Timer()
        with timer("build"):
            model = build_foil_model(setup.case, settings=setup.fem3d, level=level)
        times: dict[str, float] = {
            key: float(model.times[key]) for key in ("mesh", "assemble", "factorize") if key in model.times
        }
        times["build"] = timer.times["build"]
        return Built(model, times)

    def structure_result(
        self, setup: CaseSetup, built: Built, load: LoadCase, *, vtu: str | Path | None = None, bend_twist: bool = False
    ) -> tuple[StructureResult, Any]:
        """The 3D model under a named load: the station and tip motions are least-squares rigid fits of
        the section's skin points (the laser sheet, seed paper §2.2).
        """
        from fem3d import write_vtu

        del bend_twist  # the beam's load family; the 3D model reports its sections only
        model = built.model
        timer = Timer()
        with timer("solve"):
            response = model.solve(model.load_vector(load))
        if vtu is not None:
            write_vtu(vtu, model, response)
        station, tip = model.station_motion(response), model.tip_motion(response)
        solve_time = timer.times["solve"]
        times = {**built.time_s, "solve": solve_time, "total": float(built.time_s["build"]) + solve_time}
        details: dict[str, Any] = {
            "mesh": {
                "level": model.mesh.level.value if model.mesh.level is not None else None,
                "element": model.space.element.value,
                "skin_model": model.skin_model.value,
                "solver": model.factorization.solver.value,
                "n_nodes": model.mesh.n_nodes,
                "n_tetrahedra": len(model.mesh.tetrahedra),
                "n_skin_faces": len(model.skin.faces),
                "element_size_m": model.mesh.element_size,
            },
            "backward_error": response.backward_error,
        }
        if vtu is not None:
            details["vtu"] = str(vtu)
        result = StructureResult(
            kind=self.kind,
            load=load,
            station_y=float(station.y),
            station_vertical_displacement=station.vertical_displacement,
            station_twist_deg=station.twist_deg,
            tip_displacement=(float(tip.displacement[0]), float(tip.displacement[1]), float(tip.displacement[2])),
            tip_twist_deg=tip.twist_deg,
            n_dofs=int(model.n_dofs),
            time_s=times,
            details=details,
            station_extras={
                "reference_point_m": station.point.tolist(),
                "rms_deviation_m": station.rms_deviation,
            },
            tip_extras={"reference_point_m": tip.point.tolist()},
        )
        return result, response

    def spanwise(self, setup: CaseSetup, built: Built, state: Any, level: MeshLevel) -> Spanwise:
        """The rigid fits of the skin at the mesh's node layers."""
        motions = [built.model.section_motion(state, float(y)) for y in spanwise_stations(setup, level)]
        return Spanwise(
            tuple(float(m.y) for m in motions),
            tuple(m.vertical_displacement for m in motions),
            tuple(m.twist_deg for m in motions),
        )

    def fields(self, setup: CaseSetup, built: Built, state: Any, level: MeshLevel) -> ModelFields:
        """The skin and its displacement."""
        model = built.model
        surface = SurfaceState(
            np.asarray(model.wetted_points, dtype=float),
            np.asarray(model.wetted_faces, dtype=np.int64),
            np.asarray(state.skin_displacements, dtype=float),
        )
        return ModelFields(surface=surface)

    def coupled_fields(self, setup: CaseSetup, structure: Any, state: Any, level: MeshLevel) -> ModelFields:
        """The skin and its displacement of a `coupling.adapters.foil3d.Foil3dState`."""
        return self.fields(setup, Built(structure.model), state.response, level)

    def prepared(self, setup: CaseSetup, built: Built, fluid: Any, level: MeshLevel) -> HydrofoilStructure:
        """The foil coupled to the panels (IDW pressure, RBF displacements)."""
        from coupling.adapters.foil3d import Foil3dStructure

        return Foil3dStructure.from_fluid(built.model, fluid, setup.coupling, level.value)


_FAMILIES: Mapping[StructuralModelKind, StructuralModelFamily] = {
    StructuralModelKind.BEAM: BeamFamily(),
    StructuralModelKind.FOIL3D: FoilFamily(),
}


def family(kind: StructuralModelKind) -> StructuralModelFamily:
    """The object that builds, solves, samples and couples the structural model of ``kind``."""
    return _FAMILIES[kind]
