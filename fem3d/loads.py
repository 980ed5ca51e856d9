"""Load vectors on translations: pressure on skin triangles, surface and body weight, rigid tip loads.

All functions return a vector (3 n,) over the translations 3 i + [0, 1, 2] of n points, in the foil
frame, N. Pressure is positive in compression and pushes along -n (n the outward normal); it may be
given per face (constant on the face) or per point (linear on the face, integrated exactly with the
triangle's consistent matrix A/12 [[2,1,1],[1,2,1],[1,1,2]]).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from fem3d.skin import face_areas_and_normals
from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError
from hydrofoil import FlowCondition, Water

__all__ = [
    "gravity_in_foil_frame",
    "hydrostatic_pressure",
    "rigid_distributed_load",
    "surface_mass_load",
    "surface_pressure_load",
]


_CONSISTENT = np.array([[2.0, 1.0, 1.0], [1.0, 2.0, 1.0], [1.0, 1.0, 2.0]]) / 12.0


def gravity_in_foil_frame(water: Water, condition: FlowCondition) -> FloatArray:
    """Gravity acceleration (3,) in the foil frame (it is -g z in the flow frame), m/s^2."""
    return condition.vectors_to_foil_frame(np.array([[0.0, 0.0, -water.gravity]]))[0]


def hydrostatic_pressure(points: FloatArray, water: Water, condition: FlowCondition, chord: float) -> FloatArray:
    """Hydrostatic gauge pressure rho g depth (n,) at foil-frame points, Pa (zero above the surface)."""
    z_flow = condition.to_flow_frame(np.asarray(points, dtype=float), chord)[:, 2]
    return water.density * water.gravity * np.maximum(-z_flow, 0.0)


def surface_pressure_load(
    points: FloatArray, faces: IntArray, pressure: ArrayLike, n_points: int | None = None
) -> FloatArray:
    """Nodal forces (3 n,) of a pressure field on triangles.

    Parameters
    ----------
    points : (n, 3)
        Point coordinates, m.
    faces : (k, 3)
        Outward triangles.
    pressure : (k,) or (n,)
        Pressure per face (uniform on it) or per point (linear on each face), Pa.
    n_points
        Length of the numbering (default ``len(points)``).
    """
    n = len(points) if n_points is None else n_points
    p = np.asarray(pressure, dtype=float)
    area, normal = face_areas_and_normals(points, faces)
    if p.shape == (len(faces),):
        nodal = np.repeat((p * area / 3.0)[:, None], 3, axis=1)
    elif p.shape == (len(points),) or p.shape == (n,):
        nodal = area[:, None] * (p[faces] @ _CONSISTENT.T)
    else:
        raise InputError(
            "pressure",
            f"expected one value per skin face ({len(faces)}) or per skin point ({len(points)}), got shape {p.shape}",
        )
    forces = -nodal[:, :, None] * normal[:, None, :]  # (k, 3 nodes, 3)
    out = np.zeros((n, 3))
    np.add.at(out, faces.ravel(), forces.reshape(-1, 3))
    return out.ravel()


def surface_mass_load(
    points: FloatArray, faces: IntArray, areal_mass: ArrayLike, gravity: FloatArray, n_points: int | None = None
) -> FloatArray:
    """Weight (3 n,) of a surface mass (k,) kg/m^2 on triangles, lumped A/3 per corner (consistent)."""
    n = len(points) if n_points is None else n_points
    area, _ = face_areas_and_normals(points, faces)
    nodal = np.repeat((np.asarray(areal_mass, dtype=float) * area / 3.0)[:, None], 3, axis=1)
    out = np.zeros((n, 3))
    np.add.at(out, faces.ravel(), nodal.ravel()[:, None] * np.asarray(gravity, dtype=float)[None, :])
    return out.ravel()


def rigid_distributed_load(
    points: FloatArray,
    faces: IntArray,
    force: ArrayLike,
    point_of_action: ArrayLike,
    moment: ArrayLike = (0.0, 0.0, 0.0),
    n_points: int | None = None,
) -> FloatArray:
    """Spread a force and moment over the nodes of a face set as a rigid (distributing) load.

    Node weights w_i are the lumped areas of the triangles. Node i receives
    f_i = w_i / W F + w_i alpha x r_i, with r_i the position from the weighted centroid and
    alpha = J^-1 M_c, J = sum w_i (|r_i|^2 I - r_i r_i^T), M_c the moment of the load about the
    centroid; the nodal forces then have exactly the resultant F and the moment M_c (the rule of a
    distributing coupling, e.g. Abaqus *COUPLING, DISTRIBUTING).

    Parameters
    ----------
    points : (n, 3), faces : (k, 3)
        The loaded face (e.g. the tip section).
    force : (3,)
        Resultant force, N.
    point_of_action : (3,)
        Where the force acts, m.
    moment : (3,)
        An extra couple, N m.
    """
    n = len(points) if n_points is None else n_points
    area, _ = face_areas_and_normals(points, faces)
    weights = np.zeros(len(points))
    np.add.at(weights, faces.ravel(), np.repeat(area / 3.0, 3))
    loaded = np.flatnonzero(weights > 0)
    w = weights[loaded]
    centroid = (w[:, None] * points[loaded]).sum(axis=0) / w.sum()
    r = points[loaded] - centroid
    force = np.asarray(force, dtype=float)
    total_moment = np.cross(np.asarray(point_of_action, dtype=float) - centroid, force) + np.asarray(
        moment, dtype=float
    )
    inertia = np.einsum("i,ij,ik->jk", w, r, r)
    polar = np.trace(inertia) * np.eye(3) - inertia
    # J is positive definite for any set of non-collinear nodes (a face always is).
    alpha = np.linalg.solve(polar, total_moment)
    nodal = (w / w.sum())[:, None] * force[None, :] + w[:, None] * np.cross(alpha[None, :], r)
    out = np.zeros((n, 3))
    out[loaded] = nodal
    return out.ravel()
