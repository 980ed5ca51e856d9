"""Linear Timoshenko beam elements against closed forms (beam1d.elements, beam1d.solver.solve_linear).

The element uses one-point (reduced) integration with the residual-bending correction of its
compliance, which makes it the exact element of a uniform beam with any coupled 6x6 section law
(beam1d.elements docstring): under end loads its nodal values equal the closed-form solution of the
beam equations, so the tolerances below are round-off tolerances unless stated otherwise: those of
a linear solve are `round_off.solve_tolerance` of the clamped stiffness, 100 cond(K) eps with K
Jacobi-scaled (Higham 2002, §7.1; from 5e-13 for one element to 2e-8 for 20 slender ones, where the
measured errors stay below 2e-12), those of a few operations are counted in eps.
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
from round_off import EPS, solve_tolerance


def test_cantilever_tip_force_timoshenko() -> None:
    """Tip force P on a Timoshenko cantilever: w = PL^3/(3EI) + PL/(kGA) (Timoshenko & Gere 1972).

    A 0.5 % target with 20 elements would be loose: the element is exact for a uniform beam, so the
    tolerance is round-off (100 cond(K) eps = 1.6e-8; measured 1.3e-12), which also proves the absence
    of shear locking (a locking element would be stiff by orders of magnitude for L/h = 100).
    """
    model = straight_beam(LENGTH, 20, isotropic_section())
    tolerance = solve_tolerance(linear_stiffness(model, free_only=True))
    load = 250.0
    solution = solve_linear(model, nodal_loads(model, -1, [0.0, 0.0, load, 0.0, 0.0, 0.0]))
    expected = load * LENGTH**3 / (3 * E * I_VERTICAL) + load * LENGTH / (SHEAR_FACTOR * G * AREA)
    assert solution.displacements[-1, 2] == pytest.approx(expected, rel=tolerance)
    # the tip slope of the shear-flexible cantilever is PL^2/(2EI) (shear adds no rotation)
    assert solution.rotation_vectors[-1, 0] == pytest.approx(load * LENGTH**2 / (2 * E * I_VERTICAL), rel=tolerance)


def test_cantilever_tip_torque() -> None:
    """Tip torque T: twist TL/GJ, linear along the span (Saint-Venant torsion); round-off tolerance
    (100 cond(K) eps = 2.9e-10; measured 1e-15). The displacements stay zero: the section is uncoupled."""
    model = straight_beam(LENGTH, 7, isotropic_section())
    tolerance = solve_tolerance(linear_stiffness(model, free_only=True))
    torque = 3.0
    solution = solve_linear(model, nodal_loads(model, -1, [0.0, 0.0, 0.0, 0.0, torque, 0.0]))
    expected = torque * model.nodes[:, 1] / (G * J_TORSION)
    np.testing.assert_allclose(solution.rotation_vectors[:, 1], expected, rtol=tolerance, atol=0.0)
    np.testing.assert_allclose(solution.displacements, 0.0, atol=tolerance * LENGTH * np.abs(expected).max())


def test_coupled_section_tip_moments_give_compliance_times_moment() -> None:
    """Pure tip moments on a fully coupled section: uniform strains = S . [0, M] (to round-off).

    Under end moments the resultants are constant, so the curvatures (differences of nodal rotations
    over the element length), the axial and shear strains ((u2 - u1)/L + t x theta_mid) and the
    solver's midpoint strains all equal S . [0, M] exactly; the tolerance is the round-off of the sparse
    solve with stiffness ratios of 4e4, 100 cond(K) eps = 7.8e-10 (measured 6.5e-13).
    """
    section = coupled_section()
    model = straight_beam(1.3, 9, section, reference_point=(0.0, 0.0))
    tolerance = solve_tolerance(linear_stiffness(model, free_only=True))
    moment = np.array([12.0, -7.0, 30.0])  # global (Mx, My, Mz)
    solution = solve_linear(model, nodal_loads(model, -1, np.concatenate([np.zeros(3), moment])))
    expected = section.compliance @ np.concatenate([np.zeros(3), moment[[1, 0, 2]]])  # section order
    scale = np.abs(expected).max()
    lengths = model.lengths[:, None]
    curvature = np.diff(solution.rotation_vectors, axis=0) / lengths  # global [x, y, z]
    theta_mid = 0.5 * (solution.rotation_vectors[:-1] + solution.rotation_vectors[1:])
    strain = np.diff(solution.displacements, axis=0) / lengths + np.cross(model.tangents, theta_mid)
    measured = np.concatenate([strain, curvature], axis=1)[:, ORDER]
    np.testing.assert_allclose(measured, np.broadcast_to(expected, measured.shape), rtol=0, atol=tolerance * scale)
    np.testing.assert_allclose(
        solution.strains, np.broadcast_to(expected, measured.shape), rtol=0, atol=tolerance * scale
    )
    assert abs(expected[3]) > 0.1 * scale and abs(section.stiffness[3, 4]) > 0 and abs(section.stiffness[0, 3]) > 0


@pytest.mark.parametrize("n_elements", [1, 5, 20])
def test_coupled_section_tip_force_matches_closed_form(n_elements: int) -> None:
    """Tip force and moment on a fully coupled section: nodal values equal the closed-form solution.

    Reference: the coupled linear beam equations integrated exactly (`closed_form_cantilever`). The
    element is exact for a uniform beam, so even one element matches; tolerance 100 cond(K) eps of the
    largest value (round-off: 5e-13, 9e-11 and 1.3e-8 for 1, 5 and 20 elements; measured 3e-16, 7e-14
    and 6e-13).
    """
    section = coupled_section()
    length = 1.375
    model = straight_beam(length, n_elements, section, reference_point=(0.0, 0.0))
    tolerance = solve_tolerance(linear_stiffness(model, free_only=True))
    force, moment = np.array([40.0, -300.0, 25.0]), np.array([2.0, -1.5, 4.0])
    solution = solve_linear(model, nodal_loads(model, -1, np.concatenate([force, moment])))
    displacement, rotation = closed_form_cantilever(section.compliance, length, model.nodes[:, 1], force, moment)
    np.testing.assert_allclose(
        solution.displacements, displacement, rtol=0, atol=tolerance * np.abs(displacement).max()
    )
    np.testing.assert_allclose(solution.rotation_vectors, rotation, rtol=0, atol=tolerance * np.abs(rotation).max())
    reactions = -np.concatenate([force, moment + np.cross([0, length, 0], force)])
    np.testing.assert_allclose(solution.reactions, reactions, rtol=0, atol=tolerance * np.abs(reactions).max())


def test_inclined_beam_is_the_rotated_straight_beam() -> None:
    """Frame invariance: a beam along an arbitrary direction (frames rotated with it) under the rotated
    load gives the rotated solution of the beam along +y; round-off tolerance, 100 cond(K) eps of the
    worse conditioned of the two systems (4.7e-9; measured 2.4e-12).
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
    tolerance = max(solve_tolerance(linear_stiffness(model, free_only=True)) for model in (straight, tilted))
    np.testing.assert_allclose(
        turned.displacements, base.displacements @ rotation.T, rtol=0, atol=tolerance * np.abs(base.displacements).max()
    )
    np.testing.assert_allclose(
        turned.rotation_vectors,
        base.rotation_vectors @ rotation.T,
        rtol=0,
        atol=tolerance * np.abs(base.rotation_vectors).max(),
    )


def test_unconstrained_stiffness_has_exactly_six_rigid_modes() -> None:
    """The free-free stiffness is symmetric and annihilates the 6 rigid motions, and only them
    (no spurious zero-energy mode of the one-point integration).

    Round-off: an entry of the assembled matrix is a sum of products of a 12x12 element matrix, a few
    tens of roundings, so symmetry and K r = 0 hold to 64 eps of the terms (measured 0.14 eps and
    0.05 eps). A computed eigenvalue errs by a small multiple of n eps max|lambda| (Weyl's theorem with
    the backward error of the symmetric eigensolver; Golub & Van Loan, "Matrix Computations", 4th ed.,
    2013, §8.1): zero means below 100 n eps max|lambda| = 7e-13 (measured 5e-17), and the seventh
    eigenvalue must lie far above it (measured 1.5e-6).
    """
    model = straight_beam(2.0, 4, coupled_section())
    stiffness = linear_stiffness(model).toarray()
    assert np.abs(stiffness - stiffness.T).max() <= 64 * EPS * np.abs(stiffness).max()
    eigenvalues = np.linalg.eigvalsh(stiffness)
    zero = 100 * len(eigenvalues) * EPS * np.abs(eigenvalues).max()
    assert np.sum(np.abs(eigenvalues) < zero) == 6
    assert np.sort(np.abs(eigenvalues))[6] > 1e3 * zero
    for axis in np.eye(3):
        rigid = np.concatenate([np.cross(axis, model.nodes), np.broadcast_to(axis, (model.n_nodes, 3))], axis=1)
        terms = np.abs(stiffness) @ np.abs(rigid.ravel())
        assert np.abs(stiffness @ rigid.ravel()).max() <= 64 * EPS * terms.max()


def test_free_stiffness_and_dof_numbering_reproduce_the_linear_solve() -> None:
    """The exposed free-DOF stiffness (for the coupling's divergence analysis) times the linear
    solution gives back the applied nodal loads, and `component_dofs(4)` picks the twists. Round-off:
    the residual of a backward-stable solve is a small multiple of n eps |K| |u| (Higham 2002, §7.1);
    10 n eps |K| |u| per DOF (n = 48 free DOFs) against 19 eps measured."""
    model = straight_beam(1.375, 8, coupled_section())
    nodal = np.zeros((model.n_nodes, 6))
    nodal[1:, 2] = 3.0  # strip-theory-like vertical nodal forces
    nodal[1:, 4] = 0.2  # and nodal torques
    solution = solve_linear(model, nodal)
    stiffness = linear_stiffness(model, free_only=True)
    free = solution.dof_vector[model.free_dofs]
    applied = stiffness @ free
    terms = np.abs(stiffness) @ np.abs(free)
    assert np.all(np.abs(applied - nodal.ravel()[model.free_dofs]) <= 10 * len(free) * EPS * terms)
    np.testing.assert_array_equal(solution.dof_vector[model.component_dofs(4)], solution.rotation_vectors[:, 1])
