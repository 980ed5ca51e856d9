"""The lifting foil in infinite fluid: lift slope, symmetry, Kutta condition, force bookkeeping.

References
----------
Lift slope of a rectangular wing of aspect ratio 5.5 with a thick (NACA0015) section: lifting-line and
panel estimates 4.40 - 4.83 per rad (Helmbold's formula 4.40; Glauert's lifting line 4.43 with a 2 pi section
slope, 4.83 with the thick section's 7.095; an independent Morino code, 100 x 24: 4.51); window 4.4 - 4.6 per rad.
Induced drag of an elliptic loading: D_i = L^2 / (pi q b^2) (Prandtl; Katz and Plotkin 2001 §8.1).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from bem import FlowSolver, foil_panel_mesh, problem_from_case
from bem.results import induced_drag, kutta_joukowski_force
from bem.settings import BemSettings, FreeSurfaceModel, KuttaCondition
from hydrofoil import FlowCondition, load_case
from round_off import EPS


@pytest.fixture(scope="module")
def case():
    return load_case()


@pytest.fixture(scope="module")
def default_foil_results(case):
    """The default foil (100 x 24, caps, wake 20 c) in infinite fluid at alpha = 0 and 4 deg."""
    results = {}
    for alpha in (0.0, 4.0):
        condition = FlowCondition(speed=0.8, alpha_deg=alpha, depth=0.69)
        problem = problem_from_case(case, condition, free_surface=FreeSurfaceModel.NONE)
        results[alpha] = FlowSolver(problem).solve()
    return results


def test_lift_slope_of_the_aspect_ratio_5_5_foil(default_foil_results):
    """dCL/dalpha in [4.4, 4.6] per rad from pressure integration and from the wake circulation."""
    alpha = math.radians(4.0)
    slope_pressure = (default_foil_results[4.0].cl - default_foil_results[0.0].cl) / alpha
    slope_wake = (default_foil_results[4.0].cl_wake - default_foil_results[0.0].cl_wake) / alpha
    assert 4.4 <= slope_pressure <= 4.6
    assert 4.4 <= slope_wake <= 4.6


def test_symmetric_foil_at_zero_incidence_has_no_lift(default_foil_results):
    """NACA0015 at alpha = 0 in infinite fluid: CL = 0 to 1e-8 (it needs a closed sharp TE).

    Zero by symmetry, so what is left is the round-off of the dense LU solve of the panel equations
    (1-norm condition 3e4 on this mesh: 100 cond eps = 7e-10; measured CL 1.3e-14 and wake doublets
    1.8e-14 of U c); 1e-8 is above that bound and far below the lift of an asymmetric trailing edge."""
    result = default_foil_results[0.0]
    assert abs(result.cl) < 1e-8
    assert abs(result.cl_wake) < 1e-8
    assert np.max(np.abs(result.wake_doublet)) < 1e-8 * result.problem.condition.speed * result.problem.reference_chord


def test_pressure_and_wake_circulation_lift_agree(default_foil_results):
    """Pressure-integrated and Kutta-Joukowski lift within 2 % (1.3 % in an independent Morino code)."""
    result = default_foil_results[4.0]
    assert result.cl_wake == pytest.approx(result.cl, rel=0.02)
    # Force bookkeeping: the sum of -p n A, and the moment about a point from the stored reference
    # (sums of the n panel forces and moments: n eps of their magnitudes).
    sums = len(result.panel_forces) * EPS
    force_terms = np.abs(result.panel_forces).sum(axis=0).max()
    assert np.allclose(result.force, result.panel_forces.sum(axis=0), rtol=0, atol=sums * force_terms)
    other = np.array([0.1, 0.2, -0.3])
    shift = np.cross(result.problem.moment_reference - other, result.force)
    arms = np.abs(result.body.centers - other).max()
    assert np.allclose(result.moment_about(other), result.moment + shift, rtol=0, atol=sums * force_terms * arms)
    assert result.dynamic_pressure == pytest.approx(result.problem.dynamic_pressure * result.pressure_coefficient)


def test_pressure_kutta_condition_removes_the_trailing_edge_jump(case):
    """The linear Morino condition leaves Cp_upper != Cp_lower at the TE; the correction closes it.

    The linear jump grows toward the tips. Tolerance: the settings' kutta_tolerance (1e-6) on max |Cp_u - Cp_l|.
    """
    condition = FlowCondition(speed=0.8, alpha_deg=4.0, depth=0.69)
    coarse = BemSettings(chordwise_panels=40, spanwise_panels=10)
    linear = dataclasses.replace(coarse, kutta=KuttaCondition.LINEAR)
    pressure = FlowSolver(
        problem_from_case(case, condition, settings=coarse, free_surface=FreeSurfaceModel.NONE)
    ).solve()
    plain = FlowSolver(problem_from_case(case, condition, settings=linear, free_surface=FreeSurfaceModel.NONE)).solve()
    assert np.max(np.abs(plain.trailing_edge_pressure_jump)) > 1e-3
    assert np.max(np.abs(pressure.trailing_edge_pressure_jump)) < coarse.kutta_tolerance
    assert pressure.info.kutta_iterations >= 1
    # The correction changes the lift only slightly (a few per cent at most on this mesh).
    assert pressure.cl == pytest.approx(plain.cl, rel=0.05)


def test_trefftz_induced_drag_of_an_elliptic_loading(case):
    """Elliptic mu(y) on the 24 strips of the default foil: D_i = L^2 / (pi q b^2) within 1 %.

    The piecewise-linear Trefftz sheet converges at second order (0.6 % at 24 strips, 0.01 % at 96).
    """
    mesh = foil_panel_mesh(case, chordwise_panels=8)
    trace = mesh.vertices[mesh.trailing_edge.vertices]
    span = trace[-1, 1] - trace[0, 1]
    middle = 0.5 * (trace[1:, 1] + trace[:-1, 1])
    jump = np.sqrt(1.0 - (2.0 * middle / span - 1.0) ** 2)
    lift = kutta_joukowski_force(mesh, jump, np.array([1.0, 0.0, 0.0]), 1.0)[2]
    drag = induced_drag(mesh, jump, 1.0, FreeSurfaceModel.NONE)
    assert drag == pytest.approx(lift**2 / (math.pi * 0.5 * span**2), rel=0.01)


def test_induced_drag_of_the_foil_is_plausible(default_foil_results):
    """Span efficiency e = CL^2 / (pi AR CD_i) of a rectangular AR 5.5 wing: 0.9 - 1 (Glauert: 0.956)."""
    result = default_foil_results[4.0]
    efficiency = result.cl_wake**2 / (math.pi * 5.5 * result.cd_induced)
    assert 0.9 < efficiency < 1.0
