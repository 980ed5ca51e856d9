"""Rerun recordings: files and streams, and the logging primitives every recording of foilfsi uses.

A recording is written to a file by default, atomically (a temporary file beside the target, renamed
when the stream is closed), so an interrupted run leaves no half-written ``.rrd``. A viewer is opened
only on request and only when a display is available (`open_viewer`). rerun is imported lazily.

Layout conventions (all entity paths absolute, SI units unless the name says otherwise):

- the world is the foil frame of docs/conventions.md, z up (``ViewCoordinates.RIGHT_HAND_Z_UP``);
- mesh topology (``Mesh3D:triangle_indices``) is logged once, static; positions and colours are logged
  at each time of the ``iteration`` timeline (`log_surface_topology` + `log_surface`);
- scalar histories are logged column-wise on the ``iteration`` timeline (`log_history`);
- curves against a non-time abscissa (deflection along the span, twist against alpha) are bar charts
  with an explicit abscissa (`log_distribution`), so the viewer shows them with true axes;
- per-face quantities (BEM pressure, free-surface elevation) are drawn as flat-coloured faces and the
  raw values are stored on the same entity as an extra component named after the quantity
  (`log_face_field`).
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
    "MODEL_COLORS",
    "RecordingFile",
    "RecordingKind",
    "colliding_names",
    "colormap",
    "column_name",
    "flattened",
    "log_centerline",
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
    if not stream.is_enabled():  # type: ignore[misc]  # RERUN=off disables every stream: log nowhere, write nothing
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
        rr.AnyValues(**{quantity: values}),  # type: ignore[arg-type]  # rerun types its keyword values as bool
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
        rr.AnyValues(**{quantity: values}),  # type: ignore[arg-type]  # rerun types its keyword values as bool
        static=static,
    )


def log_centerline(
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
