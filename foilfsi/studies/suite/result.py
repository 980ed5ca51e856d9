"""The suite's results: one `CaseResult` per case, the `SuiteResult` (``suite.json``) and the `SuiteRun`."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fem3d.settings import MeshLevel
from foilfsi.setup import CaseSetup
from foilfsi.studies.compare.analysis import FsiComparison, StructureComparison, worst
from foilfsi.studies.compare.outcomes import CaseOutcomes, SectionOutcome
from foilfsi.studies.suite.verdict import GOOD_ENOUGH, MARGINAL, SIGNIFICANT, Verdict

__all__ = ["SCHEMA", "CaseResult", "SuiteResult", "SuiteRun"]

SCHEMA = "foilfsi-compare-suite/1"


def _median(values: Sequence[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.median(finite)) if finite else math.nan


@dataclass(frozen=True)
class CaseResult:
    """One case of the suite.

    Attributes
    ----------
    setup
        The case as run.
    level
        Its 3D mesh level.
    angles
        FSI angles, deg.
    section
        The beam's section stage.
    structure
        Both models under each named load.
    fsi
        Both models' coupled runs.
    verdict
        Whether the beam is good enough here.
    time_s
        The case's wall time, s.
    outcomes
        The runs themselves (their fields, for the recording).
    """

    setup: CaseSetup
    level: MeshLevel
    angles: tuple[float, ...]
    section: SectionOutcome
    structure: tuple[StructureComparison, ...]
    fsi: FsiComparison
    verdict: Verdict
    time_s: float
    outcomes: CaseOutcomes

    @property
    def name(self) -> str:
        """The case's name."""
        return self.setup.case.name

    def summary_row(self) -> dict[str, Any]:
        """The case's row of the suite's summary table."""
        measures = self.verdict.measures
        speedups = self.fsi.speedups
        return {
            "case": self.name,
            "worst_station_displacement": measures.structure["vertical_displacement"][0],
            "worst_station_twist": measures.structure["twist"][0],
            "fsi_displacement": measures.fsi["vertical_displacement"],
            "fsi_twist": measures.fsi["twist"],
            "fsi_cl": self.fsi.worst_relative_difference["cl"],
            "structure_speedup": _median([entry.speedup for entry in self.structure]),
            "fsi_speedup": speedups["total_common_angles"],
            "fsi_structure_speedup": speedups["structure_solves_common_angles"],
            "verdict": self.verdict.label,
            "worst_at": self.verdict.worst_at,
        }

    def as_record(self) -> dict[str, Any]:
        """The case's entry of suite.json."""
        from foilfsi.provenance import case_record

        fsi = self.fsi.as_record(with_runs=False)
        return {
            "case": case_record(self.setup.case),
            "fem3d_level": self.level.value,
            "fsi_alpha_deg": list(self.angles),
            "section": self.section.as_record(),
            "structure": {entry.load: entry.as_record(with_models=False) for entry in self.structure},
            "fsi": {key: fsi[key] for key in ("common_angles", "worst_relative_difference", "speedup")},
            "verdict": self.verdict.as_record(),
            "time_s": self.time_s,
        }


def _largest(row: Mapping[str, Any]) -> float:
    keys = ("worst_station_displacement", "worst_station_twist", "fsi_displacement", "fsi_twist")
    return worst([row[key] for key in keys])


@dataclass(frozen=True)
class SuiteResult:
    """The whole suite.

    Attributes
    ----------
    cases
        One result per case, in the run's order.
    quick
        The coarse variant.
    versions
        Software versions.
    compute_wall_time_s
        The runs, s.
    """

    cases: tuple[CaseResult, ...]
    quick: bool
    versions: Mapping[str, str]
    compute_wall_time_s: float

    def rows(self) -> list[dict[str, Any]]:
        """The summary table: one row per case."""
        return [case.summary_row() for case in self.cases]

    def conclusion(self) -> str:
        """Where the beam stops being good enough, in one sentence."""
        rows = self.rows()
        poor = [r for r in rows if r["verdict"] == "not good enough"]
        marginal = [r for r in rows if r["verdict"] == "marginal"]
        if poor:
            return "The beam model stops being good enough for: " + "; ".join(
                f"{r['case']} ({r['worst_at']}, {100 * _largest(r):.1f} %)" for r in poor
            )
        if marginal:
            return "The beam model stays within 10 % everywhere; marginal (6-10 %) for: " + "; ".join(
                f"{r['case']} ({r['worst_at']})" for r in marginal
            )
        return f"The beam model agrees with the 3D model within {100 * GOOD_ENOUGH:.0f} % on every case."

    def summary(self) -> dict[str, Any]:
        """The ``summary`` of suite.json."""
        rows = self.rows()
        return {
            "rows": rows,
            "worst_station_displacement": worst([r["worst_station_displacement"] for r in rows]),
            "worst_station_twist": worst([r["worst_station_twist"] for r in rows]),
            "median_structure_speedup": _median([r["structure_speedup"] for r in rows]),
            "median_fsi_speedup": _median([r["fsi_speedup"] for r in rows]),
            "conclusion": self.conclusion(),
        }

    def as_record(self) -> dict[str, Any]:
        """``suite.json`` (the run adds ``files`` and ``wall_time_s``)."""
        return {
            "schema": SCHEMA,
            "quick": self.quick,
            "thresholds": {"good": GOOD_ENOUGH, "marginal": MARGINAL, "significant_fraction_of_scale": SIGNIFICANT},
            "versions": dict(self.versions),
            "cases": {case.name: case.as_record() for case in self.cases},
            "summary": self.summary(),
            "compute_wall_time_s": self.compute_wall_time_s,
        }


@dataclass(frozen=True)
class SuiteRun:
    """A finished suite run: the result, the files written and the whole wall time (s)."""

    result: SuiteResult
    files: Mapping[str, str]
    wall_time_s: float

    def as_record(self) -> dict[str, Any]:
        """``suite.json``."""
        return self.result.as_record() | {"files": dict(self.files), "wall_time_s": self.wall_time_s}
