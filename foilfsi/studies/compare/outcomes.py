"""The outcomes of a compare run, one typed object per model run, as they come from the solvers.

A run (`foilfsi.studies.compare.run`) collects them; the analysis (`foilfsi.studies.compare.analysis`)
draws the comparison from them; each turns itself into its stage file's record (`as_record`), once, at
the edge. The fields (surfaces, pressure, free surface) stay in memory for the recording.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar

from beam1d.settings import BeamClamp
from coupling.fsi import FsiResult
from coupling.interfaces import StationMotion, StructuralModelKind
from foilfsi.fields import ModelFields, Spanwise
from foilfsi.structural_models import StructureResult

__all__ = [
    "MODELS",
    "CaseOutcomes",
    "FsiOutcome",
    "FsiTimings",
    "PerModel",
    "SectionOutcome",
    "SectionStation",
    "StructureOutcome",
]

#: The two models of a comparison, in the order of the tables: the 1D beam, then the 3D reference.
MODELS = (StructuralModelKind.BEAM, StructuralModelKind.FOIL3D)

T = TypeVar("T")
U = TypeVar("U")


@dataclass(frozen=True)
class PerModel(Generic[T]):
    """One value for each model: the 1D beam's and the 3D model's."""

    beam: T
    foil: T

    def __getitem__(self, kind: StructuralModelKind) -> T:
        return self.beam if kind is StructuralModelKind.BEAM else self.foil

    def __iter__(self) -> Iterator[tuple[StructuralModelKind, T]]:
        return iter(((StructuralModelKind.BEAM, self.beam), (StructuralModelKind.FOIL3D, self.foil)))

    def mapped(self, function: Callable[[T], U]) -> PerModel[U]:
        """The function applied to both values."""
        return PerModel(function(self.beam), function(self.foil))

    def as_record(self, convert: Callable[[T], Any] = lambda value: value) -> dict[str, Any]:
        """``{"1d": ..., "3d": ...}``."""
        return {kind.value: convert(value) for kind, value in self}

    @classmethod
    def of(cls, function: Callable[[StructuralModelKind], T]) -> PerModel[T]:
        """The function's value for each model."""
        return cls(function(StructuralModelKind.BEAM), function(StructuralModelKind.FOIL3D))


@dataclass(frozen=True)
class SectionStation:
    """The section analysis at one span station.

    Attributes
    ----------
    y
        Span station, m.
    properties
        Its `beam1d.section.SectionProperties`.
    """

    y: float
    properties: Any

    def as_record(self) -> dict[str, Any]:
        """The stiffness and compliance about the shear center, the centers, mass, area and time."""
        properties = self.properties
        center = properties.shear_center
        return {
            "y_m": self.y,
            "stiffness": properties.stiffness_about(center),
            "compliance": properties.compliance_about(center),
            "stiffness_about_origin": properties.stiffness,
            "shear_center_m": center,
            "tension_center_m": properties.tension_center,
            "mass_center_m": properties.mass_center,
            "mass_per_length_kg_m": properties.mass_per_length,
            "area_m2": properties.area,
            "n_elements": properties.n_elements,
            "time_s": float(properties.info["time_s"]["total"]),
        }


@dataclass(frozen=True)
class SectionOutcome:
    """The beam's section stage: the analysed stations and the clamp's end compliance.

    Attributes
    ----------
    stations
        The analysed stations, root first (one for a prismatic foil, else every element's mid-span).
    clamp
        The beam's root clamp.
    k45_scale
        Bend-twist correction of the beam's K45.
    time_s, clamp_time_s
        The whole section stage and its end-compliance part, s.
    """

    stations: tuple[SectionStation, ...]
    clamp: BeamClamp
    k45_scale: float
    time_s: float
    clamp_time_s: float

    def as_record(self) -> dict[str, Any]:
        """The section record of docs/cli.md for the first station, plus every analysed station."""
        return {
            **self.stations[0].as_record(),
            "time_s": self.time_s,
            "clamp_time_s": self.clamp_time_s,
            "clamp": self.clamp.value,
            "n_analyses": len(self.stations),
            "stations": [station.as_record() for station in self.stations] if len(self.stations) > 1 else [],
            "k45_scale": self.k45_scale,
        }


@dataclass(frozen=True)
class StructureOutcome:
    """One structural model under one named load.

    Attributes
    ----------
    result
        Station, tip, sizes and times (`foilfsi.structural_models.StructureResult`).
    spanwise
        Section motions at the 3D mesh's node layers.
    fields
        Surfaces for the recording.
    """

    result: StructureResult
    spanwise: Spanwise
    fields: ModelFields = field(default_factory=ModelFields, repr=False)

    @property
    def kind(self) -> StructuralModelKind:
        """The model."""
        return self.result.kind

    def as_record(self) -> dict[str, Any]:
        """The stage file's record: the ``structure`` record and the spanwise curves."""
        return {**self.result.as_record(), "spanwise": self.spanwise.as_record()}


@dataclass(frozen=True)
class FsiTimings:
    """What an FSI run of a comparison cost beyond the coupled run itself, s.

    Attributes
    ----------
    prepare_fluid
        Getting the panel method at the condition (shared by both models at one angle: only the first
        pays the factorization).
    prepare_structure_cached, prepare_structure_first
        Getting the prepared structure this time (cached after the first angle) and preparing it the
        first time (its transfers; the 3D model's mesh, assembly and factorization).
    structure_setup
        What the structure costs from nothing: building the model (the beam's section stage included)
        and its transfers to the panels.
    structure_only
        The structural solves of the coupled iterations and of the reference state.
    """

    prepare_fluid: float
    prepare_structure_cached: float
    prepare_structure_first: float
    structure_setup: float
    structure_only: float

    def as_record(self) -> dict[str, float]:
        """The keys added to the run's ``time_s``."""
        return {
            "prepare_fluid": self.prepare_fluid,
            "prepare_structure_cached": self.prepare_structure_cached,
            "prepare_structure_first": self.prepare_structure_first,
            "structure_setup": self.structure_setup,
            "structure_only": self.structure_only,
        }


@dataclass(frozen=True)
class FsiOutcome:
    """One coupled run of one model at one condition.

    Attributes
    ----------
    result
        The coupled solution (`coupling.fsi.FsiResult`).
    timings
        Its preparation and structural times.
    flow_solver_shared
        The panel method was already factorized at this condition (by the other model's run).
    fields, spanwise
        Every iteration's fields and the converged spanwise curves, when they were kept (the featured
        angle); else empty and None.
    """

    result: FsiResult
    timings: FsiTimings
    flow_solver_shared: bool
    fields: ModelFields = field(default_factory=ModelFields, repr=False)
    spanwise: Spanwise | None = None

    @property
    def kind(self) -> StructuralModelKind:
        """The model."""
        return self.result.model

    @property
    def alpha_deg(self) -> float:
        """Angle of attack, deg."""
        return float(self.result.condition.alpha_deg)

    @property
    def relative(self) -> StationMotion:
        """Station response relative to the no-flow reference state."""
        return self.result.relative

    @property
    def loop_time(self) -> float:
        """The coupled loop and the reference state, s: what both models do alike (the panel method's
        preparation, shared at one angle, and the beam-only Archimede solve are left out).
        """
        return float(self.result.time_s["coupling_total"]) + float(self.result.time_s["reference"])

    def as_record(self) -> dict[str, Any]:
        """The ``fsi`` record of docs/cli.md with the comparison's times and ``flow_solver_shared``."""
        record = self.result.as_dict()
        record["time_s"] = {**record["time_s"], **self.timings.as_record()}
        record["flow_solver_shared"] = self.flow_solver_shared
        return record


@dataclass(frozen=True)
class CaseOutcomes:
    """Every outcome of one case's comparison.

    Attributes
    ----------
    section
        The beam's section stage.
    structure
        Per named load (in the run's order), both models.
    fsi
        Per model, its runs by angle of attack (deg).
    """

    section: SectionOutcome
    structure: Mapping[str, PerModel[StructureOutcome]]
    fsi: PerModel[Mapping[float, FsiOutcome]]
