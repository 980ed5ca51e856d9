"""Clamped off-axis laminated strips under a tip force against the plate-beam closed form.

References
----------
T. A. Weisshaar, B. L. Foist, "Vibration tailoring of advanced composite lifting surfaces", J. Aircraft
22 (1985) 141-147: EI = b (D11 - D12^2/D22), K = 2 b (D16 -
D12 D26/D22), GJ = 4 b (D66 - D26^2/D22); for an unsymmetric laminate the bending stiffness at N = 0,
D* = D - B A^-1 B, replaces D (`fem3d.shells.closed_forms`). Cantilever under a tip force P:
w = GJ/det P L^3/3, phi = -K/det P L^2/2, det = EI GJ - K^2.

The closed form ignores the clamp, which also stops the chordwise (anticlastic) curvature and the
twist-bending deformation of the section near the root; that boundary layer is about one width long,
so the shell is stiffer by an amount proportional to b/L (measured: 8.4 % at L/b = 10, 4.4 % at 20 for the
UD strip). The tests use L/b = 40, where a 3 % tolerance holds, and also extrapolate linearly in b/L from
L/b = 20 and 40, which must land within 1 % of the closed form (a check of the stiffness itself, free of
the root effect). Meshes: 4 cells across, square-ish cells (L/b * 4 along).
"""

from __future__ import annotations

import pytest

from fem3d.shells.closed_forms import plate_beam_stiffness, plate_beam_tip_response
from fem3d.shells.problems import CellShape, clamped_strip, solve_problem
from hydrofoil.case import load_case
from hydrofoil.laminates import Laminate, Ply, laminate_stiffness

WIDTH, FORCE = 0.05, 1.0e-3


def laminates() -> dict[str, Laminate]:
    case = load_case("ifremer-naca0015")
    ud = case.materials["ud-glass"]
    return {
        # One UD ply at -30 deg (planform): B = 0, strong D16 (psi = K / sqrt(EI GJ) about 0.7).
        "ud-m30": Laminate((Ply(ud, 0.4e-3, -30.0),), name="ud-m30"),
        # The foil's skin (taffeta 0 deg over UD -30 deg): unsymmetric, B != 0.
        "foil-skin": case.laminates["skin"],
    }


def strip_ratios(laminate: Laminate, slenderness: int, shape: CellShape) -> tuple[float, float]:
    length = slenderness * WIDTH
    beam = plate_beam_stiffness(laminate_stiffness(laminate), WIDTH)
    deflection, twist = plate_beam_tip_response(beam, length, FORCE)
    outputs = solve_problem(clamped_strip(4 * slenderness, 4, laminate, length, WIDTH, FORCE, shape)).outputs
    return outputs["tip_uz"] / deflection, outputs["tip_twist"] / twist


@pytest.mark.parametrize("shape", list(CellShape), ids=lambda s: s.value)
@pytest.mark.parametrize("name", ["ud-m30", "foil-skin"])
def test_clamped_strip_plate_beam_closed_form(name: str, shape: CellShape) -> None:
    """Tip deflection and twist within 3 % at L/b = 40; the b/L -> 0 extrapolation within 1 %."""
    laminate = laminates()[name]
    beam = plate_beam_stiffness(laminate_stiffness(laminate), WIDTH)
    assert abs(beam.coupling) > 0.3 * (beam.bending * beam.torsion) ** 0.5  # a strongly coupled strip
    w40, phi40 = strip_ratios(laminate, 40, shape)
    w20, phi20 = strip_ratios(laminate, 20, shape)
    assert abs(w40 - 1.0) < 0.03 and abs(phi40 - 1.0) < 0.03
    assert abs(2.0 * w40 - w20 - 1.0) < 0.01 and abs(2.0 * phi40 - phi20 - 1.0) < 0.01
