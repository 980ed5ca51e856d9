"""The beam of a case: section analysis, bend-twist correction and the shear-center reference line.

`beam_from_case` takes the physical case and the beam's own settings (`BeamSettings`, with the
section mesh's `SectionMeshSettings`), so a beam can be built without a case file's settings.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from beam1d.model import BeamModel, beam_model, section_frames
from beam1d.section.end_effects import EndCompliance
from beam1d.section.properties import SectionProperties
from beam1d.settings import BeamClamp, BeamSettings, SectionMeshSettings
from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.case import Case
from hydrofoil.properties import section_summary

__all__ = ["beam_from_case", "scaled_bend_twist"]


def scaled_bend_twist(model: BeamModel, factor: float) -> BeamModel:
    """A copy with K45 = K54 (torsion / vertical bending, about the reference line) times ``factor``.

    The seed paper §4.3 multiplies K45 by 0.74 to match the measured bend-twist ratio. The factor is
    relative to the model's current K45: ``k45_scale`` accumulates it (a model built with
    ``k45_scale = a`` and rescaled by ``b / a`` carries ``b``).
    """
    if not (np.isfinite(factor) and factor >= 0.0):
        raise InputError("k45_scale", f"expected a finite factor >= 0, got {factor}")
    stiffness = model.stiffness.copy()
    stiffness[:, 3, 4] *= factor
    stiffness[:, 4, 3] *= factor
    return replace(model, stiffness=stiffness, k45_scale=model.k45_scale * factor)


def _element_count(settings: BeamSettings, n_elements: int | None) -> int:
    """The number of elements from root to tip: ``n_elements``, else the settings'; an integer >= 1."""
    count = settings.n_elements if n_elements is None else n_elements
    if not (isinstance(count, int) and count >= 1):
        raise InputError("beam.n_elements", f"expected an integer >= 1, got {count!r}")
    return count


@dataclass(frozen=True)
class _ElementSections:
    """The section properties of every element, and how many finite element analyses gave them."""

    properties: list[SectionProperties]  # one per element (the same object for a prismatic foil)
    analyses: int  # section analyses run here (0: the caller gave the properties)
    time_s: float  # their wall time, s


def _analysed_sections(
    case: Case, stations: FloatArray, mesh: SectionMeshSettings
) -> tuple[list[SectionProperties], float]:
    """The finite element section analysis at span stations (k,), m, and its wall time, s."""
    from beam1d.section import analyze, section_from_case  # the FE section analysis (gmsh, lazy)

    start = time.perf_counter()
    sections = [analyze(section_from_case(case, y=float(y)), mesh) for y in stations]
    return sections, time.perf_counter() - start


def _element_sections(
    case: Case,
    middle: FloatArray,
    sections: SectionProperties | Sequence[SectionProperties] | None,
    mesh: SectionMeshSettings,
) -> _ElementSections:
    """The sections of the elements of mid-spans (n,), m: the given ones, else analysed.

    A prismatic foil is analysed once (at the root), a tapered one at every element's mid-span.
    """
    count = len(middle)
    if sections is None:
        if case.foil.is_prismatic:
            analysed, section_time = _analysed_sections(case, np.array([0.0]), mesh)
            return _ElementSections(analysed * count, 1, section_time)
        analysed, section_time = _analysed_sections(case, middle, mesh)
        return _ElementSections(analysed, count, section_time)
    if isinstance(sections, SectionProperties):
        return _ElementSections([sections] * count, 0, 0.0)
    per_element = list(sections)
    if len(per_element) != count:
        raise InputError("sections", f"expected one SectionProperties or {count} (one per element)")
    return _ElementSections(per_element, 0, 0.0)


def _bend_twist_corrected(sections: list[SectionProperties], factor: float) -> list[SectionProperties]:
    """Every section with K45 scaled by ``factor`` about its shear center (seed paper §4.3).

    The scaling leaves the shear center, hence the reference line, in place. Each distinct section is
    corrected once (a prismatic foil: one).
    """
    from beam1d.section import bend_twist_corrected  # the section analysis package (lazy: gmsh)

    unique = {id(s): bend_twist_corrected(s, factor) for s in sections}
    return [unique[id(s)] for s in sections]


@dataclass(frozen=True)
class _ReferenceLine:
    """The beam's reference line through the sections' shear centers."""

    nodes: FloatArray  # (n + 1, 3) foil frame, m
    element_centers: FloatArray  # (n, 2) shear center of each element's section, (x, z) section frame, m


def _shear_center_line(case: Case, y: FloatArray, sections: list[SectionProperties]) -> _ReferenceLine:
    """The nodes at span stations y (n + 1,), m, on the shear centers of the element sections (n).

    A node takes the shear center of its adjacent elements (averaged inside the span), mapped to the
    foil frame with `hydrofoil.Foil.section_to_global` (a tapered foil gets a polyline).
    """
    centers = np.array([s.shear_center for s in sections])
    node_centers = np.vstack([centers[:1], 0.5 * (centers[:-1] + centers[1:]), centers[-1:]])
    foil = case.foil
    nodes = np.array([foil.section_to_global(float(yi), c[None, :])[0] for yi, c in zip(y, node_centers, strict=True)])
    return _ReferenceLine(nodes, centers)


def _chord_frames(case: Case, nodes: FloatArray, middle: FloatArray) -> FloatArray:
    """Section frames (n, 3, 3) of the elements of mid-spans (n,), m: the chord axis along the twisted chord."""
    twist = np.radians(case.foil.twist_at(middle))
    chord_directions = np.column_stack([np.cos(twist), np.zeros(len(middle)), -np.sin(twist)])
    return section_frames(nodes, chord_directions)


@dataclass(frozen=True)
class _Clamp:
    """The root clamp's end compliance, when the clamp holds the warping."""

    end_compliance: EndCompliance | None  # None: beam theory's clamp (free warping)
    time_s: float  # wall time of computing it here, s (0: given or not needed)


def _clamp_end_compliance(
    case: Case, settings: BeamSettings, section_mesh: SectionMeshSettings, end_compliance: EndCompliance | None
) -> _Clamp:
    """The clamp's warping restraint: the given end compliance, else that of the root section's prism."""
    held = settings.clamp in (BeamClamp.RESTRAINED_WARPING, BeamClamp.RESTRAINED_WARPING_SAINT_VENANT)
    if not held:
        return _Clamp(None, 0.0)
    if end_compliance is not None:
        return _Clamp(end_compliance, 0.0)
    from beam1d.section import case_end_compliance  # the prism solve (gmsh mesh, lazy)

    start = time.perf_counter()
    compliance = case_end_compliance(case, section_mesh)
    return _Clamp(compliance, time.perf_counter() - start)


@dataclass(frozen=True)
class _Buoyancy:
    """What buoyancy acts on in each element: the displaced (enclosed) section area and its centroid."""

    displaced_areas: FloatArray  # (n,) m^2
    centers: FloatArray  # (n, 2) (x, z) section frame, m


def _buoyancy(case: Case, middle: FloatArray) -> _Buoyancy:
    """The displaced areas and centroids (`hydrofoil.section_summary`) of the elements of mid-spans (n,), m."""
    if case.foil.is_prismatic:
        summaries = [section_summary(case, 0.0)] * len(middle)
    else:
        summaries = [section_summary(case, float(m)) for m in middle]
    return _Buoyancy(np.array([s.area for s in summaries]), np.array([s.centroid for s in summaries]))


def beam_from_case(
    case: Case,
    settings: BeamSettings = BeamSettings(),
    section_mesh: SectionMeshSettings = SectionMeshSettings(),
    *,
    n_elements: int | None = None,
    sections: SectionProperties | Sequence[SectionProperties] | None = None,
    k45_scale: float | None = None,
    end_compliance: EndCompliance | None = None,
) -> BeamModel:
    """The equivalent beam of a case, clamped at y = 0, along the sections' shear centers.

    Parameters
    ----------
    case
        The foil and its lay-up.
    settings
        The beam's settings: number of elements, K45 correction, clamp.
    section_mesh
        Mesh of the section analysis (and, coarsened, of the clamp's prism).
    n_elements
        Elements from root to tip (default ``settings.n_elements``).
    sections
        Section properties already computed (one, or one per element, in each section's chord frame);
        default: the finite element section analysis, once for a prismatic foil, else at every
        element's mid-span.
    k45_scale
        Bend-twist correction factor (default ``settings.k45_scale``), applied to K45 about the
        shear center.
    end_compliance
        The root clamp's warping restraint, used when ``settings.clamp`` holds the warping
        (``BeamClamp.RESTRAINED_WARPING*``; default: `case_end_compliance` of the root section, a few
        seconds); ignored for beam theory's ``FREE_WARPING`` clamp.

    Notes
    -----
    The nodes lie on the shear centers mapped to the foil frame with `hydrofoil.Foil.section_to_global`
    (so a tapered foil gets a polyline); each section frame has its chord axis along the local chord
    (rotated by the geometric twist). Mass comes from the section analysis; buoyancy acts on the
    displaced (enclosed) area of `hydrofoil.section_summary` at its centroid.
    """
    count = _element_count(settings, n_elements)
    factor = settings.k45_scale if k45_scale is None else k45_scale
    y = np.linspace(0.0, case.foil.span, count + 1)
    middle = 0.5 * (y[:-1] + y[1:])
    analysed = _element_sections(case, middle, sections, section_mesh)
    # the reference line follows the shear centers of the analysed sections; K45 is then scaled about
    # them, which leaves the reference line in place
    line = _shear_center_line(case, y, analysed.properties)
    corrected = _bend_twist_corrected(analysed.properties, factor)
    frames = _chord_frames(case, line.nodes, middle)
    clamp = _clamp_end_compliance(case, settings, section_mesh, end_compliance)
    buoyancy = _buoyancy(case, middle)
    centers = line.element_centers
    return beam_model(
        line.nodes,
        corrected,
        reference_points=centers,
        displaced_areas=buoyancy.displaced_areas,
        buoyancy_centers=buoyancy.centers,
        frames=frames,
        end_compliance=clamp.end_compliance,
        saint_venant_kinematics=settings.clamp is BeamClamp.RESTRAINED_WARPING_SAINT_VENANT,
        k45_scale=factor,
        info={
            "case": case.name,
            "n_elements": count,
            "section_time_s": analysed.time_s,
            "section_analyses": analysed.analyses,
            "shear_center_m": centers[0].tolist(),
            "k45_uncorrected": float(analysed.properties[0].stiffness_about(centers[0])[3, 4]),
            "clamp": settings.clamp.value,
            "clamp_time_s": clamp.time_s,
        },
    )
