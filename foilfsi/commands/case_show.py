"""``foilfsi case show``: the foil's section, mass, buoyancy, skin stiffness and test conditions."""

from __future__ import annotations

import argparse
from typing import Any

from foilfsi.commands.common import add_case_argument, print_json

__all__ = ["case_report", "register"]


def register(subparsers: Any) -> None:
    """Add ``case show``."""
    case_parser = subparsers.add_parser("case", help="inspect a case file")
    case_commands = case_parser.add_subparsers(dest="case_command", metavar="ACTION", parser_class=type(case_parser))
    show = case_commands.add_parser("show", help="section, mass, buoyancy, skin ABD and Froude numbers")
    add_case_argument(show)
    show.add_argument("--json", action="store_true", help="print one JSON object")
    show.set_defaults(run=run)


def case_report(case: Any) -> dict[str, Any]:
    """The ``case show`` record (keys of docs/cli.md plus extras)."""
    from hydrofoil import laminate_stiffness, net_upward_force, section_summary

    summary = section_summary(case)
    laminate = case.skin.regions[0].laminate
    stiffness = laminate_stiffness(laminate)
    chord = case.foil.chord
    conditions = []
    for speed in case.conditions.speeds:
        for depth_ratio in case.conditions.depth_ratios:
            condition = case.conditions.condition(chord, speed, 0.0, depth_ratio)
            conditions.append(
                {
                    "speed_m_s": speed,
                    "depth_ratio": depth_ratio,
                    "depth_m": condition.depth,
                    "froude_chord": condition.froude_chord(chord, case.water.gravity),
                    "froude_depth": condition.froude_depth(case.water.gravity),
                    "reynolds_chord": speed * chord / case.water.kinematic_viscosity,
                }
            )
    return {
        "case": case.name,
        "source": case.source,
        "chord_m": chord,
        "span_m": case.foil.span,
        "section_area_m2": summary.area,
        "perimeter_m": summary.perimeter,
        "skin_area_m2": summary.skin_area,
        "mass_per_length_kg_m": summary.mass_per_length,
        "weight_per_length_n_m": summary.weight_per_length,
        "buoyancy_per_length_n_m": summary.buoyancy_per_length,
        "net_upward_per_length_n_m": summary.net_upward_per_length,
        "net_upward_force_n": net_upward_force(case),
        "skin_laminate": laminate.name,
        "skin_thickness_m": laminate.thickness,
        "skin_abd_frame": "upper skin: axis 1 = span (+y), axis 2 = -x (toward the leading edge), "
        "axis 3 = +z; about the laminate mid-plane",
        "skin_abd": {"A": stiffness.a, "B": stiffness.b, "D": stiffness.d},
        "angle_reference": case.skin.angle_reference.value,
        "station_y_m": case.station_y,
        "conditions": conditions,
    }


def _format(report: dict[str, Any]) -> str:
    def matrix(name: str, values: Any, unit: str) -> list[str]:
        rows = [f"  {name} ({unit}):"]
        rows += ["    " + "  ".join(f"{v:12.5g}" for v in row) for row in values]
        return rows

    lines = [
        f"case {report['case']}  ({report['source']})",
        f"  chord {report['chord_m']:.4g} m, span {report['span_m']:.4g} m, station y = {report['station_y_m']:.4g} m",
        f"  section area        {report['section_area_m2']:.5e} m^2   (skin {report['skin_area_m2']:.4e} m^2)",
        f"  mass per length     {report['mass_per_length_kg_m']:.5g} kg/m  (weight {report['weight_per_length_n_m']:.5g} N/m)",
        f"  buoyancy per length {report['buoyancy_per_length_n_m']:.5g} N/m",
        f"  net upward force    {report['net_upward_force_n']:.5g} N over the span (the foil is "
        f"{'lighter' if report['net_upward_force_n'] > 0 else 'heavier'} than water)",
        f"  skin '{report['skin_laminate']}', {report['skin_thickness_m'] * 1e3:.4g} mm, angles in "
        f"{report['angle_reference']} ({report['skin_abd_frame']})",
    ]
    lines += matrix("A", report["skin_abd"]["A"], "N/m")
    lines += matrix("B", report["skin_abd"]["B"], "N")
    lines += matrix("D", report["skin_abd"]["D"], "N m")
    lines.append("  conditions:   U (m/s)    h/c    h (m)   Fr_c    Fr_h    Re_c")
    for c in report["conditions"]:
        lines.append(
            f"               {c['speed_m_s']:6.3g}  {c['depth_ratio']:6.3g}  {c['depth_m']:6.3g}  "
            f"{c['froude_chord']:6.3f}  {c['froude_depth']:6.3f}  {c['reynolds_chord']:.3g}"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Load the case and print its report."""
    from foilfsi.setup import load_setup

    report = case_report(load_setup(args.case).case)  # the whole file is validated, settings included
    if args.json:
        print_json(report)
    else:
        print(_format(report))
    return 0
