"""The default foil's skin alone (no foam), clamped, under a tip force: shell model against the beam.

The beam is built by `beam1d` from the finite element section analysis of the same skin
(`beam1d.section.section_from_case(case, include_core=False)`: the laminate laid inward from the NACA
contour, planform ply angles), with no K45 correction (k45_scale = 1: the mechanics, not the paper's
fit), loaded by `tip-force:1@XC` (the vertical force through x = XC c on the tip chord line, rigidly
linked to the tip section). The shell model uses the same contour as its reference surface (the outer
face: reference_offset = +t/2), the planform rule, the root ring clamped, and the tip ring linked
rigidly (translations) to the load point: a tip diaphragm, the shell counterpart of the beam's rigid
tip load (point or distributed nodal forces on a hollow skin distort the section and make its "twist"
meaningless).

Compared: vertical displacement of the tip's mid-chord point and tip twist (rotation about +y, nose-up
positive, from the rigid motion of the tip section), within 3 %. Measured at
this mesh: 1.3-1.9 % low for both, mostly from the root clamp and the tip diaphragm, which restrain the
skin's warping (and through the CAS lay-up its bend-twist coupling) where the Timoshenko beam has none.
That restraint matters inside the span: at y = 0.6 m the shell twists 17-19 % less than the beam and at
y = 1.2 m (next to the measuring station) 2.6-3.5 % more (benchmarks.shells reports these; not asserted).
The beam therefore has beam theory's free-warping clamp here: the restraint of a hollow skin held at
both ends is not what the beam's root end compliance represents (that covers the root alone).
"""

from __future__ import annotations

import numpy as np
import pytest

from beam1d import beam_from_case, named_loads, solve_linear, tip_motion
from beam1d.section import analyze, section_from_case
from beam1d.settings import BeamClamp, BeamSettings, SectionMeshSettings
from fem3d.shells import (
    assemble_shell_stiffness,
    element_frames,
    rigid_link,
    rigid_motion_fit,
    shell_laminate_stiffness,
    solve_static,
)
from fem3d.shells.problems import CellShape, foil_skin_mesh
from hydrofoil import load_case, parse_load

CHORD_FRACTION = 0.25


@pytest.fixture(scope="module")
def beam_tip():
    case = load_case("ifremer-naca0015")
    section = analyze(section_from_case(case, include_core=False), SectionMeshSettings())
    skin_only = case.replaced(core=None)
    model = beam_from_case(skin_only, BeamSettings(clamp=BeamClamp.FREE_WARPING), sections=section, k45_scale=1.0)
    loads = named_loads(model, skin_only, parse_load(f"tip-force:1@{CHORD_FRACTION}"))
    span = case.foil.span
    response = tip_motion(solve_linear(model, loads), case.foil.chord_midpoint(span))
    return case, response


@pytest.mark.parametrize("shape", list(CellShape), ids=lambda s: s.value)
def test_foil_skin_tip_force_against_section_beam(beam_tip, shape: CellShape) -> None:
    """Tip deflection and twist of the hollow skin (48 panels per side, 55 along the span) within 3 %."""
    case, beam = beam_tip
    skin = foil_skin_mesh(case, 48, 55, shape)
    mesh = skin.mesh
    frames = element_frames(mesh)
    laminate = case.laminates["skin"]
    stiffness = shell_laminate_stiffness(laminate, frames, case.skin.angle_reference, 0.5 * laminate.thickness)
    matrix = assemble_shell_stiffness(mesh, stiffness, frames)
    span = case.foil.span
    point = case.foil.section_to_global(span, np.array([[CHORD_FRACTION * case.foil.chord, 0.0]]))[0]
    link = rigid_link(mesh, skin.rings[-1], point)
    load = np.zeros(mesh.n_dofs)
    reduced_matrix, reduced_load = link.reduce(matrix, load)
    reduced_load[link.master_dofs[2]] = 1.0  # F_z = 1 N at the load point
    root = (6 * skin.rings[0][:, None] + np.arange(6)).ravel()
    displacement = link.expand(solve_static(reduced_matrix, reduced_load, link.reduced_dofs(root)))
    tip = rigid_motion_fit(mesh, displacement, skin.rings[-1], skin.ring_weights)
    deflection = tip.displacement_at(case.foil.chord_midpoint(span))[2]
    twist = tip.rotation[1]
    assert beam.vertical_displacement > 0.0 and beam.twist > 0.0  # the -30 deg lay-up twists nose-up
    assert abs(deflection / beam.vertical_displacement - 1.0) < 0.03
    assert abs(twist / beam.twist - 1.0) < 0.03
