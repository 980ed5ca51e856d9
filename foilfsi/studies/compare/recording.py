"""``compare.rrd``: the comparison as a rerun recording, 1D and 3D side by side.

Entity tree (foil frame, z up)::

    /structure/<load>/3d/skin              Mesh3D, deformed, coloured by |u| (static)
    /structure/<load>/1d/surface           reconstructed surface, same colour range
    /structure/<load>/1d/centerline        deformed beam reference line (+ /nodes)
    /structure/<load>/spanwise/vertical_displacement_mm/{1d,3d}   BarChart against y (m)
    /structure/<load>/spanwise/twist_deg/{1d,3d}
    /fsi/<model>/structure/{skin|surface,centerline}   featured angle, every iteration (foil frame)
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
views side by side. `write_compare_recording` is a function of the `Comparison`, the outcomes' fields
and the report's text.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from coupling.interfaces import StructuralModelKind
from foilfsi import recording
from foilfsi.fields import FaceField, ModelFields, Spanwise
from foilfsi.structural_models import family
from foilfsi.studies.compare.analysis import Comparison
from foilfsi.studies.compare.outcomes import MODELS, CaseOutcomes, FsiOutcome

__all__ = ["compare_blueprint", "displacement_range", "log_model_fields", "slug", "write_compare_recording"]

# FSI histories drawn on the iteration timeline: entity name, history key, scale to the plotted unit
_HISTORIES = (
    ("tip_displacement_mm", "tip_displacement_m", 1e3),
    ("force_n", "force_n", 1.0),
    ("eps_s", "eps_s", 1.0),
    ("eps_f", "eps_f", 1.0),
)


def slug(text: str) -> str:
    """A file- and entity-safe name: ``tip-force:100@0.25`` -> ``tip-force-100-at-0.25``."""
    return text.replace(":", "-").replace("@", "-at-").replace("/", "-").replace(" ", "-")


def compare_blueprint(loads: Sequence[str], featured_alpha: float) -> Any:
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
            side_by_side(f"/structure/{slug(load)}", load),
            rrb.Horizontal(
                rrb.BarChartView(
                    name=f"{load}: vertical displacement (mm) along y (m)",
                    origin=f"/structure/{slug(load)}/spanwise/vertical_displacement_mm",
                ),
                rrb.BarChartView(
                    name=f"{load}: twist (deg) along y (m)", origin=f"/structure/{slug(load)}/spanwise/twist_deg"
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


def log_model_fields(
    stream: Any,
    prefix: str,
    kind: StructuralModelKind,
    fields: ModelFields,
    value_range: tuple[float, float],
    *,
    static: bool,
    flow_prefix: str | None = None,
    pressure_range: tuple[float, float] = (-1.0, 1.0),
) -> None:
    """Log a model's surface (topology once) and centerline; with ``flow_prefix`` also the panels'
    pressure, at every kept FSI iteration (on the ``iteration`` timeline) or once.
    """
    color = recording.MODEL_COLORS[kind.value]
    snapshots = list(fields.iterations) if (fields.iterations and not static) else [(None, fields)]
    surface_entity = f"{prefix}/{family(kind).surface_name}"
    if fields.surface is not None:
        recording.log_surface_topology(stream, surface_entity, fields.surface.triangles)
    if fields.centerline is not None:
        recording.log_centerline(
            stream, f"{prefix}/centerline_undeformed", fields.centerline, (150, 150, 150), static=True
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
        if snapshot.centerline is not None and snapshot.centerline_displacement is not None:
            recording.log_centerline(
                stream,
                f"{prefix}/centerline",
                snapshot.centerline + snapshot.centerline_displacement,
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


def displacement_range(fields: Iterable[ModelFields]) -> tuple[float, float]:
    """One colour range of |u| (m) for the surfaces drawn side by side: 0 to the largest of them."""
    top = 0.0
    for model_fields in fields:
        if model_fields.surface is not None:
            top = max(top, float(np.linalg.norm(model_fields.surface.displacement, axis=1).max(initial=0.0)))
    return (0.0, top if top > 0 else 1.0)


def _face_range(fields: Iterable[FaceField | None]) -> tuple[float, float]:
    values = np.concatenate([np.asarray(f.values, dtype=float) for f in fields if f is not None] or [np.zeros(1)])
    bound = float(np.nanmax(np.abs(values))) or 1.0
    return (-bound, bound)


def _log_spanwise(stream: Any, prefix: str, kind: StructuralModelKind, spanwise: Spanwise) -> None:
    color = recording.MODEL_COLORS[kind.value]
    displacement_mm = 1e3 * np.asarray(spanwise.vertical_displacement_m)
    recording.log_distribution(
        stream, f"{prefix}/vertical_displacement_mm/{kind.value}", spanwise.y_m, displacement_mm, color
    )
    recording.log_distribution(stream, f"{prefix}/twist_deg/{kind.value}", spanwise.y_m, spanwise.twist_deg, color)


def _log_structure(stream: Any, outcomes: CaseOutcomes) -> None:
    """The structural load cases: static deformed shapes and spanwise distributions."""
    for load, pair in outcomes.structure.items():
        prefix = f"/structure/{slug(load)}"
        value_range = displacement_range(outcome.fields for _, outcome in pair)
        for kind, outcome in pair:
            log_model_fields(stream, f"{prefix}/{kind.value}", kind, outcome.fields, value_range, static=True)
            _log_spanwise(stream, f"{prefix}/spanwise", kind, outcome.spanwise)


def _log_histories(stream: Any, outcomes: CaseOutcomes) -> None:
    """Every FSI run's convergence history on the iteration timeline."""
    for kind, runs in outcomes.fsi:
        color = recording.MODEL_COLORS[kind.value]
        for alpha, run in sorted(runs.items()):
            label = f"alpha{alpha:g}deg"  # entity-path safe: no "+"
            series = f"{family(kind).title}, alpha {alpha:+.1f}"
            for quantity, key, scale in _HISTORIES:
                rows = [{"iteration": row["iteration"], label: row[key]} for row in run.result.history]
                recording.log_history(
                    stream, f"/fsi/history/{quantity}/{kind.value}", rows, {label: scale}, name=series, color=color
                )


def _log_featured(stream: Any, featured: dict[StructuralModelKind, FsiOutcome]) -> None:
    """The featured angle's fields: every iteration's structure and pressure, the converged spanwise
    curves (absolute: flow, weight and buoyancy) and the last free surface.
    """
    value_range = displacement_range(run.fields for run in featured.values())
    pressure_range = _face_range(run.fields.pressure for run in featured.values())
    elevation_range = _face_range(run.fields.free_surface for run in featured.values())
    for kind, run in featured.items():
        prefix = f"/fsi/{kind.value}"
        last = run.result.iterations
        stream.set_time(recording.ITERATION, sequence=last)
        log_model_fields(
            stream,
            f"{prefix}/structure",
            kind,
            run.fields,
            value_range,
            static=False,
            flow_prefix=f"{prefix}/flow",
            pressure_range=pressure_range,
        )
        stream.set_time(recording.ITERATION, sequence=last)
        if run.spanwise is not None:
            _log_spanwise(stream, "/fsi/spanwise", kind, run.spanwise)
        surface = run.fields.free_surface
        if surface is not None:
            recording.log_face_field(
                stream,
                f"{prefix}/flow/free_surface",
                surface.vertices,
                surface.faces,
                surface.values,
                elevation_range,
                quantity="elevation_m",
            )


def _log_sweep(stream: Any, comparison: Comparison) -> None:
    """The sweep against alpha."""
    for kind, series in comparison.fsi.series:
        if not series.alpha_deg:
            continue
        color = recording.MODEL_COLORS[kind.value]
        alpha = series.alpha_deg
        displacement_mm = 1e3 * np.asarray(series.vertical_displacement)
        recording.log_distribution(
            stream, f"/sweep/vertical_displacement_mm/{kind.value}", alpha, displacement_mm, color
        )
        recording.log_distribution(stream, f"/sweep/twist_deg/{kind.value}", alpha, series.twist_deg, color)
        recording.log_distribution(stream, f"/sweep/cl/{kind.value}", alpha, series.cl, color)


def _log_timing(stream: Any, comparison: Comparison) -> str:
    """Times and speed-ups, bars in the order of the report's tables; returns the bars' legend."""
    labels = [f"structure {entry.load}" for entry in comparison.structure] + ["FSI (common angles)"]
    abscissa = np.arange(len(labels), dtype=float)
    for kind in MODELS:
        values = [entry.time_s[kind] for entry in comparison.structure]
        values.append(sum(row.time_s[kind] for row in comparison.fsi.rows))
        offset = 0.2 if kind is StructuralModelKind.FOIL3D else -0.2
        recording.log_distribution(
            stream, f"/timing/time_s/{kind.value}", abscissa + offset, values, recording.MODEL_COLORS[kind.value]
        )
    speedups = [entry.speedup for entry in comparison.structure] + [comparison.fsi.speedups["total_common_angles"]]
    recording.log_distribution(stream, "/timing/speedup", abscissa, np.nan_to_num(speedups), (44, 160, 44))
    return "\n".join(f"- bar {int(x)}: {label}" for x, label in zip(abscissa, labels, strict=True))


def write_compare_recording(
    comparison: Comparison, outcomes: CaseOutcomes, report: str, path: str | Path
) -> recording.RecordingFile:
    """Write ``compare.rrd`` from the comparison, the outcomes' fields and the report's text."""
    record = comparison.as_record()
    featured_alpha = comparison.settings.featured_alpha
    name = comparison.setup.case.name
    written: list[recording.RecordingFile] = []
    with recording.open_recording(
        path,
        f"compare-{name}",
        recording.RecordingKind.COMPARE,
        blueprint=compare_blueprint([entry.load for entry in comparison.structure], featured_alpha),
        name=f"1D vs 3D: {name}",
        result=written,
    ) as stream:
        recording.log_world(stream)
        recording.log_properties(stream, {key: record[key] for key in ("case", "inputs", "settings", "versions")})
        _log_structure(stream, outcomes)
        _log_histories(stream, outcomes)
        featured = {kind: runs[featured_alpha] for kind, runs in outcomes.fsi if featured_alpha in runs}
        _log_featured(stream, featured)
        _log_sweep(stream, comparison)
        legend = _log_timing(stream, comparison)
        recording.log_markdown(stream, "/report", report + "\n## Bars of the timing views\n\n" + legend + "\n")
    return written[0]
