"""``suite.rrd``: one recording of the benchmark suite.

Entity tree::

    /cases/<case>/<scenario>/{3d,1d}/...   deformed surfaces (tip-force load and FSI), side by side
    /summary/worst_difference_pct/{station_displacement,station_twist}   BarChart over the case index
    /summary/speedup/{structure,fsi}                                      BarChart over the case index
    /report                                 suite.md

The blueprint has a summary tab and one tab per case, each with the 3D and 1D views side by side.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from foilfsi import recording
from foilfsi.studies.compare_recording import _displacement_range, _log_model_fields

__all__ = ["suite_blueprint", "write_suite_recording"]

_RECORDED_LOAD = "tip-force:100@0.25"


def suite_blueprint(cases: list[str]) -> Any:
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


def write_suite_recording(
    data: Mapping[str, Any], collected: Mapping[str, Any], path: str | Path
) -> recording.RecordingFile:
    """Write ``suite.rrd`` from the suite record and each case's collected outcomes."""
    from foilfsi.studies.suite import suite_markdown

    cases = list(data["cases"])
    outcome_file: list[recording.RecordingFile] = []
    with recording.open_recording(
        path,
        "compare-suite",
        recording.RecordingKind.SUITE,
        blueprint=suite_blueprint(cases),
        name="3D-vs-1D suite",
        result=outcome_file,
    ) as stream:
        recording.log_world(stream)
        recording.log_properties(stream, {"versions": data["versions"], "suite": {"cases": cases, "quick": data["quick"]}})
        for name in cases:
            bundle = collected[name]
            if _RECORDED_LOAD in bundle.structure:
                outcomes = bundle.structure[_RECORDED_LOAD]
                value_range = _displacement_range(outcomes)
                for model, outcome in outcomes.items():
                    _log_model_fields(
                        stream, f"/cases/{name}/tip-force/{model}", model, outcome, value_range, static=True
                    )
            featured = {model: next(iter(runs.values())) for model, runs in bundle.fsi.items() if runs}
            value_range = _displacement_range(featured)
            for model, outcome in featured.items():
                _log_model_fields(stream, f"/cases/{name}/fsi/{model}", model, outcome, value_range, static=True)
        rows = data["summary"]["rows"]
        index = np.arange(len(rows), dtype=float)
        for key, offset, color in (
            ("worst_station_displacement", -0.2, (31, 119, 180)),
            ("worst_station_twist", 0.2, (230, 120, 20)),
        ):
            recording.log_distribution(
                stream,
                f"/summary/worst_difference_pct/{key.removeprefix('worst_')}",
                index + offset,
                np.nan_to_num([100 * r[key] for r in rows]),
                color,
            )
        recording.log_distribution(
            stream,
            "/summary/speedup/structure",
            index - 0.2,
            np.nan_to_num([r["structure_speedup"] for r in rows]),
            (44, 160, 44),
        )
        recording.log_distribution(
            stream,
            "/summary/speedup/fsi",
            index + 0.2,
            np.nan_to_num([r["fsi_speedup"] for r in rows]),
            (148, 103, 189),
        )
        legend = "\n".join(f"- bar {i}: {r['case']}" for i, r in enumerate(rows))
        recording.log_markdown(
            stream, "/report", suite_markdown(data) + "\n## Bars of the summary views\n\n" + legend + "\n"
        )
    return outcome_file[0]
