"""Shell elements: convergence on the obstacle course and the assembly speed of 100k cells.

``python -m benchmarks.shells [--quick]``.

Cases (value against reference, for Shell3 and Shell4 on n x n meshes): Scordelis-Lo roof (0.3024),
pinched hemisphere with an 18 deg hole (0.094), twisted beam with both unit tip loads (1.754e-3 and
5.424e-3), the laminated SS plates against the Navier series, the off-axis strip against the plate-beam
closed form, the default foil's skin alone under a tip force against the beam of its section analysis
(tip, measuring station and two inner stations). ``extra`` holds the convergence tables (with the observed order and Richardson
extrapolation of `foiltools.gci` where the sequence is monotone) and a drilling-factor sweep.

Timing: frames + ABD + element matrices + sparse assembly of about 100k cells (triangles and
quadrilaterals) of the foil laminate on a curved surface. Ratios: quadrilateral over triangle assembly
time per cell, and assembly over one sparse solve of the 32 x 32 Scordelis-Lo roof (same run).
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np

from beam1d.settings import BeamClamp
from benchmarks.common import BenchmarkReport, parse_arguments
from fem3d.shells import assemble_shell_stiffness, element_frames, shell_laminate_stiffness, solve_static
from fem3d.shells.closed_forms import (
    navier_angle_ply_ss2,
    navier_cross_ply_ss1,
    plate_beam_stiffness,
    plate_beam_tip_response,
)
from fem3d.shells.problems import (
    CellShape,
    ShellProblem,
    clamped_strip,
    pinched_hemisphere,
    scordelis_lo_roof,
    simply_supported_plate,
    solve_problem,
    structured_mesh,
    twisted_beam,
    twisted_beam_loads,
)
from foilfsi.setup import load_setup
from foiltools.gci import grid_convergence
from hydrofoil import Laminate, OrthotropicMaterial, Ply, laminate_stiffness, load_case


def _table(
    report: BenchmarkReport, name: str, sizes: list[int], values: list[float], reference: float, unit: str
) -> dict[str, Any]:
    for n, value in zip(sizes, values, strict=True):
        report.add_case(f"{name}_{n}", value, reference, unit)
    record: dict[str, Any] = {
        "n": sizes,
        "value": values,
        "reference": reference,
        "ratio": [v / reference for v in values],
    }
    if len(values) >= 3:
        study = grid_convergence(1.0 / np.asarray(sizes, dtype=float), values)
        record["observed_order"] = study.observed_order
        record["extrapolated"] = study.extrapolated
        record["gci_fine"] = study.gci_fine
    return record


def _twisted(problem: ShellProblem, drilling: float = 1.0) -> dict[str, float]:
    matrix = assemble_shell_stiffness(problem.mesh, problem.stiffness, problem.frames, drilling=drilling)
    values = {}
    for direction, load in twisted_beam_loads(problem).items():
        dofs, weights = problem.outputs[f"tip_u{direction}"]
        values[direction] = float(weights @ solve_static(matrix, load, problem.fixed_dofs)[dofs])
    return values


def obstacle_course(report: BenchmarkReport, quick: bool) -> dict[str, Any]:
    tables: dict[str, Any] = {}
    for shape in CellShape:
        sizes = [4, 8, 16] if quick else [4, 8, 16, 32]
        values = [abs(solve_problem(scordelis_lo_roof(n, shape)).outputs["uz_free_edge"]) for n in sizes]
        tables[f"scordelis_lo_{shape.value}"] = _table(
            report, f"scordelis_lo_{shape.value}", sizes, values, 0.3024, "m"
        )
        sizes = [8, 16, 32] if quick else [8, 16, 32, 64]
        values = [solve_problem(pinched_hemisphere(n, shape)).outputs["ux_A"] for n in sizes]
        tables[f"hemisphere_{shape.value}"] = _table(report, f"hemisphere_{shape.value}", sizes, values, 0.094, "m")
        meshes = [(12, 2), (24, 4)] if quick else [(12, 2), (24, 4), (48, 8)]
        runs = [_twisted(twisted_beam(a, b, shape)) for a, b in meshes]
        sizes = [a for a, _ in meshes]
        for direction, reference in (("y", 1.754e-3), ("z", 5.424e-3)):
            name = f"twisted_beam_load_{direction}_{shape.value}"
            tables[name] = _table(report, name, sizes, [run[direction] for run in runs], reference, "m")
    return tables


def laminated(report: BenchmarkReport) -> dict[str, Any]:
    e2 = 1.0e9
    ply = OrthotropicMaterial("reddy-25", 25 * e2, e2, e2, 0.25, 0.25, 0.25, 0.5 * e2, 0.5 * e2, 0.2 * e2, 1500.0)
    records: dict[str, Any] = {}
    for angles, angle_ply in (((0.0, 90.0), False), ((45.0, -45.0), True)):
        stack = Laminate(tuple(Ply(ply, 0.01 / len(angles), a) for a in angles))
        series = navier_angle_ply_ss2 if angle_ply else navier_cross_ply_ss1
        reference = series(laminate_stiffness(stack), 1.0, 1.0, 1.0)
        for shape in CellShape:
            name = f"ss_plate_{'_'.join(f'{a:g}' for a in angles)}_{shape.value}_16"
            value = solve_problem(simply_supported_plate(16, stack, 1.0, 1.0, shape, angle_ply)).outputs["uz_center"]
            report.add_case(name, value, reference, "m")
            records[name] = value / reference
    skin = load_case().laminates["skin"]
    for slenderness in (10, 20, 40):
        length = 0.05 * slenderness
        deflection, twist = plate_beam_tip_response(plate_beam_stiffness(laminate_stiffness(skin), 0.05), length, 1e-3)
        outputs = solve_problem(clamped_strip(4 * slenderness, 4, skin, length, 0.05, 1e-3)).outputs
        report.add_case(f"foil_skin_strip_L_over_b_{slenderness}_tip_uz", outputs["tip_uz"], deflection, "m")
        report.add_case(f"foil_skin_strip_L_over_b_{slenderness}_tip_twist", outputs["tip_twist"], twist, "rad")
    return records


def foil_skin_vs_beam(report: BenchmarkReport) -> dict[str, Any]:
    """The default foil's skin alone under tip-force:1@0.25 against the beam of its section analysis."""
    from beam1d import beam_from_case, named_loads, solve_linear, station_motion
    from beam1d.section import analyze, section_from_case
    from fem3d.shells import rigid_link, rigid_motion_fit
    from fem3d.shells.problems import foil_skin_mesh
    from hydrofoil import parse_load

    setup = load_setup()
    case = setup.case
    section = analyze(section_from_case(case, include_core=False), setup.section_mesh)
    # beam theory's free-warping clamp: the shell is held at both ends, the end compliance covers the root alone
    skin_only = case.replaced(core=None)
    free_warping = dataclasses.replace(setup.beam, clamp=BeamClamp.FREE_WARPING)
    model = beam_from_case(skin_only, free_warping, setup.section_mesh, sections=section, k45_scale=1.0)
    beam = solve_linear(model, named_loads(model, skin_only, parse_load("tip-force:1@0.25")))
    laminate = case.laminates["skin"]
    span = case.foil.span
    point = case.foil.section_to_global(span, np.array([[0.25 * case.foil.chord, 0.0]]))[0]
    records: dict[str, Any] = {}
    for shape in CellShape:
        skin = foil_skin_mesh(case, 48, 55, shape)
        frames = element_frames(skin.mesh)
        stiffness = shell_laminate_stiffness(laminate, frames, case.skin.angle_reference, 0.5 * laminate.thickness)
        link = rigid_link(skin.mesh, skin.rings[-1], point)
        matrix, load = link.reduce(assemble_shell_stiffness(skin.mesh, stiffness, frames), np.zeros(skin.mesh.n_dofs))
        load[link.master_dofs[2]] = 1.0
        root = (6 * skin.rings[0][:, None] + np.arange(6)).ravel()
        displacement = link.expand(solve_static(matrix, load, link.reduced_dofs(root)))
        rows = []
        for index in (
            len(skin.stations) * 2 // 5,
            len(skin.stations) * 3 // 5,
            round(case.station_y / span * 55),
            55,
        ):
            y = float(skin.stations[index])
            motion = rigid_motion_fit(skin.mesh, displacement, skin.rings[index], skin.ring_weights)
            reference = station_motion(beam, y, case.foil.chord_midpoint(y))
            deflection = float(motion.displacement_at(case.foil.chord_midpoint(y))[2])
            twist = float(motion.rotation[1])
            rows.append(
                {
                    "y_m": y,
                    "deflection_ratio": deflection / reference.vertical_displacement,
                    "twist_ratio": twist / reference.twist,
                }
            )
            if index in (55, round(case.station_y / span * 55)):
                label = "tip" if index == 55 else "station"
                report.add_case(
                    f"foil_skin_{shape.value}_{label}_deflection", deflection, reference.vertical_displacement, "m"
                )
                report.add_case(f"foil_skin_{shape.value}_{label}_twist", twist, reference.twist, "rad")
        records[shape.value] = rows
    return records


def drilling_sweep(quick: bool) -> dict[str, Any]:
    factors = [0.01, 0.1, 1.0, 10.0]
    sweep: dict[str, Any] = {"factor": factors}
    for shape in CellShape:
        rows = []
        for factor in factors:
            twisted = _twisted(twisted_beam(12, 2, shape), factor)
            rows.append(
                {
                    "scordelis_lo_16": abs(solve_problem(scordelis_lo_roof(16, shape), factor).outputs["uz_free_edge"])
                    / 0.3024,
                    "hemisphere_16": solve_problem(pinched_hemisphere(16, shape), factor).outputs["ux_A"] / 0.094,
                    "twisted_y_12x2": twisted["y"] / 1.754e-3,
                    "twisted_z_12x2": twisted["z"] / 5.424e-3,
                }
            )
        sweep[shape.value] = rows
        if quick:
            break
    return sweep


def assembly_speed(report: BenchmarkReport, quick: bool) -> None:
    skin = load_case().laminates["skin"]
    timings = {}
    for shape, n in ((CellShape.TRIANGLE, 224), (CellShape.QUADRILATERAL, 317)):
        if quick and shape is CellShape.QUADRILATERAL:
            continue

        def surface(s: np.ndarray, t: np.ndarray) -> np.ndarray:
            return np.column_stack([0.25 * s, 1.375 * t, 0.02 * np.sin(np.pi * s) * (1.0 + t)])

        mesh, _ = structured_mesh(n, n, surface, shape)
        start = time.perf_counter()
        frames = element_frames(mesh)
        stiffness = shell_laminate_stiffness(skin, frames, reference_offset=-0.5 * skin.thickness)
        matrix = assemble_shell_stiffness(mesh, stiffness, frames)
        elapsed = time.perf_counter() - start
        timings[shape] = elapsed / mesh.n_cells
        report.time_s[f"assemble_{mesh.n_cells}_{shape.value}s"] = elapsed
        report.extra.setdefault("assembly", {})[shape.value] = {
            "cells": mesh.n_cells,
            "nodes": mesh.n_nodes,
            "nnz": int(matrix.nnz),
            "seconds": elapsed,
            "budget_seconds": 5.0,
        }
        del matrix
    if CellShape.QUADRILATERAL in timings:
        report.ratios["quad_over_triangle_assembly_per_cell"] = (
            timings[CellShape.QUADRILATERAL] / timings[CellShape.TRIANGLE]
        )
    problem = scordelis_lo_roof(32, CellShape.TRIANGLE)
    start = time.perf_counter()
    matrix = assemble_shell_stiffness(problem.mesh, problem.stiffness, problem.frames)
    assembled = time.perf_counter() - start
    start = time.perf_counter()
    solve_static(matrix, problem.load, problem.fixed_dofs)
    solved = time.perf_counter() - start
    report.ratios["assembly_over_solve_scordelis_lo_32"] = assembled / solved


def main(argv: list[str] | None = None) -> dict:
    args = parse_arguments(__doc__.splitlines()[0], argv)
    report = BenchmarkReport("shells")
    start = time.perf_counter()
    report.extra["convergence"] = obstacle_course(report, args.quick)
    report.time_s["obstacle_course"] = time.perf_counter() - start
    start = time.perf_counter()
    report.extra["laminated_ratios"] = laminated(report)
    report.time_s["laminated"] = time.perf_counter() - start
    start = time.perf_counter()
    report.extra["foil_skin_vs_beam"] = foil_skin_vs_beam(report)
    report.time_s["foil_skin_vs_beam"] = time.perf_counter() - start
    start = time.perf_counter()
    report.extra["drilling_sweep"] = drilling_sweep(args.quick)
    report.time_s["drilling_sweep"] = time.perf_counter() - start
    assembly_speed(report, args.quick)
    for name, table in report.extra["convergence"].items():
        ratios = ", ".join(f"{n}: {r:.4f}" for n, r in zip(table["n"], table["ratio"], strict=True))
        print(f"{name:40s} {ratios}")
    return report.emit()


if __name__ == "__main__":
    main()
