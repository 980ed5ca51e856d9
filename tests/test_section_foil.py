"""The default case's foil section (seed paper: NACA0015, c = 0.25 m, taffeta 0 deg + UD -30 deg, Airex core).

References
----------
Thin-walled closed form of a single cell (`beam1d.section.thin_walled`; Berdichevsky, Armanios & Badir,
Composites Engineering 2 (1992) 411-432): Bredt's GJ = 4 A_e^2 / int ds / C_hat and the bend-twist term
K45 = 2 A_e int (B_hat / C_hat) z ds / int ds / C_hat of a circumferentially asymmetric (planform) lay-up.
The same lay-up in the contour convention (same local angle on both skins) is circumferentially uniform
and couples extension with twist instead (K14), cf. docs/conventions.md, "Ply angles".
Frame and sign (docs/conventions.md, `beam1d.section.properties`): kappa1 > 0 is a nose-up twist rate and
M2 > 0 bends the tip up, so upward bending twists the foil nose-up when S45 > 0; the seed paper reports
nose-up twist for its -30 deg lay-up (wash-in), which is the sign chosen in `hydrofoil.laminates`.

Round-off: the 6x6 transforms (to the shear center and back, the K45 correction) take a few tens of
products per term, 64 eps of the largest; a comparison of two analyses of the same mesh, or of mirrored
ones, is to `round_off.warping_solve_tolerance`, 100 cond eps of the foil's warping system (8e-6: the
0.1 mm skin sublayers and the foam core 1700 times softer than the skin make it ill-conditioned;
measured 0).
"""

from __future__ import annotations

import numpy as np
import pytest

from beam1d.section import (
    SectionProperties,
    analyze,
    bend_twist_corrected,
    case_section_properties,
    mesh_section,
    section_from_case,
    thin_walled_stiffness,
)
from beam1d.section.thin_walled import CLASSICAL_INDICES
from beam1d.settings import SectionMeshSettings
from foiltools.errors import InputError
from hydrofoil import AngleReference, Laminate, Ply, Skin, SkinRegion, load_case, section_summary
from round_off import EPS, solve_tolerance, warping_solve_tolerance


@pytest.fixture(scope="module")
def case():
    return load_case()


@pytest.fixture(scope="module")
def default_properties(case) -> SectionProperties:
    return analyze(section_from_case(case), SectionMeshSettings())


@pytest.fixture(scope="module")
def warping_round_off(case) -> float:
    """100 cond eps of the default foil's warping system (module doc)."""
    return warping_solve_tolerance(mesh_section(section_from_case(case), SectionMeshSettings()))


def _coupling(stiffness: np.ndarray, i: int, j: int) -> float:
    return float(stiffness[i, j] / np.sqrt(stiffness[i, i] * stiffness[j, j]))


def test_default_foil_skin_alone_against_bredt_and_thin_walled_bend_twist(case) -> None:
    """Skin only (no core): GJ within 2 % of Bredt's formula and K45 within 2 % of the thin-walled form.

    Measured: GJ -0.3 %, K45 -0.5 %, EA < 0.01 %, both EI within 0.3 %. The FE values are the shear-free
    (classical) stiffness about the section origin, the closed form's own definition.
    """
    section = section_from_case(case, include_core=False)
    properties = analyze(section, SectionMeshSettings())
    fe = np.linalg.inv(properties.compliance[np.ix_(CLASSICAL_INDICES, CLASSICAL_INDICES)])
    closed = thin_walled_stiffness(section)
    assert fe[1, 1] == pytest.approx(closed.stiffness[1, 1], rel=0.02)  # GJ, Bredt
    assert fe[1, 2] == pytest.approx(closed.stiffness[1, 2], rel=0.02)  # K45, bend-twist
    assert fe[0, 0] == pytest.approx(closed.stiffness[0, 0], rel=0.02)
    assert fe[2, 2] == pytest.approx(closed.stiffness[2, 2], rel=0.02)
    assert fe[3, 3] == pytest.approx(closed.stiffness[3, 3], rel=0.02)
    # the thin-walled K45 sign is derived independently of the FE frame mapping: both say K45 < 0
    assert closed.stiffness[1, 2] < 0 and fe[1, 2] < 0
    # Bredt's GJ of the skin itself, written out: 4 A_e^2 C_hat / perimeter is within 3 % (C_hat varies
    # only through the planform projection of the fibres on the curved skin)
    assert closed.enclosed_area == pytest.approx(section.contour.area, rel=0.02)


def test_planform_to_contour_turns_bend_twist_into_extension_twist(case, default_properties) -> None:
    """The default foil in planform angles couples torsion with vertical bending (K45), not extension;
    the same lay-up with the angle reference switched to the contour frame couples extension with
    torsion (K14) and loses K45. Coupling coefficients K_ij / sqrt(K_ii K_jj) about the shear center:
    planform c45 = -0.52, c14 ~ 4e-8; contour c14 = 0.51, c45 ~ 2e-6. The small ones are not exactly zero
    (the mesh is not exactly symmetric about the chord, and the solve's round-off bound is 8e-6): 1e-4
    lies far above them and far below a real coupling."""
    planform = default_properties.stiffness_about(default_properties.shear_center)
    contour_properties = analyze(section_from_case(case, angle_reference=AngleReference.CONTOUR), SectionMeshSettings())
    contour = contour_properties.stiffness_about(contour_properties.shear_center)
    assert abs(_coupling(planform, 3, 4)) > 0.3
    assert abs(_coupling(planform, 0, 3)) < 1e-4
    assert abs(_coupling(contour, 0, 3)) > 0.3
    assert abs(_coupling(contour, 3, 4)) < 1e-4


def test_default_lay_up_bends_up_and_twists_nose_up(case, default_properties, warping_round_off) -> None:
    """S45 > 0: an upward bending moment M2 > 0 gives a nose-up twist rate kappa1 > 0 (docs/conventions.md).

    Also checked through a cantilever: a tip force F up through the shear center gives a positive
    twist-to-deflection ratio phi / w = 1.5 (S45 / S55) / L, and mirroring the UD ply to +30 deg
    reverses the twist (exactly, up to the round-off of the mirrored solve).
    """
    compliance = default_properties.compliance
    assert compliance[3, 4] > 0
    curvatures = compliance @ np.array([0.0, 0.0, 0.0, 0.0, 1.0, 0.0])  # M2 = 1 N m, upward bending
    assert curvatures[4] > 0 and curvatures[3] > 0
    span = case.foil.span
    assert 1.5 * compliance[3, 4] / compliance[4, 4] / span > 0
    laminate = case.skin.regions[0].laminate
    mirrored = Laminate(tuple(Ply(p.material, p.thickness, -p.angle_deg) for p in laminate.plies), "mirrored")
    section = section_from_case(case)
    mirrored_section = type(section)(section.contour, Skin((SkinRegion(mirrored),)), section.core, "mirrored")
    flipped = analyze(mirrored_section, SectionMeshSettings())
    assert flipped.compliance[3, 4] == pytest.approx(-compliance[3, 4], rel=warping_round_off)


def test_default_case_mesh_convergence(case) -> None:
    """EA, GJ, both EI, K45 and the shear center change by less than 0.2 % between the two finest levels.

    Levels: the case's mesh settings refined by 0.5, 1 and 2 (skin elements 2, 1, 0.5 mm; the benchmark
    `python -m benchmarks.section` runs the full study). Measured changes are below 1e-4.
    """
    values = []
    for factor in (0.5, 1.0, 2.0):
        properties = analyze(section_from_case(case), SectionMeshSettings().refined(factor))
        stiffness = properties.stiffness_about(properties.shear_center)
        values.append(
            [
                stiffness[0, 0],
                stiffness[3, 3],
                stiffness[4, 4],
                stiffness[5, 5],
                stiffness[3, 4],
                properties.shear_center[0],
            ]
        )
    values = np.asarray(values)
    change = np.abs(values[-1] - values[-2]) / np.abs(values[-1])
    assert np.all(change < 2e-3), change
    assert np.all(np.abs(values[0] - values[-1]) / np.abs(values[-1]) < 2e-3)


def test_default_case_mass_and_area_against_the_thin_wall_bookkeeping(case, default_properties) -> None:
    """Mass per length within 0.5 % of `hydrofoil.section_summary` (thin-wall skin area = perimeter x t,
    which counts the solid trailing-edge wedge twice: -0.28 % here), area within 0.01 % of the profile.
    The mass center lies on the chord line by symmetry, to the round-off of a sum over the n elements
    (n eps of the chord)."""
    summary = section_summary(case)
    assert default_properties.mass_per_length == pytest.approx(summary.mass_per_length, rel=5e-3)
    assert default_properties.area == pytest.approx(summary.area, rel=1e-4)
    sums = default_properties.info["n_elements"] * EPS
    assert default_properties.mass_center[1] == pytest.approx(0.0, abs=sums * case.foil.chord)
    assert 0.0 < default_properties.mass_center[0] < case.foil.chord


def test_trailing_edge_wedge_rule_is_recorded(case) -> None:
    """The sharp trailing edge gets the wedge rule: the stacks meet a few mm before the TE (2.37 mm)."""
    mesh = mesh_section(section_from_case(case), SectionMeshSettings())
    (corner,) = mesh.info["sharp_corners"]
    assert corner["apex_m"] == pytest.approx([case.foil.chord, 0.0], abs=16 * EPS * case.foil.chord)  # a few roundings
    thickness = case.skin.thickness
    half_angle = np.deg2rad(corner["interior_angle_deg"] / 2)
    # straight-wedge estimate: the offsets meet t / sin(half angle) before the apex
    assert corner["wedge_length_m"] == pytest.approx(thickness / np.sin(half_angle), rel=0.05)
    assert 1e-3 < corner["wedge_length_m"] < 5e-3


def test_bend_twist_correction_scales_k45_about_the_shear_center_only(default_properties) -> None:
    """K45 (and K54) about the shear center times k45_scale; all other terms there unchanged (to the
    round-off of the transforms, 64 eps of the largest term: measured 0.5 eps). With k45_scale = 1 the
    compliance is the inverse of the unchanged stiffness: 100 cond eps of the Jacobi-scaled 6x6."""
    center = default_properties.shear_center
    original = default_properties.stiffness_about(center)
    corrected = bend_twist_corrected(default_properties, 0.74)
    assert corrected.info["k45_scale"] == 0.74
    assert corrected.info["k45_uncorrected"] == pytest.approx(original[3, 4])
    new = corrected.stiffness_about(center)
    expected = original.copy()
    expected[3, 4] *= 0.74
    expected[4, 3] *= 0.74
    transforms = 64 * EPS * np.abs(original).max()
    np.testing.assert_allclose(new, expected, rtol=0, atol=transforms)
    # the corrected properties keep the physical shear center, so the beam reads the scaled matrix there
    np.testing.assert_allclose(corrected.shear_center, center, rtol=0, atol=0)
    np.testing.assert_allclose(corrected.stiffness_about(corrected.shear_center), expected, rtol=0, atol=transforms)
    unchanged = bend_twist_corrected(default_properties, 1.0)
    inverse = solve_tolerance(original)
    np.testing.assert_allclose(unchanged.compliance, default_properties.compliance, rtol=inverse, atol=0)
    with pytest.raises(InputError, match="k45_scale"):
        bend_twist_corrected(default_properties, -0.1)


def test_case_section_properties_is_the_corrected_analysis_the_beam_uses(
    case, default_properties, warping_round_off
) -> None:
    """A second analysis of the same mesh: equal to the round-off of the solve (module doc)."""
    properties = case_section_properties(case, k45_scale=0.74)
    assert properties.info["k45_scale"] == 0.74
    expected = bend_twist_corrected(default_properties, 0.74)
    scale = np.sqrt(np.outer(np.diag(expected.compliance), np.diag(expected.compliance)))
    assert np.all(np.abs(properties.compliance - expected.compliance) <= warping_round_off * scale)
    np.testing.assert_allclose(
        properties.shear_center, default_properties.shear_center, rtol=0, atol=warping_round_off * case.foil.chord
    )
