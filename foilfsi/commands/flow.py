"""``foilfsi flow``: the steady panel-method flow around the rigid foil (no structure).

Defaults: the case's validation speed and depth ratio, alpha = 4 deg, the case's free-surface model
(Neumann-Kelvin for the embedded case). ``--json`` prints the record of docs/cli.md (cl, cl_wake,
cd_induced, force_n, moment_nm, n_panels, time_s, plus extras); ``--vtu`` writes foil, wake and free
surface for ParaView.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from typing import Any

from foilfsi.commands.common import add_case_argument, print_json

__all__ = ["register", "run"]

_MODELS = ("neumann-kelvin", "rigid-lid", "zero-potential", "none")


def register(subparsers: Any) -> None:
    """Add ``flow``."""
    parser = subparsers.add_parser("flow", help="panel-method flow around the rigid foil (lift, pressures, waves)")
    add_case_argument(parser)
    parser.add_argument("--alpha", type=float, default=None, metavar="DEG", help="angle of attack, deg (default 4)")
    parser.add_argument(
        "--speed", type=float, default=None, metavar="M_S", help="free-stream speed (default: validation)"
    )
    parser.add_argument(
        "--depth-ratio",
        type=float,
        default=None,
        metavar="H_C",
        help="mid-chord depth over chord (default: validation)",
    )
    surface = parser.add_mutually_exclusive_group()
    surface.add_argument("--no-free-surface", action="store_true", help="infinite fluid")
    surface.add_argument(
        "--free-surface",
        choices=_MODELS,
        default=None,
        help="free-surface model (default: the case's; rigid-lid / zero-potential are the Fr -> 0 / inf images)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--vtu", default=None, metavar="FILE", help="write foil, wake and free surface (.vtu)")
    parser.set_defaults(run=run)


def _format(record: dict[str, Any]) -> str:
    condition = record["condition"]
    force, moment = record["force_n"], record["moment_nm"]
    panels = record["n_panels"]
    lines = [
        f"flow around {record['case']}: U = {condition['speed_m_s']:g} m/s, alpha = {condition['alpha_deg']:g} deg, "
        f"h/c = {condition['depth_ratio']:.4g}, free surface: {record['free_surface']}",
        f"  CL = {record['cl']:.5f} (pressure), {record['cl_wake']:.5f} (wake circulation); "
        f"CD_i = {record['cd_induced']:.5f} (Trefftz), CD_p = {record['cd_pressure']:.5f} (pressure)",
        "  force  [{}] N".format(", ".join(f"{v:.5g}" for v in force)),
        "  moment [{}] N m about [{}] m".format(
            ", ".join(f"{v:.5g}" for v in moment), ", ".join(f"{v:.4g}" for v in record["moment_reference_m"])
        ),
        f"  panels: foil {panels['foil']}, wake {panels['wake']}, free surface {panels['free_surface']}; "
        f"max |eta| = {record['max_elevation_m'] * 1e3:.3g} mm",
        f"  Kutta ({record['kutta']['condition']}): {record['kutta']['iterations']} iterations, "
        f"max |dCp_TE| = {record['kutta']['max_pressure_jump']:.2g}",
        "  time: " + ", ".join(f"{k} {v:.3g} s" for k, v in record["time_s"].items()),
    ]
    if record.get("vtu"):
        lines.append(f"  wrote {record['vtu']}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Build the problem, solve, print (and write the VTU)."""
    from bem import FlowSolver, write_vtu
    from bem.settings import FreeSurfaceModel
    from foilfsi.runs import flow_problem
    from foilfsi.setup import load_setup
    from foilfsi.sizes import check_run
    from foiltools.errors import InputError
    from foiltools.files import check_writable_file

    start = time.perf_counter()
    setup = load_setup(args.case)
    case = setup.case
    conditions = case.conditions
    speed = conditions.validation_speed if args.speed is None else args.speed
    depth_ratio = conditions.validation_depth_ratio if args.depth_ratio is None else args.depth_ratio
    alpha = 4.0 if args.alpha is None else args.alpha
    if not depth_ratio > 0.0:
        raise InputError("--depth-ratio", f"expected h/c > 0, got {depth_ratio:g}")
    if not (speed > 0.0 and math.isfinite(speed)):
        raise InputError("--speed", f"expected a speed > 0 m/s, got {speed:g}")
    condition = conditions.condition(case.foil.chord, speed, alpha, depth_ratio)
    if args.no_free_surface:
        model = FreeSurfaceModel.NONE
    elif args.free_surface is not None:
        model = FreeSurfaceModel(args.free_surface)
    else:
        model = setup.bem.free_surface
    if args.vtu is not None:
        check_writable_file(args.vtu, "--vtu")
    check_run(setup, flow=model)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        problem = flow_problem(setup, condition, free_surface=model)
    for warning in caught:
        print(f"foilfsi: warning: {warning.message}", file=sys.stderr)
    mesh_time = time.perf_counter() - start
    result = FlowSolver(problem).solve()
    record = result.as_dict()
    record["time_s"] = {"mesh": mesh_time, **record["time_s"], "total": time.perf_counter() - start}
    if args.vtu is not None:
        try:
            record["vtu"] = str(write_vtu(args.vtu, result))
        except OSError as error:
            raise InputError("--vtu", f"cannot write {args.vtu!r} ({error.strerror or error})") from None
    if args.json:
        print_json(record)
    else:
        print(_format(record))
    return 0
