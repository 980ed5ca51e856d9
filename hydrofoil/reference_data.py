"""The seed paper's reference numbers: the measurement station, the validation condition, Table 4.

A. Faye, B. Augier, M. Durand, N. Bouquet, A. Ducoin, "Fluid-structure interactions response of a
composite hydrofoil modelled with 1D beam finite elements", J. Sailing Technology 9(1), 2024.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

__all__ = [
    "PAPER_BEND_TWIST_CORRECTION",
    "PAPER_BEND_TWIST_RATIOS",
    "PAPER_STATION_Y_M",
    "PAPER_VALIDATION_DEPTH_RATIO",
    "PAPER_VALIDATION_SPEED_M_S",
]

#: §2.2: twist and vertical displacement are measured by a laser sheet at 1.19 m from the clamp.
PAPER_STATION_Y_M = 1.19
#: §4.3: the validation sweep (alpha from -4 to 4 deg) at U = 0.8 m/s, h/c = 2.76.
PAPER_VALIDATION_SPEED_M_S = 0.8
PAPER_VALIDATION_DEPTH_RATIO = 2.76
#: Table 4: bend-twist ratio beta (deg/m), the slope of the station twist against the station vertical
#: displacement over the validation sweep.
PAPER_BEND_TWIST_RATIOS: Mapping[str, float] = MappingProxyType(
    {"experiment": 24.7, "abaqus_3d": 31.6, "abaqus_1d": 35.2}
)
#: §4.3: K45 x 0.74 brings the 1D model's bend-twist ratio onto the measured one.
PAPER_BEND_TWIST_CORRECTION = 0.74
