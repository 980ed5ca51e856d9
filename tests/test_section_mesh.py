"""Meshing rules and frame invariance of the section analysis.

Each test checks a rule of `beam1d.section.mesher` (module docstring) against geometry that is known
exactly, or a property any correct section analysis must have (rigid-motion invariance).
"""

from __future__ import annotations

import numpy as np
import pytest

from beam1d.section import (
    Contour,
    ElementKind,
    Section,
    analyze,
    analyze_mesh,
    mesh_quality_errors,
    mesh_section,
    polyline_contour,
    rectangle_contour,
    section_from_case,
    uniform_skin,
)
from beam1d.settings import SectionMeshSettings
from hydrofoil import AngleReference, Laminate, OrthotropicMaterial, Ply, isotropic_material, load_case
from round_off import EPS

STEEL = isotropic_material("steel", 2.0e11, 0.3, 7800.0)
GRAPHITE = OrthotropicMaterial("graphite", 141.9e9, 9.79e9, 9.79e9, 0.42, 0.42, 0.5, 6.13e9, 6.13e9, 4.8e9, 1600.0)
FOAM = isotropic_material("foam", 25.0e6, 0.4, 60.0)


def _edges(mesh) -> dict[tuple[int, int], int]:
    counts: dict[tuple[int, int], int] = {}
    for group in mesh.groups:
        c = group.connectivity
        for a, b in zip(c.T, np.roll(c, -1, axis=1).T, strict=True):
            for edge in zip(np.minimum(a, b).tolist(), np.maximum(a, b).tolist(), strict=True):
                counts[edge] = counts.get(edge, 0) + 1
    return counts


def test_box_with_mitred_corners_has_the_exact_offset_skin_area() -> None:
    """A 60 x 30 mm box with a 2 mm, two-ply skin and a core: the mitred skin is exactly the band between
    the rectangle and its 2 mm inward offset; every ply is at least one element thick (here 2). Exact up
    to round-off: the areas are sums over the n elements (n eps), the corner node an offset of the
    corner (a few roundings, 16 eps of the coordinates)."""
    laminate = Laminate((Ply(STEEL, 0.5e-3, 0.0), Ply(STEEL, 1.5e-3, 0.0)), "two plies")
    section = Section(rectangle_contour(0.06, 0.03), uniform_skin(laminate, AngleReference.CONTOUR), FOAM)
    mesh = mesh_section(
        section, SectionMeshSettings(skin_element_size=2e-3, elements_per_ply=2, core_element_size=4e-3)
    )
    assert mesh.info["skin_sublayers"] == 4
    assert mesh_quality_errors(mesh) == []
    areas = mesh.element_areas()
    label_area = np.zeros(len(mesh.label_names))
    for group, area in zip(mesh.groups, areas, strict=True):
        np.add.at(label_area, group.labels, area)
    sums = mesh.n_elements * EPS
    skin = 0.06 * 0.03 - (0.06 - 4e-3) * (0.03 - 4e-3)
    assert label_area[1:].sum() == pytest.approx(skin, rel=sums)
    assert label_area[0] == pytest.approx((0.06 - 4e-3) * (0.03 - 4e-3), rel=sums)
    # ply 0 is the outer 0.5 mm band
    outer_band = 0.06 * 0.03 - (0.06 - 1e-3) * (0.03 - 1e-3)
    assert label_area[1] == pytest.approx(outer_band, rel=sums)
    # the inner corner node lies on the bisector at the full depth
    inner_corner = np.array([0.03 - 2e-3, 0.015 - 2e-3])
    assert np.min(np.linalg.norm(mesh.nodes - inner_corner, axis=1)) < 16 * EPS * 0.03


def test_core_conforms_to_the_skin_and_the_mesh_has_no_orphan_or_duplicate_nodes() -> None:
    """Default foil: every interior edge is shared by exactly two elements (no hanging nodes at the
    skin/core interface) and the only free edges are those of the outer contour."""
    case = load_case()
    mesh = mesh_section(section_from_case(case), SectionMeshSettings())
    assert mesh_quality_errors(mesh) == []
    counts = _edges(mesh)
    assert max(counts.values()) == 2
    free = [edge for edge, count in counts.items() if count == 1]
    free_nodes = np.unique(np.array(free).ravel())
    assert len(free) == mesh.info["stations"]  # one outer edge per station, nothing else
    # free nodes lie on the outer contour: within the polygon's own tolerance of the NACA profile
    profile = case.profile(0.0, 800)
    distance = np.min(np.linalg.norm(mesh.nodes[free_nodes][:, None] - profile.points[None], axis=2), axis=1)
    assert distance.max() < 2e-3
    kinds = {group.kind for group in mesh.groups}
    assert kinds == {ElementKind.QUAD4, ElementKind.TRI3}


def test_hollow_section_without_core_keeps_the_skin_only() -> None:
    """Skin-only foil: the mesh area is the skin's, and no element carries the core label."""
    case = load_case()
    mesh = mesh_section(section_from_case(case, include_core=False), SectionMeshSettings())
    assert mesh_quality_errors(mesh) == []
    assert all(np.all(group.labels > 0) for group in mesh.groups)
    assert mesh.area == pytest.approx(case.skin.thickness * case.profile(0.0, 800).perimeter, rel=0.02)


def _rotated(points: np.ndarray, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)  # rotation about +y: x' = c x + s z, z' = -s x + c z
    return np.column_stack([c * points[:, 0] + s * points[:, 1], -s * points[:, 0] + c * points[:, 1]])


def test_rigid_motion_of_the_section_transforms_its_properties() -> None:
    """A skin-and-core box in the contour convention (anisotropic, couplings everywhere), translated and
    rotated by 30 deg about +y: the shear, tension and mass centers move with it and the stiffness about
    the shear center rotates as a tensor (forces and moments in the (x, z) plane rotate, F1, M1 stay).

    The moved contour is meshed anew, with other core nodes, so the two analyses differ by their
    discretisation error, not by round-off: centers within 2e-5 m (2.5e-4 of the 80 mm width; measured
    1.5e-7 m) and couplings within 1e-4 (measured 7e-6)."""
    laminate = Laminate((Ply(GRAPHITE, 0.5e-3, 25.0), Ply(GRAPHITE, 0.5e-3, -60.0)), "coupled")
    base = rectangle_contour(0.08, 0.04, center=(0.01, 0.0))
    angle, shift = np.deg2rad(30.0), np.array([0.05, -0.02])
    moved = polyline_contour(_rotated(base.points, angle) + shift)
    settings = SectionMeshSettings(skin_element_size=2e-3, core_element_size=4e-3)
    first = analyze(Section(base, uniform_skin(laminate, AngleReference.CONTOUR), FOAM), settings)
    second = analyze(Section(moved, uniform_skin(laminate, AngleReference.CONTOUR), FOAM), settings)
    for a, b in (
        (first.shear_center, second.shear_center),
        (first.tension_center, second.tension_center),
        (first.mass_center, second.mass_center),
    ):
        np.testing.assert_allclose(_rotated(a[None], angle)[0] + shift, b, atol=2e-5)
    c, s = np.cos(angle), np.sin(angle)
    block = np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])  # [y, x, z] components
    rotation = np.zeros((6, 6))
    rotation[:3, :3] = rotation[3:, 3:] = block
    expected = rotation @ first.stiffness_about(first.shear_center) @ rotation.T
    actual = second.stiffness_about(second.shear_center)
    scale = np.sqrt(np.outer(np.diag(actual), np.diag(actual)))
    coupling = expected / scale
    assert np.abs(coupling - np.diag(np.diag(coupling))).max() > 0.1  # the test has couplings to rotate
    np.testing.assert_allclose(actual / scale, coupling, atol=1e-4)


def test_hand_made_mesh_with_orphan_or_duplicate_nodes_is_refused() -> None:
    """An orphan node would make the warping system singular and a duplicate node would cut the section."""
    from beam1d.section import ElementGroup, SectionMesh, global_stiffness

    nodes = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [2.0, 2.0]])
    quad = ElementGroup(ElementKind.QUAD4, np.array([[0, 1, 2, 3]]), global_stiffness(STEEL, np.eye(3)), 1.0, 0)
    with pytest.raises(Exception, match="orphan"):
        analyze_mesh(SectionMesh(nodes, (quad,)))
    duplicate = np.vstack([nodes[:4], nodes[1:2]])
    two = ElementGroup(ElementKind.TRI3, np.array([[0, 4, 2], [0, 2, 3]]), global_stiffness(STEEL, np.eye(3)), 1.0, 0)
    with pytest.raises(Exception, match="duplicate"):
        analyze_mesh(SectionMesh(duplicate, (two,)))


def test_polyline_contour_reorders_clockwise_input_and_contour_refuses_it() -> None:
    square = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]])  # clockwise
    contour = polyline_contour(square)
    assert contour.area == pytest.approx(1.0)
    np.testing.assert_allclose(contour.points[0], [0.0, 0.0])
    with pytest.raises(Exception, match="counter-clockwise"):
        Contour(square, 0)


def test_meshing_leaves_a_callers_gmsh_session_as_it_was() -> None:
    """The 3D model may hold a gmsh session in the same process: the core mesher must not finalise it,
    switch its current model or change its options."""
    import gmsh

    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("caller")
        gmsh.option.setNumber("Mesh.Algorithm", 1)
        section = Section(rectangle_contour(0.04, 0.02), None, FOAM)
        mesh = mesh_section(section, SectionMeshSettings(skin_element_size=4e-3, core_element_size=4e-3))
        assert mesh.n_elements > 0
        assert gmsh.isInitialized()
        assert gmsh.model.getCurrent() == "caller"
        assert gmsh.option.getNumber("Mesh.Algorithm") == 1
    finally:
        gmsh.finalize()
