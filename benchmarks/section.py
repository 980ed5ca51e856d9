"""Cross-section analysis: accuracy against references, and the default case's mesh levels.

``python -m benchmarks.section [--quick]``.

Accuracy cases (each against its published or closed-form reference, see tests/test_section_*.py):
BECAS/VABS S3 at 22.5 deg (K13, K46) and C2 (shear center), the Chen et al. (2010) aluminium tube
(exact GJ), and the default foil's skin alone against Bredt's GJ and the thin-walled K45.

Mesh levels: the default case's ``[mesh.section]`` settings refined by 0.25 ... 4 (``--quick``: up to 2).
Each level runs in a fresh process so its peak resident memory is its own; the record holds the
elements, time (mesh + assembly + solve) and peak memory per level, and the terms of the coarsest
level within 0.2 % of the finest (the converged level) against the finest. Timings on a shared
machine are inflated; the ratio finest / converged is measured in the same run.

Clamp (`beam1d.section.end_effects`): Vlasov's restrained torsion of a steel I beam, and on the
default foil the drop of the linear beam's station displacement and twist (reference load) that the
restrained-warping clamp gives, for the default prism (case mesh coarsened x 0.25, 3 chords, 10
elements) against a longer, finer prism and against the case's own section mesh (``--quick``: the
first two), with the prism's DOFs, time and peak memory.
"""

from __future__ import annotations

import multiprocessing
import resource
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from benchmarks.common import BenchmarkReport, parse_arguments
from foilfsi.studies.section_convergence import CONVERGED_TOLERANCE, NEGLIGIBLE_COUPLING

FACTORS = (0.25, 0.5, 1.0, 2.0, 4.0)
QUICK_FACTORS = (0.25, 0.5, 1.0, 2.0)
TERMS = {"EA": (0, 0), "GA2": (1, 1), "GA3": (2, 2), "GJ": (3, 3), "EI2": (4, 4), "EI3": (5, 5), "K45": (3, 4)}


def analyze_level(factor: float) -> dict:
    """One mesh level of the default case (run in a child process)."""
    from beam1d.section import analyze, section_from_case
    from foilfsi.setup import load_setup

    setup = load_setup()
    case = setup.case
    settings = setup.section_mesh.refined(factor)
    start = time.perf_counter()
    properties = analyze(section_from_case(case), settings)
    elapsed = time.perf_counter() - start
    stiffness = properties.stiffness_about(properties.shear_center)
    return {
        "factor": factor,
        "skin_element_size_m": settings.skin_element_size,
        "elements_per_ply": settings.elements_per_ply,
        "core_element_size_m": settings.core_element_size,
        "n_elements": properties.n_elements,
        "n_dofs": properties.info["n_dofs"],
        "time_s": elapsed,
        "time_breakdown_s": properties.info["time_s"],
        "peak_memory_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "terms": {name: float(stiffness[i, j]) for name, (i, j) in TERMS.items()},
        "stiffness": stiffness.tolist(),
        "shear_center_x_m": float(properties.shear_center[0]),
    }


def _accuracy(report: BenchmarkReport) -> None:
    from beam1d.section import (
        ElementGroup,
        ElementKind,
        Section,
        SectionMesh,
        analyze,
        analyze_mesh,
        becas_stiffness_order,
        circle_contour,
        global_stiffness,
        section_from_case,
        thin_walled_stiffness,
        uniform_skin,
    )
    from beam1d.section.thin_walled import CLASSICAL_INDICES
    from beam1d.settings import SectionMeshSettings
    from foilfsi.setup import load_setup
    from hydrofoil import Laminate, OrthotropicMaterial, Ply, isotropic_material

    def becas_grid_mesh(grid: np.ndarray, stiffness: np.ndarray) -> object:
        ni, nj, _ = grid.shape
        index = np.arange(ni * nj).reshape(ni, nj)
        quads = np.column_stack(
            [index[:-1, :-1].ravel(), index[1:, :-1].ravel(), index[1:, 1:].ravel(), index[:-1, 1:].ravel()]
        )
        nodes = grid.reshape(-1, 2)[:, ::-1]  # BECAS (X, Y) = our (z, x)
        p = nodes[quads]
        area = np.sum(p[..., 0] * np.roll(p[..., 1], -1, axis=1) - np.roll(p[..., 0], -1, axis=1) * p[..., 1], axis=1)
        quads[area < 0] = quads[area < 0, ::-1]
        return SectionMesh(nodes, (ElementGroup(ElementKind.QUAD4, quads, stiffness, 1.0, 0),))

    square = np.stack(np.meshgrid(np.linspace(-0.05, 0.05, 11), np.linspace(-0.05, 0.05, 11), indexing="ij"), axis=-1)
    ortho = OrthotropicMaterial("S3", 480.0, 120.0, 120.0, 0.19, 0.26, 0.19, 60.0, 50.0, 60.0, 1.0)
    theta = np.deg2rad(22.5)
    z_axis, x_axis, y_axis = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    axes = np.column_stack(
        [np.cos(theta) * z_axis + np.sin(theta) * x_axis, -np.sin(theta) * z_axis + np.cos(theta) * x_axis, y_axis]
    )
    s3 = becas_stiffness_order(analyze_mesh(becas_grid_mesh(square, global_stiffness(ortho, axes))).stiffness)
    report.add_case("becas_s3_22.5deg_K13", float(s3[0, 2]), 7.387e-1, "N")
    report.add_case("becas_s3_22.5deg_K46", float(s3[3, 5]), -4.613e-4, "N m^2")
    iso = OrthotropicMaterial("S1", 100.0, 100.0, 100.0, 0.2, 0.2, 0.2, 41.667, 41.667, 41.667, 1.0)
    angle, radius = np.meshgrid(np.linspace(np.pi / 2, 3 * np.pi / 2, 60), np.linspace(0.09, 0.1, 4), indexing="ij")
    c2 = analyze_mesh(
        becas_grid_mesh(
            np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=-1), global_stiffness(iso, np.eye(3))
        )
    )
    report.add_case("becas_c2_shear_center_X", float(c2.shear_center[1]), -1.206e-1, "m")
    report.add_case("becas_c2_tension_center_X", float(c2.tension_center[1]), -6.051e-2, "m")

    aluminium = isotropic_material("aluminium", 73.0e9, 0.33, 2800.0)
    tube = Section(circle_contour(0.3), uniform_skin(Laminate((Ply(aluminium, 0.2, 0.0),), "wall")))
    chen = analyze(tube, SectionMeshSettings(skin_element_size=0.015, elements_per_ply=10))
    exact_gj = aluminium.g12 * np.pi / 2 * (0.3**4 - 0.1**4)
    report.add_case("chen2010_aluminium_tube_GJ", float(chen.stiffness[3, 3]), exact_gj, "N m^2")

    setup = load_setup()
    skin = section_from_case(setup.case, include_core=False)
    skin_properties = analyze(skin, setup.section_mesh)
    classical = np.linalg.inv(skin_properties.compliance[np.ix_(CLASSICAL_INDICES, CLASSICAL_INDICES)])
    closed = thin_walled_stiffness(skin).stiffness
    report.add_case("default_foil_skin_GJ_vs_bredt", float(classical[1, 1]), float(closed[1, 1]), "N m^2")
    report.add_case("default_foil_skin_K45_vs_thin_walled", float(classical[1, 2]), float(closed[1, 2]), "N m^2")


def clamp_variant(coarsening: float, length: float, n_elements: int, first_element: float) -> dict:
    """Station response drop from the restrained-warping clamp with one prism (run in a child process)."""
    import dataclasses

    from beam1d import beam_from_case, named_loads, solve_linear, station_motion
    from beam1d.section import PrismSettings, analyze, end_compliance, mesh_section, section_from_case
    from beam1d.settings import BeamClamp
    from foilfsi.setup import load_setup
    from hydrofoil import parse_load

    setup = load_setup()
    case = setup.case
    linear = dataclasses.replace(setup.beam, nonlinear=False)
    sections = analyze(section_from_case(case), setup.section_mesh)
    mesh = mesh_section(section_from_case(case), setup.section_mesh.refined(coarsening))
    start = time.perf_counter()
    restraint = end_compliance(mesh, PrismSettings(length, n_elements, first_element))
    elapsed = time.perf_counter() - start
    point = case.foil.chord_midpoint(case.station_y)
    responses = []
    for clamp in (BeamClamp.FREE_WARPING, BeamClamp.RESTRAINED_WARPING):
        beam = beam_from_case(
            case,
            dataclasses.replace(linear, clamp=clamp),
            setup.section_mesh,
            sections=sections,
            end_compliance=restraint,
        )
        station = station_motion(solve_linear(beam, named_loads(beam, case, parse_load("reference"))), 1.19, point)
        responses.append((station.vertical_displacement, station.twist))
    (w_free, t_free), (w_held, t_held) = responses
    return {
        "mesh_coarsening": coarsening,
        "section_elements": mesh.n_elements,
        "prism_length_chords": length,
        "prism_elements": n_elements,
        "prism_dofs": restraint.info["n_dofs"],
        "rigidity_error": restraint.rigidity_error,
        "displacement_drop": 1.0 - w_held / w_free,
        "twist_drop": 1.0 - t_held / t_free,
        "time_s": elapsed,
        "peak_memory_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }


def vlasov_i_beam() -> tuple[float, float]:
    """C_end[torsion] of a 105 x 105 x 5 mm steel I beam and Vlasov's -1 / (G J mu)."""
    from beam1d.section import PrismSettings, analyze_mesh, end_compliance, i_section_mesh
    from hydrofoil import isotropic_material

    steel = isotropic_material("steel", 2.0e11, 0.3, 7800.0)
    mesh = i_section_mesh(0.105, 0.105, 0.005, steel)
    properties = analyze_mesh(mesh)
    torsion = properties.stiffness_about(properties.shear_center)[3, 3]
    mu = np.sqrt(torsion / (steel.e1 * 0.005 * 0.105**3 * 0.1**2 / 24))
    restraint = end_compliance(mesh, PrismSettings(length=60.0, n_elements=80, first_element=0.05))
    return float(restraint.about(properties.shear_center)[3, 3]), float(-1.0 / (torsion * mu))


def _clamp(report: BenchmarkReport, quick: bool) -> None:
    value, reference = vlasov_i_beam()
    report.add_case("end_compliance_i_beam_torsion_vs_vlasov", value, reference, "rad/(N m)")
    variants = [(0.25, 3.0, 10, 0.03), (0.25, 4.0, 16, 0.02)] + ([] if quick else [(1.0, 3.0, 10, 0.03)])
    context = multiprocessing.get_context("spawn")
    rows = []
    for variant in variants:  # fresh processes: each peak memory is its own
        with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
            rows.append(pool.submit(clamp_variant, *variant).result())
    default = rows[0]
    for row in rows[1:]:
        label = f"{row['section_elements']}_elements_{row['prism_length_chords']:g}_chords"
        report.add_case(
            f"clamp_displacement_drop_default_vs_{label}", default["displacement_drop"], row["displacement_drop"], "-"
        )
        report.add_case(f"clamp_twist_drop_default_vs_{label}", default["twist_drop"], row["twist_drop"], "-")
    report.time_s["end_compliance_default_prism"] = default["time_s"]
    report.extra["clamp_variants"] = rows


def main(argv: list[str] | None = None) -> dict:
    args = parse_arguments(__doc__.splitlines()[0], argv)
    report = BenchmarkReport("section")
    _accuracy(report)
    _clamp(report, args.quick)

    factors = QUICK_FACTORS if args.quick else FACTORS
    context = multiprocessing.get_context("spawn")
    levels = []
    for factor in factors:  # one fresh process per level: its peak memory is its own
        with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
            levels.append(pool.submit(analyze_level, factor).result())
    finest = levels[-1]
    finest_stiffness = np.asarray(finest["stiffness"])
    scale = np.sqrt(np.abs(np.outer(np.diag(finest_stiffness), np.diag(finest_stiffness))))
    significant = np.triu((np.abs(finest_stiffness) > NEGLIGIBLE_COUPLING * scale) | np.eye(6, dtype=bool))
    for level in levels:
        changes = np.abs(np.asarray(level["stiffness"]) - finest_stiffness) / np.abs(
            np.where(significant, finest_stiffness, 1.0)
        )
        level["largest_change_of_significant_K_terms"] = float(changes[significant].max())
        level["relative_change_to_finest"] = {
            name: abs(value - finest["terms"][name]) / abs(finest["terms"][name])
            for name, value in level["terms"].items()
        }
        level["relative_change_to_finest"]["shear_center_x"] = abs(
            level["shear_center_x_m"] - finest["shear_center_x_m"]
        ) / abs(finest["shear_center_x_m"])
    # the converged level: all significant K terms (the 21 of the upper triangle that are not symmetry
    # zeros) and the shear center within 0.2 % of the finest level
    converged_index = next(
        i
        for i, level in enumerate(levels)
        if level["largest_change_of_significant_K_terms"] < CONVERGED_TOLERANCE
        and level["relative_change_to_finest"]["shear_center_x"] < CONVERGED_TOLERANCE
    )
    converged = levels[converged_index]
    for name in TERMS:
        report.add_case(f"converged_level_{name}_vs_finest", converged["terms"][name], finest["terms"][name], "SI")
    report.add_case(
        "converged_level_shear_center_x_vs_finest", converged["shear_center_x_m"], finest["shear_center_x_m"], "m"
    )
    for index, level in enumerate(levels):
        report.time_s[f"level_{index}_{level['n_elements']}_elements"] = level["time_s"]
    report.time_s["converged_level"] = converged["time_s"]
    report.ratios["finest_over_converged_time"] = finest["time_s"] / converged["time_s"]
    report.ratios["converged_time_over_10s_budget"] = converged["time_s"] / 10.0
    report.extra["levels"] = levels
    report.extra["converged_level"] = converged_index
    report.extra["converged_tolerance"] = CONVERGED_TOLERANCE
    return report.emit()


if __name__ == "__main__":
    main()
