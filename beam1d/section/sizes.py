"""What a case's section analysis and clamp prism would cost, estimated before meshing (`SizeEstimate`).

`estimate_section_analysis` counts the section mesh (`estimate_section_mesh`) and its warping solve's
memory; `estimate_end_compliance` the prism of the restrained-warping clamp (`case_end_compliance`).
`foiltools.machine.check_fits` then refuses what would not fit.

Calibration (peak resident memory above the interpreter's, the default foil scaled to chords of 0.25 to
2 m, 2-core machine, SuperLU for the section and PARDISO for the prism):

* section warping solve: 17 to 19 kB per mesh node (3,259 nodes: 60 MB; 18,424: 346 MB; 51,420:
  865 MB; 56,273 nodes of triangles: 940 MB), so 19 kB per node;
* clamp prism: 10.3 to 10.7 kB per degree of freedom (38,220 DOFs: 400 MB; 82,920: 856 MB; 186,660:
  2.0 GB), so 11 kB per DOF.

Time, not memory, limits the section mesh: gmsh's recombination of the core into quadrilaterals grows
faster than quadratically with their number (4,700: 0.6 s; 13,300: 3.5 s; 32,900: 15 s; 41,100: 50 s),
so a section mesh is limited to `SECTION_ELEMENT_LIMIT` elements, ten times the finest level of the
convergence study on the default foil (9,100).
"""

from __future__ import annotations

from beam1d.section.analysis import PRISM_MESH_COARSENING
from beam1d.section.end_effects import PrismSettings
from beam1d.section.mesher import estimate_section_mesh
from beam1d.section.model import section_from_case
from beam1d.settings import SectionMeshSettings
from foiltools.machine import SizeEstimate, format_count
from hydrofoil.case import Case

__all__ = ["SECTION_ELEMENT_LIMIT", "estimate_end_compliance", "estimate_section_analysis"]

SECTION_ELEMENT_LIMIT = 100_000
_WARPING_BYTES_PER_NODE = 19e3
_PRISM_BYTES_PER_DOF = 11e3
_SECTION_FIELDS = ("geometry.chord_m", "mesh.section")
_ADVICE = (
    "use a smaller chord or larger elements (mesh.section.skin_element_size_m, core_element_size_m, "
    "max_turning_angle_deg, elements_per_ply)"
)


def _largest_station(case: Case) -> float:
    """Span station (m) of the largest section: the root, or the tip of a foil that widens outward."""
    return case.foil.span if case.foil.tip_chord_ratio > 1.0 else 0.0


def estimate_section_analysis(
    case: Case, settings: SectionMeshSettings = SectionMeshSettings(), *, label: str = "the section mesh"
) -> SizeEstimate:
    """Elements, nodes and memory of the analysis of the case's largest section.

    Parameters
    ----------
    case
        The case.
    settings
        Mesh settings (a case file's ``[mesh.section]``, or a refined level of the convergence study).
    label
        What the estimate describes, for messages.
    """
    y = _largest_station(case)
    counts = estimate_section_mesh(section_from_case(case, y), settings)
    chord = float(case.foil.chord_at(y))
    size = (
        f"about {format_count(counts.elements)} elements ({format_count(counts.skin_elements)} in the skin, "
        f"{format_count(counts.core_elements)} in the core) and {format_count(counts.nodes)} nodes for a {chord:g} m chord with {settings.skin_element_size * 1e3:g} mm "
        f"skin and {settings.core_element_size * 1e3:g} mm core elements"
    )
    return SizeEstimate(
        model=label,
        fields=_SECTION_FIELDS,
        size=size,
        memory_bytes=_WARPING_BYTES_PER_NODE * counts.nodes,
        count=counts.elements,
        count_limit=SECTION_ELEMENT_LIMIT,
        limit_reason="meshing the core takes minutes above it, and its time grows faster than quadratically",
        advice=_ADVICE,
    )


def estimate_end_compliance(
    case: Case, mesh: SectionMeshSettings = SectionMeshSettings(), settings: PrismSettings | None = None
) -> SizeEstimate:
    """DOFs and memory of the prism that gives the restrained-warping clamp (`case_end_compliance`)."""
    options = settings or PrismSettings()
    mesh_settings = mesh.refined(PRISM_MESH_COARSENING)
    counts = estimate_section_mesh(section_from_case(case, 0.0), mesh_settings)
    dofs = 3 * counts.nodes * 2 * options.n_elements  # 3 per node on each quadratic element's 2 new slices
    return SizeEstimate(
        model="the clamp's prism (beam.clamp = restrained-warping)",
        fields=_SECTION_FIELDS,
        size=f"about {format_count(dofs)} degrees of freedom ({format_count(counts.nodes)} section nodes x "
        f"{2 * options.n_elements} slices)",
        memory_bytes=_PRISM_BYTES_PER_DOF * dofs,
        advice=_ADVICE + ', or beam.clamp = "free-warping"',
    )
