"""What the 1D-vs-3D comparison is made of: model outcomes, their fields, and the numbers drawn from them.

Everything here is model-independent and pure: the outcomes come from `foilfsi.studies.compare_models`
(which calls the solvers), and `foilfsi.studies.compare` orchestrates, writes and records.

Signs and frames follow docs/conventions.md: foil frame, vertical displacement positive up (+z), twist
positive nose-up (a positive rotation about +y). Relative differences are taken with the 3D model as
the reference: (1D - 3D) / |3D|.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "PAPER_BEND_TWIST_RATIOS",
    "FaceField",
    "ModelFields",
    "ModelOutcome",
    "SurfaceState",
    "bend_twist_ratio",
    "relative_difference",
    "rigid_section_fit",
    "spanwise_response",
]

FloatArray = NDArray[np.float64]

# Seed paper, Table 4: bend-twist ratio beta (deg/m), slope of the station twist against the station
# vertical displacement over the alpha sweep at h/c = 2.76, U = 0.8 m/s.
PAPER_BEND_TWIST_RATIOS: Mapping[str, float] = {"experiment": 24.7, "abaqus_3d": 31.6, "abaqus_1d": 35.2}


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
    """Panels with one value per panel (BEM pressure on the foil, free-surface elevation).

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
    """The fields of one solved model, kept in memory for the recording (never in the JSON).

    Attributes
    ----------
    surface
        The 3D skin, or the 1D model's reconstructed surface.
    centreline : (k, 3) or None
        Undeformed beam reference line (1D model), m.
    centreline_displacement : (k, 3) or None
        Its displacement, m.
    pressure, free_surface
        BEM fields of an FSI run, in the flow frame (free surface z = 0, foil pitched and immersed).
    iterations
        Snapshots of the FSI iterations, ``(iteration, fields)`` pairs (the same surfaces with that
        iteration's displacements and pressure), when they were kept.
    """

    surface: SurfaceState | None = None
    centreline: FloatArray | None = None
    centreline_displacement: FloatArray | None = None
    pressure: FaceField | None = None
    free_surface: FaceField | None = None
    iterations: tuple[tuple[int, ModelFields], ...] = ()

    def as_record_fields(self) -> dict[str, Any]:
        """The ``fields`` mapping of `foilfsi.recording.record_fsi` (final state)."""
        fields: dict[str, Any] = {}
        if self.surface is not None:
            fields["surface"] = {
                "vertices": self.surface.vertices,
                "triangles": self.surface.triangles,
                "displacement": self.surface.displacement,
            }
        if self.centreline is not None and self.centreline_displacement is not None:
            fields["centreline"] = self.centreline + self.centreline_displacement
        if self.pressure is not None:
            fields["panels"] = {
                "vertices": self.pressure.vertices,
                "faces": self.pressure.faces,
                "pressure": self.pressure.values,
            }
        if self.free_surface is not None:
            fields["free_surface"] = {
                "vertices": self.free_surface.vertices,
                "faces": self.free_surface.faces,
                "elevation": self.free_surface.values,
            }
        return fields


@dataclass(frozen=True)
class ModelOutcome:
    """One model run: the JSON-ready record (docs/cli.md keys) and its fields.

    Attributes
    ----------
    model
        ``"1d"`` or ``"3d"``.
    record
        The ``structure`` or ``fsi`` record of docs/cli.md (plus extras).
    fields
        Geometry for the recording.
    spanwise
        ``{"y_m": [...], "vertical_displacement_m": [...], "twist_deg": [...]}`` from `spanwise_response`.
    """

    model: str
    record: dict[str, Any]
    fields: ModelFields = field(default_factory=ModelFields)
    spanwise: dict[str, list[float]] = field(default_factory=dict)


def rigid_section_fit(
    points: ArrayLike, displacement: ArrayLike, tracked: ArrayLike, chord_direction: ArrayLike = (1.0, 0.0, 0.0)
) -> tuple[FloatArray, float]:
    """Best rigid motion of a set of points, as the experiment's laser sheet measures a section.

    The rotation R and translation minimising sum |x_i + u_i - (c' + R (x_i - c))|^2 (Kabsch's
    orthogonal Procrustes solution, exact for any rigid motion, finite rotations included) give the
    displacement of the ``tracked`` point and the twist: the change of the chord line's angle in the
    vertical (x, z) plane, nose-up positive, as `beam1d.station_response` defines it.

    Parameters
    ----------
    points, displacement : (n, 3)
        Positions (m) and displacements (m), n >= 3 not collinear.
    tracked : (3,)
        Point whose displacement is reported, m.
    chord_direction : (3,)
        The section's chord direction (leading edge to trailing edge) in the reference state.

    Returns
    -------
    displacement : (3,)
        Of the tracked point, m.
    twist
        rad, nose-up positive.
    """
    x = np.asarray(points, dtype=float)
    moved = x + np.asarray(displacement, dtype=float)
    centre, moved_centre = x.mean(axis=0), moved.mean(axis=0)
    covariance = (moved - moved_centre).T @ (x - centre)
    left, _, right = np.linalg.svd(covariance)
    sign = np.sign(np.linalg.det(left @ right)) or 1.0
    rotation = left @ np.diag([1.0, 1.0, sign]) @ right
    point = np.asarray(tracked, dtype=float)
    tracked_displacement = moved_centre + rotation @ (point - centre) - point
    chord = np.asarray(chord_direction, dtype=float)
    turned = rotation @ chord
    twist = np.arctan2(-turned[2], turned[0]) - np.arctan2(-chord[2], chord[0])
    return tracked_displacement, float(np.angle(np.exp(1j * twist)))


def spanwise_response(
    surface: SurfaceState,
    stations: ArrayLike,
    tracked: ArrayLike,
    min_points: int = 24,
    chord_directions: ArrayLike | None = None,
) -> dict[str, list[float]]:
    """Vertical displacement and twist along the span by rigid fits of the surface at stations.

    The same post-processing is applied to both models (the 3D skin and the 1D reconstructed
    surface), so the comparison does not depend on how each model reports its stations.

    Parameters
    ----------
    surface
        Surface and displacement.
    stations : (k,)
        Span stations y, m.
    tracked : (k, 3)
        The point of each station whose vertical displacement is reported (e.g. the mid-chord on the
        chord line), m.
    min_points
        A station takes the vertices nearest to it in y until it has at least this many (a whole
        layer of vertices when the mesh has one at the station; a thin slab otherwise).
    chord_directions : (k, 3), optional
        Reference chord direction of each station (default +x, an untwisted foil).

    Returns
    -------
    dict
        ``y_m``, ``vertical_displacement_m``, ``twist_deg`` (lists of k floats).
    """
    y_all = surface.vertices[:, 1]
    stations = np.asarray(stations, dtype=float).ravel()
    tracked = np.asarray(tracked, dtype=float).reshape(-1, 3)
    count = min(int(min_points), len(y_all))
    chords = (
        np.tile([1.0, 0.0, 0.0], (len(stations), 1))
        if chord_directions is None
        else np.asarray(chord_directions, dtype=float).reshape(-1, 3)
    )
    vertical, twist = [], []
    for y, point, chord in zip(stations, tracked, chords, strict=True):
        distance = np.abs(y_all - y)
        half_width = np.partition(distance, count - 1)[count - 1]
        members = distance <= half_width + 1e-9 * max(1.0, abs(float(y)))
        moved, angle = rigid_section_fit(surface.vertices[members], surface.displacement[members], point, chord)
        vertical.append(float(moved[2]))
        twist.append(float(np.degrees(angle)))
    return {"y_m": stations.tolist(), "vertical_displacement_m": vertical, "twist_deg": twist}


def relative_difference(value_1d: float, value_3d: float) -> float:
    """(1D - 3D) / |3D|; nan when the 3D value is zero or either is missing."""
    if value_1d is None or value_3d is None:
        return math.nan
    a, b = float(value_1d), float(value_3d)
    if not (math.isfinite(a) and math.isfinite(b)) or b == 0.0:
        return math.nan
    return (a - b) / abs(b)


def bend_twist_ratio(vertical_displacement: Sequence[float], twist_deg: Sequence[float]) -> dict[str, float]:
    """The bend-twist ratio beta: slope of twist (deg) against vertical displacement (m), least squares.

    Seed paper §4.3: the twist at the station plotted against its vertical displacement over the alpha
    sweep is a line whose slope is the BTR, beta in deg/m (Table 4).

    Returns
    -------
    dict
        ``beta_deg_per_m``, ``intercept_deg``, ``r_squared``, ``n_points`` (nan slope with fewer than
        two distinct displacements).
    """
    w = np.asarray(vertical_displacement, dtype=float)
    t = np.asarray(twist_deg, dtype=float)
    keep = np.isfinite(w) & np.isfinite(t)
    w, t = w[keep], t[keep]
    if len(w) < 2 or np.ptp(w) == 0.0:
        return {"beta_deg_per_m": math.nan, "intercept_deg": math.nan, "r_squared": math.nan, "n_points": len(w)}
    slope, intercept = np.polyfit(w, t, 1)
    residual = t - (slope * w + intercept)
    total = np.sum((t - t.mean()) ** 2)
    r_squared = 1.0 - float(np.sum(residual**2) / total) if total > 0 else 1.0
    return {
        "beta_deg_per_m": float(slope),
        "intercept_deg": float(intercept),
        "r_squared": r_squared,
        "n_points": len(w),
    }
