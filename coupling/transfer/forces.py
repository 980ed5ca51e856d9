"""Concentrated fluid forces for the 1D beam (seed paper §3.4.2).

The beam always starts from its undeformed configuration, so the forces are applied at the centers of
the **undeformed** fluid (sub-)faces, while each force is computed on the **current, deformed** fluid
mesh (its orientation follows the deformed faces). "With this method, the concentrated loads applied
on the beam elements are rigorously equivalent to the pressure forces computed [by the BEM] on a
deformed fluid mesh" (paper §3.4.2). The projection of these forces onto the beam nodes (Eq. 7-11)
belongs to the beam model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coupling.interfaces import FloatArray, FluidLoads
from coupling.transfer.cutting import FaceSubdivision, cut_faces
from foiltools.errors import InputError

__all__ = ["FaceForces", "PointForces", "SubfaceForces"]


@dataclass(frozen=True)
class PointForces:
    """Concentrated forces at fixed points, foil frame.

    Attributes
    ----------
    points : (n, 3)
        Application points, m.
    forces : (n, 3)
        N.
    """

    points: FloatArray
    forces: FloatArray

    @property
    def total_force(self) -> FloatArray:
        """Resultant (3,), N."""
        return self.forces.sum(axis=0)

    def moment(self, point: FloatArray) -> FloatArray:
        """Resultant moment (3,) about ``point``, N m."""
        return np.cross(self.points - np.asarray(point, dtype=float), self.forces).sum(axis=0)


@dataclass(frozen=True)
class FaceForces:
    """The fluid model's own face forces, at the undeformed face centers (no cutting).

    Used for fluid models whose faces already lie within one beam element (strip theory with one strip
    per element) and as the uncut baseline of the panel method.

    Attributes
    ----------
    reference_centers : (n_faces, 3)
        Face centers on the undeformed fluid surface, m.
    """

    reference_centers: FloatArray

    def point_forces(self, loads: FluidLoads) -> PointForces:
        """Forces of ``loads`` (on the current surface) at the undeformed face centers."""
        if loads.n_faces != len(self.reference_centers):
            raise InputError("loads.forces", f"expected {len(self.reference_centers)} faces, got {loads.n_faces}")
        return PointForces(np.asarray(self.reference_centers), loads.forces)


@dataclass(frozen=True)
class SubfaceForces:
    """Pressure forces on the fluid faces cut at the beam-node planes (paper §3.4.2).

    Attributes
    ----------
    subdivision
        The cut sub-faces (fixed combinations of the fluid mesh vertices).
    reference_centers : (n_subfaces, 3)
        Sub-face centers on the undeformed fluid mesh: the application points, m.
    """

    subdivision: FaceSubdivision
    reference_centers: FloatArray

    @classmethod
    def from_mesh(
        cls, vertices: FloatArray, faces: np.ndarray, plane_points: FloatArray, plane_normals: FloatArray
    ) -> SubfaceForces:
        """Cut the undeformed fluid mesh at the planes (n_planes, 3) through the beam nodes."""
        subdivision = cut_faces(vertices, faces, plane_points, plane_normals)
        centers, _ = subdivision.geometry(vertices)
        return cls(subdivision, centers)

    def point_forces(self, loads: FluidLoads) -> PointForces:
        """Each parent face's pressure times the sub-face's area vector on the current mesh."""
        if loads.pressure is None:
            raise InputError(
                "loads.pressure", "cutting the faces needs the face pressures; this fluid model gives none"
            )
        forces = self.subdivision.pressure_forces(loads.vertices, loads.pressure)
        return PointForces(self.reference_centers, forces)
