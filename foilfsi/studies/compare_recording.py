"""``compare.rrd``: the comparison as a rerun recording, 1D and 3D side by side.

Entity tree (foil frame, z up)::

    /structure/<load>/3d/skin              Mesh3D, deformed, coloured by |u| (static)
    /structure/<load>/1d/surface           reconstructed surface, same colour range
    /structure/<load>/1d/centreline        deformed beam reference line (+ /nodes)
    /structure/<load>/spanwise/vertical_displacement_mm/{1d,3d}   BarChart against y (m)
    /structure/<load>/spanwise/twist_deg/{1d,3d}
    /fsi/<model>/structure/{skin|surface,centreline}   featured angle, every iteration (foil frame)
    /fsi/<model>/flow/pressure             BEM pressure on the deformed panels, every iteration (Pa per
                                            panel; flow frame: free surface z = 0, foil pitched, immersed)
    /fsi/<model>/flow/free_surface         free-surface elevation of the last solve (m per panel)
    /fsi/spanwise/{vertical_displacement_mm,twist_deg}/<model>   converged state along y (absolute)
    /fsi/history/<quantity>/<model>/alpha<A>deg      Scalars on the ``iteration`` timeline (alpha4deg, alpha-4deg)
    /sweep/{vertical_displacement_mm,twist_deg,cl}/<model>   BarChart against alpha (deg)
    /timing/time_s/<model>, /timing/speedup             BarCharts (see /report for the labels)
    /report                                 the markdown report

Topology is logged once (static); per-iteration data are positions and colours only. The blueprint,
stored in the file, has one tab per scenario with a Horizontal container holding the 3D and 1D
views side by side.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from foilfsi import recording
from foilfsi.studies.comparison import ModelOutcome

__all__ = ["compare_blueprint", "write_compare_recording"]

_SURFACE_NAME = {"1d": "surface", "3d": "skin"}
_MODEL_TITLE = {"1d": "1D beam", "3d": "3D model"}


def _slug(text: str) -> str:
    from foilfsi.studies.compare import slug

    return slug(text)


def compare_blueprint(loads: list[str], featured_alpha: float) -> Any:
    """Tabs: FSI at the featured angle, one per structural load, the sweep, times, report."""
    import rerun.blueprint as rrb

    def side_by_side(prefix: str, title: str) -> Any:
        return rrb.Horizontal(
            rrb.Spatial3DView(name=f"{title}: 3D model", origin=f"{prefix}/3d"),
            rrb.Spatial3DView(name=f"{title}: 1D beam", origin=f"{prefix}/1d"),
            name=title,
        )

    fsi_title = f"FSI alpha {featured_alpha:+.1f}"
    fsi_tab = rrb.Vertical(
        rrb.Horizontal(
            rrb.Spatial3DView(name=f"{fsi_title}: 3D model", origin="/fsi/3d/structure"),
            rrb.Spatial3DView(name=f"{fsi_title}: 1D beam", origin="/fsi/1d/structure"),
            name=f"{fsi_title}: deformed structure",
        ),
        rrb.Horizontal(
            rrb.Spatial3DView(name=f"{fsi_title}: pressure and free surface, 3D model", origin="/fsi/3d/flow"),
            rrb.Spatial3DView(name=f"{fsi_title}: pressure and free surface, 1D beam", origin="/fsi/1d/flow"),
            name=f"{fsi_title}: flow",
        ),
        rrb.Horizontal(
            rrb.BarChartView(
                name=f"{fsi_title}: vertical displacement (mm) along y (m)",
                origin="/fsi/spanwise/vertical_displacement_mm",
            ),
            rrb.BarChartView(name=f"{fsi_title}: twist (deg) along y (m)", origin="/fsi/spanwise/twist_deg"),
        ),
        rrb.Horizontal(
            rrb.TimeSeriesView(name="Tip displacement (mm)", origin="/fsi/history/tip_displacement_mm"),
            rrb.TimeSeriesView(name="Hydrodynamic force (N)", origin="/fsi/history/force_n"),
            rrb.TimeSeriesView(name="eps_s", origin="/fsi/history/eps_s"),
            rrb.TimeSeriesView(name="eps_f", origin="/fsi/history/eps_f"),
        ),
        row_shares=[3, 3, 2, 2],
        name=fsi_title,
    )
    structure_tabs = [
        rrb.Vertical(
            side_by_side(f"/structure/{_slug(load)}", load),
            rrb.Horizontal(
                rrb.BarChartView(
                    name=f"{load}: vertical displacement (mm) along y (m)",
                    origin=f"/structure/{_slug(load)}/spanwise/vertical_displacement_mm",
                ),
                rrb.BarChartView(
                    name=f"{load}: twist (deg) along y (m)", origin=f"/structure/{_slug(load)}/spanwise/twist_deg"
                ),
            ),
            row_shares=[3, 2],
            name=f"structure {load}",
        )
        for load in loads
    ]
    sweep_tab = rrb.Horizontal(
        rrb.BarChartView(name="Station displacement (mm) vs alpha (deg)", origin="/sweep/vertical_displacement_mm"),
        rrb.BarChartView(name="Station twist (deg) vs alpha (deg)", origin="/sweep/twist_deg"),
        rrb.BarChartView(name="C_L vs alpha (deg)", origin="/sweep/cl"),
        name="alpha sweep",
    )
    timing_tab = rrb.Horizontal(
        rrb.BarChartView(name="Time per run (s)", origin="/timing/time_s"),
        rrb.BarChartView(name="Speed-up (3D / 1D)", origin="/timing/speedup"),
        name="times and speed-up",
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Tabs(fsi_tab, *structure_tabs, sweep_tab, timing_tab),
            rrb.TextDocumentView(name="Report", origin="/report"),
            column_shares=[3, 1],
        ),
        rrb.TimePanel(timeline=recording.ITERATION, state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
    )


def _log_model_fields(
    stream: Any,
    prefix: str,
    model: str,
    outcome: ModelOutcome,
    value_range: tuple[float, float],
    *,
    static: bool,
    flow_prefix: str | None = None,
    pressure_range: tuple[float, float] = (-1.0, 1.0),
) -> None:
    """The structure surface (topology once) and centreline; with ``flow_prefix`` also the panels'
    pressure, at every kept FSI iteration (on the ``iteration`` timeline) or once."""
    fields = outcome.fields
    color = recording.MODEL_COLORS[model]
    snapshots = list(fields.iterations) if (fields.iterations and not static) else [(None, fields)]
    surface_entity = f"{prefix}/{_SURFACE_NAME[model]}"
    if fields.surface is not None:
        recording.log_surface_topology(stream, surface_entity, fields.surface.triangles)
    if fields.centreline is not None:
        recording.log_centreline(
            stream, f"{prefix}/centreline_undeformed", fields.centreline, (150, 150, 150), static=True
        )
    for k, (iteration, snapshot) in enumerate(snapshots):
        if iteration is not None:
            stream.set_time(recording.ITERATION, sequence=int(iteration))
        if snapshot.surface is not None:
            displacement = snapshot.surface.displacement
            recording.log_surface(
                stream,
                surface_entity,
                snapshot.surface.deformed,
                np.linalg.norm(displacement, axis=1),
                value_range,
                static=static,
            )
        if snapshot.centreline is not None and snapshot.centreline_displacement is not None:
            recording.log_centreline(
                stream,
                f"{prefix}/centreline",
                snapshot.centreline + snapshot.centreline_displacement,
                color,
                static=static,
            )
        if flow_prefix is not None and snapshot.pressure is not None:
            p = snapshot.pressure
            recording.log_face_field(
                stream,
                f"{flow_prefix}/pressure",
                p.vertices,
                p.faces,
                p.values,
                pressure_range,
                static=static,
                topology=k == 0,
            )


def _displacement_range(outcomes: Mapping[str, ModelOutcome]) -> tuple[float, float]:
    top = 0.0
    for outcome in outcomes.values():
        if outcome.fields.surface is not None:
            top = max(top, float(np.linalg.norm(outcome.fields.surface.displacement, axis=1).max(initial=0.0)))
    return (0.0, top if top > 0 else 1.0)


def _face_range(fields: list[Any]) -> tuple[float, float]:
    values = np.concatenate([np.asarray(f.values, dtype=float) for f in fields if f is not None] or [np.zeros(1)])
    bound = float(np.nanmax(np.abs(values))) or 1.0
    return (-bound, bound)


def write_compare_recording(
    data: Mapping[str, Any],
    structure: Mapping[str, Mapping[str, ModelOutcome]],
    fsi: Mapping[str, Mapping[float, ModelOutcome]],
    path: str | Path,
) -> recording.RecordingFile:
    """Write ``compare.rrd`` from the compare record and the outcomes' fields."""
    from foilfsi.studies.compare import report_markdown

    loads = list(structure)
    featured = float(data["inputs"]["featured_alpha_deg"])
    outcome_file: list[recording.RecordingFile] = []
    with recording.open_recording(
        path,
        f"compare-{data['case']['name']}",
        recording.RecordingKind.COMPARE,
        blueprint=compare_blueprint(loads, featured),
        name=f"1D vs 3D: {data['case']['name']}",
        result=outcome_file,
    ) as stream:
        recording.log_world(stream)
        recording.log_properties(
            stream,
            {
                "case": data["case"],
                "inputs": data["inputs"],
                "settings": data["settings"],
                "versions": data["versions"],
            },
        )
        # structural load cases: static deformed shapes and spanwise distributions
        for load, outcomes in structure.items():
            prefix = f"/structure/{_slug(load)}"
            value_range = _displacement_range(outcomes)
            for model, outcome in outcomes.items():
                _log_model_fields(stream, f"{prefix}/{model}", model, outcome, value_range, static=True)
                spanwise = outcome.spanwise
                if spanwise:
                    color = recording.MODEL_COLORS[model]
                    y = spanwise["y_m"]
                    recording.log_distribution(
                        stream,
                        f"{prefix}/spanwise/vertical_displacement_mm/{model}",
                        y,
                        1e3 * np.asarray(spanwise["vertical_displacement_m"]),
                        color,
                    )
                    recording.log_distribution(
                        stream, f"{prefix}/spanwise/twist_deg/{model}", y, spanwise["twist_deg"], color
                    )
        # FSI: histories of every run, fields of the featured angle
        for model, runs in fsi.items():
            color = recording.MODEL_COLORS[model]
            for alpha, outcome in sorted(runs.items()):
                label = f"alpha{alpha:g}deg"  # entity-path safe: no "+"
                history = outcome.record.get("history", [])
                series = f"{_MODEL_TITLE[model]}, alpha {alpha:+.1f}"
                for quantity, key, scale in (
                    ("tip_displacement_mm", "tip_displacement_m", 1e3),
                    ("force_n", "force_n", 1.0),
                    ("eps_s", "eps_s", 1.0),
                    ("eps_f", "eps_f", 1.0),
                ):
                    rows = [
                        {"iteration": row.get("iteration", i), label: row.get(key)} for i, row in enumerate(history)
                    ]
                    recording.log_history(
                        stream, f"/fsi/history/{quantity}/{model}", rows, {label: scale}, name=series, color=color
                    )
        featured_runs = {model: runs[featured] for model, runs in fsi.items() if featured in runs}
        value_range = _displacement_range(featured_runs)
        pressure_range = _face_range([o.fields.pressure for o in featured_runs.values()])
        elevation_range = _face_range([o.fields.free_surface for o in featured_runs.values()])
        for model, outcome in featured_runs.items():
            prefix = f"/fsi/{model}"
            last = int(outcome.record.get("iterations") or 0)
            stream.set_time(recording.ITERATION, sequence=last)
            _log_model_fields(
                stream,
                f"{prefix}/structure",
                model,
                outcome,
                value_range,
                static=False,
                flow_prefix=f"{prefix}/flow",
                pressure_range=pressure_range,
            )
            stream.set_time(recording.ITERATION, sequence=last)
            spanwise = outcome.spanwise
            if spanwise:  # the converged state: flow, weight and buoyancy (absolute)
                color = recording.MODEL_COLORS[model]
                recording.log_distribution(
                    stream,
                    f"/fsi/spanwise/vertical_displacement_mm/{model}",
                    spanwise["y_m"],
                    1e3 * np.asarray(spanwise["vertical_displacement_m"]),
                    color,
                )
                recording.log_distribution(
                    stream, f"/fsi/spanwise/twist_deg/{model}", spanwise["y_m"], spanwise["twist_deg"], color
                )
            if outcome.fields.free_surface is not None:
                f = outcome.fields.free_surface
                recording.log_face_field(
                    stream,
                    f"{prefix}/flow/free_surface",
                    f.vertices,
                    f.faces,
                    f.values,
                    elevation_range,
                    quantity="elevation_m",
                )
        # the sweep against alpha
        series = data["fsi"]["series"]
        for model in ("1d", "3d"):
            color = recording.MODEL_COLORS[model]
            alpha = series[model]["alpha_deg"]
            if not alpha:
                continue
            recording.log_distribution(
                stream,
                f"/sweep/vertical_displacement_mm/{model}",
                alpha,
                1e3 * np.asarray(series[model]["vertical_displacement_m"]),
                color,
            )
            recording.log_distribution(stream, f"/sweep/twist_deg/{model}", alpha, series[model]["twist_deg"], color)
            recording.log_distribution(stream, f"/sweep/cl/{model}", alpha, series[model]["cl"], color)
        # times and speed-ups: bars in the order of the report's table
        labels = [f"structure {name}" for name in loads] + ["FSI (common angles)"]
        times = {
            model: [data["structure"][name]["values"]["time_s"][model] for name in loads]
            + [sum(row["time_s"][model] for row in data["fsi"]["common_angles"])]
            for model in ("1d", "3d")
        }
        speedups = [data["structure"][name]["speedup"] for name in loads] + [
            data["fsi"]["speedup"]["total_common_angles"]
        ]
        abscissa = np.arange(len(labels), dtype=float)
        for model, values in times.items():
            recording.log_distribution(
                stream,
                f"/timing/time_s/{model}",
                abscissa + (0.2 if model == "3d" else -0.2),
                values,
                recording.MODEL_COLORS[model],
            )
        recording.log_distribution(stream, "/timing/speedup", abscissa, np.nan_to_num(speedups), (44, 160, 44))
        legend = "\n".join(f"- bar {int(x)}: {label}" for x, label in zip(abscissa, labels, strict=True))
        recording.log_markdown(
            stream, "/report", report_markdown(data) + "\n## Bars of the timing views\n\n" + legend + "\n"
        )
    return outcome_file[0]
