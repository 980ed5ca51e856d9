"""Linear Timoshenko beam elements against closed forms (beam1d.elements, beam1d.solvers.solve_linear).

The element uses one-point (reduced) integration with the residual-bending correction of its
compliance, which makes it the exact element of a uniform beam with any coupled 6x6 section law
(beam1d.elements docstring): under end loads its nodal values equal the closed-form solution of the
beam equations, so the tolerances below are round-off tolerances unless stated otherwise.
"""

from __future__ import annotations

import numpy as np
import pytest

from beam1d import linear_stiffness, nodal_loads, solve_linear, straight_beam
from beam1d.model import beam_model
from beam1d.rotations import rotation_about
from beam_reference import (
    AREA,
    I_VERTICAL,
    J_TORSION,
    LENGTH,
    ORDER,
    SHEAR_FACTOR,
    E,
    G,
    closed_form_cantilever,
    coupled_section,
    isotropic_section,
)


def test_cantilever_tip_force_timoshenko() -> None:
    """Tip force P on a Timoshenko cantilever: w = PL^3/(3EI) + PL/(kGA) (Timoshenko & Gere 1972).

    A 0.5 % target with 20 elements would be loose: the element is exact for a uniform beam, so the
    tolerance is round-off (1e-9), which also proves the absence of shear locking (a locking element
    would be stiff by orders of magnitude for L/h = 100).
    """
    model = straight_beam(LENGTH, 20, isotropic_section())
    load = 250.0
    solution = solve_linear(model, nodal_loads(model, -1, [0.0, 0.0, load, 0.0, 0.0, 0.0]))
    expected = load * LENGTH**3 / (3 * E * I_VERTICAL) + load * LENGTH / (SHEAR_FACTOR * G * AREA)
    assert solution.displacements[-1, 2] == pytest.approx(expected, rel=1e-9)
    # the tip slope of the shear-flexible cantilever is PL^2/(2EI) (shear adds no rotation)
    assert solution.rotation_vectors[-1, 0] == pytest.approx(load * LENGTH**2 / (2 * E * I_VERTICAL), rel=1e-9)


def test_cantilever_tip_torque() -> None:
    """Tip torque T: twist TL/GJ, linear along the span (Saint-Venant torsion); round-off tolerance."""
    model = straight_beam(LENGTH, 7, isotropic_section())
    torque = 3.0
    solution = solve_linear(model, nodal_loads(model, -1, [0.0, 0.0, 0.0, 0.0, torque, 0.0]))
    expected = torque * model.nodes[:, 1] / (G * J_TORSION)
    np.testing.assert_allclose(solution.rotation_vectors[:, 1], expected, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(solution.displacements, 0.0, atol=1e-14)


def test_coupled_section_tip_moments_give_compliance_times_moment() -> None:
    """Pure tip moments on a fully coupled section: uniform strains = S . [0, M] (to 1e-10).

    Under end moments the resultants are constant, so the curvatures (differences of nodal rotations
    over the element length), the axial and shear strains ((u2 - u1)/L + t x theta_mid) and the
    solver's midpoint strains all equal S . [0, M] exactly; 1e-10 relative leaves room for round-off
    of the sparse solve with stiffness ratios of 4e4.
    """
    section = coupled_section()
    model = straight_beam(1.3, 9, section, reference_point=(0.0, 0.0))
    moment = np.array([12.0, -7.0, 30.0])  # global (Mx, My, Mz)
    solution = solve_linear(model, nodal_loads(model, -1, np.concatenate([np.zeros(3), moment])))
    expected = section.compliance @ np.concatenate([np.zeros(3), moment[[1, 0, 2]]])  # section order
    scale = np.abs(expected).max()
    lengths = model.lengths[:, None]
    curvature = np.diff(solution.rotation_vectors, axis=0) / lengths  # global [x, y, z]
    theta_mid = 0.5 * (solution.rotation_vectors[:-1] + solution.rotation_vectors[1:])
    strain = np.diff(solution.displacements, axis=0) / lengths + np.cross(model.tangents, theta_mid)
    measured = np.concatenate([strain, curvature], axis=1)[:, ORDER]
    np.testing.assert_allclose(measured, np.broadcast_to(expected, measured.shape), rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(solution.strains, np.broadcast_to(expected, measured.shape), rtol=0, atol=1e-10 * scale)
    assert abs(expected[3]) > 0.1 * scale and abs(section.stiffness[3, 4]) > 0 and abs(section.stiffness[0, 3]) > 0


@pytest.mark.parametrize("n_elements", [1, 5, 20])
def test_coupled_section_tip_force_matches_closed_form(n_elements: int) -> None:
    """Tip force and moment on a fully coupled section: nodal values equal the closed-form solution.

    Reference: the coupled linear beam equations integrated exactly (`closed_form_cantilever`). The
    element is exact for a uniform beam, so even one element matches; tolerance 1e-9 of the largest
    displacement (round-off).
    """
    section = coupled_section()
    length = 1.375
    model = straight_beam(length, n_elements, section, reference_point=(0.0, 0.0))
    force, moment = np.array([40.0, -300.0, 25.0]), np.array([2.0, -1.5, 4.0])
    solution = solve_linear(model, nodal_loads(model, -1, np.concatenate([force, moment])))
    displacement, rotation = closed_form_cantilever(section.compliance, length, model.nodes[:, 1], force, moment)
    np.testing.assert_allclose(solution.displacements, displacement, rtol=0, atol=1e-9 * np.abs(displacement).max())
    np.testing.assert_allclose(solution.rotation_vectors, rotation, rtol=0, atol=1e-9 * np.abs(rotation).max())
    np.testing.assert_allclose(
        solution.reactions, -np.concatenate([force, moment + np.cross([0, length, 0], force)]), rtol=1e-9, atol=1e-9
    )


def test_inclined_beam_is_the_rotated_straight_beam() -> None:
    """Frame invariance: a beam along an arbitrary direction (frames rotated with it) under the rotated
    load gives the rotated solution of the beam along +y; round-off tolerance.
    """
    section = coupled_section(seed=5)
    straight = straight_beam(1.0, 6, section, reference_point=(0.0, 0.0))
    rotation = rotation_about([0.3, -0.5, 0.8], 1.1)
    tilted = beam_model(
        straight.nodes @ rotation.T + [0.2, -0.1, 0.4],
        section,
        reference_points=(0.0, 0.0),
        frames=np.einsum("ij,ejk->eik", rotation, straight.frames),
    )
    load = np.array([10.0, -20.0, 30.0, 1.0, 2.0, -3.0])
    base = solve_linear(straight, nodal_loads(straight, -1, load))
    rotated_load = np.concatenate([rotation @ load[:3], rotation @ load[3:]])
    turned = solve_linear(tilted, nodal_loads(tilted, -1, rotated_load))
    np.testing.assert_allclose(
        turned.displacements, base.displacements @ rotation.T, atol=1e-10 * np.abs(base.displacements).max()
    )
    np.testing.assert_allclose(
        turned.rotation_vectors, base.rotation_vectors @ rotation.T, atol=1e-10 * np.abs(base.rotation_vectors).max()
    )


def test_unconstrained_stiffness_has_exactly_six_rigid_modes() -> None:
    """The free-free stiffness is symmetric and annihilates the 6 rigid motions, and only them
    (no spurious zero-energy mode of the one-point integration); eigenvalue tolerance 1e-10 relative.
    """
    model = straight_beam(2.0, 4, coupled_section())
    stiffness = linear_stiffness(model).toarray()
    assert np.abs(stiffness - stiffness.T).max() <= 1e-12 * np.abs(stiffness).max()
    eigenvalues = np.linalg.eigvalsh(stiffness)
    assert np.sum(np.abs(eigenvalues) < 1e-10 * eigenvalues.max()) == 6
    for axis in np.eye(3):
        rigid = np.concatenate([np.cross(axis, model.nodes), np.broadcast_to(axis, (model.n_nodes, 3))], axis=1)
        assert np.abs(stiffness @ rigid.ravel()).max() <= 1e-9 * np.abs(stiffness).max()


def test_free_stiffness_and_dof_numbering_reproduce_the_linear_solve() -> None:
    """The exposed free-DOF stiffness (for the coupling's divergence analysis) times the linear
    solution gives back the applied nodal loads, and `component_dofs(4)` picks the twists; round-off."""
    model = straight_beam(1.375, 8, coupled_section())
    nodal = np.zeros((model.n_nodes, 6))
    nodal[1:, 2] = 3.0  # strip-theory-like vertical nodal forces
    nodal[1:, 4] = 0.2  # and nodal torques
    solution = solve_linear(model, nodal)
    stiffness = linear_stiffness(model, free_only=True)
    applied = stiffness @ solution.dof_vector[model.free_dofs]
    np.testing.assert_allclose(applied, nodal.ravel()[model.free_dofs], atol=1e-9 * np.abs(nodal).max())
    np.testing.assert_array_equal(solution.dof_vector[model.component_dofs(4)], solution.rotation_vectors[:, 1])
