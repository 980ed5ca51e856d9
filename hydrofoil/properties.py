"""Mass, buoyancy and net weight of the foil (thin-wall bookkeeping of the skin).

The skin area of a section is taken as the sum over the contour of (arc length x laminate thickness)
and the core fills the rest of the enclosed area. This thin-wall rule errs by about t/R of the skin
area (0.1 % of the mass here); the finite element section analysis gives the meshed value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson

from hydrofoil.case import Case

__all__ = ["SectionSummary", "net_upward_force", "section_summary"]


@dataclass(frozen=True)
class SectionSummary:
    """Per-length properties of one section.

    Attributes
    ----------
    area
        Enclosed (displaced) area, m^2.
    perimeter
        Contour length, m.
    skin_area
        Area of the skin, m^2.
    mass_per_length
        kg/m.
    weight_per_length
        m g, N/m (downward).
    buoyancy_per_length
        rho_water g A, N/m (upward; the whole section is submerged).
    centroid
        Area centroid (x, z) in the section frame (buoyancy center), m.
    """

    area: float
    perimeter: float
    skin_area: float
    mass_per_length: float
    weight_per_length: float
    buoyancy_per_length: float
    centroid: np.ndarray

    @property
    def net_upward_per_length(self) -> float:
        """Buoyancy minus weight, N/m."""
        return self.buoyancy_per_length - self.weight_per_length


def section_summary(case: Case, y: float = 0.0, n_per_side: int = 400) -> SectionSummary:
    """Mass and buoyancy per unit span at station y (m)."""
    profile = case.profile(y, n_per_side)
    lengths = np.linalg.norm(np.roll(profile.points, -1, axis=0) - profile.points, axis=1)
    region = case.skin.classify(profile)
    laminates = [r.laminate for r in case.skin.regions]
    thickness = np.array([laminates[i].thickness for i in region])
    areal_mass = np.array([laminates[i].areal_mass for i in region])
    skin_area = float(np.sum(lengths * thickness))
    core_density = case.core.density if case.core is not None else 0.0
    mass = float(np.sum(lengths * areal_mass)) + core_density * (profile.area - skin_area)
    g = case.water.gravity
    return SectionSummary(
        area=profile.area,
        perimeter=profile.perimeter,
        skin_area=skin_area,
        mass_per_length=mass,
        weight_per_length=mass * g,
        buoyancy_per_length=case.water.density * g * profile.area,
        centroid=profile.centroid,
    )


def net_upward_force(case: Case, n_stations: int = 9) -> float:
    """Total buoyancy minus weight of the foil, N (Simpson over the span; exact for linear taper)."""
    y = np.linspace(0.0, case.foil.span, n_stations)
    per_length = np.array([section_summary(case, float(yi), 200).net_upward_per_length for yi in y])
    return float(simpson(per_length, x=y))
