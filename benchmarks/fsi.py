"""FSI benchmark: one coupled case per structural model, their cost ratio, and the bend-twist ratio.

    python -m benchmarks.fsi [--quick]

Both models run the seed paper's validation case (U = 0.8 m/s, h/c = 2.76, alpha = 4 deg) on the
default meshes (the 3D model on the case's default level; ``--quick``: the coarse level), in the same
process after one untimed warm-up BEM solve, so ``time_3d_over_1d`` compares like with like. Without ``--quick`` both models also sweep
alpha = -4, 0, 4 deg and the bend-twist ratio at 1.19 m is reported against the paper's Table 4
(31.6 deg/m for Abaqus 3D, 35.2 deg/m for Abaqus 1D, 24.7 deg/m measured), with the 1D model also
run with the paper's K45 x 0.74 correction.
"""

from __future__ import annotations

import sys

from benchmarks.common import BenchmarkReport, parse_arguments, timed


def main(argv: list[str] | None = None) -> dict:
    """Run the benchmark and print the JSON contract as the last line."""
    arguments = parse_arguments(__doc__.splitlines()[0], argv)
    from coupling.interfaces import StructuralModelKind
    from fem3d.settings import MeshLevel
    from foilfsi.runs import alpha_sweep, prepared_fluid, run_fsi
    from foilfsi.setup import load_setup
    from hydrofoil.reference_data import PAPER_BEND_TWIST_CORRECTION, PAPER_BEND_TWIST_RATIOS

    setup = load_setup("ifremer-naca0015")
    case = setup.case
    conditions = case.conditions
    condition = conditions.condition(
        case.foil.chord, conditions.validation_speed, 4.0, conditions.validation_depth_ratio
    )
    level = MeshLevel.COARSE if arguments.quick else setup.fem3d.level
    report = BenchmarkReport("fsi")
    # One untimed BEM solve first: loading the compiled kernels and the first imports would otherwise
    # be charged to whichever model runs first.
    with timed(report.time_s, "warm_up"):
        warm = prepared_fluid(setup, condition)
        warm.solve(warm.reference_vertices)
    results = {}
    for kind in StructuralModelKind:
        with timed(report.time_s, f"fsi_{kind.value}"):
            result = run_fsi(setup, kind, condition, level=level, archimede=False)
        results[kind] = result
        relative = result.relative
        print(
            f"{kind.value}: {result.iterations} iterations, station {relative.vertical_displacement * 1e3:.3f} mm, "
            f"{relative.twist_deg:.4f} deg, C_L {result.cl:.4f}, {report.time_s[f'fsi_{kind.value}']:.1f} s",
            file=sys.stderr,
        )
        report.add_case(f"iterations_{kind.value}", float(result.iterations), None, "iterations")
        report.add_case(f"cl_{kind.value}", result.cl, None, "")
        report.add_case(f"station_displacement_{kind.value}", relative.vertical_displacement, None, "m")
        report.add_case(f"station_twist_{kind.value}", relative.twist_deg, None, "deg")
        for key in ("coupling_structure", "coupling_fluid", "coupling_deform", "coupling_initial_fluid"):
            report.time_s[f"{key}_{kind.value}"] = float(result.time_s.get(key, 0.0))
    one, three = results[StructuralModelKind.BEAM], results[StructuralModelKind.FOIL3D]
    report.ratios["time_3d_over_1d"] = report.time_s["fsi_3d"] / report.time_s["fsi_1d"]
    report.ratios["structure_time_3d_over_1d"] = (
        report.time_s["coupling_structure_3d"] + report.time_s["coupling_deform_3d"]
    ) / max(report.time_s["coupling_structure_1d"] + report.time_s["coupling_deform_1d"], 1e-12)
    report.add_case(
        "station_displacement_1d_vs_3d",
        one.relative.vertical_displacement,
        three.relative.vertical_displacement,
        "m",
    )
    report.add_case("station_twist_1d_vs_3d", one.relative.twist_deg, three.relative.twist_deg, "deg")
    report.add_case("cl_1d_vs_3d", one.cl, three.cl, "")
    if not arguments.quick:
        alphas = (-4.0, 0.0, 4.0)
        sweeps = {
            "3d": (
                alpha_sweep(setup, StructuralModelKind.FOIL3D, alphas, level=level),
                PAPER_BEND_TWIST_RATIOS["abaqus_3d"],
            ),
            "1d": (alpha_sweep(setup, StructuralModelKind.BEAM, alphas), PAPER_BEND_TWIST_RATIOS["abaqus_1d"]),
            "1d_k45_0.74": (
                alpha_sweep(setup, StructuralModelKind.BEAM, alphas, k45_scale=PAPER_BEND_TWIST_CORRECTION),
                PAPER_BEND_TWIST_RATIOS["experiment"],
            ),
        }
        for name, (sweep, reference) in sweeps.items():
            report.add_case(f"bend_twist_ratio_{name}", sweep.bend_twist_ratio(), reference, "deg/m")
            report.add_case(f"zero_lift_angle_{name}", sweep.zero_lift_angle_deg(), None, "deg")
    report.extra["level_3d"] = level.value
    return report.emit()


if __name__ == "__main__":
    main()
