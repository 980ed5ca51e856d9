"""3D reconstruction from the beam solution (seed paper §3.4.2) and the station outputs."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from beam1d import (
    displaced_points,
    foil_surface_grid,
    linear_stiffness,
    nodal_loads,
    solve_linear,
    solve_nonlinear,
    station_motion,
    straight_beam,
    tip_motion,
    write_vtu,
)
from beam1d.rotations import rotation_about
from beam_reference import J_TORSION, G, coupled_section, isotropic_section, kinked_beam
from hydrofoil import load_case
from round_off import EPS, solve_tolerance


def cloud(count: int = 2000) -> np.ndarray:
    """Points around the kinked beam, including some beyond its ends (projected on the end nodes)."""
    rng = np.random.default_rng(2)
    return rng.uniform([-0.1, -0.2, -0.1], [0.3, 1.4, 0.1], size=(count, 3))


def test_rigid_translation_and_finite_rotation_are_reproduced_exactly() -> None:
    """Nodal values of a rigid motion x -> c + Q x (finite Q) move every point rigidly: the geodesic
    interpolation of equal rotations is that rotation and the linear interpolation of c + (Q - I) X
    is exact on the element (exactly, i.e. to round-off: the interpolated rotation and its product with
    the section vector take a few tens of operations, 32 eps of the coordinates; measured 1 eps)."""
    model = kinked_beam()
    template = solve_nonlinear(model, nodal_loads(model, -1, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), load_steps=1)
    rotation = rotation_about([0.2, 0.9, -0.4], 1.3)
    translation = np.array([0.3, -0.2, 0.5])
    rigid = replace(
        template,
        displacements=translation + model.nodes @ rotation.T - model.nodes,
        rotations=np.broadcast_to(rotation, (model.n_nodes, 3, 3)).copy(),
    )
    points = cloud()
    np.testing.assert_allclose(
        displaced_points(rigid, points),
        translation + points @ rotation.T,
        rtol=0,
        atol=32 * EPS * np.abs(points).max(),
    )


def test_rigid_motion_of_the_linear_solution_is_reproduced_exactly() -> None:
    """Linear kinematics: nodal values c + theta x X, theta give x + c + theta x x for every point
    (the infinitesimal rigid motion; round-off of an interpolation and a cross product, 16 eps of the
    coordinates; measured 1 eps)."""
    model = kinked_beam()
    template = solve_linear(model, nodal_loads(model, -1, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]))
    theta, translation = np.array([1e-3, -2e-3, 5e-4]), np.array([1e-3, 2e-3, -1e-3])
    rigid = replace(
        template,
        displacements=translation + np.cross(theta, model.nodes),
        rotation_vectors=np.broadcast_to(theta, (model.n_nodes, 3)).copy(),
    )
    points = cloud()
    np.testing.assert_allclose(
        displaced_points(rigid, points),
        points + translation + np.cross(theta, points),
        rtol=0,
        atol=16 * EPS * np.abs(points).max(),
    )


def test_reconstruction_interpolates_the_beam_and_moves_sections_rigidly() -> None:
    """On a deformed beam: points on the reference line follow the element's linear shape functions,
    and every section keeps its shape (distances between points of one section are preserved by the
    finite rotation; round-off of a rotation and an interpolation, 32 eps of the coordinates; measured
    0.2 eps)."""
    model = straight_beam(1.0, 5, coupled_section())
    solution = solve_nonlinear(model, nodal_loads(model, -1, [20.0, 0.0, 80.0, 3.0, 5.0, 1.0]), load_steps=2)
    on_line = model.nodes[2] + np.array([[0.0, 0.0, 0.0], [0.0, 0.05, 0.0], [0.0, 0.2, 0.0]])
    expected = on_line + np.array(
        [
            solution.displacements[2],
            0.75 * solution.displacements[2] + 0.25 * solution.displacements[3],
            solution.displacements[3],
        ]
    )
    round_off = 32 * EPS * np.abs(on_line).max()
    np.testing.assert_allclose(displaced_points(solution, on_line), expected, rtol=0, atol=round_off)
    section = np.column_stack([np.linspace(-0.05, 0.2, 7), np.full(7, 0.53), np.linspace(-0.02, 0.03, 7)])
    moved = displaced_points(solution, section)
    np.testing.assert_allclose(
        np.linalg.norm(moved[:, None] - moved[None], axis=-1),
        np.linalg.norm(section[:, None] - section[None], axis=-1),
        rtol=0,
        atol=round_off,
    )


def test_station_twist_and_vertical_displacement_under_a_tip_torque() -> None:
    """Tip torque T: twist T y / GJ at every station (Saint-Venant) and a point at chordwise offset d
    behind the shear center moves down by d theta (rigid section, small rotation); round-off of the solve,
    100 cond(K) eps = 1.7e-9 (measured 4e-15)."""
    model = straight_beam(1.375, 11, isotropic_section(shear_center=(0.08, 0.0)))
    torque = 2.0
    solution = solve_linear(model, nodal_loads(model, -1, [0.0, 0.0, 0.0, 0.0, torque, 0.0]))
    tolerance = solve_tolerance(linear_stiffness(model, free_only=True))
    y = 1.19
    station = station_motion(solution, y, point=[0.125, y, 0.0])
    twist = torque * y / (G * J_TORSION)
    assert station.twist == pytest.approx(twist, rel=tolerance)
    assert station.vertical_displacement == pytest.approx(-(0.125 - 0.08) * twist, rel=tolerance)
    assert tip_motion(solution).twist == pytest.approx(torque * 1.375 / (G * J_TORSION), rel=tolerance)


def test_nonlinear_twist_is_the_chord_angle() -> None:
    """A finite rotation of a section: the reported twist is the angle of the rotated chord in the
    (x, z) plane (what a laser sheet measures), exactly 0.3 rad for a rotation of 0.3 rad about y,
    unaffected by a rotation about x (vertical bending) applied first (to the few roundings of a
    rotation and an arctangent, 16 eps)."""
    model = straight_beam(1.0, 2, isotropic_section())
    template = solve_nonlinear(model, nodal_loads(model, -1, [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), load_steps=1)
    rotation = rotation_about([0, 1, 0], 0.3) @ rotation_about([1, 0, 0], 0.2)
    turned = replace(template, rotations=np.broadcast_to(rotation, (3, 3, 3)).copy())
    assert station_motion(turned, 0.5).twist == pytest.approx(0.3, rel=16 * EPS)
    assert np.allclose(station_motion(turned, 0.5).rotation, rotation)


def test_vtu_holds_the_beam_and_the_reconstructed_surface(tmp_path) -> None:
    """The VTU file (meshio) has the beam as line cells and the foil surface as quads, with the
    displacement field; the reconstructed surface points equal `displaced_points` (the same computation,
    written in float64: 4 eps of the coordinates)."""
    meshio = pytest.importorskip("meshio")
    case = load_case("ifremer-naca0015")
    model = straight_beam(case.foil.span, 6, isotropic_section(), reference_point=(0.08, 0.0))
    solution = solve_nonlinear(model, nodal_loads(model, -1, [0.0, 0.0, 30.0, 0.0, 1.0, 0.0]), load_steps=1)
    grid = foil_surface_grid(case, n_span=5, n_per_side=8)
    path = write_vtu(tmp_path / "beam.vtu", solution, grid)
    mesh = meshio.read(path)
    blocks = {block.type: len(block.data) for block in mesh.cells}
    n_contour = grid.shape[1]
    assert blocks == {"line": 6, "quad": 4 * n_contour}
    surface = mesh.points[model.n_nodes :]
    np.testing.assert_allclose(
        surface, displaced_points(solution, grid.reshape(-1, 3)), rtol=0, atol=4 * EPS * np.abs(surface).max()
    )
    np.testing.assert_allclose(
        mesh.point_data["displacement"][: model.n_nodes],
        solution.displacements,
        rtol=0,
        atol=4 * EPS * np.abs(solution.displacements).max(),
    )
