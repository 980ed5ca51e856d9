"""``foilfsi compare``: the main job, the 1D beam against the 3D model on one case, or the benchmark suite.

``foilfsi compare [--case CASE] [--quick] [--out DIR]`` runs `foilfsi.studies.compare.run.run_compare`;
``foilfsi compare --suite [--quick] [--out DIR]`` runs `foilfsi.studies.suite.run.run_suite` over the
embedded suite cases. Both show their progress on stderr and write their files atomically, each
stage's record as soon as it is finished.
"""

from __future__ import annotations

import argparse
from typing import Any

from foilfsi.commands.common import add_case_argument, print_json

__all__ = ["ALPHA_RANGE_DEG", "MAX_ANGLES", "parse_alphas", "register", "run"]


def register(subparsers: Any) -> None:
    """Add ``compare``."""
    parser = subparsers.add_parser(
        "compare",
        help="the main job: 1D beam vs 3D model (section, structural loads, FSI), report, figures, recording",
        description="Compare the 1D equivalent beam with the 3D model: section analysis, both structural models "
        "under the named loads, FSI at the paper's validation condition; writes compare.json, report.md, PNG "
        "figures, VTU files and compare.rrd (open it with 'rerun compare.rrd').",
    )
    add_case_argument(parser)
    parser.add_argument("--quick", action="store_true", help="a coarse subset (coarse 3D mesh, fewer angles)")
    parser.add_argument("--suite", action="store_true", help="run the 3D-vs-1D benchmark suite over the embedded cases")
    parser.add_argument(
        "--out", default=None, metavar="DIR", help="output directory (default: compare, or compare-suite)"
    )
    parser.add_argument("--mesh", choices=("coarse", "medium", "fine"), default=None, help="3D mesh level (overrides)")
    parser.add_argument(
        "--alpha",
        default=None,
        metavar="LIST",
        help="FSI angles for both models, deg: comma list or A:B:STEP (overrides the budgeted choice)",
    )
    parser.add_argument("--no-recording", action="store_true", help="do not write the rerun recording")
    parser.add_argument(
        "--viewer", action="store_true", help="open the recording in the rerun viewer (needs a display)"
    )
    parser.add_argument("--json", action="store_true", help="print the summary record as one JSON object")
    parser.set_defaults(run=run)


#: most FSI angles of one run: each is a coupled solve of both models (the default run has 9)
MAX_ANGLES = 41
ALPHA_RANGE_DEG = (-20.0, 20.0)


def parse_alphas(text: str) -> tuple[float, ...]:
    """``-4,0,4`` or ``-4:4:2`` -> angles (deg): `foilfsi.sweeps.definition.parse_values` within
    ``ALPHA_RANGE_DEG`` and at most `MAX_ANGLES`.

    Raises
    ------
    InputError
        Naming ``--alpha``: an empty or malformed list, a repeated or out-of-range angle, too many.
    """
    from foilfsi.sweeps.definition import parse_values

    return parse_values(
        text,
        "--alpha",
        minimum=ALPHA_RANGE_DEG[0],
        maximum=ALPHA_RANGE_DEG[1],
        unit="deg",
        max_count=MAX_ANGLES,
        count_reason="each angle is a coupled solve of both models",
    )


def run(args: argparse.Namespace) -> int:
    """Run the comparison (or the suite) and print where the files are."""
    from fem3d.settings import MeshLevel
    from foilfsi.progress import StageProgress
    from foilfsi.setup import load_setup
    from foiltools.files import claimed_directory

    level = MeshLevel(args.mesh) if args.mesh else None
    alphas = parse_alphas(args.alpha) if args.alpha is not None else None
    if args.suite:
        from foilfsi.studies import suite

        if args.case is not None:
            from foiltools.errors import InputError

            raise InputError("--case", "the suite runs its own embedded cases; give --case without --suite")
        with claimed_directory(args.out or "compare-suite") as out:
            suite.prepare_output_folders(out)
            suite.clear_previous_outputs(out)
            with StageProgress(suite.stage_count(quick=args.quick), "compare --suite") as progress:
                suite_run = suite.run_suite(
                    out,
                    quick=args.quick,
                    progress=progress,
                    record=not args.no_recording,
                    fem3d_level=level,
                    alphas=alphas,
                )
        data = suite_run.as_record()
        summary_text = suite.format_suite(suite_run.result, suite_run.files, suite_run.wall_time_s)
        recording = out / "suite.rrd"
    else:
        from coupling.interfaces import StructuralModelKind
        from foilfsi.sizes import check_run
        from foilfsi.studies import compare

        setup = load_setup(args.case)
        settings = compare.compare_settings(
            setup, quick=args.quick, fem3d_level=level, alphas_3d=alphas, alphas_1d=alphas
        )
        flow_setup = compare.coarse_flow(setup) if settings.coarse_flow else setup
        models = [(kind, settings.fem3d_level) for kind in StructuralModelKind]
        check_run(setup, models=models, flow=flow_setup.bem.free_surface, flow_case=flow_setup)
        with claimed_directory(args.out or "compare") as out:
            compare.prepare_output_folders(out)
            compare.clear_previous_outputs(out)
            with StageProgress(compare.stage_count(settings), f"compare {setup.name}") as progress:
                run = compare.run_compare(setup, out, settings, progress=progress, record=not args.no_recording)
        data = run.as_record()
        summary_text = compare.format_compare(run.comparison, run.files, run.wall_time_s)
        recording = out / "compare.rrd"
    if args.json:
        print_json(data["summary"] | {"files": data["files"], "out": str(out)})
    else:
        print(summary_text)
    if args.viewer and recording.is_file():
        from foilfsi.recording import open_viewer

        print(open_viewer(recording))
    return 0
