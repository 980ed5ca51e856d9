"""``foilfsi section``: 6x6 Timoshenko stiffness, centers and mass of the case's section.

Without ``--convergence`` it analyses the root section with the case's ``[mesh.section]`` settings and
reports the stiffness about the shear center with the case's bend-twist factor ``[beam] k45_scale``
applied (the keys of docs/cli.md, plus extras). ``--convergence`` runs the mesh study of
`foilfsi.studies.section_convergence` and writes its JSON, PNG and rerun recording
(``section_convergence.rrd``, as ``foilfsi convergence section`` does) into ``--out``.
"""

from __future__ import annotations

import argparse
from typing import Any

from foilfsi.commands.common import add_case_argument, print_json

__all__ = ["register", "run", "section_report"]

ORDER = ["F1 = Fy (axial)", "F2 = Fx (chordwise shear)", "F3 = Fz (vertical shear)",
         "M1 = My (torsion, nose-up +)", "M2 = Mx (vertical bending)", "M3 = Mz (chordwise bending)"]  # fmt: skip


def register(subparsers: Any) -> None:
    """Add ``section``."""
    parser = subparsers.add_parser(
        "section", help="6x6 Timoshenko stiffness, shear/tension/mass centers of the section"
    )
    add_case_argument(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--convergence", action="store_true", help="mesh convergence study (levels, order, GCI, plot)")
    parser.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="write section.json (or the convergence JSON, PNG and recording) into DIR (default for --convergence: "
        "section-convergence)",
    )
    parser.set_defaults(run=run)


def section_report(setup: Any) -> dict[str, Any]:
    """The ``section`` record of docs/cli.md (stiffness and compliance about the shear center)."""
    from beam1d.section import analyze, bend_twist_corrected, section_from_case

    case = setup.case
    section = section_from_case(case)
    properties = analyze(section, setup.section_mesh)
    corrected = bend_twist_corrected(properties, setup.beam.k45_scale)
    center = corrected.shear_center
    mesh_info = properties.info["mesh"]
    return {
        "case": case.name,
        "station_y_m": 0.0,
        "order": ORDER,
        "reference_point": "shear center",
        "stiffness": corrected.stiffness_about(center),
        "compliance": corrected.compliance_about(center),
        "compliance_origin": corrected.compliance,
        "stiffness_uncorrected": properties.stiffness_about(center),
        "k45_scale": setup.beam.k45_scale,
        "shear_center_m": center,
        "tension_center_m": corrected.tension_center,
        "mass_center_m": corrected.mass_center,
        "mass_per_length_kg_m": corrected.mass_per_length,
        "mass_moments_kg_m": corrected.mass_moments,
        "area_m2": corrected.area,
        "angle_reference": case.skin.angle_reference.value,
        "core_modulus_pa": case.core.e1 if case.core is not None else None,
        "n_elements": corrected.n_elements,
        "n_nodes": properties.info["n_nodes"],
        "mesh": {
            "settings": mesh_info["settings"],
            "stations": mesh_info["stations"],
            "skin_sublayers": mesh_info["skin_sublayers"],
            "sharp_corners": mesh_info["sharp_corners"],
        },
        "time_s": properties.info["time_s"]["total"],
        "time_breakdown_s": properties.info["time_s"],
    }


def _format(report: dict[str, Any]) -> str:
    lines = [
        f"section of case {report['case']} at y = {report['station_y_m']:g} m "
        f"({report['n_elements']} elements, {report['time_s']:.3g} s; ply angles: {report['angle_reference']})",
        f"  stiffness about the shear center, order [F1, F2, F3, M1, M2, M3] (N, N m, N m^2), k45_scale = "
        f"{report['k45_scale']:g}:",
    ]
    lines += ["    " + "  ".join(f"{v:12.5g}" for v in row) for row in report["stiffness"]]
    sc, tc, mc = report["shear_center_m"], report["tension_center_m"], report["mass_center_m"]
    lines += [
        f"  shear center   (x, z) = ({sc[0] * 1e3:.5g}, {sc[1] * 1e3:.3g}) mm  (core E = {report['core_modulus_pa']} Pa)",
        f"  tension center (x, z) = ({tc[0] * 1e3:.5g}, {tc[1] * 1e3:.3g}) mm",
        f"  mass center    (x, z) = ({mc[0] * 1e3:.5g}, {mc[1] * 1e3:.3g}) mm, mass {report['mass_per_length_kg_m']:.5g} kg/m",
        f"  S45 = {report['compliance'][3][4]:.4g} 1/(N m^2): upward bending twists the foil "
        + ("nose-up" if report["compliance"][3][4] > 0 else "nose-down"),
    ]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Analyse (or run the convergence study) and print."""
    from foilfsi.setup import load_setup
    from foilfsi.sizes import check_section_levels
    from foiltools.files import claimed_directory, to_jsonable, write_json_atomically

    setup = load_setup(args.case)
    if args.convergence:
        from foilfsi.commands.convergence import write_recording
        from foilfsi.studies.section_convergence import DEFAULT_FACTORS, format_convergence, run_convergence

        check_section_levels(setup, [setup.section_mesh.refined(factor) for factor in DEFAULT_FACTORS])
        with claimed_directory(args.out or "section-convergence") as out:
            record = run_convergence(setup, out)
            write_recording("section", setup, record, out)
        print_json(record) if args.json else print(format_convergence(record))
        return 0
    check_section_levels(setup, [setup.section_mesh])
    if args.out is None:
        report = to_jsonable(section_report(setup))
    else:
        with claimed_directory(args.out) as out:
            report = to_jsonable(section_report(setup))
            write_json_atomically(out / "section.json", report)
    print_json(report) if args.json else print(_format(report))
    return 0
