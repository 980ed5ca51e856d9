"""The model runs of the comparison: section analysis, both structural models, both FSI models.

`ModelRunner` holds what is reused between the runs of one study (the section properties of each case,
the 3D model of each case and mesh level, so it is meshed, assembled and factorised once) and times
every part, so that the speed-ups can be stated both for one analysis from scratch and for one more
load on an already built model.

Both models are post-processed the same way (`foilfsi.studies.comparison.spanwise_response`, rigid
fits of the surface at span stations, tracking the mid-chord point on the chord line), besides the
station and tip values each model reports itself.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from beam1d.settings import BeamClamp
from fem3d.settings import MeshLevel
from foilfsi.setup import CaseSetup
from foilfsi.studies.comparison import ModelFields, ModelOutcome, SurfaceState
from foiltools.errors import InputError
from hydrofoil.case import Case
from hydrofoil.loads import LoadCase

__all__ = [
    "FluidSolve",
    "ModelRunner",
    "RecordingFluid",
    "fsi_fields",
    "mid_chord_points",
    "spanwise_stations",
    "surface_grid",
]

# The 1D reconstructed surface (and its VTU): sections along the span, points per side of each section.
SURFACE_SECTIONS, SURFACE_POINTS_PER_SIDE = 45, 40


def mid_chord_points(case: Case, stations: np.ndarray) -> np.ndarray:
    """The mid-chord point on the chord line of each station (k, 3), foil frame, m."""
    return np.array(
        [
            case.foil.section_to_global(float(y), np.array([[0.5 * float(case.foil.chord_at(y)), 0.0]]))[0]
            for y in stations
        ]
    )


def spanwise_stations(setup: CaseSetup, level: MeshLevel) -> np.ndarray:
    """Span stations (m) of the spanwise curves: the node layers of the 3D mesh at ``level`` (graded toward
    root and tip, one on the measurement station), where both models report their section motion."""
    from fem3d import span_layer_positions

    settings = setup.fem3d
    return span_layer_positions(
        setup.case.foil.span, setup.case.station_y, settings.sizes(level).span_layers, settings.span_grading
    )


def surface_grid(case: Case, stations: np.ndarray) -> np.ndarray:
    """The 1D model's surface: the section contours (n_stations, n_contour, 3) at the given span
    stations (the 3D mesh's layers, so both surfaces are sampled alike), foil frame, m."""
    return np.stack(
        [
            case.foil.section_to_global(float(y), case.profile(float(y), SURFACE_POINTS_PER_SIDE).points)
            for y in stations
        ]
    )


def _section_entry(properties: Any, y: float) -> dict[str, Any]:
    center = properties.shear_center
    times = properties.info.get("time_s", {})
    return {
        "y_m": y,
        "stiffness": properties.stiffness_about(center),
        "compliance": properties.compliance_about(center),
        "stiffness_about_origin": properties.stiffness,
        "shear_center_m": center,
        "tension_center_m": properties.tension_center,
        "mass_center_m": properties.mass_center,
        "mass_per_length_kg_m": properties.mass_per_length,
        "area_m2": properties.area,
        "n_elements": properties.n_elements,
        "time_s": float(times.get("total", np.nan)),
    }


@dataclass
class ModelRunner:
    """Runs and caches the models of one study (one or several cases).

    Attributes
    ----------
    sections
        Section properties of each case (name -> one per beam element, root first).
    section_times
        Seconds spent in the section stage of each case: the section analyses and, for the
        restrained-warping clamp, the root section's end compliance (also in ``clamp_times``).
    end_compliances
        The root clamp's end compliance of each case (None for beam theory's clamp).
    """

    sections: dict[str, list[Any]] = field(default_factory=dict)
    section_times: dict[str, float] = field(default_factory=dict)
    end_compliances: dict[str, Any] = field(default_factory=dict)
    clamp_times: dict[str, float] = field(default_factory=dict)
    _beams: dict[str, Any] = field(default_factory=dict)
    _foils: dict[tuple[str, MeshLevel], Any] = field(default_factory=dict)
    _prepared: dict[tuple[str, str, MeshLevel], Any] = field(default_factory=dict)
    _influences: dict[str, Any] = field(default_factory=dict)
    _fluid: tuple[Any, Any] | None = None

    def fluid(self, setup: CaseSetup, condition: Any) -> tuple[Any, bool]:
        """The panel method at a condition, and whether it was already prepared (hence factorised).

        One `bem.FlowSolver` serves both models at one condition (the second model's first solve
        re-uses the first's factorisation as a GMRES preconditioner), and the free-surface panels'
        self-influence, which depends on the grid only, is computed once per case and shared by all
        angles. Only the latest condition is kept (an LU of the default case holds about 330 MB).
        """
        import bem
        from coupling.adapters.panels import PanelMethodFluid
        from foilfsi.runs import flow_problem

        key = (setup.name, setup.bem, setup.free_surface, condition.speed, condition.alpha_deg, condition.depth)
        if self._fluid is not None and self._fluid[0] == key:
            return self._fluid[1], True
        self._fluid = None  # release the previous factorisation first
        problem = flow_problem(setup, condition)
        grid = problem.free_surface_grid
        influence = None
        if grid is not None:
            influence = self._influences.get(setup.name)
            if influence is None or not (
                np.array_equal(grid.x_edges, influence.grid.x_edges)
                and np.array_equal(grid.y_edges, influence.grid.y_edges)
            ):
                influence = bem.free_surface_influence(
                    grid, problem.settings.kernels, problem.settings.far_field_factor
                )
                self._influences[setup.name] = influence
        fluid = PanelMethodFluid(bem.FlowSolver(problem, free_surface_influence=influence), setup.case.foil.chord)
        self._fluid = (key, fluid)
        return fluid, False

    # --- section ---------------------------------------------------------------------------------

    def section_properties(self, setup: CaseSetup) -> list[Any]:
        """One `SectionProperties` per beam element: one analysis for a prismatic foil, else one at
        every element's mid-span (the paper's cuts, Figure 7)."""
        if setup.name not in self.sections:
            from beam1d.section import analyze, section_from_case

            count = setup.beam.n_elements
            start = time.perf_counter()
            if setup.case.foil.is_prismatic:
                stations = np.array([0.0])
            else:
                y = np.linspace(0.0, setup.case.foil.span, count + 1)
                stations = 0.5 * (y[:-1] + y[1:])
            analysed = [analyze(section_from_case(setup.case, float(s)), setup.section_mesh) for s in stations]
            analysed_time = time.perf_counter() - start
            restraint = None
            if setup.beam.clamp is not BeamClamp.FREE_WARPING:
                from beam1d.section import case_end_compliance

                restraint = case_end_compliance(setup.case, setup.section_mesh)
            self.end_compliances[setup.name] = restraint
            self.clamp_times[setup.name] = time.perf_counter() - start - analysed_time
            self.section_times[setup.name] = time.perf_counter() - start
            self.sections[setup.name] = analysed * count if setup.case.foil.is_prismatic else analysed
        return self.sections[setup.name]

    def section_record(self, setup: CaseSetup) -> dict[str, Any]:
        """The section record of docs/cli.md for the root section, plus every analysed station."""
        properties = self.section_properties(setup)
        if setup.case.foil.is_prismatic:
            stations = [(0.0, properties[0])]
        else:
            y = np.linspace(0.0, setup.case.foil.span, setup.beam.n_elements + 1)
            middle = 0.5 * (y[:-1] + y[1:])
            stations = list(zip(middle.tolist(), properties, strict=True))
        root = _section_entry(stations[0][1], stations[0][0])
        return {
            **root,
            "time_s": self.section_times[setup.name],
            "clamp_time_s": self.clamp_times[setup.name],
            "clamp": setup.beam.clamp.value,
            "n_analyses": len(stations),
            "stations": [_section_entry(p, y) for y, p in stations] if len(stations) > 1 else [],
            "k45_scale": setup.beam.k45_scale,
        }

    # --- 1D beam ---------------------------------------------------------------------------------

    def beam(self, setup: CaseSetup) -> tuple[Any, float]:
        """The case's beam model (cached) and the seconds it took to build (section stage excluded)."""
        if setup.name not in self._beams:
            from beam1d import beam_from_case

            sections = self.section_properties(setup)
            start = time.perf_counter()
            model = beam_from_case(setup.case, setup.beam, setup.section_mesh, sections=sections, end_compliance=self.end_compliances[setup.name])
            self._beams[setup.name] = (model, time.perf_counter() - start)
        return self._beams[setup.name]

    def _beam_outcome(
        self, setup: CaseSetup, solution: Any, record: dict[str, Any], level: MeshLevel, keep_fields: bool = True
    ) -> ModelOutcome:
        from beam1d import displaced_points, station_response
        from beam1d.output import surface_quads
        from foilfsi.recording import triangulated

        stations = spanwise_stations(setup, level)
        tracked = mid_chord_points(setup.case, stations)
        motions = [station_response(solution, float(y), point) for y, point in zip(stations, tracked, strict=True)]
        spanwise = {
            "y_m": stations.tolist(),
            "vertical_displacement_m": [m.vertical_displacement for m in motions],
            "twist_deg": [m.twist_deg for m in motions],
        }
        fields = ModelFields()
        if keep_fields:
            grid = surface_grid(setup.case, stations)
            flat = grid.reshape(-1, 3)
            surface = SurfaceState(
                flat, triangulated(surface_quads(grid.shape[0], grid.shape[1])), displaced_points(solution, flat) - flat
            )
            fields = ModelFields(
                surface=surface,
                centreline=solution.model.nodes.copy(),
                centreline_displacement=solution.displacements.copy(),
            )
        return ModelOutcome("1d", record, fields, spanwise)

    def _beam_structure(self, setup: CaseSetup, load: LoadCase, level: MeshLevel, vtu: Path | None) -> ModelOutcome:
        from beam1d import foil_surface_grid, named_loads, solve, station_response, tip_response, write_vtu

        model, build_time = self.beam(setup)
        start = time.perf_counter()
        loads = named_loads(model, setup.case, load)
        solution = solve(model, loads, setup.beam)
        solve_time = time.perf_counter() - start
        tracked = mid_chord_points(setup.case, np.array([setup.case.station_y, setup.case.foil.span]))
        station = station_response(solution, setup.case.station_y, tracked[0])
        tip = tip_response(solution, tracked[1])
        record = {
            "model": "1d",
            "load": load.name,
            "station": {
                "y_m": setup.case.station_y,
                "vertical_displacement_m": station.vertical_displacement,
                "twist_deg": station.twist_deg,
            },
            "tip": {"displacement_m": tip.displacement, "twist_deg": tip.twist_deg},
            "n_dofs": int(model.n_dofs),
            "n_elements": int(model.n_elements),
            "kinematics": solution.kinematics.value,
            "time_s": {
                "section": self.section_times.get(setup.name, 0.0),
                "clamp": self.clamp_times.get(setup.name, 0.0),
                "build": build_time,
                "solve": solve_time,
                "total": build_time + solve_time,
            },
            "tracked_point": "mid-chord on the chord line",
        }
        if vtu is not None:
            write_vtu(solution, vtu, foil_surface_grid(setup.case, SURFACE_SECTIONS, SURFACE_POINTS_PER_SIDE))
        return self._beam_outcome(setup, solution, record, level)

    # --- dispatch --------------------------------------------------------------------------------

    def structure_outcome(
        self, setup: CaseSetup, model: str, load: LoadCase, level: MeshLevel, vtu: Path | None = None
    ) -> ModelOutcome:
        """One structural model under one named load."""
        if model == "1d":
            return self._beam_structure(setup, load, level, vtu)
        if model == "3d":
            return self._foil_structure(setup, load, level, vtu)
        raise InputError("--model", f"expected 1d or 3d, got {model!r}")

    def foil_model(self, setup: CaseSetup, level: MeshLevel) -> tuple[Any, dict[str, float]]:
        """The case's 3D model at ``level`` (cached: meshed, assembled and factorised once) and its build times."""
        key = (setup.name, level)
        if key not in self._foils:
            from fem3d import build_foil_model

            start = time.perf_counter()
            model = build_foil_model(setup.case, settings=setup.fem3d, level=level)
            times = {k: float(v) for k, v in model.times.items()}
            times["build"] = time.perf_counter() - start
            self._foils[key] = (model, times)
        return self._foils[key]

    def _foil_outcome(
        self, setup: CaseSetup, model: Any, response: Any, record: dict[str, Any], level: MeshLevel
    ) -> ModelOutcome:
        stations = spanwise_stations(setup, level)
        motions = [model.section_motion(response, float(y)) for y in stations]
        spanwise = {
            "y_m": stations.tolist(),
            "vertical_displacement_m": [m.vertical_displacement for m in motions],
            "twist_deg": [m.twist_deg for m in motions],
        }
        surface = SurfaceState(
            np.asarray(model.wetted_points, dtype=float),
            np.asarray(model.wetted_faces, dtype=np.int64),
            np.asarray(response.skin_displacements, dtype=float),
        )
        return ModelOutcome("3d", record, ModelFields(surface=surface), spanwise)

    def _foil_structure(self, setup: CaseSetup, load: LoadCase, level: MeshLevel, vtu: Path | None) -> ModelOutcome:
        from fem3d import write_vtu
        from foilfsi.structure3d import structure_record

        model, build = self.foil_model(setup, level)
        start = time.perf_counter()
        response = model.solve(model.load_vector(load))
        solve_time = time.perf_counter() - start
        times = {
            "mesh": build.get("mesh", 0.0),
            "assemble": build.get("assemble", 0.0),
            "factorize": build.get("factorize", 0.0),
            "build": build["build"],
            "solve": solve_time,
            "total": build["build"] + solve_time,
        }
        record = structure_record(model, response, load, times)
        if vtu is not None:
            write_vtu(vtu, model, response)
        return self._foil_outcome(setup, model, response, record, level)

    def prepared_structure(self, setup: CaseSetup, model: str, fluid: Any, level: MeshLevel) -> Any:
        """The structure of a case prepared for coupling (cached per case, model and level): the cached
        beam or 3D model with its transfers to the fluid mesh, which does not depend on the angle."""
        key = (setup.name, model, level)
        if key not in self._prepared:
            from coupling.interfaces import StructuralModelKind
            from foilfsi.runs import prepared_structure

            if model == "1d":
                beam, _ = self.beam(setup)
                prepared = prepared_structure(setup, StructuralModelKind.BEAM, fluid, built=beam)
            else:
                foil, _ = self.foil_model(setup, level)
                prepared = prepared_structure(setup, StructuralModelKind.FOIL3D, fluid, level=level, built=foil)
            self._prepared[key] = prepared
        return self._prepared[key]

    def fsi_outcome(
        self,
        setup: CaseSetup,
        model: str,
        alpha: float,
        speed: float,
        depth_ratio: float,
        level: MeshLevel,
        *,
        keep_fields: bool = False,
        archimede: bool | None = None,
    ) -> ModelOutcome:
        """One FSI run of one model at one condition (`coupling.fsi.run_fsi`), relative to the no-flow
        reference state; with ``keep_fields`` the surfaces, pressure and free surface of every
        iteration are kept for the recording.

        ``archimede`` (the rigid buoyancy-shaped C_L of the paper's Figure 18) defaults to the 1D runs
        only: it is one more panel-method solve, and the paper computes it with the beam.
        """
        from coupling.interfaces import StructuralModelKind
        from foilfsi.runs import run_fsi

        if model not in ("1d", "3d"):
            raise InputError("--model", f"expected 1d or 3d, got {model!r}")
        condition = setup.case.conditions.condition(setup.case.foil.chord, speed, float(alpha), depth_ratio)
        start = time.perf_counter()
        shared, factorised = self.fluid(setup, condition)
        fluid = RecordingFluid(shared, keep=keep_fields)
        fluid_time = time.perf_counter() - start
        start = time.perf_counter()
        structure = self.prepared_structure(setup, model, fluid, level)
        prepare_time = time.perf_counter() - start
        kind = StructuralModelKind(model)
        result = run_fsi(
            setup,
            kind,
            condition,
            level=level,
            structure=structure,
            fluid=fluid,
            archimede=(model == "1d") if archimede is None else archimede,
        )
        record = result.as_dict()
        times = dict(record["time_s"])
        times["prepare_fluid"] = fluid_time
        times["prepare_structure_cached"] = prepare_time
        times["prepare_structure_first"] = float(sum(structure.time_s.values()))
        # what the structure costs from nothing: the beam adds its section analysis and build, the 3D
        # model's preparation already holds its mesh, assembly and factorisation (fem3d_* times)
        if model == "1d":
            times["structure_setup"] = (
                self.section_times.get(setup.name, 0.0) + self.beam(setup)[1] + times["prepare_structure_first"]
            )
        else:
            times["structure_setup"] = times["prepare_structure_first"]
        times["structure_only"] = float(
            sum(row.get("time_s", {}).get("structure", 0.0) for row in record.get("history", []))
            + times.get("reference", 0.0)
        )
        record["time_s"] = times
        record["flow_solver_shared"] = factorised
        fields = ModelFields()
        spanwise: dict[str, list[float]] = {}
        if keep_fields:
            fields, spanwise = fsi_fields(setup, model, structure, fluid, result, level)
        return ModelOutcome(model, record, fields, spanwise)


def fsi_fields(
    setup: CaseSetup, model: str, structure: Any, fluid: RecordingFluid, result: Any, level: MeshLevel
) -> tuple[ModelFields, dict[str, list[float]]]:
    """The fields of a finished FSI run, for its recording, and its spanwise response.

    Every iteration's structural state is rebuilt from the recorded fluid solves (state_I =
    structure(loads_(I-1)), `coupling.loop`), one structural solve each, and the surfaces, the panels'
    pressure and the final free surface are collected.

    Parameters
    ----------
    setup, model, level
        As given to the run (``model`` ``"1d"`` or ``"3d"``).
    structure
        The `coupling.fsi.PreparedStructure` of the run.
    fluid
        The `RecordingFluid` of the run (with ``keep=True``).
    result
        Its `coupling.fsi.FsiResult`.

    Returns
    -------
    fields, spanwise
        `ModelFields` (final state, with ``iterations`` snapshots) and the final spanwise vertical
        displacement and twist at the 3D mesh layers (absolute: flow, weight and buoyancy).
    """
    from foilfsi.studies.comparison import FaceField

    adapter = structure.with_weight_and_buoyancy(result.condition, setup.case.water)
    coupled = fluid.solves[-(result.iterations + 1) :]
    stations = spanwise_stations(setup, level)
    if model == "1d":
        grid = surface_grid(setup.case, stations).reshape(-1, 3)
        from beam1d.output import surface_quads
        from foilfsi.recording import triangulated

        triangles = triangulated(surface_quads(len(stations), len(grid) // len(stations)))
    else:
        grid = np.asarray(adapter.model.wetted_points, dtype=float)
        triangles = np.asarray(adapter.model.wetted_faces, dtype=np.int64)
    snapshots = []
    final = ModelFields()
    for iteration in range(1, result.iterations + 1):
        state = adapter.solve(coupled[iteration - 1].loads)
        vertices, loads = coupled[iteration].vertices, coupled[iteration].loads
        # the panels in the flow frame (free surface z = 0), where the free surface is drawn too
        flow_vertices = fluid.condition.to_flow_frame(vertices, float(setup.case.foil.chord))
        pressure = FaceField(flow_vertices, np.asarray(fluid.faces, dtype=np.int64), np.asarray(loads.pressure))
        if model == "1d":
            from beam1d import displaced_points

            solution = state.solution
            surface = SurfaceState(grid, triangles, displaced_points(solution, grid) - grid)
            final = ModelFields(
                surface=surface,
                centreline=solution.model.nodes.copy(),
                centreline_displacement=solution.displacements.copy(),
                pressure=pressure,
            )
        else:
            surface = SurfaceState(grid, triangles, np.asarray(state.response.skin_displacements, dtype=float))
            final = ModelFields(surface=surface, pressure=pressure)
        snapshots.append((iteration, final))
    motions = [adapter.station_response(state, float(y)) for y in stations]
    spanwise = {
        "y_m": stations.tolist(),
        "vertical_displacement_m": [m.vertical_displacement for m in motions],
        "twist_deg": [m.twist_deg for m in motions],
    }
    free_surface = fluid.free_surface()
    return (
        ModelFields(
            surface=final.surface,
            centreline=final.centreline,
            centreline_displacement=final.centreline_displacement,
            pressure=final.pressure,
            free_surface=free_surface,
            iterations=tuple(snapshots),
        ),
        spanwise,
    )


@dataclass(frozen=True)
class FluidSolve:
    """One recorded panel-method solve: the foil-frame vertices and the loads on them."""

    vertices: np.ndarray
    loads: Any


class RecordingFluid:
    """A `coupling.adapters.panels.PanelMethodFluid` that keeps what it solved (a FluidModel itself).

    With ``keep``, every solve's vertices and loads are kept (the coupled loop's fluid side, in order),
    and the last `bem` result, for its free-surface elevation. Without, it only counts.
    """

    def __init__(self, fluid: Any, *, keep: bool = True) -> None:
        self.fluid = fluid
        self.keep = keep
        self.solves: list[FluidSolve] = []
        self.last_result: Any = None

    @property
    def reference_vertices(self) -> np.ndarray:
        """Undeformed panel vertices, foil frame, m."""
        return self.fluid.reference_vertices

    @property
    def reference_centers(self) -> np.ndarray:
        """Undeformed panel centres, foil frame, m."""
        return self.fluid.reference_centers

    @property
    def reference_area_vectors(self) -> np.ndarray:
        """Undeformed panel area vectors, foil frame, m^2."""
        return self.fluid.reference_area_vectors

    @property
    def faces(self) -> np.ndarray:
        """Panel vertex indices (n_panels, 4)."""
        return self.fluid.faces

    @property
    def condition(self) -> Any:
        """The flow condition."""
        return self.fluid.condition

    def solve(self, vertices: np.ndarray) -> Any:
        """Solve on these foil-frame vertices; keep the vertices, loads and the raw result."""
        fluid = self.fluid
        points = np.asarray(vertices, dtype=float)
        if points.shape != fluid.reference_vertices.shape:
            raise InputError("vertices", f"expected shape {fluid.reference_vertices.shape}, got {points.shape}")
        result = fluid.solver.solve(fluid.condition.to_flow_frame(points, fluid.chord))
        fluid.solves += 1
        loads = fluid.loads(result, points)
        if self.keep:
            self.solves.append(FluidSolve(points.copy(), loads))
            self.last_result = result
        return loads

    def free_surface(self) -> Any:
        """The free-surface elevation of the last solve as a `FaceField` in the flow frame (z = 0 is the
        undisturbed free surface), or None without a free surface."""
        from foilfsi.studies.comparison import FaceField

        result = self.last_result
        if result is None:
            return None
        grid = getattr(result.problem, "free_surface_grid", None)
        elevation = np.asarray(getattr(result, "free_surface_elevation", ()), dtype=float)
        if grid is None or elevation.size == 0:
            return None
        mesh = grid.mesh
        return FaceField(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.quads, dtype=np.int64), elevation)
