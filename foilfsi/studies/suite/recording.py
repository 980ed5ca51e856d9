"""``suite.rrd``: one recording of the benchmark suite.

Entity tree::

    /cases/<case>/<scenario>/{3d,1d}/...   deformed surfaces (tip-force load and FSI), side by side
    /summary/worst_difference_pct/{station_displacement,station_twist}   BarChart over the case index
    /summary/speedup/{structure,fsi}                                      BarChart over the case index
    /report                                 suite.md

The blueprint has a summary tab and one tab per case, each with the 3D and 1D views side by side.
`write_suite_recording` is a function of the `SuiteResult` and the report's text.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from foilfsi import recording
from foilfsi.studies.compare.recording import displacement_range, log_model_fields
from foilfsi.studies.suite.result import CaseResult, SuiteResult

__all__ = ["suite_blueprint", "write_suite_recording"]

_RECORDED_LOAD = "tip-force:100@0.25"
# the summary bars: row key, entity, offset on the case index, colour
_SUMMARY_BARS = (
    ("worst_station_displacement", "/summary/worst_difference_pct/station_displacement", -0.2, (31, 119, 180), 100.0),
    ("worst_station_twist", "/summary/worst_difference_pct/station_twist", 0.2, (230, 120, 20), 100.0),
    ("structure_speedup", "/summary/speedup/structure", -0.2, (44, 160, 44), 1.0),
    ("fsi_speedup", "/summary/speedup/fsi", 0.2, (148, 103, 189), 1.0),
)


def suite_blueprint(cases: Sequence[str]) -> Any:
    """Summary tab, then one tab per case (tip-force and FSI, 3D and 1D side by side)."""
    import rerun.blueprint as rrb

    summary = rrb.Horizontal(
        rrb.Vertical(
            rrb.BarChartView(name="Worst |1D - 3D| (%) per case", origin="/summary/worst_difference_pct"),
            rrb.BarChartView(name="Speed-up (3D / 1D) per case", origin="/summary/speedup"),
        ),
        rrb.TextDocumentView(name="Suite report", origin="/report"),
        name="summary",
    )
    tabs = [
        rrb.Vertical(
            rrb.Horizontal(
                rrb.Spatial3DView(name=f"{case} tip force: 3D model", origin=f"/cases/{case}/tip-force/3d"),
                rrb.Spatial3DView(name=f"{case} tip force: 1D beam", origin=f"/cases/{case}/tip-force/1d"),
                name=f"{case} tip force",
            ),
            rrb.Horizontal(
                rrb.Spatial3DView(name=f"{case} FSI: 3D model", origin=f"/cases/{case}/fsi/3d"),
                rrb.Spatial3DView(name=f"{case} FSI: 1D beam", origin=f"/cases/{case}/fsi/1d"),
                name=f"{case} FSI",
            ),
            name=case,
        )
        for case in cases
    ]
    return rrb.Blueprint(
        rrb.Tabs(summary, *tabs), rrb.SelectionPanel(state="collapsed"), rrb.TimePanel(state="collapsed")
    )


def _log_case(stream: Any, case: CaseResult) -> None:
    """The case's tip-force shapes and its first FSI run's final shapes, 3D and 1D side by side."""
    outcomes = case.outcomes
    if _RECORDED_LOAD in outcomes.structure:
        pair = outcomes.structure[_RECORDED_LOAD]
        value_range = displacement_range(outcome.fields for _, outcome in pair)
        for kind, outcome in pair:
            prefix = f"/cases/{case.name}/tip-force/{kind.value}"
            log_model_fields(stream, prefix, kind, outcome.fields, value_range, static=True)
    featured = {kind: next(iter(runs.values())) for kind, runs in outcomes.fsi if runs}
    value_range = displacement_range(run.fields for run in featured.values())
    for kind, run in featured.items():
        log_model_fields(stream, f"/cases/{case.name}/fsi/{kind.value}", kind, run.fields, value_range, static=True)


def write_suite_recording(result: SuiteResult, report: str, path: str | Path) -> recording.RecordingFile:
    """Write ``suite.rrd`` from the suite's result and the report's text."""
    names = [case.name for case in result.cases]
    written: list[recording.RecordingFile] = []
    with recording.open_recording(
        path,
        "compare-suite",
        recording.RecordingKind.SUITE,
        blueprint=suite_blueprint(names),
        name="3D-vs-1D suite",
        result=written,
    ) as stream:
        recording.log_world(stream)
        recording.log_properties(
            stream, {"versions": dict(result.versions), "suite": {"cases": names, "quick": result.quick}}
        )
        for case in result.cases:
            _log_case(stream, case)
        rows = result.rows()
        index = np.arange(len(rows), dtype=float)
        for key, entity, offset, color, scale in _SUMMARY_BARS:
            recording.log_distribution(
                stream, entity, index + offset, np.nan_to_num([scale * r[key] for r in rows]), color
            )
        legend = "\n".join(f"- bar {i}: {r['case']}" for i, r in enumerate(rows))
        recording.log_markdown(stream, "/report", report + "\n## Bars of the summary views\n\n" + legend + "\n")
    return written[0]
