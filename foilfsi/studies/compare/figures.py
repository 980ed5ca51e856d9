"""PNG figures of the 1D-vs-3D comparison, drawn from the figure records stored in ``compare.json``.

`write_figures` draws every figure of a `Comparison` (`Comparison.figure_records`). Each plotting
function takes its JSON-ready record, so a figure can be redrawn from a finished ``compare.json``, and
writes one PNG atomically (`foilfsi.figures`: no pyplot, no display).

- `plot_station_response` is the seed paper's Figure 15: twist and vertical displacement at the
  measurement station against alpha, relative to the no-flow reference state;
- `plot_bend_twist` is Figure 16: twist against vertical displacement with the fitted bend-twist
  ratio beta of each model, beside the slopes of the paper's Table 4;
- `plot_lift` is Figure 18: C_L against alpha;
- `plot_structure` compares both models under the named structural load cases.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from foilfsi.figures import new_figure, save_png

if TYPE_CHECKING:
    from foilfsi.studies.compare.analysis import Comparison

__all__ = [
    "FIGURE_FILES",
    "MODEL_LABELS",
    "plot_bend_twist",
    "plot_lift",
    "plot_station_response",
    "plot_structure",
    "write_figures",
]

MODEL_LABELS = {
    "1d": "1D equivalent beam",
    "3d": "3D shell + solid FE",
    "rigid": "rigid foil on the beam's buoyancy-deformed shape ('Archimede shaped')",
}
_COLORS = {"1d": "#e67814", "3d": "#1f77b4", "rigid": "#787878"}
_MARKERS = {"1d": "s", "3d": "o", "rigid": "^"}
_PAPER_STYLES = {"experiment": ("k", ":"), "abaqus_3d": ("#1f77b4", "--"), "abaqus_1d": ("#e67814", "--")}
_PAPER_LABELS = {"experiment": "experiment", "abaqus_3d": "Abaqus 3D", "abaqus_1d": "Abaqus 1D"}


def _save(figure: Any, path: str | Path) -> Path:
    return save_png(figure, path, dpi=110, tight=True)


def _models(record: Mapping[str, Any]) -> list[tuple[str, Mapping[str, Any]]]:
    models = record["models"]
    return [(name, models[name]) for name in ("3d", "1d", "rigid") if name in models]


def plot_station_response(record: Mapping[str, Any], path: str | Path) -> Path:
    """Figure 15: twist (left) and vertical displacement (right) at the station against alpha.

    Parameters
    ----------
    record
        ``{"station_y_m", "speed_m_s", "depth_ratio", "models": {MODEL: {"alpha_deg": [...],
        "twist_deg": [...], "vertical_displacement_m": [...]}}}``.
    """
    figure = new_figure((10, 4))
    left, right = figure.subplots(1, 2)
    for name, data in _models(record):
        alpha = np.asarray(data["alpha_deg"], dtype=float)
        style = {"color": _COLORS[name], "marker": _MARKERS[name], "label": MODEL_LABELS[name]}
        left.plot(alpha, np.asarray(data["twist_deg"], dtype=float), **style)
        right.plot(alpha, 1e3 * np.asarray(data["vertical_displacement_m"], dtype=float), **style)
    station = float(record["station_y_m"])
    left.set(xlabel="alpha (deg)", ylabel=f"twist at y = {station:.2f} m (deg, nose-up +)", title="Torsion")
    right.set(xlabel="alpha (deg)", ylabel=f"vertical displacement at y = {station:.2f} m (mm)", title="Bending")
    for axes in (left, right):
        axes.grid(True, alpha=0.3)
        axes.axhline(0.0, color="0.6", lw=0.8)
        axes.legend(fontsize=8)
    figure.suptitle(
        f"Station response relative to the no-flow state, U = {record['speed_m_s']} m/s, "
        f"h/c = {record['depth_ratio']} (cf. Faye et al. 2024, Fig. 15)",
        fontsize=10,
    )
    return _save(figure, path)


def plot_bend_twist(record: Mapping[str, Any], path: str | Path) -> Path:
    """Figure 16: twist against vertical displacement and the bend-twist ratios.

    Parameters
    ----------
    record
        ``{"models": {MODEL: {"vertical_displacement_m": [...], "twist_deg": [...], "beta_deg_per_m",
        "intercept_deg"}}, "paper": {"experiment": 24.7, "abaqus_3d": 31.6, "abaqus_1d": 35.2}}``.
        The paper's slopes are drawn through the centroid of all model points, to compare slopes only.
    """
    figure = new_figure((6.5, 4.5))
    axes = figure.subplots()
    all_w, all_t = [], []
    for name, data in _models(record):
        w = np.asarray(data["vertical_displacement_m"], dtype=float)
        t = np.asarray(data["twist_deg"], dtype=float)
        all_w.append(w)
        all_t.append(t)
        beta = float(data["beta_deg_per_m"])
        axes.plot(1e3 * w, t, _MARKERS[name], color=_COLORS[name], label=f"{MODEL_LABELS[name]}")
        if np.isfinite(beta) and len(w) > 1:
            grid = np.linspace(w.min(), w.max(), 2)
            axes.plot(
                1e3 * grid,
                beta * grid + float(data["intercept_deg"]),
                "-",
                color=_COLORS[name],
                lw=1.2,
                label=f"  fit: beta = {beta:.1f} deg/m",
            )
    w = np.concatenate(all_w) if all_w else np.zeros(0)
    t = np.concatenate(all_t) if all_t else np.zeros(0)
    keep = np.isfinite(w) & np.isfinite(t)
    w, t = w[keep], t[keep]
    if w.size:
        center_w, center_t = float(w.mean()), float(t.mean())
        grid = np.linspace(w.min(), w.max(), 2)
        for key, slope in record["paper"].items():
            color, line = _PAPER_STYLES[key]
            axes.plot(
                1e3 * grid,
                center_t + float(slope) * (grid - center_w),
                line,
                color=color,
                lw=1.0,
                alpha=0.8,
                label=f"paper, {_PAPER_LABELS[key]}: {float(slope):.1f} deg/m (slope only)",
            )
    axes.set(
        xlabel="vertical displacement at the station (mm)",
        ylabel="twist at the station (deg)",
        title="Bend-twist coupling (cf. Faye et al. 2024, Fig. 16, Table 4)",
    )
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=7)
    return _save(figure, path)


def plot_lift(record: Mapping[str, Any], path: str | Path) -> Path:
    """Figure 18: lift coefficient against alpha.

    Parameters
    ----------
    record
        ``{"speed_m_s", "depth_ratio", "models": {MODEL: {"alpha_deg": [...], "cl": [...]}}}``;
        an optional ``"rigid"`` model is the rigid foil on its buoyancy-deformed shape.
    """
    figure = new_figure((6.5, 4.5))
    axes = figure.subplots()
    for name, data in _models(record):
        axes.plot(
            np.asarray(data["alpha_deg"], dtype=float),
            np.asarray(data["cl"], dtype=float),
            marker=_MARKERS[name],
            color=_COLORS[name],
            label=MODEL_LABELS[name],
        )
    axes.axhline(0.0, color="0.6", lw=0.8)
    axes.axvline(0.0, color="0.6", lw=0.8)
    axes.set(
        xlabel="alpha (deg)",
        ylabel="C_L",
        title=f"Lift, U = {record['speed_m_s']} m/s, h/c = {record['depth_ratio']} (cf. Faye et al. 2024, Fig. 18)",
    )
    axes.title.set_fontsize(9)
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize=8)
    return _save(figure, path)


def plot_structure(record: Mapping[str, Any], path: str | Path) -> Path:
    """Both models under the named structural loads: station displacement and twist, side by side.

    Parameters
    ----------
    record
        ``{"loads": [NAME, ...], "models": {MODEL: {"vertical_displacement_m": [...], "twist_deg": [...]}}}``
        (one value per load).
    """
    loads = list(record["loads"])
    figure = new_figure((10, 3.8))
    left, right = figure.subplots(1, 2)
    x = np.arange(len(loads))
    models = _models(record)
    width = 0.8 / max(len(models), 1)
    for k, (name, data) in enumerate(models):
        offset = (k - (len(models) - 1) / 2) * width
        left.bar(
            x + offset,
            1e3 * np.asarray(data["vertical_displacement_m"], dtype=float),
            width,
            color=_COLORS[name],
            label=MODEL_LABELS[name],
        )
        right.bar(
            x + offset,
            np.asarray(data["twist_deg"], dtype=float),
            width,
            color=_COLORS[name],
            label=MODEL_LABELS[name],
        )
    for axes, label in ((left, "vertical displacement (mm)"), (right, "twist (deg)")):
        axes.set_xticks(x, loads, fontsize=8)
        axes.set_ylabel(f"station {label}")
        axes.grid(True, axis="y", alpha=0.3)
        axes.axhline(0.0, color="0.4", lw=0.8)
        axes.legend(fontsize=8)
    figure.suptitle("Structural response under the named load cases", fontsize=10)
    return _save(figure, path)


#: The figures of a comparison: the report's name, the figure record's key and the PNG file.
FIGURE_FILES = (
    ("figure15", "figure15_station_response", "figure15_station_response.png"),
    ("figure16", "figure16_bend_twist", "figure16_bend_twist.png"),
    ("figure18", "figure18_lift", "figure18_lift.png"),
    ("structure", "structure_loads", "structure_loads.png"),
)
_PLOTTERS = {
    "figure15_station_response": plot_station_response,
    "figure16_bend_twist": plot_bend_twist,
    "figure18_lift": plot_lift,
    "structure_loads": plot_structure,
}


def write_figures(comparison: Comparison, out: Path) -> dict[str, str]:
    """Draw every figure of a comparison into ``out``; returns {name: file name}."""
    records = comparison.figure_records()
    return {name: _PLOTTERS[key](records[key], out / file).name for name, key, file in FIGURE_FILES}
