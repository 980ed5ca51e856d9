"""What the recording draws of a solved model: surfaces, panels, the spanwise curves (never in the JSON).

Frames follow docs/conventions.md: the structure surfaces in the foil frame, the panels and the free
surface in the flow frame (free surface z = 0, the foil pitched and immersed).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from foiltools.arrays import FloatArray

__all__ = ["FaceField", "ModelFields", "Spanwise", "SurfaceState"]


@dataclass(frozen=True)
class SurfaceState:
    """A structure surface and its displacement, foil frame.

    Attributes
    ----------
    vertices : (n, 3)
        Undeformed positions, m.
    triangles : (m, 3)
        Triangles (vertex indices).
    displacement : (n, 3)
        Displacement of each vertex, m.
    """

    vertices: FloatArray
    triangles: NDArray[np.int64]
    displacement: FloatArray

    @property
    def deformed(self) -> FloatArray:
        """Deformed positions (n, 3), m."""
        return self.vertices + self.displacement


@dataclass(frozen=True)
class FaceField:
    """Panels with one value per panel (the BEM pressure on the foil, the free-surface elevation).

    Attributes
    ----------
    vertices : (p, 3)
        Panel corner positions (as solved, i.e. deformed for the foil), m.
    faces : (q, 3) or (q, 4)
        Panel corners.
    values : (q,)
        Pa for a pressure, m for an elevation.
    """

    vertices: FloatArray
    faces: NDArray[np.int64]
    values: FloatArray


@dataclass(frozen=True)
class ModelFields:
    """The fields of one solved model, kept in memory for the recording.

    Attributes
    ----------
    surface
        The 3D skin, or the 1D model's reconstructed surface.
    centerline : (k, 3) or None
        Undeformed beam reference line (1D model), m.
    centerline_displacement : (k, 3) or None
        Its displacement, m.
    pressure, free_surface
        Panel-method fields of an FSI run, in the flow frame.
    iterations
        Snapshots of the FSI iterations, ``(iteration, fields)`` pairs (the same surfaces with that
        iteration's displacements and pressure), when they were kept.
    """

    surface: SurfaceState | None = None
    centerline: FloatArray | None = None
    centerline_displacement: FloatArray | None = None
    pressure: FaceField | None = None
    free_surface: FaceField | None = None
    iterations: tuple[tuple[int, ModelFields], ...] = ()

    def with_flow(
        self,
        *,
        pressure: FaceField | None = None,
        free_surface: FaceField | None = None,
        iterations: tuple[tuple[int, ModelFields], ...] = (),
    ) -> ModelFields:
        """These structure fields with the flow's (the panels' pressure, the free surface) and snapshots."""
        return dataclasses.replace(self, pressure=pressure, free_surface=free_surface, iterations=iterations)


@dataclass(frozen=True)
class Spanwise:
    """Vertical displacement and twist along the span, at the 3D mesh's node layers.

    Attributes
    ----------
    y_m : (k,)
        Span stations, m.
    vertical_displacement_m : (k,)
        Of the mid-chord point on the chord line, m, positive up.
    twist_deg : (k,)
        Deg, nose-up positive.
    """

    y_m: tuple[float, ...]
    vertical_displacement_m: tuple[float, ...]
    twist_deg: tuple[float, ...]

    def as_record(self) -> dict[str, list[float]]:
        """JSON form: three lists."""
        return {
            "y_m": list(self.y_m),
            "vertical_displacement_m": list(self.vertical_displacement_m),
            "twist_deg": list(self.twist_deg),
        }
