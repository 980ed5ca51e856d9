"""Rigid motion of a section from the displacements of its contour points (the laser sheet, paper §2.2).

The experiment lights one section with a laser sheet, detects its contour and fits a rigid in-plane
motion by least squares. Here the same fit is made on the skin points of the section: small in-plane
displacements u_x = a + phi (z - z0), u_z = b - phi (x - x0) (a rotation phi about +y, nose-up
positive, and a translation), each point weighted by the contour length it represents so the fit
does not depend on how the mesh clusters its points. The vertical displacement is reported at a
reference point of the section (default: its mid-chord on the chord line).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.motion import StationMotion

__all__ = ["SectionMotion", "contour_weights", "fit_section_motion"]


@dataclass(frozen=True)
class SectionMotion(StationMotion):
    """The least-squares rigid motion of a section (a `hydrofoil.StationMotion`: y, the point where the
    displacement is evaluated, its displacement [ux, uy, uz] with uy the weighted mean spanwise motion,
    the twist) and how far the section's points depart from it.

    Attributes
    ----------
    rms_deviation
        Root-mean-square distance of the points from the fitted rigid motion, m (the section's own
        deformation).
    """

    rms_deviation: float


def contour_weights(points: FloatArray) -> FloatArray:
    """Contour length represented by each point of a closed section contour (n,), m.

    The points are ordered by their angle about their mean (a section is star-shaped about a point
    near its mid-chord) and each gets half the distance to its two neighbours.
    """
    p = np.asarray(points, dtype=float)
    center = p.mean(axis=0)
    angle = np.arctan2(p[:, 2] - center[2], p[:, 0] - center[0])
    order = np.argsort(angle)
    ordered = p[order]
    segment = np.linalg.norm(np.roll(ordered, -1, axis=0) - ordered, axis=1)
    weights_ordered = 0.5 * (segment + np.roll(segment, 1))
    weights = np.empty(len(p))
    weights[order] = weights_ordered
    return weights


def fit_section_motion(
    points: ArrayLike, displacements: ArrayLike, reference_point: ArrayLike, weights: ArrayLike | None = None
) -> SectionMotion:
    """Fit a rigid in-plane motion to section points.

    Parameters
    ----------
    points : (n, 3)
        Undeformed positions of the section's contour points, m (all at one span station).
    displacements : (n, 3)
        Their displacements, m.
    reference_point : (3,)
        Point at which the translation is reported, m.
    weights : (n,), optional
        Point weights (default: `contour_weights`).
    """
    p = np.asarray(points, dtype=float)
    u = np.asarray(displacements, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 3 or u.shape != p.shape:
        raise InputError(
            "station points", f"expected (n >= 3, 3) points and displacements, got {p.shape} and {u.shape}"
        )
    w = contour_weights(p) if weights is None else np.asarray(weights, dtype=float)
    w = w / w.sum()
    center = w @ p
    dx, dz = p[:, 0] - center[0], p[:, 2] - center[2]
    mean = w @ u
    twist = float(np.sum(w * (u[:, 0] * dz - u[:, 2] * dx)) / np.sum(w * (dx * dx + dz * dz)))
    fitted_x = mean[0] + twist * dz
    fitted_z = mean[2] - twist * dx
    rms = float(np.sqrt(np.sum(w * ((u[:, 0] - fitted_x) ** 2 + (u[:, 2] - fitted_z) ** 2))))
    reference = np.asarray(reference_point, dtype=float)
    displacement = np.array(
        [
            mean[0] + twist * (reference[2] - center[2]),
            mean[1],
            mean[2] - twist * (reference[0] - center[0]),
        ]
    )
    return SectionMotion(
        y=float(np.mean(p[:, 1])),
        point=reference,
        displacement=displacement,
        twist=twist,
        rms_deviation=rms,
    )
