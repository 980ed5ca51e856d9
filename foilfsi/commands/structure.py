"""``foilfsi structure``: one structural model (1D beam or 3D FE) under a named load case.

The solvers live in `foilfsi.structure1d` (beam1d) and `foilfsi.structure3d` (fem3d); each provides
``solve_structure(case, load, *, mesh_level, vtu) -> dict`` returning the record of docs/cli.md:
``{"model", "load", "station": {"y_m", "vertical_displacement_m", "twist_deg"},
"tip": {"displacement_m": [ux, uy, uz], "twist_deg"}, "n_dofs", "time_s": {"mesh", "assemble", "solve",
"total"}}`` (extra keys welcome).
"""

from __future__ import annotations

import argparse
import importlib
from typing import Any

from foilfsi.commands.common import add_case_argument, print_json

__all__ = ["register", "run"]

_SOLVERS = {"1d": "foilfsi.structure1d", "3d": "foilfsi.structure3d"}


def register(subparsers: Any) -> None:
    """Add ``structure``."""
    parser = subparsers.add_parser("structure", help="structural response of the 1D or 3D model to a named load")
    parser.add_argument("--model", required=True, choices=sorted(_SOLVERS), help="1d equivalent beam or 3d FE")
    parser.add_argument(
        "--load",
        required=True,
        metavar="LOAD",
        help="reference | tip-force:FZ[@XC] (N, x/c) | tip-torque:MY (N m, nose-up positive)",
    )
    add_case_argument(parser)
    parser.add_argument("--mesh", choices=("coarse", "medium", "fine"), default=None, help="3D mesh level")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--vtu", default=None, metavar="FILE", help="write the deformed model for ParaView")
    parser.set_defaults(run=run)


def _format(report: dict[str, Any]) -> str:
    station, tip, times = report["station"], report["tip"], report["time_s"]
    lines = [
        f"{report['model']} model under '{report['load']}' ({report['n_dofs']} DOFs)",
        f"  station y = {station['y_m']:.4g} m: vertical displacement {station['vertical_displacement_m'] * 1e3:.5g} mm, "
        f"twist {station['twist_deg']:.5g} deg (nose-up positive)",
        "  tip: displacement [{}] mm, twist {:.5g} deg".format(
            ", ".join(f"{v * 1e3:.5g}" for v in tip["displacement_m"]), tip["twist_deg"]
        ),
        "  time: " + ", ".join(f"{k} {v:.3g} s" for k, v in times.items()),
    ]
    lines.extend(f"  {line}" for line in report.get("notes", []))
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Solve and print."""
    from fem3d.settings import MeshLevel
    from foilfsi.setup import load_setup
    from foilfsi.sizes import check_run
    from foiltools.files import check_writable_file
    from hydrofoil import parse_load

    load = parse_load(args.load)
    setup = load_setup(args.case)
    level = MeshLevel(args.mesh) if args.mesh else setup.fem3d.level
    if args.vtu is not None:
        check_writable_file(args.vtu, "--vtu")
    if args.model == "3d":
        check_run(setup, fem3d_levels=[level])
    else:
        check_run(setup, beam=True)
    solver = importlib.import_module(_SOLVERS[args.model])
    report = solver.solve_structure(setup, load, mesh_level=level, vtu=args.vtu)
    if args.json:
        print_json(report)
    else:
        print(_format(report))
    return 0
