"""``foilfsi compare``: the 1D equivalent beam against the 3D model, side by side, on one case.

Stages (each finished stage's record is written at once to ``OUT/stages/``, so an interrupted run
loses no finished result):

1. section analysis (the beam's 6x6 stiffness, shear, tension and mass centres);
2. both structural models under the named load cases (``reference``, ``tip-force:100@0.25``,
   ``tip-torque:5``), with VTU files;
3. FSI with both models at the seed paper's validation condition (§4.3: h/c = 2.76, U = 0.8 m/s,
   alpha from -4 to 4 deg), results relative to the no-flow reference state;
4. ``compare.json`` (inputs, settings, versions, every figure's data, differences, speed-ups),
   ``report.md``, the PNG figures (paper Figures 15, 16, 18 and the structural loads) and
   ``compare.rrd``.

The model runs themselves are in `foilfsi.studies.compare_models`; the numbers drawn from them in
`foilfsi.studies.comparison`; the recording in `foilfsi.studies.compare_recording`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fem3d.settings import MeshLevel
from foilfsi.setup import CaseSetup
from foilfsi.studies.comparison import (
    PAPER_BEND_TWIST_RATIOS,
    ModelOutcome,
    bend_twist_ratio,
    relative_difference,
)
from foiltools.files import ensure_writable_directory, write_json_atomically, write_text_atomically
from hydrofoil.loads import LoadCase, parse_load

__all__ = [
    "COMPARE_LOADS",
    "MODELS",
    "OUTPUT_NAMES",
    "CollectedOutcomes",
    "CompareSettings",
    "assemble_compare",
    "clear_previous_outputs",
    "coarse_flow",
    "compare_settings",
    "figure_records",
    "format_compare",
    "fsi_comparison",
    "prepare_output_folders",
    "report_markdown",
    "run_compare",
    "slug",
    "stage_count",
    "structure_comparison",
    "write_outputs",
]

MODELS = ("1d", "3d")
COMPARE_LOADS = ("reference", "tip-force:100@0.25", "tip-torque:5")
SCHEMA = "foilfsi-compare/1"


@dataclass(frozen=True)
class CompareSettings:
    """What a compare run computes, chosen to fit the time budget.

    Attributes
    ----------
    loads
        Named structural load cases.
    alphas_1d, alphas_3d
        Angles of attack of the FSI sweep for each model, deg.
    speed, depth_ratio
        The FSI condition (paper §4.3: 0.8 m/s, h/c = 2.76).
    fem3d_level
        3D mesh level.
    featured_alpha
        The angle whose FSI fields (surfaces, pressure, free surface) are recorded.
    quick
        The coarse subset.
    coarse_flow
        Halve the panel counts of the foil and the free surface (`coarse_flow`) for the FSI runs.
    budget
        Why these choices, in words (reported).
    """

    loads: tuple[LoadCase, ...]
    alphas_1d: tuple[float, ...]
    alphas_3d: tuple[float, ...]
    speed: float
    depth_ratio: float
    fem3d_level: MeshLevel
    featured_alpha: float
    quick: bool = False
    coarse_flow: bool = False
    budget: str = ""

    def as_record(self) -> dict[str, Any]:
        """JSON-ready record."""
        return {
            "loads": [load.name for load in self.loads],
            "alphas_deg": {"1d": list(self.alphas_1d), "3d": list(self.alphas_3d)},
            "speed_m_s": self.speed,
            "depth_ratio": self.depth_ratio,
            "fem3d_level": self.fem3d_level.value,
            "featured_alpha_deg": self.featured_alpha,
            "quick": self.quick,
            "coarse_flow": self.coarse_flow,
            "budget": self.budget,
        }


def compare_settings(
    setup: CaseSetup,
    *,
    quick: bool = False,
    fem3d_level: MeshLevel | None = None,
    alphas_3d: Sequence[float] | None = None,
    alphas_1d: Sequence[float] | None = None,
    loads: Sequence[str] | None = None,
) -> CompareSettings:
    """The default (or ``quick``) compare settings of a case, each overridable.

    Budget (2 cores): the default run stays under 15 min and ``--quick`` under 3 min. The 1D model
    is cheap, so it takes every angle of the case's validation sweep; the 3D model takes the case's
    mesh level and every other angle (5 of the paper's 9), which is enough to fit the bend-twist ratio
    and to draw Figures 15, 16 and 18. ``--quick`` uses the coarse 3D mesh, three angles for the
    beam and two for the 3D model.
    """
    all_alphas = tuple(float(a) for a in setup.case.conditions.alphas_deg)
    top = max(all_alphas) if all_alphas else 4.0
    if quick:
        chosen_1d = tuple(a for a in all_alphas if a in (min(all_alphas), 0.0, top)) or all_alphas
        chosen_3d = (0.0, top) if 0.0 in all_alphas else (top,)
        level = MeshLevel.COARSE
        budget = (
            "quick: 3D mesh 'coarse', half the foil's panels and half the free surface's spanwise panels; FSI at "
            f"{len(chosen_1d)} angles with the beam and {len(chosen_3d)} with the 3D model (target < 3 min on 2 cores)"
        )
    else:
        chosen_1d = all_alphas
        chosen_3d = all_alphas[::2] if len(all_alphas) > 5 else all_alphas
        level = setup.fem3d.level
        budget = (
            f"default: 3D mesh '{level.value}', the case's panel meshes; FSI at all {len(chosen_1d)} angles with the "
            f"beam and every other angle ({len(chosen_3d)}) with the 3D model, both models sharing the panel "
            "method's factorisation at each angle (target < 15 min on 2 cores)"
        )
    return CompareSettings(
        loads=tuple(parse_load(name) for name in (loads or COMPARE_LOADS)),
        alphas_1d=tuple(float(a) for a in (alphas_1d if alphas_1d is not None else chosen_1d)),
        alphas_3d=tuple(float(a) for a in (alphas_3d if alphas_3d is not None else chosen_3d)),
        speed=float(setup.case.conditions.validation_speed),
        depth_ratio=float(setup.case.conditions.validation_depth_ratio),
        fem3d_level=fem3d_level or level,
        featured_alpha=top,
        quick=quick,
        coarse_flow=quick,
        budget=budget,
    )


def coarse_flow(setup: CaseSetup) -> CaseSetup:
    """The setup with half the foil's panels (chordwise and spanwise) and half the free surface's spanwise
    panels; the streamwise free-surface panels are kept, since they resolve the waves (20 panels per
    wavelength at 0.8 m/s, paper §3.1)."""
    import dataclasses

    bem, free = setup.bem, setup.free_surface
    chordwise = max(8, 2 * round(bem.chordwise_panels / 4))
    return setup.replaced(
        bem=dataclasses.replace(bem, chordwise_panels=chordwise, spanwise_panels=max(2, bem.spanwise_panels // 2)),
        free_surface=dataclasses.replace(free, spanwise_panels=max(2, free.spanwise_panels // 2)),
    )


OUTPUT_NAMES = (
    "compare.json",
    "report.md",
    "compare.rrd",
    "figure15_station_response.png",
    "figure16_bend_twist.png",
    "figure18_lift.png",
    "structure_loads.png",
)


def prepare_output_folders(out: Path) -> tuple[Path, Path]:
    """Create (or check) ``out/stages`` and ``out/vtu``, writable directories, before any work.

    Raises
    ------
    InputError
        Naming ``--out`` when one of them is a file or cannot be written.
    """
    return ensure_writable_directory(out / "stages", "--out"), ensure_writable_directory(out / "vtu", "--out")


def clear_previous_outputs(out: Path) -> None:
    """Remove the result files of an earlier run in ``out`` (stage and VTU files included).

    Called before a run, so that what the directory holds afterwards is from one run only: after an
    interruption, the finished stages and no summary file.
    """
    for name in OUTPUT_NAMES:
        (out / name).unlink(missing_ok=True)
    for folder in ("stages", "vtu"):
        for path in (out / folder).glob("*") if (out / folder).is_dir() else []:
            if path.is_file() and path.suffix in (".json", ".vtu"):
                path.unlink()


def stage_count(settings: CompareSettings) -> int:
    """Stages of a run: section, 2 per load, one per FSI angle and model, the outputs."""
    return 1 + 2 * len(settings.loads) + len(settings.alphas_1d) + len(settings.alphas_3d) + 1


def slug(text: str) -> str:
    """A file- and entity-safe name: ``tip-force:100@0.25`` -> ``tip-force-100-at-0.25``."""
    return text.replace(":", "-").replace("@", "-at-").replace("/", "-").replace(" ", "-")


def _alpha_label(alpha: float) -> str:
    return f"alpha{alpha:+.1f}"


# --- the run -------------------------------------------------------------------------------------


@dataclass
class CollectedOutcomes:
    """The outcomes of one case as they arrive: section record, structural outcomes per load and
    model, FSI outcomes per model and angle (the fields are kept for the recording)."""

    section: dict[str, Any] = field(default_factory=dict)
    structure: dict[str, dict[str, ModelOutcome]] = field(default_factory=dict)
    fsi: dict[str, dict[float, ModelOutcome]] = field(default_factory=lambda: {m: {} for m in MODELS})
    times: dict[str, float] = field(default_factory=dict)


def run_compare(
    setup: CaseSetup,
    out_dir: str | Path,
    settings: CompareSettings,
    *,
    progress: Any = None,
    record: bool = True,
    runner: Any = None,
) -> dict[str, Any]:
    """Run the comparison and write every output file into ``out_dir``.

    Parameters
    ----------
    setup
        The case and its settings.
    out_dir
        An existing, writable directory.
    settings
        From `compare_settings`.
    progress
        A `foilfsi.progress.StageProgress` (or None for no display).
    record
        Write ``compare.rrd``.
    runner
        The model runner (default a new `foilfsi.studies.compare_models.ModelRunner`); it provides
        ``section_record(setup)``, ``structure_outcome(setup, model, load, level, vtu)`` and
        ``fsi_outcome(setup, model, alpha, speed, depth_ratio, level, keep_fields)``.

    Returns
    -------
    dict
        The ``compare.json`` record.
    """
    if runner is None:
        from foilfsi.studies.compare_models import ModelRunner

        runner = ModelRunner()
    from foilfsi.progress import StageProgress

    out = Path(out_dir)
    stages, vtu = prepare_output_folders(out)
    display = progress if progress is not None else StageProgress(stage_count(settings), enabled=False)
    collected = CollectedOutcomes()
    wall_start = time.perf_counter()
    flow_case = coarse_flow(setup) if settings.coarse_flow else setup

    with display.stage("section analysis"):
        collected.section = runner.section_record(setup)
        write_json_atomically(stages / "section.json", collected.section)

    for load in settings.loads:
        per_model: dict[str, ModelOutcome] = {}
        for model in MODELS:
            name = f"structure-{model}-{slug(load.name)}"
            with display.stage(f"{model.upper()} structure under {load.name}"):
                outcome = runner.structure_outcome(setup, model, load, settings.fem3d_level, vtu / f"{name}.vtu")
                write_json_atomically(stages / f"{name}.json", {**outcome.record, "spanwise": outcome.spanwise})
            per_model[model] = outcome
        collected.structure[load.name] = per_model

    # angle by angle, the beam first: both models share the panel method's factorisation at one angle
    for alpha in sorted(set(settings.alphas_1d) | set(settings.alphas_3d)):
        for model, alphas in (("1d", settings.alphas_1d), ("3d", settings.alphas_3d)):
            if alpha not in alphas:
                continue
            name = f"fsi-{model}-{_alpha_label(alpha)}"
            with display.stage(f"{model.upper()} FSI at alpha = {alpha:+.1f} deg"):
                outcome = runner.fsi_outcome(
                    flow_case,
                    model,
                    alpha,
                    settings.speed,
                    settings.depth_ratio,
                    settings.fem3d_level,
                    keep_fields=alpha == settings.featured_alpha,
                )
                write_json_atomically(stages / f"{name}.json", outcome.record)
            collected.fsi[model][alpha] = outcome

    with display.stage("report, figures and recording"):
        data = assemble_compare(flow_case, settings, collected, wall_time=time.perf_counter() - wall_start)
        files = write_outputs(data, collected, out, record=record)
        data["files"] = files
        data["wall_time_s"] = time.perf_counter() - wall_start
        write_text_atomically(out / "report.md", report_markdown(data))
        write_json_atomically(out / "compare.json", data)
    return data


# --- assembling the record -----------------------------------------------------------------------


def _station(record: Mapping[str, Any], relative: bool = False) -> Mapping[str, Any]:
    source = record.get("relative", {}) if relative else record
    return source.get("station", {}) if source else {}


def _time_total(record: Mapping[str, Any]) -> float:
    times = record.get("time_s", {}) or {}
    if "total" in times:
        return float(times["total"])
    return float(sum(float(v) for v in times.values())) if times else math.nan


def _fsi_time(record: Mapping[str, Any]) -> float:
    """Wall time of an FSI run's coupled loop and reference state: what both models do alike (the
    panel method's preparation and factorisation, shared at one angle, and the Archimede solve, made
    with the beam only, are left out)."""
    times = record.get("time_s", {}) or {}
    if "coupling_total" in times:
        return float(times["coupling_total"]) + float(times.get("reference", 0.0))
    return _time_total(record)


def _ratio(numerator: float, denominator: float) -> float:
    return numerator / denominator if denominator and math.isfinite(denominator) and denominator > 0 else math.nan


def structure_comparison(outcomes: Mapping[str, ModelOutcome]) -> dict[str, Any]:
    """Differences and speed-up of the two models under one load."""
    one, three = outcomes["1d"].record, outcomes["3d"].record
    s1, s3 = _station(one), _station(three)
    tip1, tip3 = one.get("tip", {}), three.get("tip", {})
    w1, w3 = float(s1.get("vertical_displacement_m", math.nan)), float(s3.get("vertical_displacement_m", math.nan))
    t1, t3 = float(s1.get("twist_deg", math.nan)), float(s3.get("twist_deg", math.nan))
    ratio1 = t1 / w1 if w1 else math.nan
    ratio3 = t3 / w3 if w3 else math.nan
    tip_w1 = float(np.asarray(tip1.get("displacement_m", [math.nan] * 3))[2])
    tip_w3 = float(np.asarray(tip3.get("displacement_m", [math.nan] * 3))[2])
    time1, time3 = _time_total(one), _time_total(three)
    return {
        "station_y_m": s3.get("y_m", s1.get("y_m")),
        "values": {
            "station_vertical_displacement_m": {"1d": w1, "3d": w3},
            "station_twist_deg": {"1d": t1, "3d": t3},
            "tip_vertical_displacement_m": {"1d": tip_w1, "3d": tip_w3},
            "tip_twist_deg": {"1d": tip1.get("twist_deg"), "3d": tip3.get("twist_deg")},
            "twist_over_displacement_deg_per_m": {"1d": ratio1, "3d": ratio3},
            "time_s": {"1d": time1, "3d": time3},
            "n_dofs": {"1d": one.get("n_dofs"), "3d": three.get("n_dofs")},
        },
        "relative_difference": {
            "station_vertical_displacement": relative_difference(w1, w3),
            "station_twist": relative_difference(t1, t3),
            "tip_vertical_displacement": relative_difference(tip_w1, tip_w3),
            "tip_twist": relative_difference(tip1.get("twist_deg"), tip3.get("twist_deg")),
            "twist_over_displacement": relative_difference(ratio1, ratio3),
        },
        "speedup": _ratio(time3, time1),
    }


def _fsi_series(outcomes: Mapping[float, ModelOutcome]) -> dict[str, list[Any]]:
    alphas = sorted(outcomes)
    rows = [outcomes[a].record for a in alphas]
    return {
        "alpha_deg": alphas,
        "vertical_displacement_m": [float(_station(r, True).get("vertical_displacement_m", math.nan)) for r in rows],
        "twist_deg": [float(_station(r, True).get("twist_deg", math.nan)) for r in rows],
        "cl": [float(r.get("cl", math.nan)) for r in rows],
        "archimede_cl": [float(r["archimede_cl"]) if r.get("archimede_cl") is not None else math.nan for r in rows],
        "iterations": [r.get("iterations") for r in rows],
        "converged": [r.get("converged") for r in rows],
        "time_s": [_fsi_time(r) for r in rows],
    }


def _worst(values: Sequence[float]) -> float:
    finite = [abs(v) for v in values if v is not None and math.isfinite(v)]
    return max(finite) if finite else math.nan


def fsi_comparison(fsi: Mapping[str, Mapping[float, ModelOutcome]]) -> dict[str, Any]:
    """Per-angle differences at the angles both models ran, bend-twist ratios and speed-ups."""
    series = {model: _fsi_series(fsi[model]) for model in MODELS}
    common = sorted(set(fsi["1d"]) & set(fsi["3d"]))
    rows = []
    for alpha in common:
        one, three = fsi["1d"][alpha].record, fsi["3d"][alpha].record
        s1, s3 = _station(one, True), _station(three, True)
        time1, time3 = _fsi_time(one), _fsi_time(three)
        rows.append(
            {
                "alpha_deg": alpha,
                "vertical_displacement_m": {
                    "1d": s1.get("vertical_displacement_m"),
                    "3d": s3.get("vertical_displacement_m"),
                },
                "twist_deg": {"1d": s1.get("twist_deg"), "3d": s3.get("twist_deg")},
                "cl": {"1d": one.get("cl"), "3d": three.get("cl")},
                "iterations": {"1d": one.get("iterations"), "3d": three.get("iterations")},
                "time_s": {"1d": time1, "3d": time3},
                "structure_time_s": {
                    "1d": float(one.get("time_s", {}).get("structure_only", math.nan)),
                    "3d": float(three.get("time_s", {}).get("structure_only", math.nan)),
                },
                "relative_difference": {
                    "vertical_displacement": relative_difference(
                        s1.get("vertical_displacement_m"), s3.get("vertical_displacement_m")
                    ),
                    "twist": relative_difference(s1.get("twist_deg"), s3.get("twist_deg")),
                    "cl": relative_difference(one.get("cl"), three.get("cl")),
                },
                "speedup": _ratio(time3, time1),
            }
        )
    # differences relative to the largest 3D response of the sweep: near the angle of zero response the
    # plain relative difference divides by almost nothing
    largest = {
        key: max((abs(float(r[key]["3d"])) for r in rows if r[key]["3d"] is not None), default=math.nan)
        for key in ("vertical_displacement_m", "twist_deg")
    }
    for r in rows:
        r["difference_over_largest_response"] = {
            name: (float(r[key]["1d"]) - float(r[key]["3d"])) / largest[key] if largest[key] else math.nan
            for name, key in (("vertical_displacement", "vertical_displacement_m"), ("twist", "twist_deg"))
        }
    ratios = {
        model: bend_twist_ratio(series[model]["vertical_displacement_m"], series[model]["twist_deg"])
        for model in MODELS
    }
    beta1, beta3 = ratios["1d"]["beta_deg_per_m"], ratios["3d"]["beta_deg_per_m"]
    total1 = sum(r["time_s"]["1d"] for r in rows)
    total3 = sum(r["time_s"]["3d"] for r in rows)
    structure1 = sum(r["structure_time_s"]["1d"] for r in rows)
    structure3 = sum(r["structure_time_s"]["3d"] for r in rows)
    setup = {
        model: float(fsi[model][rows[0]["alpha_deg"]].record["time_s"].get("structure_setup", math.nan))
        if rows
        else math.nan
        for model in MODELS
    }
    return {
        "series": series,
        "common_angles": rows,
        "bend_twist_ratio": {
            "1d": ratios["1d"],
            "3d": ratios["3d"],
            "relative_difference": relative_difference(beta1, beta3),
            "paper_deg_per_m": dict(PAPER_BEND_TWIST_RATIOS),
            "paper_ratio_1d_over_3d": PAPER_BEND_TWIST_RATIOS["abaqus_1d"] / PAPER_BEND_TWIST_RATIOS["abaqus_3d"],
        },
        "worst_relative_difference": {
            "vertical_displacement": _worst([r["relative_difference"]["vertical_displacement"] for r in rows]),
            "twist": _worst([r["relative_difference"]["twist"] for r in rows]),
            "cl": _worst([r["relative_difference"]["cl"] for r in rows]),
        },
        "worst_difference_over_largest_response": {
            "vertical_displacement": _worst(
                [r["difference_over_largest_response"]["vertical_displacement"] for r in rows]
            ),
            "twist": _worst([r["difference_over_largest_response"]["twist"] for r in rows]),
        },
        "speedup": {
            "per_angle": [r["speedup"] for r in rows],
            "total_common_angles": _ratio(total3, total1),
            "structure_solves_common_angles": _ratio(structure3, structure1),
            "structure_from_scratch_common_angles": _ratio(setup["3d"] + structure3, setup["1d"] + structure1),
            "structure_setup_s": setup,
            "note": "the panel method is the same for both models and its factorisation at each angle is "
            "shared; total: the coupled loops and reference states (the panel method's preparation and the "
            "beam-only Archimede solve left out), which the panel method dominates. structure_solves: the structural solves of the coupled iterations (and the reference "
            "state), each model built once; structure_from_scratch: the same plus building each model once "
            "(1D: section analysis, beam, panel cutting; 3D: mesh, assembly, factorisation, IDW/RBF)",
        },
    }


def figure_records(
    setup: CaseSetup, settings: CompareSettings, structure: Mapping[str, Any], fsi: Mapping[str, Any]
) -> dict[str, Any]:
    """The data of every figure (stored in compare.json; the PNGs are drawn from it)."""
    series = fsi["series"]
    condition = {"speed_m_s": settings.speed, "depth_ratio": settings.depth_ratio, "station_y_m": setup.case.station_y}
    station = {
        model: {key: series[model][key] for key in ("alpha_deg", "twist_deg", "vertical_displacement_m")}
        for model in MODELS
    }
    bend_twist = {
        model: {
            "vertical_displacement_m": series[model]["vertical_displacement_m"],
            "twist_deg": series[model]["twist_deg"],
            "beta_deg_per_m": fsi["bend_twist_ratio"][model]["beta_deg_per_m"],
            "intercept_deg": fsi["bend_twist_ratio"][model]["intercept_deg"],
        }
        for model in MODELS
    }
    lift: dict[str, Any] = {
        model: {"alpha_deg": series[model]["alpha_deg"], "cl": series[model]["cl"]} for model in MODELS
    }
    rigid = [
        (a, c) for a, c in zip(series["1d"]["alpha_deg"], series["1d"]["archimede_cl"], strict=True) if math.isfinite(c)
    ]
    if rigid:  # the paper's "Archimede shaped" foil: rigid, on the beam's buoyancy-deformed shape
        lift["rigid"] = {"alpha_deg": [a for a, _ in rigid], "cl": [c for _, c in rigid]}
    loads = list(structure)
    structural = {
        model: {
            "vertical_displacement_m": [
                structure[n]["values"]["station_vertical_displacement_m"][model] for n in loads
            ],
            "twist_deg": [structure[n]["values"]["station_twist_deg"][model] for n in loads],
        }
        for model in MODELS
    }
    return {
        "figure15_station_response": {**condition, "models": station},
        "figure16_bend_twist": {**condition, "models": bend_twist, "paper": dict(PAPER_BEND_TWIST_RATIOS)},
        "figure18_lift": {**condition, "models": lift},
        "structure_loads": {"station_y_m": setup.case.station_y, "loads": loads, "models": structural},
    }


def assemble_compare(
    setup: CaseSetup, settings: CompareSettings, collected: CollectedOutcomes, wall_time: float
) -> dict[str, Any]:
    """The compare.json record from the collected outcomes."""
    from foilfsi.provenance import case_record, settings_record, software_versions

    structure = {name: structure_comparison(outcomes) for name, outcomes in collected.structure.items()}
    for name, outcomes in collected.structure.items():
        structure[name]["spanwise"] = {model: outcomes[model].spanwise for model in MODELS}
        structure[name]["records"] = {model: outcomes[model].record for model in MODELS}
    fsi = fsi_comparison(collected.fsi)
    fsi["records"] = {model: [collected.fsi[model][a].record for a in sorted(collected.fsi[model])] for model in MODELS}
    worst_structure = {
        "station_vertical_displacement": _worst(
            [s["relative_difference"]["station_vertical_displacement"] for s in structure.values()]
        ),
        "station_twist": _worst([s["relative_difference"]["station_twist"] for s in structure.values()]),
    }
    return {
        "schema": SCHEMA,
        "case": case_record(setup.case),
        "inputs": settings.as_record() | {"station_y_m": setup.case.station_y},
        "settings": settings_record(setup) | {"fem3d_level_used": settings.fem3d_level.value},
        "versions": software_versions(),
        "section": collected.section,
        "structure": structure,
        "fsi": fsi,
        "summary": {
            "structure_worst_relative_difference": worst_structure,
            "fsi_worst_relative_difference": fsi["worst_relative_difference"],
            "fsi_worst_difference_over_largest_response": fsi["worst_difference_over_largest_response"],
            "bend_twist_ratio_deg_per_m": {
                "1d": fsi["bend_twist_ratio"]["1d"]["beta_deg_per_m"],
                "3d": fsi["bend_twist_ratio"]["3d"]["beta_deg_per_m"],
                "paper": dict(PAPER_BEND_TWIST_RATIOS),
            },
            "speedup": {
                "structure": {name: s["speedup"] for name, s in structure.items()},
                "fsi_total_common_angles": fsi["speedup"]["total_common_angles"],
                "fsi_structure_solves": fsi["speedup"]["structure_solves_common_angles"],
                "fsi_structure_from_scratch": fsi["speedup"]["structure_from_scratch_common_angles"],
            },
        },
        "figures": figure_records(setup, settings, structure, fsi),
        "compute_wall_time_s": wall_time,
    }


def write_outputs(data: dict[str, Any], collected: CollectedOutcomes, out: Path, *, record: bool) -> dict[str, str]:
    """Figures and the recording; returns {kind: file name} of what was written (plus the VTU files)."""
    from foilfsi.studies import compare_figures

    figures = data["figures"]
    files = {
        "figure15": compare_figures.plot_station_response(
            figures["figure15_station_response"], out / "figure15_station_response.png"
        ).name,
        "figure16": compare_figures.plot_bend_twist(
            figures["figure16_bend_twist"], out / "figure16_bend_twist.png"
        ).name,
        "figure18": compare_figures.plot_lift(figures["figure18_lift"], out / "figure18_lift.png").name,
        "structure": compare_figures.plot_structure(figures["structure_loads"], out / "structure_loads.png").name,
    }
    if record:
        from foilfsi.studies.compare_recording import write_compare_recording

        outcome = write_compare_recording(data, collected.structure, collected.fsi, out / "compare.rrd")
        if outcome.written:
            files["recording"] = outcome.path.name
    files["vtu"] = sorted(str(p.relative_to(out)) for p in (out / "vtu").glob("*.vtu"))  # type: ignore[assignment]
    files["report"] = "report.md"
    files["json"] = "compare.json"
    return files


# --- report --------------------------------------------------------------------------------------


def _pct(value: Any) -> str:
    if value is None or not isinstance(value, (int, float)) or not math.isfinite(value):
        return "-"
    return f"{100.0 * value:+.1f} %"


def _num(value: Any, scale: float = 1.0, digits: int = 4) -> str:
    if value is None or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        return "-"
    return f"{float(value) * scale:.{digits}g}"


def report_markdown(data: Mapping[str, Any]) -> str:
    """The ``report.md`` text: tables of 1D vs 3D with relative differences, times and speed-ups."""
    inputs = data["inputs"]
    case = data["case"]
    lines = [
        f"# 1D equivalent beam vs 3D model: {case['name']}",
        "",
        f"{case.get('description', '')}",
        "",
        f"- FSI condition: U = {inputs['speed_m_s']} m/s, h/c = {inputs['depth_ratio']}, "
        f"measurement station y = {inputs['station_y_m']} m (seed paper §4.3)",
        f"- budget: {inputs['budget']}",
        f"- wall time of this run: {data.get('wall_time_s', data.get('compute_wall_time_s', math.nan)):.0f} s "
        "(on a shared machine: times are indicative, ratios measured in one run)",
        "- relative differences are (1D - 3D) / |3D|; displacements positive up, twist positive nose-up",
        "",
        "## Section analysis",
        "",
    ]
    section = data.get("section", {})
    lines.extend(
        f"- {key.removesuffix('_m').replace('_', ' ')}: ({', '.join(_num(v, 1e3) for v in section[key])}) mm"
        for key in ("shear_center_m", "tension_center_m", "mass_center_m")
        if key in section
    )
    if "mass_per_length_kg_m" in section:
        lines.append(f"- mass per length: {_num(section['mass_per_length_kg_m'])} kg/m")
    if "clamp" in section:
        held = section["clamp"] != "free-warping"
        lines.append(
            f"- beam clamp: {section['clamp']}"
            + (
                f" (end compliance of the root section, {_num(section.get('clamp_time_s', 0.0), digits=2)} s)"
                if held
                else ""
            )
        )
    if "time_s" in section:
        lines.append(f"- time: {_num(section['time_s'], digits=3)} s")
    lines += ["", "## Structure under the named load cases", ""]
    for name, entry in data["structure"].items():
        values, diffs = entry["values"], entry["relative_difference"]
        lines += [
            f"### {name}",
            "",
            "| quantity | 1D | 3D | 1D vs 3D |",
            "|---|---:|---:|---:|",
            f"| station vertical displacement (mm) | {_num(values['station_vertical_displacement_m']['1d'], 1e3)} | "
            f"{_num(values['station_vertical_displacement_m']['3d'], 1e3)} | {_pct(diffs['station_vertical_displacement'])} |",
            f"| station twist (deg) | {_num(values['station_twist_deg']['1d'])} | {_num(values['station_twist_deg']['3d'])} | "
            f"{_pct(diffs['station_twist'])} |",
            f"| tip vertical displacement (mm) | {_num(values['tip_vertical_displacement_m']['1d'], 1e3)} | "
            f"{_num(values['tip_vertical_displacement_m']['3d'], 1e3)} | {_pct(diffs['tip_vertical_displacement'])} |",
            f"| tip twist (deg) | {_num(values['tip_twist_deg']['1d'])} | {_num(values['tip_twist_deg']['3d'])} | "
            f"{_pct(diffs['tip_twist'])} |",
            f"| twist / displacement at the station (deg/m) | {_num(values['twist_over_displacement_deg_per_m']['1d'])} | "
            f"{_num(values['twist_over_displacement_deg_per_m']['3d'])} | {_pct(diffs['twist_over_displacement'])} |",
            f"| DOFs | {values['n_dofs']['1d']} | {values['n_dofs']['3d']} | |",
            f"| time (s) | {_num(values['time_s']['1d'], digits=3)} | {_num(values['time_s']['3d'], digits=3)} | "
            f"speed-up x{_num(entry['speedup'], digits=3)} |",
            "",
        ]
    fsi = data["fsi"]
    lines += [
        "## FSI at the validation condition (relative to the no-flow reference state)",
        "",
        "| alpha (deg) | w 1D (mm) | w 3D (mm) | diff | twist 1D (deg) | twist 3D (deg) | diff | C_L 1D | C_L 3D | diff "
        "| iterations 1D/3D | time 1D (s) | time 3D (s) | speed-up |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for row in fsi["common_angles"]:
        d = row["relative_difference"]
        lines.append(
            f"| {row['alpha_deg']:+.1f} | {_num(row['vertical_displacement_m']['1d'], 1e3)} | "
            f"{_num(row['vertical_displacement_m']['3d'], 1e3)} | {_pct(d['vertical_displacement'])} | "
            f"{_num(row['twist_deg']['1d'])} | {_num(row['twist_deg']['3d'])} | {_pct(d['twist'])} | "
            f"{_num(row['cl']['1d'])} | {_num(row['cl']['3d'])} | {_pct(d['cl'])} | "
            f"{row['iterations']['1d']}/{row['iterations']['3d']} | {_num(row['time_s']['1d'], digits=3)} | "
            f"{_num(row['time_s']['3d'], digits=3)} | x{_num(row['speedup'], digits=3)} |"
        )
    lines += [
        "",
        "Times are the coupled loop and the reference state of each run (the panel method, the same for both "
        "models, is factorised once per angle and shared; it dominates these times).",
    ]
    only_1d = sorted(set(fsi["series"]["1d"]["alpha_deg"]) - {r["alpha_deg"] for r in fsi["common_angles"]})
    if only_1d:
        lines += ["", f"The beam also ran at alpha = {', '.join(f'{a:+.1f}' for a in only_1d)} deg (figures)."]
    btr = fsi["bend_twist_ratio"]
    paper = btr["paper_deg_per_m"]
    lines += [
        "",
        "## Bend-twist ratio (slope of the station twist against its vertical displacement over the sweep)",
        "",
        "| | this run, 1D | this run, 3D | 1D vs 3D | paper, Abaqus 1D | paper, Abaqus 3D | paper, experiment |",
        "|---|---:|---:|---:|---:|---:|---:|",
        f"| beta (deg/m) | {_num(btr['1d']['beta_deg_per_m'])} | {_num(btr['3d']['beta_deg_per_m'])} | "
        f"{_pct(btr['relative_difference'])} | {paper['abaqus_1d']} | {paper['abaqus_3d']} | {paper['experiment']} |",
        "",
        f"The paper's 1D model is {100 * (btr['paper_ratio_1d_over_3d'] - 1):+.1f} % above its 3D model (Table 4).",
        "",
        "## Summary",
        "",
    ]
    summary = data["summary"]
    ws, wf = summary["structure_worst_relative_difference"], summary["fsi_worst_relative_difference"]
    lines += [
        f"- structure, worst |difference| over the loads: station displacement {_pct(ws['station_vertical_displacement'])}, "
        f"station twist {_pct(ws['station_twist'])}",
        f"- FSI, worst |difference| over the angles: displacement {_pct(wf['vertical_displacement'])}, twist "
        f"{_pct(wf['twist'])}, C_L {_pct(wf['cl'])}; relative to the largest 3D response of the sweep: displacement "
        f"{_pct(summary['fsi_worst_difference_over_largest_response']['vertical_displacement'])}, twist "
        f"{_pct(summary['fsi_worst_difference_over_largest_response']['twist'])}",
        "- speed-up (3D time / 1D time): "
        + ", ".join(f"{name} x{_num(v, digits=3)}" for name, v in summary["speedup"]["structure"].items())
        + f"; FSI x{_num(summary['speedup']['fsi_total_common_angles'], digits=3)} in the coupled loops' wall time, "
        f"x{_num(summary['speedup']['fsi_structure_solves'], digits=3)} in the structural solves, "
        f"x{_num(summary['speedup']['fsi_structure_from_scratch'], digits=3)} with each model built once "
        "(the panel method, the same for both and shared at each angle, dominates an FSI run)",
        "",
        "## Files",
        "",
    ]
    files = data.get("files", {})
    for kind, name in files.items():
        if isinstance(name, list):
            lines.append(f"- {kind}: {', '.join(name)}")
        else:
            lines.append(f"- {kind}: `{name}`")
    lines += [""]
    for kind in ("figure15", "figure16", "figure18", "structure"):
        if kind in files:
            lines.append(f"![{kind}]({files[kind]})")
    return "\n".join(lines) + "\n"


def format_compare(data: Mapping[str, Any]) -> str:
    """A few lines for the terminal."""
    summary = data["summary"]
    ws, wf = summary["structure_worst_relative_difference"], summary["fsi_worst_relative_difference"]
    beta = summary["bend_twist_ratio_deg_per_m"]
    return "\n".join(
        [
            f"compare {data['case']['name']}: wrote {', '.join(str(v) for v in data['files'].values() if not isinstance(v, list))}",
            f"  structure, worst |1D - 3D|: station displacement {_pct(ws['station_vertical_displacement'])}, "
            f"twist {_pct(ws['station_twist'])}",
            f"  FSI, worst |1D - 3D| over the largest 3D response: displacement "
            f"{_pct(summary['fsi_worst_difference_over_largest_response']['vertical_displacement'])}, twist "
            f"{_pct(summary['fsi_worst_difference_over_largest_response']['twist'])}; plain relative: displacement "
            f"{_pct(wf['vertical_displacement'])}, twist {_pct(wf['twist'])}, C_L {_pct(wf['cl'])}",
            f"  bend-twist ratio: 1D {_num(beta['1d'])}, 3D {_num(beta['3d'])} deg/m "
            f"(paper: {beta['paper']['abaqus_1d']}, {beta['paper']['abaqus_3d']}, experiment {beta['paper']['experiment']})",
            "  speed-up: "
            + ", ".join(f"{k} x{_num(v, digits=3)}" for k, v in summary["speedup"]["structure"].items())
            + f", FSI x{_num(summary['speedup']['fsi_total_common_angles'], digits=3)} "
            f"(structural solves x{_num(summary['speedup']['fsi_structure_solves'], digits=3)})",
            f"  wall time {data.get('wall_time_s', math.nan):.0f} s",
        ]
    )
