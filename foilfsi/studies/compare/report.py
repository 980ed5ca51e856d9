"""``report.md`` and the terminal summary of a comparison, each a function of the `Comparison`."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from foilfsi.studies.compare.analysis import Comparison, FsiRow, StructureComparison
from foilfsi.studies.compare.outcomes import SectionOutcome

__all__ = ["format_compare", "report_markdown"]

# the figures embedded at the end of the report, in this order
_FIGURES = ("figure15", "figure16", "figure18", "structure")


def _percent(value: float) -> str:
    return f"{100.0 * value:+.1f} %" if math.isfinite(value) else "-"


def _number(value: float, scale: float = 1.0, digits: int = 4) -> str:
    return f"{float(value) * scale:.{digits}g}" if math.isfinite(float(value)) else "-"


def _section_lines(section: SectionOutcome) -> list[str]:
    properties = section.stations[0].properties
    lines = [
        f"- {name}: ({', '.join(_number(v, 1e3) for v in point)}) mm"
        for name, point in (
            ("shear center", properties.shear_center),
            ("tension center", properties.tension_center),
            ("mass center", properties.mass_center),
        )
    ]
    lines.append(f"- mass per length: {_number(properties.mass_per_length)} kg/m")
    held = section.clamp.value != "free-warping"
    compliance = f" (end compliance of the root section, {_number(section.clamp_time_s, digits=2)} s)" if held else ""
    lines.append(f"- beam clamp: {section.clamp.value}{compliance}")
    lines.append(f"- time: {_number(section.time_s, digits=3)} s")
    return lines


def _structure_table(entry: StructureComparison) -> list[str]:
    differences = entry.relative_differences

    def row(label: str, pair: Any, difference: str, scale: float = 1.0) -> str:
        return f"| {label} | {_number(pair.beam, scale)} | {_number(pair.foil, scale)} | {_percent(differences[difference])} |"

    return [
        f"### {entry.load}",
        "",
        "| quantity | 1D | 3D | 1D vs 3D |",
        "|---|---:|---:|---:|",
        row(
            "station vertical displacement (mm)",
            entry.station_vertical_displacement,
            "station_vertical_displacement",
            1e3,
        ),
        row("station twist (deg)", entry.station_twist_deg, "station_twist"),
        row("tip vertical displacement (mm)", entry.tip_vertical_displacement, "tip_vertical_displacement", 1e3),
        row("tip twist (deg)", entry.tip_twist_deg, "tip_twist"),
        row("twist / displacement at the station (deg/m)", entry.twist_over_displacement, "twist_over_displacement"),
        f"| DOFs | {entry.n_dofs.beam} | {entry.n_dofs.foil} | |",
        f"| time (s) | {_number(entry.time_s.beam, digits=3)} | {_number(entry.time_s.foil, digits=3)} | "
        f"speed-up x{_number(entry.speedup, digits=3)} |",
        "",
    ]


def _fsi_row(row: FsiRow) -> str:
    d = row.relative_differences
    return (
        f"| {row.alpha_deg:+.1f} | {_number(row.vertical_displacement.beam, 1e3)} | "
        f"{_number(row.vertical_displacement.foil, 1e3)} | {_percent(d['vertical_displacement'])} | "
        f"{_number(row.twist_deg.beam)} | {_number(row.twist_deg.foil)} | {_percent(d['twist'])} | "
        f"{_number(row.cl.beam)} | {_number(row.cl.foil)} | {_percent(d['cl'])} | "
        f"{row.iterations.beam}/{row.iterations.foil} | {_number(row.time_s.beam, digits=3)} | "
        f"{_number(row.time_s.foil, digits=3)} | x{_number(row.speedup, digits=3)} |"
    )


def _fsi_lines(comparison: Comparison) -> list[str]:
    fsi = comparison.fsi
    lines = [
        "## FSI at the validation condition (relative to the no-flow reference state)",
        "",
        "| alpha (deg) | w 1D (mm) | w 3D (mm) | diff | twist 1D (deg) | twist 3D (deg) | diff | C_L 1D | C_L 3D | diff "
        "| iterations 1D/3D | time 1D (s) | time 3D (s) | speed-up |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        *(_fsi_row(row) for row in fsi.rows),
        "",
        "Times are the coupled loop and the reference state of each run (the panel method, the same for both "
        "models, is factorized once per angle and shared; it dominates these times).",
    ]
    only_beam = sorted(set(fsi.series.beam.alpha_deg) - {row.alpha_deg for row in fsi.rows})
    if only_beam:
        lines += ["", f"The beam also ran at alpha = {', '.join(f'{a:+.1f}' for a in only_beam)} deg (figures)."]
    record = fsi.bend_twist_record()
    paper = record["paper_deg_per_m"]
    betas = fsi.bend_twist_ratios
    lines += [
        "",
        "## Bend-twist ratio (slope of the station twist against its vertical displacement over the sweep)",
        "",
        "| | this run, 1D | this run, 3D | 1D vs 3D | paper, Abaqus 1D | paper, Abaqus 3D | paper, experiment |",
        "|---|---:|---:|---:|---:|---:|---:|",
        f"| beta (deg/m) | {_number(betas.beam)} | {_number(betas.foil)} | {_percent(record['relative_difference'])} | "
        f"{paper['abaqus_1d']} | {paper['abaqus_3d']} | {paper['experiment']} |",
        "",
        f"The paper's 1D model is {100 * (record['paper_ratio_1d_over_3d'] - 1):+.1f} % above its 3D model (Table 4).",
    ]
    return lines


def _summary_lines(comparison: Comparison) -> list[str]:
    summary = comparison.summary()
    structure, fsi = summary["structure_worst_relative_difference"], summary["fsi_worst_relative_difference"]
    over_largest = summary["fsi_worst_difference_over_largest_response"]
    speedups = summary["speedup"]
    return [
        "## Summary",
        "",
        "- structure, worst |difference| over the loads: station displacement "
        f"{_percent(structure['station_vertical_displacement'])}, station twist {_percent(structure['station_twist'])}",
        f"- FSI, worst |difference| over the angles: displacement {_percent(fsi['vertical_displacement'])}, twist "
        f"{_percent(fsi['twist'])}, C_L {_percent(fsi['cl'])}; relative to the largest 3D response of the sweep: "
        f"displacement {_percent(over_largest['vertical_displacement'])}, twist {_percent(over_largest['twist'])}",
        "- speed-up (3D time / 1D time): "
        + ", ".join(f"{name} x{_number(v, digits=3)}" for name, v in speedups["structure"].items())
        + f"; FSI x{_number(speedups['fsi_total_common_angles'], digits=3)} in the coupled loops' wall time, "
        f"x{_number(speedups['fsi_structure_solves'], digits=3)} in the structural solves, "
        f"x{_number(speedups['fsi_structure_from_scratch'], digits=3)} with each model built once "
        "(the panel method, the same for both and shared at each angle, dominates an FSI run)",
    ]


def _file_lines(files: Mapping[str, str | Sequence[str]]) -> list[str]:
    lines = ["## Files", ""]
    for kind, name in files.items():
        lines.append(f"- {kind}: {', '.join(name)}" if isinstance(name, list) else f"- {kind}: `{name}`")
    lines.append("")
    lines.extend(f"![{kind}]({files[kind]})" for kind in _FIGURES if kind in files)
    return lines


def report_markdown(comparison: Comparison, files: Mapping[str, str | Sequence[str]], wall_time_s: float) -> str:
    """The ``report.md`` text: tables of 1D vs 3D with relative differences, times and speed-ups.

    Parameters
    ----------
    comparison
        The case's comparison.
    files
        What the run wrote (kind -> file name, or a list of names), listed at the end.
    wall_time_s
        The run's wall time, s.
    """
    settings, case = comparison.settings, comparison.setup.case
    lines = [
        f"# 1D equivalent beam vs 3D model: {case.name}",
        "",
        case.description,
        "",
        f"- FSI condition: U = {settings.speed} m/s, h/c = {settings.depth_ratio}, "
        f"measurement station y = {case.station_y} m (seed paper §4.3)",
        f"- budget: {settings.budget}",
        f"- wall time of this run: {wall_time_s:.0f} s "
        "(on a shared machine: times are indicative, ratios measured in one run)",
        "- relative differences are (1D - 3D) / |3D|; displacements positive up, twist positive nose-up",
        "",
        "## Section analysis",
        "",
        *_section_lines(comparison.section),
        "",
        "## Structure under the named load cases",
        "",
    ]
    for entry in comparison.structure:
        lines += _structure_table(entry)
    lines += [*_fsi_lines(comparison), "", *_summary_lines(comparison), "", *_file_lines(files)]
    return "\n".join(lines) + "\n"


def format_compare(comparison: Comparison, files: Mapping[str, str | Sequence[str]], wall_time_s: float) -> str:
    """A few lines for the terminal."""
    summary = comparison.summary()
    structure, fsi = summary["structure_worst_relative_difference"], summary["fsi_worst_relative_difference"]
    over_largest = summary["fsi_worst_difference_over_largest_response"]
    beta = summary["bend_twist_ratio_deg_per_m"]
    speedups = summary["speedup"]
    written = ", ".join(str(name) for name in files.values() if not isinstance(name, list))
    return "\n".join(
        [
            f"compare {comparison.setup.case.name}: wrote {written}",
            f"  structure, worst |1D - 3D|: station displacement {_percent(structure['station_vertical_displacement'])}, "
            f"twist {_percent(structure['station_twist'])}",
            "  FSI, worst |1D - 3D| over the largest 3D response: displacement "
            f"{_percent(over_largest['vertical_displacement'])}, twist {_percent(over_largest['twist'])}; plain "
            f"relative: displacement {_percent(fsi['vertical_displacement'])}, twist {_percent(fsi['twist'])}, "
            f"C_L {_percent(fsi['cl'])}",
            f"  bend-twist ratio: 1D {_number(beta['1d'])}, 3D {_number(beta['3d'])} deg/m "
            f"(paper: {beta['paper']['abaqus_1d']}, {beta['paper']['abaqus_3d']}, experiment {beta['paper']['experiment']})",
            "  speed-up: "
            + ", ".join(f"{k} x{_number(v, digits=3)}" for k, v in speedups["structure"].items())
            + f", FSI x{_number(speedups['fsi_total_common_angles'], digits=3)} "
            f"(structural solves x{_number(speedups['fsi_structure_solves'], digits=3)})",
            f"  wall time {wall_time_s:.0f} s",
        ]
    )
