"""Panel meshes of the foil, its wake and the free surface; validation of bad meshes.

References: the enclosed volume of the foil mesh against `hydrofoil.Foil.volume` (Simpson's rule on
the NACA section area, exact for a prismatic foil); the Kelvin transverse wavelength 2 pi U^2 / g
(Lamb, Hydrodynamics §256) for the free-surface resolution warning (seed paper §3.1: "a wave length
corresponds to at least 20 panels").
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from bem import (
    FlowProblem,
    FlowSolver,
    PanelMesh,
    ResolutionWarning,
    foil_panel_mesh,
    free_surface_grid,
    problem_from_case,
    spanwise_stations,
    wake_mesh,
)
from bem.settings import BemSettings, FreeSurfaceModel
from foiltools.errors import InputError
from hydrofoil import FlowCondition, load_case
from round_off import EPS


@pytest.fixture(scope="module")
def case():
    return load_case()


def test_foil_mesh_is_closed_with_a_sharp_trailing_edge(case):
    """100 x 24 side panels + 2 caps of 50: closed, outward, volume of the foil, shared TE vertices."""
    mesh = foil_panel_mesh(case)
    assert mesh.n_panels == 100 * 24 + 2 * 50
    assert mesh.closed
    # Volume: the panels inscribe the section (chords of a convex contour), so slightly less.
    assert mesh.enclosed_volume == pytest.approx(case.foil.volume(), rel=2e-3)
    assert mesh.enclosed_volume < case.foil.volume()
    edge = mesh.trailing_edge
    assert edge.n_strips == 24
    upper, lower = mesh.quads[edge.upper_panels], mesh.quads[edge.lower_panels]
    for k in range(24):  # both panels of strip k contain the two trailing-edge vertices of the strip
        assert set(edge.vertices[k : k + 2]) <= set(upper[k]) & set(lower[k])
    assert np.all(mesh.normals[edge.upper_panels, 2] > 0) and np.all(mesh.normals[edge.lower_panels, 2] < 0)
    caps = mesh.normals[2400:]
    unit = 16 * EPS  # unit normals: a cross product and a normalisation
    assert np.allclose(caps[:50], [0, -1, 0], rtol=0, atol=unit) and np.allclose(
        caps[50:], [0, 1, 0], rtol=0, atol=unit
    )


def test_foil_mesh_chordwise_cosine_and_spanwise_tip_refinement(case):
    """Chordwise panels cluster at both edges; spanwise strips are narrower at both free ends."""
    mesh = foil_panel_mesh(case)
    section = mesh.vertices[:100]
    lengths = np.linalg.norm(np.roll(section, -1, axis=0) - section, axis=1)
    assert lengths[0] < 0.1 * lengths[25] and lengths[49] < 0.25 * lengths[25]  # TE and LE panels
    widths = np.diff(spanwise_stations(case.foil.span, 24, BemSettings().tip_clustering))
    assert widths[0] < 0.5 * widths[12] and widths[-1] < 0.5 * widths[12]
    assert widths.sum() == pytest.approx(case.foil.span)


def test_flow_frame_mesh_has_angle_and_depth(case):
    """In the flow frame the mid-chord axis sits at z = -h and the leading edge is raised by alpha."""
    condition = FlowCondition(speed=0.8, alpha_deg=4.0, depth=0.5)
    mesh = foil_panel_mesh(case, condition, chordwise_panels=20, spanwise_panels=4)
    leading = mesh.vertices[10]  # the leading-edge vertex of the root section (index n_side)
    trailing = mesh.vertices[0]
    assert 0.5 * (leading[2] + trailing[2]) == pytest.approx(-0.5, abs=16 * EPS)  # a rotation and a shift
    assert np.degrees(np.arctan2(leading[2] - trailing[2], trailing[0] - leading[0])) == pytest.approx(4.0)


def test_deformed_mesh_keeps_the_topology(case):
    mesh = foil_panel_mesh(case, chordwise_panels=20, spanwise_panels=4)
    moved = mesh.deformed(mesh.vertices + np.array([0.0, 0.0, 0.01]) * mesh.vertices[:, 1:2])
    assert np.array_equal(moved.quads, mesh.quads)
    assert moved.trailing_edge is mesh.trailing_edge
    with pytest.raises(InputError, match="deformed mesh needs"):
        mesh.deformed(mesh.vertices[:-1])


def test_wake_strips_start_at_the_trailing_edge_with_upward_normals(case):
    mesh = foil_panel_mesh(case, FlowCondition(0.8, 4.0, 0.5), chordwise_panels=20, spanwise_panels=4)
    wake = wake_mesh(mesh, length=5.0, panels=3)
    assert wake.n_panels == 12
    assert np.array_equal(wake.vertices[:5], mesh.vertices[mesh.trailing_edge.vertices])
    assert np.allclose(wake.normals, [0.0, 0.0, 1.0], rtol=0, atol=16 * EPS)  # unit normals
    assert wake.vertices[:, 0].max() == pytest.approx(mesh.vertices[0, 0] + 5.0)


def _square_plate() -> tuple[np.ndarray, np.ndarray]:
    x, y = np.meshgrid(np.arange(4.0), np.arange(4.0), indexing="xy")
    vertices = np.column_stack([x.reshape(-1), y.reshape(-1), np.zeros(16)])
    i, j = np.meshgrid(np.arange(3), np.arange(3), indexing="xy")
    i, j = i.reshape(-1), j.reshape(-1)
    quads = np.column_stack([j * 4 + i, j * 4 + i + 1, (j + 1) * 4 + i + 1, (j + 1) * 4 + i])
    return vertices, quads


def test_bad_panels_are_named():
    """Non-finite, collapsed, folded and inverted panels: InputError naming the panel indices."""
    vertices, quads = _square_plate()
    PanelMesh(vertices, quads)  # the good plate passes
    bad = vertices.copy()
    bad[5, 2] = np.nan
    with pytest.raises(InputError, match=r"panels \[0, 1, 3, 4\] have non-finite"):
        PanelMesh(bad, quads)
    collapsed = quads.copy()
    collapsed[4] = [5, 5, 5, 6]
    with pytest.raises(InputError, match=r"panels \[4\] are collapsed"):
        PanelMesh(vertices, collapsed)
    folded = quads.copy()
    folded[4] = [5, 6, 9, 11]  # bow-tie vertex order (its edges 1-2 and 3-0 cross)
    with pytest.raises(InputError, match=r"panels \[4\] are folded"):
        PanelMesh(vertices, folded)
    inverted = quads.copy()
    inverted[4] = inverted[4][::-1]
    with pytest.raises(InputError, match=r"panels \[4\] are inverted"):
        PanelMesh(vertices, inverted)
    with pytest.raises(InputError, match="outside"):
        PanelMesh(vertices, quads + 100)


def test_closed_surface_with_inward_normals_is_rejected(case):
    mesh = foil_panel_mesh(case, chordwise_panels=12, spanwise_panels=3)
    with pytest.raises(InputError, match="normals point inward"):
        PanelMesh(mesh.vertices, mesh.quads[:, ::-1])


def test_foil_above_or_through_the_free_surface_is_rejected(case):
    """h/c too small for the section thickness: the problem, and a re-solve that lifts the foil, fail."""
    condition = FlowCondition(speed=0.8, alpha_deg=4.0, depth=0.01)
    settings = BemSettings(chordwise_panels=12, spanwise_panels=3)
    with pytest.raises(InputError, match="pierces or lies above the free surface"):
        problem_from_case(case, condition, settings=settings, free_surface=FreeSurfaceModel.RIGID_LID)
    problem = problem_from_case(
        case, FlowCondition(0.8, 4.0, 0.2), settings=settings, free_surface=FreeSurfaceModel.RIGID_LID
    )
    solver = FlowSolver(problem)
    with pytest.raises(InputError, match="free surface"):
        solver.solve(problem.body.vertices + np.array([0.0, 0.0, 0.3]))
    # Infinite fluid has no surface to pierce.
    FlowProblem(problem.body.translated([0.0, 0.0, 1.0]), problem.condition, wake_length=1.0)


def test_free_surface_grid_of_the_paper_and_its_resolution_warning(case):
    """Paper §3.1 grid: 140 x 28 panels over -2.5c .. 7.5c; warns below 20 panels per wavelength."""
    condition = FlowCondition(speed=0.8, alpha_deg=4.0, depth=0.69)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResolutionWarning)  # 23 panels per wavelength at 0.8 m/s: no warning
        grid = free_surface_grid(case, condition)
    assert grid.shape == (140, 28)
    chord = case.foil.chord
    assert grid.x_edges[0] == pytest.approx(-2.5 * chord) and grid.x_edges[-1] == pytest.approx(8.5 * chord)
    assert grid.y_edges[-1] - grid.y_edges[0] == pytest.approx(2.2 * case.foil.span)
    with pytest.warns(ResolutionWarning, match="fewer than 20"):
        free_surface_grid(case, FlowCondition(speed=0.5, alpha_deg=4.0, depth=0.69))
