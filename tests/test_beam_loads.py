"""Beam loads: the projection of the seed paper (Eq. 7-11), weight and buoyancy, the named loads."""

from __future__ import annotations

import numpy as np
import pytest

from beam1d import (
    linear_stiffness,
    linked_point_forces,
    named_loads,
    project_onto_reference_line,
    projected_point_forces,
    solve_linear,
    straight_beam,
    weight_and_buoyancy,
)
from beam1d.section import SectionProperties
from beam_reference import coupled_section, isotropic_section, kinked_beam
from hydrofoil import load_case, parse_load
from round_off import EPS, solve_tolerance


def test_projection_conserves_force_and_moment() -> None:
    """Eq. 7-11 conserve the total force and the total moment about any point: F1 + F2 = F and
    N1 x F1 + M1 + N2 x F2 + M2 = X x F exactly, so only round-off of sums over n = 5000 points remains,
    at most n eps sum |terms| (Higham 2002, §4.2; 1.1e-12 relative, measured 7e-17).
    """
    model = kinked_beam()
    rng = np.random.default_rng(4)
    points = rng.uniform([-0.1, -0.1, -0.1], [0.3, 1.4, 0.1], size=(5000, 3))
    forces = rng.normal(size=(5000, 3)) * [5.0, 1.0, 20.0]
    loads = projected_point_forces(model, points, forces)
    for about in (np.zeros(3), rng.normal(size=3), np.array([10.0, -3.0, 5.0])):
        expected = np.concatenate([forces.sum(axis=0), np.cross(points - about, forces).sum(axis=0)])
        measured = loads.resultant(model, about)
        scale = np.abs(forces).sum() * (1.0 + np.abs(points - about).max())
        assert np.abs(measured - expected).max() <= len(points) * EPS * scale


def test_projection_of_one_force_follows_equations_7_to_11() -> None:
    """A single force: xi = |N1 Xp| / |N1 N2| (Eq. 7), F1 = (1 - xi) F, F2 = xi F (Eq. 8-9),
    M1 = N1X x F1, M2 = N2X x F2 (Eq. 10-11); values computed by hand (exact arithmetic: a projection,
    a product and a cross product, 16 eps of the largest value)."""
    model = straight_beam(1.0, 4, isotropic_section())  # nodes every 0.25 m along y
    point, force = np.array([0.1, 0.3, 0.05]), np.array([1.0, 2.0, -4.0])
    loads = projected_point_forces(model, point[None], force[None])
    xi = (0.3 - 0.25) / 0.25
    n1, n2 = model.nodes[1], model.nodes[2]
    round_off = 16 * EPS * np.abs(force).max()
    np.testing.assert_allclose(
        loads.nodal[1],
        np.concatenate([(1 - xi) * force, np.cross(point - n1, (1 - xi) * force)]),
        rtol=0,
        atol=round_off,
    )
    np.testing.assert_allclose(
        loads.nodal[2], np.concatenate([xi * force, np.cross(point - n2, xi * force)]), rtol=0, atol=round_off
    )
    assert np.abs(np.delete(loads.nodal, [1, 2], axis=0)).max() == 0.0
    elements, position, feet = project_onto_reference_line(model, point[None])
    assert elements[0] == 1 and position[0] == pytest.approx(xi) and feet[0] == pytest.approx([0.0, 0.3, 0.0])


def test_weight_and_buoyancy_half_element_lumping() -> None:
    """Uniform beam: the lumped loads sum to (rho_w A - m) g L vertically and their moment about the
    root is that of the distributed load, (rho_w A - m) g L^2 / 2 about x plus the torque of the
    offset centers (exact for the half-element rule on a uniform beam, round-off tolerance); the end
    nodes carry half of an inner node's share (seed paper §3.3). Round-off: sums and a mean over the
    n + 1 = 11 nodes, a few roundings per term: 4 (n + 1) eps of the total (measured 1 eps).
    """
    mass, area, length, n = 1.5, 0.0064, 1.375, 10
    section = SectionProperties(
        np.linalg.inv(np.diag([1e7, 1e6, 1e6, 500.0, 900.0, 2e4])), mass, np.array([0.12, 0.001]), np.zeros(3), area
    )
    model = straight_beam(
        length, n, section, reference_point=(0.09, 0.0), displaced_area=area, buoyancy_center=(0.105, 0.0)
    )
    g, rho = 9.81, 1000.0
    loads = weight_and_buoyancy(model, (0.0, 0.0, -g), rho)
    net = (rho * area - mass) * g
    resultant = loads.resultant(model, model.nodes[0])
    sums = 4 * model.n_nodes * EPS
    np.testing.assert_allclose(resultant[:3], [0.0, 0.0, net * length], rtol=0, atol=sums * abs(net) * length)
    # torque about y of weight at x = 0.12 and buoyancy at x = 0.105 (arms from the shear center 0.09)
    torque = (-(0.12 - 0.09) * (-mass * g) - (0.105 - 0.09) * (rho * area * g)) * length
    moments = [net * length**2 / 2.0, torque, 0.0]
    np.testing.assert_allclose(resultant[3:], moments, rtol=0, atol=sums * np.abs(moments).max())
    vertical = loads.nodal_vector()[:, 2]
    np.testing.assert_allclose(vertical[[0, -1]], 0.5 * vertical[1:-1].mean(), rtol=sums)
    # gravity rotated (the coupling passes gravity rotated by the angle of attack): forces turn with it
    tilted = weight_and_buoyancy(model, (g * np.sin(0.1), 0.0, -g * np.cos(0.1)), rho)
    np.testing.assert_allclose(
        tilted.resultant(model)[[0, 2]],
        net * length * np.array([-np.sin(0.1), np.cos(0.1)]),
        rtol=0,
        atol=sums * abs(net) * length,
    )


def test_named_tip_loads_act_on_the_tip_section() -> None:
    """`tip-force:FZ@XC` acts through x = XC c on the tip chord line (moment about y = -(XC c - x_sc) FZ
    about the shear center), `tip-torque:MY` is the moment MY about +y; `reference` is weight and
    buoyancy (docs/conventions.md). Exact arithmetic: a product and a difference per nodal value
    (16 eps of the force), a sum over the nodes for the resultant (4 (n + 1) eps).
    """
    case = load_case("ifremer-naca0015")
    section = SectionProperties(
        np.linalg.inv(np.diag([1e7, 1e6, 1e6, 500.0, 900.0, 2e4])), 1.2, np.array([0.1, 0.0]), np.zeros(3), 6e-3
    )
    model = straight_beam(case.foil.span, 8, section, reference_point=(0.08, 0.0))
    force = named_loads(model, case, parse_load("tip-force:12@0.25"))
    tip = force.nodal_vector()[-1]
    np.testing.assert_allclose(
        tip, [0.0, 0.0, 12.0, 0.0, -(0.25 * 0.25 - 0.08) * 12.0, 0.0], rtol=0, atol=16 * EPS * 12.0
    )
    torque = named_loads(model, case, parse_load("tip-torque:-2.5"))
    np.testing.assert_allclose(torque.nodal_vector()[-1], [0.0, 0.0, 0.0, 0.0, -2.5, 0.0])
    reference = named_loads(model, case, parse_load("reference"))
    # straight_beam was given no displaced area: the reference load is the weight alone here
    weight = -1.2 * case.water.gravity * case.foil.span
    assert reference.resultant(model)[2] == pytest.approx(weight, rel=4 * model.n_nodes * EPS)


def test_linked_force_arm_turns_with_the_node() -> None:
    """A rigidly linked force: moment (R r) x F with the arm rotated by the node (the rigid link of the
    seed paper §3.3), r x F in the reference state; exact (the quarter turn has entries 0 and 1, the
    cross product |r x F| = 0.5 N m rounds at most 4 times)."""
    model = straight_beam(1.0, 2, isotropic_section())
    loads = linked_point_forces(model, [[0.1, 1.0, 0.0]], [[0.0, 0.0, 5.0]])
    assert loads.link_nodes.tolist() == [2]
    np.testing.assert_allclose(loads.nodal_vector()[-1, 3:], np.cross([0.1, 0.0, 0.0], [0.0, 0.0, 5.0]))
    quarter_turn = np.broadcast_to(
        np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]), (3, 3, 3)
    )  # about +y
    np.testing.assert_allclose(
        loads.nodal_vector(quarter_turn)[-1, 3:],
        np.cross([0.0, 0.0, -0.1], [0.0, 0.0, 5.0]),
        rtol=0,
        atol=4 * EPS * 0.5,
    )


def test_projected_and_linked_loads_agree_under_the_linear_solver_at_nodes() -> None:
    """A force on a node's section projected with Eq. 7-11 (xi = 0) equals the same force rigidly
    linked to that node: same nodal force and moment to a few roundings, hence the same linear solution
    to 100 cond(K) eps (round-off of the solve, 8.6e-11; measured 1e-14)."""
    model = straight_beam(1.0, 5, coupled_section())
    point, force = np.array([[0.05, 0.6, 0.02]]), np.array([[1.0, 0.5, 3.0]])
    projected = solve_linear(model, projected_point_forces(model, point, force))
    linked = solve_linear(model, linked_point_forces(model, point, force))
    tolerance = solve_tolerance(linear_stiffness(model, free_only=True))
    np.testing.assert_allclose(
        projected.dof_vector, linked.dof_vector, rtol=0, atol=tolerance * np.abs(linked.dof_vector).max()
    )
