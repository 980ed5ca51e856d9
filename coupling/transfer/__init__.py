"""Transfers between the fluid and structural meshes (seed paper §3.4.1 and §3.4.2).

3D model: `InverseDistanceWeighting` (pressure, fluid panels -> skin faces) and `RadialBasisTransfer`
(displacements, skin nodes -> fluid vertices), both prepared once into a `LinearTransfer`.
1D model: `SubfaceForces` (panels cut at the beam-node planes, `cut_faces`) and `FaceForces`.
"""

from coupling.transfer.cutting import FaceSubdivision, cut_faces, polygon_geometry
from coupling.transfer.forces import FaceForces, PointForces, SubfaceForces
from coupling.transfer.idw import ConservationErrors, InverseDistanceWeighting, pressure_conservation
from coupling.transfer.linear import LinearTransfer
from coupling.transfer.rbf import RadialBasisTransfer, RadialKernel, ThinPlateSpline, WendlandC2

__all__ = [
    "ConservationErrors",
    "FaceForces",
    "FaceSubdivision",
    "InverseDistanceWeighting",
    "LinearTransfer",
    "PointForces",
    "RadialBasisTransfer",
    "RadialKernel",
    "SubfaceForces",
    "ThinPlateSpline",
    "WendlandC2",
    "cut_faces",
    "polygon_geometry",
    "pressure_conservation",
]
