"""The warping restraint of a clamp (`beam1d.section.end_effects`) against closed forms, and its use by the beam.

References
----------
V. Z. Vlasov, "Thin-walled elastic beams", 2nd ed. (1961), ch. V; the cantilever under a tip torque with
the warping held at the clamp twists by T / (G J) (L - tanh(mu L) / mu), mu = sqrt(G J / (E Gamma)), so
far from the clamp the restraint is a rigid rotation -T / (G J mu) (also S. P. Timoshenko & J. M.
Gere, "Theory of elastic stability" (1961) §5.2 for the same equation). For a doubly symmetric I
section Gamma = t b^3 h^2 / 24 (flange width b, thickness t, flange center distance h).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from beam1d import (
    beam_from_case,
    linear_stiffness,
    named_loads,
    solve_linear,
    solve_nonlinear,
    station_motion,
    straight_beam,
)
from beam1d.section import (
    EndCompliance,
    PrismSettings,
    analyze_mesh,
    circle_contour,
    end_compliance,
    extruded_cantilever,
    i_section_mesh,
    mesh_section,
    section_from_case,
    solid_section,
)
from beam1d.settings import BeamClamp, BeamSettings, SectionMeshSettings
from beam_reference import closed_form_cantilever
from foiltools.errors import InputError
from hydrofoil import isotropic_material, load_case, parse_load
from round_off import EPS, solve_tolerance

STEEL = isotropic_material("steel", 2.0e11, 0.3, 7800.0)


def test_vlasov_restrained_torsion_of_an_i_beam() -> None:
    """Vlasov: the clamp of a 105 x 105 x 5 mm steel I beam cuts the twist by T / (G J mu).

    G J is the section analysis's own (within 1.2 % of the thin-walled sum b t^3 / 3); E Gamma is
    Vlasov's. Tolerance 2 %: the thin-walled theory neglects the wall thickness in Gamma (t / b = 5 %
    enters squared through the flange inertia about the web, < 0.5 %) and the flanges' shear
    deformation in their plane (E t b^2 mu^2 / (12 k G t) ~ 0.7 %); measured 0.6 % with the 6 m prism
    (9.6 decay lengths; the far field is rigid to 2e-3). The restraint acts on torsion alone: the
    torque moves nothing else and no force or bending moment twists the root.
    """
    width = depth = 0.105
    wall = 0.005
    mesh = i_section_mesh(width, depth, wall, STEEL)
    properties = analyze_mesh(mesh)
    center = properties.shear_center
    torsion = properties.stiffness_about(center)[3, 3]
    shear_modulus = STEEL.e1 / (2 * (1 + STEEL.nu12))
    assert torsion == pytest.approx(shear_modulus * (2 * width + depth - wall) * wall**3 / 3, rel=0.012)
    warping_constant = wall * width**3 * (depth - wall) ** 2 / 24
    mu = np.sqrt(torsion / (STEEL.e1 * warping_constant))
    restraint = end_compliance(mesh, PrismSettings(length=60.0, n_elements=80, first_element=0.05))
    assert restraint.rigidity_error < 5e-3
    compliance = restraint.about(center)
    print(f"end compliance in torsion over Vlasov's: {compliance[3, 3] * -torsion * mu:.4f}")
    assert compliance[3, 3] == pytest.approx(-1.0 / (torsion * mu), rel=0.02)
    others = np.delete(np.arange(6), 3)
    assert np.abs(compliance[others, 3]).max() < 1e-3 * abs(compliance[3, 3])  # torque -> only twist
    # a twist from a bending moment (x) length would be a coupling the symmetric section does not have
    assert np.abs(compliance[3, 4:]).max() * depth < 1e-3 * abs(compliance[3, 3])


def test_warping_free_section_has_no_restraint_under_moments() -> None:
    """A solid circle of a material with nu = 0 does not warp under torque (Saint-Venant) nor deform
    in its plane under bending or tension (plane sections stay plane and undistorted): holding the
    root section then changes nothing, so the moment and axial-force columns vanish (to 1e-6 of the
    rotation a moment causes over one radius: the round-off of the prism solve, measured 5e-18, lies
    far below, a held warping of the moments would be of order 1). Only the shear forces warp the
    section."""
    radius = 0.05
    material = isotropic_material("nu-free", 7.0e10, 0.0, 2700.0)
    mesh = mesh_section(
        solid_section(circle_contour(radius), material),
        SectionMeshSettings(skin_element_size=radius / 8, core_element_size=radius / 8),
    )
    properties = analyze_mesh(mesh)
    restraint = end_compliance(mesh, PrismSettings(length=6.0, n_elements=12, first_element=0.1))
    bending = properties.compliance[4, 4] * radius  # rotation per unit moment over one radius
    assert np.abs(restraint.matrix[:, [0, 3, 4, 5]]).max() < 1e-6 * bending
    assert np.abs(restraint.matrix[:, [1, 2]]).max() > 1e-3 * bending * radius  # shear warping is held


def test_prism_settings_refuse_bad_values() -> None:
    with pytest.raises(InputError, match=r"prism\.length"):
        PrismSettings(length=0.1)
    with pytest.raises(InputError, match=r"prism\.n_elements"):
        PrismSettings(n_elements=1)
    with pytest.raises(InputError, match=r"prism\.first_element"):
        PrismSettings(length=4.0, n_elements=4, first_element=2.0)


def test_beam_with_end_compliance_is_the_clamped_beam_moved_rigidly() -> None:
    """A straight cantilever under a tip force and torque: with an end compliance C its far field is the
    closed-form clamped cantilever (`closed_form_cantilever`, exact for this element) plus the rigid
    motion q = C R of the root, R the root resultants (force and moment of the tip loads about the
    root). Linear: to round-off, 100 cond(K) eps of the clamped stiffness (3.7e-9; measured 2e-12);
    nonlinear under small loads: to the geometric nonlinearity (1e-4)."""
    mesh = i_section_mesh(0.105, 0.105, 0.005, STEEL)
    # the root motion alone: without a strain map the beam keeps the compliance's kinematics (the
    # strain map's shear-force kinematics are checked against the extruded solid below)
    section = dataclasses.replace(analyze_mesh(mesh), strain_map=None)
    # an arbitrary full (non-symmetric) end compliance, of the size a clamp gives
    generator = np.random.default_rng(7)
    scale = np.abs(np.diag(section.compliance_about(section.shear_center))) * 0.05
    matrix = -np.diag(scale) + 0.2 * generator.standard_normal((6, 6)) * np.sqrt(np.outer(scale, scale))
    center = section.shear_center
    restraint = EndCompliance(matrix=matrix, rigidity_error=0.0)
    length = 2.0
    beam = straight_beam(length, 20, section, end_compliance=restraint)
    force = np.array([0.0, 0.0, 50.0])
    torque = np.array([0.0, 20.0, 0.0])
    nodal = np.zeros((beam.n_nodes, 6))
    nodal[-1, :3], nodal[-1, 3:] = force, torque
    linear = solve_linear(beam, nodal)
    y = beam.nodes[:, 1]
    displacement, rotation = closed_form_cantilever(section.compliance_about(center), length, y, force, torque)
    # root resultants in section order [y, x, z] about the root node: R = sum F, sum (r - r0) x F + M
    moment = torque + np.cross(np.array([0.0, length, 0.0]), force)
    resultants = np.concatenate([force[[1, 0, 2]], moment[[1, 0, 2]]])
    motion = restraint.about(center) @ resultants
    translation, turn = motion[:3][[1, 0, 2]], motion[3:][[1, 0, 2]]
    arms = beam.nodes - beam.nodes[0]
    expected = displacement + translation + np.cross(turn, arms)
    tolerance = solve_tolerance(linear_stiffness(beam, free_only=True))
    np.testing.assert_allclose(linear.displacements, expected, rtol=0, atol=tolerance * np.abs(expected).max())
    np.testing.assert_allclose(
        linear.rotation_vectors, rotation + turn, rtol=0, atol=tolerance * np.abs(rotation + turn).max()
    )
    root_motion = np.concatenate([translation, turn])
    np.testing.assert_allclose(linear.root_motion, root_motion, rtol=0, atol=tolerance * np.abs(root_motion).max())
    nonlinear = solve_nonlinear(beam, nodal * 1e-3)
    np.testing.assert_allclose(nonlinear.displacements, 1e-3 * expected, atol=1e-4 * 1e-3 * np.abs(expected).max())
    free = straight_beam(length, 20, section)
    assert not np.any(free.root_compliance)
    np.testing.assert_allclose(
        solve_linear(free, nodal).displacements, displacement, rtol=0, atol=tolerance * np.abs(displacement).max()
    )


@pytest.fixture(scope="module")
def case():
    return load_case()


def test_default_foil_clamp_stiffens_by_about_five_percent(case) -> None:
    """The seed paper's foil: the restrained-warping clamp (the case default) lowers the station
    response of the linear beam under the reference load (weight and buoyancy) by 5.2 % (displacement)
    and 3.9 % (twist) against beam theory's clamp; the 3D model measured 5.9 / 5.9 % (3D vs the
    free-warping beam, benchmarks.fem3d), of which 1.7 % is the 3D model's own flexibility under a tip force
    (free-warping 3D clamp). Range [3, 7] %: what the physical argument fixes is the sign and the size,
    a root region of ~ a quarter chord. The end compliance is negative definite on the bending and
    torsion block (the clamp only stiffens), and its far field is rigid (the prism was long enough)."""
    restrained = BeamSettings(nonlinear=False)
    free = dataclasses.replace(restrained, clamp=BeamClamp.FREE_WARPING)
    beam = beam_from_case(case, restrained)
    assert beam.info["clamp"] == "restrained-warping"
    assert np.all(np.linalg.eigvalsh(0.5 * (beam.root_compliance[3:, 3:] + beam.root_compliance[3:, 3:].T)) < 0)
    classical = beam_from_case(case, free)
    assert not np.any(classical.root_compliance)
    point = case.foil.chord_midpoint(case.station_y)
    loads = named_loads(beam, case, parse_load("reference"))
    held = station_motion(solve_linear(beam, loads), case.station_y, point)
    beam_theory = station_motion(solve_linear(classical, loads), case.station_y, point)
    displacement_drop = 1.0 - held.vertical_displacement / beam_theory.vertical_displacement
    twist_drop = 1.0 - held.twist / beam_theory.twist
    print(f"restrained-warping clamp: displacement -{100 * displacement_drop:.2f} %, twist -{100 * twist_drop:.2f} %")
    assert 0.03 < displacement_drop < 0.07
    assert 0.03 < twist_drop < 0.07


def test_end_compliance_about_another_point_moves_forces_and_motions_rigidly() -> None:
    """`EndCompliance.about(P)`: resultants about P are moved to the origin (M_O = M_P + (P - O) x F),
    the root motion found there is moved back (u_P = u_O + theta x (P - O)); section order [y, x, z].
    Round-off: three 6x6 products and two cross products, 64 eps of the largest term."""
    generator = np.random.default_rng(3)
    restraint = EndCompliance(matrix=generator.standard_normal((6, 6)), rigidity_error=0.0)
    point = np.array([0.07, -0.02])  # (x, z)
    offset = np.array([point[0], 0.0, point[1]])  # global (x, y, z)
    to_section = [1, 0, 2]
    force, moment = generator.standard_normal(3), generator.standard_normal(3)  # global, about P
    resultants_origin = np.concatenate([force[to_section], (moment + np.cross(offset, force))[to_section]])
    motion = restraint.matrix @ resultants_origin
    translation, turn = motion[:3][to_section], motion[3:][to_section]  # back to global order
    expected = np.concatenate([(translation + np.cross(turn, offset))[to_section], turn[to_section]])
    np.testing.assert_allclose(
        restraint.about(point) @ np.concatenate([force[to_section], moment[to_section]]),
        expected,
        rtol=0,
        atol=64 * EPS * (np.abs(restraint.matrix) @ np.abs(resultants_origin)).max(),
    )


@pytest.mark.slow  # an extruded 3D solid per case: 10-16 s each
@pytest.mark.parametrize("name", ["naca0015-ud-pm45", "ifremer-naca0015"])
def test_beam_with_the_restrained_clamp_reproduces_the_extruded_solid_cantilever(name) -> None:
    """The beam with the restrained-warping clamp in Saint-Venant kinematics against the same section extruded into a clamped
    solid cantilever (`extruded_cantilever`: 3D elasticity of every ply and of the foam over the 1.375 m
    span, every root point held, Saint-Venant tractions at the tip), under a 100 N tip force at the
    quarter chord, on the same section mesh: station and tip displacement and twist within 0.1 % of
    the largest of each (the prism's 60 axial elements and the linear interpolation to the station;
    measured 1e-5 to 1e-4).

    The balanced +-45 deg lay-up is the sharp case: its twist under this force is a small difference
    of large terms (beam theory's clamp alone gives 0.19 deg, the end compliance alone would add 0.19
    deg, the shear-force kinematics of the strain map take 0.18 deg off), so only all three together
    reproduce the solid's 0.2 deg. (The case default keeps the compliance's kinematics: 0.38 deg here,
    1.4 % more twist on the paper's foil; it does better under the distributed FSI loads.)"""
    case = load_case(name)
    mesh = mesh_section(section_from_case(case), SectionMeshSettings().refined(0.15))
    section = analyze_mesh(mesh)
    restraint = end_compliance(mesh)
    center = section.shear_center
    span, station = case.foil.span, case.station_y
    beam = straight_beam(span, 40, section, end_compliance=restraint, saint_venant_kinematics=True)
    force = np.array([0.0, 0.0, 100.0])
    arm = np.array([0.25 * case.foil.chord - center[0], 0.0, -center[1]])
    nodal = np.zeros((beam.n_nodes, 6))
    nodal[-1, :3], nodal[-1, 3:] = force, np.cross(arm, force)
    stations = np.array([station, span])
    beam_motion = []
    for y in stations:
        response = station_motion(solve_linear(beam, nodal), float(y), np.array([0.0, y, 0.0]))
        beam_motion.append((response.vertical_displacement, response.twist))
    beam_motion = np.array(beam_motion)
    # the same force about the section origin (the solid's reference), section order [y, x, z]
    moment = np.cross(np.array([0.25 * case.foil.chord, 0.0, 0.0]), force)
    tip = np.concatenate([force[[1, 0, 2]], moment[[1, 0, 2]]])
    solid = extruded_cantilever(mesh, span, tip, stations, PrismSettings(n_elements=60))[:, [2, 3]]
    free = straight_beam(span, 40, section)
    classical = station_motion(solve_linear(free, nodal), station, np.array([0.0, station, 0.0]))
    print(
        f"{name} at y = {station} m: beam w {beam_motion[0, 0] * 1e3:.3f} mm, twist "
        f"{np.degrees(beam_motion[0, 1]):.4f} deg; solid {solid[0, 0] * 1e3:.3f} mm, "
        f"{np.degrees(solid[0, 1]):.4f} deg; beam theory's clamp {classical.vertical_displacement * 1e3:.3f} mm, "
        f"{classical.twist_deg:.4f} deg"
    )
    for column in range(2):
        scale = np.abs(solid[:, column]).max()
        np.testing.assert_allclose(beam_motion[:, column], solid[:, column], atol=1e-3 * scale)
