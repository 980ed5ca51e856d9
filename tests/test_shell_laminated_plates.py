"""Simply supported laminated plates under uniform pressure against the Navier series of CLT.

References
----------
J. N. Reddy, *Mechanics of Laminated Composite Plates and Shells*, 2nd ed., 2004, §6.2 (Navier solutions
for SS-1 cross-ply and SS-2 antisymmetric angle-ply laminates); the series is written in
`fem3d.shells.closed_forms` and validated here on the isotropic plate: w_c = 0.00406 q a^4 / D
(Timoshenko & Woinowsky-Krieger, *Theory of Plates and Shells*, 1959, Table 8: 0.00406) and on CLT
Navier values computed apart from this code: w = 100 E2 h^3 w_c / (q a^4) = 1.0636 for
[0/90] (SS-1) and 0.6547 for [45/-45] (SS-2), E1/E2 = 25, G12 = 0.5 E2, nu12 = 0.25, and 1.6955 for
[0/90] under uniform load.

Plates: a = 1 m, a/h = 100 (thin, Kirchhoff regime), 16 x 16 cells, full plate. Tolerance 2 %;
measured errors at this mesh are 0.1-0.9 %.
"""

from __future__ import annotations

import numpy as np
import pytest

from fem3d.shells.closed_forms import navier_angle_ply_ss2, navier_cross_ply_ss1
from fem3d.shells.problems import CellShape, simply_supported_plate, solve_problem
from hydrofoil.laminates import Laminate, Ply, laminate_stiffness
from hydrofoil.materials import OrthotropicMaterial, isotropic_material

E2 = 1.0e9
PLY = OrthotropicMaterial("reddy-25", 25 * E2, E2, E2, 0.25, 0.25, 0.25, 0.5 * E2, 0.5 * E2, 0.2 * E2, 1500.0)
SIDE, THICKNESS = 1.0, 0.01


def laminate(angles: tuple[float, ...]) -> Laminate:
    return Laminate(tuple(Ply(PLY, THICKNESS / len(angles), a) for a in angles), name=str(angles))


def normalised(w: float) -> float:
    return 100.0 * E2 * THICKNESS**3 * w / SIDE**4


def test_navier_series_isotropic_square_plate() -> None:
    """Isotropic square plate under uniform load: w_c = 0.00406235 q a^4 / D (Timoshenko: 0.00406).

    1e-5: the reference's six digits round at 1.2e-6 and the series' 200 default terms are converged to
    1e-9 (100 terms give 1e-11 less); measured 6.5e-7."""
    steel = isotropic_material("steel", 200e9, 0.3, 7800.0)
    stiffness = laminate_stiffness(Laminate((Ply(steel, 0.01, 0.0),)))
    d = stiffness.d[0, 0]
    for series in (navier_cross_ply_ss1, navier_angle_ply_ss2):
        assert abs(series(stiffness, 1.0, 1.0, 1.0) * d / 0.00406235 - 1.0) < 1e-5


def test_navier_series_reddy_sinusoidal_values() -> None:
    """The (1, 1) term alone is the sinusoidal-load solution: Reddy's 1.0636 [0/90] and 0.6547 [45/-45].

    1e-4: the references carry four decimals (rounding 5e-5)."""
    to_sinusoidal = np.pi**2 / 16.0  # q_11 = 16 q0 / pi^2 for a uniform load
    cross = navier_cross_ply_ss1(laminate_stiffness(laminate((0.0, 90.0))), SIDE, SIDE, 1.0, terms=1)
    angle = navier_angle_ply_ss2(laminate_stiffness(laminate((45.0, -45.0))), SIDE, SIDE, 1.0, terms=1)
    assert abs(normalised(cross * to_sinusoidal) - 1.0636) < 1e-4
    assert abs(normalised(angle * to_sinusoidal) - 0.6547) < 1e-4
    uniform = navier_cross_ply_ss1(laminate_stiffness(laminate((0.0, 90.0))), SIDE, SIDE, 1.0)
    assert abs(normalised(uniform) - 1.6955) < 1e-4


@pytest.mark.parametrize("shape", list(CellShape), ids=lambda s: s.value)
@pytest.mark.parametrize(
    "angles,angle_ply",
    [((0.0, 90.0), False), ((0.0, 90.0, 0.0), False), ((45.0, -45.0), True)],
    ids=["cross-ply-0-90-SS1", "cross-ply-0-90-0-SS1", "angle-ply-45-m45-SS2"],
)
def test_simply_supported_plate_navier_16x16_within_2_percent(
    shape: CellShape, angles: tuple[float, ...], angle_ply: bool
) -> None:
    """Center deflection of the SS plate (a/h = 100, 16 x 16) within 2 % of the Navier series.

    [0/90] has B11 = -B22 != 0 and [45/-45] has B16, B26 != 0: both check the membrane-bending coupling of
    the elements; [0/90/0] checks D alone.
    """
    stack = laminate(angles)
    problem = simply_supported_plate(16, stack, SIDE, 1.0, shape, angle_ply=angle_ply)
    series = navier_angle_ply_ss2 if angle_ply else navier_cross_ply_ss1
    reference = series(laminate_stiffness(stack), SIDE, SIDE, 1.0)
    value = solve_problem(problem).outputs["uz_center"]
    assert abs(value / reference - 1.0) < 0.02
