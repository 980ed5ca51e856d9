"""``suite.md`` and the terminal summary of the benchmark suite, each a function of the `SuiteResult`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from foilfsi.studies.suite.result import CaseResult, SuiteResult
from foilfsi.studies.suite.verdict import GOOD_ENOUGH, MARGINAL

__all__ = ["format_suite", "suite_markdown"]

_INTRODUCTION = (
    "Differences at the measurement station, 1D against 3D. Structure: |q_1D - q_3D| / S_q, worst over the "
    "loads (reference, tip-force:100@0.25, tip-torque:5), with S_q the case's largest |q_3D| over the loads "
    "(a plain relative difference explodes where a response is nearly zero, e.g. the twist of an uncoupled "
    "lay-up under buoyancy). FSI at alpha = 4 deg: |q_1D - q_3D| / |q_3D|, the denominator floored at 10 % of S_q, "
    "0.1 deg of twist and 0.5 mm; C_L: relative (it sees the absolute shape, the buoyancy twist included). "
    "The per-case tables below give the plain relative differences."
)


def _percent(value: float) -> str:
    return f"{100 * value:.1f} %" if math.isfinite(value) else "-"


def _number(value: float, scale: float = 1.0, digits: int = 4) -> str:
    return f"{float(value) * scale:.{digits}g}" if math.isfinite(value) else "-"


def _summary_row(r: Mapping[str, Any]) -> str:
    return (
        f"| {r['case']} | {_percent(r['worst_station_displacement'])} | {_percent(r['worst_station_twist'])} | "
        f"{_percent(r['fsi_displacement'])} | {_percent(r['fsi_twist'])} | {_percent(r['fsi_cl'])} | "
        f"x{_number(r['structure_speedup'], digits=3)} | x{_number(r['fsi_speedup'], digits=3)} | "
        f"{r['verdict']} ({r['worst_at']}) |"
    )


def _case_lines(case: CaseResult) -> list[str]:
    lines = [
        f"## {case.name}",
        "",
        f"{case.setup.case.description} (3D mesh '{case.level.value}', {case.time_s:.0f} s)",
        "",
        "| load | w 1D (mm) | w 3D (mm) | diff | twist 1D (deg) | twist 3D (deg) | diff | time 1D (s) | time 3D (s) | speed-up |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for entry in case.structure:
        w, twist, d = entry.station_vertical_displacement, entry.station_twist_deg, entry.relative_differences
        lines.append(
            f"| {entry.load} | {_number(w.beam, 1e3)} | {_number(w.foil, 1e3)} | {_percent(d['station_vertical_displacement'])} | "
            f"{_number(twist.beam)} | {_number(twist.foil)} | {_percent(d['station_twist'])} | "
            f"{_number(entry.time_s.beam, digits=3)} | {_number(entry.time_s.foil, digits=3)} | x{_number(entry.speedup, digits=3)} |"
        )
    for row in case.fsi.rows:
        d = row.relative_differences
        lines.append(
            f"| FSI alpha {row.alpha_deg:+.1f} | {_number(row.vertical_displacement.beam, 1e3)} | "
            f"{_number(row.vertical_displacement.foil, 1e3)} | {_percent(d['vertical_displacement'])} | "
            f"{_number(row.twist_deg.beam)} | {_number(row.twist_deg.foil)} | {_percent(d['twist'])} | "
            f"{_number(row.time_s.beam, digits=3)} | {_number(row.time_s.foil, digits=3)} | x{_number(row.speedup, digits=3)} |"
        )
    lines += ["", f"Verdict: **{case.verdict.label}** (worst: {case.verdict.worst_at})", ""]
    return lines


def suite_markdown(result: SuiteResult, wall_time_s: float) -> str:
    """The ``suite.md`` text: the summary table, the conclusion, then a table per case."""
    variant = (
        "quick run (coarse 3D meshes and panels: the differences include the coarse 3D mesh error)"
        if result.quick
        else "default run"
    )
    lines = [
        "# 3D-vs-1D benchmark suite",
        "",
        f"{variant}; wall time {wall_time_s:.0f} s on a shared machine (ratios measured in one run).",
        "",
        _INTRODUCTION,
        "",
        f"**{result.conclusion()}**",
        "",
        "| case | structure: displacement | structure: twist | FSI displacement | FSI twist | FSI C_L "
        "| speed-up structure (median) | speed-up FSI loop | verdict (worst at) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---|",
        *(_summary_row(row) for row in result.rows()),
        "",
        f"Verdicts: good <= {100 * GOOD_ENOUGH:.0f} %, marginal <= {100 * MARGINAL:.0f} %.",
        "",
    ]
    for case in result.cases:
        lines += _case_lines(case)
    return "\n".join(lines) + "\n"


def format_suite(result: SuiteResult, files: Mapping[str, str], wall_time_s: float) -> str:
    """A few lines for the terminal."""
    lines = [f"compare --suite: {len(result.cases)} cases, wrote {', '.join(files.values())}"]
    lines.extend(
        f"  {r['case']:<22} displacement {_percent(r['worst_station_displacement']):>8}  "
        f"twist {_percent(r['worst_station_twist']):>8}  speed-up x{_number(r['structure_speedup'], digits=3):<6} "
        f"{r['verdict']}"
        for r in result.rows()
    )
    lines.append(f"  {result.conclusion()}")
    lines.append(f"  wall time {wall_time_s:.0f} s")
    return "\n".join(lines)
