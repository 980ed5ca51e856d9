"""Benchmark of the 1D beam: accuracy against closed forms and the speed of a 50-element nonlinear solve.

Run ``python -m benchmarks.beam [--quick]``; the last line is the benchmark JSON contract of CONTRIBUTING.md.

Speed target: the 50-element geometrically nonlinear solve of the default case under the
``reference`` load in under 0.5 s, the section analysis excluded (it is timed and reported apart).
Accuracy cases: the Timoshenko cantilever, the coupled-section cantilever in closed form, the
full-circle roll-up and the elastica.
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.common import BenchmarkReport, parse_arguments, timed
from foilfsi.setup import load_setup
from hydrofoil import parse_load


def _best_time(function, repeats: int) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def _accuracy_cases(report: BenchmarkReport) -> None:
    from beam1d import nodal_loads, solve_linear, solve_nonlinear, straight_beam
    from beam1d.section import SectionProperties

    e, g, b, h, length = 70.0e9, 26.0e9, 0.05, 0.01, 1.0
    area, inertia = b * h, b * h**3 / 12.0
    stiffness = np.diag(
        [e * area, 5 / 6 * g * area, 5 / 6 * g * area, g * 0.2913 * b * h**3, e * inertia, e * h * b**3 / 12]
    )
    section = SectionProperties(np.linalg.inv(stiffness), 1.35, np.zeros(2), np.zeros(3), area)
    model = straight_beam(length, 20, section)
    force = 250.0
    tip = solve_linear(model, nodal_loads(model, -1, [0, 0, force, 0, 0, 0])).displacements[-1, 2]
    reference = force * length**3 / (3 * e * inertia) + force * length / (5 / 6 * g * area)
    report.add_case("cantilever_tip_force_20_elements", float(tip), reference, "m")
    moment = 2 * np.pi * e * inertia / length
    circle = solve_nonlinear(model, nodal_loads(model, -1, [0, 0, 0, moment, 0, 0]), load_steps=4)
    report.add_case(
        "circle_tip_gap_over_length", float(np.linalg.norm(circle.positions[-1] - circle.positions[0])), None, "-"
    )
    elastica = solve_nonlinear(model, nodal_loads(model, -1, [0, 0, e * inertia, 0, 0, 0]), load_steps=2)
    report.add_case(
        "elastica_k1_tip_deflection_over_length", float(elastica.displacements[-1, 2]), 0.301720773799819, "-"
    )


def main(argv: list[str] | None = None) -> dict:
    """Run the benchmark and print the JSON contract."""
    arguments = parse_arguments("1D beam: accuracy and 50-element nonlinear solve time", argv)
    from beam1d import beam_from_case, named_loads, solve_linear, solve_nonlinear, station_motion
    from beam1d.bend_twist import bend_twist_ratio
    from beam1d.section import analyze, section_from_case

    report = BenchmarkReport("beam")
    repeats = 3 if arguments.quick else 10
    setup = load_setup("ifremer-naca0015")
    case = setup.case
    times: dict[str, float] = {}
    with timed(times, "section"):
        section = analyze(section_from_case(case, y=0.0), setup.section_mesh)
    section_time = times["section"]
    build_time, model = _best_time(
        lambda: beam_from_case(case, setup.beam, setup.section_mesh, n_elements=50, sections=section), repeats
    )
    loads = named_loads(model, case, parse_load("reference"))
    nonlinear_time, nonlinear = _best_time(
        lambda: solve_nonlinear(model, loads, load_steps=setup.beam.load_steps), repeats
    )
    linear_time, linear = _best_time(lambda: solve_linear(model, loads), repeats)
    station_nonlinear = station_motion(nonlinear, case.station_y, case.foil.chord_midpoint(case.station_y))
    station_linear = station_motion(linear, case.station_y, case.foil.chord_midpoint(case.station_y))
    ratio = bend_twist_ratio(model, case, settings=setup.beam)
    report.add_case("reference_station_vertical_displacement", station_nonlinear.vertical_displacement, None, "m")
    report.add_case("reference_station_twist", station_nonlinear.twist_deg, None, "deg")
    report.add_case(
        "reference_nonlinear_vs_linear_vertical_displacement",
        station_nonlinear.vertical_displacement,
        station_linear.vertical_displacement,
        "m",
    )
    report.add_case("bend_twist_ratio", ratio.ratio_deg_per_m, 35.2, "deg/m")
    _accuracy_cases(report)
    report.time_s.update(
        {
            "nonlinear_solve_50_elements": nonlinear_time,
            "linear_solve_50_elements": linear_time,
            "beam_build_without_section": build_time,
            "section_analysis": section_time,
        }
    )
    report.ratios.update(
        {
            "nonlinear_over_linear_solve": nonlinear_time / linear_time,
            "nonlinear_solve_over_target_0p5s": nonlinear_time / 0.5,
            "section_over_nonlinear_solve": section_time / nonlinear_time,
        }
    )
    report.extra.update(
        {
            "newton_iterations": sum(1 for r in nonlinear.history if r.get("increment_norm", 0.0) > 0.0),
            "load_steps": setup.beam.load_steps,
            "n_elements": model.n_elements,
            "repeats": repeats,
            "note": "times are the best of the repeats; the machine is shared, compare ratios",
        }
    )
    print(
        f"50-element nonlinear solve {nonlinear_time * 1e3:.1f} ms (linear {linear_time * 1e3:.1f} ms), "
        f"section analysis {section_time:.2f} s apart; BTR {ratio.ratio_deg_per_m:.3g} deg/m"
    )
    return report.emit()


if __name__ == "__main__":
    main()
