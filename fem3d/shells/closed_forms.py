"""Closed-form references for the shell tests: Navier series of CLT plates and the plate-beam strip.

References
----------
J. N. Reddy, *Mechanics of Laminated Composite Plates and Shells*, 2nd ed., CRC Press, 2004, §5.2 and
§6.2: Navier solutions of simply supported laminated plates. The two 3 x 3 systems below are derived
here from N_ij,j = 0 and M_ij,ij + q = 0 with N = A eps0 + B kappa, M = B eps0 + D kappa and
kappa = -[w,xx, w,yy, 2 w,xy]:

- SS-1 (cross-ply, A16 = A26 = B16 = B26 = D16 = D26 = 0): u = U cos(ax) sin(by), v = V sin(ax) cos(by),
  w = W sin(ax) sin(by): at x = 0, a the normal displacement is free and v = w = N_xx = M_xx = 0.
- SS-2 (antisymmetric angle-ply, only A11, A12, A22, A66, B16, B26 and D11, D12, D22, D66 non-zero):
  u = U sin(ax) cos(by), v = V cos(ax) sin(by), w = W sin(ax) sin(by): at x = 0, a u = w = N_xy = M_xx = 0.

A uniform pressure q0 has the coefficients q_mn = 16 q0 / (pi^2 m n) for odd m, n. The isotropic limit
(D11 = D22 = D12 + 2 D66 = D) gives the classical w_center = 0.00406235 q a^4 / D for a square plate
(S. Timoshenko, S. Woinowsky-Krieger, *Theory of Plates and Shells*, 1959, Table 8).

Plate-beam (T. A. Weisshaar, B. L. Foist, J. Aircraft 22 (1985) 141-147):
a strip of width b along laminate axis 1 with M22 = 0 (chordwise bending free) and N = 0 has the
beam stiffnesses EI = b Dr11, K = 2 b Dr16, GJ = 4 b Dr66 with Dr the reduced bending stiffness:
D* = D - B A^-1 B (N = 0; D* = D for a symmetric laminate) condensed on M22 = 0:
Dr_ij = D*_ij - D*_i2 D*_2j / D*_22. The bending slope w'' and twist rate phi' (phi right-handed about
axis 1) carry the moments [M, T] = [[EI, K], [K, GJ]] [w'', phi']. A cantilever of length L under a
tip force P along the normal gives w_tip = GJ/det P L^3 / 3 and phi_tip = -K/det P L^2 / 2,
det = EI GJ - K^2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from foiltools.errors import InputError
from hydrofoil.laminates import LaminateStiffness

__all__ = [
    "PlateBeamStiffness",
    "navier_angle_ply_ss2",
    "navier_cross_ply_ss1",
    "plate_beam_stiffness",
    "plate_beam_tip_response",
]


def _navier(
    stiffness: LaminateStiffness, a: float, b: float, q0: float, terms: int, angle_ply: bool, point: tuple[float, float]
) -> float:
    if terms < 1 or a <= 0 or b <= 0:
        raise InputError("navier", "expected terms >= 1 and positive plate sides")
    A, B, D = (np.asarray(x, dtype=float) for x in (stiffness.a, stiffness.b, stiffness.d))
    odd = np.arange(1, 2 * terms, 2)
    m, n = np.meshgrid(odd, odd, indexing="ij")
    alpha, beta = m * np.pi / a, n * np.pi / b
    c11 = A[0, 0] * alpha**2 + A[2, 2] * beta**2
    c12 = (A[0, 1] + A[2, 2]) * alpha * beta
    c22 = A[2, 2] * alpha**2 + A[1, 1] * beta**2
    c33 = D[0, 0] * alpha**4 + 2.0 * (D[0, 1] + 2.0 * D[2, 2]) * alpha**2 * beta**2 + D[1, 1] * beta**4
    if angle_ply:
        c13 = -(3.0 * B[0, 2] * alpha**2 * beta + B[1, 2] * beta**3)
        c23 = -(B[0, 2] * alpha**3 + 3.0 * B[1, 2] * alpha * beta**2)
    else:
        c13 = -(B[0, 0] * alpha**3 + (B[0, 1] + 2.0 * B[2, 2]) * alpha * beta**2)
        c23 = -((B[0, 1] + 2.0 * B[2, 2]) * alpha**2 * beta + B[1, 1] * beta**3)
    system = np.stack([np.stack([c11, c12, c13], -1), np.stack([c12, c22, c23], -1), np.stack([c13, c23, c33], -1)], -2)
    q = 16.0 * q0 / (np.pi**2 * m * n)
    rhs = np.stack([np.zeros_like(q), np.zeros_like(q), q], -1)
    w = np.linalg.solve(system, rhs[..., None])[..., 2, 0]
    x, y = point
    return float(np.sum(w * np.sin(alpha * x) * np.sin(beta * y)))


def navier_cross_ply_ss1(
    stiffness: LaminateStiffness,
    a: float,
    b: float,
    q0: float,
    terms: int = 200,
    point: tuple[float, float] | None = None,
) -> float:
    """Deflection (m) of a simply supported (SS-1) cross-ply plate under uniform pressure q0 (Pa).

    Parameters
    ----------
    stiffness
        A, B, D about the mid-plane (A16 = A26 = B16 = B26 = D16 = D26 = 0 assumed, not checked beyond
        that the terms are ignored).
    a, b
        Plate sides along x (laminate axis 1) and y, m.
    q0
        Uniform transverse load per unit area along +z, Pa; the deflection is along +z.
    terms
        Odd harmonics per direction (m, n = 1, 3, ..., 2 terms - 1).
    point
        Where to evaluate (default: the center).
    """
    return _navier(stiffness, a, b, q0, terms, False, point or (a / 2, b / 2))


def navier_angle_ply_ss2(
    stiffness: LaminateStiffness,
    a: float,
    b: float,
    q0: float,
    terms: int = 200,
    point: tuple[float, float] | None = None,
) -> float:
    """Deflection (m) of a simply supported (SS-2) antisymmetric angle-ply plate under uniform q0 (Pa).

    Parameters as `navier_cross_ply_ss1`; uses B16, B26 and ignores the terms that vanish for an
    antisymmetric angle-ply (A16, A26, D16, D26, B11, B12, B22, B66).
    """
    return _navier(stiffness, a, b, q0, terms, True, point or (a / 2, b / 2))


@dataclass(frozen=True)
class PlateBeamStiffness:
    """Beam stiffnesses of a laminated strip (module docstring): N m^2."""

    bending: float
    coupling: float
    torsion: float


def plate_beam_stiffness(stiffness: LaminateStiffness, width: float) -> PlateBeamStiffness:
    """EI, K, GJ of a strip of the given width (m) along laminate axis 1 (module docstring)."""
    A, B, D = (np.asarray(x, dtype=float) for x in (stiffness.a, stiffness.b, stiffness.d))
    reduced = D - B @ np.linalg.solve(A, B)
    condensed = reduced - np.outer(reduced[:, 1], reduced[1, :]) / reduced[1, 1]
    return PlateBeamStiffness(
        bending=width * condensed[0, 0], coupling=2.0 * width * condensed[0, 2], torsion=4.0 * width * condensed[2, 2]
    )


def plate_beam_tip_response(beam: PlateBeamStiffness, length: float, force: ArrayLike) -> tuple[float, float]:
    """Tip deflection (m) and twist (rad, right-handed about axis 1) of a cantilever under a tip force (N)."""
    force = float(np.asarray(force))
    det = beam.bending * beam.torsion - beam.coupling**2
    return beam.torsion / det * force * length**3 / 3.0, -beam.coupling / det * force * length**2 / 2.0
