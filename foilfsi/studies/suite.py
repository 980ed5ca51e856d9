"""``foilfsi compare --suite``: the 3D-vs-1D benchmark suite over the embedded variants of the paper's foil.

Each case (`SUITE_CASES`, TOML files under ``hydrofoil/cases/``) runs both structural models under the
named load cases and both FSI models at one condition (alpha = the sweep's largest angle, the paper's
validation speed and depth). The output is a table per case and a summary (worst displacement and
twist differences, speed-ups) in ``suite.json``, ``suite.md`` and ``suite.rrd``, with a verdict per
case:

- ``good``: every station displacement and twist difference (`agreement`: normalised by the case's
  largest response under the loads, relative in FSI) and the FSI C_L within `GOOD_ENOUGH` (6 %, the
  agreement the 3D model's acceptance asks of the structural models alone);
- ``marginal``: within `MARGINAL` (10 %);
- ``not good enough``: beyond, naming the quantity and the load where the beam departs from the 3D
  model.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fem3d.settings import MeshLevel
from foilfsi.setup import CaseSetup, load_setup
from foilfsi.studies.compare import MODELS, CollectedOutcomes, coarse_flow, fsi_comparison, slug, structure_comparison
from foilfsi.studies.comparison import ModelOutcome
from foiltools.files import ensure_writable_directory, write_json_atomically, write_text_atomically
from hydrofoil.loads import parse_load

__all__ = [
    "ABSOLUTE_FLOORS",
    "GOOD_ENOUGH",
    "MARGINAL",
    "SIGNIFICANT",
    "SUITE_CASES",
    "agreement",
    "clear_previous_outputs",
    "format_suite",
    "prepare_output_folders",
    "run_suite",
    "stage_count",
    "suite_markdown",
    "verdict",
]

SUITE_CASES = (
    "ifremer-naca0015",
    "naca0015-ud0",
    "naca0015-ud-plus30",
    "naca0015-ud-pm45",
    "naca0015-carbon",
    "naca0015-stiff-foam",
    "naca0015-tapered",
)
SUITE_LOADS = ("reference", "tip-force:100@0.25", "tip-torque:5")
GOOD_ENOUGH = 0.06
MARGINAL = 0.10
SIGNIFICANT = 0.10
SCHEMA = "foilfsi-compare-suite/1"


def stage_count(*, quick: bool, cases: Sequence[str] = SUITE_CASES) -> int:
    """Per case: section, 2 per load, 2 FSI runs; plus the outputs."""
    del quick
    return len(cases) * (1 + 2 * len(SUITE_LOADS) + 2) + 1


def prepare_output_folders(out: Path) -> None:
    """Create (or check) ``out/stages`` and ``out/vtu``, writable directories, before any work.

    Raises
    ------
    InputError
        Naming ``--out`` when one of them is a file or cannot be written.
    """
    ensure_writable_directory(out / "stages", "--out")
    ensure_writable_directory(out / "vtu", "--out")


def clear_previous_outputs(out: Path) -> None:
    """Remove the summary files and stage records of an earlier suite run in ``out``."""
    for name in ("suite.json", "suite.md", "suite.rrd"):
        (out / name).unlink(missing_ok=True)
    stages = out / "stages"
    if stages.is_dir():
        for path in stages.rglob("*.json"):
            path.unlink()


_QUANTITIES = (
    ("vertical_displacement", "station_vertical_displacement_m"),
    ("twist", "station_twist_deg"),
)
# Smallest FSI differences that matter: a twist error of 0.1 deg is 2.5 % of the 4 deg incidence (about
# the 2 % C_L agreement the coupling asks of the two models); 0.5 mm is 0.04 % of the span.
ABSOLUTE_FLOORS = {"vertical_displacement": 0.5e-3, "twist": 0.1}


def agreement(structure: Mapping[str, Any], fsi: Mapping[str, Any] | None) -> dict[str, Any]:
    """The differences the verdict is based on, for one case.

    A plain relative difference (1D - 3D) / |3D| explodes where a response is nearly zero (the twist of
    an uncoupled lay-up under its buoyancy), so each quantity q (station displacement, station twist)
    is compared against the case's scale S_q, the largest |3D| value of q over the named loads:

    - structure: |q_1D - q_3D| / S_q under each load (the error as a fraction of the largest response);
    - FSI: |q_1D - q_3D| / max(|q_3D|, SIGNIFICANT S_q, floor_q), a relative difference at the
      operating condition, floored where the FSI response is below SIGNIFICANT (10 %) of the scale or
      below `ABSOLUTE_FLOORS` (0.1 deg of twist, 0.5 mm).

    Returns ``{"structure": {quantity: (worst, load)}, "fsi": {quantity: worst}, "scale": {quantity: S_q}}``.
    """
    scale = {
        name: max(
            (abs(float(e["values"][key]["3d"])) for e in structure.values() if e["values"][key]["3d"] is not None),
            default=math.nan,
        )
        for name, key in _QUANTITIES
    }
    worst_structure: dict[str, tuple[float, str]] = {}
    for name, key in _QUANTITIES:
        best = (math.nan, "")
        for load, entry in structure.items():
            one, three = entry["values"][key]["1d"], entry["values"][key]["3d"]
            if one is None or three is None or not (scale[name] > 0):
                continue
            value = abs(float(one) - float(three)) / scale[name]
            if math.isfinite(value) and not (value <= best[0]):
                best = (value, load)
        worst_structure[name] = best
    worst_fsi: dict[str, float] = {}
    for name, _ in _QUANTITIES:
        values = []
        row_key = "vertical_displacement_m" if name == "vertical_displacement" else "twist_deg"
        for row in (fsi or {}).get("common_angles", []):
            one, three = row[row_key]["1d"], row[row_key]["3d"]
            if one is None or three is None:
                continue
            floor = max(SIGNIFICANT * scale[name] if math.isfinite(scale[name]) else 0.0, ABSOLUTE_FLOORS[name])
            denominator = max(abs(float(three)), floor)
            if denominator > 0:
                values.append(abs(float(one) - float(three)) / denominator)
        worst_fsi[name] = max(values) if values else math.nan
    return {"structure": worst_structure, "fsi": worst_fsi, "scale": scale}


def verdict(structure: Mapping[str, Any], fsi: Mapping[str, Any] | None) -> dict[str, Any]:
    """Classify one case (good / marginal / not good enough) from `agreement` and the FSI C_L's relative
    difference, and say where the beam departs most."""
    measures = agreement(structure, fsi)
    worst_value, worst_where = -1.0, ""
    for name, (value, load) in measures["structure"].items():
        if math.isfinite(value) and value > worst_value:
            worst_value, worst_where = value, f"station {name.replace('_', ' ')} under {load}"
    for name, value in measures["fsi"].items():
        if math.isfinite(value) and value > worst_value:
            worst_value, worst_where = value, f"FSI station {name.replace('_', ' ')}"
    lift = float((fsi or {}).get("worst_relative_difference", {}).get("cl", math.nan))
    if math.isfinite(lift) and lift > worst_value:  # C_L sees the absolute shape, buoyancy twist included
        worst_value, worst_where = lift, "FSI C_L"
    if not worst_where:
        label = "not compared"
    elif worst_value <= GOOD_ENOUGH:
        label = "good"
    elif worst_value <= MARGINAL:
        label = "marginal"
    else:
        label = "not good enough"
    return {
        "verdict": label,
        "worst_difference": worst_value if worst_where else math.nan,
        "worst_at": worst_where,
        "measures": measures,
    }


def run_suite(
    out_dir: str | Path,
    *,
    quick: bool = False,
    progress: Any = None,
    record: bool = True,
    cases: Sequence[str] = SUITE_CASES,
    fem3d_level: MeshLevel | None = None,
    alphas: Sequence[float] | None = None,
    runner: Any = None,
) -> dict[str, Any]:
    """Run the suite; write ``stages/<case>/*.json`` as they finish, then suite.json, suite.md, suite.rrd.

    Parameters
    ----------
    out_dir
        An existing, writable directory.
    quick
        The coarse 3D mesh for every case (default: each case's own level) and half the panels of the
        foil and the free surface (`foilfsi.studies.compare.coarse_flow`).
    cases
        Embedded case names or case files (default `SUITE_CASES`); results are keyed by the case's name.
    fem3d_level
        Overrides the 3D mesh level.
    alphas
        FSI angles (default: the case's largest validation angle).
    runner
        Model runner (default a new `foilfsi.studies.compare_models.ModelRunner`).
    """
    if runner is None:
        from foilfsi.studies.compare_models import ModelRunner

        runner = ModelRunner()
    from foilfsi.progress import StageProgress

    out = Path(out_dir)
    display = progress if progress is not None else StageProgress(stage_count(quick=quick, cases=cases), enabled=False)
    start = time.perf_counter()
    results: dict[str, Any] = {}
    collected_cases: dict[str, CollectedOutcomes] = {}
    for source in cases:
        setup = coarse_flow(load_setup(source)) if quick else load_setup(source)
        case = setup.case
        name = case.name
        level = fem3d_level or (MeshLevel.COARSE if quick else setup.fem3d.level)
        angles = tuple(alphas) if alphas else (float(max(case.conditions.alphas_deg)),)
        stages = out / "stages" / name
        stages.mkdir(parents=True, exist_ok=True)
        (out / "vtu").mkdir(exist_ok=True)
        collected = CollectedOutcomes()
        case_start = time.perf_counter()
        with display.stage(f"{name}: section analysis"):
            collected.section = runner.section_record(setup)
            write_json_atomically(stages / "section.json", collected.section)
        for load_name in SUITE_LOADS:
            load = parse_load(load_name)
            per_model: dict[str, ModelOutcome] = {}
            for model in MODELS:
                stem = f"structure-{model}-{slug(load.name)}"
                with display.stage(f"{name}: {model.upper()} structure under {load.name}"):
                    outcome = runner.structure_outcome(setup, model, load, level, out / "vtu" / f"{name}-{stem}.vtu")
                    write_json_atomically(stages / f"{stem}.json", {**outcome.record, "spanwise": outcome.spanwise})
                per_model[model] = outcome
            collected.structure[load.name] = per_model
        for model in MODELS:
            for alpha in angles:
                with display.stage(f"{name}: {model.upper()} FSI at alpha = {alpha:+.1f} deg"):
                    outcome = runner.fsi_outcome(
                        setup,
                        model,
                        alpha,
                        float(case.conditions.validation_speed),
                        float(case.conditions.validation_depth_ratio),
                        level,
                        keep_fields=True,
                    )
                    write_json_atomically(stages / f"fsi-{model}-alpha{alpha:+.1f}.json", outcome.record)
                collected.fsi[model][alpha] = outcome
        results[name] = _case_result(setup, level, angles, collected, time.perf_counter() - case_start)
        collected_cases[name] = collected
    with display.stage("suite summary, report and recording"):
        data = _suite_record(results, quick=quick, wall_time=time.perf_counter() - start)
        files = {"json": "suite.json", "report": "suite.md"}
        if record:
            from foilfsi.studies.suite_recording import write_suite_recording

            outcome = write_suite_recording(data, collected_cases, out / "suite.rrd")
            if outcome.written:
                files["recording"] = "suite.rrd"
        data["files"] = files
        data["wall_time_s"] = time.perf_counter() - start
        write_text_atomically(out / "suite.md", suite_markdown(data))
        write_json_atomically(out / "suite.json", data)
    return data


def _case_result(
    setup: CaseSetup, level: MeshLevel, angles: Sequence[float], collected: CollectedOutcomes, seconds: float
) -> dict[str, Any]:
    from foilfsi.provenance import case_record

    structure = {name: structure_comparison(outcomes) for name, outcomes in collected.structure.items()}
    fsi = fsi_comparison(collected.fsi)
    return {
        "case": case_record(setup.case),
        "fem3d_level": level.value,
        "fsi_alpha_deg": list(angles),
        "section": collected.section,
        "structure": structure,
        "fsi": {k: fsi[k] for k in ("common_angles", "worst_relative_difference", "speedup")},
        "verdict": verdict(structure, fsi),
        "time_s": seconds,
    }


def _suite_record(results: Mapping[str, Any], *, quick: bool, wall_time: float) -> dict[str, Any]:
    from foilfsi.provenance import software_versions

    rows = []
    for name, result in results.items():
        structure = result["structure"]
        measures = result["verdict"]["measures"]
        rows.append(
            {
                "case": name,
                "worst_station_displacement": measures["structure"]["vertical_displacement"][0],
                "worst_station_twist": measures["structure"]["twist"][0],
                "fsi_displacement": measures["fsi"]["vertical_displacement"],
                "fsi_twist": measures["fsi"]["twist"],
                "fsi_cl": result["fsi"]["worst_relative_difference"]["cl"],
                "structure_speedup": _median([s["speedup"] for s in structure.values()]),
                "fsi_speedup": result["fsi"]["speedup"]["total_common_angles"],
                "fsi_structure_speedup": result["fsi"]["speedup"]["structure_solves_common_angles"],
                "verdict": result["verdict"]["verdict"],
                "worst_at": result["verdict"]["worst_at"],
            }
        )
    poor = [r for r in rows if r["verdict"] == "not good enough"]
    marginal = [r for r in rows if r["verdict"] == "marginal"]
    if poor:
        conclusion = "The beam model stops being good enough for: " + "; ".join(
            f"{r['case']} ({r['worst_at']}, {100 * _largest(r):.1f} %)" for r in poor
        )
    elif marginal:
        conclusion = "The beam model stays within 10 % everywhere; marginal (6-10 %) for: " + "; ".join(
            f"{r['case']} ({r['worst_at']})" for r in marginal
        )
    else:
        conclusion = f"The beam model agrees with the 3D model within {100 * GOOD_ENOUGH:.0f} % on every case."
    return {
        "schema": SCHEMA,
        "quick": quick,
        "thresholds": {"good": GOOD_ENOUGH, "marginal": MARGINAL, "significant_fraction_of_scale": SIGNIFICANT},
        "versions": software_versions(),
        "cases": dict(results),
        "summary": {
            "rows": rows,
            "worst_station_displacement": _worst([r["worst_station_displacement"] for r in rows]),
            "worst_station_twist": _worst([r["worst_station_twist"] for r in rows]),
            "median_structure_speedup": _median([r["structure_speedup"] for r in rows]),
            "median_fsi_speedup": _median([r["fsi_speedup"] for r in rows]),
            "conclusion": conclusion,
        },
        "compute_wall_time_s": wall_time,
    }


def _largest(row: Mapping[str, Any]) -> float:
    return _worst(
        [row["worst_station_displacement"], row["worst_station_twist"], row["fsi_displacement"], row["fsi_twist"]]
    )


def _worst(values: Sequence[Any]) -> float:
    finite = [abs(float(v)) for v in values if v is not None and math.isfinite(float(v))]
    return max(finite) if finite else math.nan


def _median(values: Sequence[Any]) -> float:
    finite = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    return float(np.median(finite)) if finite else math.nan


def _pct(value: Any) -> str:
    return f"{100 * value:.1f} %" if isinstance(value, (int, float)) and math.isfinite(value) else "-"


def _num(value: Any, scale: float = 1.0, digits: int = 4) -> str:
    return f"{float(value) * scale:.{digits}g}" if isinstance(value, (int, float)) and math.isfinite(value) else "-"


def suite_markdown(data: Mapping[str, Any]) -> str:
    """The ``suite.md`` text: the summary table, the conclusion, then a table per case."""
    summary = data["summary"]
    lines = [
        "# 3D-vs-1D benchmark suite",
        "",
        f"{'quick run (coarse 3D meshes and panels: the differences include the coarse 3D mesh error)' if data['quick'] else 'default run'}; "
        f"wall time {data.get('wall_time_s', data.get('compute_wall_time_s', math.nan)):.0f} s on a shared machine "
        "(ratios measured in one run).",
        "",
        "Differences at the measurement station, 1D against 3D. Structure: |q_1D - q_3D| / S_q, worst over the "
        "loads (reference, tip-force:100@0.25, tip-torque:5), with S_q the case's largest |q_3D| over the loads "
        "(a plain relative difference explodes where a response is nearly zero, e.g. the twist of an uncoupled "
        "lay-up under buoyancy). FSI at alpha = 4 deg: |q_1D - q_3D| / |q_3D|, the denominator floored at 10 % of S_q, "
        "0.1 deg of twist and 0.5 mm; C_L: relative (it sees the absolute shape, the buoyancy twist included). "
        "The per-case tables below give the plain relative differences.",
        "",
        f"**{summary['conclusion']}**",
        "",
        "| case | structure: displacement | structure: twist | FSI displacement | FSI twist | FSI C_L "
        "| speed-up structure (median) | speed-up FSI loop | verdict (worst at) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    lines.extend(
        f"| {r['case']} | {_pct(r['worst_station_displacement'])} | {_pct(r['worst_station_twist'])} | "
        f"{_pct(r['fsi_displacement'])} | {_pct(r['fsi_twist'])} | {_pct(r['fsi_cl'])} | "
        f"x{_num(r['structure_speedup'], digits=3)} | x{_num(r['fsi_speedup'], digits=3)} | {r['verdict']} ({r['worst_at']}) |"
        for r in summary["rows"]
    )
    lines += [
        "",
        f"Verdicts: good <= {100 * data['thresholds']['good']:.0f} %, marginal <= {100 * data['thresholds']['marginal']:.0f} %.",
        "",
    ]
    for name, result in data["cases"].items():
        lines += [
            f"## {name}",
            "",
            f"{result['case'].get('description', '')} (3D mesh '{result['fem3d_level']}', {result['time_s']:.0f} s)",
            "",
            "| load | w 1D (mm) | w 3D (mm) | diff | twist 1D (deg) | twist 3D (deg) | diff | time 1D (s) | time 3D (s) | speed-up |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for load, entry in result["structure"].items():
            v, d = entry["values"], entry["relative_difference"]
            lines.append(
                f"| {load} | {_num(v['station_vertical_displacement_m']['1d'], 1e3)} | "
                f"{_num(v['station_vertical_displacement_m']['3d'], 1e3)} | {_pct(d['station_vertical_displacement'])} | "
                f"{_num(v['station_twist_deg']['1d'])} | {_num(v['station_twist_deg']['3d'])} | {_pct(d['station_twist'])} | "
                f"{_num(v['time_s']['1d'], digits=3)} | {_num(v['time_s']['3d'], digits=3)} | x{_num(entry['speedup'], digits=3)} |"
            )
        for row in result["fsi"]["common_angles"]:
            d = row["relative_difference"]
            lines.append(
                f"| FSI alpha {row['alpha_deg']:+.1f} | {_num(row['vertical_displacement_m']['1d'], 1e3)} | "
                f"{_num(row['vertical_displacement_m']['3d'], 1e3)} | {_pct(d['vertical_displacement'])} | "
                f"{_num(row['twist_deg']['1d'])} | {_num(row['twist_deg']['3d'])} | {_pct(d['twist'])} | "
                f"{_num(row['time_s']['1d'], digits=3)} | {_num(row['time_s']['3d'], digits=3)} | x{_num(row['speedup'], digits=3)} |"
            )
        lines += ["", f"Verdict: **{result['verdict']['verdict']}** (worst: {result['verdict']['worst_at']})", ""]
    return "\n".join(lines) + "\n"


def format_suite(data: Mapping[str, Any]) -> str:
    """A few lines for the terminal."""
    summary = data["summary"]
    lines = [f"compare --suite: {len(data['cases'])} cases, wrote {', '.join(data['files'].values())}"]
    lines.extend(
        f"  {r['case']:<22} displacement {_pct(r['worst_station_displacement']):>8}  twist {_pct(r['worst_station_twist']):>8}"
        f"  speed-up x{_num(r['structure_speedup'], digits=3):<6} {r['verdict']}"
        for r in summary["rows"]
    )
    lines.append(f"  {summary['conclusion']}")
    lines.append(f"  wall time {data.get('wall_time_s', math.nan):.0f} s")
    return "\n".join(lines)
