"""``foilfsi compare``: the 1D equivalent beam against the 3D model, side by side, on one case.

run -> analyse -> render. Stages (each finished stage's record is written at once to ``OUT/stages/``,
so an interrupted run loses no finished result):

1. section analysis (the beam's 6x6 stiffness, shear, tension and mass centers);
2. both structural models under the named load cases (``reference``, ``tip-force:100@0.25``,
   ``tip-torque:5``), with VTU files;
3. FSI with both models at the seed paper's validation condition (§4.3: h/c = 2.76, U = 0.8 m/s,
   alpha from -4 to 4 deg), results relative to the no-flow reference state; the featured angle's
   fields are kept as the loop makes them;
4. the analysis (`foilfsi.studies.compare.analysis.compare_case`, pure), then ``compare.json``,
   ``report.md``, the PNG figures (paper Figures 15, 16, 18 and the structural loads) and
   ``compare.rrd``, each drawn from the comparison.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from coupling.interfaces import StructuralModelKind
from foilfsi.setup import CaseSetup
from foilfsi.studies.compare.analysis import Comparison, compare_case
from foilfsi.studies.compare.models import ModelCache
from foilfsi.studies.compare.outcomes import MODELS, CaseOutcomes, FsiOutcome, PerModel, StructureOutcome
from foilfsi.studies.compare.recording import slug
from foilfsi.studies.compare.settings import CompareSettings, coarse_flow
from foiltools.files import ensure_writable_directory, write_json_atomically, write_text_atomically

__all__ = [
    "OUTPUT_NAMES",
    "CompareRun",
    "clear_previous_outputs",
    "prepare_output_folders",
    "run_compare",
    "run_outcomes",
    "stage_count",
]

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


@dataclass(frozen=True)
class CompareRun:
    """A finished compare run.

    Attributes
    ----------
    comparison
        What was compared.
    files
        What was written: kind -> file name (``vtu``: a list of names).
    wall_time_s
        The whole run, s.
    """

    comparison: Comparison
    files: Mapping[str, str | Sequence[str]]
    wall_time_s: float

    def as_record(self) -> dict[str, Any]:
        """``compare.json``."""
        return self.comparison.as_record() | {"files": dict(self.files), "wall_time_s": self.wall_time_s}


def _alphas(settings: CompareSettings, kind: StructuralModelKind) -> tuple[float, ...]:
    return settings.alphas_1d if kind is StructuralModelKind.BEAM else settings.alphas_3d


def run_outcomes(
    setup: CaseSetup,
    settings: CompareSettings,
    stages: Path,
    vtu: Path,
    display: Any,
    cache: ModelCache,
    *,
    featured_alpha: float | None,
    prefix: str = "",
) -> CaseOutcomes:
    """Run every model of one case and write each stage's record as it finishes.

    Parameters
    ----------
    setup
        The case (structural models) and ``settings`` (loads, angles, level, panel counts).
    stages, vtu
        Where the stage records and VTU files go.
    display
        A `foilfsi.progress.StageProgress`.
    cache
        Reused models.
    featured_alpha
        The angle whose fields are kept for the recording (None: every angle's).
    prefix
        Prefix of the VTU file names and of the stage labels (the suite's case name).
    """
    level = settings.fem3d_level
    label = f"{prefix}: " if prefix else ""
    with display.stage(f"{label}section analysis"):
        section = cache.section_outcome(setup)
        write_json_atomically(stages / "section.json", section.as_record())
    structure: dict[str, PerModel[StructureOutcome]] = {}
    for load in settings.loads:
        per_model: dict[StructuralModelKind, StructureOutcome] = {}
        for kind in MODELS:
            name = f"structure-{kind.value}-{slug(load.name)}"
            with display.stage(f"{label}{kind.value.upper()} structure under {load.name}"):
                vtu_name = f"{prefix}-{name}.vtu" if prefix else f"{name}.vtu"
                outcome = cache.structure_outcome(setup, kind, load, level, vtu / vtu_name)
                write_json_atomically(stages / f"{name}.json", outcome.as_record())
            per_model[kind] = outcome
        structure[load.name] = PerModel.of(per_model.__getitem__)

    # angle by angle, the beam first: both models share the panel method's factorization at one angle
    flow_setup = coarse_flow(setup) if settings.coarse_flow else setup
    fsi: dict[StructuralModelKind, dict[float, FsiOutcome]] = {kind: {} for kind in MODELS}
    for alpha in sorted(set(settings.alphas_1d) | set(settings.alphas_3d)):
        for kind in MODELS:
            if alpha not in _alphas(settings, kind):
                continue
            with display.stage(f"{label}{kind.value.upper()} FSI at alpha = {alpha:+.1f} deg"):
                run = cache.fsi_outcome(
                    flow_setup,
                    kind,
                    alpha,
                    settings.speed,
                    settings.depth_ratio,
                    level,
                    keep_fields=featured_alpha is None or alpha == featured_alpha,
                )
                write_json_atomically(stages / f"fsi-{kind.value}-alpha{alpha:+.1f}.json", run.as_record())
            fsi[kind][alpha] = run
    return CaseOutcomes(section, structure, PerModel.of(fsi.__getitem__))


def run_compare(
    setup: CaseSetup,
    out_dir: str | Path,
    settings: CompareSettings,
    *,
    progress: Any = None,
    record: bool = True,
    cache: ModelCache | None = None,
) -> CompareRun:
    """Run the comparison and write every output file into ``out_dir``.

    Parameters
    ----------
    setup
        The case and its settings.
    out_dir
        An existing, writable directory.
    settings
        From `foilfsi.studies.compare.settings.compare_settings`.
    progress
        A `foilfsi.progress.StageProgress` (or None for no display).
    record
        Write ``compare.rrd``.
    cache
        Models to reuse (default a new `ModelCache`).
    """
    from foilfsi.progress import StageProgress
    from foilfsi.provenance import software_versions
    from foilfsi.studies.compare.figures import write_figures
    from foilfsi.studies.compare.recording import write_compare_recording
    from foilfsi.studies.compare.report import report_markdown

    out = Path(out_dir)
    stages, vtu = prepare_output_folders(out)
    display = progress if progress is not None else StageProgress(stage_count(settings), enabled=False)
    start = time.perf_counter()
    outcomes = run_outcomes(
        setup, settings, stages, vtu, display, cache or ModelCache(), featured_alpha=settings.featured_alpha
    )
    with display.stage("report, figures and recording"):
        flow_setup = coarse_flow(setup) if settings.coarse_flow else setup
        comparison = compare_case(
            flow_setup,
            settings,
            outcomes,
            versions=software_versions(),
            compute_wall_time_s=time.perf_counter() - start,
        )
        files: dict[str, Any] = write_figures(comparison, out)
        if record:
            partial = {**files, "vtu": [], "report": "report.md", "json": "compare.json"}
            written = write_compare_recording(
                comparison,
                outcomes,
                report_markdown(comparison, partial, comparison.compute_wall_time_s),
                out / "compare.rrd",
            )
            if written.written:
                files["recording"] = written.path.name
        files["vtu"] = sorted(str(path.relative_to(out)) for path in vtu.glob("*.vtu"))
        files["report"] = "report.md"
        files["json"] = "compare.json"
        run = CompareRun(comparison, files, time.perf_counter() - start)
        write_text_atomically(out / "report.md", report_markdown(comparison, files, run.wall_time_s))
        write_json_atomically(out / "compare.json", run.as_record())
    return run
