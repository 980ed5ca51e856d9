"""Rerun recordings (``.rrd`` files) of foilfsi results: a small API other commands call.

A recording is written to a file by default, atomically (a temporary file beside the target, renamed
when the stream is closed), so an interrupted run leaves no half-written ``.rrd``. A viewer is opened
only on request and only when a display is available (`open_viewer`); on a remote machine run
``rerun --serve-web FILE.rrd`` instead. rerun is imported lazily, inside the functions.

Layout conventions (all entity paths absolute, SI units unless the name says otherwise):

- the world is the foil frame of docs/conventions.md, z up (``ViewCoordinates.RIGHT_HAND_Z_UP``);
- mesh topology (``Mesh3D:triangle_indices``) is logged once, static; positions and colours are logged
  at each time of the ``iteration`` timeline (`log_surface_topology` + `log_surface`);
- scalar histories are logged column-wise on the ``iteration`` timeline (`log_history`);
- curves against a non-time abscissa (deflection along the span, twist against alpha) are bar charts
  with an explicit abscissa (`log_distribution`), so the viewer shows them with true axes; a
  convergence study's lines against the mesh size use a sequence timeline whose values are the
  (scaled) sizes instead (`record_convergence`);
- per-face quantities (BEM pressure, free-surface elevation) are drawn as flat-coloured faces and the
  raw values are stored on the same entity as an extra component named after the quantity
  (`log_face_field`).

High-level entry points:

`record_fsi(result, path)`
    One FSI run: tip displacement, force and residual histories on ``iteration``, the deformed
    surfaces, pressures and free surface when the result carries them, a markdown summary.
`record_convergence(record, path, layout=...)`
    One mesh-convergence study: each quantity's difference to its Richardson (or finest) value in %,
    and its GCI, against the representative mesh size (a sequence timeline whose values are the
    sizes), in groups of comparable quantities (`ConvergenceLayout`, `QuantityGroup`); markdown tables
    of the levels and of the quantities' order, extrapolation and GCI.

Lower-level functions (`open_recording`, `log_*`, blueprints) are used by the compare study to build
``compare.rrd`` and are public for other studies.
"""

from __future__ import annotations

import enum
import math
import os
import re
import shutil
import subprocess
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from foiltools.files import atomic_path

__all__ = [
    "APPLICATION_ID",
    "ITERATION",
    "LIMIT_ENTITY",
    "MODEL_COLORS",
    "ConvergenceLayout",
    "QuantityDifferences",
    "QuantityGroup",
    "RecordingFile",
    "RecordingKind",
    "colliding_names",
    "colormap",
    "column_name",
    "convergence_blueprint",
    "convergence_quantities",
    "convergence_summary",
    "entity_name",
    "flattened",
    "fsi_blueprint",
    "log_centreline",
    "log_distribution",
    "log_face_field",
    "log_history",
    "log_markdown",
    "log_properties",
    "log_series_style",
    "log_surface",
    "log_surface_topology",
    "log_world",
    "open_recording",
    "open_viewer",
    "quantity_differences",
    "read_blueprint_containers",
    "read_blueprint_views",
    "read_component",
    "read_series",
    "record_convergence",
    "record_fsi",
    "triangulated",
    "viewer_available",
]

# The viewer keeps one blueprint per application id and prefers it over a file's own default layout:
# each kind of recording gets its own id, so that a compare recording opened after a suite recording
# (or after last week's) shows its own views. ``foilfsi-<kind>``, e.g. foilfsi-compare.
APPLICATION_ID = "foilfsi"
ITERATION = "iteration"
# One colour per model everywhere (figures, series, bars): 1D orange, 3D blue, experiment black.
MODEL_COLORS: Mapping[str, tuple[int, int, int]] = {
    "1d": (230, 120, 20),
    "3d": (31, 119, 180),
    "experiment": (30, 30, 30),
    "rigid": (120, 120, 120),
}

FloatArray = NDArray[np.float64]

# viridis, sampled at 9 stops (matplotlib's data); rerun has no colormap for meshes.
_VIRIDIS = np.array(
    [
        [68, 1, 84],
        [71, 44, 122],
        [59, 81, 139],
        [44, 113, 142],
        [33, 144, 141],
        [39, 173, 129],
        [92, 200, 99],
        [170, 220, 50],
        [253, 231, 37],
    ],
    dtype=float,
)


# --- files and streams ---------------------------------------------------------------------------


class RecordingKind(enum.Enum):
    """What a recording shows: one application id (and so one remembered viewer layout) per kind."""

    COMPARE = "compare"
    SUITE = "suite"
    FSI = "fsi"
    CONVERGENCE = "convergence"


@dataclass(frozen=True)
class RecordingFile:
    """Where a recording went.

    Attributes
    ----------
    path
        The ``.rrd`` file.
    written
        False when rerun was disabled (``RERUN=off`` in the environment) and no file was written.
    """

    path: Path
    written: bool


@contextmanager
def open_recording(
    path: str | Path,
    recording_id: str,
    kind: RecordingKind,
    *,
    blueprint: Any = None,
    name: str | None = None,
    result: list[RecordingFile] | None = None,
) -> Iterator[Any]:
    """An explicit `rerun.RecordingStream` saving to ``path``; the file appears when the block ends.

    Parameters
    ----------
    path
        Target ``.rrd`` file. The stream writes to a temporary file beside it, which is renamed onto
        ``path`` after `disconnect` (which writes the footer) when the block succeeds, and removed when
        the block raises (including KeyboardInterrupt).
    recording_id
        The recording id (shown by ``RrdReader(path).recordings()``), e.g. the case name.
    kind
        What the recording shows; its application id is ``foilfsi-<kind>`` (`APPLICATION_ID`).
    blueprint
        A `rerun.blueprint.Blueprint` stored in the file as its default layout.
    name
        Human-readable recording name.
    result
        If given, a `RecordingFile` describing the outcome is appended to it.

    Yields
    ------
    rerun.RecordingStream
        Log to it with the ``log_*`` functions of this module.
    """
    import rerun as rr

    target = Path(path)
    stream = rr.RecordingStream(f"{APPLICATION_ID}-{kind.value}", recording_id=recording_id)
    if not stream.is_enabled():  # RERUN=off disables every stream: log nowhere, write nothing
        try:
            yield stream
        finally:
            stream.disconnect()
        if result is not None:
            result.append(RecordingFile(target, False))
        return
    with atomic_path(target) as temporary:
        stream.save(temporary, default_blueprint=blueprint)
        if name:
            stream.send_recording_name(name)
        try:
            yield stream
        finally:
            stream.disconnect()  # flushes and writes the footer
    if result is not None:
        result.append(RecordingFile(target, True))


def viewer_available() -> bool:
    """True when a display is set and the rerun viewer binary is on PATH."""
    has_display = bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return has_display and shutil.which("rerun") is not None


def open_viewer(path: str | Path) -> str:
    """Open a finished recording in the rerun viewer, detached, when that can work.

    Returns a one-line message saying what happened (a viewer without a display would block and
    lose the data sent to it, so it is not started then).
    """
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return f"no display: open the recording with 'rerun --serve-web {path}' and a browser"
    executable = shutil.which("rerun")
    if executable is None:
        return f"the rerun viewer is not on PATH; open {path} with 'rerun {path}'"
    subprocess.Popen(  # detached: the viewer outlives this process
        [executable, str(path)],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    return f"opened {path} in the rerun viewer"


def flattened(record: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested mapping flattened to ``{"a/b/c": value}`` with JSON-like leaves (numbers, text, lists).

    The key path is joined with ``/``, which the rerun viewer keeps in names (``.`` it turns into
    ``_``, so ``fem3d.level`` would clash with a key ``fem3d_level``: `column_name`).
    """
    flat: dict[str, Any] = {}
    for key, value in record.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flattened(value, name + "/"))
        elif hasattr(value, "value") and hasattr(type(value), "__members__"):  # enums
            flat[name] = value.value
        elif isinstance(value, (bool, int, float, str, np.generic)):
            flat[name] = value.item() if isinstance(value, np.generic) else value
        elif value is None:
            flat[name] = "none"
        else:
            array = np.asarray(value)
            flat[name] = array.ravel().tolist() if array.dtype.kind in "biuf" else str(value)
    return flat


def column_name(name: str) -> str:
    """The name a field gets as an Arrow column in the rerun viewer.

    The viewer turns ``.``, ``-`` and white space in component and property names into ``_`` when it
    builds its tables (measured with rerun 0.41: other characters, ``/`` and ``:`` included, are kept)
    and refuses to open a recording where two different names become equal ("Fail to merge field ...
    due to conflicting metadata"), even across property groups; ``rerun rrd verify`` accepts such a file.
    """
    return re.sub(r"[.\-\s]", "_", name)


def colliding_names(names: Iterable[str]) -> list[tuple[str, ...]]:
    """The groups of distinct ``names`` that are equal after `column_name` (empty when there are none)."""
    groups: dict[str, set[str]] = {}
    for name in names:
        groups.setdefault(column_name(name), set()).add(name)
    return [tuple(sorted(group)) for group in groups.values() if len(group) > 1]


def log_properties(stream: Any, properties: Mapping[str, Mapping[str, Any]]) -> None:
    """Recording properties (``/__properties/<group>``), e.g. ``{"case": ..., "settings": ..., "versions": ...}``.

    Nested mappings are flattened to ``/``-joined keys (`flattened`); lists of numbers stay arrays.

    Raises
    ------
    ValueError
        When two different keys, in one group or in two, would have the same column name in the
        viewer (`colliding_names`): the viewer could not open the file.
    """
    import rerun as rr

    groups = {group: flattened(values) for group, values in properties.items()}
    collisions = colliding_names(name for flat in groups.values() for name in flat)
    if collisions:
        raise ValueError(f"recording properties: names the rerun viewer would take for one: {collisions}")
    for group, flat in groups.items():
        if flat:
            stream.send_property(group, rr.AnyValues(**flat))


def log_world(stream: Any) -> None:
    """The foil frame is right-handed with z up."""
    import rerun as rr

    stream.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)


# --- colours and meshes --------------------------------------------------------------------------


def colormap(values: ArrayLike, value_range: tuple[float, float] | None = None) -> NDArray[np.uint8]:
    """Viridis colours (n, 3) uint8 of scalar values (n,), clipped to ``value_range`` (lo, hi)."""
    v = np.asarray(values, dtype=float).ravel()
    if value_range is None:
        lo, hi = (float(v.min()), float(v.max())) if v.size else (0.0, 1.0)
    else:
        lo, hi = float(value_range[0]), float(value_range[1])
    span = hi - lo if hi > lo else 1.0
    t = np.clip((np.nan_to_num(v, nan=lo) - lo) / span, 0.0, 1.0) * (len(_VIRIDIS) - 1)
    index = np.minimum(t.astype(np.int64), len(_VIRIDIS) - 2)
    fraction = (t - index)[:, None]
    colours = (1.0 - fraction) * _VIRIDIS[index] + fraction * _VIRIDIS[index + 1]
    return np.round(colours).astype(np.uint8)


def triangulated(faces: ArrayLike) -> NDArray[np.int64]:
    """Triangles (m', 3) of triangle or quadrilateral faces (m, 3|4); a quad (a, b, c, d) gives abc, acd.

    A face list may mix both when given as (m, 4) with ``d == -1`` or ``d == c`` for triangles.
    """
    f = np.asarray(faces, dtype=np.int64)
    if f.ndim != 2 or f.shape[1] not in (3, 4):
        raise ValueError(f"faces must be (m, 3) or (m, 4), got shape {f.shape}")
    if f.shape[1] == 3:
        return f
    first = f[:, [0, 1, 2]]
    is_quad = (f[:, 3] >= 0) & (f[:, 3] != f[:, 2])
    second = f[is_quad][:, [0, 2, 3]]
    return np.concatenate([first, second])


def _face_triangle_owner(faces: NDArray[np.int64]) -> NDArray[np.int64]:
    """The face each triangle of `triangulated(faces)` comes from."""
    n = len(faces)
    if faces.shape[1] == 3:
        return np.arange(n)
    is_quad = (faces[:, 3] >= 0) & (faces[:, 3] != faces[:, 2])
    return np.concatenate([np.arange(n), np.flatnonzero(is_quad)])


def log_surface_topology(stream: Any, entity: str, triangles: ArrayLike) -> None:
    """Log a surface's triangles once, static (positions and colours follow per time)."""
    import rerun as rr

    stream.log(entity, rr.Mesh3D.from_fields(triangle_indices=np.asarray(triangles, dtype=np.uint32)), static=True)


def log_surface(
    stream: Any,
    entity: str,
    positions: ArrayLike,
    values: ArrayLike,
    value_range: tuple[float, float] | None = None,
    *,
    quantity: str = "displacement_m",
    static: bool = False,
) -> None:
    """Positions (n, 3) of a surface whose topology was logged by `log_surface_topology`, coloured by values (n,).

    The raw values are stored too, as the component ``quantity`` of the entity. Logged at the
    stream's current time unless ``static``.
    """
    import rerun as rr

    values = np.asarray(values, dtype=float).ravel()
    stream.log(
        entity,
        rr.Mesh3D.from_fields(
            vertex_positions=np.asarray(positions, dtype=np.float32),
            vertex_colors=colormap(values, value_range),
        ),
        rr.AnyValues(**{quantity: values}),
        static=static,
    )


def log_face_field(
    stream: Any,
    entity: str,
    vertices: ArrayLike,
    faces: ArrayLike,
    values: ArrayLike,
    value_range: tuple[float, float] | None = None,
    *,
    quantity: str = "pressure_pa",
    static: bool = False,
    topology: bool = True,
) -> None:
    """A surface of panels (m, 3|4) with one value per face, drawn flat-coloured.

    Every triangle gets its own three vertices so a face has one colour (rerun's Mesh3D colours
    vertices only). The per-face values are stored as the component ``quantity``. The triangles
    (which depend only on the faces) are logged static; pass ``topology=False`` when logging the
    same faces again at a later time (e.g. the next FSI iteration).
    """
    import rerun as rr

    points = np.asarray(vertices, dtype=float)
    face_array = np.asarray(faces, dtype=np.int64)
    values = np.asarray(values, dtype=float).ravel()
    if len(values) != len(face_array):
        raise ValueError(f"{entity}: {len(values)} values for {len(face_array)} faces")
    triangles = triangulated(face_array)
    owner = _face_triangle_owner(face_array)
    corners = points[triangles.ravel()].astype(np.float32)
    colours = np.repeat(colormap(values[owner], value_range), 3, axis=0)
    if topology:
        log_surface_topology(stream, entity, np.arange(len(corners), dtype=np.uint32).reshape(-1, 3))
    stream.log(
        entity,
        rr.Mesh3D.from_fields(vertex_positions=corners, vertex_colors=colours),
        rr.AnyValues(**{quantity: values}),
        static=static,
    )


def log_centreline(
    stream: Any,
    entity: str,
    points: ArrayLike,
    color: Sequence[int] = MODEL_COLORS["1d"],
    *,
    radius: float = 0.003,
    static: bool = False,
) -> None:
    """A beam reference line (n, 3) as a line strip with its nodes."""
    import rerun as rr

    nodes = np.asarray(points, dtype=np.float32)
    stream.log(entity, rr.LineStrips3D([nodes], radii=radius, colors=[color]), static=static)
    stream.log(f"{entity}/nodes", rr.Points3D(nodes, radii=1.6 * radius, colors=[color]), static=static)


# --- plots ---------------------------------------------------------------------------------------


def log_distribution(
    stream: Any,
    entity: str,
    abscissa: ArrayLike,
    values: ArrayLike,
    color: Sequence[int] | None = None,
    *,
    static: bool = True,
) -> None:
    """Values (n,) against an abscissa (n,) (span station, angle, ...) as a bar chart with true axes."""
    import rerun as rr

    x = np.asarray(abscissa, dtype=float).ravel()
    y = np.asarray(values, dtype=float).ravel()
    if x.shape != y.shape:
        raise ValueError(f"{entity}: abscissa {x.shape} and values {y.shape} differ")
    width = float(np.min(np.diff(np.sort(x)))) * 0.45 if len(x) > 1 else 1.0
    stream.log(entity, rr.BarChart(y, abscissa=x, color=color, widths=np.full(len(x), width)), static=static)


def log_series_style(stream: Any, entity: str, name: str, color: Sequence[int]) -> None:
    """Static name and colour of a scalar series (same entity as its Scalars)."""
    import rerun as rr

    stream.log(entity, rr.SeriesLines(colors=[color], names=name, widths=2.0), static=True)


def log_history(
    stream: Any,
    prefix: str,
    history: Sequence[Mapping[str, Any]],
    keys: Mapping[str, float] | Sequence[str],
    *,
    name: str | None = None,
    color: Sequence[int] | None = None,
    timeline: str = ITERATION,
) -> list[str]:
    """Scalar histories on a sequence timeline, one column-wise send per quantity.

    Parameters
    ----------
    prefix
        Entity prefix; quantity ``k`` goes to ``{prefix}/{k}`` (or ``{prefix}/{k}_{suffix}`` through
        the ``keys`` mapping's names, see below).
    history
        One record per iteration, each with an ``"iteration"`` entry (else the row index is used).
    keys
        Which entries to log; a mapping ``{key: scale}`` multiplies the values (e.g. 1e3 for mm,
        with the entity named by the key and the caller choosing a descriptive key).
    name, color
        Series name and colour (static `log_series_style`).

    Returns
    -------
    list of str
        The entity paths written.
    """
    import rerun as rr

    scales = dict(keys) if isinstance(keys, Mapping) else dict.fromkeys(keys, 1.0)
    if not history:
        return []
    iterations = np.array([int(row.get("iteration", i)) for i, row in enumerate(history)], dtype=np.int64)
    written = []
    for key, scale in scales.items():
        raw = [row.get(key) for row in history]
        values = np.array([_scalar(v) for v in raw], dtype=float) * scale
        keep = np.isfinite(values)
        if not keep.any():
            continue
        entity = f"{prefix}/{key}"
        stream.send_columns(
            entity,
            indexes=[rr.TimeColumn(timeline, sequence=iterations[keep])],
            columns=rr.Scalars.columns(scalars=values[keep]),
        )
        if name is not None and color is not None:
            log_series_style(stream, entity, name, color)
        written.append(entity)
    return written


def _scalar(value: Any) -> float:
    """A history entry as one number: vectors give their norm, missing values nan."""
    if value is None:
        return math.nan
    array = np.asarray(value, dtype=float)
    return float(np.linalg.norm(array)) if array.ndim else float(array)


def log_markdown(stream: Any, entity: str, text: str) -> None:
    """A static markdown document."""
    import rerun as rr

    stream.log(entity, rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN), static=True)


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


def _get(source: Any, name: str, default: Any = None) -> Any:
    """Attribute or mapping entry."""
    if isinstance(source, Mapping):
        return source.get(name, default)
    return getattr(source, name, default)


def _fsi_summary(record: Mapping[str, Any]) -> str:
    station = _get(_get(record, "relative", {}) or {}, "station", {}) or {}
    lines = [
        f"# FSI, {record.get('model', '?')} model",
        "",
        "| quantity | value |",
        "|---|---:|",
        f"| converged | {record.get('converged')} |",
        f"| iterations | {record.get('iterations')} |",
    ]
    if "cl" in record:
        lines.append(f"| C_L | {float(record['cl']):.4f} |")
    if station:
        lines.append(f"| station y (m) | {float(station.get('y_m', math.nan)):.3f} |")
        lines.append(
            f"| vertical displacement, relative (mm) | {1e3 * float(station.get('vertical_displacement_m', math.nan)):.3f} |"
        )
        lines.append(f"| twist, relative (deg) | {float(station.get('twist_deg', math.nan)):.4f} |")
    for key, value in (record.get("time_s") or {}).items():
        lines.append(f"| time {key} (s) | {float(value):.3g} |")
    return "\n".join(lines) + "\n"


def record_fsi(
    result: Any,
    path: str | Path,
    *,
    recording_id: str | None = None,
    properties: Mapping[str, Mapping[str, Any]] | None = None,
    fields: Mapping[str, Any] | None = None,
) -> RecordingFile:
    """Write the recording of one FSI run.

    Parameters
    ----------
    result
        The ``fsi`` record of docs/cli.md (a mapping with ``model``, ``converged``, ``iterations``,
        ``history`` = [{``iteration``, ``tip_displacement_m``, ``force_n``, ``eps_s``, ``eps_f``}, ...],
        ``relative``, ``cl``, ``time_s``), or an object with an ``as_record()`` method returning it.
    path
        The ``.rrd`` file to write.
    recording_id
        Defaults to ``fsi-<model>``.
    properties
        Recording properties, e.g. ``{"case": ..., "settings": ..., "versions": ...}``.
    fields
        Optional geometry (m), e.g. `foilfsi.studies.comparison.ModelFields.as_recording_fields()`:
        ``"surface"``: {``vertices`` (n, 3), ``triangles`` (m, 3), ``displacement`` (n, 3)} the deformed
        structure surface (3D skin or 1D reconstructed surface), foil frame;
        ``"centreline"``: (k, 3) deformed beam line, foil frame;
        ``"panels"``: {``vertices`` (p, 3) deformed, ``faces`` (q, 4), ``pressure`` (q,) Pa}, and
        ``"free_surface"``: {``vertices`` (r, 3), ``faces`` (s, 4), ``elevation`` (s,) m}, both in the
        flow frame (free surface z = 0).

    Returns
    -------
    RecordingFile
    """
    record = result.as_record() if hasattr(result, "as_record") else result
    model = str(_get(record, "model", "model"))
    color = MODEL_COLORS.get(model, (100, 100, 100))
    history = list(_get(record, "history", []) or [])
    outcome: list[RecordingFile] = []
    with open_recording(
        path,
        recording_id or f"fsi-{model}",
        RecordingKind.FSI,
        blueprint=fsi_blueprint(),
        name=f"FSI {model}",
        result=outcome,
    ) as stream:
        log_world(stream)
        if properties:
            log_properties(stream, properties)
        log_history(
            stream, "/fsi/history/tip_displacement_mm", history, {"tip_displacement_m": 1e3}, name=model, color=color
        )
        log_history(stream, "/fsi/history/force_n", history, ["force_n"], name=model, color=color)
        log_history(stream, "/fsi/history/residual", history, ["eps_s", "eps_f"])
        last = int(history[-1].get("iteration", len(history) - 1)) if history else 0
        _log_fsi_fields(stream, "/fsi", fields or {}, color, last)
        log_markdown(stream, "/summary", _fsi_summary(record))
    return outcome[0]


def _log_fsi_fields(stream: Any, prefix: str, fields: Mapping[str, Any], color: Sequence[int], iteration: int) -> None:
    stream.set_time(ITERATION, sequence=iteration)
    surface = fields.get("surface")
    if surface is not None:
        vertices = np.asarray(surface["vertices"], dtype=float)
        displacement = np.asarray(surface["displacement"], dtype=float)
        log_surface_topology(stream, f"{prefix}/structure/surface", surface["triangles"])
        log_surface(
            stream, f"{prefix}/structure/surface", vertices + displacement, np.linalg.norm(displacement, axis=1)
        )
    line = fields.get("centreline")
    if line is not None:
        log_centreline(stream, f"{prefix}/structure/centreline", line, color)
    panels = fields.get("panels")
    if panels is not None:
        log_face_field(stream, f"{prefix}/flow/pressure", panels["vertices"], panels["faces"], panels["pressure"])
    free = fields.get("free_surface")
    if free is not None:
        log_face_field(
            stream,
            f"{prefix}/flow/free_surface",
            free["vertices"],
            free["faces"],
            free["elevation"],
            quantity="elevation_m",
        )


def convergence_quantities(record: Mapping[str, Any], prefix: str = "") -> dict[str, Mapping[str, Any]]:
    """Every grid-convergence result in a study record: nested mappings holding a list of numbers under
    ``values``, one per level, coarsest first (e.g. `foiltools.gci.ConvergenceStudy.as_dict()`),
    named by their key path joined with ``.`` (a leading ``quantities.`` dropped)."""
    found: dict[str, Mapping[str, Any]] = {}
    for key, value in record.items():
        if not isinstance(value, Mapping):
            continue
        name = f"{prefix}{key}"
        values = value.get("values")
        if (
            isinstance(values, (list, tuple, np.ndarray))
            and len(values)
            and all(isinstance(v, (int, float, np.number)) for v in np.asarray(values, dtype=object).ravel())
        ):
            found[name.removeprefix("quantities.")] = value
        else:
            found.update(convergence_quantities(value, name + "."))
    return found


# --- mesh-convergence recordings -----------------------------------------------------------------

# Colours of the quantities of one plot, in order (matplotlib's tab10).
_SERIES_COLORS = (
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
)
#: entity name of the h = 0 marker of each convergence plot (no quantity may take it)
LIMIT_ENTITY = "h_to_0"
# Sequence timelines hold integers: the sizes are scaled and rounded, at most this relative error.
_SIZE_ROUNDING = 5e-3


@dataclass(frozen=True)
class QuantityGroup:
    """Quantities of a convergence study plotted together because they are comparable in kind.

    Attributes
    ----------
    title
        Title of the group's plots, e.g. ``"stiffness diagonal"``.
    labels
        ``{quantity: legend label}`` with quantities named as by `convergence_quantities`, in plot order.
        A quantity of the mapping that the record does not hold is ignored.
    """

    title: str
    labels: Mapping[str, str]


@dataclass(frozen=True)
class ConvergenceLayout:
    """How `record_convergence` shows a study: the size abscissa, the groups of quantities, the tables.

    Attributes
    ----------
    title
        Heading of the summary, e.g. ``"Section mesh convergence, case ifremer-naca0015"``.
    sizes : (n,)
        Representative mesh size of each level, coarsest first, in the unit of the study record.
    size_timeline
        Name of the timeline holding the scaled sizes, with their unit, e.g. ``"skin element size (µm)"``.
        It is the abscissa of every plot.
    size_scale
        Timeline value per unit of ``sizes`` (1e6 from metres to µm). Sequence timelines hold integers,
        so the scaled sizes are rounded; the scale must keep that rounding below 0.5 % (checked).
    groups
        The plotted groups; quantities in none of them form a group ``"other quantities"``.
    level_rows
        The levels table: one row per level, ``{column heading: value}``; empty gives level and size.
    notes
        Markdown paragraphs printed after the tables (the study's verdict, its conditions).
    """

    title: str
    sizes: tuple[float, ...]
    size_timeline: str
    size_scale: float
    groups: tuple[QuantityGroup, ...] = ()
    level_rows: tuple[Mapping[str, Any], ...] = ()
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class QuantityDifferences:
    """One quantity of a study as it is plotted: its levels relative to a reference value.

    Attributes
    ----------
    name, label
        The quantity (as named by `convergence_quantities`) and its legend label.
    values : (n,)
        The quantity on each level, coarsest first.
    reference
        The Richardson extrapolation when the observed order is defined, else the finest value.
    extrapolated_reference
        True when ``reference`` is the Richardson extrapolation.
    difference_percent : (n,)
        100 (values - reference) / |reference|, signed.
    gci_percent : (n-1,)
        100 x the GCI of each level but the coarsest (empty when the record has none).
    observed_order, extrapolated, gci_fine
        As in the record (nan when absent); ``gci_fine`` relative, not in %.
    """

    name: str
    label: str
    values: FloatArray
    reference: float
    extrapolated_reference: bool
    difference_percent: FloatArray
    gci_percent: FloatArray
    observed_order: float
    extrapolated: float
    gci_fine: float


def quantity_differences(name: str, data: Mapping[str, Any], label: str | None = None) -> QuantityDifferences:
    """The plotted form of one grid-convergence result (`foiltools.gci.ConvergenceStudy.as_dict`).

    Raises ValueError when the reference value is zero (a relative difference has no meaning then; such
    symmetry zeros are flagged ``significant: False`` by the studies and left out before this).
    """
    values = np.asarray(data["values"], dtype=float).ravel()
    order = _scalar(data.get("observed_order"))
    extrapolated = _scalar(data.get("extrapolated"))
    use_extrapolation = math.isfinite(order) and math.isfinite(extrapolated)
    reference = extrapolated if use_extrapolation else float(values[-1])
    if reference == 0.0 or not math.isfinite(reference):
        raise ValueError(f"{name}: the reference value is {reference}; a relative difference is undefined")
    gci_levels = data.get("gci_levels")
    return QuantityDifferences(
        name=name,
        label=label or name,
        values=values,
        reference=float(reference),
        extrapolated_reference=use_extrapolation,
        difference_percent=100.0 * (values - reference) / abs(reference),
        gci_percent=100.0 * np.asarray(gci_levels if gci_levels is not None else [], dtype=float).ravel(),
        observed_order=order,
        extrapolated=extrapolated,
        gci_fine=_scalar(data.get("gci_fine")),
    )


def entity_name(text: str) -> str:
    """``text`` as an entity-path part of letters, digits and ``_`` only.

    rerun turns ``.``, ``-`` and spaces of property and column names into ``_``; two names that become
    equal that way make a file the viewer cannot open. Names built here are already normalised, so
    checking them for duplicates (`record_convergence` does) is enough.
    """
    return re.sub(r"[^0-9A-Za-z]+", "_", text).strip("_") or "_"


def _default_layout(record: Mapping[str, Any], quantities: Mapping[str, Mapping[str, Any]]) -> ConvergenceLayout:
    """Level and size table only, one group, sizes taken from the quantities (``sizes``)."""
    sizes = next((q["sizes"] for q in quantities.values() if q.get("sizes") is not None), None)
    if sizes is None:
        raise ValueError("record_convergence needs a layout with the sizes, or quantities holding 'sizes'")
    sizes = np.asarray(sizes, dtype=float)
    scale = 10.0 ** math.ceil(math.log10(1.0 / (_SIZE_ROUNDING * float(np.min(np.abs(sizes))))))
    return ConvergenceLayout(
        title=f"Mesh convergence: {record.get('study', 'convergence')}",
        sizes=tuple(sizes.tolist()),
        size_timeline=f"mesh size (x {1.0 / scale:.0e})",
        size_scale=scale,
    )


def _size_times(layout: ConvergenceLayout) -> NDArray[np.int64]:
    """The sizes as integers on the size timeline; refuses a scale that rounds them too coarsely."""
    scaled = np.asarray(layout.sizes, dtype=float) * layout.size_scale
    times = np.round(scaled).astype(np.int64)
    if np.any(np.abs(times - scaled) > _SIZE_ROUNDING * np.abs(scaled)) or len(set(times.tolist())) != len(times):
        raise ValueError(
            f"size_scale {layout.size_scale:g} rounds the sizes {list(layout.sizes)} by more than "
            f"{100 * _SIZE_ROUNDING:g} %; use a larger scale"
        )
    return times


def _plotted(data: Mapping[str, Any]) -> bool:
    """False for a symmetry zero (flagged ``significant: False``) or a quantity whose reference is 0."""
    if data.get("significant", True) is False:
        return False
    values = np.asarray(data["values"], dtype=float).ravel()
    order, extrapolated = _scalar(data.get("observed_order")), _scalar(data.get("extrapolated"))
    reference = extrapolated if math.isfinite(order) and math.isfinite(extrapolated) else float(values[-1])
    return math.isfinite(reference) and reference != 0.0


def _grouped_differences(
    quantities: Mapping[str, Mapping[str, Any]], layout: ConvergenceLayout
) -> tuple[list[tuple[str, list[QuantityDifferences]]], list[str]]:
    """The plotted quantities by group (title, quantities), and the names of those not plotted."""
    left_out = [name for name, data in quantities.items() if not _plotted(data)]
    placed: set[str] = set(left_out)
    groups: list[tuple[str, list[QuantityDifferences]]] = []
    for group in layout.groups:
        members = []
        for name, label in group.labels.items():
            if name in quantities and name not in placed:
                placed.add(name)
                members.append(quantity_differences(name, quantities[name], label))
        if members:
            groups.append((group.title, members))
    others = [quantity_differences(name, data) for name, data in quantities.items() if name not in placed]
    if others:
        groups.append(("other quantities", others))
    return groups, left_out


def _padded_range(values: ArrayLike) -> tuple[float, float]:
    """A plot range holding 0 and the values, 8 % of the span added on each side."""
    v = np.asarray(values, dtype=float).ravel()
    v = v[np.isfinite(v)]
    lo, hi = min(0.0, float(v.min(initial=0.0))), max(0.0, float(v.max(initial=0.0)))
    pad = 0.08 * (hi - lo) if hi > lo else 1.0
    return lo - pad, hi + pad


def convergence_blueprint(
    groups: Sequence[tuple[str, str, tuple[float, float], tuple[float, float] | None]],
    size_timeline: str,
    largest_size: int,
) -> Any:
    """Layout of `record_convergence`: per group, the difference to the reference over the GCI; the tables.

    Parameters
    ----------
    groups
        ``(entity name, title, difference range, GCI range or None)`` of each group, in order; the
        ranges (lo, hi) in % hold 0, so each plot shows how far the levels are from the reference.
    size_timeline
        The abscissa of the plots (selected in the time panel).
    largest_size
        The largest value on the size timeline: every plot shows 0 ... 1.1 x that (the viewer's
        default range follows the time cursor and hides most levels).
    """
    import rerun as rr
    import rerun.blueprint as rrb

    interaction = rrb.PlotInteraction(tooltip_mode="All", points_display="Always")
    axis_x = rrb.TimeAxis(
        view_range=rr.TimeRange(
            start=rrb.TimeRangeBoundary.absolute(seq=0),
            end=rrb.TimeRangeBoundary.absolute(seq=math.ceil(1.1 * largest_size)),
        )
    )
    legend = rrb.PlotLegend("LeftTop")

    def plot(name: str, origin: str, value_range: tuple[float, float]) -> Any:
        return rrb.TimeSeriesView(
            name=name,
            origin=origin,
            axis_x=axis_x,
            axis_y=rrb.ScalarAxis(range=value_range),
            interaction=interaction,
            plot_legend=legend,
        )

    columns = []
    for name, title, difference_range, gci_range in groups:
        views = [plot(f"{title}: difference to reference (%)", f"/convergence/difference/{name}", difference_range)]
        if gci_range is not None:
            views.append(plot(f"{title}: GCI (%)", f"/convergence/gci/{name}", gci_range))
        columns.append(rrb.Vertical(*views, name=title))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Horizontal(*columns, name="plots"),
            rrb.TextDocumentView(name="Summary", origin="/summary"),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=size_timeline, state="collapsed", play_state="paused"),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
    )


def _series_style(label: str, color: Sequence[int]) -> list[Any]:
    """A line through circles, named and coloured."""
    import rerun as rr

    return [
        rr.SeriesLines(names=label, colors=[color], widths=2.0),
        rr.SeriesPoints(names=label, colors=[color], markers="circle", marker_sizes=4.0),
    ]


def _cell(value: Any, digits: int = 4) -> str:
    """A table cell: numbers to ``digits`` significant figures, nan as a dash, text as it is."""
    if isinstance(value, bool) or value is None:
        return "–" if value is None else str(value)
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return f"{value:.{digits}g}" if math.isfinite(value) else "–"
    return str(value).replace("|", "\\|")


def _table(headings: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    lines = [
        "| " + " | ".join(headings) + " |",
        "|" + "|".join("---" if i == 0 else "---:" for i in range(len(headings))) + "|",
    ]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def convergence_summary(
    layout: ConvergenceLayout,
    groups: Sequence[tuple[str, Sequence[QuantityDifferences]]],
    left_out: Sequence[str] = (),
) -> str:
    """The markdown summary of `record_convergence`: the levels table, one quantities table per group,
    the quantities not plotted (``left_out``) and the layout's notes."""
    n_levels = len(layout.sizes)
    level_rows = layout.level_rows or tuple({"level": i, "size": size} for i, size in enumerate(layout.sizes))
    headings = list(level_rows[0])
    lines = [f"# {layout.title}", "", "## Levels", ""]
    lines += _table(headings, [[_cell(row.get(heading)) for heading in headings] for row in level_rows])
    lines += [
        "",
        "## Quantities",
        "",
        f"Plots: abscissa {layout.size_timeline}, the viewer's timeline; ordinate the difference "
        "(f - f_ref) / |f_ref| in %, with f_ref the Richardson extrapolation where the observed order p is "
        "defined (ref = R) and the finest level where it is not (ref = F: the changes are not monotone); "
        "below, the GCI of each level against its coarser neighbour (Roache 1994, Fs = 1.25). Where p is "
        "not defined, the extrapolation and the GCI assume p = 1.",
    ]
    level_headings = [f"L{i} (%)" for i in range(n_levels)]
    for title, members in groups:
        rows = [
            [
                member.label,
                _cell(member.values[-1], 6),
                "R" if member.extrapolated_reference else "F",
                *(f"{d:+.3g}" for d in member.difference_percent),
                _cell(member.observed_order, 3),
                _cell(member.extrapolated, 6),
                _cell(100.0 * member.gci_fine, 3),
            ]
            for member in members
        ]
        lines += ["", f"### {title}", ""]
        lines += _table(
            ["quantity", "finest value", "ref", *level_headings, "order p", "extrapolated", "GCI fine (%)"], rows
        )
    if left_out:
        lines += [
            "",
            "Not plotted (symmetry zeros below the study's significance threshold, or a zero reference; "
            "their values are in the JSON record): " + ", ".join(left_out) + ".",
        ]
    for note in layout.notes:
        lines += ["", note]
    return "\n".join(lines) + "\n"


def record_convergence(
    record: Mapping[str, Any],
    path: str | Path,
    *,
    layout: ConvergenceLayout | None = None,
    recording_id: str | None = None,
    properties: Mapping[str, Mapping[str, Any]] | None = None,
) -> RecordingFile:
    """Write the recording of one mesh-convergence study.

    Parameters
    ----------
    record
        The study record, e.g. ``{"study": NAME, "levels": [...], "quantities": {QUANTITY: S}}``; every
        nested mapping holding ``values`` (one number per level, coarsest first; e.g.
        `foiltools.gci.ConvergenceStudy.as_dict()`, with ``observed_order``, ``extrapolated``,
        ``gci_fine``, ``gci_levels``) is a quantity (`convergence_quantities`). A quantity with
        ``significant: False`` (a symmetry zero), or whose reference value is 0, is listed but not plotted.
    path
        The ``.rrd`` file to write.
    layout
        Sizes, groups and tables (each study's ``recording_layout``); without it the sizes come from the
        quantities' ``sizes`` and all quantities share one plot.
    recording_id, properties
        As in `record_fsi`.

    Each plotted quantity is logged as `quantity_differences`: its difference to its reference in %
    under ``/convergence/difference/GROUP/QUANTITY`` and its GCI per level in % under
    ``/convergence/gci/GROUP/QUANTITY``, both on the size timeline (``layout.size_timeline``, values
    ``round(size * layout.size_scale)``), with the quantity's finest value, reference, order and GCI as
    static components of the difference entity; ``/summary`` holds the markdown tables
    (`convergence_summary`).

    Raises
    ------
    ValueError
        When two quantity or group names are equal once made entity names (`entity_name`), or the size
        scale rounds the sizes too coarsely.
    """
    import rerun as rr

    study = str(record.get("study", "convergence"))
    quantities = convergence_quantities(record)
    layout = layout or _default_layout(record, quantities)
    times = _size_times(layout)
    groups, left_out = _grouped_differences(quantities, layout)
    named = [(entity_name(title), title, [(entity_name(m.name), m) for m in members]) for title, members in groups]
    for kind, names in (
        ("group", [group for group, _, _ in named]),
        ("quantity", [LIMIT_ENTITY] + [name for _, _, members in named for name, _ in members]),
    ):
        duplicates = sorted({name for name in names if names.count(name) > 1})
        if duplicates:
            raise ValueError(f"{study}: {kind} names {duplicates} collide once normalised for rerun")
    for _, _, members in named:
        for _, member in members:
            if len(member.values) != len(times):
                raise ValueError(f"{member.name}: {len(member.values)} values for {len(times)} levels")
    plots = []
    for group, title, members in named:
        gci = [member.gci_percent for _, member in members if len(member.gci_percent)]
        differences = np.concatenate([member.difference_percent for _, member in members])
        plots.append((group, title, _padded_range(differences), _padded_range(np.concatenate(gci)) if gci else None))
    blueprint = convergence_blueprint(plots, layout.size_timeline, int(times.max()))
    outcome: list[RecordingFile] = []
    with open_recording(
        path,
        recording_id or f"convergence-{study}",
        RecordingKind.CONVERGENCE,
        blueprint=blueprint,
        name=layout.title,
        result=outcome,
    ) as stream:
        if properties:
            log_properties(stream, properties)
        for group, _, members in named:
            for index, (name, member) in enumerate(members):
                color = _SERIES_COLORS[index % len(_SERIES_COLORS)]
                entity = f"/convergence/difference/{group}/{name}"
                stream.log(
                    entity,
                    *_series_style(
                        member.label if member.extrapolated_reference else f"{member.label} (vs finest)", color
                    ),
                    rr.AnyValues(
                        finest_value=float(member.values[-1]),
                        reference_value=member.reference,
                        reference_is_extrapolated=member.extrapolated_reference,
                        observed_order=member.observed_order,
                        gci_fine_percent=100.0 * member.gci_fine,
                    ),
                    static=True,
                )
                stream.send_columns(
                    entity,
                    indexes=[rr.TimeColumn(layout.size_timeline, sequence=times)],
                    columns=rr.Scalars.columns(scalars=member.difference_percent),
                )
                if len(member.gci_percent):
                    entity = f"/convergence/gci/{group}/{name}"
                    stream.log(entity, *_series_style(member.label, color), static=True)
                    stream.send_columns(
                        entity,
                        indexes=[rr.TimeColumn(layout.size_timeline, sequence=times[-len(member.gci_percent) :])],
                        columns=rr.Scalars.columns(scalars=member.gci_percent),
                    )
            # h = 0, where the differences to the Richardson value and the GCI vanish: a marker at (0, 0)
            # in every plot, which also anchors the viewer's axis ticks (at its first time) on round sizes.
            has_gci = any(len(member.gci_percent) for _, member in members)
            for kind in ("difference", "gci") if has_gci else ("difference",):
                entity = f"/convergence/{kind}/{group}/{LIMIT_ENTITY}"
                stream.log(
                    entity,
                    rr.SeriesPoints(names="h → 0", colors=[(200, 200, 200)], markers="cross", marker_sizes=6.0),
                    static=True,
                )
                stream.send_columns(
                    entity,
                    indexes=[rr.TimeColumn(layout.size_timeline, sequence=[0])],
                    columns=rr.Scalars.columns(scalars=[0.0]),
                )
        log_markdown(stream, "/summary", convergence_summary(layout, groups, left_out))
    return outcome[0]


# --- reading recordings back (tests, inspection) -------------------------------------------------


def read_series(path: str | Path, entity: str, timeline: str = ITERATION) -> tuple[NDArray[np.int64], FloatArray]:
    """The (times, values) of a scalar series logged with `log_history`, sorted by time."""
    import pyarrow.compute as pc
    from rerun.chunk import RrdReader

    times, values = [], []
    for chunk in RrdReader(path).store().stream().filter(content=entity, is_static=False).to_chunks():
        batch = chunk.to_record_batch()
        if "Scalars:scalars" not in batch.schema.names or timeline not in batch.schema.names:
            continue
        times.append(batch.column(timeline).to_numpy())
        values.append(pc.list_flatten(batch.column("Scalars:scalars")).to_numpy())
    if not times:
        raise KeyError(f"no scalar series {entity!r} on timeline {timeline!r} in {path}")
    t = np.concatenate(times).astype(np.int64)
    v = np.concatenate(values).astype(float)
    order = np.argsort(t, kind="stable")
    return t[order], v[order]


def read_component(path: str | Path, entity: str, component: str, *, static: bool | None = None) -> list[Any]:
    """Every logged value of one component of an entity (``"Mesh3D:vertex_positions"``, ``"pressure_pa"``,
    ``"BarChart:values"``, ...), in file order, as numpy arrays (lists flattened) or python values."""
    from rerun.chunk import RrdReader

    stream = RrdReader(path).store().stream().filter(content=entity)
    if static is not None:
        stream = stream.filter(is_static=static)
    found = []
    for chunk in stream.to_chunks():
        batch = chunk.to_record_batch()
        if component not in batch.schema.names:
            continue
        column = batch.column(component)
        for row in range(batch.num_rows):
            cell = column[row]
            if not cell.is_valid:
                continue
            value = cell.as_py()
            if isinstance(value, list) and value and isinstance(value[0], dict) and "buffer" in value[0]:
                tensor = value[0]
                found.append(np.asarray(tensor["buffer"]).reshape(tensor["shape"]))
            elif isinstance(value, list) and len(value) == 1 and isinstance(value[0], str):
                found.append(value[0])
            else:
                found.append(np.asarray(value))
    return found


_CONTAINER_KINDS = {1: "tabs", 2: "horizontal", 3: "vertical", 4: "grid"}


def _blueprint_entities(path: str | Path) -> dict[str, dict[str, Any]]:
    """Every blueprint entity (``/view/<id>``, ``/container/<id>``) with its components' first values."""
    from rerun.chunk import RrdReader

    reader = RrdReader(path)
    entities: dict[str, dict[str, Any]] = {}
    for blueprint in reader.blueprints():
        for chunk in reader.stream(store=blueprint).to_chunks():
            batch = chunk.to_record_batch()
            values = entities.setdefault(str(chunk.entity_path), {})
            for name in batch.schema.names:
                if ":" in name:
                    cell = batch.column(name)[batch.num_rows - 1]
                    values[name] = cell.as_py() if cell.is_valid else None
    return entities


def read_blueprint_views(path: str | Path) -> dict[str, tuple[str, str]]:
    """The views of the blueprint stored in a recording: ``{display name: (class, origin)}``."""
    views = {}
    for entity, values in _blueprint_entities(path).items():
        if "ViewBlueprint:class_identifier" in values:
            name = (values.get("ViewBlueprint:display_name") or [entity])[0]
            views[name] = (values["ViewBlueprint:class_identifier"][0], values["ViewBlueprint:space_origin"][0])
    return views


def read_blueprint_containers(path: str | Path) -> list[tuple[str, str, list[str]]]:
    """The containers of the stored blueprint: ``[(kind, display name, [child display names])]``.

    ``kind`` is ``tabs``, ``horizontal``, ``vertical`` or ``grid``; a Horizontal container holding the
    1D and 3D views is what "side by side" means.
    """
    entities = _blueprint_entities(path)

    def display(child: str) -> str:
        values = entities.get("/" + child.lstrip("/"), {})
        name = values.get("ViewBlueprint:display_name") or values.get("ContainerBlueprint:display_name")
        return name[0] if name else child

    containers = []
    for entity, values in entities.items():
        if "ContainerBlueprint:container_kind" in values:
            kind = _CONTAINER_KINDS.get(int(values["ContainerBlueprint:container_kind"][0]), "?")
            name = (values.get("ContainerBlueprint:display_name") or [entity])[0]
            children = [display(child) for child in values.get("ContainerBlueprint:contents") or []]
            containers.append((kind, name, children))
    return containers
