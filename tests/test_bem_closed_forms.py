"""Closed-form potential flows: the Morino panel method on a sphere and on a 6:1 prolate spheroid.

References
----------
Sphere in a uniform stream: phi = U a cos(theta) / 2 on r = a and Cp = 1 - (9/4) sin^2(theta)
(L. M. Milne-Thomson, Theoretical Hydrodynamics, 5th ed., §16.22; Katz and Plotkin 2001 §3.11).
Prolate spheroid: maximum surface speed (1 + k) U with Lamb's inertia coefficients k1 = alpha0 /
(2 - alpha0) (axial flow) and k2 = beta0 / (2 - beta0) (cross flow) (H. Lamb, Hydrodynamics, 6th ed.,
§114 and §373); for a/b = 6 they give 1 + k = 1.0452 and 1.9171.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bem import FlowProblem, solve, sphere_mesh, spheroid_mesh
from hydrofoil import FlowCondition
from round_off import EPS


def _lamb_coefficients(aspect_ratio: float) -> tuple[float, float]:
    """(k1, k2) of a prolate spheroid with semi-axes a = aspect_ratio * b (Lamb §114, §373)."""
    e = math.sqrt(1.0 - 1.0 / aspect_ratio**2)
    log_term = math.log((1.0 + e) / (1.0 - e))
    alpha0 = 2.0 * (1.0 - e**2) / e**3 * (0.5 * log_term - e)
    beta0 = 1.0 / e**2 - (1.0 - e**2) / (2.0 * e**3) * log_term
    return alpha0 / (2.0 - alpha0), beta0 / (2.0 - beta0)


def test_lamb_coefficients_for_a_six_to_one_spheroid():
    """The closed form gives k1 = 0.0452 and k2 = 0.9171 for a/b = 6 (guards the reference itself)."""
    k1, k2 = _lamb_coefficients(6.0)
    assert k1 == pytest.approx(0.0452, abs=1e-4)
    assert k2 == pytest.approx(0.9171, abs=1e-4)


def test_sphere_pressure_coefficient_matches_potential_flow():
    """Cube-sphere of 1944 panels: |Cp - (1 - 9/4 sin^2 theta)| < 0.01 everywhere.

    Tolerance 0.01: second-order convergence of the panel method (an independent Morino code measures
    0.0099 at 2048 panels with a latitude-longitude sphere). This mesh has warped panels, so it also
    exercises the Gauss-identity diagonal of closed bodies; it gives 0.007.
    """
    mesh = sphere_mesh(radius=1.0, panels_per_edge=18)
    assert mesh.n_panels == 1944
    result = solve(FlowProblem(mesh, FlowCondition(speed=2.0, alpha_deg=0.0, depth=10.0)))
    centers = mesh.centers
    radius = np.linalg.norm(centers, axis=1)
    theta = np.arccos(centers[:, 0] / radius)
    exact_cp = 1.0 - 2.25 * np.sin(theta) ** 2
    assert np.max(np.abs(result.pressure_coefficient - exact_cp)) < 0.01
    # The doublet strength is the surface potential U a cos(theta) / 2 (error O(h^2): 8e-4 of U a / 2).
    assert np.max(np.abs(result.doublet - 0.5 * 2.0 * np.cos(theta))) < 2e-3
    # d'Alembert: no net force in steady potential flow. The symmetric mesh makes it zero to round-off:
    # the panel forces cancel, to n eps of their magnitudes (measured 69 eps of them, n = 1944).
    magnitudes = np.abs(result.panel_forces).sum(axis=0).max()
    assert np.max(np.abs(result.force)) < len(result.panel_forces) * EPS * magnitudes


@pytest.mark.parametrize("direction", ["axial", "cross"])
def test_prolate_spheroid_maximum_surface_speed(direction):
    """6:1 prolate spheroid, 40 x 32 panels: max |V| within 1 % of (1 + k) U (Lamb).

    Tolerance 1 %: the speed maximum lies on the smooth mid-body where the
    discretisation error is O(h^2) (measured 0.02 % axial).
    """
    mesh = spheroid_mesh(semi_axis=6.0, radius=1.0, n_axial=40, n_around=32)
    if direction == "cross":  # rotate the axis from x to y (90 deg about z): the stream (+x) crosses it
        x, y, z = mesh.vertices.T
        mesh = mesh.deformed(np.column_stack([-y, x, z]))
    k1, k2 = _lamb_coefficients(6.0)
    expected = 1.0 + (k1 if direction == "axial" else k2)
    result = solve(FlowProblem(mesh, FlowCondition(speed=1.0, alpha_deg=0.0, depth=10.0)))
    speed = np.linalg.norm(result.velocity, axis=1).max()
    assert speed == pytest.approx(expected, rel=0.01)
