"""Sections and closed forms shared by the beam tests (not a test module)."""

from __future__ import annotations

import numpy as np

from beam1d import beam_model
from beam1d.section import SectionProperties

# Rectangular aluminium strip, b x h = 50 x 10 mm (Timoshenko & Gere, Mechanics of Materials, 1972).
E, G, WIDTH, HEIGHT, LENGTH = 70.0e9, 26.0e9, 0.05, 0.01, 1.0
AREA = WIDTH * HEIGHT
I_VERTICAL = WIDTH * HEIGHT**3 / 12.0
I_CHORDWISE = HEIGHT * WIDTH**3 / 12.0
J_TORSION = 0.2913 * WIDTH * HEIGHT**3  # Saint-Venant beta(b/h = 5) = 0.291 (Timoshenko & Goodier Table 6)
SHEAR_FACTOR = 5.0 / 6.0

ORDER = np.array([1, 0, 2, 4, 3, 5])  # section order [y, x, z] from global [x, y, z]


def isotropic_section(shear_center: tuple[float, float] = (0.0, 0.0)) -> SectionProperties:
    """Diagonal section law about its shear center, section order [EA, kGA, kGA, GJ, EI_x, EI_z].

    The compliance is stored about the section origin, the shear center lying at ``shear_center``.
    """
    stiffness = np.diag(
        [E * AREA, SHEAR_FACTOR * G * AREA, SHEAR_FACTOR * G * AREA, G * J_TORSION, E * I_VERTICAL, E * I_CHORDWISE]
    )
    about_center = SectionProperties(np.linalg.inv(stiffness), 1.35, np.zeros(2), np.zeros(3), AREA)
    center = np.asarray(shear_center, dtype=float)
    return SectionProperties(about_center.compliance_about(-center), 1.35, center, np.zeros(3), AREA)


def coupled_stiffness(seed: int = 3) -> np.ndarray:
    """A dense, positive definite section law with every coupling, K45 and K14 clearly non-zero."""
    rng = np.random.default_rng(seed)
    diagonal = np.array([2.0e7, 4.0e6, 3.0e6, 500.0, 900.0, 2.0e4])
    correlation = np.eye(6)
    upper = np.triu_indices(6, 1)
    correlation[upper] = rng.uniform(-0.25, 0.25, len(upper[0]))
    correlation[3, 4] = 0.45  # bend-twist (K45)
    correlation[0, 3] = -0.3  # extension-twist (K14)
    correlation = np.triu(correlation) + np.triu(correlation, 1).T
    assert np.linalg.eigvalsh(correlation).min() > 0.1
    scale = np.sqrt(diagonal)
    return scale[:, None] * correlation * scale[None, :]


def coupled_section(seed: int = 3) -> SectionProperties:
    return SectionProperties(np.linalg.inv(coupled_stiffness(seed)), 2.0, np.array([0.1, 0.01]), np.zeros(3), 0.01)


def closed_form_cantilever(
    compliance_section: np.ndarray, length: float, y: np.ndarray, force: np.ndarray, moment: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Exact linear cantilever along +y under a tip force and moment, for a uniform coupled section law.

    Equilibrium: F(s) = F, M(s) = M_tip + (L - s) e_y x F. Constitutive: [gamma; kappa] = S [F; M]
    (section order). Kinematics: theta' = kappa, u' = gamma - e_y x theta, u(0) = theta(0) = 0.
    The strains are linear in s, so theta and u are polynomials integrated exactly here.
    Returns displacements and rotations (len(y), 3).
    """
    axis = np.array([0.0, 1.0, 0.0])
    lever = np.cross(axis, force)
    compliance = compliance_section[np.argsort(ORDER)][:, np.argsort(ORDER)]  # to global order
    constant = compliance @ np.concatenate([force, moment + length * lever])  # strain at s = 0
    slope = compliance @ np.concatenate([np.zeros(3), -lever])  # d strain / ds
    gamma0, gamma1, kappa0, kappa1 = constant[:3], slope[:3], constant[3:], slope[3:]
    s = y[:, None]
    theta = kappa0 * s + kappa1 * s**2 / 2.0
    integral_theta = kappa0 * s**2 / 2.0 + kappa1 * s**3 / 6.0
    displacement = gamma0 * s + gamma1 * s**2 / 2.0 - np.cross(axis, integral_theta)
    return displacement, theta


def kinked_beam():
    """A swept, kinked polyline (three straight segments), to exercise the projection off a line."""
    nodes = np.array([[0.0, 0.0, 0.0], [0.02, 0.3, 0.0], [0.05, 0.6, 0.01], [0.12, 0.9, 0.02], [0.2, 1.2, 0.04]])
    return beam_model(nodes, coupled_section(), reference_points=(0.0, 0.0))
