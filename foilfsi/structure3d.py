"""``foilfsi structure --model 3d``: the 3D reference model (fem3d) under a named load case.

Returns the record of docs/cli.md. The station's vertical displacement and twist come from the
least-squares rigid fit of the skin points of the station section (the laser sheet of the seed paper,
§2.2); the vertical displacement is that of the section's mid-chord point on the chord line.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from fem3d.settings import MeshLevel
from foilfsi.setup import CaseSetup
from hydrofoil import LoadCase

__all__ = ["solve_structure", "structure_record"]


def structure_record(model: Any, response: Any, load: LoadCase, times: dict[str, float]) -> dict[str, Any]:
    """The docs/cli.md record of a solved fem3d model."""
    station = model.station_motion(response)
    tip = model.tip_motion(response)
    return {
        "model": "3d",
        "load": load.name,
        "station": {
            "y_m": station.y,
            "vertical_displacement_m": station.vertical_displacement,
            "twist_deg": station.twist_deg,
            "reference_point_m": station.reference_point.tolist(),
            "rms_deviation_m": station.rms_deviation,
        },
        "tip": {
            "displacement_m": tip.displacement.tolist(),
            "twist_deg": tip.twist_deg,
            "reference_point_m": tip.reference_point.tolist(),
        },
        "n_dofs": model.n_dofs,
        "time_s": times,
        "mesh": {
            "level": model.mesh.level.value if model.mesh.level is not None else None,
            "element": model.space.element.value,
            "skin_model": model.skin_model.value,
            "solver": model.factorization.solver.value,
            "n_nodes": model.mesh.n_nodes,
            "n_tetrahedra": len(model.mesh.tetrahedra),
            "n_skin_faces": len(model.skin.faces),
            "element_size_m": model.mesh.element_size,
        },
        "backward_error": response.backward_error,
    }


def solve_structure(
    setup: CaseSetup, load: LoadCase, *, mesh_level: MeshLevel | None = None, vtu: str | Path | None = None
) -> dict[str, Any]:
    """Build, solve and summarise the 3D model under one named load.

    Parameters
    ----------
    setup
        The case and its settings (``setup.fem3d``).
    load
        A named load case (`hydrofoil.parse_load`).
    mesh_level
        Mesh level (default: the case's ``[mesh.fem3d] level``).
    vtu
        Write the deformed model there for ParaView (displacement, ply strains).
    """
    from fem3d import build_foil_model, foil_mesh, write_vtu

    start = time.perf_counter()
    mesh = foil_mesh(setup.case, mesh_level, settings=setup.fem3d)
    mesh_time = time.perf_counter() - start
    model = build_foil_model(setup.case, mesh, settings=setup.fem3d)
    solve_start = time.perf_counter()
    response = model.solve(model.load_vector(load))
    solve_time = model.times["factorize"] + time.perf_counter() - solve_start
    if vtu is not None:
        write_vtu(vtu, model, response)
    times = {
        "mesh": mesh_time,
        "assemble": model.times["assemble"],
        "solve": solve_time,
        "total": time.perf_counter() - start,
    }
    record = structure_record(model, response, load, times)
    if vtu is not None:
        record["vtu"] = str(vtu)
    return record
