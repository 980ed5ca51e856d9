"""Foil geometry: NACA 4-digit profiles and the three-dimensional foil.

A profile lives in the section plane (x, z): x along the chord from the leading edge (x = 0) to the
trailing edge (x = chord), z up. Contours are closed polylines stored **without** repeating the first
point, ordered counter-clockwise in the (x, z) plane drawn with x to the right and z up (the view from
the root toward the tip): from the trailing edge along the upper surface to the leading edge and back
along the lower surface. The interior is then on the left of the direction of travel and outward
normals are (dz, -dx) / ds.

References
----------
I. H. Abbott and A. E. von Doenhoff, *Theory of Wing Sections*, Dover, 1959, §6.4 (NACA 4-digit
thickness and camber lines). The closed trailing edge uses -0.1036 for the x^4 coefficient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import simpson

from foiltools.arrays import FloatArray
from foiltools.errors import InputError

__all__ = [
    "Foil",
    "NacaProfile",
    "Profile",
    "naca_profile",
    "polygon_properties",
]


_THICKNESS_COEFFICIENTS_OPEN = (0.2969, -0.1260, -0.3516, 0.2843, -0.1015)
_THICKNESS_COEFFICIENTS_CLOSED = (0.2969, -0.1260, -0.3516, 0.2843, -0.1036)


def polygon_properties(points: FloatArray) -> tuple[float, FloatArray, float]:
    """Area, centroid and perimeter of a closed polygon.

    Parameters
    ----------
    points : (n, 2)
        Vertices in order (not repeated at the end).

    Returns
    -------
    area
        Signed area (positive when counter-clockwise in the (x, z) plane), m^2.
    centroid : (2,)
        Area centroid, m.
    perimeter
        m.
    """
    p = np.asarray(points, dtype=float)
    q = np.roll(p, -1, axis=0)
    cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    area = 0.5 * cross.sum()
    centroid = np.array([((p[:, 0] + q[:, 0]) * cross).sum(), ((p[:, 1] + q[:, 1]) * cross).sum()]) / (6 * area)
    perimeter = float(np.linalg.norm(q - p, axis=1).sum())
    return float(area), centroid, perimeter


@dataclass(frozen=True)
class NacaProfile:
    """A NACA 4-digit section of unit chord.

    Attributes
    ----------
    max_camber
        Maximum camber m as a fraction of chord (first digit / 100).
    camber_position
        Chordwise position p of the maximum camber as a fraction of chord (second digit / 10).
    thickness
        Maximum thickness t as a fraction of chord (last two digits / 100).
    closed_trailing_edge
        Use the closed trailing-edge coefficient (-0.1036) instead of the open one (-0.1015).
    """

    max_camber: float
    camber_position: float
    thickness: float
    closed_trailing_edge: bool = True

    def __post_init__(self) -> None:
        if not (0.0 < self.thickness <= 0.4):
            raise InputError("profile.thickness", f"expected a thickness ratio in (0, 0.4], got {self.thickness}")
        if not (0.0 <= self.max_camber <= 0.1):
            raise InputError("profile.max_camber", f"expected a camber ratio in [0, 0.1], got {self.max_camber}")
        if self.max_camber > 0 and not (0.05 <= self.camber_position <= 0.95):
            raise InputError(
                "profile.camber_position",
                f"expected a camber position in [0.05, 0.95] for a cambered section, got {self.camber_position}",
            )

    @property
    def designation(self) -> str:
        """The four digits, e.g. ``"0015"``."""
        return f"{round(self.max_camber * 100):d}{round(self.camber_position * 10):d}{round(self.thickness * 100):02d}"

    def half_thickness(self, x: FloatArray) -> FloatArray:
        """Half thickness y_t(x) of the unit-chord section (x in [0, 1])."""
        a0, a1, a2, a3, a4 = (
            _THICKNESS_COEFFICIENTS_CLOSED if self.closed_trailing_edge else _THICKNESS_COEFFICIENTS_OPEN
        )
        x = np.asarray(x, dtype=float)
        return 5.0 * self.thickness * (a0 * np.sqrt(x) + x * (a1 + x * (a2 + x * (a3 + x * a4))))

    def camber_line(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Camber z_c(x) and slope dz_c/dx of the unit-chord section."""
        x = np.asarray(x, dtype=float)
        m, p = self.max_camber, self.camber_position
        if m == 0.0:
            return np.zeros_like(x), np.zeros_like(x)
        fore = x < p
        zc = np.where(fore, m / p**2 * (2 * p * x - x**2), m / (1 - p) ** 2 * ((1 - 2 * p) + 2 * p * x - x**2))
        slope = np.where(fore, 2 * m / p**2 * (p - x), 2 * m / (1 - p) ** 2 * (p - x))
        return zc, slope

    def surfaces(self, n_per_side: int) -> tuple[FloatArray, FloatArray]:
        """Upper and lower surface points (n_per_side + 1, 2) of the unit section, LE to TE.

        The stations are cosine-spaced, x = (1 - cos(beta)) / 2, so points cluster at both edges.
        """
        beta = np.linspace(0.0, math.pi, n_per_side + 1)
        x = 0.5 * (1.0 - np.cos(beta))
        yt = self.half_thickness(x)
        zc, slope = self.camber_line(x)
        angle = np.arctan(slope)
        upper = np.column_stack([x - yt * np.sin(angle), zc + yt * np.cos(angle)])
        lower = np.column_stack([x + yt * np.sin(angle), zc - yt * np.cos(angle)])
        if self.closed_trailing_edge:
            upper[-1] = lower[-1] = [1.0, zc[-1]]
        return upper, lower


def naca_profile(designation: str, closed_trailing_edge: bool = True) -> NacaProfile:
    """Parse a NACA 4-digit designation such as ``"0015"`` or ``"NACA 2412"``."""
    digits = designation.upper().replace("NACA", "").strip()
    if len(digits) != 4 or not digits.isdigit():
        raise InputError("profile", f"expected a NACA 4-digit designation like '0015', got {designation!r}")
    m, p, t = int(digits[0]) / 100.0, int(digits[1]) / 10.0, int(digits[2:]) / 100.0
    if (m == 0) != (p == 0):
        raise InputError("profile", f"{designation!r}: camber and camber position must both be zero or both non-zero")
    return NacaProfile(m, p, t, closed_trailing_edge)


@dataclass(frozen=True)
class Profile:
    """A closed section contour of given chord, in the section plane (x, z).

    Attributes
    ----------
    points : (n, 2)
        Contour vertices, m, starting at the trailing edge, along the lower surface to the leading edge
        and back along the upper surface (not repeated). Counter-clockwise in the (x, z) plane.
    leading_edge_index
        Index of the leading-edge vertex in ``points``.
    """

    points: FloatArray
    leading_edge_index: int

    @classmethod
    def from_naca(cls, section: NacaProfile, chord: float, n_per_side: int = 100) -> Profile:
        """Contour of a NACA section with ``n_per_side`` cosine-spaced panels on each surface."""
        if not (isinstance(n_per_side, int) and n_per_side >= 4):
            raise InputError("n_per_side", f"expected an integer >= 4, got {n_per_side!r}")
        if not chord > 0:
            raise InputError("chord", f"expected a chord > 0 m, got {chord}")
        upper, lower = section.surfaces(n_per_side)
        # TE -> upper -> LE -> lower (TE not repeated when the trailing edge is closed).
        upper_part = upper[::-1]  # TE ... LE
        lower_part = lower[1:]  # after LE ... TE
        if section.closed_trailing_edge:
            lower_part = lower_part[:-1]
        points = np.vstack([upper_part, lower_part]) * chord
        return cls(points=points, leading_edge_index=n_per_side)

    def __post_init__(self) -> None:
        p = np.asarray(self.points, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
            raise InputError("profile.points", f"expected (n >= 3, 2) points, got shape {p.shape}")
        if not np.all(np.isfinite(p)):
            raise InputError("profile.points", "contour points must be finite")
        object.__setattr__(self, "points", p)

    @property
    def area(self) -> float:
        """Enclosed area, m^2."""
        return abs(polygon_properties(self.points)[0])

    @property
    def centroid(self) -> FloatArray:
        """Area centroid (x, z), m."""
        return polygon_properties(self.points)[1]

    @property
    def perimeter(self) -> float:
        """Contour length, m."""
        return polygon_properties(self.points)[2]

    @property
    def chord(self) -> float:
        """Chordwise extent x_max - x_min, m."""
        return float(self.points[:, 0].max() - self.points[:, 0].min())

    def thickness(self, n_samples: int = 4001) -> tuple[float, float]:
        """Maximum thickness (m) along z and its chordwise position x (m).

        The thickness at x is the extent in z of the contour's crossings of the vertical line at x.
        """
        p = self.points
        q = np.roll(p, -1, axis=0)
        x = np.linspace(p[:, 0].min(), p[:, 0].max(), n_samples)[1:-1]
        lo, hi = np.minimum(p[:, 0], q[:, 0]), np.maximum(p[:, 0], q[:, 0])
        crosses = (x[:, None] >= lo) & (x[:, None] <= hi) & (hi > lo)
        t = np.where(crosses, (x[:, None] - p[:, 0]) / np.where(hi > lo, q[:, 0] - p[:, 0], 1.0), 0.0)
        z = p[:, 1] + t * (q[:, 1] - p[:, 1])
        z_top = np.where(crosses, z, -np.inf).max(axis=1)
        z_bottom = np.where(crosses, z, np.inf).min(axis=1)
        i = int(np.argmax(z_top - z_bottom))
        return float(z_top[i] - z_bottom[i]), float(x[i])

    def outward_normals(self) -> FloatArray:
        """Outward unit normals (n, 2) of the contour segments (point i to point i + 1)."""
        d = np.roll(self.points, -1, axis=0) - self.points
        n = np.column_stack([d[:, 1], -d[:, 0]])
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    def segment_midpoints(self) -> FloatArray:
        """Midpoints (n, 2) of the contour segments."""
        return 0.5 * (self.points + np.roll(self.points, -1, axis=0))

    def arc_length(self) -> FloatArray:
        """Arc length (n,) from the trailing edge to each vertex along the contour, m."""
        d = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(d)])


@dataclass(frozen=True)
class Foil:
    """A straight foil: a section swept along the span, clamped at y = 0.

    The mid-chord line is straight along +y; the chord may taper linearly and the section may twist
    linearly (nose-up positive) about the mid-chord line.

    Attributes
    ----------
    section
        The NACA section.
    chord
        Root chord, m.
    span
        Span from the clamp (y = 0) to the tip, m.
    tip_chord_ratio
        Tip chord over root chord (1 for a prismatic foil).
    tip_twist_deg
        Geometric twist at the tip, nose-up positive, deg (0 at the root).
    """

    section: NacaProfile
    chord: float
    span: float
    tip_chord_ratio: float = 1.0
    tip_twist_deg: float = 0.0

    def __post_init__(self) -> None:
        if not (0.0 < self.chord <= 100.0):
            raise InputError("geometry.chord_m", f"expected a chord in (0, 100] m, got {self.chord}")
        if not (0.0 < self.span <= 1000.0):
            raise InputError("geometry.span_m", f"expected a span in (0, 1000] m, got {self.span}")
        if not (0.05 <= self.tip_chord_ratio <= 20.0):
            raise InputError("geometry.tip_chord_ratio", f"expected a ratio in [0.05, 20], got {self.tip_chord_ratio}")
        if not (-45.0 <= self.tip_twist_deg <= 45.0):
            raise InputError("geometry.tip_twist_deg", f"expected a twist in [-45, 45] deg, got {self.tip_twist_deg}")

    @property
    def is_prismatic(self) -> bool:
        """True when the section, chord and orientation do not vary along the span."""
        return self.tip_chord_ratio == 1.0 and self.tip_twist_deg == 0.0

    def chord_at(self, y: ArrayLike) -> FloatArray:
        """Chord (m) at span stations y (m): one station (a 0-d array back) or an array of them."""
        eta = np.asarray(y, dtype=float) / self.span
        return self.chord * (1.0 + (self.tip_chord_ratio - 1.0) * eta)

    def twist_at(self, y: ArrayLike) -> FloatArray:
        """Geometric twist (deg, nose-up positive) at span stations y (m)."""
        return self.tip_twist_deg * np.asarray(y, dtype=float) / self.span

    def profile_at(self, y: float, n_per_side: int = 100) -> Profile:
        """The section contour at station y in its own chord frame (LE at x = 0, untwisted), m."""
        return Profile.from_naca(self.section, float(self.chord_at(y)), n_per_side)

    def chord_midpoint(self, y: float) -> FloatArray:
        """The mid-chord point on the chord line of the section at span station y (3,), foil frame, m: the
        point whose displacement the experiment reports (seed paper §2.2).
        """
        return self.section_to_global(float(y), np.array([[0.5 * float(self.chord_at(y)), 0.0]]))[0]

    def section_to_global(self, y: float, points: FloatArray) -> FloatArray:
        """Map section-plane points (n, 2) at station y into the undeformed global frame (n, 3).

        The section's mid-chord is placed on x = root_chord / 2, z = 0 and the section is rotated
        by the local twist about the mid-chord line (nose-up positive, a rotation about +y).
        The case's angle of attack and depth are applied later, by the flow condition.
        """
        p = np.asarray(points, dtype=float)
        chord = float(self.chord_at(y))
        x_rel = p[:, 0] - 0.5 * chord
        theta = math.radians(float(self.twist_at(y)))
        c, s = math.cos(theta), math.sin(theta)
        x = 0.5 * self.chord + c * x_rel + s * p[:, 1]
        z = -s * x_rel + c * p[:, 1]
        return np.column_stack([x, np.full(len(p), float(y)), z])

    def volume(self, n_stations: int = 65) -> float:
        """Enclosed volume, m^3 (Simpson's rule over the span; exact for linear taper)."""
        y = np.linspace(0.0, self.span, n_stations if n_stations % 2 else n_stations + 1)
        area = Profile.from_naca(self.section, 1.0, 200).area * self.chord_at(y) ** 2
        return float(simpson(area, x=y))
