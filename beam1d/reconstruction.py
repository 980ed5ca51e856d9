"""The 3D foil rebuilt from the beam solution, and the outputs at span stations (seed paper §3.4.2).

A point of the undeformed foil is projected on its closest element (`project_onto_reference_line`);
its section moves rigidly with the reference line at the foot X_p of the projection:

    x' = X_p + u(xi) + R(xi) (x - X_p)       (nonlinear: finite rotations)
    x' = x + u(xi) + theta(xi) x (x - X_p)     (linear: small rotations)

with the element's linear shape functions for u and theta, and for the finite rotations the geodesic
R(xi) = R1 exp(xi log(R1^T R2)) (the interpolation of the geometrically exact element). Sections
do not deform in their plane (the paper: "the sections of the foil have a rigid body motion").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from beam1d.loads import project_onto_reference_line
from beam1d.rotations import exp_map, hat, log_map
from beam1d.solver import BeamSolution, Kinematics
from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.motion import StationMotion

__all__ = ["BeamStationMotion", "displaced_points", "station_motion", "tip_motion"]


def _interpolated_motion(
    solution: BeamSolution, elements: NDArray[np.int64], xi: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Displacement (n, 3) and rotation (n, 3, 3) at positions xi of elements (linear: I + hat(theta))."""
    first, second = elements, elements + 1
    weight = xi[:, None]
    displacement = (1.0 - weight) * solution.displacements[first] + weight * solution.displacements[second]
    if solution.kinematics is Kinematics.LINEAR:
        theta = (1.0 - weight) * solution.rotation_vectors[first] + weight * solution.rotation_vectors[second]
        return displacement, np.eye(3) + hat(theta)
    r1, r2 = solution.rotations[first], solution.rotations[second]
    relative = log_map(np.swapaxes(r1, 1, 2) @ r2)
    return displacement, r1 @ exp_map(weight * relative)


def displaced_points(solution: BeamSolution, points: ArrayLike) -> FloatArray:
    """Displaced positions (n, 3) of points of the undeformed foil, m.

    Parameters
    ----------
    solution
        A linear or nonlinear beam solution.
    points : (n, 3)
        Points in the reference configuration (the foil frame), m.
    """
    x = np.asarray(points, dtype=float).reshape(-1, 3)
    elements, xi, feet = project_onto_reference_line(solution.model, x)
    displacement, rotation = _interpolated_motion(solution, elements, xi)
    arms = x - feet
    return feet + displacement + np.einsum("nij,nj->ni", rotation, arms)


@dataclass(frozen=True)
class BeamStationMotion(StationMotion):
    """The motion of one span station of the beam (a `hydrofoil.StationMotion`: y, tracked point, its
    displacement, twist) with the beam's own.

    Attributes
    ----------
    reference_displacement : (3,)
        Displacement of the reference line (shear center) at the station, m.
    rotation : (3, 3)
        Rotation of the section (I + hat(theta) for a linear solution).
    """

    reference_displacement: FloatArray
    rotation: FloatArray


def _twist(solution: BeamSolution, element: int, rotation: FloatArray) -> float:
    chord = solution.model.frames[element][:, 0]  # the section's chord axis (LE -> TE)
    reference = np.arctan2(-chord[2], chord[0])
    if solution.kinematics is Kinematics.LINEAR:
        # linearisation of atan2(-c_z, c_x) with dc = theta x c
        change = (rotation - np.eye(3)) @ chord
        return float((-change[2] * chord[0] + chord[2] * change[0]) / (chord[0] ** 2 + chord[2] ** 2))
    current = rotation @ chord
    return float(np.angle(np.exp(1j * (np.arctan2(-current[2], current[0]) - reference))))


def station_motion(solution: BeamSolution, y: float, point: ArrayLike | None = None) -> BeamStationMotion:
    """Displacement and twist of the section at span coordinate ``y``.

    Parameters
    ----------
    y
        Global y of the station, m, within the reference line's extent.
    point : (3,), optional
        A point of that section in the reference configuration whose displacement is reported
        (e.g. the mid-chord on the chord line); default: the reference line's point at the station.
    """
    model = solution.model
    node_y = model.nodes[:, 1]
    if not (node_y.min() - 1e-12 <= y <= node_y.max() + 1e-12) or np.any(np.diff(node_y) <= 0):
        raise InputError("station_y", f"expected y in [{node_y.min():g}, {node_y.max():g}] m, got {y}")
    element = int(np.clip(np.searchsorted(node_y, y) - 1, 0, model.n_elements - 1))
    xi = float(np.clip((y - node_y[element]) / (node_y[element + 1] - node_y[element]), 0.0, 1.0))
    displacement, rotation = _interpolated_motion(solution, np.array([element]), np.array([xi]))
    foot = model.nodes[element] + xi * (model.nodes[element + 1] - model.nodes[element])
    tracked = foot if point is None else np.asarray(point, dtype=float).reshape(3)
    moved = foot + displacement[0] + rotation[0] @ (tracked - foot)
    motion = moved - tracked
    return BeamStationMotion(
        y=float(y),
        point=tracked,
        displacement=motion,
        twist=_twist(solution, element, rotation[0]),
        reference_displacement=displacement[0],
        rotation=rotation[0],
    )


def tip_motion(solution: BeamSolution, point: ArrayLike | None = None) -> BeamStationMotion:
    """`station_motion` at the last node (the tip)."""
    return station_motion(solution, float(solution.model.nodes[-1, 1]), point)
