"""``foilfsi compare --suite``: the 3D-vs-1D benchmark suite over the embedded variants of the paper's foil.

Each case (`SUITE_CASES`, TOML files under ``hydrofoil/cases/``) runs both structural models under the
named load cases and both FSI models at one condition (alpha = the sweep's largest angle, the paper's
validation speed and depth), with the compare study's runs (`foilfsi.studies.compare.run.run_outcomes`)
and analysis. The output is a table per case and a summary (worst displacement and twist differences,
speed-ups, a verdict per case, `foilfsi.studies.suite.verdict`) in ``suite.json``, ``suite.md`` and
``suite.rrd``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from fem3d.settings import MeshLevel
from foilfsi.setup import CaseSetup, load_setup
from foilfsi.studies.compare.analysis import compare_fsi, compare_structure
from foilfsi.studies.compare.models import ModelCache
from foilfsi.studies.compare.run import run_outcomes
from foilfsi.studies.compare.settings import COMPARE_LOADS, CompareSettings, coarse_flow
from foilfsi.studies.suite.result import CaseResult, SuiteResult, SuiteRun
from foilfsi.studies.suite.verdict import verdict
from foiltools.files import ensure_writable_directory, write_json_atomically, write_text_atomically
from hydrofoil.loads import parse_load

__all__ = [
    "SUITE_CASES",
    "SUITE_LOADS",
    "clear_previous_outputs",
    "prepare_output_folders",
    "run_suite",
    "stage_count",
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
SUITE_LOADS = COMPARE_LOADS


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


def _case_settings(setup: CaseSetup, level: MeshLevel, angles: tuple[float, ...], quick: bool) -> CompareSettings:
    conditions = setup.case.conditions
    return CompareSettings(
        loads=tuple(parse_load(name) for name in SUITE_LOADS),
        alphas_1d=angles,
        alphas_3d=angles,
        speed=float(conditions.validation_speed),
        depth_ratio=float(conditions.validation_depth_ratio),
        fem3d_level=level,
        featured_alpha=angles[0],
        quick=quick,
        coarse_flow=False,  # the suite's setup is already the coarse-flow one when quick
    )


def _run_case(
    source: str, out: Path, cache: ModelCache, display: Any, *, quick: bool, level: MeshLevel | None, alphas: Any
) -> CaseResult:
    setup = coarse_flow(load_setup(source)) if quick else load_setup(source)
    case = setup.case
    used_level = level or (MeshLevel.COARSE if quick else setup.fem3d.level)
    angles = tuple(float(a) for a in alphas) if alphas else (float(max(case.conditions.alphas_deg)),)
    stages = out / "stages" / case.name
    stages.mkdir(parents=True, exist_ok=True)
    (out / "vtu").mkdir(exist_ok=True)
    start = time.perf_counter()
    settings = _case_settings(setup, used_level, angles, quick)
    outcomes = run_outcomes(setup, settings, stages, out / "vtu", display, cache, featured_alpha=None, prefix=case.name)
    structure = tuple(compare_structure(load, pair) for load, pair in outcomes.structure.items())
    fsi = compare_fsi(outcomes.fsi)
    return CaseResult(
        setup=setup,
        level=used_level,
        angles=angles,
        section=outcomes.section,
        structure=structure,
        fsi=fsi,
        verdict=verdict(structure, fsi),
        time_s=time.perf_counter() - start,
        outcomes=outcomes,
    )


def run_suite(
    out_dir: str | Path,
    *,
    quick: bool = False,
    progress: Any = None,
    record: bool = True,
    cases: Sequence[str] = SUITE_CASES,
    fem3d_level: MeshLevel | None = None,
    alphas: Sequence[float] | None = None,
    cache: ModelCache | None = None,
) -> SuiteRun:
    """Run the suite; write ``stages/<case>/*.json`` as they finish, then suite.json, suite.md, suite.rrd.

    Parameters
    ----------
    out_dir
        An existing, writable directory.
    quick
        The coarse 3D mesh for every case (default: each case's own level) and half the panels of the
        foil and the free surface (`foilfsi.studies.compare.settings.coarse_flow`).
    cases
        Embedded case names or case files (default `SUITE_CASES`); results are keyed by the case's name.
    fem3d_level
        Overrides the 3D mesh level.
    alphas
        FSI angles (default: the case's largest validation angle).
    cache
        Models to reuse (default a new `ModelCache`).
    """
    from foilfsi.progress import StageProgress
    from foilfsi.provenance import software_versions
    from foilfsi.studies.suite.recording import write_suite_recording
    from foilfsi.studies.suite.report import suite_markdown

    out = Path(out_dir)
    display = progress if progress is not None else StageProgress(stage_count(quick=quick, cases=cases), enabled=False)
    start = time.perf_counter()
    cache = cache or ModelCache()
    results = tuple(
        _run_case(source, out, cache, display, quick=quick, level=fem3d_level, alphas=alphas) for source in cases
    )
    with display.stage("suite summary, report and recording"):
        result = SuiteResult(results, quick, software_versions(), time.perf_counter() - start)
        files = {"json": "suite.json", "report": "suite.md"}
        if record:
            written = write_suite_recording(
                result, suite_markdown(result, result.compute_wall_time_s), out / "suite.rrd"
            )
            if written.written:
                files["recording"] = "suite.rrd"
        run = SuiteRun(result, files, time.perf_counter() - start)
        write_text_atomically(out / "suite.md", suite_markdown(result, run.wall_time_s))
        write_json_atomically(out / "suite.json", run.as_record())
    return run
