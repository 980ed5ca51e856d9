"""Panel-method speed and the lift of the foil against depth: ``python -m benchmarks.bem [--quick]``.

1. Speed, on the default problem (the seed paper's 100 x 24 foil with caps and 140 x 28 free-surface
   panels, Neumann-Kelvin, validation condition at alpha = 4 deg): a cold solve (free-surface
   self-influence, assembly, LU, pressure Kutta) and a re-solve after a small deformation (tip bent up
   by 1 % of the span, 0.3 deg nose-up twist at the tip: an FSI iteration), each as a ratio to one dense
   float64 LU factorization (scipy.linalg.lu_factor) of a matrix of the same size, timed in the same
   run (the mean of one timing before and one after). Targets: cold <= 1.5, re-solve <= 0.2.
2. CL against h/c at alpha = 4 deg for 0.8 and 1.2 m/s: Neumann-Kelvin with the rigid-lid (Fr -> 0)
   and phi = 0 (Fr -> infinity) image limits at each depth; a PNG figure and the numbers, with a flag
   per point telling whether it lies between its two limits.
3. Cross-checks against an independent Morino implementation (a separate prototype panel code):
   CL in infinite fluid and both image limits at h/c = 0.5, 1 and 2.76 (100 x 24 panels).

The last line of stdout is the benchmark JSON contract of CONTRIBUTING.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
import warnings
from pathlib import Path

import numpy as np

from bem.settings import FreeSurfaceModel
from benchmarks.common import BenchmarkReport
from foilfsi.runs import flow_problem
from foilfsi.setup import load_setup
from foiltools.files import atomic_path, ensure_writable_directory, write_json_atomically
from hydrofoil import FlowCondition

DEPTH_RATIOS = (0.5, 0.75, 1.0, 1.5, 2.76)
SPEEDS = (0.8, 1.2)
# The independent Morino code (100 x 24 panels, alpha = 4 deg): h/c -> (rigid lid, phi = 0); CL_inf = 0.315.
NOTES_LIMITS = {0.5: (0.472, 0.223), 1.0: (0.366, 0.275), 2.76: (0.325, 0.306)}
NOTES_CL_INFINITE = 0.315


def _arguments(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarse meshes and fewer depths")
    parser.add_argument("--out", default="results/bem", metavar="DIR", help="figure and JSON (default results/bem)")
    return parser.parse_args(argv)


def _lu_time(size: int) -> float:
    import scipy.linalg

    matrix = np.random.default_rng(0).standard_normal((size, size))
    start = time.perf_counter()
    scipy.linalg.lu_factor(matrix, overwrite_a=True, check_finite=False)
    return time.perf_counter() - start


def _warm_up(setup) -> None:
    """Compile (or load from the numba cache) every kernel on a tiny problem, outside the timings."""
    from bem import FlowSolver, bent_and_twisted_vertices

    small = setup.replaced(
        bem=dataclasses.replace(setup.bem, chordwise_panels=8, spanwise_panels=2),
        free_surface=dataclasses.replace(setup.free_surface, streamwise_panels=8, spanwise_panels=2),
    )
    problem = flow_problem(small, FlowCondition(0.8, 4.0, 0.5), warn=False)
    solver = FlowSolver(problem)
    solver.solve()
    solver.solve(bent_and_twisted_vertices(problem, 0.01, 0.3))


def speed_benchmark(setup, report: BenchmarkReport) -> dict:
    from bem import FlowSolver, bent_and_twisted_vertices

    problem = flow_problem(setup)
    size = problem.body.n_panels + problem.free_surface_grid.mesh.n_panels
    lu_before = _lu_time(size)
    solver = FlowSolver(problem)
    start = time.perf_counter()
    cold = solver.solve()
    cold_time = time.perf_counter() - start
    start = time.perf_counter()
    warm = solver.solve(bent_and_twisted_vertices(problem, 0.01, 0.3))
    warm_time = time.perf_counter() - start
    lu_after = _lu_time(size)
    lu = 0.5 * (lu_before + lu_after)
    report.ratios["cold_solve_over_lu"] = cold_time / lu
    report.ratios["resolve_over_lu"] = warm_time / lu
    report.time_s.update(
        {
            "lu_float64_before": lu_before,
            "lu_float64_after": lu_after,
            "cold_solve": cold_time,
            "resolve": warm_time,
            **{f"cold_phase_{k}": v for k, v in cold.info.time_s.items()},
            **{f"resolve_phase_{k}": v for k, v in warm.info.time_s.items()},
        }
    )
    return {
        "matrix_size": size,
        "foil_panels": problem.body.n_panels,
        "free_surface_panels": problem.free_surface_grid.mesh.n_panels,
        "cl_cold": cold.cl,
        "cl_resolved": warm.cl,
        "resolve_gmres_iterations": warm.info.gmres_iterations,
        "resolve_kutta_iterations": warm.info.kutta_iterations,
        "resolve_factorised": warm.info.factorized,
        "targets": {"cold_solve_over_lu": 1.5, "resolve_over_lu": 0.2},
    }


def depth_study(setup, depth_ratios, report: BenchmarkReport) -> dict:
    from bem import FlowSolver, free_surface_influence

    chord = setup.case.foil.chord
    rows = []
    influence = None
    infinite = FlowSolver(flow_problem(setup, FlowCondition(0.8, 4.0, 1.0), free_surface=FreeSurfaceModel.NONE)).solve()
    for speed in SPEEDS:
        for depth_ratio in depth_ratios:
            condition = FlowCondition(speed, 4.0, depth_ratio * chord)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                problem = flow_problem(setup, condition, free_surface=FreeSurfaceModel.NEUMANN_KELVIN)
            if influence is None:  # the grid depends on neither depth nor speed: computed once
                influence = free_surface_influence(
                    problem.free_surface_grid, problem.settings.kernels, problem.settings.far_field_factor
                )
            start = time.perf_counter()
            wave = FlowSolver(problem, free_surface_influence=influence).solve()
            elapsed = time.perf_counter() - start
            limits = {
                model: FlowSolver(flow_problem(setup, condition, free_surface=model)).solve().cl
                for model in (FreeSurfaceModel.RIGID_LID, FreeSurfaceModel.ZERO_POTENTIAL)
            }
            rigid, zero = limits[FreeSurfaceModel.RIGID_LID], limits[FreeSurfaceModel.ZERO_POTENTIAL]
            rows.append(
                {
                    "speed_m_s": speed,
                    "depth_ratio": depth_ratio,
                    "froude_depth": condition.froude_depth(setup.case.water.gravity),
                    "cl": wave.cl,
                    "cl_wake": wave.cl_wake,
                    "cl_rigid_lid": rigid,
                    "cl_zero_potential": zero,
                    "between_limits": bool(min(rigid, zero) <= wave.cl <= max(rigid, zero)),
                    "max_elevation_m": float(np.max(np.abs(wave.free_surface_elevation))),
                    "time_s": elapsed,
                }
            )
            if speed == SPEEDS[0] and depth_ratio in NOTES_LIMITS:
                expected_rigid, expected_zero = NOTES_LIMITS[depth_ratio]
                report.add_case(f"cl_rigid_lid_h_c_{depth_ratio:g}", rigid, expected_rigid, "-")
                report.add_case(f"cl_zero_potential_h_c_{depth_ratio:g}", zero, expected_zero, "-")
    report.add_case("cl_infinite_fluid", infinite.cl, NOTES_CL_INFINITE, "-")
    report.add_case("cl_alpha_infinite_per_rad", infinite.cl / math.radians(4.0), 4.51, "1/rad")
    return {"rows": rows, "cl_infinite": infinite.cl, "cl_wake_infinite": infinite.cl_wake}


def _plot(study: dict, path: Path, title: str) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(7.5, 5))
    FigureCanvasAgg(figure)
    axes = figure.subplots()
    first = [row for row in study["rows"] if row["speed_m_s"] == SPEEDS[0]]
    depth = [row["depth_ratio"] for row in first]  # the image limits do not depend on the speed
    axes.plot(depth, [row["cl_rigid_lid"] for row in first], "^--", color="0.4", label="rigid lid (Fr -> 0)")
    axes.plot(depth, [row["cl_zero_potential"] for row in first], "v:", color="0.4", label="phi = 0 (Fr -> inf)")
    for speed, colour in zip(SPEEDS, ("tab:blue", "tab:red"), strict=True):
        rows = [row for row in study["rows"] if row["speed_m_s"] == speed]
        label = f"Neumann-Kelvin, {speed:g} m/s"
        axes.plot([row["depth_ratio"] for row in rows], [row["cl"] for row in rows], "o-", color=colour, label=label)
    axes.axhline(study["cl_infinite"], color="k", linewidth=0.8, label="infinite fluid")
    axes.set_xlabel("h / c")
    axes.set_ylabel("CL (pressure integration)")
    axes.set_title(title, fontsize=9)
    axes.legend(fontsize=8)
    figure.tight_layout()
    with atomic_path(path) as temporary:
        figure.savefig(temporary, format="png", dpi=120)


def main(argv: list[str] | None = None) -> dict:
    args = _arguments(argv)
    out = ensure_writable_directory(args.out)
    setup = load_setup()
    depth_ratios = DEPTH_RATIOS
    if args.quick:
        setup = setup.replaced(
            bem=dataclasses.replace(setup.bem, chordwise_panels=40, spanwise_panels=10),
            free_surface=dataclasses.replace(setup.free_surface, streamwise_panels=70, spanwise_panels=14),
        )
        depth_ratios = (0.5, 1.0, 2.76)
    report = BenchmarkReport("bem")
    _warm_up(setup)
    speed = speed_benchmark(setup, report)
    print(
        f"default problem: {speed['matrix_size']} unknowns; cold {report.time_s['cold_solve']:.2f} s "
        f"({report.ratios['cold_solve_over_lu']:.2f} x LU), re-solve {report.time_s['resolve']:.2f} s "
        f"({report.ratios['resolve_over_lu']:.2f} x LU, {speed['resolve_gmres_iterations']} GMRES iterations); "
        f"LU {report.time_s['lu_float64_before']:.2f} / {report.time_s['lu_float64_after']:.2f} s"
    )
    start = time.perf_counter()
    study = depth_study(setup, depth_ratios, report)
    report.time_s["depth_study"] = time.perf_counter() - start
    print("  U (m/s)   h/c    Fr_h    CL(NK)   CL(lid)  CL(phi=0)  between")
    for row in study["rows"]:
        print(
            f"  {row['speed_m_s']:5.2f}  {row['depth_ratio']:6.2f}  {row['froude_depth']:5.2f}  {row['cl']:8.4f} "
            f"{row['cl_rigid_lid']:8.4f}  {row['cl_zero_potential']:8.4f}   {row['between_limits']}"
        )
    figure = out / "bem-cl-depth.png"
    title = (
        f"{setup.name}: CL vs h/c at alpha = 4 deg ({setup.bem.chordwise_panels} x {setup.bem.spanwise_panels} foil, "
        f"{setup.free_surface.streamwise_panels} x {setup.free_surface.spanwise_panels} free surface)"
    )
    _plot(study, figure, title)
    between = sum(row["between_limits"] for row in study["rows"])
    report.extra.update(
        {
            "quick": args.quick,
            "speed": speed,
            "cl_depth": study["rows"],
            "points_between_limits": f"{between} of {len(study['rows'])}",
            "figure": str(figure),
        }
    )
    write_json_atomically(out / "bem-benchmark.json", report.as_dict())
    return report.emit()


if __name__ == "__main__":
    main()
