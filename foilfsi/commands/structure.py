"""``foilfsi structure``: one structural model (1D beam or 3D FE) under a named load case.

The model comes from `foilfsi.structural_models.family`: it is built from the case setup and solved
under the load, and its `StructureResult` is printed, the record of docs/cli.md
(``{"model", "load", "station": {"y_m", "vertical_displacement_m", "twist_deg", ...}, "tip":
{"displacement_m": [ux, uy, uz], "twist_deg", ...}, "n_dofs", "time_s", ...}``); the beam adds its
bend-twist ratio from two tip forces.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

from foilfsi.commands.common import MODEL_WORDS, add_case_argument, print_json

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    """Add ``structure``."""
    parser = subparsers.add_parser("structure", help="structural response of the 1D or 3D model to a named load")
    parser.add_argument("--model", required=True, choices=MODEL_WORDS, help="1d equivalent beam or 3d FE")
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
    from coupling.interfaces import StructuralModelKind
    from fem3d.settings import MeshLevel
    from foilfsi.setup import load_setup
    from foilfsi.sizes import check_run
    from foilfsi.structural_models import family
    from foiltools.files import check_writable_file
    from hydrofoil import parse_load

    load = parse_load(args.load)
    setup = load_setup(args.case)
    kind = StructuralModelKind(args.model)
    level = MeshLevel(args.mesh) if args.mesh else setup.fem3d.level
    if args.vtu is not None:
        check_writable_file(args.vtu, "--vtu")
    check_run(setup, models=[(kind, level)])
    models = family(kind)
    start = time.perf_counter()
    built = models.build(setup, level)
    result, _ = models.structure_result(setup, built, load, vtu=args.vtu, bend_twist=True)
    report = result.as_record()
    report["time_s"]["total"] = time.perf_counter() - start  # the whole run, from scratch
    if args.json:
        print_json(report)
    else:
        print(_format(report))
    return 0
