"""Section analysis entry points: mesh and solve a `Section`, and the bend-twist (K45) correction."""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from beam1d.section.end_effects import EndCompliance, PrismSettings, end_compliance
from beam1d.section.mesher import mesh_section
from beam1d.section.model import Section, section_from_case
from beam1d.section.properties import SectionProperties, reference_transformation
from beam1d.section.solver import analyze_mesh
from beam1d.settings import SectionMeshSettings
from foiltools.errors import InputError
from hydrofoil.case import Case

__all__ = ["analyze", "bend_twist_corrected", "case_end_compliance", "case_section_properties"]


def analyze(section: Section, settings: SectionMeshSettings | None = None) -> SectionProperties:
    """Mesh a section (gmsh) and compute its 6x6 compliance, centers and mass.

    Parameters
    ----------
    section
        Contour, skin and core (`beam1d.section.model`).
    settings
        Mesh settings (default `SectionMeshSettings()`; a case file gives its own, ``[mesh.section]``).

    Returns
    -------
    SectionProperties
        About the section origin (x = 0, z = 0); ``info`` holds the mesh record (``info["mesh"]``), the
        element and node counts and ``info["time_s"]`` with ``mesh``, ``assemble``, ``factorize``,
        ``solve`` and ``total``.
    """
    start = time.perf_counter()
    mesh = mesh_section(section, settings)
    properties = analyze_mesh(mesh, check=False)
    info = dict(properties.info)
    times = dict(info["time_s"])
    times["mesh"] = mesh.info["time_s"]["mesh"]
    times["total"] = time.perf_counter() - start
    info["time_s"] = times
    info["section"] = section.name
    return dataclasses.replace(properties, info=info)


def bend_twist_corrected(properties: SectionProperties, k45_scale: float) -> SectionProperties:
    """Scale the bend-twist terms K45 = K54 of the stiffness about the shear center (the BTC correction).

    The seed paper's corrected beam used 0.74. The stiffness about the shear center S_c is computed, its
    (M1, M2) coupling terms are multiplied by ``k45_scale``, and the result is moved back to the section
    origin, so every other term about the shear center is unchanged. The scaled matrix is not an
    exact elastic section any more (the shear center computed from it would move by 0.26 mm for the
    default case and 0.74, and the chordwise bending stiffness about that point by 0.3 %), so the
    corrected properties keep the original shear center (`SectionProperties.fixed_shear_center`):
    ``corrected.stiffness_about(corrected.shear_center)`` is exactly the scaled matrix.

    Parameters
    ----------
    properties
        Uncorrected section properties.
    k45_scale
        Factor in [0, 2] (1 leaves the properties unchanged).

    Returns
    -------
    SectionProperties
        A copy whose ``info`` records ``k45_scale``, the point the correction was applied about
        (``k45_reference_point_m``) and the uncorrected K45 there (``k45_uncorrected``).
    """
    if not (isinstance(k45_scale, (int, float)) and math.isfinite(k45_scale) and 0.0 <= k45_scale <= 2.0):
        raise InputError("beam.k45_scale", f"expected a factor in [0, 2], got {k45_scale!r}")
    center = properties.shear_center
    stiffness = properties.stiffness_about(center)
    uncorrected = float(stiffness[3, 4])
    stiffness[3, 4] *= k45_scale
    stiffness[4, 3] *= k45_scale
    compliance_center = np.linalg.inv(stiffness)
    compliance_center = 0.5 * (compliance_center + compliance_center.T)
    forward = reference_transformation(center)  # S_origin = T S_center T^T
    compliance = forward @ compliance_center @ forward.T
    # the strain map moves with the compliance, so their difference (the shear-force kinematics) stays
    strain_map = None if properties.strain_map is None else properties.strain_map + compliance - properties.compliance
    info = dict(properties.info)
    info.update(
        {"k45_scale": float(k45_scale), "k45_reference_point_m": center.tolist(), "k45_uncorrected": uncorrected}
    )
    return dataclasses.replace(
        properties, compliance=compliance, info=info, fixed_shear_center=center, strain_map=strain_map
    )


def case_section_properties(
    case: Case,
    y: float = 0.0,
    settings: SectionMeshSettings = SectionMeshSettings(),
    k45_scale: float = 1.0,
    *,
    include_core: bool = True,
) -> SectionProperties:
    """The section of a case at span station y (m), analysed and bend-twist corrected as the beam uses it.

    Equivalent to ``bend_twist_corrected(analyze(section_from_case(case, y, include_core=...),
    settings), k45_scale)``; ``info["k45_scale"]`` records the factor.
    """
    section = section_from_case(case, y, include_core=include_core)
    return bend_twist_corrected(analyze(section, settings), k45_scale)


#: the prism's section mesh is the case's coarsened this much (573 instead of 3001 elements on the
#: default foil): the station response then changes by < 0.1 % of it against the case's own mesh
#: (benchmarks.section); the prism takes ~2 s instead of ~40 s
PRISM_MESH_COARSENING = 0.25


def case_end_compliance(
    case: Case,
    mesh: SectionMeshSettings = SectionMeshSettings(),
    y: float = 0.0,
    settings: PrismSettings | None = None,
) -> EndCompliance:
    """The end compliance of a case's section at span station y (default the root clamp), m/N, rad/(N m).

    The section is meshed with ``mesh.refined(PRISM_MESH_COARSENING)`` (``mesh``: the section analysis's
    settings) and extruded into the prism of `beam1d.section.end_effects`; ``info`` records the mesh and
    the time.
    """
    start = time.perf_counter()
    section_mesh = mesh_section(section_from_case(case, y), mesh.refined(PRISM_MESH_COARSENING))
    result = end_compliance(section_mesh, settings, check=False)
    info = {**result.info, "section": case.name, "y_m": float(y), "mesh_coarsening": PRISM_MESH_COARSENING}
    info["time_s"] = {**result.info["time_s"], "mesh_and_prism": time.perf_counter() - start}
    return dataclasses.replace(result, info=info)
