"""Re-solves after a deformation (an FSI iteration) against fresh solves of the same deformed mesh.

Reference: a cold solve (assembly + LU factorization + exact Newton pressure-Kutta) of the deformed
mesh. An iterative path must be checked against the direct one (they may differ near singularity); here the re-solve
(stale-LU preconditioned GMRES, stale Kutta sensitivities) must agree to the solver tolerances.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bem import FlowProblem, FlowSolver, bent_and_twisted_vertices, problem_from_case, sphere_mesh
from bem.settings import BemSettings, FreeSurfaceModel, FreeSurfaceSettings, KernelBackend, KuttaCondition
from hydrofoil import FlowCondition, load_case
from round_off import EPS


@pytest.fixture(scope="module")
def neumann_kelvin_problem():
    return problem_from_case(
        load_case(),
        FlowCondition(0.8, 4.0, 0.5),
        settings=BemSettings(chordwise_panels=32, spanwise_panels=8),
        free_surface_settings=FreeSurfaceSettings(streamwise_panels=70, spanwise_panels=14),
        warn=False,
    )


@pytest.mark.parametrize("tip_fraction, twist_deg", [(0.01, 0.3), (0.03, 1.0)])
def test_resolve_after_deformation_equals_a_fresh_solve(neumann_kelvin_problem, tip_fraction, twist_deg):
    """Tip bent by 1 % / 3 % of the span and twisted 0.3 / 1 deg: CL and pressures to 10 kutta_tolerance.

    The re-solve (GMRES to 1e-8) and the fresh solve (LU) both stop their Kutta iterations once the
    trailing-edge pressure jump is below kutta_tolerance (1e-6), so their results differ by a fraction
    of it (measured 5e-10 on CL, 1e-9 of the largest pressure here; 4e-7 in the next test)."""
    problem = neumann_kelvin_problem
    solver = FlowSolver(problem)
    first = solver.solve()
    assert first.info.factorized
    vertices = bent_and_twisted_vertices(problem, tip_fraction, twist_deg)
    again = solver.solve(vertices)
    assert not again.info.factorized and again.info.gmres_iterations > 0
    fresh = FlowSolver(problem.deformed(vertices)).solve()
    iterations = 10 * problem.settings.kutta_tolerance
    assert again.cl == pytest.approx(fresh.cl, rel=iterations)
    assert again.cl != pytest.approx(first.cl, rel=1e-3)  # the deformation matters
    scale = np.max(np.abs(fresh.dynamic_pressure))
    assert np.max(np.abs(again.dynamic_pressure - fresh.dynamic_pressure)) < iterations * scale
    assert np.max(np.abs(again.trailing_edge_pressure_jump)) < problem.settings.kutta_tolerance
    # the same deformation of the same mesh: the same geometry, to a few roundings
    assert np.allclose(again.body.centers, fresh.body.centers, rtol=0, atol=4 * EPS * np.abs(fresh.body.centers).max())
    # Results are immutable records.
    with pytest.raises(ValueError):
        again.dynamic_pressure[0] = 0.0


@pytest.mark.parametrize(
    "model, kutta",
    [
        (FreeSurfaceModel.NEUMANN_KELVIN, KuttaCondition.PRESSURE),
        (FreeSurfaceModel.ZERO_POTENTIAL_PANELS, KuttaCondition.PRESSURE),
        (FreeSurfaceModel.NEUMANN_KELVIN, KuttaCondition.LINEAR),
    ],
)
def test_successive_resolves_equal_fresh_solves(neumann_kelvin_problem, model, kutta):
    """Two FSI iterations in a row (the second starts from the first's state and re-uses its buffers)
    equal cold solves of the same deformed meshes: CL, pressures and elevation to 10 kutta_tolerance
    of their largest value (both stop at the Kutta tolerance; measured 4e-7 on CL and 3.6e-7 on the
    pressures with phi = 0 on the panels, 3e-9 otherwise). Also with phi = 0 imposed on the panels,
    whose rows carry a potential term, and with the linear Kutta condition (no Kutta rows in the
    Krylov solve)."""
    settings = dataclasses.replace(neumann_kelvin_problem.settings, kutta=kutta)
    problem = neumann_kelvin_problem.replaced(free_surface=model, settings=settings)
    solver = FlowSolver(problem)
    solver.solve()
    for tip_fraction, twist_deg in ((0.02, 0.5), (0.025, 0.8)):
        vertices = bent_and_twisted_vertices(problem, tip_fraction, twist_deg)
        again = solver.solve(vertices)
        assert not again.info.factorized
        fresh = FlowSolver(problem.deformed(vertices)).solve()
        iterations = 10 * problem.settings.kutta_tolerance
        assert again.cl == pytest.approx(fresh.cl, rel=iterations)
        # (With phi = 0 on the panels the elevation is zero to round-off: only the pressures compare.)
        names = ["dynamic_pressure"] + (["free_surface_elevation"] if model is FreeSurfaceModel.NEUMANN_KELVIN else [])
        for name in names:
            mine, theirs = getattr(again, name), getattr(fresh, name)
            assert np.max(np.abs(mine - theirs)) < iterations * np.max(np.abs(theirs))


def test_numpy_backend_resolves_like_numba():
    """A Neumann-Kelvin re-solve with the numpy reference kernels (free-surface rows composed of the
    reference potential, velocity and sparse upstream operator) equals the compiled path to 1e-9: the
    kernels agree to 1e-11 of the largest influence (tests/test_bem_kernels.py), and both paths take
    the same iterations, which carry that through the panel matrix (condition of order 1e4): measured
    9e-13 on CL and 2e-12 of the largest pressure."""
    problem = problem_from_case(
        load_case(),
        FlowCondition(0.8, 4.0, 0.25),
        settings=BemSettings(chordwise_panels=12, spanwise_panels=3),
        free_surface_settings=FreeSurfaceSettings(streamwise_panels=24, spanwise_panels=5),
        warn=False,
    )
    results = []
    for backend in (KernelBackend.NUMBA, KernelBackend.NUMPY):
        settings = dataclasses.replace(problem.settings, kernels=backend)
        solver = FlowSolver(problem.replaced(settings=settings))
        solver.solve()
        results.append(solver.solve(bent_and_twisted_vertices(problem, 0.03, 1.0)))
    fast, slow = results
    assert not slow.info.factorized
    assert slow.cl == pytest.approx(fast.cl, rel=1e-9)
    assert np.allclose(
        slow.dynamic_pressure, fast.dynamic_pressure, rtol=0, atol=1e-9 * np.max(np.abs(fast.dynamic_pressure))
    )


def test_resolve_refactorizes_when_gmres_is_not_allowed_to_converge(neumann_kelvin_problem):
    problem = neumann_kelvin_problem.replaced(
        settings=dataclasses.replace(neumann_kelvin_problem.settings, gmres_max_iterations=1, gmres_tolerance=1e-14)
    )
    solver = FlowSolver(problem)
    solver.solve()
    vertices = bent_and_twisted_vertices(problem, 0.03, 1.0)
    again = solver.solve(vertices)
    assert again.info.factorized
    # both solve directly with a factorization of the same matrix: they differ by the round-off of the
    # LU (multithreaded BLAS: cond eps, cond of order 1e4) carried through the Kutta iterations
    assert again.cl == pytest.approx(FlowSolver(problem.deformed(vertices)).solve().cl, rel=1e-9)


def test_image_model_resolve(neumann_kelvin_problem):
    """The same re-use for the rigid-lid image model (no free-surface panels)."""
    problem = neumann_kelvin_problem.replaced(free_surface=FreeSurfaceModel.RIGID_LID, free_surface_grid=None)
    solver = FlowSolver(problem)
    solver.solve()
    vertices = bent_and_twisted_vertices(problem, 0.02, 0.5)
    fresh = FlowSolver(problem.deformed(vertices)).solve().cl
    assert solver.solve(vertices).cl == pytest.approx(fresh, rel=10 * problem.settings.kutta_tolerance)  # measured 3e-9


def test_numpy_backend_solves_like_numba():
    """The whole solve with the numpy reference kernels equals the compiled one (small sphere): the
    kernels' 1e-11 agreement (tests/test_bem_kernels.py) through a well-conditioned closed-body system
    (measured 4e-15 of the largest pressure coefficient)."""
    mesh = sphere_mesh(1.0, 5)
    condition = FlowCondition(1.0, 0.0, 10.0)
    fast = FlowSolver(FlowProblem(mesh, condition)).solve()
    settings = dataclasses.replace(fast.problem.settings, kernels=KernelBackend.NUMPY)
    slow = FlowSolver(FlowProblem(mesh, condition, settings=settings)).solve()
    largest = np.max(np.abs(fast.pressure_coefficient))
    assert np.allclose(fast.pressure_coefficient, slow.pressure_coefficient, rtol=0, atol=1e-10 * largest)
