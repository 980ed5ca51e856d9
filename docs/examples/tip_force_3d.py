# # The 3D reference foil under a tip force, beside the 1D beam
#
# `fem3d` is the high-fidelity model the beam is judged against (seed paper §3.2): the foam core in
# 10-node tetrahedra, the glass skin in laminated 3-node shells on the foam's surface, the root
# clamped. This example loads the seed paper's foil with 100 N upward at the tip, at the quarter
# chord, and reads the section at the experiment's laser-sheet station, y = 1.19 m, as the 3D model
# and as the 1D beam (`beam1d`) report it.
#
# Frames and signs (docs/conventions.md): foil frame, x along the chord from the root's leading edge,
# y along the span from the clamp, z up. A station's motion is that of the mid-chord point on the
# chord line, moving rigidly with the section; twist is the chord's rotation about +y, nose-up
# positive. SI units, twist in degrees.

from beam1d import beam_from_case, named_loads, solve_linear, solve_nonlinear, station_motion
from beam1d.settings import BeamSettings
from fem3d import MeshLevel, build_foil_model
from hydrofoil import load_case, parse_load

# ## The case and the load
#
# `load_case()` reads the embedded default case: NACA0015, chord 0.25 m, span 1.375 m, Airex foam
# core, glass taffeta (0 deg) and UD glass (-30 deg, planform) skin. A named load is the same for
# both models: `tip-force:100@0.25` spreads 100 N (up) over the tip section as a rigid load through
# x = c/4.

case = load_case()
load = parse_load("tip-force:100@0.25")
station_y = case.station_y  # 1.19 m (paper §2.2)

# ## The 3D model
#
# `build_foil_model` meshes (gmsh), assembles, ties the skin to the foam, clamps the root and
# factorizes, once; each load is then one solve. The coarse level (17 nodes per chord side, 16 span
# layers, about 12k unknowns) takes a few seconds; the repository's comparisons use `fine` (122k
# unknowns, about 20 s), from which the coarse level departs by 0.2 % in displacement and 0.8 % in
# twist under this load.
#
# `station_motion` fits a rigid motion to the skin points of the section at the station, as the
# laser sheet of the experiment sees it.

foil = build_foil_model(case, level=MeshLevel.COARSE)
response = foil.solve(foil.load_vector(load))
motion_3d = foil.station_motion(response)
displacement_3d = motion_3d.vertical_displacement  # m, up
twist_3d = motion_3d.twist_deg  # deg, nose-up

# ## The 1D beam
#
# `beam_from_case` analyses the section (`beam1d.section`), computes the clamp's warping restraint
# from the section extruded into a prism (the 3D clamp holds every point of the root face, so the
# section cannot warp there, which beam theory's clamp allows) and builds 40 elements along the shear centers. The 3D model is linear, so the
# beam is solved linearly too for the side-by-side numbers.

beam = beam_from_case(case, BeamSettings(nonlinear=False))
beam_loads = named_loads(beam, case, load)
mid_chord = case.foil.chord_midpoint(station_y)  # the tracked point, (3,) m
motion_1d = station_motion(solve_linear(beam, beam_loads), station_y, mid_chord)
displacement_1d = motion_1d.vertical_displacement
twist_1d = motion_1d.twist_deg

# The 1D/3D ratios. At the fine level the repository finds the two models within 2.5 % on every named
# load and their bend-twist ratios within 2 % (tests/test_fem3d_vs_beam.py); against the coarse level
# the beam is 0.9 % more flexible in displacement and 2.8 % in twist (0.8 % and 2.0 % against fine).

displacement_ratio = displacement_1d / displacement_3d
twist_ratio = twist_1d / twist_3d

# Both models twist the foil nose-up as the force bends it up: the -30 deg UD ply couples bending and
# torsion (wash-in), the coupling the seed paper's foil was built to study. Their ratio of twist to
# displacement is the model's bend-twist ratio for this load, in deg/m.

bend_twist_3d = twist_3d / displacement_3d
bend_twist_1d = twist_1d / displacement_1d

# The station moves by about 15 cm, an eighth of its distance to the clamp, so large rotations are
# not negligible: the geometrically exact beam (the case's default) is about 2.6 % stiffer.

nonlinear_displacement_1d = station_motion(
    solve_nonlinear(beam, beam_loads), station_y, mid_chord
).vertical_displacement

print(f"station y = {station_y} m under {load.name}")
print(f"  3D (coarse, {foil.n_dofs} DOFs): w = {displacement_3d * 1e3:.2f} mm, twist = {twist_3d:.3f} deg")
print(f"  1D (linear, {beam.n_elements} elements): w = {displacement_1d * 1e3:.2f} mm, twist = {twist_1d:.3f} deg")
print(f"  1D / 3D: displacement {displacement_ratio:.4f}, twist {twist_ratio:.4f}")
print(f"  twist / displacement: 3D {bend_twist_3d:.2f} deg/m, 1D {bend_twist_1d:.2f} deg/m")
print(f"  nonlinear 1D: w = {nonlinear_displacement_1d * 1e3:.2f} mm")
