"""What a compare run computes: the loads, the angles of each model, the mesh level, the panel counts.

`compare_settings` chooses them for the time budget (2 cores: the default run under 15 min, ``--quick``
under 3 min); each choice can be overridden.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from fem3d.settings import MeshLevel
from foilfsi.setup import CaseSetup
from hydrofoil.loads import LoadCase, parse_load

__all__ = ["COMPARE_LOADS", "CompareSettings", "coarse_flow", "compare_settings"]

#: The named structural loads of a comparison: weight and buoyancy, a tip force at the quarter chord
#: (bending and, through the bend-twist coupling, twist) and a tip torque (torsion).
COMPARE_LOADS = ("reference", "tip-force:100@0.25", "tip-torque:5")


@dataclass(frozen=True)
class CompareSettings:
    """What a compare run computes, chosen to fit the time budget.

    Attributes
    ----------
    loads
        Named structural load cases.
    alphas_1d, alphas_3d
        Angles of attack of the FSI sweep for each model, deg.
    speed, depth_ratio
        The FSI condition (paper §4.3: 0.8 m/s, h/c = 2.76).
    fem3d_level
        3D mesh level.
    featured_alpha
        The angle whose FSI fields (surfaces, pressure, free surface) are recorded.
    quick
        The coarse subset.
    coarse_flow
        Halve the panel counts of the foil and the free surface (`coarse_flow`) for the FSI runs.
    budget
        Why these choices, in words (reported).
    """

    loads: tuple[LoadCase, ...]
    alphas_1d: tuple[float, ...]
    alphas_3d: tuple[float, ...]
    speed: float
    depth_ratio: float
    fem3d_level: MeshLevel
    featured_alpha: float
    quick: bool = False
    coarse_flow: bool = False
    budget: str = ""

    def as_record(self) -> dict[str, Any]:
        """JSON-ready record."""
        return {
            "loads": [load.name for load in self.loads],
            "alphas_deg": {"1d": list(self.alphas_1d), "3d": list(self.alphas_3d)},
            "speed_m_s": self.speed,
            "depth_ratio": self.depth_ratio,
            "fem3d_level": self.fem3d_level.value,
            "featured_alpha_deg": self.featured_alpha,
            "quick": self.quick,
            "coarse_flow": self.coarse_flow,
            "budget": self.budget,
        }


def compare_settings(
    setup: CaseSetup,
    *,
    quick: bool = False,
    fem3d_level: MeshLevel | None = None,
    alphas_3d: Sequence[float] | None = None,
    alphas_1d: Sequence[float] | None = None,
    loads: Sequence[str] | None = None,
) -> CompareSettings:
    """The default (or ``quick``) compare settings of a case, each overridable.

    Budget (2 cores): the default run stays under 15 min and ``--quick`` under 3 min. The 1D model
    is cheap, so it takes every angle of the case's validation sweep; the 3D model takes the case's
    mesh level and every other angle (5 of the paper's 9), which is enough to fit the bend-twist ratio
    and to draw Figures 15, 16 and 18. ``--quick`` uses the coarse 3D mesh, three angles for the
    beam and two for the 3D model.
    """
    all_alphas = tuple(float(a) for a in setup.case.conditions.alphas_deg)
    top = max(all_alphas) if all_alphas else 4.0
    if quick:
        chosen_1d = tuple(a for a in all_alphas if a in (min(all_alphas), 0.0, top)) or all_alphas
        chosen_3d: tuple[float, ...] = (0.0, top) if 0.0 in all_alphas else (top,)
        level = MeshLevel.COARSE
        budget = (
            "quick: 3D mesh 'coarse', half the foil's panels and half the free surface's spanwise panels; FSI at "
            f"{len(chosen_1d)} angles with the beam and {len(chosen_3d)} with the 3D model (target < 3 min on 2 cores)"
        )
    else:
        chosen_1d = all_alphas
        chosen_3d = all_alphas[::2] if len(all_alphas) > 5 else all_alphas
        level = setup.fem3d.level
        budget = (
            f"default: 3D mesh '{level.value}', the case's panel meshes; FSI at all {len(chosen_1d)} angles with the "
            f"beam and every other angle ({len(chosen_3d)}) with the 3D model, both models sharing the panel "
            "method's factorization at each angle (target < 15 min on 2 cores)"
        )
    return CompareSettings(
        loads=tuple(parse_load(name) for name in (loads or COMPARE_LOADS)),
        alphas_1d=tuple(float(a) for a in (alphas_1d if alphas_1d is not None else chosen_1d)),
        alphas_3d=tuple(float(a) for a in (alphas_3d if alphas_3d is not None else chosen_3d)),
        speed=float(setup.case.conditions.validation_speed),
        depth_ratio=float(setup.case.conditions.validation_depth_ratio),
        fem3d_level=fem3d_level or level,
        featured_alpha=top,
        quick=quick,
        coarse_flow=quick,
        budget=budget,
    )


def coarse_flow(setup: CaseSetup) -> CaseSetup:
    """The setup with half the foil's panels (chordwise and spanwise) and half the free surface's spanwise
    panels; the streamwise free-surface panels are kept, since they resolve the waves (20 panels per
    wavelength at 0.8 m/s, paper §3.1).
    """
    bem, free = setup.bem, setup.free_surface
    chordwise = max(8, 2 * round(bem.chordwise_panels / 4))
    return setup.replaced(
        bem=dataclasses.replace(bem, chordwise_panels=chordwise, spanwise_panels=max(2, bem.spanwise_panels // 2)),
        free_surface=dataclasses.replace(free, spanwise_panels=max(2, free.spanwise_panels // 2)),
    )
