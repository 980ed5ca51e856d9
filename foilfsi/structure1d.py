"""``foilfsi structure --model 1d``: the equivalent beam of a case under a named load (docs/cli.md).

Signs and points: displacements are those of the **mid-chord point on the chord line** of the section
(rigid section motion), positive up; twist is the rotation of the chord line in the vertical plane,
nose-up positive. The beam runs along the shear centres; its section analysis is timed apart.
"""

from __future__ import annotations

import time
from typing import Any

from fem3d.settings import MeshLevel
from foilfsi.setup import CaseSetup
from hydrofoil.loads import LoadCase, LoadKind

__all__ = ["solve_structure"]

BEND_TWIST_FORCES_N = (10.0, 20.0)


def solve_structure(
    setup: CaseSetup, load: LoadCase, *, mesh_level: MeshLevel | None = None, vtu: str | None = None
) -> dict[str, Any]:
    """Solve the beam of ``case`` under ``load`` and return the record of docs/cli.md.

    Parameters
    ----------
    setup
        The case and its settings (``setup.beam`` gives the elements, the solver and the K45 correction).
    load
        A named load case.
    mesh_level
        Unused by the beam (the 3D model's mesh level); accepted for the common signature.
    vtu
        Write the deformed beam and reconstructed surface there (optional).

    Returns
    -------
    dict
        ``model``, ``load``, ``station``, ``tip``, ``n_dofs``, ``time_s`` (``mesh``, ``assemble``,
        ``solve``, ``total`` and, apart, ``section`` and ``bend_twist``), plus ``k45_scale``,
        ``bend_twist_ratio_deg_per_m`` with its ``bend_twist`` record, ``shear_center_m``, the
        reference-line (shear-centre) station displacement, the Newton iterations and ``notes``
        (printed by the CLI).
    """
    from beam1d import (
        beam_from_case,
        foil_surface_grid,
        mid_chord_point,
        named_loads,
        solve,
        station_response,
        tip_response,
        write_vtu,
    )
    from beam1d.bend_twist import bend_twist_ratio

    del mesh_level  # the beam has no mesh levels
    start = time.perf_counter()
    case = setup.case
    model = beam_from_case(case, setup.beam, setup.section_mesh)
    built = time.perf_counter()
    section_time = float(model.info.get("section_time_s", 0.0))
    loads = named_loads(model, case, load)
    solution = solve(model, loads, setup.beam)
    solved = time.perf_counter()
    station = station_response(solution, case.station_y, mid_chord_point(case, case.station_y))
    tip = tip_response(solution, mid_chord_point(case, case.foil.span))
    ratio = bend_twist_ratio(model, case, forces=BEND_TWIST_FORCES_N, settings=setup.beam)
    ratio_time = time.perf_counter() - solved
    if vtu:
        write_vtu(solution, vtu, foil_surface_grid(case))
    total = time.perf_counter() - start
    kinematics = solution.kinematics.value
    iterations = sum(1 for record in solution.history if record.get("increment_norm", 0.0) > 0.0)
    record: dict[str, Any] = {
        "model": "1d",
        "load": load.name,
        "station": {
            "y_m": station.y,
            "vertical_displacement_m": station.vertical_displacement,
            "twist_deg": station.twist_deg,
            "point_m": station.point.tolist(),
            "shear_center_vertical_displacement_m": float(station.reference_displacement[2]),
        },
        "tip": {
            "displacement_m": tip.displacement.tolist(),
            "twist_deg": tip.twist_deg,
            "point_m": tip.point.tolist(),
        },
        "n_dofs": len(model.free_dofs),
        "n_elements": model.n_elements,
        "kinematics": kinematics,
        "newton_iterations": iterations,
        "k45_scale": float(model.info.get("k45_scale", setup.beam.k45_scale)),
        "shear_center_m": model.info.get("shear_center_m"),
        "bend_twist_ratio_deg_per_m": ratio.ratio_deg_per_m,
        "bend_twist": {
            "method": ratio.method,
            "forces_n": list(ratio.forces),
            "vertical_displacements_m": list(ratio.vertical_displacements),
            "twists_deg": list(ratio.twists_deg),
            "paper_abaqus_1d_deg_per_m": 35.2,
        },
        "time_s": {
            "mesh": built - start - section_time,
            "assemble": float(solution.time_s.get("assemble", 0.0)),
            "solve": float(solution.time_s.get("solve", 0.0)),
            "total": total,
            "section": section_time,
            "bend_twist": ratio_time,
        },
    }
    if load.kind is LoadKind.REFERENCE:
        record["net_upward_force_n"] = float(loads.resultant(model)[2])
    record["notes"] = [
        f"beam: {model.n_elements} elements along the shear centre, {kinematics} solve, K45 x {record['k45_scale']:g}",
        f"bend-twist ratio {ratio.ratio_deg_per_m:.4g} deg/m ({ratio.method}; the paper's Abaqus 1D: 35.2 deg/m)",
        f"section analysis {section_time:.3g} s (not in mesh/assemble/solve)",
    ]
    if vtu:
        record["vtu"] = str(vtu)
    return record
