"""The recording of one FSI run (``foilfsi fsi --out``, the sweep's cases): `record_fsi`."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from coupling.fsi import FsiResult
from foilfsi.fields import ModelFields
from foilfsi.recording.streams import (
    ITERATION,
    MODEL_COLORS,
    RecordingFile,
    RecordingKind,
    log_centerline,
    log_face_field,
    log_history,
    log_markdown,
    log_properties,
    log_surface,
    log_surface_topology,
    log_world,
    open_recording,
)

__all__ = [
    "fsi_blueprint",
    "record_fsi",
]

# --- blueprints ----------------------------------------------------------------------------------


def fsi_blueprint(prefix: str = "/fsi") -> Any:
    """Layout of `record_fsi`: the deformed foil and pressures, the free surface, histories, summary."""
    import rerun.blueprint as rrb

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(name="Deformed foil", origin=f"{prefix}/structure"),
                rrb.Spatial3DView(name="Pressure and free surface", origin=f"{prefix}/flow"),
            ),
            rrb.Vertical(
                rrb.TimeSeriesView(name="Tip displacement (mm)", origin=f"{prefix}/history/tip_displacement_mm"),
                rrb.TimeSeriesView(name="Hydrodynamic force (N)", origin=f"{prefix}/history/force_n"),
                rrb.TimeSeriesView(name="Residuals", origin=f"{prefix}/history/residual"),
                rrb.TextDocumentView(name="Summary", origin="/summary"),
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=ITERATION, state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
    )


# --- high-level recordings -----------------------------------------------------------------------


def _fsi_summary(result: FsiResult, times: Mapping[str, float]) -> str:
    relative = result.relative
    lines = [
        f"# FSI, {result.model.value} model",
        "",
        "| quantity | value |",
        "|---|---:|",
        f"| iterations | {result.iterations} |",
        f"| C_L | {result.cl:.4f} |",
        f"| station y (m) | {relative.y:.3f} |",
        f"| vertical displacement, relative (mm) | {1e3 * relative.vertical_displacement:.3f} |",
        f"| twist, relative (deg) | {relative.twist_deg:.4f} |",
    ]
    lines.extend(f"| time {key} (s) | {float(value):.3g} |" for key, value in times.items())
    return "\n".join(lines) + "\n"


def record_fsi(
    result: FsiResult,
    path: str | Path,
    *,
    times: Mapping[str, float] | None = None,
    recording_id: str | None = None,
    properties: Mapping[str, Mapping[str, Any]] | None = None,
    fields: ModelFields | None = None,
) -> RecordingFile:
    """Write the recording of one FSI run.

    Parameters
    ----------
    result
        The converged run (its histories on the ``iteration`` timeline, its station response and C_L in
        the summary).
    path
        The ``.rrd`` file to write.
    times
        The wall times of the summary, s (default ``result.time_s``).
    recording_id
        Defaults to ``fsi-<model>``.
    properties
        Recording properties, e.g. ``{"case": ..., "settings": ..., "versions": ...}``.
    fields
        The final state's geometry (`foilfsi.observers.coupled_run_fields`): the deformed structure
        surface and the beam's centerline (foil frame), the panels' pressure and the free surface (flow
        frame, free surface z = 0).

    Returns
    -------
    RecordingFile
    """
    model = result.model.value
    color = MODEL_COLORS[model]
    history = [dict(row) for row in result.history]
    written: list[RecordingFile] = []
    with open_recording(
        path,
        recording_id or f"fsi-{model}",
        RecordingKind.FSI,
        blueprint=fsi_blueprint(),
        name=f"FSI {model}",
        result=written,
    ) as stream:
        log_world(stream)
        if properties:
            log_properties(stream, properties)
        log_history(
            stream, "/fsi/history/tip_displacement_mm", history, {"tip_displacement_m": 1e3}, name=model, color=color
        )
        log_history(stream, "/fsi/history/force_n", history, ["force_n"], name=model, color=color)
        log_history(stream, "/fsi/history/residual", history, ["eps_s", "eps_f"])
        stream.set_time(ITERATION, sequence=result.iterations)
        if fields is not None:
            _log_fsi_fields(stream, "/fsi", fields, color)
        log_markdown(stream, "/summary", _fsi_summary(result, result.time_s if times is None else times))
    return written[0]


def _log_fsi_fields(stream: Any, prefix: str, fields: ModelFields, color: Sequence[int]) -> None:
    surface = fields.surface
    if surface is not None:
        entity = f"{prefix}/structure/surface"
        log_surface_topology(stream, entity, surface.triangles)
        log_surface(stream, entity, surface.deformed, np.linalg.norm(surface.displacement, axis=1))
    if fields.centerline is not None and fields.centerline_displacement is not None:
        log_centerline(
            stream, f"{prefix}/structure/centerline", fields.centerline + fields.centerline_displacement, color
        )
    pressure = fields.pressure
    if pressure is not None:
        log_face_field(stream, f"{prefix}/flow/pressure", pressure.vertices, pressure.faces, pressure.values)
    free = fields.free_surface
    if free is not None:
        log_face_field(
            stream, f"{prefix}/flow/free_surface", free.vertices, free.faces, free.values, quantity="elevation_m"
        )
