"""Water, flow conditions and the placement of the foil in the flow.

Two frames share the axes of docs/conventions.md (x downstream, y spanwise from the clamp, z up):

* the **foil frame**, in which the foil is built and the structural models work: leading edge at
  x = 0, chord line on z = 0, no angle of attack;
* the **flow frame**, with the free surface on z = 0: the foil frame rotated nose-up by alpha about the
  spanwise axis through mid-chord and lowered so that this axis sits at depth h.

`FlowCondition.to_flow_frame` and `FlowCondition.to_foil_frame` map points and vectors between them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foiltools.arrays import FloatArray
from foiltools.errors import InputError

__all__ = ["FlowCondition", "Water"]


@dataclass(frozen=True)
class Water:
    """The fluid and gravity.

    Attributes
    ----------
    density
        kg/m^3.
    gravity
        Acceleration of gravity g, m/s^2 (acting along -z of the flow frame).
    kinematic_viscosity
        m^2/s (for Reynolds numbers in reports only; the flow model is inviscid).
    """

    density: float = 1000.0
    gravity: float = 9.81
    kinematic_viscosity: float = 1.0e-6

    def __post_init__(self) -> None:
        if not (500.0 <= self.density <= 2000.0):
            raise InputError("water.density_kg_m3", f"expected a density in [500, 2000] kg/m^3, got {self.density}")
        if not (0.0 < self.gravity <= 100.0):
            raise InputError("water.gravity_m_s2", f"expected g in (0, 100] m/s^2, got {self.gravity}")
        if not (0.0 < self.kinematic_viscosity <= 1.0e-3):
            raise InputError(
                "water.kinematic_viscosity_m2_s",
                f"expected a viscosity in (0, 1e-3] m^2/s, got {self.kinematic_viscosity}",
            )


@dataclass(frozen=True)
class FlowCondition:
    """A steady test condition.

    Attributes
    ----------
    speed
        Free-stream speed U0 along +x, m/s.
    alpha_deg
        Angle of attack, nose-up positive, deg.
    depth
        Depth h of the mid-chord axis below the free surface, m.
    """

    speed: float
    alpha_deg: float
    depth: float

    def __post_init__(self) -> None:
        if not (0.0 <= self.speed <= 50.0):
            raise InputError("condition.speed_m_s", f"expected a speed in [0, 50] m/s, got {self.speed}")
        if not (-30.0 <= self.alpha_deg <= 30.0):
            raise InputError("condition.alpha_deg", f"expected an angle in [-30, 30] deg, got {self.alpha_deg}")
        if not (0.0 < self.depth <= 1.0e4):
            raise InputError("condition.depth_m", f"expected a depth in (0, 1e4] m, got {self.depth}")

    def froude_chord(self, chord: float, gravity: float = 9.81) -> float:
        """Chord Froude number U0 / sqrt(g c)."""
        return self.speed / math.sqrt(gravity * chord)

    def froude_depth(self, gravity: float = 9.81) -> float:
        """Depth Froude number U0 / sqrt(g h)."""
        return self.speed / math.sqrt(gravity * self.depth)

    def depth_ratio(self, chord: float) -> float:
        """H / c."""
        return self.depth / chord

    def dynamic_pressure(self, density: float) -> float:
        """Q = rho U0^2 / 2, Pa."""
        return 0.5 * density * self.speed**2

    def rotation(self) -> FloatArray:
        """Rotation (3, 3) from the foil frame to the flow frame: nose-up alpha about +y."""
        a = math.radians(self.alpha_deg)
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])

    def to_flow_frame(self, points: FloatArray, chord: float) -> FloatArray:
        """Foil-frame points (n, 3) -> flow-frame points; the mid-chord axis (x = chord/2, z = 0) goes to z = -h."""
        pivot = np.array([0.5 * chord, 0.0, 0.0])
        p = (np.asarray(points, dtype=float) - pivot) @ self.rotation().T
        return p + pivot + np.array([0.0, 0.0, -self.depth])

    def to_foil_frame(self, points: FloatArray, chord: float) -> FloatArray:
        """Inverse of `to_flow_frame`."""
        pivot = np.array([0.5 * chord, 0.0, 0.0])
        p = np.asarray(points, dtype=float) - pivot - np.array([0.0, 0.0, -self.depth])
        return p @ self.rotation() + pivot

    def vectors_to_foil_frame(self, vectors: FloatArray) -> FloatArray:
        """Rotate flow-frame vectors (n, 3) (forces, gravity) into the foil frame."""
        return np.asarray(vectors, dtype=float) @ self.rotation()

    def vectors_to_flow_frame(self, vectors: FloatArray) -> FloatArray:
        """Rotate foil-frame vectors (n, 3) (displacements, normals) into the flow frame."""
        return np.asarray(vectors, dtype=float) @ self.rotation().T
