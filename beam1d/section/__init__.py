"""Finite element cross-section analysis of anisotropic, heterogeneous sections.

Build a `Section` (a `Contour`, a `hydrofoil` `Skin` and an optional core; `section_from_case` does it
for a case), then `analyze(section, settings) -> SectionProperties` (gmsh mesh + Giavotto/BECAS warping
solve). `bend_twist_corrected` applies the case's K45 factor; `end_compliance` (`case_end_compliance`) is
the warping restraint of a clamp, from the section extruded into a prism. Lower level: `mesh_section` and
`analyze_mesh` for hand-made meshes (`SectionMesh`). Before meshing, `estimate_section_analysis` and
`estimate_end_compliance` say what the analysis and the clamp's prism would cost (`foiltools.machine`).
Example: docs/examples/section_box_beam.py (a box beam against Bredt-Batho and the thin-walled closed form).
"""

from beam1d.section.analysis import analyze, bend_twist_corrected, case_end_compliance, case_section_properties
from beam1d.section.contour import (
    Contour,
    circle_contour,
    contour_from_profile,
    naca_contour,
    polyline_contour,
    rectangle_contour,
)
from beam1d.section.end_effects import EndCompliance, PrismSettings, end_compliance, extruded_cantilever
from beam1d.section.mesh import (
    ElementGroup,
    ElementKind,
    SectionMesh,
    global_stiffness,
    i_section_mesh,
    mesh_quality_errors,
)
from beam1d.section.mesher import CORE_AXES, SectionMeshEstimate, estimate_section_mesh, mesh_section
from beam1d.section.model import Section, section_from_case, solid_section, uniform_skin
from beam1d.section.properties import SectionProperties, reference_transformation
from beam1d.section.sizes import SECTION_ELEMENT_LIMIT, estimate_end_compliance, estimate_section_analysis
from beam1d.section.solver import BECAS_ORDER, analyze_mesh, becas_stiffness_order
from beam1d.section.thin_walled import ThinWalledStiffness, thin_walled_stiffness

__all__ = [
    "BECAS_ORDER",
    "CORE_AXES",
    "SECTION_ELEMENT_LIMIT",
    "Contour",
    "ElementGroup",
    "ElementKind",
    "EndCompliance",
    "PrismSettings",
    "Section",
    "SectionMesh",
    "SectionMeshEstimate",
    "SectionProperties",
    "ThinWalledStiffness",
    "analyze",
    "analyze_mesh",
    "becas_stiffness_order",
    "bend_twist_corrected",
    "case_end_compliance",
    "case_section_properties",
    "circle_contour",
    "contour_from_profile",
    "end_compliance",
    "estimate_end_compliance",
    "estimate_section_analysis",
    "estimate_section_mesh",
    "extruded_cantilever",
    "global_stiffness",
    "i_section_mesh",
    "mesh_quality_errors",
    "mesh_section",
    "naca_contour",
    "polyline_contour",
    "rectangle_contour",
    "reference_transformation",
    "section_from_case",
    "solid_section",
    "thin_walled_stiffness",
    "uniform_skin",
]
