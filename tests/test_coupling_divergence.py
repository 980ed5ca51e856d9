"""Static divergence of a bend-twist coupled cantilever: the coupled loop (beam1d + strip theory) vs closed forms.

Reference (derived here from the beam equations): uniform cantilever with M_b = EI w'' + K theta',
T = K w'' + GJ theta', strip lift l = q c a (alpha + theta) at e ahead of the beam axis. Eliminating w,

    theta''' + lambda_e theta' + lambda_k theta = -lambda_k alpha        (eta = y / L)
    lambda_e = q c a e L^2 EI / Delta,   lambda_k = q c a K L^3 / Delta,   Delta = EI GJ - K^2,
    theta(0) = 0,  theta'(1) = 0,  theta''(1) + lambda_e theta(1) = -lambda_e alpha.

Divergence is the lowest q with a non-trivial homogeneous solution: det of the 2 x 2 boundary matrix of
expm([[0, 1, 0], [0, 0, 1], [-lambda_k, -lambda_e, 0]]) vanishes. Classic special cases:

* K = 0: lambda_e* = pi^2 / 4, q_D0 = pi^2 GJ / (4 e c a L^2) (Bisplinghoff, Ashley & Halfman 1955 §8-2;
  Hodges & Pierce 2011 §5.2);
* e = 0, wash-in (K < 0 in this convention, our K45 < 0 i.e. S45 > 0): lambda_k* = -6.3297, the
  Diederich-Budiansky constant 6.33 of forward-swept-wing bending divergence (Diederich & Budiansky,
  NACA TN 1680, 1948);
* beta = K L / (EI e) = -1 and +1: q_D / q_D0 = (4 / pi^2) lambda_e*(beta) (1 - psi^2) with
  lambda_e*(-1) = 1.762 and lambda_e*(+1) = 4.239 (roots of the determinant below).

The section law goes into beam1d as K44 = GJ, K55 = EI, K45 = K (torsion / vertical bending). The loop
measures q_D in two independent ways: (1) the dominant eigenvalue lambda of the coupled fixed-point
map it estimates from its own iterates at a sub-critical q (linear model: lambda = q / q_D), and (2)
the static-divergence flag, which must be raised just above q_D and not just below, with plain and
with Aitken-accelerated iterations. Tolerance 2 %; the discretisation (40 elements, one
strip per element, Eq. 7-11 lumping) errs by about 0.1 %.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

from beam1d import straight_beam
from beam1d.section import SectionProperties
from beam1d.settings import BeamSettings
from coupling.adapters.beam import BeamStructure
from coupling.loop import StaticDivergenceError, couple
from coupling.settings import CouplingSettings, Relaxation
from coupling.strip import StripTheory
from coupling.transfer.forces import FaceForces

EI, GJ, SPAN, CHORD, SLOPE = 1000.0, 100.0, 1.375, 0.25, 2.0 * math.pi
N_ELEMENTS = 40
ROOT_TOLERANCE = 1e-12  # brentq's xtol for the closed form's first root, relative to the K = 0 value


def _determinant(lambda_e: float, lambda_k: float) -> float:
    transfer = expm(np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-lambda_k, -lambda_e, 0.0]]))
    return float(
        transfer[1, 1] * (transfer[2, 2] + lambda_e * transfer[0, 2])
        - transfer[1, 2] * (transfer[2, 1] + lambda_e * transfer[0, 1])
    )


def closed_form_divergence(offset: float, coupling: float) -> float:
    """q_D (Pa) of the uniform cantilever from the boundary determinant, scanning q upward to its first root."""
    delta = EI * GJ - coupling**2

    def det(q: float) -> float:
        base = q * CHORD * SLOPE / delta
        return _determinant(base * offset * SPAN**2 * EI, base * coupling * SPAN**3)

    nominal = math.pi**2 * GJ / (4.0 * 0.05 * CHORD * SLOPE * SPAN**2)  # q_D0 at e = 5 cm, a scale only
    grid = np.geomspace(1e-3, 1e3, 600) * nominal  # 1.5 % steps: the first root cannot be skipped here
    values = np.array([det(q) for q in grid])
    first = int(np.flatnonzero(np.sign(values[1:]) != np.sign(values[:-1]))[0])
    return brentq(det, grid[first], grid[first + 1], xtol=ROOT_TOLERANCE * nominal)


def test_closed_form_reproduces_the_classic_constants() -> None:
    """The determinant gives pi^2/4, 6.3297 and the beta = -1, +1 values quoted above.

    pi^2 / 4 to 1000 times the root finder's tolerance (the determinant's round-off near its simple
    root; measured 4e-15); 6.3297 and lambda_e* to the digits they are quoted with (measured 3e-6 and
    2e-4 relative)."""
    offset = 0.05
    q_d0 = math.pi**2 * GJ / (4 * offset * CHORD * SLOPE * SPAN**2)
    assert closed_form_divergence(offset, 0.0) == pytest.approx(q_d0, rel=1e3 * ROOT_TOLERANCE)
    coupling = -100.0
    q_e0 = closed_form_divergence(0.0, coupling)
    assert q_e0 * CHORD * SLOPE * abs(coupling) * SPAN**3 / (EI * GJ - coupling**2) == pytest.approx(6.3297, abs=5e-4)
    for beta, lambda_e in ((-1.0, 1.762), (1.0, 4.239)):
        k = beta * EI * offset / SPAN
        psi2 = k**2 / (EI * GJ)
        ratio = closed_form_divergence(offset, k) / q_d0
        assert ratio == pytest.approx(4.0 / math.pi**2 * lambda_e * (1.0 - psi2), rel=1e-3)


def _coupled(offset: float, coupling: float, q: float) -> tuple[BeamStructure, StripTheory]:
    stiffness = np.diag([1e9, 1e9, 1e9, GJ, EI, 1e6])  # section order [EA, GA2, GA3, GJ, EI, EI3]
    stiffness[3, 4] = stiffness[4, 3] = coupling
    section = SectionProperties(np.linalg.inv(stiffness), 1.0, np.zeros(2), np.zeros(3), 0.01)
    model = straight_beam(SPAN, N_ELEMENTS, section, reference_point=np.zeros(2))
    fluid = StripTheory(SPAN, CHORD, N_ELEMENTS, q, 2.0, axis_x=0.0, load_offset=offset, lift_slope=SLOPE)
    structure = BeamStructure(model, FaceForces(fluid.load_points), BeamSettings(nonlinear=False))
    return structure, fluid


CASES = {
    "uncoupled": (0.05, 0.0),
    "coupling-only-wash-in": (0.0, -100.0),
    "beta-minus-1": (0.05, -1.0 * EI * 0.05 / SPAN),
    "beta-plus-1": (0.05, +1.0 * EI * 0.05 / SPAN),
}


@pytest.mark.parametrize("name", list(CASES))
def test_divergence_pressure_from_the_loop_iterates(name: str) -> None:
    offset, coupling = CASES[name]
    reference = closed_form_divergence(offset, coupling)
    structure, fluid = _coupled(offset, coupling, 0.6 * reference)
    settings = CouplingSettings(eps_structure=1e-7, eps_force=1e-7, max_iterations=60)
    result = couple(structure, fluid, settings)
    estimate = fluid.dynamic_pressure / result.dominant_eigenvalue
    print(f"{name}: q_D from the loop {estimate:.2f} Pa, closed form {reference:.2f} Pa")
    assert estimate == pytest.approx(reference, rel=0.02)


@pytest.mark.parametrize("name", ["uncoupled", "coupling-only-wash-in", "beta-plus-1"])
def test_divergence_flag_brackets_the_closed_form(name: str) -> None:
    """Stable at 0.98 q_D (IQN-ILS converges there in a few iterations); flagged at 1.02 q_D however iterated."""
    offset, coupling = CASES[name]
    reference = closed_form_divergence(offset, coupling)
    below, fluid = _coupled(offset, coupling, 0.98 * reference)
    settings = CouplingSettings(relaxation=Relaxation.IQN_ILS, initial_relaxation=0.5, max_iterations=30)
    result = couple(below, fluid, settings)
    assert result.iterations <= 8
    assert result.dominant_eigenvalue < 1.0
    above, fluid = _coupled(offset, coupling, 1.02 * reference)
    for relaxation in Relaxation:
        settings = CouplingSettings(relaxation=relaxation, initial_relaxation=0.5, max_iterations=40)
        with pytest.raises(StaticDivergenceError) as caught:
            couple(above, fluid, settings)
        assert caught.value.eigenvalue == pytest.approx(1.02, rel=0.02), relaxation


def test_wash_out_coupling_without_offset_never_diverges() -> None:
    """e = 0 and K > 0 (bending up twists nose-down): the loop converges even at a large q."""
    structure, fluid = _coupled(0.0, 100.0, 5.0 * closed_form_divergence(0.0, -100.0))
    result = couple(structure, fluid, CouplingSettings(relaxation=Relaxation.IQN_ILS, initial_relaxation=0.5))
    assert result.dominant_eigenvalue < 0.0  # the twist feedback is negative: no real eigenvalue near 1
