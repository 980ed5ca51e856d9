"""``foilfsi sweep``: independent FSI cases over angle, speed, depth and lay-up angle on dask.distributed.

Values are lists ``A,B,C`` or ranges ``START:STOP:STEP`` (STOP included); a value starting with a minus
sign may follow the option directly (``--alpha -4:4:1``). Defaults are the case's test matrix. See
`foilfsi.sweeps` for the output folder and the resume rule.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
from typing import Any

from foilfsi.commands.common import MODEL_WORDS, add_case_argument, print_json

__all__ = ["load_case_function", "register", "run"]


def register(subparsers: Any) -> None:
    """Add ``sweep``."""
    parser = subparsers.add_parser(
        "sweep",
        help="many FSI cases (angle x speed x depth x lay-up) on dask, resumable, with the paper's figures",
        description="Run independent FSI cases on a local dask cluster (default) or an existing scheduler. "
        "Finished cases are kept in OUT/cases/ and skipped when the same sweep runs again.",
    )
    # Let "-4:4:1" and "-4,-2" be values, not options: the sweep has no option that looks like a number.
    parser._negative_number_matcher = re.compile(r"^-\.?\d")
    add_case_argument(parser)
    parser.add_argument("--alpha", metavar="LIST|A:B:STEP", help="angles of attack, deg (default: the case's)")
    parser.add_argument("--speed", metavar="LIST|A:B:STEP", help="free-stream speeds, m/s (default: the case's)")
    parser.add_argument(
        "--depth-ratio", metavar="LIST|A:B:STEP", help="depths of the mid-chord axis h/c (default: the case's)"
    )
    parser.add_argument("--model", choices=MODEL_WORDS, default="1d", help="structural model (default: 1d)")
    parser.add_argument(
        "--layup-angle",
        metavar="LIST|A:B:STEP",
        help="angles of the skin's UD plies, deg, planform (default: the case's own lay-up, not swept)",
    )
    parser.add_argument(
        "--scheduler", metavar="ADDRESS", help="run on an existing dask scheduler, e.g. tcp://HOST:8786"
    )
    parser.add_argument(
        "--workers", type=int, metavar="N", help="worker processes of the local cluster (default: the cores)"
    )
    parser.add_argument("--out", default="sweep", metavar="DIR", help="output folder (default: sweep)")
    parser.add_argument(
        "--function",
        metavar="MODULE:NAME",
        help="advanced: another case function f(case, recording) -> dict (default: the FSI case)",
    )
    parser.add_argument("--no-figures", action="store_true", help="do not draw the figures")
    parser.add_argument("--json", action="store_true", help="print the outcome as one JSON object")
    parser.set_defaults(run=run)


def load_case_function(text: str) -> Any:
    """Import ``MODULE:NAME``.

    Raises
    ------
    InputError
        When the text is malformed, the module cannot be imported or the name is not a callable.
    """
    from foiltools.errors import InputError

    module_name, _, name = text.partition(":")
    if not module_name or not name:
        raise InputError("--function", f"expected MODULE:NAME, got {text!r}")
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise InputError("--function", f"cannot import {module_name!r} ({error})") from None
    function = getattr(module, name, None)
    if not callable(function):
        raise InputError("--function", f"{module_name!r} has no function {name!r}")
    return function


def _outcome_record(outcome: Any) -> dict[str, Any]:
    failed = [
        {"name": case.name, "error": (record.get("error") or {}).get("type"), "message": record["error"]["message"]}
        for case, record in zip(outcome.cases, outcome.records, strict=True)
        if record is not None and record.get("status") == "failed"
    ]
    return {
        "out": str(outcome.sweep.out_dir),
        "sweep": outcome.sweep.description(),
        "engine": outcome.engine,
        "n_cases": len(outcome.cases),
        "skipped": outcome.n_skipped,
        "run": outcome.n_run,
        "done": outcome.n_done,
        "failed": outcome.n_failed,
        "retried": outcome.n_retried,
        "failures": failed,
        "summary_csv": str(outcome.summary_path),
        "figures": [str(path) for path in outcome.figure_paths],
        "time_s": outcome.time_s,
    }


def _format(record: dict[str, Any]) -> str:
    lines = [
        f"sweep of {record['n_cases']} cases ({record['skipped']} already finished, {record['run']} run) on "
        f"{record['engine']}: {record['done']} done, {record['failed']} failed, {record['time_s']:.3g} s",
        f"  per-case results: {record['out']}/cases/   summary: {record['summary_csv']}",
    ]
    if record["retried"]:
        lines.append(
            f"  {record['retried']} case(s) ran again on another worker after the worker running them died "
            "(see 'attempts' in their records)"
        )
    if record["figures"]:
        lines.append("  figures: " + ", ".join(record["figures"]))
    lines.extend(f"  failed {f['name']}: {f['error']}: {f['message']}" for f in record["failures"][:10])
    if len(record["failures"]) > 10:
        lines.append(f"  ... and {len(record['failures']) - 10} more failures (see the summary)")
    return "\n".join(lines)


def _check_sizes(sweep: Any, engine: Any) -> None:
    """The FSI cases' models (`foilfsi.sizes.check_run`) against the memory of each worker."""
    import sys as system

    from foilfsi.sizes import check_run
    from foilfsi.sweeps import LocalClusterEngine, usable_cores, worker_memory_limit

    setup = sweep.setup
    if isinstance(engine, LocalClusterEngine):
        workers = max(1, min(engine.workers or usable_cores(), sweep.size))
        available = engine.memory_limit_bytes or worker_memory_limit(workers)
        where = f"each of the {workers} dask workers" if workers > 1 else "the dask worker"
    else:  # the scheduler's workers: their memory is not known here, only the element limits apply
        available, where = system.maxsize, "the scheduler's workers"
    check_run(setup, models=[(sweep.model, None)], flow=setup.bem.free_surface, available_bytes=available, where=where)


def run(args: argparse.Namespace) -> int:
    """Build the sweep from the options and run it."""
    from coupling.interfaces import StructuralModelKind
    from foilfsi.setup import load_setup
    from foilfsi.sweeps import (
        LocalClusterEngine,
        SchedulerEngine,
        Sweep,
        parse_values,
        require_distributed,
        run_sweep,
    )
    from foilfsi.sweeps.definition import ALPHA_RANGE_DEG, LAYUP_RANGE_DEG, SPEED_RANGE_M_S
    from foiltools.errors import InputError

    if args.scheduler is not None and args.workers is not None:
        raise InputError("--workers", "sets the local cluster's size; the workers of --scheduler are `dask worker`s")
    if args.workers is not None and args.workers < 1:
        raise InputError("--workers", f"expected an integer >= 1, got {args.workers}")
    require_distributed()
    function = load_case_function(args.function) if args.function else None
    setup = load_setup(args.case)
    case = setup.case
    conditions = case.conditions
    half_thickness = 0.5 * case.foil.section.thickness
    alphas = conditions.alphas_deg
    if args.alpha is not None:
        alphas = parse_values(args.alpha, "--alpha", minimum=ALPHA_RANGE_DEG[0], maximum=ALPHA_RANGE_DEG[1], unit="deg")
    speeds = conditions.speeds
    if args.speed is not None:
        speeds = parse_values(
            args.speed, "--speed", minimum=0.0, maximum=SPEED_RANGE_M_S[1], exclusive_minimum=True, unit="m/s"
        )
    depth_ratios = conditions.depth_ratios
    if args.depth_ratio is not None:
        # Above half the thickness ratio, or the foil pierces the free surface.
        depth_ratios = parse_values(
            args.depth_ratio, "--depth-ratio", minimum=half_thickness, maximum=1.0e4, exclusive_minimum=True
        )
    layups = None
    if args.layup_angle is not None:
        layups = parse_values(
            args.layup_angle, "--layup-angle", minimum=LAYUP_RANGE_DEG[0], maximum=LAYUP_RANGE_DEG[1], unit="deg"
        )
    sweep = Sweep(
        setup=setup,
        alphas_deg=alphas,
        speeds=speeds,
        depth_ratios=depth_ratios,
        model=StructuralModelKind(args.model),
        layup_angles_deg=layups,
        out_dir=args.out,
    )
    engine = SchedulerEngine(args.scheduler) if args.scheduler else LocalClusterEngine(workers=args.workers)
    if function is None:  # the FSI case function: refuse, before the cluster starts, what will not fit
        _check_sizes(sweep, engine)
    outcome = run_sweep(sweep, function, engine=engine, figures=not args.no_figures)
    record = _outcome_record(outcome)
    if args.json:
        print_json(record)
    else:
        print(_format(record))
    if not outcome.n_failed:
        return 0
    types = {failure["error"] for failure in record["failures"]}
    print(
        f"foilfsi: {outcome.n_failed} of {len(outcome.cases)} cases failed (records in {args.out}/cases/); "
        "run the same command again to retry them",
        file=sys.stderr,
    )
    return 3 if types == {"foiltools.errors.ConvergenceError"} else 1
