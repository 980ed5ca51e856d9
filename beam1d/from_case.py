"""The beam of a case: section analysis, bend-twist correction and the shear-centre reference line.

`beam_from_case` takes the physical case and the beam's own settings (`BeamSettings`, with the
section mesh's `SectionMeshSettings`), so a beam can be built without a case file's settings.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from beam1d.model import BeamModel, beam_model, section_frames
from beam1d.section.end_effects import EndCompliance
from beam1d.section.properties import SectionProperties
from beam1d.settings import BeamClamp, BeamSettings, SectionMeshSettings
from foiltools.errors import InputError
from hydrofoil.case import Case
from hydrofoil.properties import section_summary

__all__ = ["beam_from_case", "mid_chord_point", "scaled_bend_twist"]

FloatArray = NDArray[np.float64]


def mid_chord_point(case: Case, y: float) -> FloatArray:
    """The mid-chord point on the chord line of the section at span station y, foil frame (3,), m."""
    chord = float(case.foil.chord_at(y))
    return case.foil.section_to_global(y, np.array([[0.5 * chord, 0.0]]))[0]


def scaled_bend_twist(model: BeamModel, factor: float) -> BeamModel:
    """A copy with K45 = K54 (torsion / vertical bending, about the reference line) times ``factor``.

    The seed paper §4.3 multiplies K45 by 0.74 to match the measured bend-twist ratio. The factor is
    relative to the model's current K45: ``info["k45_scale"]`` accumulates it (a model built with
    ``k45_scale = a`` and rescaled by ``b / a`` carries ``b``).
    """
    if not (np.isfinite(factor) and factor >= 0.0):
        raise InputError("k45_scale", f"expected a finite factor >= 0, got {factor}")
    stiffness = model.stiffness.copy()
    stiffness[:, 3, 4] *= factor
    stiffness[:, 4, 3] *= factor
    info = {**model.info, "k45_scale": float(model.info.get("k45_scale", 1.0)) * factor}
    return replace(model, stiffness=stiffness, info=info)


def _analysed_sections(
    case: Case, stations: FloatArray, mesh: SectionMeshSettings
) -> tuple[list[SectionProperties], float]:
    from beam1d.section import analyze, section_from_case  # the FE section analysis (gmsh, lazy)

    start = time.perf_counter()
    sections = [analyze(section_from_case(case, y=float(y)), mesh) for y in stations]
    return sections, time.perf_counter() - start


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
    """The equivalent beam of a case, clamped at y = 0, along the sections' shear centres.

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
        shear centre.
    end_compliance
        The root clamp's warping restraint, used when ``settings.clamp`` holds the warping
        (``BeamClamp.RESTRAINED_WARPING*``; default: `case_end_compliance` of the root section, a few
        seconds); ignored for beam theory's ``FREE_WARPING`` clamp.

    Notes
    -----
    The nodes lie on the shear centres mapped to the foil frame with `hydrofoil.Foil.section_to_global`
    (so a tapered foil gets a polyline); each section frame has its chord axis along the local chord
    (rotated by the geometric twist). Mass comes from the section analysis; buoyancy acts on the
    displaced (enclosed) area of `hydrofoil.section_summary` at its centroid.
    """
    from beam1d.section import bend_twist_corrected  # the section analysis package (lazy: gmsh)

    count = settings.n_elements if n_elements is None else n_elements
    if not (isinstance(count, int) and count >= 1):
        raise InputError("beam.n_elements", f"expected an integer >= 1, got {count!r}")
    factor = settings.k45_scale if k45_scale is None else k45_scale
    foil = case.foil
    y = np.linspace(0.0, foil.span, count + 1)
    middle = 0.5 * (y[:-1] + y[1:])
    prismatic = foil.is_prismatic
    section_time = 0.0
    if sections is None:
        analysed, section_time = _analysed_sections(case, np.array([0.0]) if prismatic else middle, section_mesh)
        per_element = analysed * count if prismatic else analysed
    elif isinstance(sections, SectionProperties):
        per_element = [sections] * count
    else:
        per_element = list(sections)
        if len(per_element) != count:
            raise InputError("sections", f"expected one SectionProperties or {count} (one per element)")
    # the reference line follows the shear centres of the analysed sections; K45 is then scaled about
    # them (seed paper §4.3), which leaves the reference line in place
    centers = np.array([s.shear_center for s in per_element])
    unique = {id(s): bend_twist_corrected(s, factor) for s in per_element}  # a prismatic foil: one
    corrected = [unique[id(s)] for s in per_element]
    # shear centre at each node: that of the adjacent elements (averaged inside the span)
    node_centers = np.vstack([centers[:1], 0.5 * (centers[:-1] + centers[1:]), centers[-1:]])
    nodes = np.array([foil.section_to_global(float(yi), c[None, :])[0] for yi, c in zip(y, node_centers, strict=True)])
    twist = np.radians(foil.twist_at(middle))
    chord_directions = np.column_stack([np.cos(twist), np.zeros(count), -np.sin(twist)])
    clamp_time = 0.0
    held = settings.clamp in (BeamClamp.RESTRAINED_WARPING, BeamClamp.RESTRAINED_WARPING_SAINT_VENANT)
    if held and end_compliance is None:
        from beam1d.section import case_end_compliance  # the prism solve (gmsh mesh, lazy)

        clamp_start = time.perf_counter()
        end_compliance = case_end_compliance(case, section_mesh)
        clamp_time = time.perf_counter() - clamp_start
    restraint = end_compliance if held else None
    summaries = [section_summary(case, 0.0)] * count if prismatic else [section_summary(case, float(m)) for m in middle]
    return beam_model(
        nodes,
        corrected,
        reference_points=centers,
        displaced_areas=np.array([s.area for s in summaries]),
        buoyancy_centers=np.array([s.centroid for s in summaries]),
        frames=section_frames(nodes, chord_directions),
        end_compliance=restraint,
        saint_venant_kinematics=settings.clamp is BeamClamp.RESTRAINED_WARPING_SAINT_VENANT,
        info={
            "case": case.name,
            "n_elements": count,
            "section_time_s": section_time,
            "section_analyses": 0 if sections is not None else (1 if prismatic else count),
            "shear_center_m": centers[0].tolist(),
            "k45_scale": factor,
            "k45_uncorrected": float(per_element[0].stiffness_about(centers[0])[3, 4]),
            "clamp": settings.clamp.value,
            "clamp_time_s": clamp_time,
        },
    )
