"""The recording of one mesh-convergence study: `record_convergence`.

Each quantity's difference to its Richardson (or finest) value in %, and its GCI, against the
representative mesh size (a sequence timeline whose values are the sizes), in groups of comparable
quantities (`ConvergenceLayout`, `QuantityGroup`); markdown tables of the levels and of the quantities'
order, extrapolation and GCI.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from foilfsi.recording.streams import (
    RecordingFile,
    RecordingKind,
    _scalar,
    log_markdown,
    log_properties,
    open_recording,
)
from foiltools.arrays import FloatArray

__all__ = [
    "LIMIT_ENTITY",
    "ConvergenceLayout",
    "QuantityDifferences",
    "QuantityGroup",
    "convergence_blueprint",
    "convergence_quantities",
    "convergence_summary",
    "entity_name",
    "quantity_differences",
    "record_convergence",
]


def convergence_quantities(record: Mapping[str, Any], prefix: str = "") -> dict[str, Mapping[str, Any]]:
    """Every grid-convergence result in a study record: nested mappings holding a list of numbers under
    ``values``, one per level, coarsest first (e.g. `foiltools.gci.ConvergenceStudy.as_dict()`),
    named by their key path joined with ``.`` (a leading ``quantities.`` dropped).
    """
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
    the quantities not plotted (``left_out``) and the layout's notes.
    """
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
    study = str(record.get("study", "convergence"))
    quantities = convergence_quantities(record)
    layout = layout or _default_layout(record, quantities)
    times = _size_times(layout)
    groups, left_out = _grouped_differences(quantities, layout)
    named = _entity_named_groups(study, groups, len(times))
    outcome: list[RecordingFile] = []
    with open_recording(
        path,
        recording_id or f"convergence-{study}",
        RecordingKind.CONVERGENCE,
        blueprint=convergence_blueprint(_plots(named), layout.size_timeline, int(times.max())),
        name=layout.title,
        result=outcome,
    ) as stream:
        if properties:
            log_properties(stream, properties)
        for group, _, members in named:
            for index, (name, member) in enumerate(members):
                _log_quantity(
                    stream, f"{group}/{name}", member, _SERIES_COLORS[index % len(_SERIES_COLORS)], layout, times
                )
            _log_limit_markers(stream, group, any(len(member.gci_percent) for _, member in members), layout)
        log_markdown(stream, "/summary", convergence_summary(layout, groups, left_out))
    return outcome[0]


NamedGroups = list[tuple[str, str, list[tuple[str, "QuantityDifferences"]]]]


def _entity_named_groups(
    study: str, groups: Sequence[tuple[str, Sequence[QuantityDifferences]]], n_levels: int
) -> NamedGroups:
    """The groups and their quantities with entity names: ``[(group, title, [(name, quantity), ...]), ...]``.

    Raises
    ------
    ValueError
        When two names collide once normalised for rerun, or a quantity has not one value per level.
    """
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
            if len(member.values) != n_levels:
                raise ValueError(f"{member.name}: {len(member.values)} values for {n_levels} levels")
    return named


def _plots(named: NamedGroups) -> list[tuple[str, str, tuple[float, float], tuple[float, float] | None]]:
    """Each group's plot: its entity name, title and the ranges of its differences and GCIs (%)."""
    plots = []
    for group, title, members in named:
        gci = [member.gci_percent for _, member in members if len(member.gci_percent)]
        differences = np.concatenate([member.difference_percent for _, member in members])
        plots.append((group, title, _padded_range(differences), _padded_range(np.concatenate(gci)) if gci else None))
    return plots


def _log_quantity(
    stream: Any,
    entity: str,
    member: QuantityDifferences,
    color: Sequence[int],
    layout: ConvergenceLayout,
    times: NDArray[np.int64],
) -> None:
    """One quantity's difference (with its finest value, reference, order and GCI as static components)
    and its GCI per level, on the size timeline.
    """
    import rerun as rr

    difference = f"/convergence/difference/{entity}"
    label = member.label if member.extrapolated_reference else f"{member.label} (vs finest)"
    stream.log(
        difference,
        *_series_style(label, color),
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
        difference,
        indexes=[rr.TimeColumn(layout.size_timeline, sequence=times)],
        columns=rr.Scalars.columns(scalars=member.difference_percent),
    )
    if len(member.gci_percent):
        gci = f"/convergence/gci/{entity}"
        stream.log(gci, *_series_style(member.label, color), static=True)
        stream.send_columns(
            gci,
            indexes=[rr.TimeColumn(layout.size_timeline, sequence=times[-len(member.gci_percent) :])],
            columns=rr.Scalars.columns(scalars=member.gci_percent),
        )


def _log_limit_markers(stream: Any, group: str, has_gci: bool, layout: ConvergenceLayout) -> None:
    """H = 0, where the differences to the Richardson value and the GCI vanish: a marker at (0, 0) in
    every plot of the group, which also anchors the viewer's axis ticks (at its first time) on round sizes.
    """
    import rerun as rr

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
