"""The model runs of a comparison, with what one study reuses between them.

`ModelCache` keeps, per case, the beam's section stage, each built model (the 3D model is meshed,
assembled and factorized once per mesh level), each model prepared for coupling, and the panel
method of the latest condition (shared by both models at one angle). It asks the structural-model
families (`foilfsi.structural_models.family`) for everything model-specific, and times each part so
that the speed-ups can be stated both for one more load on a built model and from scratch.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from coupling.interfaces import HydrofoilStructure, StructuralModelKind
from fem3d.settings import MeshLevel
from foilfsi.observers import ObservedFluid, ObservedStructure, coupled_run_fields
from foilfsi.setup import CaseSetup
from foilfsi.structural_models import Built, SectionAnalysis, analysed_sections, family
from foilfsi.studies.compare.outcomes import FsiOutcome, FsiTimings, SectionOutcome, SectionStation, StructureOutcome
from hydrofoil.loads import LoadCase

__all__ = ["ModelCache"]


@dataclass
class ModelCache:
    """Runs the models of one study (one or several cases) and keeps what later runs reuse."""

    _sections: dict[str, SectionAnalysis] = field(default_factory=dict)
    _built: dict[tuple[str, StructuralModelKind, MeshLevel], Built] = field(default_factory=dict)
    _prepared: dict[tuple[str, StructuralModelKind, MeshLevel], HydrofoilStructure] = field(default_factory=dict)
    _influences: dict[str, Any] = field(default_factory=dict)
    _fluid: tuple[tuple[Any, ...], Any] | None = None

    # --- the section stage and the built models -------------------------------------------------

    def sections(self, setup: CaseSetup) -> SectionAnalysis:
        """The beam's section stage of a case (computed once)."""
        if setup.name not in self._sections:
            self._sections[setup.name] = analysed_sections(setup)
        return self._sections[setup.name]

    def section_outcome(self, setup: CaseSetup) -> SectionOutcome:
        """The section stage as an outcome: the analysed stations, the clamp and the times."""
        analysis = self.sections(setup)
        stations = tuple(
            SectionStation(y, properties)
            for y, properties in zip(analysis.stations, analysis.per_element, strict=False)
        )
        return SectionOutcome(
            stations=stations,
            clamp=setup.beam.clamp,
            k45_scale=setup.beam.k45_scale,
            time_s=analysis.total_time,
            clamp_time_s=analysis.clamp_time,
        )

    def built(self, setup: CaseSetup, kind: StructuralModelKind, level: MeshLevel) -> Built:
        """The case's model of ``kind`` (built once per case and level)."""
        key = (setup.name, kind, level)
        if key not in self._built:
            self._built[key] = family(kind).build(setup, level, sections=self.sections(setup))
        return self._built[key]

    def structure_outcome(
        self, setup: CaseSetup, kind: StructuralModelKind, load: LoadCase, level: MeshLevel, vtu: Path | None = None
    ) -> StructureOutcome:
        """One structural model under one named load (its VTU file at ``vtu``)."""
        model_family = family(kind)
        built = self.built(setup, kind, level)
        result, state = model_family.structure_result(setup, built, load, vtu=vtu)
        return StructureOutcome(
            result,
            model_family.spanwise(setup, built, state, level),
            model_family.fields(setup, built, state, level),
        )

    # --- the coupled runs -----------------------------------------------------------------------

    def fluid(self, setup: CaseSetup, condition: Any) -> tuple[Any, bool]:
        """The panel method at a condition, and whether it was already prepared (hence factorized).

        One `bem.FlowSolver` serves both models at one condition (the second model's first solve
        re-uses the first's factorization as a GMRES preconditioner), and the free-surface panels'
        self-influence, which depends on the grid only, is computed once per case and shared by all
        angles. Only the latest condition is kept (an LU of the default case holds about 330 MB).
        """
        import bem
        from coupling.adapters.panels import PanelMethodFluid
        from foilfsi.runs import flow_problem

        key = (setup.name, setup.bem, setup.free_surface, condition.speed, condition.alpha_deg, condition.depth)
        if self._fluid is not None and self._fluid[0] == key:
            return self._fluid[1], True
        self._fluid = None  # release the previous factorization first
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

    def prepared_structure(
        self, setup: CaseSetup, kind: StructuralModelKind, fluid: Any, level: MeshLevel
    ) -> HydrofoilStructure:
        """The case's model prepared for coupling (cached per case, model and level: the foil-frame panel
        mesh, hence the transfers, does not depend on the angle).
        """
        key = (setup.name, kind, level)
        if key not in self._prepared:
            self._prepared[key] = family(kind).prepared(setup, self.built(setup, kind, level), fluid, level)
        return self._prepared[key]

    def fsi_outcome(
        self,
        setup: CaseSetup,
        kind: StructuralModelKind,
        alpha: float,
        speed: float,
        depth_ratio: float,
        level: MeshLevel,
        *,
        keep_fields: bool = False,
        archimede: bool | None = None,
    ) -> FsiOutcome:
        """One coupled run of one model at one condition, relative to the no-flow reference state.

        With ``keep_fields`` the surfaces, pressure and free surface of every iteration are kept, as the
        loop makes them (observers, no solve repeated). ``archimede`` (the rigid buoyancy-shaped C_L of
        the paper's Figure 18) defaults to the beam's runs only: it is one more panel-method solve, and
        the paper computes it with the beam.
        """
        from coupling import fsi

        condition = setup.case.conditions.condition(setup.case.foil.chord, speed, float(alpha), depth_ratio)
        start = time.perf_counter()
        shared, factorized = self.fluid(setup, condition)
        fluid = ObservedFluid(shared, keep=keep_fields)
        fluid_time = time.perf_counter() - start
        start = time.perf_counter()
        prepared = self.prepared_structure(setup, kind, fluid, level)
        prepare_time = time.perf_counter() - start
        structure = ObservedStructure(prepared, keep=keep_fields)
        with_archimede = (kind is StructuralModelKind.BEAM) if archimede is None else archimede
        result = fsi.run_fsi(setup.case, structure, fluid, setup.coupling, archimede=with_archimede)
        first_preparation = float(sum(prepared.time_s.values()))
        built = self.built(setup, kind, level)
        timings = FsiTimings(
            prepare_fluid=fluid_time,
            prepare_structure_cached=prepare_time,
            prepare_structure_first=first_preparation,
            structure_setup=built.total_time + float(prepared.time_s["transfer"]),
            structure_only=float(sum(row["time_s"]["structure"] for row in result.history))
            + float(result.time_s["reference"]),
        )
        if not keep_fields:
            return FsiOutcome(result, timings, factorized)
        fields, spanwise = coupled_run_fields(setup, structure, fluid, result.iterations, level)
        return FsiOutcome(result, timings, factorized, fields, spanwise)
