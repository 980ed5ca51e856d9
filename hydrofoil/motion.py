"""The motion of a span station: what the experiment's laser sheet measures (seed paper §2.2).

Every structural model reports its sections the same way (docs/conventions.md): the displacement of
a tracked point of the section (the mid-chord point on the chord line at the measurement station) and
the twist, the rotation of the chord line in the vertical (x, z) plane, nose-up positive. The beam
(`beam1d.BeamStationMotion`, with its reference line's motion) and the 3D model
(`fem3d.SectionMotion`, a least-squares rigid fit of the section's skin points) extend it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from foiltools.arrays import FloatArray

__all__ = ["StationMotion"]


@dataclass(frozen=True)
class StationMotion:
    """The motion of the section at a span station.

    Attributes
    ----------
    y
        Span station, m from the clamp.
    point : (3,)
        The tracked point of the section in the reference configuration, m.
    displacement : (3,)
        Its displacement, m (foil frame).
    twist
        Rotation of the chord line in the vertical (x, z) plane, rad, nose-up positive.
    """

    y: float
    point: FloatArray
    displacement: FloatArray
    twist: float

    @property
    def vertical_displacement(self) -> float:
        """u_z of the tracked point, m, positive up."""
        return float(self.displacement[2])

    @property
    def twist_deg(self) -> float:
        """Twist, deg, nose-up positive."""
        return float(np.degrees(self.twist))

    def relative_to(self, reference: StationMotion) -> StationMotion:
        """The motion minus a reference one (the experiment's no-flow subtraction, paper §4.1)."""
        return StationMotion(
            self.y,
            self.point,
            np.asarray(self.displacement, dtype=float) - np.asarray(reference.displacement, dtype=float),
            self.twist - reference.twist,
        )
