"""Strip-theory lift on a straight foil: the classic model of static divergence (a `FluidModel`).

Each of n equal strips of the span carries the lift l = q c dy a (alpha + theta), vertical (+z of the
foil frame), at the load line a distance e ahead of the reference axis (e > 0: ahead, toward the
leading edge), where theta is the strip's current nose-up twist. With a cantilever of torsional
stiffness GJ this gives the divergence dynamic pressure q_D = pi^2 GJ / (4 e c a L^2) (Bisplinghoff,
Ashley & Halfman 1955, §8-2; Hodges & Pierce 2011, §5.2) and, with bend-twist coupling, the closed
forms derived in tests/test_coupling_divergence.py.

The model sees the structure only through two probe points per strip, a distance ``probe`` ahead of
and behind the axis on the chord line: the strip's twist is the slope of the line through them after
deformation, theta = (z_front - z_back) / (x_back - x_front) (the linearised twist: the model is linear
in theta, and this makes it exactly linear in the displacements of a linear structure). Its faces are the strips (one
load point each), and it gives forces only (no pressure), so it couples to the beam through
`coupling.transfer.forces.FaceForces`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coupling.interfaces import FloatArray, FluidLoads
from foiltools.errors import InputError

__all__ = ["StripTheory"]


@dataclass(frozen=True)
class StripTheory:
    """Linear strip theory on a straight foil along +y from the clamp.

    Attributes
    ----------
    span
        L, m.
    chord
        c, m.
    n_strips
        Number of equal strips.
    dynamic_pressure
        q = rho U^2 / 2, Pa.
    angle_of_attack_deg
        Rigid angle of attack alpha (nose-up positive), deg.
    axis_x
        Chordwise position (foil frame x) of the reference axis, m.
    load_offset
        e: distance of the load line ahead of the axis, m.
    lift_slope
        a = dC_l/d alpha, per radian.
    probe
        Distance of the probe points ahead of and behind the axis, m (default chord / 4).
    """

    span: float
    chord: float
    n_strips: int
    dynamic_pressure: float
    angle_of_attack_deg: float
    axis_x: float
    load_offset: float
    lift_slope: float = 2.0 * math.pi
    probe: float | None = None

    def __post_init__(self) -> None:
        if not (self.span > 0 and self.chord > 0):
            raise InputError("strip.geometry", f"expected span and chord > 0 m, got {self.span}, {self.chord}")
        if not (isinstance(self.n_strips, int) and self.n_strips >= 1):
            raise InputError("strip.n_strips", f"expected a positive integer, got {self.n_strips!r}")
        if not self.dynamic_pressure >= 0:
            raise InputError("strip.dynamic_pressure", f"expected q >= 0 Pa, got {self.dynamic_pressure}")
        if self.probe is not None and not self.probe > 0:
            raise InputError("strip.probe", f"expected a probe distance > 0 m, got {self.probe}")

    @property
    def probe_distance(self) -> float:
        """Distance of the probe points from the axis, m."""
        return self.probe if self.probe is not None else 0.25 * self.chord

    @property
    def strip_width(self) -> float:
        """dy, m."""
        return self.span / self.n_strips

    @property
    def strip_y(self) -> FloatArray:
        """Span position (n_strips,) of the strip centers, m."""
        return (np.arange(self.n_strips) + 0.5) * self.strip_width

    @property
    def reference_vertices(self) -> FloatArray:
        """Probe points (2 n_strips, 3): the front points of every strip, then the back points, m."""
        y = self.strip_y
        zeros = np.zeros_like(y)
        front = np.column_stack([np.full_like(y, self.axis_x - self.probe_distance), y, zeros])
        back = np.column_stack([np.full_like(y, self.axis_x + self.probe_distance), y, zeros])
        return np.vstack([front, back])

    @property
    def load_points(self) -> FloatArray:
        """Undeformed load points (n_strips, 3) on the load line, m."""
        y = self.strip_y
        return np.column_stack([np.full_like(y, self.axis_x - self.load_offset), y, np.zeros_like(y)])

    def twist(self, vertices: FloatArray) -> FloatArray:
        """Linearised nose-up twist (n_strips,) for displaced probe points (2 n_strips, 3), rad.

        The slope of the chord line through the probe points (tan of the rotation of a rigid strip).
        """
        points = np.asarray(vertices, dtype=float)
        front, back = points[: self.n_strips], points[self.n_strips :]
        return (front[:, 2] - back[:, 2]) / (back[:, 0] - front[:, 0])

    def solve(self, vertices: FloatArray) -> FluidLoads:
        """Strip lifts for the probe points moved to ``vertices`` (2 n_strips, 3)."""
        points = np.asarray(vertices, dtype=float)
        if points.shape != (2 * self.n_strips, 3):
            raise InputError("strip.vertices", f"expected shape {(2 * self.n_strips, 3)}, got {points.shape}")
        front, back = points[: self.n_strips], points[self.n_strips :]
        angle = math.radians(self.angle_of_attack_deg) + self.twist(points)
        area = self.chord * self.strip_width
        lift = self.dynamic_pressure * area * self.lift_slope * angle
        forces = np.zeros((self.n_strips, 3))
        forces[:, 2] = lift
        # The load point of each strip follows the line through its probe points.
        fraction = (self.probe_distance - self.load_offset) / (2.0 * self.probe_distance)
        centers = front + fraction * (back - front)
        area_vectors = np.zeros((self.n_strips, 3))
        area_vectors[:, 2] = area
        total = forces.sum(axis=0)
        reference_area = self.chord * self.span
        cl = float(total[2] / (self.dynamic_pressure * reference_area)) if self.dynamic_pressure > 0 else 0.0
        return FluidLoads(
            vertices=points,
            centers=centers,
            area_vectors=area_vectors,
            forces=forces,
            total_force=total,
            lift_coefficient=cl,
        )
