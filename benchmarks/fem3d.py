"""Benchmark of the 3D reference foil (fem3d): cost per level, element and solver choice, 3D vs 1D.

``python -m benchmarks.fem3d [--quick]`` measures, on the embedded default case:

1. **Levels** (coarse, medium, fine; ``--quick``: coarse and medium): DOFs, mesh / assembly / solve
   wall times and the peak memory of a fresh process per level, and the station results of the three
   comparison loads; with three levels, the observed order and GCI (`foiltools.gci`).
2. **Element choice**: station displacement and twist under ``tip-force:100@0.25`` with 4-node and
   10-node tetrahedra against DOFs; errors against the Richardson value of the TET10 levels.
3. **Solvers**: factorization + solve time and peak memory of each direct solver that imports here, on
   the medium (and, without ``--quick``, fine) system, each in a fresh process.
4. **3D vs 1D** (when `foilfsi.structural_models` is available): station displacement, twist and bend-twist
   ratio of the linear beam against the comparison level, and the 3D-over-1D solve time ratio measured
   in this run.
5. **End effects** (medium level): the 3D section compliance (S44, S45, S55) extracted from pure tip
   moments in the St-Venant region against the 2D section analysis; the station results with the full
   clamp, a displacement-only clamp, a free-warping clamp, and without the tip cap.
6. **Membrane cross-check**: the membrane-only skin (CST on the foam faces) against the shell skin.

Timings are wall times on a shared 2-core machine (inflated by other jobs); compare ratios measured in
one run. The last line of stdout is the benchmark JSON contract of CONTRIBUTING.md.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import BenchmarkReport, parse_arguments

LOADS = ("reference", "tip-force:100@0.25", "tip-torque:5")
TIP_FORCE = "tip-force:100@0.25"


def own_peak_memory_mb() -> float:
    """Peak resident memory of this process since its exec (VmHWM), MB.

    ``ru_maxrss`` keeps the parent's high-water mark across fork + exec on Linux, so a fresh worker
    would report the size of the process that started it.
    """
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0
    except OSError:
        pass
    from benchmarks.common import peak_memory_mb

    return peak_memory_mb()


def _station_results(model: Any, loads: tuple[str, ...] = LOADS) -> tuple[dict[str, Any], float]:
    from hydrofoil import parse_load

    out = {}
    elapsed = 0.0
    for name in loads:
        start = time.perf_counter()
        response = model.solve(model.load_vector(parse_load(name)))
        elapsed += time.perf_counter() - start
        station = model.station_motion(response)
        out[name] = {"vertical_displacement_m": station.vertical_displacement, "twist_deg": station.twist_deg}
    return out, elapsed


def level_worker(level: str) -> dict[str, Any]:
    """Mesh, assemble, factorize and solve one level in this (fresh) process; timings and peak memory."""
    from fem3d import build_foil_model, foil_mesh
    from fem3d.settings import MeshLevel
    from foilfsi.setup import load_setup

    setup = load_setup()
    start = time.perf_counter()
    mesh = foil_mesh(setup.case, MeshLevel(level), settings=setup.fem3d)
    mesh_time = time.perf_counter() - start
    model = build_foil_model(setup.case, mesh, settings=setup.fem3d)
    results, solve_time = _station_results(model)
    return {
        "level": level,
        "n_dofs": model.n_dofs,
        "n_nodes": mesh.n_nodes,
        "n_tetrahedra": len(mesh.tetrahedra),
        "n_skin_faces": len(model.skin.faces),
        "element_size_m": mesh.element_size,
        "nnz": int(model.reduced_stiffness.nnz),
        "time_s": {
            "mesh": mesh_time,
            "assemble": model.times["assemble"],
            "factorize": model.times["factorize"],
            "solve_3_loads": solve_time,
            "solve_one": model.times["factorize"] + solve_time / len(LOADS),
        },
        "peak_memory_mb": own_peak_memory_mb(),
        "results": results,
    }


def solver_worker(matrix_path: str, solver: str) -> dict[str, Any]:
    """Factorize and solve a saved system with one solver in this (fresh) process."""
    import scipy.sparse as sp

    data = np.load(matrix_path)
    matrix = sp.csr_matrix((data["data"], data["indices"], data["indptr"]), shape=tuple(data["shape"]))
    rhs = data["rhs"]
    start = time.perf_counter()
    if solver == "umfpack":
        import scikits.umfpack as umfpack

        lu = umfpack.splu(sp.csc_matrix(matrix))
        factor_time = time.perf_counter() - start
        x = lu.solve(rhs)
    else:
        from fem3d import factorize
        from foiltools.sparse_solvers import SparseSolver

        factor = factorize(matrix, SparseSolver(solver))
        factor_time = time.perf_counter() - start
        x = factor.solve(rhs)
    total = time.perf_counter() - start
    residual = float(np.linalg.norm(matrix @ x - rhs) / np.linalg.norm(rhs))
    return {
        "solver": solver,
        "n_dofs": matrix.shape[0],
        "factorize_s": factor_time,
        "solve_s": total - factor_time,
        "total_s": total,
        "peak_memory_mb": own_peak_memory_mb(),
        "relative_residual": residual,
    }


def _in_fresh_process(function: str, *arguments: str, timeout: float = 900.0) -> dict[str, Any]:
    code = f"import json, sys\nfrom benchmarks.fem3d import {function}\nprint(json.dumps({function}(*sys.argv[1:])))\n"
    try:
        result = subprocess.run(
            [sys.executable, "-c", code, *arguments],
            capture_output=True,
            text=True,
            timeout=timeout,
            env=os.environ.copy(),
        )
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout:.0f} s"}
    if result.returncode != 0:
        return {
            "error": result.stderr.strip().splitlines()[-1] if result.stderr.strip() else f"exit {result.returncode}"
        }
    return json.loads(result.stdout.strip().splitlines()[-1])


def _available_solver_names() -> list[str]:
    from fem3d import available_solvers

    names = [s.value for s in available_solvers()]
    if importlib.util.find_spec("scikits") is not None and importlib.util.find_spec("scikits.umfpack") is not None:
        names.append("umfpack")
    return names


def _save_system(level: str, path: Path) -> int:
    from fem3d import build_foil_model
    from fem3d.settings import MeshLevel
    from foilfsi.setup import load_setup
    from hydrofoil import parse_load

    setup = load_setup()
    model = build_foil_model(setup.case, settings=setup.fem3d, level=MeshLevel(level))
    f = model.load_vector(parse_load(TIP_FORCE))
    reduced = f if model.transformation is None else model.transformation.T @ f
    matrix = model.reduced_stiffness
    np.savez(
        path,
        data=matrix.data,
        indices=matrix.indices,
        indptr=matrix.indptr,
        shape=matrix.shape,
        rhs=reduced[model.free],
    )
    return matrix.shape[0]


def element_study(setup: Any, quick: bool) -> list[dict[str, Any]]:
    """Station results under the tip force with TET4 and TET10 on refined meshes."""
    from fem3d import build_foil_model, foil_mesh
    from fem3d.settings import Fem3dMeshSizes, SolidElement

    plans = [("tet4", (25, 24, 3)), ("tet4", (25, 96, 3)), ("tet10", (17, 16, 2)), ("tet10", (25, 24, 3))]
    if not quick:
        plans += [("tet4", (37, 144, 4))]
    out = []
    for element, sizes in plans:
        start = time.perf_counter()
        mesh = foil_mesh(setup.case, sizes=Fem3dMeshSizes(*sizes), settings=setup.fem3d)
        model = build_foil_model(setup.case, mesh, settings=setup.fem3d, element=SolidElement(element))
        results, _ = _station_results(model, (TIP_FORCE,))
        out.append(
            {
                "element": element,
                "sizes": list(sizes),
                "n_dofs": model.n_dofs,
                "time_s": time.perf_counter() - start,
                **results[TIP_FORCE],
            }
        )
    return out


def end_effects(setup: Any, level: Any) -> dict[str, Any]:
    """3D section compliance in the St-Venant region and station results under clamp/tip variants."""
    from fem3d import build_foil_model, foil_mesh
    from fem3d.settings import RootClamp

    mesh = foil_mesh(setup.case, level, settings=setup.fem3d)
    out: dict[str, Any] = {"variants": {}}
    for name, clamp, tip_skin in (
        ("displacement clamp (default)", RootClamp.DISPLACEMENTS, True),
        ("full clamp (rotations fixed too)", RootClamp.FULL, True),
        ("free-warping clamp", RootClamp.FREE_WARPING, True),
        ("displacement clamp, bare tip", RootClamp.DISPLACEMENTS, False),
    ):
        variant = dataclasses.replace(setup.fem3d, tip_skin=tip_skin)
        model = build_foil_model(setup.case, mesh, settings=variant, clamp=clamp)
        out["variants"][name] = _station_results(model)[0]
        if clamp is RootClamp.DISPLACEMENTS and tip_skin:
            out["compliance_3d"] = extracted_compliance(model)
    return out


def extracted_compliance(model: Any) -> dict[str, float]:
    """S44, S45, S55 of the 3D model from unit tip moments: twist rate and curvature fitted over 0.3 L - 0.7 L.

    Also the St-Venant twist and slope extrapolated to the root (the clamp's end effect expressed as a
    length: intercept / (compliance x moment)).
    """
    layers = model.mesh.info["span_layers"][1:]
    span = model.mesh.span
    middle = (layers > 0.3 * span) & (layers < 0.7 * span)
    rates = {}
    for name, moment in (("torque", [0.0, 1.0, 0.0]), ("bending", [1.0, 0.0, 0.0])):
        response = model.solve(model.tip_section_load([0.0, 0.0, 0.0], model.tip_point(0.5), moment))
        motions = [model.section_motion(response, float(y)) for y in layers]
        twist = np.array([m.twist for m in motions])
        w = np.array([m.vertical_displacement for m in motions])
        twist_fit = np.polyfit(layers[middle], twist[middle], 1)
        w_fit = np.polyfit(layers[middle], w[middle], 2)
        rates[name] = {
            "kappa1": float(twist_fit[0]),
            "kappa2": float(2.0 * w_fit[0]),
            "twist_intercept_rad": float(twist_fit[1]),
            "slope_intercept_rad": float(w_fit[1]),
        }
    s44, s45_t = rates["torque"]["kappa1"], rates["torque"]["kappa2"]
    s45_m, s55 = rates["bending"]["kappa1"], rates["bending"]["kappa2"]
    return {
        "S44": s44,
        "S45_from_torque": s45_t,
        "S45_from_bending": s45_m,
        "S55": s55,
        "torsion_root_length_m": -rates["torque"]["twist_intercept_rad"] / s44,
        "bending_root_length_m": -rates["bending"]["slope_intercept_rad"] / s55,
    }


def membrane_check(setup: Any) -> list[dict[str, Any]]:
    """Membrane (CST) skin against the shell skin on TET10 foam, as the spanwise layers are refined."""
    from fem3d import build_foil_model, foil_mesh
    from fem3d.settings import Fem3dMeshSizes, SkinModel

    out = []
    for sizes in ((25, 24, 3), (25, 96, 3)):
        mesh = foil_mesh(setup.case, sizes=Fem3dMeshSizes(*sizes), settings=setup.fem3d)
        row: dict[str, Any] = {"sizes": list(sizes)}
        for skin in SkinModel:
            model = build_foil_model(setup.case, mesh, settings=setup.fem3d, skin_model=skin)
            row[skin.value] = _station_results(model, (TIP_FORCE, "tip-torque:5"))[0]
        out.append(row)
    return out


def comparison_1d(setup: Any) -> dict[str, Any] | None:
    """The linear beam's station results and times, or None when the beam is not available."""
    if importlib.util.find_spec("foilfsi.structural_models") is None:
        return None
    from fem3d.settings import MeshLevel
    from foilfsi.structural_models import BeamFamily
    from hydrofoil import parse_load

    linear = setup.replaced(beam=dataclasses.replace(setup.beam, nonlinear=False))
    beam = BeamFamily()
    built = beam.build(linear, MeshLevel.COARSE)  # the beam has no mesh level
    out = {}
    for name in LOADS:
        result, _ = beam.structure_result(linear, built, parse_load(name))
        out[name] = {
            "vertical_displacement_m": result.station_vertical_displacement,
            "twist_deg": result.station_twist_deg,
            "time_s": dict(result.time_s),
        }
    return out


def _section_compliance_1d(setup: Any) -> np.ndarray | None:
    if importlib.util.find_spec("beam1d.section.analysis") is None:
        return None
    from beam1d.section import analyze, section_from_case

    return analyze(section_from_case(setup.case, y=0.0), setup.section_mesh).compliance


def _level_study(report: Any, quick: bool) -> dict[str, Any]:
    """1. The mesh levels, each in a fresh process (peak memory per level), and their GCI; returns the
    finest level that ran (the comparison level)."""
    from foiltools.gci import grid_convergence

    names = ["coarse", "medium"] if quick else ["coarse", "medium", "fine"]
    levels = []
    for name in names:
        record = _in_fresh_process("level_worker", name)
        levels.append(record)
        if "error" in record:
            print(f"level {name}: {record['error']}")
            continue
        times = record["time_s"]
        print(
            f"level {name:6s}: {record['n_dofs']:7d} DOFs, mesh {times['mesh']:.2f} s, assemble {times['assemble']:.2f} s, "
            f"factorize {times['factorize']:.2f} s, 3 solves {times['solve_3_loads']:.2f} s, peak {record['peak_memory_mb']:.0f} MB"
        )
        for key in ("mesh", "assemble", "factorize"):
            report.time_s[f"{name}_{key}"] = times[key]
        report.time_s[f"{name}_solve_one_load"] = times["solve_one"]
        report.extra.setdefault("peak_memory_mb_per_level", {})[name] = record["peak_memory_mb"]
    report.extra["levels"] = levels
    good = [lv for lv in levels if "error" not in lv]
    comparison = good[-1]
    report.extra["comparison_level"] = comparison["level"]
    if len(good) >= 3:
        sizes = [lv["element_size_m"] for lv in good]
        for load in LOADS:
            for key in ("vertical_displacement_m", "twist_deg"):
                study = grid_convergence(sizes, [lv["results"][load][key] for lv in good])
                report.add_case(f"GCI {load} station {key}", study.gci_fine, None, "fraction")
                report.extra.setdefault("convergence", {})[f"{load}/{key}"] = study.as_dict()
                print(f"GCI {load:20s} {key:24s} p = {study.observed_order:.2f} GCI = {100 * study.gci_fine:.3f} %")
    return comparison


def _element_choice(report: Any, setup: Any, quick: bool) -> None:
    """2. The element choice, with its errors against the levels' Richardson values when there are three."""
    elements = element_study(setup, quick)
    convergence = report.extra.get("convergence")
    reference = convergence[f"{TIP_FORCE}/vertical_displacement_m"]["extrapolated"] if convergence else None
    reference_twist = convergence[f"{TIP_FORCE}/twist_deg"]["extrapolated"] if convergence else None
    for row in elements:
        errors = ""
        if reference:
            row["displacement_error"] = row["vertical_displacement_m"] / reference - 1.0
            row["twist_error"] = row["twist_deg"] / reference_twist - 1.0
            errors = f" (errors {100 * row['displacement_error']:+.2f} %, {100 * row['twist_error']:+.2f} %)"
        print(
            f"element {row['element']:5s} {row['sizes']}: {row['n_dofs']:7d} DOFs, "
            f"w = {1e3 * row['vertical_displacement_m']:.3f} mm, twist = {row['twist_deg']:.4f} deg{errors}"
        )
    report.extra["elements"] = elements


def _solver_study(report: Any, quick: bool) -> None:
    """3. The sparse solvers on the medium (and fine) system, each in a fresh process."""
    solver_rows = []
    with tempfile.TemporaryDirectory() as folder:
        for level in ["medium"] if quick else ["medium", "fine"]:
            path = Path(folder) / f"{level}.npz"
            n = _save_system(level, path)
            for solver in _available_solver_names():
                if solver == "superlu" and level == "fine":
                    row = {"solver": solver, "n_dofs": n, "skipped": "SuperLU exceeds the time budget at this size"}
                else:
                    row = _in_fresh_process("solver_worker", str(path), solver, timeout=600.0)
                row["level"] = level
                solver_rows.append(row)
                if "total_s" in row:
                    print(
                        f"solver {solver:8s} {level:6s} {row['n_dofs']:7d} DOFs: factorize {row['factorize_s']:.2f} s, "
                        f"solve {row['solve_s']:.3f} s, peak {row['peak_memory_mb']:.0f} MB, residual {row['relative_residual']:.1e}"
                    )
                    report.time_s[f"solver_{solver}_{level}"] = row["total_s"]
                else:
                    print(f"solver {solver:8s} {level:6s}: {row.get('error') or row.get('skipped')}")
    report.extra["solvers"] = solver_rows


def _beam_comparison(report: Any, setup: Any, comparison: dict[str, Any]) -> None:
    """4. The 3D model at the comparison level against the linear beam: station values and times."""
    beam = comparison_1d(setup)
    if beam is None:
        print("3D vs 1D: foilfsi.structural_models is not available in this tree")
        return
    ratios = {}
    for load in LOADS:
        three, one = comparison["results"][load], beam[load]
        for key in ("vertical_displacement_m", "twist_deg"):
            report.add_case(f"3D vs 1D {load} station {key}", three[key], one[key], key.split("_")[-1])
        btr3 = three["twist_deg"] / three["vertical_displacement_m"]
        btr1 = one["twist_deg"] / one["vertical_displacement_m"]
        report.add_case(f"3D vs 1D {load} bend-twist ratio", btr3, btr1, "deg/m")
        ratios[load] = {
            "displacement": three["vertical_displacement_m"] / one["vertical_displacement_m"],
            "twist": three["twist_deg"] / one["twist_deg"],
            "bend_twist": btr3 / btr1,
        }
        print(
            f"3D/1D {load:20s}: displacement {ratios[load]['displacement']:.4f}, twist {ratios[load]['twist']:.4f}, "
            f"bend-twist ratio {ratios[load]['bend_twist']:.4f}"
        )
    report.extra["beam_1d"] = beam
    report.extra["ratios_3d_over_1d"] = ratios
    one_solve = np.mean([beam[load]["time_s"]["assemble"] + beam[load]["time_s"]["solve"] for load in LOADS])
    # from nothing: the section stage and the beam's build, then one solve
    stages = ("section", "clamp", "build", "solve")
    one_total = np.mean([sum(beam[load]["time_s"][stage] for stage in stages) for load in LOADS])
    three_times = comparison["time_s"]
    three_solve = three_times["assemble"] + three_times["solve_one"]
    three_total = three_times["mesh"] + three_solve
    report.ratios["solve_time_3d_over_1d"] = three_solve / one_solve
    report.ratios["total_time_3d_over_1d_with_section_analysis"] = three_total / one_total
    print(
        f"time 3D/1D: assemble+solve {report.ratios['solve_time_3d_over_1d']:.0f}x, "
        f"total (1D with its section analysis) {report.ratios['total_time_3d_over_1d_with_section_analysis']:.0f}x "
        "(paper: about 250x)"
    )


def _end_effect_study(report: Any, setup: Any) -> None:
    """5. The end effects at the medium level, and the 3D section compliance against the 2D analysis."""
    from fem3d.settings import MeshLevel

    effects = end_effects(setup, MeshLevel.MEDIUM)
    compliance_1d = _section_compliance_1d(setup)
    if compliance_1d is not None:
        c = effects["compliance_3d"]
        effects["compliance_ratios_3d_over_section"] = {
            "S44": c["S44"] / compliance_1d[3, 3],
            "S45": 0.5 * (c["S45_from_torque"] + c["S45_from_bending"]) / compliance_1d[3, 4],
            "S55": c["S55"] / compliance_1d[4, 4],
        }
    print("3D section compliance:", json.dumps({k: round(v, 8) for k, v in effects["compliance_3d"].items()}))
    if "compliance_ratios_3d_over_section" in effects:
        print(
            "  3D / 2D section analysis:",
            json.dumps({k: round(v, 4) for k, v in effects["compliance_ratios_3d_over_section"].items()}),
        )
    for name, results in effects["variants"].items():
        line = ", ".join(
            f"{load}: w {1e3 * r['vertical_displacement_m']:.3f} mm, twist {r['twist_deg']:.4f}"
            for load, r in results.items()
        )
        print(f"medium, {name}: {line}")
    report.extra["end_effects"] = effects


def _membrane_cross_check(report: Any, setup: Any) -> None:
    """6. The membrane skin against the shell skin."""
    membrane = membrane_check(setup)
    for row in membrane:
        for load in (TIP_FORCE, "tip-torque:5"):
            ratio = row["membrane"][load]["vertical_displacement_m"] / row["shell"][load]["vertical_displacement_m"]
            print(f"membrane/shell {row['sizes']} {load}: displacement ratio {ratio:.4f}")
    report.extra["membrane_check"] = membrane


def main(argv: list[str] | None = None) -> dict[str, Any]:
    args = parse_arguments("Benchmark of the 3D reference foil (fem3d)", argv)
    from foilfsi.setup import load_setup

    setup = load_setup()
    report = BenchmarkReport("fem3d")
    start = time.perf_counter()
    comparison = _level_study(report, args.quick)
    _element_choice(report, setup, args.quick)
    _solver_study(report, args.quick)
    _beam_comparison(report, setup, comparison)
    _end_effect_study(report, setup)
    _membrane_cross_check(report, setup)
    report.time_s["total"] = time.perf_counter() - start
    # The contract's peak_memory_mb is max(self, children) of ru_maxrss, and a child's ru_maxrss starts
    # from the parent's size at fork: the per-level and per-solver peaks above are the meaningful ones.
    report.extra["driver_peak_memory_mb"] = own_peak_memory_mb()
    report.emit()
    return report.as_dict()


if __name__ == "__main__":
    main()
