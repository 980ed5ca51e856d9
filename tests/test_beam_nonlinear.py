"""Geometrically exact beam (beam1d.solver.solve_nonlinear) against exact large-deflection solutions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_bvp

from beam1d import (
    Predictor,
    linked_point_forces,
    nodal_loads,
    solve_linear,
    solve_nonlinear,
    straight_beam,
    weight_and_buoyancy,
)
from beam1d.elements import element_constitutive, internal_forces, linear_element_stiffness, tangent_stiffness
from beam1d.rotations import exp_map
from beam_reference import I_VERTICAL, E, coupled_section, isotropic_section
from foiltools.errors import ConvergenceError
from round_off import EPS


@pytest.mark.parametrize("predictor", [Predictor.CHAIN, Predictor.NEWTON])
def test_tip_moment_rolls_the_cantilever_into_a_circle(predictor: Predictor) -> None:
    """M = 2 pi EI / L bends a cantilever into a full circle: the tip returns to the root with its
    rotation back to the identity (exact elastica; Simo & Vu-Quoc, CMAME 58, 1986, Fig. 7).

    A 1 % of L target would be loose. Under a pure moment every element of the one-point
    element is a chord of the circle at its exact length, so the polygon closes exactly: the tolerance
    is the Newton tolerance, 1e-9 of the load (1e-6 L on the closure and 1e-8 on rotations and radii leave
    margin for it; measured 1.4e-11 L and 7e-11).
    """
    length = 1.0
    model = straight_beam(length, 20, isotropic_section())
    moment = 2.0 * np.pi * E * I_VERTICAL / length
    solution = solve_nonlinear(
        model, nodal_loads(model, -1, [0, 0, 0, moment, 0, 0]), load_steps=4, predictor=predictor
    )
    assert np.linalg.norm(solution.positions[-1] - solution.positions[0]) < 1e-6 * length
    np.testing.assert_allclose(solution.rotations[-1], np.eye(3), atol=1e-8)
    # the nodes form the regular polygon of side L/N: circumradius (L/N) / (2 sin(pi/N))
    n = model.n_elements
    center = solution.positions[:-1].mean(axis=0)
    distance = np.linalg.norm(solution.positions - center, axis=1)
    np.testing.assert_allclose(distance, length / n / (2.0 * np.sin(np.pi / n)), rtol=1e-8)
    # half-way the section has turned by pi about x: rotation of the middle node
    np.testing.assert_allclose(solution.rotations[10] @ [0, 1, 0], [0, -1, 0], atol=1e-8)


def elastica_tip(load_parameter: float) -> np.ndarray:
    """Tip of the inextensible cantilever elastica under a vertical tip force, PL^2/EI = k.

    theta'' = -k cos(theta), theta(0) = 0, theta'(1) = 0 (s = arc length / L), solved with scipy's
    collocation BVP solver to 1e-10; returns [(L - y_tip)/L, w_tip/L, theta_tip]. For k = 1 this gives
    0.05643, 0.30172, 0.46135 (Mattiasson, IJNME 17, 1981, Table 1).
    """

    def equations(s, y):
        return np.vstack([y[1], -load_parameter * np.cos(y[0]), np.cos(y[0]), np.sin(y[0])])

    def boundary(start, end):
        return np.array([start[0], end[1], start[2], start[3]])

    s = np.linspace(0.0, 1.0, 201)
    guess = np.zeros((4, s.size))
    guess[2] = s
    solution = solve_bvp(equations, boundary, s, guess, tol=1e-10, max_nodes=100000)
    assert solution.success
    theta, _, y, w = solution.sol(1.0)
    return np.array([1.0 - y, w, theta])


@pytest.mark.parametrize("load_parameter", [1.0, 10.0])
def test_cantilever_tip_force_follows_the_elastica(load_parameter: float) -> None:
    """Large deflection under a fixed-direction tip force versus the elastica (Mattiasson 1981).

    Tolerance 1e-3 relative: the discretisation error of 40 one-point elements is O(1/N^2) ~ 3e-4
    and the section's finite axial and shear stiffness (the elastica is inextensible) adds about
    PL/(kGA w) ~ 1e-4.
    """
    model = straight_beam(1.0, 40, isotropic_section())
    force = load_parameter * E * I_VERTICAL
    solution = solve_nonlinear(model, nodal_loads(model, -1, [0, 0, force, 0, 0, 0]), load_steps=5)
    reference = elastica_tip(load_parameter)
    tip = solution.displacements[-1]
    measured = np.array([-tip[1], tip[2], solution.rotation_vectors[-1, 0]])
    np.testing.assert_allclose(measured, reference, rtol=1e-3)


def test_small_loads_nonlinear_equals_linear() -> None:
    """Nonlinear = linear for small loads (to 1e-6), on a fully coupled section with nodal
    forces and moments, rigidly linked offset forces, weight and buoyancy.

    The geometric terms are O(rotation) relative: at rotations below 1e-6 rad the two solutions agree
    to 1e-6 of the largest DOF. The difference must grow in proportion to the load (1000 times at a
    1000 times larger load, within 1 %), which shows that it is the physical nonlinearity and not
    solver noise, and that the comparison can fail.
    """
    model = straight_beam(1.375, 12, coupled_section())
    base = (
        nodal_loads(model, [-1, 5], [[1.0, -2.0, 3.0, 0.2, -0.1, 0.3], [0.5, 0.0, -1.0, 0.0, 0.4, 0.0]])
        + linked_point_forces(model, [[0.3, 1.375, 0.05], [-0.2, 0.7, 0.0]], [[0.0, 0.0, 2.0], [1.0, 0.0, -1.0]])
        + weight_and_buoyancy(model, (0.0, 0.0, -9.81), 1000.0)
    )
    differences = []
    for scale in (1e-4, 1e-1):
        loads = base.scaled(scale)
        linear = solve_linear(model, loads)
        nonlinear = solve_nonlinear(model, loads, load_steps=1)
        size = np.abs(linear.dof_vector).max()
        difference = np.abs(nonlinear.dof_vector - linear.dof_vector).max() / size
        differences.append(difference)
        if scale == 1e-4:
            assert np.abs(linear.rotation_vectors).max() < 1e-6
    assert differences[0] < 1e-6
    assert differences[1] / differences[0] == pytest.approx(1000.0, rel=0.01)


def test_tangent_is_the_derivative_of_the_internal_forces() -> None:
    """The complex-step tangent equals the linear element stiffness at the reference state and central
    finite differences of the internal forces in a strongly deformed state.

    A complex-step derivative has no subtractive cancellation (Squire & Trapp, SIAM Rev. 40, 1998): its
    round-off is that of evaluating the forces, a few tens of operations per entry, 64 eps (measured
    0.6 eps). The central difference with h = 1e-6 errs by the truncation ~ h^2 and the cancellation
    ~ eps / h, relative to the tangent; 100 (h^2 + eps/h) = 2.2e-8 leaves room for the ratio of the
    forces to the tangent's entries (measured 3e-11).
    """
    model = straight_beam(1.0, 3, coupled_section())
    constitutive = element_constitutive(model)
    identity = np.broadcast_to(np.eye(3), (model.n_nodes, 3, 3))
    at_rest = tangent_stiffness(model, model.nodes, identity, constitutive)
    linear = linear_element_stiffness(model, constitutive)
    assert np.abs(at_rest - linear).max() <= 64 * EPS * np.abs(linear).max()

    rng = np.random.default_rng(7)
    positions = model.nodes + 0.05 * rng.normal(size=model.nodes.shape)
    rotations = exp_map(0.6 * rng.normal(size=(model.n_nodes, 3)))
    tangent = tangent_stiffness(model, positions, rotations, constitutive)
    step = 1e-6
    for column in range(12):
        node, component = divmod(column, 6)
        plus_x, minus_x = positions.copy(), positions.copy()
        plus_r, minus_r = rotations.copy(), rotations.copy()
        if component < 3:
            plus_x[node, component] += step
            minus_x[node, component] -= step
        else:
            spin = np.zeros(3)
            spin[component - 3] = step
            plus_r[node] = exp_map(spin) @ rotations[node]
            minus_r[node] = exp_map(-spin) @ rotations[node]
        plus, _ = internal_forces(model, plus_x, plus_r, constitutive)
        minus, _ = internal_forces(model, minus_x, minus_r, constitutive)
        difference = (plus[0] - minus[0]) / (2 * step)
        assert (
            np.abs(difference - tangent[0, :, column]).max() <= 100 * (step**2 + EPS / step) * np.abs(tangent[0]).max()
        )


def test_internal_forces_balance_in_any_configuration() -> None:
    """Each element's nodal forces sum to zero and their moments about any point vanish, for an
    arbitrary configuration (Newton's third law of the discrete element). Round-off: the two nodal
    forces are one resultant with both signs (4 eps); the moments add four cross products with arms up
    to 1.2 m (32 eps of the force times the arm; measured 0.5 eps).
    """
    model = straight_beam(1.0, 4, coupled_section())
    rng = np.random.default_rng(11)
    positions = model.nodes + 0.1 * rng.normal(size=model.nodes.shape)
    rotations = exp_map(rng.normal(size=(model.n_nodes, 3)))
    forces, _ = internal_forces(model, positions, rotations, element_constitutive(model))
    size = np.abs(forces).max()
    np.testing.assert_allclose(forces[:, :3] + forces[:, 6:9], 0.0, atol=4 * EPS * size)
    point = rng.normal(size=3)
    moments = (
        np.cross(positions[:-1] - point, forces[:, :3])
        + np.cross(positions[1:] - point, forces[:, 6:9])
        + forces[:, 3:6]
        + forces[:, 9:12]
    )
    arm = max(1.0, np.abs(positions - point).max())
    np.testing.assert_allclose(moments, 0.0, atol=32 * EPS * size * arm)


def test_root_reaction_balances_the_loads_in_the_deformed_state() -> None:
    """Global equilibrium after a large deflection with rigidly linked offset forces: the root reaction
    balances the applied forces, and their moments about the root with the link arms turned with the
    sections (statics of the deformed body). Newton stops when the out-of-balance load is below 1e-10
    of the applied load (one norm over the free DOFs): the sum of the nodal out-of-balance forces is
    then below sqrt(n_nodes) 1e-10 of it, and their moments below (1 + L) times that (measured 7e-12).
    """
    model = straight_beam(1.0, 30, isotropic_section())
    tip = model.nodes[-1]
    loads = linked_point_forces(
        model, tip + np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.02]]), [[0, 0, 150.0], [0, 40.0, 90.0]]
    )
    newton = 1e-10
    solution = solve_nonlinear(model, loads, load_steps=4, tolerance=newton)
    assert solution.displacements[-1, 2] > 0.2  # large deflection indeed
    reaction = solution.reactions
    applied = loads.nodal_vector(solution.rotations)
    arms = solution.positions - solution.positions[0]
    total_moment = applied[:, 3:].sum(axis=0) + np.cross(arms, applied[:, :3]).sum(axis=0)
    out_of_balance = np.sqrt(model.n_nodes) * newton * np.linalg.norm(applied)
    np.testing.assert_allclose(reaction[:3], -applied[:, :3].sum(axis=0), rtol=0, atol=out_of_balance)
    np.testing.assert_allclose(reaction[3:], -total_moment, rtol=0, atol=(1.0 + np.abs(arms).max()) * out_of_balance)


def test_non_convergence_raises_with_the_residual_history() -> None:
    """One Newton iteration and no bisection cannot solve a large-rotation problem: ConvergenceError
    with one record per iteration (the contract of foiltools.errors)."""
    model = straight_beam(1.0, 10, isotropic_section())
    loads = nodal_loads(model, -1, [0, 0, 10.0 * E * I_VERTICAL, 0, 0, 0])
    with pytest.raises(ConvergenceError) as caught:
        solve_nonlinear(model, loads, load_steps=1, max_iterations=1, max_bisections=0)
    history = caught.value.history
    assert len(history) == 2 and all("residual_norm" in record for record in history)
    assert history[-1]["residual_norm"] > 1e-9 * history[0]["residual_norm"]  # above the Newton tolerance
