"""``foilfsi fsi``: the quasi-static FSI of the case with the 1D beam or the 3D foil (seed paper §3.4).

Prints the station response relative to the no-flow reference state (what the experiment measures),
the lift coefficient and the iteration history. ``--out DIR`` writes the result as ``fsi-<model>.json``
(atomically) and its rerun recording ``fsi-<model>.rrd`` (`foilfsi.recording.record_fsi`: histories on
the ``iteration`` timeline, the deformed structure, the panels' pressure and the free surface); when
the coupling does not converge it writes the history as ``fsi-<model>-history.json`` instead and the
command exits with code 3.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from foilfsi.commands.common import MODEL_WORDS, add_case_argument, print_json

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    """Add ``fsi``."""
    parser = subparsers.add_parser("fsi", help="coupled BEM / structure solution at one flow condition")
    parser.add_argument("--model", required=True, choices=MODEL_WORDS, help="1d equivalent beam or 3d FE")
    add_case_argument(parser)
    parser.add_argument(
        "--alpha", type=float, default=None, metavar="DEG", help="angle of attack (default: the case's largest)"
    )
    parser.add_argument("--speed", type=float, default=None, metavar="M_S", help="flow speed (default: validation)")
    parser.add_argument(
        "--depth-ratio",
        type=float,
        default=None,
        metavar="H_C",
        help="depth of mid-chord over chord (default: validation)",
    )
    parser.add_argument("--mesh", choices=("coarse", "medium", "fine"), default=None, help="3D mesh level")
    parser.add_argument(
        "--k45-scale", type=float, default=None, metavar="F", help="1D bend-twist correction (paper: 0.74)"
    )
    parser.add_argument("--no-archimede", action="store_true", help="skip the rigid buoyancy-shaped solve")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--out", default=None, metavar="DIR", help="write fsi-<model>.json (or the history) here")
    parser.set_defaults(run=run)


def _format(record: dict[str, Any]) -> str:
    relative, absolute, reference = record["relative"], record["absolute"], record["reference"]
    condition = record["condition"]
    lines = [
        f"{record['model']} FSI at U = {condition['speed_m_s']:g} m/s, alpha = {condition['alpha_deg']:g} deg, "
        f"h = {condition['depth_m']:.4g} m: converged in {record['iterations']} iterations",
        f"  station y = {relative['station']['y_m']:.4g} m, relative to the no-flow state: vertical displacement "
        f"{relative['station']['vertical_displacement_m'] * 1e3:.4g} mm, twist {relative['station']['twist_deg']:.4g} deg",
        f"  (absolute {absolute['station']['vertical_displacement_m'] * 1e3:.4g} mm, "
        f"{absolute['station']['twist_deg']:.4g} deg; reference state {reference['station']['vertical_displacement_m'] * 1e3:.4g} mm, "
        f"{reference['station']['twist_deg']:.4g} deg)",
        "  tip (relative): displacement [{}] mm, twist {:.4g} deg".format(
            ", ".join(f"{v * 1e3:.4g}" for v in relative["tip"]["displacement_m"]), relative["tip"]["twist_deg"]
        ),
        f"  C_L {record['cl']:.4f} (undeformed {record['initial_cl']:.4f}"
        + (f", Archimede shaped {record['archimede_cl']:.4f})" if record["archimede_cl"] is not None else ")"),
    ]
    if record["dominant_eigenvalue"] is not None:
        speed = record["divergence_speed_estimate_m_s"]
        lines.append(
            f"  dominant eigenvalue of the coupled iteration {record['dominant_eigenvalue']:.4f} (< 1: stable)"
            + (f"; linearised static divergence near {speed:.3g} m/s" if speed is not None else "")
        )
    lines.append("  iteration  |u_tip| (mm)   |F| (N)     eps_s      eps_f")
    lines.extend(
        f"  {item['iteration']:9d}  {item['tip_displacement_m'] * 1e3:11.5g}  {item['force_n']:9.5g}  "
        f"{item['eps_s']:9.3g}  {item['eps_f']:9.3g}"
        for item in record["history"]
    )
    lines.append(f"  time: {record['time_s']['total']:.3g} s")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Solve and report."""
    from foilfsi.setup import load_setup
    from foiltools.files import claimed_directory

    setup, condition, kind, level = _inputs(args, load_setup(args.case))
    if args.out is None:
        return _solve_and_report(args, setup, condition, kind, level, None)
    with claimed_directory(args.out) as out:
        return _solve_and_report(args, setup, condition, kind, level, out)


def _inputs(args: argparse.Namespace, setup: Any) -> tuple[Any, Any, Any, Any]:
    """The setup (with --k45-scale), the flow condition, the model and the mesh level, checked before any work."""
    import math

    from coupling.interfaces import StructuralModelKind
    from fem3d.settings import MeshLevel
    from foilfsi.sizes import check_run
    from foiltools.errors import InputError

    case = setup.case
    conditions = case.conditions
    alpha = max(conditions.alphas_deg) if args.alpha is None else args.alpha
    speed = conditions.validation_speed if args.speed is None else args.speed
    depth_ratio = conditions.validation_depth_ratio if args.depth_ratio is None else args.depth_ratio
    if not (depth_ratio > 0 and math.isfinite(depth_ratio)):
        raise InputError("--depth-ratio", f"expected h/c > 0, got {depth_ratio}")
    if not (speed > 0.0 and math.isfinite(speed)):
        raise InputError("--speed", f"expected a flow speed > 0 m/s, got {speed:g}")
    condition = conditions.condition(case.foil.chord, speed, alpha, depth_ratio)
    if args.k45_scale is not None:
        import dataclasses

        if not (0.0 <= args.k45_scale <= 2.0):
            raise InputError("--k45-scale", f"expected a factor in [0, 2], got {args.k45_scale}")
        setup = setup.replaced(beam=dataclasses.replace(setup.beam, k45_scale=args.k45_scale))
    kind = StructuralModelKind(args.model)
    level = MeshLevel(args.mesh) if args.mesh else None
    check_run(setup, models=[(kind, level)], flow=setup.bem.free_surface)
    return setup, condition, kind, level


def _solve_and_report(
    args: argparse.Namespace, setup: Any, condition: Any, kind: Any, level: Any, out: Path | None
) -> int:
    from foilfsi.observers import ObservedFluid, ObservedStructure
    from foilfsi.runs import prepared_fluid, prepared_structure, run_fsi
    from foiltools.errors import ConvergenceError
    from foiltools.files import write_json_atomically
    from foiltools.timing import Timer

    keep = out is not None  # keep what the recording needs: the fluid solves and the structural states
    timer = Timer()
    with timer("prepare_fluid"):
        fluid = ObservedFluid(prepared_fluid(setup, condition), keep=keep)
    structure = ObservedStructure(prepared_structure(setup, kind, fluid, level=level), keep=keep)

    def progress(record: Any) -> None:  # live, on stderr, so that --json output stays one object
        print(
            f"foilfsi fsi: iteration {record.iteration}: |u_tip| {record.tip_displacement_m * 1e3:.5g} mm, "
            f"|F| {record.force_n:.5g} N, eps_s {record.eps_s:.3g}, eps_f {record.eps_f:.3g}",
            file=sys.stderr,
        )

    try:
        result = run_fsi(
            setup,
            kind,
            condition,
            level=level,
            archimede=not args.no_archimede,
            on_iteration=progress,
            fluid=fluid,
            structure=structure,
        )
    except ConvergenceError as error:
        if out is not None:
            write_json_atomically(
                out / f"fsi-{kind.value}-history.json",
                {"model": kind.value, "converged": False, "message": str(error), "history": error.history},
            )
        raise
    record = result.as_dict()
    # run_fsi prepared nothing itself: account the preparation as it would have (prepare_* keys)
    extra = {**timer.times, **{f"prepare_{k}": v for k, v in structure.time_s.items()}}
    record["time_s"] = {**record["time_s"], **extra, "total": record["time_s"]["total"] + sum(extra.values())}
    if out is not None:
        from foilfsi.observers import coupled_run_fields
        from foilfsi.provenance import case_record, software_versions
        from foilfsi.recording import record_fsi

        write_json_atomically(out / f"fsi-{kind.value}.json", record)
        fields, _ = coupled_run_fields(setup, structure, fluid, result.iterations, level or setup.fem3d.level)
        record_fsi(
            result,
            out / f"fsi-{kind.value}.rrd",
            times=record["time_s"],
            recording_id=f"fsi-{kind.value}-{setup.name}",
            properties={
                "case": case_record(setup.case),
                "condition": record["condition"],
                "versions": software_versions(),
            },
            fields=fields,
        )
    if args.json:
        print_json(record)
    else:
        print(_format(record))
    return 0
