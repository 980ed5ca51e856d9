"""The one mesh-convergence driver of the three studies (section, fem3d, bem).

A study (`ConvergencePlan`) names its levels, solves one level into a record, gives each level's
representative size and the series of its quantities; `run_mesh_convergence` solves the levels
(coarsest first), gives every significant quantity its observed order, Richardson extrapolation and
grid convergence index (Roache 1994, Celik et al. 2008; `foiltools.gci`), and writes the record and the
study's figure with one naming rule, ``NAME_convergence.json`` and ``NAME_convergence.png`` (atomic; the
command adds ``NAME_convergence.rrd``). `draw_figure` draws the figure with the application's one figure
helper (`foilfsi.figures`: no pyplot, no display).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from foilfsi.setup import CaseSetup
from foiltools.files import write_json_atomically
from foiltools.gci import grid_convergence

__all__ = [
    "ConvergencePlan",
    "QuantitySeries",
    "convergence_files",
    "draw_figure",
    "grid_studies",
    "run_mesh_convergence",
]


@dataclass(frozen=True)
class QuantitySeries:
    """One quantity over the levels.

    Attributes
    ----------
    values : (n_levels,)
        Coarsest first.
    significant
        False for a symmetry zero (round-off on every level): listed, given no order or GCI.
    """

    values: tuple[float, ...]
    significant: bool = True


class ConvergencePlan(Protocol):
    """What one mesh-convergence study is."""

    @property
    def name(self) -> str:
        """The study's name: ``section``, ``fem3d`` or ``bem`` (its files' stem)."""
        ...

    @property
    def figure_size(self) -> tuple[float, float]:
        """The figure's size, inches."""
        ...

    def levels(self, setup: CaseSetup) -> Sequence[Any]:
        """The levels, coarsest first (at least three)."""
        ...

    def solve(self, setup: CaseSetup, level: Any) -> dict[str, Any]:
        """One level's JSON-ready record."""
        ...

    def size(self, record: Mapping[str, Any]) -> float:
        """A level's representative size (the refinement's h)."""
        ...

    def series(self, setup: CaseSetup, levels: Sequence[Mapping[str, Any]]) -> dict[str, QuantitySeries]:
        """The quantities over the levels."""
        ...

    def record(
        self, setup: CaseSetup, levels: list[dict[str, Any]], quantities: dict[str, dict[str, Any]]
    ) -> dict[str, Any]:
        """The study's JSON record from its levels and quantities (the driver adds ``files`` and ``time_s``)."""
        ...

    def draw(self, figure: Any, record: Mapping[str, Any]) -> None:
        """Draw the study's figure."""
        ...


def grid_studies(sizes: Sequence[float], series: Mapping[str, QuantitySeries]) -> dict[str, dict[str, Any]]:
    """Each quantity's values and, when significant over three levels or more, its observed order,
    extrapolation and GCI (`foiltools.gci.ConvergenceStudy.as_dict`).
    """
    studies: dict[str, dict[str, Any]] = {}
    for name, quantity in series.items():
        values = np.asarray(quantity.values, dtype=float)
        entry: dict[str, Any] = {"values": values.tolist(), "significant": quantity.significant}
        if quantity.significant and len(values) >= 3:
            entry = grid_convergence(sizes, values).as_dict() | entry
        studies[name] = entry
    return studies


def convergence_files(name: str, out: Path) -> dict[str, str]:
    """The files of a study: ``NAME_convergence.json`` and ``.png`` in ``out``."""
    return {"json": str(out / f"{name}_convergence.json"), "png": str(out / f"{name}_convergence.png")}


def draw_figure(draw: Callable[[Any], None], path: Path, size: tuple[float, float], dpi: int = 120) -> Path:
    """Draw into a new figure (`foilfsi.figures.new_figure`) and save it as a PNG, atomically."""
    from foilfsi.figures import new_figure, save_png

    figure = new_figure(size)
    draw(figure)
    figure.tight_layout()
    return save_png(figure, path, dpi=dpi)


def run_mesh_convergence(plan: ConvergencePlan, setup: CaseSetup, out_dir: str | Path) -> dict[str, Any]:
    """Solve the plan's levels, compute every quantity's convergence, write the JSON and the figure.

    Returns
    -------
    dict
        The study's record (`ConvergencePlan.record`) with ``files`` and ``time_s``.
    """
    out = Path(out_dir)
    start = time.perf_counter()
    levels = [plan.solve(setup, level) for level in plan.levels(setup)]
    if len(levels) < 3:
        raise ValueError(f"{plan.name}: a convergence study needs at least three levels, got {len(levels)}")
    quantities = grid_studies([plan.size(level) for level in levels], plan.series(setup, levels))
    record = plan.record(setup, levels, quantities)
    files = convergence_files(plan.name, out)
    record["files"] = files
    record["time_s"] = time.perf_counter() - start
    draw_figure(lambda figure: plan.draw(figure, record), Path(files["png"]), plan.figure_size)
    write_json_atomically(files["json"], record)
    return record
