"""The section model: an outer contour, a laminated skin laid inward from it, an optional core.

A `Section` is a pure description; `beam1d.section.mesher.mesh_section` turns it into a finite element
mesh and `beam1d.section.analyze` into `SectionProperties`. The skin reuses `hydrofoil.case.Skin`:
regions select parts of the contour by x/c range (and upper/lower surface) or by arc-length fraction,
each with its laminate (plies listed from the outer surface inward), and ``skin.angle_reference``
says whether ply angles are planform angles (docs/conventions.md, the default for a hydrofoil) or angles in
each wall's local frame (the BECAS/VABS convention).
"""

from __future__ import annotations

from dataclasses import dataclass

from beam1d.section.contour import Contour, contour_from_profile
from foiltools.errors import InputError
from hydrofoil.case import Case, Skin, SkinRegion
from hydrofoil.laminates import AngleReference, Laminate, Ply
from hydrofoil.materials import OrthotropicMaterial

__all__ = ["Section", "section_from_case", "solid_section", "uniform_skin"]

#: contour points per side used for a case's NACA profile before the mesher resamples it
CASE_PROFILE_POINTS_PER_SIDE = 800


@dataclass(frozen=True)
class Section:
    """A cross-section: outer contour, optional laminated skin, optional core filling the inside.

    Attributes
    ----------
    contour
        Closed outer contour (counter-clockwise, see `beam1d.section.contour`).
    skin
        Laminated skin laid inward from the contour, or None for a solid section of the core material.
    core
        Material filling the inside of the skin (None: hollow). The core's material axes are
        1 = beam axis (+y), 2 = -x, 3 = +z (they matter only for an anisotropic core).
    name
        Label recorded in outputs.

    Raises
    ------
    InputError
        Neither skin nor core, a core or ply material that is not an `OrthotropicMaterial` (e.g. an
        unknown material name), a region without a laminate, a ply of zero thickness.
    """

    contour: Contour
    skin: Skin | None = None
    core: OrthotropicMaterial | None = None
    name: str = "section"

    def __post_init__(self) -> None:
        if not isinstance(self.contour, Contour):
            raise InputError(f"{self.name}.contour", f"expected a Contour, got {type(self.contour).__name__}")
        if self.skin is None and self.core is None:
            raise InputError(self.name, "a section needs a skin, a core or both")
        if self.core is not None and not isinstance(self.core, OrthotropicMaterial):
            raise InputError(
                f"{self.name}.core",
                f"unknown material {self.core!r}: expected an OrthotropicMaterial (look it up in case.materials)",
            )
        if self.skin is not None:
            if not isinstance(self.skin, Skin) or not self.skin.regions:
                raise InputError(f"{self.name}.skin", "expected a hydrofoil Skin with at least one region")
            if not isinstance(self.skin.angle_reference, AngleReference):
                raise InputError(f"{self.name}.skin.angle_reference", "expected AngleReference.PLANFORM or CONTOUR")
            for index, region in enumerate(self.skin.regions):
                field = f"{self.name}.skin.regions[{index}]"
                if not isinstance(region, SkinRegion) or not isinstance(region.laminate, Laminate):
                    raise InputError(field, "expected a SkinRegion with a Laminate")
                for ply_index, ply in enumerate(region.laminate.plies):
                    ply_field = f"{field}.laminate.plies[{ply_index}]"
                    if not isinstance(ply, Ply):
                        raise InputError(ply_field, f"expected a Ply, got {type(ply).__name__}")
                    if not isinstance(ply.material, OrthotropicMaterial):
                        raise InputError(ply_field, f"unknown material {ply.material!r}")
                    if not ply.thickness > 0:
                        raise InputError(ply_field, f"expected a ply thickness > 0 m, got {ply.thickness!r}")

    @property
    def skin_thickness(self) -> float:
        """Largest laminate thickness of the skin (0 without skin), m."""
        return 0.0 if self.skin is None else self.skin.thickness

    def without_core(self) -> Section:
        """The same section with the core removed (the skin alone)."""
        if self.skin is None:
            raise InputError(f"{self.name}.skin", "a section without skin cannot drop its core")
        return Section(self.contour, self.skin, None, f"{self.name} (skin only)")


def uniform_skin(laminate: Laminate, angle_reference: AngleReference = AngleReference.PLANFORM) -> Skin:
    """A skin with one laminate over the whole contour."""
    return Skin((SkinRegion(laminate),), angle_reference)


def solid_section(contour: Contour, material: OrthotropicMaterial, name: str = "solid section") -> Section:
    """A solid section of one material (no skin)."""
    return Section(contour, None, material, name)


def section_from_case(
    case: Case, y: float = 0.0, *, include_core: bool = True, angle_reference: AngleReference | None = None
) -> Section:
    """The section of a case at span station y (m): its profile, skin regions and core.

    Parameters
    ----------
    case
        A loaded case (`hydrofoil.load_case`).
    y
        Span station, m from the clamp (the chord follows the case's taper).
    include_core
        False gives the skin alone (a hollow section), e.g. to compare with a shell model.
    angle_reference
        Override the case's ply-angle reference (default: the case's ``skin.angle_reference``).
    """
    if not (0.0 <= y <= case.foil.span):
        raise InputError("y", f"expected a span station in [0, {case.foil.span:g}] m, got {y!r}")
    profile = case.profile(y, CASE_PROFILE_POINTS_PER_SIDE)
    skin = case.skin
    if angle_reference is not None:
        skin = Skin(skin.regions, angle_reference)
    contour = contour_from_profile(profile, f"NACA {case.foil.section.designation}")
    core = case.core if include_core else None
    return Section(contour, skin, core, case.name if include_core else f"{case.name} (skin only)")
