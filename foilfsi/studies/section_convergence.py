"""Mesh convergence of the cross-section analysis: every K term and the shear center per level, GCI.

The levels refine the case's ``[mesh.section]`` settings by the factors in ``factors`` (element sizes
divided, elements per ply multiplied, `SectionMeshSettings.refined`). Each level records the 6x6
stiffness about its shear center (the uncorrected section: the K45 factor is a model correction, not a
mesh quantity), the shear and tension centers, mass, element count and time. Every quantity gets the
observed order, Richardson extrapolation and grid convergence index of Roache (1994) with the
skin element size as the representative size (`foiltools.gci`). Coupling terms below 1e-6 of
sqrt(K_ii K_jj) and center coordinates below 1e-6 of the chord are symmetry zeros: their values are kept,
their GCI is not computed. The converged level is the coarsest whose significant terms are all within
0.2 % of the finest level.

The driver (`foilfsi.studies.mesh_convergence`) writes ``section_convergence.json`` and
``section_convergence.png``.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from foilfsi.recording import ConvergenceLayout, QuantityGroup
from foilfsi.setup import CaseSetup
from foilfsi.studies.mesh_convergence import QuantitySeries, run_mesh_convergence

__all__ = [
    "CONVERGED_TOLERANCE",
    "DEFAULT_FACTORS",
    "SectionConvergence",
    "format_convergence",
    "recording_layout",
    "run_convergence",
]

DEFAULT_FACTORS = (0.25, 0.5, 1.0, 2.0)
CONVERGED_TOLERANCE = 2e-3
NEGLIGIBLE_COUPLING = 1e-6
ORDER_NAMES = ("F1", "F2", "F3", "M1", "M2", "M3")
#: the quantities plotted: name -> (short label, legend label)
MAIN_TERMS = {
    "K11": ("EA", "EA"),
    "K22": ("GA2", "GA2 (chordwise shear)"),
    "K33": ("GA3", "GA3 (vertical shear)"),
    "K44": ("GJ", "GJ"),
    "K55": ("EI2", "EI2 (vertical bending)"),
    "K66": ("EI3", "EI3 (chordwise bending)"),
    "K45": ("BTC", "bend-twist K45"),
    "shear_center_x_m": ("x_sc", "shear center x"),
}


def _term_names() -> list[tuple[str, int, int]]:
    return [(f"K{i + 1}{j + 1}", i, j) for i in range(6) for j in range(i, 6)]


def _converged_level(quantities: dict[str, dict[str, Any]], n_levels: int) -> int | None:
    significant = [q for q in quantities.values() if q["significant"]]
    for level in range(n_levels):
        if all(q["relative_change_to_finest"][level] < CONVERGED_TOLERANCE for q in significant):
            return level
    return None


@dataclass(frozen=True)
class SectionConvergence:
    """The plan of the study (`foilfsi.studies.mesh_convergence.ConvergencePlan`): the case's root section
    analysed with its ``[mesh.section]`` sizes scaled by each factor.
    """

    factors: tuple[float, ...] = DEFAULT_FACTORS
    name: str = "section"
    figure_size: tuple[float, float] = (11.0, 4.5)

    def levels(self, setup: CaseSetup) -> list[tuple[float, Any]]:
        """Each factor and its refined section-mesh settings, coarsest first."""
        return [(factor, setup.section_mesh.refined(factor)) for factor in self.factors]

    def solve(self, setup: CaseSetup, level: tuple[float, Any]) -> dict[str, Any]:
        """Analyse the root section with these mesh settings: sizes, stiffness about the shear center, centers."""
        from beam1d.section import analyze, section_from_case

        factor, settings = level
        start = time.perf_counter()
        properties = analyze(section_from_case(setup.case), settings)
        elapsed = time.perf_counter() - start
        return {
            "factor": factor,
            "skin_element_size_m": settings.skin_element_size,
            "elements_per_ply": settings.elements_per_ply,
            "core_element_size_m": settings.core_element_size,
            "max_turning_angle_deg": settings.max_turning_angle_deg,
            "n_elements": properties.n_elements,
            "n_nodes": properties.info["n_nodes"],
            "time_s": elapsed,
            "time_breakdown_s": properties.info["time_s"],
            "stiffness": properties.stiffness_about(properties.shear_center),
            "shear_center_m": properties.shear_center,
            "tension_center_m": properties.tension_center,
            "mass_per_length_kg_m": properties.mass_per_length,
        }

    def size(self, record: Mapping[str, Any]) -> float:
        """The skin element size, m."""
        return float(record["skin_element_size_m"])

    def series(self, setup: CaseSetup, levels: Sequence[Mapping[str, Any]]) -> dict[str, QuantitySeries]:
        """Every stiffness term (the couplings significant above `NEGLIGIBLE_COUPLING` of the diagonal's
        geometric mean) and the shear and tension centers (significant above that fraction of the chord).
        """
        finest = np.asarray(levels[-1]["stiffness"])
        diagonal = np.sqrt(np.abs(np.outer(np.diag(finest), np.diag(finest))))
        series = {}
        for name, i, j in _term_names():
            significant = i == j or abs(finest[i, j]) > NEGLIGIBLE_COUPLING * diagonal[i, j]
            series[name] = QuantitySeries(tuple(float(level["stiffness"][i, j]) for level in levels), bool(significant))
        for key in ("shear_center", "tension_center"):
            for axis, label in enumerate(("x", "z")):
                values = tuple(float(level[f"{key}_m"][axis]) for level in levels)
                significant = abs(values[-1]) > NEGLIGIBLE_COUPLING * setup.case.foil.chord
                series[f"{key}_{label}_m"] = QuantitySeries(values, bool(significant))
        return series

    def record(
        self, setup: CaseSetup, levels: list[dict[str, Any]], quantities: dict[str, dict[str, Any]]
    ) -> dict[str, Any]:
        """The study's record: each quantity also with its relative change to the finest level, and the
        coarsest level whose significant quantities are all within `CONVERGED_TOLERANCE` of the finest.
        """
        for quantity in quantities.values():
            values = np.asarray(quantity["values"])
            quantity["relative_change_to_finest"] = (
                np.abs(values - values[-1]) / max(abs(values[-1]), 1e-300)
            ).tolist()
        return {
            "study": self.name,
            "case": setup.name,
            "representative_size": "skin_element_size_m",
            "order": list(ORDER_NAMES),
            "reference_point": "shear center of each level",
            "core_modulus_pa": setup.case.core.e1 if setup.case.core is not None else None,
            "k45_scale": setup.beam.k45_scale,
            "k45_scale_applied": False,  # a mesh study of the section itself; the beam applies the factor
            "levels": levels,
            "quantities": quantities,
            "converged_level": _converged_level(quantities, len(levels)),
            "converged_tolerance": CONVERGED_TOLERANCE,
        }

    def draw(self, figure: Any, record: Mapping[str, Any]) -> None:
        """Relative difference to the finest level of the main terms against the skin element size."""
        sizes = np.array([level["skin_element_size_m"] for level in record["levels"]]) * 1e3
        left, right = figure.subplots(1, 2)
        for name, (_, label) in MAIN_TERMS.items():
            quantity = record["quantities"][name]
            change = np.asarray(quantity["relative_change_to_finest"][:-1])
            left.loglog(sizes[:-1], np.maximum(change, 1e-12), "o-", label=label)
            values = np.asarray(quantity["values"])
            right.semilogx(sizes, values / values[-1], "o-", label=label)
        left.axhline(CONVERGED_TOLERANCE, color="k", linestyle="--", linewidth=0.8, label="0.2 %")
        left.set_xlabel("skin element size (mm)")
        left.set_ylabel("|f - f_finest| / |f_finest|")
        left.set_title("difference to the finest level")
        left.invert_xaxis()
        left.legend(fontsize=7, loc="lower left")
        right.set_xlabel("skin element size (mm)")
        right.set_ylabel("f / f_finest")
        right.set_title(f"{record['case']}: stiffness about the shear center")
        right.invert_xaxis()
        for axes in (left, right):
            axes.set_xticks(sizes, [f"{size:.3g}" for size in sizes])
            axes.minorticks_off()


def run_convergence(
    setup: CaseSetup, out_dir: str | Path, factors: tuple[float, ...] = DEFAULT_FACTORS
) -> dict[str, Any]:
    """Run the study, write ``section_convergence.json`` and ``.png`` into ``out_dir``, return the record.

    Parameters
    ----------
    setup
        The case and its settings; its ``[mesh.section]`` settings are the level of factor 1.
    out_dir
        Existing, writable directory.
    factors
        Refinement factors, coarsest first (at least three; `DEFAULT_FACTORS` has four).
    """
    if len(factors) < 3 or any(b <= a for a, b in itertools.pairwise(factors)):
        raise ValueError("factors must increase and hold at least three levels")
    return run_mesh_convergence(SectionConvergence(tuple(factors)), setup, out_dir)


def format_convergence(record: dict[str, Any]) -> str:
    """A plain-text summary: levels, then each significant quantity with order and GCI."""
    lines = [f"section mesh convergence, case {record['case']} (stiffness about each level's shear center)"]
    lines.append("  level  skin (mm)  per ply  core (mm)  elements   time (s)")
    for index, level in enumerate(record["levels"]):
        lines.append(
            f"  {index:5d}  {level['skin_element_size_m'] * 1e3:9.3g}  {level['elements_per_ply']:7d}  "
            f"{level['core_element_size_m'] * 1e3:9.3g}  {level['n_elements']:8d}  {level['time_s']:9.3g}"
        )
    lines.append("  quantity                 finest value   change to finest per level     order   GCI fine")
    for name, quantity in record["quantities"].items():
        if not quantity["significant"]:
            continue
        changes = " ".join(f"{c:8.1e}" for c in quantity["relative_change_to_finest"][:-1])
        # a significant quantity over three levels or more has its order and GCI (mesh_convergence.grid_studies)
        order, gci = quantity["observed_order"], quantity["gci_fine"]
        label = MAIN_TERMS.get(name, ("", ""))[0]
        lines.append(
            f"  {name:<18s} {label:<5s} {quantity['values'][-1]:13.6g}   {changes:<30s} {order:6.2f}  {gci:9.2e}"
        )
    converged = record["converged_level"]
    lines.append(
        "  converged level (all significant terms within 0.2 % of the finest): "
        + ("none" if converged is None else f"{converged} ({record['levels'][converged]['n_elements']} elements)")
    )
    lines.append(f"  files: {record['files']['json']}, {record['files']['png']}")
    return "\n".join(lines)


def recording_layout(record: dict[str, Any]) -> ConvergenceLayout:
    """How `foilfsi.recording.record_convergence` shows the study: against the skin element size, the
    stiffness diagonal, the coupling terms and the centers in three plots, the levels table.
    """
    names = {f"K{i}{i}": f"K{i}{i} {label}" for i, label in enumerate(("EA", "GA2", "GA3", "GJ", "EI2", "EI3"), 1)}
    coupling_terms = {name: name for name, i, j in _term_names() if i != j}
    coupling_terms["K45"] = "K45 (bend-twist)"
    centers = {
        f"{kind}_center_{axis}_m": f"{kind} center {axis}" for kind in ("shear", "tension") for axis in ("x", "z")
    }
    converged = record["converged_level"]
    verdict = (
        "none" if converged is None else f"level {converged} ({record['levels'][converged]['n_elements']} elements)"
    )
    return ConvergenceLayout(
        title=f"Section mesh convergence, case {record['case']}",
        sizes=tuple(level["skin_element_size_m"] for level in record["levels"]),
        size_timeline="skin element size (µm)",
        size_scale=1e6,
        groups=(
            QuantityGroup("stiffness diagonal", names),
            QuantityGroup("coupling terms", coupling_terms),
            QuantityGroup("centers", centers),
        ),
        level_rows=tuple(
            {
                "level": index,
                "skin element (mm)": 1e3 * level["skin_element_size_m"],
                "elements per ply": level["elements_per_ply"],
                "core element (mm)": 1e3 * level["core_element_size_m"],
                "elements": level["n_elements"],
                "nodes": level["n_nodes"],
                "time (s)": level["time_s"],
            }
            for index, level in enumerate(record["levels"])
        ),
        notes=(
            "Stiffness about each level's shear center, order [F1, F2, F3, M1, M2, M3] (N, N m, N m^2): "
            "GA2 chordwise and GA3 vertical shear, EI2 vertical and EI3 chordwise bending, "
            f"without the beam's bend-twist factor (k45_scale = {record['k45_scale']:g} is applied by the beam); "
            "centers in m.",
            f"Converged level (every significant quantity within {100 * record['converged_tolerance']:g} % of "
            f"the finest): {verdict}.",
        ),
    )
