"""Output of a beam solution: the foil's surface grid and a VTU file for ParaView (meshio, lazy)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from beam1d.reconstruction import displaced_points
from beam1d.solver import BeamSolution
from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from foiltools.files import atomic_path
from hydrofoil.case import Case

__all__ = ["foil_surface_grid", "surface_quads", "write_vtu"]


def foil_surface_grid(case: Case, n_span: int = 41, n_per_side: int = 40) -> FloatArray:
    """Structured surface points (n_span, n_contour, 3) of the undeformed foil in the foil frame, m.

    Row j is the section contour at y_j = j * span / (n_span - 1), ordered as `hydrofoil.Profile`
    (trailing edge, upper surface, leading edge, lower surface).
    """
    if not (isinstance(n_span, int) and n_span >= 2):
        raise InputError("n_span", f"expected an integer >= 2, got {n_span!r}")
    stations = np.linspace(0.0, case.foil.span, n_span)
    return np.stack([case.foil.section_to_global(y, case.profile(y, n_per_side).points) for y in stations])


def surface_quads(n_span: int, n_contour: int) -> NDArray[np.int64]:
    """Quadrilaterals (4 node indices each) of a structured grid closed around the contour."""
    row = np.arange(n_span - 1)[:, None]
    column = np.arange(n_contour)[None, :]
    following = (column + 1) % n_contour
    quads = np.stack(
        [
            row * n_contour + column,
            row * n_contour + following,
            (row + 1) * n_contour + following,
            (row + 1) * n_contour + column,
        ],
        axis=-1,
    )
    return quads.reshape(-1, 4)


def write_vtu(path: str | Path, solution: BeamSolution, surface: FloatArray | None = None) -> Path:
    """Write the deformed beam (line cells) and the reconstructed surface (quad cells) to a VTU file.

    Parameters
    ----------
    solution
        The beam solution.
    path
        Target file (written atomically).
    surface : (n_span, n_contour, 3), optional
        Undeformed structured surface grid (e.g. `foil_surface_grid`); its points are displaced with
        `displaced_points`.

    Point data: ``displacement`` (m); cell data: ``part`` (0 beam, 1 surface).
    """
    import meshio  # lazy: heavy optional dependency

    beam_points = solution.model.nodes
    beam_displacement = solution.displacements
    lines = np.column_stack([np.arange(solution.model.n_elements), np.arange(1, solution.model.n_nodes)])
    points = [beam_points + beam_displacement]
    displacement = [beam_displacement]
    cells = [("line", lines)]
    part = [np.zeros(len(lines), dtype=np.int64)]
    if surface is not None:
        grid = np.asarray(surface, dtype=float)
        if grid.ndim != 3 or grid.shape[2] != 3:
            raise InputError("surface", f"expected a (n_span, n_contour, 3) grid, got shape {grid.shape}")
        flat = grid.reshape(-1, 3)
        moved = displaced_points(solution, flat)
        quads = surface_quads(grid.shape[0], grid.shape[1]) + len(beam_points)
        points.append(moved)
        displacement.append(moved - flat)
        cells.append(("quad", quads))
        part.append(np.ones(len(quads), dtype=np.int64))
    mesh = meshio.Mesh(
        np.vstack(points),
        cells,
        point_data={"displacement": np.vstack(displacement)},
        cell_data={"part": part},
    )
    target = Path(path)
    with atomic_path(target) as temporary:
        meshio.write(temporary, mesh, file_format="vtu")
    return target
