"""Mesh convergence of the panel method: CL on refined foil and free-surface meshes, observed order, GCI.

The levels scale every panel count of the case's ``[mesh.bem]`` and ``[mesh.free_surface]`` settings
by the factors in ``DEFAULT_FACTORS`` (refinement ratio sqrt(2) per direction, the finest level being
the case's own mesh: the seed paper's 100 x 24 foil and 140 x 28 free surface, for which the paper
reports a GCI of 3.5 % on CL). The flow is the case's validation condition at alpha = 4 deg with the
case's free-surface model. The representative size is h = 1 / sqrt(foil side panels); CL (pressure)
and CL (wake circulation) get the observed order, Richardson extrapolation and GCI of Roache (1994)
(`foiltools.gci`).

The driver (`foilfsi.studies.mesh_convergence`) writes ``bem_convergence.json`` and ``bem_convergence.png``.
"""

from __future__ import annotations

import dataclasses
import math
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from foilfsi.recording import ConvergenceLayout, QuantityGroup
from foilfsi.setup import CaseSetup
from foilfsi.studies.mesh_convergence import QuantitySeries, run_mesh_convergence

__all__ = [
    "DEFAULT_FACTORS",
    "PAPER_GCI",
    "BemConvergence",
    "format_convergence",
    "levels_of",
    "recording_layout",
    "run_convergence",
]

DEFAULT_FACTORS = (0.5, math.sqrt(0.5), 1.0)
PAPER_GCI = 0.035


def _even(value: float) -> int:
    return max(8, 2 * round(value / 2))


def levels_of(setup: CaseSetup, factors: tuple[float, ...] = DEFAULT_FACTORS) -> list[CaseSetup]:
    """The case with every panel count scaled by each factor (coarsest first)."""
    cases = []
    for factor in factors:
        bem = dataclasses.replace(
            setup.bem,
            chordwise_panels=_even(factor * setup.bem.chordwise_panels),
            spanwise_panels=max(2, round(factor * setup.bem.spanwise_panels)),
        )
        surface = dataclasses.replace(
            setup.free_surface,
            streamwise_panels=max(4, round(factor * setup.free_surface.streamwise_panels)),
            spanwise_panels=max(2, round(factor * setup.free_surface.spanwise_panels)),
        )
        cases.append(setup.replaced(bem=bem, free_surface=surface))
    return cases


@dataclass(frozen=True)
class BemConvergence:
    """The plan of the study (`foilfsi.studies.mesh_convergence.ConvergencePlan`): every panel count of
    the case scaled by each factor, C_L at the validation condition.
    """

    factors: tuple[float, ...] = DEFAULT_FACTORS
    name: str = "bem"
    figure_size: tuple[float, float] = (6.5, 4.5)

    def levels(self, setup: CaseSetup) -> list[CaseSetup]:
        """The scaled setups, coarsest first."""
        return levels_of(setup, self.factors)

    def solve(self, setup: CaseSetup, level: CaseSetup) -> dict[str, Any]:
        """One level's panel counts, C_L (pressure and wake), induced drag, time and mesh warnings."""
        from bem import FlowSolver, default_condition
        from foilfsi.runs import flow_problem

        start = time.perf_counter()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            problem = flow_problem(level, default_condition(setup.case))
        result = FlowSolver(problem).solve()
        return {
            "chordwise_panels": level.bem.chordwise_panels,
            "spanwise_panels": level.bem.spanwise_panels,
            "free_surface_panels": [level.free_surface.streamwise_panels, level.free_surface.spanwise_panels],
            "n_panels": result.as_dict()["n_panels"],
            "size": 1.0 / math.sqrt(level.bem.chordwise_panels * level.bem.spanwise_panels),
            "cl": result.cl,
            "cl_wake": result.cl_wake,
            "cd_induced": result.cd_induced,
            "time_s": time.perf_counter() - start,
            "warnings": [str(w.message) for w in caught],
        }

    def size(self, record: Mapping[str, Any]) -> float:
        """H = 1 / sqrt(foil side panels)."""
        return float(record["size"])

    def series(self, setup: CaseSetup, levels: Sequence[Mapping[str, Any]]) -> dict[str, QuantitySeries]:
        """C_L from the pressure and from the wake circulation."""
        return {name: QuantitySeries(tuple(level[name] for level in levels)) for name in ("cl", "cl_wake")}

    def record(
        self, setup: CaseSetup, levels: list[dict[str, Any]], quantities: dict[str, dict[str, Any]]
    ) -> dict[str, Any]:
        """The study's record (its quantities under ``convergence``)."""
        from bem import default_condition

        condition = default_condition(setup.case)
        return {
            "study": self.name,
            "case": setup.name,
            "condition": {
                "speed_m_s": condition.speed,
                "alpha_deg": condition.alpha_deg,
                "depth_ratio": condition.depth / setup.case.foil.chord,
                "free_surface": setup.bem.free_surface.value,
            },
            "factors": list(self.factors),
            "levels": levels,
            "convergence": quantities,
            "paper_gci_cl": PAPER_GCI,
        }

    def draw(self, figure: Any, record: Mapping[str, Any]) -> None:
        """C_L against the representative size, with the Richardson extrapolation."""
        sizes = np.array([level["size"] for level in record["levels"]])
        axes = figure.subplots()
        for name, label in (("cl", "CL (pressure)"), ("cl_wake", "CL (wake circulation)")):
            values = [level[name] for level in record["levels"]]
            (line,) = axes.plot(sizes, values, "o-", label=label)
            study = record["convergence"][name]
            axes.plot([0.0], [study["extrapolated"]], "*", color=line.get_color(), markersize=10)
            axes.plot([0.0, sizes[-1]], [study["extrapolated"], values[-1]], ":", color=line.get_color())
        axes.set_xlabel("h = 1 / sqrt(foil side panels)")
        axes.set_ylabel("CL")
        study = record["convergence"]["cl"]
        condition = record["condition"]
        axes.set_title(
            f"{record['case']}: U = {condition['speed_m_s']:g} m/s, h/c = {condition['depth_ratio']:.3g}, "
            f"alpha = {condition['alpha_deg']:g} deg\nGCI(CL) = {100 * study['gci_fine']:.2g} % "
            f"(paper: {100 * record['paper_gci_cl']:.3g} %), observed order {study['observed_order']:.2f}",
            fontsize=9,
        )
        axes.set_xlim(left=-0.002)
        axes.legend(fontsize=8)


def run_convergence(
    setup: CaseSetup, out_dir: str | Path, factors: tuple[float, ...] = DEFAULT_FACTORS
) -> dict[str, Any]:
    """Solve each level, write the JSON record and the PNG plot into ``out_dir``, return the record."""
    return run_mesh_convergence(BemConvergence(tuple(factors)), setup, out_dir)


def format_convergence(record: dict[str, Any]) -> str:
    """Human-readable summary of a study record."""
    lines = [f"BEM mesh convergence, case {record['case']} ({record['condition']['free_surface']}):"]
    lines.append("  foil panels   free surface   CL (pressure)   CL (wake)   time")
    for level in record["levels"]:
        fs = level["free_surface_panels"]
        lines.append(
            f"  {level['chordwise_panels']:4d} x {level['spanwise_panels']:3d}   {fs[0]:4d} x {fs[1]:3d}"
            f"     {level['cl']:.5f}         {level['cl_wake']:.5f}     {level['time_s']:.1f} s"
        )
    for name, label in (("cl", "CL (pressure)"), ("cl_wake", "CL (wake)")):
        study = record["convergence"][name]
        lines.append(
            f"  {label}: observed order {study['observed_order']:.3g}, extrapolated {study['extrapolated']:.5f}, "
            f"GCI {100 * study['gci_fine']:.3g} % (paper: {100 * record['paper_gci_cl']:.3g} %)"
        )
    lines.append(f"  wrote {record['files']['json']} and {record['files']['png']}")
    return "\n".join(lines)


def recording_layout(record: dict[str, Any]) -> ConvergenceLayout:
    """How `foilfsi.recording.record_convergence` shows the study: CL (pressure and wake) against
    h = 1 / sqrt(foil side panels), the levels table, the flow condition and the mesh warnings.
    """
    levels = record["levels"]
    condition = record["condition"]
    warned: dict[str, list[int]] = {}
    for index, level in enumerate(levels):
        for message in level["warnings"]:
            warned.setdefault(message, []).append(index)
    return ConvergenceLayout(
        title=f"BEM mesh convergence, case {record['case']}",
        sizes=tuple(level["size"] for level in levels),
        size_timeline="h = 1/sqrt(foil side panels) (x 1e-5)",
        size_scale=1e5,
        groups=(
            QuantityGroup(
                "lift coefficient", {"convergence.cl": "CL (pressure)", "convergence.cl_wake": "CL (wake circulation)"}
            ),
        ),
        level_rows=tuple(
            {
                "level": index,
                "h": level["size"],
                "foil panels": f"{level['chordwise_panels']} x {level['spanwise_panels']}",
                "free-surface panels": " x ".join(str(n) for n in level["free_surface_panels"]),
                "panels": sum(level["n_panels"].values()),
                "time (s)": level["time_s"],
            }
            for index, level in enumerate(levels)
        ),
        notes=(
            f"Flow: U = {condition['speed_m_s']:g} m/s, alpha = {condition['alpha_deg']:g} deg, "
            f"h/c = {condition['depth_ratio']:.3g}, free surface {condition['free_surface']}. The seed paper "
            f"reports GCI(CL) = {100 * record['paper_gci_cl']:.3g} % for its 100 x 24 foil mesh.",
            *(
                f"Warning on level{'s' if len(indices) > 1 else ''} {', '.join(map(str, indices))}: {message}"
                for message, indices in warned.items()
            ),
        ),
    )
