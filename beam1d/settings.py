"""Settings of the cross-section analysis and of the 1D beam, and their case-file readers.

`SectionMeshSettings` (``[mesh.section]``) and `BeamSettings` (``[beam]``) are plain frozen dataclasses:
beam1d runs without a case file, with these defaults or any values; `read_section_mesh_settings` and
`read_beam_settings` validate the case file's tables into them.
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass

from foiltools.schema import TableReader

__all__ = [
    "BeamClamp",
    "BeamSettings",
    "SectionMeshSettings",
    "read_beam_settings",
    "read_section_mesh_settings",
]


# --- beam1d: cross-section analysis -------------------------------------------------------------


@dataclass(frozen=True)
class SectionMeshSettings:
    """Mesh of the 2D cross-section analysis (`beam1d.section.mesher`).

    Attributes
    ----------
    skin_element_size
        Target element length along the contour, m.
    elements_per_ply
        Elements through the thickness of each ply (structured layers).
    core_element_size
        Largest element size inside the core, m (the core mesh grows to it from the skin's spacing).
    max_turning_angle_deg
        Largest change of direction between two consecutive skin elements along a curved contour, deg:
        refines the elements where the contour is curved (a foil's leading edge).
    sharp_corner_angle_deg
        Corners whose interior angle is below this (a sharp trailing edge) get the wedge rule: the
        two skin stacks are compressed to meet on the corner's split line; wider corners are mitred.
    core_quadrilaterals
        Recombine the core mesh into quadrilaterals (a few triangles remain); false keeps triangles.
    core_growth
        Growth rate of the core element size away from the skin (size increase per unit distance).
    """

    skin_element_size: float = 1.0e-3
    elements_per_ply: int = 1
    core_element_size: float = 4.0e-3
    max_turning_angle_deg: float = 5.0
    sharp_corner_angle_deg: float = 60.0
    core_quadrilaterals: bool = True
    core_growth: float = 0.3

    def refined(self, factor: float) -> SectionMeshSettings:
        """A copy with every element size divided by ``factor`` (and the plies' elements multiplied)."""
        return dataclasses.replace(
            self,
            skin_element_size=self.skin_element_size / factor,
            core_element_size=self.core_element_size / factor,
            elements_per_ply=max(1, round(self.elements_per_ply * factor)),
            max_turning_angle_deg=self.max_turning_angle_deg / factor,
        )


def read_section_mesh_settings(table: TableReader) -> SectionMeshSettings:
    """Read ``[mesh.section]``."""
    settings = SectionMeshSettings(
        skin_element_size=table.number("skin_element_size_m", 1.0e-3, minimum=1e-6, maximum=1.0, unit="m"),
        elements_per_ply=table.integer("elements_per_ply", 1, minimum=1, maximum=20),
        core_element_size=table.number("core_element_size_m", 4.0e-3, minimum=1e-6, maximum=1.0, unit="m"),
        max_turning_angle_deg=table.number(
            "max_turning_angle_deg", 5.0, minimum=0.1, maximum=45.0, exclusive_minimum=False, unit="deg"
        ),
        sharp_corner_angle_deg=table.number("sharp_corner_angle_deg", 60.0, minimum=0.0, maximum=179.0, unit="deg"),
        core_quadrilaterals=table.boolean("core_quadrilaterals", True),
        core_growth=table.number("core_growth", 0.3, minimum=0.01, maximum=10.0),
    )
    table.finish()
    return settings


# --- beam1d: Timoshenko beam --------------------------------------------------------------------


class BeamClamp(enum.Enum):
    """The beam's root clamp.

    FREE_WARPING
        Beam theory's clamp: the root section's rigid motion is held, its warping is free.
    RESTRAINED_WARPING
        The physical clamp (and the 3D model's): every point of the root section is held. The beam
        gets the root section's end compliance (`beam1d.section.end_compliance`), a rigid root motion
        proportional to the root resultants that stiffens the root region; the section motion keeps
        the compliance's (energy) kinematics.
    RESTRAINED_WARPING_SAINT_VENANT
        The same clamp with the section motion in the kinematics the end compliance is defined in
        (`SectionProperties.strain_map`, different for shear forces): exact against the extruded solid
        cantilever under end loads (1e-4), but without the terms a distributed load adds, which cost
        it 1 % of the default foil's FSI lift (docs in `beam1d.section.end_effects`).
    """

    FREE_WARPING = "free-warping"
    RESTRAINED_WARPING = "restrained-warping"
    RESTRAINED_WARPING_SAINT_VENANT = "restrained-warping-saint-venant"


@dataclass(frozen=True)
class BeamSettings:
    """The 1D equivalent beam.

    Attributes
    ----------
    n_elements
        Number of 2-node beam elements from root to tip.
    nonlinear
        Solve with geometric nonlinearity (Newton-Raphson) instead of the linear solve.
    load_steps
        Load increments of the nonlinear solve.
    k45_scale
        Bend-twist correction: factor applied to K45 (and K54) of the section stiffness where the
        beam takes its properties (1.0 = none; the seed paper used 0.74).
    newton_tolerance
        Newton-Raphson convergence: out-of-balance load below this fraction of the applied load.
    max_iterations
        Newton-Raphson iterations allowed per load increment.
    clamp
        Root clamp model (`BeamClamp`): the warping restraint of a real clamp is about 5 % of the
        default foil's response at the laser station.
    """

    n_elements: int = 40
    nonlinear: bool = True
    load_steps: int = 4
    k45_scale: float = 1.0
    newton_tolerance: float = 1e-9
    max_iterations: int = 30
    clamp: BeamClamp = BeamClamp.RESTRAINED_WARPING


def read_beam_settings(table: TableReader) -> BeamSettings:
    """Read ``[beam]``."""
    settings = BeamSettings(
        n_elements=table.integer("n_elements", 40, minimum=1, maximum=5000),
        nonlinear=table.boolean("nonlinear", True),
        load_steps=table.integer("load_steps", 4, minimum=1, maximum=1000),
        k45_scale=table.number("k45_scale", 1.0, minimum=0.0, maximum=2.0),
        newton_tolerance=table.number("newton_tolerance", 1e-9, minimum=0.0, maximum=1e-2, exclusive_minimum=True),
        max_iterations=table.integer("max_iterations", 30, minimum=1, maximum=1000),
        clamp=table.choice("clamp", BeamClamp, BeamClamp.RESTRAINED_WARPING),
    )
    table.finish()
    return settings
