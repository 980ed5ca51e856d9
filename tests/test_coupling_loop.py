"""The partitioned loop (`coupling.loop.couple`) against closed forms of static aeroelasticity.

Reference model: a rigid foil on a torsional spring k about a spanwise axis (the "typical section"
made three-dimensional), loaded by strip theory, l = q c L a (alpha + theta) at e ahead of the axis.
Equilibrium k theta = e q c L a (alpha + theta) gives (Bisplinghoff, Ashley & Halfman, *Aeroelasticity*,
1955, §8-1; Hodges & Pierce, *Introduction to Structural Dynamics and Aeroelasticity*, 2011, §5.1):

    theta* = lambda alpha / (1 - lambda),   lambda = q / q_D,   q_D = k / (e c L a).

The fixed-point map theta -> lambda (alpha + theta) is linear with eigenvalue lambda, so plain
(Gauss-Seidel) iterations contract at the rate lambda and Aitken's secant step is exact after one pair
(Küttler & Wall 2008). Beyond q_D Aitken still converges, to the unstable equilibrium (theta* < 0
for alpha > 0): the loop must flag it.

Round-off (the maps are linear and one-dimensional, so what is exact in exact arithmetic is checked in
eps): the eigenvalue estimate divides differences of iterates, which near convergence agree to the
stopping tolerance 0.005, so it loses log10(1 / 0.005) digits: 100 eps / 0.005 (measured 400 eps at
most); Aitken's secant step amplifies round-off by 1 / |1 - lambda|: 100 eps / |1 - lambda|
(measured 17 eps at lambda = 0.9); iterates that run away lose no digits in their differences: 100
eps; closed-form products of a few factors: 16 eps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from coupling.acceleration import Acceleration, ConstantRelaxation, InterfaceQuasiNewton
from coupling.interfaces import FluidLoads, StationMotion, StructuralModel
from coupling.loop import CouplingScheme, StaticDivergenceError, couple, coupling_scheme, dominant_eigenvalue
from coupling.secants import Iterate, SecantHistory
from coupling.settings import CouplingSettings, Relaxation
from coupling.strip import StripTheory
from coupling.transfer.forces import FaceForces
from foiltools.errors import ConvergenceError
from round_off import EPS

SPAN, CHORD, AXIS_X, OFFSET = 1.375, 0.25, 0.125, 0.05
STIFFNESS = 40.0  # N m / rad
LIFT_SLOPE = 2.0 * math.pi
Q_DIVERGENCE = STIFFNESS / (OFFSET * CHORD * SPAN * LIFT_SLOPE)
ALPHA_DEG = 2.0


@dataclass(frozen=True)
class SpringState:
    twist: float
    tip_displacement: np.ndarray
    diagnostics: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class TorsionSpringFoil:
    """A rigid foil rotating about the axis (x = AXIS_X, z = 0) against a torsional spring.

    Small-rotation kinematics, u = theta e_y x (x - axis), so that with the (linear) strip theory the
    coupled map is exactly linear.
    """

    stiffness: float
    forces: FaceForces

    def wetted_points(self) -> np.ndarray:
        return self.forces.reference_centers

    def _rotated(self, theta: float, points: np.ndarray) -> np.ndarray:
        relative = np.asarray(points, dtype=float) - [AXIS_X, 0.0, 0.0]
        return np.asarray(points, dtype=float) + np.cross([0.0, theta, 0.0], relative)

    def solve(self, loads: FluidLoads) -> SpringState:
        point_forces = self.forces.point_forces(loads)
        torque = point_forces.moment(np.array([AXIS_X, 0.0, 0.0]))[1]
        theta = torque / self.stiffness
        tip = np.array([[0.0, SPAN, 0.0]])  # the tip leading edge moves with the twist
        return SpringState(theta, (self._rotated(theta, tip) - tip)[0])

    def displaced(self, state: SpringState, points: np.ndarray) -> np.ndarray:
        return self._rotated(state.twist, points)

    def station_motion(self, state: SpringState, y: float) -> StationMotion:
        return StationMotion(y, np.zeros(3), np.zeros(3), state.twist)


def _models(q_ratio: float) -> tuple[TorsionSpringFoil, StripTheory]:
    fluid = StripTheory(SPAN, CHORD, 10, q_ratio * Q_DIVERGENCE, ALPHA_DEG, AXIS_X, OFFSET, LIFT_SLOPE)
    return TorsionSpringFoil(STIFFNESS, FaceForces(fluid.load_points)), fluid


def _exact_twist(q_ratio: float) -> float:
    return q_ratio * math.radians(ALPHA_DEG) / (1.0 - q_ratio)


def test_adapters_satisfy_the_protocols() -> None:
    structure, _ = _models(0.5)
    assert isinstance(structure, StructuralModel)


@pytest.mark.parametrize("q_ratio", [0.3, 0.5, 0.8])
def test_gauss_seidel_matches_typical_section_equilibrium(q_ratio: float) -> None:
    """Plain iterations stop by the 0.5 % rule with the error r/(1-r) eps of a contraction at rate r."""
    structure, fluid = _models(q_ratio)
    settings = CouplingSettings(eps_structure=0.005, eps_force=0.005, max_iterations=100)
    result = couple(structure, fluid, settings)
    twist = result.state.twist
    exact = _exact_twist(q_ratio)
    # From theta_0 = 0: theta_I = theta* (1 - r^I); stopping at eps leaves about eps r / (1 - r).
    assert abs(twist - exact) / exact <= 0.005 * q_ratio / (1.0 - q_ratio) * 1.05
    expected_iterations = next(
        i for i in range(2, 200) if (q_ratio ** (i - 1) * (1 - q_ratio)) / (1 - q_ratio**i) < 0.005
    )
    assert result.iterations == expected_iterations
    # Power-iteration estimate of the dominant eigenvalue: exactly q / q_D for this linear 1-DOF map.
    assert result.dominant_eigenvalue == pytest.approx(q_ratio, rel=100 * EPS / 0.005)  # module doc


def test_aitken_is_exact_after_one_secant_step() -> None:
    """For a linear one-degree-of-freedom map Aitken's second step lands on the fixed point."""
    structure, fluid = _models(0.9)
    settings = CouplingSettings(relaxation=Relaxation.AITKEN, initial_relaxation=0.5, max_iterations=20)
    result = couple(structure, fluid, settings)
    # x_2 is the fixed point; structural solves 3 and 4 return it and see no change (eps_s = 0).
    secant = 100 * EPS / (1.0 - 0.9)  # module doc
    assert result.iterations == 4
    assert result.history[-1].eps_s < secant
    assert result.state.twist == pytest.approx(_exact_twist(0.9), rel=secant)
    assert result.history[1].relaxation == pytest.approx(1.0 / (1.0 - 0.9), rel=secant)  # omega = 1 / (1 - lambda)


def test_plain_iterations_beyond_divergence_raise_static_divergence() -> None:
    structure, fluid = _models(1.1)
    settings = CouplingSettings(max_iterations=50)
    with pytest.raises(StaticDivergenceError) as caught:
        couple(structure, fluid, settings)
    assert caught.value.eigenvalue == pytest.approx(1.1, rel=100 * EPS)  # the iterates run away (module doc)
    assert len(caught.value.history) < 10  # detected as the iterates run away, not at the iteration limit


def test_aitken_converging_to_the_unstable_equilibrium_is_flagged() -> None:
    """Accelerated iterations converge above q_D (to the unstable equilibrium); the loop must not accept that."""
    structure, fluid = _models(1.1)
    settings = CouplingSettings(relaxation=Relaxation.AITKEN, initial_relaxation=0.5, max_iterations=20)
    with pytest.raises(StaticDivergenceError) as caught:
        couple(structure, fluid, settings)
    history = caught.value.history
    # It had converged: to theta* = lambda alpha / (1 - lambda) < 0, the unstable equilibrium.
    assert history[-1]["eps_s"] < 0.005
    tip_z = history[-1]["tip_vector_m"][2]  # tip leading edge, a distance AXIS_X ahead of the axis
    secant = 100 * EPS / abs(1.0 - 1.1)  # module doc
    assert tip_z == pytest.approx(AXIS_X * _exact_twist(1.1), rel=secant)
    assert caught.value.eigenvalue == pytest.approx(1.1, rel=secant)


def test_iteration_limit_raises_convergence_error_with_history() -> None:
    structure, fluid = _models(0.95)
    settings = CouplingSettings(max_iterations=5)
    with pytest.raises(ConvergenceError) as caught:
        couple(structure, fluid, settings)
    assert not isinstance(caught.value, StaticDivergenceError)
    assert [record["iteration"] for record in caught.value.history] == [1, 2, 3, 4, 5]
    assert {"iteration", "tip_displacement_m", "force_n", "eps_s", "eps_f"} <= set(caught.value.history[0])
    assert "not converged after 5 iterations" in str(caught.value)


def test_minimum_iterations_are_respected() -> None:
    """A stiff spring settles at iteration 2; I_min = 4 keeps the loop going to 4."""
    structure, fluid = _models(1e-6)
    assert couple(structure, fluid, CouplingSettings(min_iterations=1)).iterations == 2
    assert couple(structure, fluid, CouplingSettings(min_iterations=4)).iterations == 4


def test_history_records_forces_and_lift_of_each_fluid_solve() -> None:
    structure, fluid = _models(0.5)
    result = couple(structure, fluid, CouplingSettings())
    exact_lift = 0.5 * Q_DIVERGENCE * CHORD * SPAN * LIFT_SLOPE * (math.radians(ALPHA_DEG) + result.state.twist)
    assert result.history[-1].force_n == pytest.approx(exact_lift, rel=16 * EPS)  # a product of 6 factors
    assert result.initial_loads.force_magnitude == pytest.approx(
        0.5 * Q_DIVERGENCE * CHORD * SPAN * LIFT_SLOPE * math.radians(ALPHA_DEG), rel=16 * EPS
    )
    assert result.history[-1].cl == pytest.approx(LIFT_SLOPE * (math.radians(ALPHA_DEG) + result.state.twist))
    assert set(result.time_s) == {"initial_fluid", "structure", "deform", "fluid", "total"}


@pytest.mark.parametrize("relaxation", [Relaxation.NONE, Relaxation.AITKEN])
@pytest.mark.parametrize("spectral_radius", [0.6, 0.97, 1.03, 1.5])
def test_dominant_eigenvalue_of_a_multimode_linear_map(relaxation: Relaxation, spectral_radius: float) -> None:
    """Ritz estimate from the secant pairs of a 12-mode linear map x -> J x + b (non-normal J).

    The spectrum mimics a cantilever's torsion modes, lambda_n = lambda_1 / (2n - 1)^2. Tolerance 2e-3:
    eleven secant pairs of a non-normal map do not resolve the dominant mode exactly (measured 1.2e-3
    at spectral radius 0.6 with plain iterations, below 1.4e-4 otherwise; the iteration is seeded).
    """
    rng = np.random.default_rng(3)
    n = 12
    eigenvalues = spectral_radius / (2.0 * np.arange(n) + 1.0) ** 2
    basis = np.linalg.qr(rng.normal(size=(n, n)))[0] + 0.3 * rng.normal(size=(n, n))
    jacobian = basis @ np.diag(eigenvalues) @ np.linalg.inv(basis)
    load = rng.normal(size=n)
    x, omega = np.zeros(n), 0.5 if relaxation is Relaxation.AITKEN else 1.0
    previous_x = previous_r = None
    steps_x, steps_r = [], []
    for _ in range(12):
        residual = jacobian @ x + load - x
        if previous_r is not None:
            steps_x.append(x - previous_x)
            steps_r.append(residual - previous_r)
            if relaxation is Relaxation.AITKEN:
                omega = -omega * (previous_r @ steps_r[-1]) / (steps_r[-1] @ steps_r[-1])
        previous_x, previous_r = x, residual
        x = x + omega * residual
    assert dominant_eigenvalue(steps_x, steps_r) == pytest.approx(spectral_radius, rel=2e-3)


def test_constant_relaxation_contracts_at_the_relaxed_rate() -> None:
    """x_I = x_(I-1) + omega r_I on the linear map contracts at rho = 1 - omega (1 - lambda).

    From x_0 = 0 with x* = lambda alpha / (1 - lambda): x_I = x* (1 - rho^I), the structure's twist
    theta_I = lambda x_(I-1) + lambda alpha = x* (1 - lambda rho^(I-1)), so eps_s = lambda rho^(I-2)
    (1 - rho) / (1 - lambda rho^(I-1)) and eps_f = x* rho^(I-1) (1 - rho) / (alpha + x_I): the loop
    stops at the first I >= 2 where both are below 0.5 %. The secant pairs see the Jacobian of the
    map itself, whatever the relaxation: the eigenvalue estimate is lambda (module doc's tolerance).
    """
    q_ratio, omega = 0.8, 0.5
    structure, fluid = _models(q_ratio)
    scheme = CouplingScheme(acceleration=ConstantRelaxation(omega), max_iterations=200)
    result = couple(structure, fluid, scheme)
    rate, alpha, fixed = 1.0 - omega * (1.0 - q_ratio), math.radians(ALPHA_DEG), _exact_twist(q_ratio)

    def settled(i: int) -> bool:
        eps_s = q_ratio * rate ** (i - 2) * (1.0 - rate) / (1.0 - q_ratio * rate ** (i - 1))
        eps_f = fixed * rate ** (i - 1) * (1.0 - rate) / (alpha + fixed * (1.0 - rate**i))
        return eps_s < 0.005 and eps_f < 0.005

    assert result.iterations == next(i for i in range(2, 500) if settled(i))
    assert all(record.relaxation == omega for record in result.history)
    # Round-off of one iteration (a sum over 10 strips and a few products: about 30 eps) decays at the
    # rate rho, so the iterations add up to at most 30 eps / (1 - rho) (measured 0).
    drift = 30 * EPS / (1.0 - rate)
    assert result.state.twist == pytest.approx(fixed * (1.0 - q_ratio * rate ** (result.iterations - 1)), rel=drift)
    assert result.dominant_eigenvalue == pytest.approx(q_ratio, rel=100 * EPS / 0.005)  # module doc


def test_interface_quasi_newton_reaches_the_fixed_point_of_a_linear_map() -> None:
    """IQN-ILS keeping every secant column is Anderson acceleration with full memory, which on a linear
    map x -> J x + b is equivalent to GMRES on (I - J) x = b (H. F. Walker and P. Ni, "Anderson
    acceleration for fixed-point iterations", SIAM J. Numer. Anal. 49 (2011) 1715-1735): in exact
    arithmetic it lands on the fixed point within n + 1 steps, below divergence and beyond it (a
    Newton-like method converges to the unstable equilibrium too). Tolerance: the forward error of a
    backward-stable solve, 100 cond(I - J) eps (tests/round_off.py; measured below 1e-13 relative).
    The 12-mode map of the eigenvalue test below; the strategy is driven without the loop.
    """
    n = 12
    for spectral_radius in (0.6, 0.97, 1.5):
        rng = np.random.default_rng(3)
        eigenvalues = spectral_radius / (2.0 * np.arange(n) + 1.0) ** 2
        basis = np.linalg.qr(rng.normal(size=(n, n)))[0] + 0.3 * rng.normal(size=(n, n))
        jacobian = basis @ np.diag(eigenvalues) @ np.linalg.inv(basis)
        load = rng.normal(size=n)
        fixed_point = np.linalg.solve(np.eye(n) - jacobian, load)
        acceleration: Acceleration = InterfaceQuasiNewton(initial_omega=0.5)
        shape, history = np.zeros((n, 1)), SecantHistory()
        for _ in range(n + 1):
            target = (jacobian @ shape[:, 0] + load)[:, None]
            history = history.extended(Iterate(shape, target, target - shape))
            step = acceleration.next_shape(history)
            shape, acceleration = step.shape, step.acceleration
        tolerance = 100 * np.linalg.cond(np.eye(n) - jacobian) * EPS
        error = np.linalg.norm(shape[:, 0] - fixed_point) / np.linalg.norm(fixed_point)
        assert error <= tolerance, spectral_radius


def test_one_scheme_serves_many_runs() -> None:
    """The strategies are frozen: Aitken's factor of one run does not leak into the next, and the
    scheme built from the settings gives the run of the settings themselves."""
    structure, fluid = _models(0.9)
    settings = CouplingSettings(relaxation=Relaxation.AITKEN, initial_relaxation=0.5, max_iterations=20)
    scheme = coupling_scheme(settings)
    first, second, from_settings = (couple(structure, fluid, s) for s in (scheme, scheme, settings))
    assert first.history[0].relaxation == second.history[0].relaxation == 0.5
    assert [record.tip_vector_m for record in first.history] == [record.tip_vector_m for record in second.history]
    assert [record.relaxation for record in first.history] == [record.relaxation for record in from_settings.history]
