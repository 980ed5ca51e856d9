"""``foilfsi convergence {section,fem3d,bem}``: mesh convergence studies with observed order and GCI.

Each study is a module of `foilfsi.studies` (``section_convergence``, ``fem3d_convergence``,
``bem_convergence``) with ``run_convergence(case, out_dir) -> dict``, which writes a PNG plot and a JSON
file into ``out_dir`` and returns the record, and ``recording_layout(record)``. This command then
writes the study's rerun recording, ``<study>_convergence.rrd`` (`write_recording`: each quantity's
difference to its extrapolated or finest value in %, and its GCI, against the mesh size, in groups of
comparable quantities, and markdown tables).
"""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path
from typing import Any

from foilfsi.commands.common import add_case_argument, print_json

__all__ = ["register", "run", "write_recording"]

_STUDIES = {
    "section": "foilfsi.studies.section_convergence",
    "fem3d": "foilfsi.studies.fem3d_convergence",
    "bem": "foilfsi.studies.bem_convergence",
}


def register(subparsers: Any) -> None:
    """Add ``convergence``."""
    parser = subparsers.add_parser("convergence", help="mesh convergence study (observed order, GCI)")
    parser.add_argument("study", choices=sorted(_STUDIES), help="which model to refine")
    add_case_argument(parser)
    parser.add_argument("--out", default="convergence", metavar="DIR", help="output directory (default: convergence)")
    parser.add_argument("--json", action="store_true", help="print the study as one JSON object")
    parser.set_defaults(run=run)


def write_recording(study_name: str, setup: Any, record: dict[str, Any], out: Path) -> Any:
    """Write ``out/<study>_convergence.rrd`` of a study record; returns the `foilfsi.recording.RecordingFile`."""
    from foilfsi.provenance import case_record, software_versions
    from foilfsi.recording import record_convergence

    study = importlib.import_module(_STUDIES[study_name])
    return record_convergence(
        {"study": study_name, **record},
        Path(out) / f"{study_name}_convergence.rrd",
        layout=study.recording_layout(record),
        recording_id=f"convergence-{study_name}-{setup.name}",
        properties={"case": case_record(setup.case), "versions": software_versions()},
    )


def _check_sizes(name: str, setup: Any, study: Any) -> None:
    """Refuse, before the first level, a study whose finest level would not fit (`foilfsi.sizes`)."""
    from coupling.interfaces import StructuralModelKind
    from fem3d.settings import MeshLevel
    from foilfsi.sizes import check_run, check_section_levels

    if name == "section":
        check_section_levels(setup, [setup.section_mesh.refined(factor) for factor in study.DEFAULT_FACTORS])
    elif name == "fem3d":
        check_run(setup, models=[(StructuralModelKind.FOIL3D, level) for level in MeshLevel])
    else:
        for level_setup in study.levels_of(setup):
            check_run(level_setup, flow=level_setup.bem.free_surface)


def run(args: argparse.Namespace) -> int:
    """Run the study."""
    from foilfsi.setup import load_setup
    from foiltools.files import claimed_directory

    setup = load_setup(args.case)
    study = importlib.import_module(_STUDIES[args.study])
    _check_sizes(args.study, setup, study)
    with claimed_directory(args.out) as out:
        record = study.run_convergence(setup, out)
        write_recording(args.study, setup, record, out)
    if args.json:
        print_json(record)
    else:
        print(study.format_convergence(record))
    return 0
