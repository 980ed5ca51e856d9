"""The 1D transfer chain: panels cut at the beam-node planes, forces projected with Eq. 7-11, rigid sections.

References and tolerances
-------------------------
* Seed paper §3.4.2, Eq. 7-11: F1 = (1 - xi) F, F2 = xi F, M1 = N1X x F1, M2 = N2X x F2. The nodal loads
  then have exactly the resultant force of the point forces and, about any point O, exactly their
  moment: (N1 - O) x F1 + M1 + (N2 - O) x F2 + M2 = (X - O) x F. Round-off only: that of sums of the
  n = 5600 sub-face forces, n eps of the sum of their magnitudes relative to the total (1.4e-12;
  measured 6e-15).
* The cut sub-faces tile the panels (vector areas sum exactly), so their pressure forces sum to the
  panel forces -p A, to the same round-off of sums. Every sub-face lies between two consecutive node planes, so its force goes
  to the element whose slab contains it (the purpose of the cut, paper §3.4.2).
* Reconstruction (paper §3.4.2): sections move rigidly, so a fluid vertex keeps its distance to the
  beam axis in the section plane under a pure twist (to the round-off of a rotation and an
  interpolation, 16 eps of the coordinates; measured 0.5 eps).
"""

from __future__ import annotations

import numpy as np
import pytest

import beam1d
from beam1d import straight_beam
from beam1d.section import SectionProperties
from beam1d.settings import BeamSettings
from coupling.adapters.beam import BeamState, BeamStructure
from coupling.interfaces import FluidLoads
from coupling.transfer.cutting import polygon_geometry
from coupling.transfer.forces import FaceForces, PointForces, SubfaceForces
from foil_meshes import foil_surface, smooth_pressure
from round_off import EPS

SPAN, CHORD, AXIS = 1.375, 0.25, np.array([0.093, 0.0])


def _beam(n_elements: int = 40):
    stiffness = np.diag([3e6, 8e5, 7e4, 660.0, 590.0, 1.5e4])
    stiffness[3, 4] = stiffness[4, 3] = -327.0  # the seed foil's bend-twist coupling (wash-in)
    section = SectionProperties(np.linalg.inv(stiffness), 0.5, np.array([0.1, 0.0]), np.zeros(3), 0.009)
    return straight_beam(SPAN, n_elements, section, reference_point=AXIS)


def _loads(vertices: np.ndarray, faces: np.ndarray) -> FluidLoads:
    centers, areas = polygon_geometry(vertices, faces)
    pressure = smooth_pressure(centers)
    forces = -pressure[:, None] * areas
    return FluidLoads(vertices, centers, areas, forces, forces.sum(axis=0), 0.0, pressure)


@pytest.fixture(scope="module")
def setup():
    model = _beam()
    vertices, faces = foil_surface(50, 24)  # the paper's BEM resolution: 100 around, 24 along the span
    forces = SubfaceForces.from_mesh(vertices, faces, model.nodes, np.tile([0.0, 1.0, 0.0], (model.n_nodes, 1)))
    return model, vertices, faces, forces


def test_projection_conserves_force_and_moment_to_round_off(setup) -> None:
    model, vertices, faces, forces = setup
    structure = BeamStructure(model, forces, BeamSettings(nonlinear=False))
    state = structure.solve(_loads(vertices, faces))
    points, point_forces = state.point_forces.points, state.point_forces.forces
    root = model.nodes[0]
    sums = len(point_forces) * EPS  # module doc: n eps of the magnitudes, relative to the total
    force_terms = np.abs(point_forces).sum(axis=0).max() / np.linalg.norm(point_forces.sum(axis=0))
    root_moments = np.cross(points - root, point_forces)
    moment_terms = np.abs(root_moments).sum(axis=0).max() / np.linalg.norm(root_moments.sum(axis=0))
    assert state.diagnostics["projection_force_error"] < sums * force_terms
    assert state.diagnostics["projection_moment_error"] < sums * moment_terms
    # ... and about another point, directly from the projected loads
    projected = beam1d.projected_point_forces(model, points, point_forces)
    point = np.array([0.3, 0.7, -0.2])
    resultant = projected.resultant(model, point)
    moment = state.point_forces.moment(point)
    terms = np.abs(np.cross(points - point, point_forces)).sum(axis=0).max()
    assert np.abs(resultant[3:] - moment).max() <= sums * terms


def test_cut_forces_equal_the_panel_forces_on_a_deformed_mesh(setup) -> None:
    _, vertices, faces, forces = setup
    deformed = vertices + np.column_stack([0.01 * vertices[:, 1] ** 2, 0 * vertices[:, 1], 0.05 * vertices[:, 1] ** 2])
    loads = _loads(deformed, faces)
    point_forces = forces.point_forces(loads)
    sums = len(loads.forces) * EPS * np.abs(loads.forces).sum(axis=0).max()  # module doc
    assert np.abs(point_forces.total_force - loads.total_force).max() <= sums
    # Forces follow the deformed faces, application points stay on the undeformed ones.
    assert np.array_equal(point_forces.points, forces.reference_centers)


def test_every_subface_projects_inside_its_own_element(setup) -> None:
    model, _, _, forces = setup
    elements, xi, _ = beam1d.project_onto_reference_line(model, forces.reference_centers)
    inside = (forces.subdivision.slabs >= 1) & (forces.subdivision.slabs <= model.n_elements)
    assert np.array_equal(elements[inside], forces.subdivision.slabs[inside] - 1)
    assert np.all((xi >= 0.0) & (xi <= 1.0))


def test_uncut_faces_straddle_elements() -> None:
    """Why the paper cuts: 24 panels over 40 elements, most panels span two elements."""
    model = _beam()
    vertices, faces = foil_surface(50, 24)
    corners_y = vertices[faces][..., 1]
    node_y = model.nodes[:, 1]
    inward = 16 * EPS * SPAN  # a corner on a node plane (two linspaces, a few roundings) does not cross it
    first = np.searchsorted(node_y, corners_y.min(axis=1) + inward)
    last = np.searchsorted(node_y, corners_y.max(axis=1) - inward)
    assert np.mean(last > first) > 0.5


def test_sections_move_rigidly_under_a_tip_torque() -> None:
    model = _beam(20)
    vertices, faces = foil_surface(20, 10)
    structure = BeamStructure(model, FaceForces(polygon_geometry(vertices, faces)[0]), BeamSettings(nonlinear=True))
    torque = beam1d.nodal_loads(model, -1, [0.0, 0.0, 0.0, 0.0, 5.0, 0.0])
    solution = beam1d.solve(model, torque, BeamSettings(nonlinear=True))
    state = BeamState(solution, np.zeros(3), PointForces(np.zeros((0, 3)), np.zeros((0, 3))))
    moved = structure.displaced(state, vertices)
    axis = np.column_stack([np.full(len(vertices), AXIS[0]), vertices[:, 1], np.full(len(vertices), AXIS[1])])
    moved_axis = beam1d.displaced_points(solution, axis)
    before = np.linalg.norm(vertices - axis, axis=1)
    after = np.linalg.norm(moved - moved_axis, axis=1)
    assert np.abs(after - before).max() < 16 * EPS * np.abs(vertices).max()  # module doc
    assert structure.station_motion(state, 1.19).twist_deg > 0.0  # a nose-up torque twists nose-up
