"""VTU output of a flow result: foil, wake and free surface in one unstructured grid (meshio, lazy).

Three cell blocks of quads (``surface`` = 0 foil, 1 wake, 2 free surface) with cell data ``cp``,
``pressure_pa``, ``doublet`` (phi on the foil, mu_w on the wake), ``source`` (sigma on the foil and
the free surface), ``elevation_m`` (free surface) and ``normal``; values that do not apply to a block
are NaN. Open it in ParaView and threshold on ``surface``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bem.results import FlowResult
from foiltools.files import atomic_path

__all__ = ["write_vtu"]


def write_vtu(path: str | Path, result: FlowResult) -> Path:
    """Write the result's surfaces to a ``.vtu`` file (atomically); returns the path."""
    import meshio

    blocks = [(result.body, 0)]
    if result.wake is not None:
        blocks.append((result.wake, 1))
    grid = result.problem.free_surface_grid
    if grid is not None:
        blocks.append((grid.mesh, 2))
    points, cells, offset = [], [], 0
    data: dict[str, list[np.ndarray]] = {
        name: [] for name in ("surface", "cp", "pressure_pa", "doublet", "source", "elevation_m", "normal")
    }
    for mesh, kind in blocks:
        n = mesh.n_panels
        nan = np.full(n, np.nan)
        points.append(mesh.vertices)
        cells.append(("quad", mesh.quads + offset))
        offset += len(mesh.vertices)
        data["surface"].append(np.full(n, kind, dtype=np.int32))
        data["normal"].append(np.asarray(mesh.normals))
        if kind == 0:
            data["cp"].append(np.asarray(result.pressure_coefficient))
            data["pressure_pa"].append(np.asarray(result.dynamic_pressure))
            data["doublet"].append(np.asarray(result.doublet))
            data["source"].append(np.asarray(result.source))
            data["elevation_m"].append(nan)
        elif kind == 1:
            strips = np.arange(n) % len(result.wake_doublet)
            for name in ("cp", "pressure_pa", "source", "elevation_m"):
                data[name].append(nan)
            data["doublet"].append(np.asarray(result.wake_doublet)[strips])
        else:
            for name in ("cp", "pressure_pa", "doublet"):
                data[name].append(nan)
            data["source"].append(np.asarray(result.free_surface_source))
            data["elevation_m"].append(np.asarray(result.free_surface_elevation))
    target = Path(path)
    with atomic_path(target) as temporary:
        meshio.write(
            str(temporary),
            meshio.Mesh(np.vstack(points), cells, cell_data=data),
            file_format="vtu",
        )
    return target
