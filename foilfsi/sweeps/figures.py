"""The seed paper's parametric figures from a sweep's records (matplotlib, imported lazily; rendered with Agg, no display needed).

=======================  =======================================================================
file                     content (Faye et al. 2024)
=======================  =======================================================================
``cl_alpha.png``         C_L against alpha, one line per speed, at the deepest h/c (Fig. 12)
``cl_depth.png``         C_L against h/c at alpha = 4 deg, one line per speed (Fig. 13)
``deformation_depth.png`` twist and vertical displacement at the station against h/c at alpha = 4 deg
                         (Fig. 14)
``layup.png``            C_L, twist and displacement against the UD ply angle at the deepest h/c and
                         alpha = 4 deg (when lay-up angles are swept)
=======================  =======================================================================

When the sweep has no alpha = 4 deg, the angle closest to it is used (and named in the title). A
figure needs at least two values along its axis; failed cases leave gaps. Quantities come from the
result keys of the fsi record (docs/cli.md): ``cl``, ``relative.station.twist_deg`` and
``relative.station.vertical_displacement_m`` (displacements relative to the no-flow state, as the
paper measures them); a quantity no record has is left out.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from foilfsi.sweeps.definition import Sweep, SweepCase

__all__ = ["REFERENCE_ALPHA_DEG", "FigureData", "Quantity", "figure_data", "write_figures"]

REFERENCE_ALPHA_DEG = 4.0  # the paper's §4.2 angle ("to maximise the deformation")


@dataclass(frozen=True)
class Quantity:
    """A plotted result: its dotted key in the case result, axis label and scale to plotted units."""

    key: str
    label: str
    scale: float = 1.0


CL = Quantity("cl", "$C_L$")
TWIST = Quantity("relative.station.twist_deg", "twist at the station (deg, nose-up +)")
DISPLACEMENT = Quantity("relative.station.vertical_displacement_m", "vertical displacement at the station (mm)", 1e3)


@dataclass(frozen=True)
class FigureData:
    """The series of one figure.

    Attributes
    ----------
    file_name
        PNG file name.
    title
        Figure title.
    x_label
        Label of the shared x axis.
    panels
        One entry per panel: (y label, {series label: (x values, y values)}), in plotted units.
    """

    file_name: str
    title: str
    x_label: str
    panels: tuple[tuple[str, dict[str, tuple[tuple[float, ...], tuple[float, ...]]]], ...]


def _value(record: Mapping[str, Any] | None, key: str) -> float | None:
    if record is None or record.get("status") != "done":
        return None
    value: Any = record.get("result") or {}
    for part in key.split("."):
        if not isinstance(value, Mapping) or part not in value:
            return None
        value = value[part]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    return float(value)


def _closest(values: Sequence[float], target: float) -> float:
    return min(values, key=lambda v: (abs(v - target), -v))


def _series(
    cases: Sequence[SweepCase],
    records: Sequence[Mapping[str, Any] | None],
    quantity: Quantity,
    along: str,
    fixed: Mapping[str, float],
    label_of: Any,
) -> dict[str, tuple[tuple[float, ...], tuple[float, ...]]]:
    points: dict[str, list[tuple[float, float]]] = {}
    for case, record in zip(cases, records, strict=True):
        if any(getattr(case, name) != value for name, value in fixed.items()):
            continue
        label = label_of(case)
        points.setdefault(label, [])
        value = _value(record, quantity.key)
        if value is not None:
            points[label].append((float(getattr(case, along)), value * quantity.scale))
    series = {}
    for label, pairs in points.items():
        pairs.sort()
        series[label] = (tuple(p[0] for p in pairs), tuple(p[1] for p in pairs))
    return series


def figure_data(
    sweep: Sweep, cases: Sequence[SweepCase], records: Sequence[Mapping[str, Any] | None]
) -> tuple[FigureData, ...]:
    """The series of every figure the sweep supports (pure: no drawing)."""
    deepest = max(sweep.depth_ratios)
    alpha = _closest(sweep.alphas_deg, REFERENCE_ALPHA_DEG)
    layups = sweep.layup_angles_deg
    several_layups = layups is not None and len(layups) > 1

    def by_speed(case: SweepCase) -> str:
        label = f"U = {case.speed:g} m/s"
        if several_layups:
            label += f", UD {case.layup_angle_deg:+g} deg"
        return label

    def by_speed_only(case: SweepCase) -> str:
        return f"U = {case.speed:g} m/s"

    model = sweep.model.value.upper()
    alpha_text = f"alpha = {alpha:g} deg"
    present = [q for q in (CL, TWIST, DISPLACEMENT) if any(_value(r, q.key) is not None for r in records)]
    figures = []

    def panels(quantities: Sequence[Quantity], along: str, fixed: Mapping[str, float], label_of: Any) -> tuple:
        return tuple((q.label, _series(cases, records, q, along, fixed, label_of)) for q in quantities if q in present)

    if len(sweep.alphas_deg) >= 2 and CL in present:
        figures.append(
            FigureData(
                "cl_alpha.png",
                f"{model} FSI: lift coefficient at h/c = {deepest:g} (cf. Faye et al. 2024, Fig. 12)",
                "angle of attack alpha (deg)",
                panels([CL], "alpha_deg", {"depth_ratio": deepest}, by_speed),
            )
        )
    if len(sweep.depth_ratios) >= 2:
        if CL in present:
            figures.append(
                FigureData(
                    "cl_depth.png",
                    f"{model} FSI: lift coefficient at {alpha_text} (cf. Fig. 13)",
                    "depth ratio h/c",
                    panels([CL], "depth_ratio", {"alpha_deg": alpha}, by_speed),
                )
            )
        if TWIST in present or DISPLACEMENT in present:
            figures.append(
                FigureData(
                    "deformation_depth.png",
                    f"{model} FSI: twist and displacement relative to no flow, {alpha_text} (cf. Fig. 14)",
                    "depth ratio h/c",
                    panels([TWIST, DISPLACEMENT], "depth_ratio", {"alpha_deg": alpha}, by_speed),
                )
            )
    if several_layups and present:
        figures.append(
            FigureData(
                "layup.png",
                f"{model} FSI: effect of the UD ply angle at h/c = {deepest:g}, {alpha_text}",
                "UD ply angle (deg, planform)",
                panels(
                    [CL, TWIST, DISPLACEMENT],
                    "layup_angle_deg",
                    {"depth_ratio": deepest, "alpha_deg": alpha},
                    by_speed_only,
                ),
            )
        )
    return tuple(figures)


def write_figures(
    sweep: Sweep, cases: Sequence[SweepCase], records: Sequence[Mapping[str, Any] | None], out_dir: Path
) -> tuple[Path, ...]:
    """Draw `figure_data` as PNG files in ``out_dir`` (atomically); returns their paths."""
    figures = figure_data(sweep, cases, records)
    if not figures:
        return ()
    from foilfsi.figures import new_figure, save_png

    paths = []
    for data in figures:
        figure = new_figure((5.0 * len(data.panels), 4.0), layout="constrained")
        axes = figure.subplots(1, len(data.panels), squeeze=False)[0]
        for axis, (y_label, series) in zip(axes, data.panels, strict=True):
            for label, (x, y) in series.items():
                axis.plot(x, y, marker="o", label=label)
            axis.set_xlabel(data.x_label)
            axis.set_ylabel(y_label)
            axis.grid(True, alpha=0.3)
            axis.legend(fontsize="small")
        figure.suptitle(data.title, fontsize="medium")
        paths.append(save_png(figure, Path(out_dir) / data.file_name))
    return tuple(paths)
