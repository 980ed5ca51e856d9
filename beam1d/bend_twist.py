"""The bend-twist ratio of a foil beam: slope of the station twist against its vertical displacement.

The seed paper (§4.3, Table 4) plots the measured twist against the vertical displacement at 1.19 m
over its load sweep and calls the slope the bend-twist ratio (BTR, deg/m; 24.7 measured, 31.6 for its
3D model, 35.2 for its 1D model). Here the family of loads is a set of `tip-force` loads through one
chordwise position: each is solved, and the BTR is the least-squares slope of twist (deg) against
vertical displacement (m) at the station (`hydrofoil.fit_bend_twist`), both taken at the mid-chord
point on the chord line. For
the linear beam the response is proportional to the load and two loads determine the slope exactly;
for the nonlinear beam small loads give the same slope.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from beam1d.loads import named_loads
from beam1d.model import BeamModel
from beam1d.reconstruction import station_motion
from beam1d.settings import BeamSettings
from beam1d.solver import solve
from foiltools.errors import InputError
from hydrofoil.bend_twist import fit_bend_twist
from hydrofoil.case import Case
from hydrofoil.loads import LoadCase, LoadKind

__all__ = ["BendTwistRatio", "bend_twist_ratio"]


@dataclass(frozen=True)
class BendTwistRatio:
    """The bend-twist ratio and the solves it comes from.

    Attributes
    ----------
    ratio_deg_per_m
        Slope of the twist (deg, nose-up) against the vertical displacement (m, up) at the station.
    station_y
        Span station, m.
    chord_fraction
        x/c of the tip forces' line of action.
    forces
        Tip forces FZ of the family, N.
    vertical_displacements, twists_deg
        Station responses of each load, m and deg.
    """

    ratio_deg_per_m: float
    station_y: float
    chord_fraction: float
    forces: tuple[float, ...]
    vertical_displacements: tuple[float, ...]
    twists_deg: tuple[float, ...]

    @property
    def method(self) -> str:
        """One line saying how the ratio was computed."""
        loads = ", ".join(f"tip-force:{f:g}@{self.chord_fraction:g}" for f in self.forces)
        return (
            f"least-squares slope of twist against vertical displacement at the mid-chord of y = {self.station_y:g} m "
            f"over the loads {loads}"
        )


def bend_twist_ratio(
    model: BeamModel,
    case: Case,
    *,
    chord_fraction: float = 0.25,
    forces: Sequence[float] = (10.0, 20.0),
    settings: BeamSettings = BeamSettings(),
    station_y: float | None = None,
) -> BendTwistRatio:
    """Bend-twist ratio of the beam from a family of tip forces (module docstring).

    Parameters
    ----------
    model
        A beam built for ``case``.
    chord_fraction
        x/c of the tip forces' line of action.
    forces
        At least two distinct tip forces, N.
    settings
        Solver settings (nonlinear or linear, load steps, Newton tolerance).
    station_y
        Station, m (default ``case.station_y``).
    """
    values = [float(f) for f in forces]
    if len(set(values)) < 2:
        raise InputError("forces", f"expected at least two distinct tip forces, got {forces!r}")
    y = case.station_y if station_y is None else float(station_y)
    point = case.foil.chord_midpoint(y)
    displacements, twists = [], []
    for force in values:
        load = LoadCase(LoadKind.TIP_FORCE, force, chord_fraction)
        solution = solve(model, named_loads(model, case, load), settings)
        station = station_motion(solution, y, point)
        displacements.append(station.vertical_displacement)
        twists.append(station.twist_deg)
    slope = fit_bend_twist(displacements, twists).ratio_deg_per_m
    return BendTwistRatio(slope, y, chord_fraction, tuple(values), tuple(displacements), tuple(twists))
