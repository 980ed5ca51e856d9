"""Closed outer contours of cross-sections: NACA profiles, rectangles, circles, any polyline.

A `Contour` follows the conventions of `hydrofoil.geometry.Profile`: points in the section plane
(x, z), counter-clockwise with x to the right and z up (the view from the root toward the tip), not
repeated at the end. Point 0 starts the arc-length fraction used by skin regions (the trailing edge of a
foil) and ``leading_edge_index`` splits the contour into the "upper" part (points 0 .. LE) and the
"lower" part (LE .. end) used by x/c skin regions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.geometry import NacaProfile, Profile, polygon_properties

__all__ = [
    "Contour",
    "circle_contour",
    "contour_from_profile",
    "naca_contour",
    "polyline_contour",
    "rectangle_contour",
    "segments_intersections",
]


def segments_intersections(points: FloatArray, closed: bool = True) -> list[tuple[int, int]]:
    """Pairs (i, j), i < j, of non-adjacent segments of a polyline that touch or cross.

    Parameters
    ----------
    points : (n, 2)
        Polyline vertices; segment i runs from point i to point i + 1 (and n - 1 to 0 when closed).
    closed
        Whether the last point connects back to the first.

    Notes
    -----
    Two segments can only meet when their midpoints are closer than the longest segment, so the
    candidates come from a k-d tree of midpoints and only those are tested (orientation signs).
    """
    p = np.asarray(points, dtype=float)
    q = np.roll(p, -1, axis=0) if closed else p[1:]
    p = p if closed else p[:-1]
    n = len(p)
    d = q - p
    lengths = np.linalg.norm(d, axis=1)
    scale = float(np.ptp(np.vstack([p, q]), axis=0).max()) or 1.0
    tolerance = 1e-15 * scale * scale  # an area, m^2
    pairs = cKDTree(0.5 * (p + q)).query_pairs(float(lengths.max()) * (1 + 1e-9), output_type="ndarray")
    if not len(pairs):
        return []
    a, b = pairs[:, 0], pairs[:, 1]
    adjacent = np.abs(a - b) == 1
    if closed:
        adjacent |= np.abs(a - b) == n - 1
    a, b = a[~adjacent], b[~adjacent]

    low, high = np.minimum(p, q), np.maximum(p, q)
    boxes_overlap = np.all((low[a] <= high[b] + 1e-12 * scale) & (low[b] <= high[a] + 1e-12 * scale), axis=1)
    a, b = a[boxes_overlap], b[boxes_overlap]

    def orientation(u: NDArray, v: NDArray, w: NDArray) -> NDArray:
        """Twice the signed area of (u, v, w), snapped to 0 below the area tolerance."""
        value = (v[:, 0] - u[:, 0]) * (w[:, 1] - u[:, 1]) - (v[:, 1] - u[:, 1]) * (w[:, 0] - u[:, 0])
        return np.where(np.abs(value) <= tolerance, 0.0, value)

    o1 = orientation(p[a], q[a], p[b])
    o2 = orientation(p[a], q[a], q[b])
    o3 = orientation(p[b], q[b], p[a])
    o4 = orientation(p[b], q[b], q[a])
    crossing = (np.sign(o1) * np.sign(o2) <= 0) & (np.sign(o3) * np.sign(o4) <= 0)
    # collinear, disjoint segments pass the sign test with zeros: keep them only when they overlap
    collinear = (o1 == 0) & (o2 == 0)
    if collinear.any():
        direction = d[a]
        s_p = np.einsum("ij,ij->i", p[b] - p[a], direction)
        s_q = np.einsum("ij,ij->i", q[b] - p[a], direction)
        length2 = np.einsum("ij,ij->i", direction, direction)
        apart = (np.maximum(s_p, s_q) < 0) | (np.minimum(s_p, s_q) > length2)
        crossing &= ~(collinear & apart)
    hits = sorted(zip(np.minimum(a, b)[crossing].tolist(), np.maximum(a, b)[crossing].tolist(), strict=True))
    return hits


def _signed_area(points: FloatArray) -> float:
    """Shoelace area (positive counter-clockwise), m^2."""
    q = np.roll(points, -1, axis=0)
    return float(0.5 * np.sum(points[:, 0] * q[:, 1] - q[:, 0] * points[:, 1]))


@dataclass(frozen=True)
class Contour:
    """A closed, simple, counter-clockwise outer contour of a section.

    Attributes
    ----------
    points : (n, 2)
        Vertices (x, z), m, counter-clockwise, not repeated.
    leading_edge_index
        Index of the leading-edge vertex (splits "upper" 0..LE from "lower" LE..n-1).
    name
        Label for messages.

    Raises
    ------
    InputError
        Fewer than three distinct points, non-finite values, repeated consecutive points, a clockwise
        orientation, or a self-intersecting contour.
    """

    points: FloatArray
    leading_edge_index: int
    name: str = "contour"

    def __post_init__(self) -> None:
        p = np.asarray(self.points, dtype=float)
        field = f"{self.name}.points"
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
            raise InputError(field, f"expected (n >= 3, 2) points, got shape {p.shape}")
        if not np.all(np.isfinite(p)):
            raise InputError(field, "contour points must be finite")
        if np.allclose(p[0], p[-1]):
            p = p[:-1]
        lengths = np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1)
        extent = float(np.ptp(p, axis=0).max())
        if extent <= 0 or np.any(lengths <= 1e-12 * extent):
            raise InputError(field, f"repeated consecutive point at index {int(np.argmin(lengths))}")
        if not (0 <= self.leading_edge_index < len(p)):
            raise InputError(
                f"{self.name}.leading_edge_index", f"expected 0..{len(p) - 1}, got {self.leading_edge_index}"
            )
        hits = segments_intersections(p)
        if hits:
            i, j = hits[0]
            raise InputError(
                field,
                f"the contour intersects itself ({len(hits)} crossing(s), e.g. segment {i} near "
                f"({p[i, 0]:.6g}, {p[i, 1]:.6g}) m crosses segment {j} near ({p[j, 0]:.6g}, {p[j, 1]:.6g}) m)",
            )
        area = _signed_area(p)
        if area <= 0:
            raise InputError(
                field, "the contour must run counter-clockwise in the (x, z) plane (use polyline_contour to reorder)"
            )
        object.__setattr__(self, "points", p)

    @property
    def area(self) -> float:
        """Enclosed area, m^2."""
        return polygon_properties(self.points)[0]

    @property
    def perimeter(self) -> float:
        """Contour length, m."""
        return polygon_properties(self.points)[2]

    @property
    def chord(self) -> float:
        """Extent along x, m."""
        return float(np.ptp(self.points[:, 0]))

    def arc_length(self) -> FloatArray:
        """Arc length (n + 1,) from point 0 to each vertex and back to point 0, m."""
        lengths = np.linalg.norm(np.roll(self.points, -1, axis=0) - self.points, axis=1)
        return np.concatenate([[0.0], np.cumsum(lengths)])

    def turning_angles(self) -> FloatArray:
        """Signed turning angle (n,) at each vertex, rad (positive = left turn = convex corner)."""
        incoming = self.points - np.roll(self.points, 1, axis=0)
        outgoing = np.roll(self.points, -1, axis=0) - self.points
        cross = incoming[:, 0] * outgoing[:, 1] - incoming[:, 1] * outgoing[:, 0]
        dot = np.einsum("ij,ij->i", incoming, outgoing)
        return np.arctan2(cross, dot)

    def region_coordinates(self, arc_position: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
        """x/c, on-upper flag and arc fraction of points given by arc length from point 0 (m).

        These are the inputs of `hydrofoil.case.SkinRegion.contains`.
        """
        s = np.mod(np.asarray(arc_position, dtype=float), self.perimeter)
        arc = self.arc_length()
        x = np.interp(s, arc, np.append(self.points[:, 0], self.points[0, 0]))
        x_over_c = (x - self.points[:, 0].min()) / self.chord
        on_upper = s < arc[self.leading_edge_index]
        return x_over_c, on_upper, s / self.perimeter


def polyline_contour(points: ArrayLike, leading_edge_index: int | None = None, name: str = "polyline") -> Contour:
    """A contour from any closed polyline (either orientation; reordered counter-clockwise).

    Parameters
    ----------
    points : (n, 2)
        Vertices (x, z), m; the last may repeat the first.
    leading_edge_index
        Index (in ``points``) of the leading edge; default the vertex of smallest x.
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
        raise InputError(f"{name}.points", f"expected (n >= 3, 2) points, got shape {p.shape}")
    if np.allclose(p[0], p[-1]):
        p = p[:-1]
    le = int(np.argmin(p[:, 0])) if leading_edge_index is None else int(leading_edge_index)
    if _signed_area(p) < 0:
        # keep point 0 first and reverse the direction of travel
        order = np.concatenate([[0], np.arange(len(p) - 1, 0, -1)])
        p = p[order]
        le = int(np.nonzero(order == le)[0][0]) if 0 <= le < len(order) else le
    return Contour(p, le, name)


def contour_from_profile(profile: Profile, name: str = "profile") -> Contour:
    """The contour of a `hydrofoil.geometry.Profile` (same points and leading edge)."""
    return Contour(profile.points, profile.leading_edge_index, name)


def naca_contour(section: NacaProfile, chord: float, n_per_side: int = 400) -> Contour:
    """A NACA 4-digit contour of given chord (m), cosine-spaced, trailing edge first."""
    profile = Profile.from_naca(section, chord, n_per_side)
    return contour_from_profile(profile, f"NACA {section.designation}")


def rectangle_contour(width: float, height: float, center: ArrayLike = (0.0, 0.0)) -> Contour:
    """A rectangle of width (along x) and height (along z), m, starting at its right-hand lower corner.

    The leading edge is the left-hand upper corner, so x/c ranges and upper/lower surfaces read as on a
    foil whose trailing edge is on the right.
    """
    if not (width > 0 and height > 0 and math.isfinite(width) and math.isfinite(height)):
        raise InputError("rectangle", f"expected a width and height > 0 m, got {width!r} x {height!r}")
    cx, cz = np.asarray(center, dtype=float)
    w, h = 0.5 * width, 0.5 * height
    points = np.array([[cx + w, cz - h], [cx + w, cz + h], [cx - w, cz + h], [cx - w, cz - h]])
    return Contour(points, 2, "rectangle")


def circle_contour(radius: float, center: ArrayLike = (0.0, 0.0), n_points: int = 720) -> Contour:
    """A circle of radius (m) as a regular polygon, starting at the point of largest x.

    The inscribed polygon's area is short of pi r^2 by (2 pi / n)^2 / 6 relative: 1.3e-5 for 720 points.
    """
    if not (radius > 0 and math.isfinite(radius)):
        raise InputError("circle.radius", f"expected a radius > 0 m, got {radius!r}")
    if not (isinstance(n_points, int) and n_points >= 8):
        raise InputError("circle.n_points", f"expected an integer >= 8, got {n_points!r}")
    angle = np.linspace(0.0, 2 * np.pi, n_points, endpoint=False)
    cx, cz = np.asarray(center, dtype=float)
    points = np.column_stack([cx + radius * np.cos(angle), cz + radius * np.sin(angle)])
    return Contour(points, n_points // 2, "circle")
