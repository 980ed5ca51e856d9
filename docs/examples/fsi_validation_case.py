# # One coupled run at the seed paper's validation condition
#
# The seed paper (A. Faye et al., J. Sailing Technology 9(1), 2024, §4.3) validates its models in the
# towing tank at U = 0.8 m/s, the mid-chord axis at h/c = 2.76 below the free surface, for angles of
# attack from -4 to 4 deg. This example couples the 1D beam (`beam1d`) to the panel method with its
# linearised free surface (`bem`) at alpha = 4 deg, through the FSI library (`coupling`), using the
# application's helpers of `foilfsi.runs` that build both models from a case.
#
# Frames (docs/conventions.md): the structure works in the foil frame (x along the chord, y along the
# span from the clamp, z up), the fluid in the flow frame (free surface z = 0, stream along +x).
# Displacements are positive up, twist nose-up positive, in degrees; C_L is the lift over
# q c s. SI units.

from coupling.interfaces import StructuralModelKind
from foilfsi.runs import run_fsi
from foilfsi.setup import load_setup
from foilfsi.studies.compare.settings import coarse_flow

# ## The setup
#
# `load_setup()` reads the default case (the paper's foil) with the settings of every solver. The
# case's panel mesh is the paper's (100 x 24 panels on the foil, 140 x 28 on the free surface);
# `coarse_flow` halves the foil's panels both ways and the free surface's spanwise ones (the
# streamwise ones resolve the waves), as `foilfsi compare --quick` does, so that the run takes well
# under a minute.

setup = coarse_flow(load_setup())
case = setup.case
conditions = case.conditions
speed, depth_ratio = conditions.validation_speed, conditions.validation_depth_ratio  # 0.8 m/s, 2.76
condition = conditions.condition(case.foil.chord, speed, 4.0, depth_ratio)

# ## The coupled run
#
# `run_fsi` prepares the fluid (the panel problem and its factorization) and the structure (the
# section analysis, the clamp's warping restraint, the beam, and the cutting of the fluid panels at
# the beam's node planes, paper §3.4.2), then:
#
# 1. solves the no-flow reference state: weight and buoyancy only. The foil is lighter than water, so
#    it bends up, and the bend-twist coupling twists it nose-up;
# 2. solves the rigid foil in that buoyancy-deformed shape (the paper's "Archimede shaped" C_L);
# 3. iterates fluid and structure until the tip displacement and the force change by less than 0.5 %
#    between iterations (paper §3.4).
#
# The experiment reports the station's motion relative to the no-flow state, and so does `relative`.

result = run_fsi(setup, StructuralModelKind.BEAM, condition, archimede=True)
relative = result.relative  # a hydrofoil.StationMotion at y = 1.19 m
relative_displacement = relative.vertical_displacement  # m, up
relative_twist = relative.twist_deg  # deg, nose-up
lift_coefficient = result.cl
archimede_lift_coefficient = result.archimede_cl  # rigid, buoyancy-deformed shape
undeformed_lift_coefficient = result.initial_cl  # first fluid solve, on the undeformed foil
reference_displacement = result.reference_station.vertical_displacement  # no-flow state
reference_twist = result.reference_station.twist_deg
iterations = result.iterations
last_iteration = result.history[-1]  # a dict: eps_s, eps_f (relative changes), force_n, ...

# ## What the paper found, and what this run shows
#
# Lift bends the foil up and the -30 deg UD ply twists it nose-up (wash-in): the station rises by
# about 34 mm and twists by about 1.25 deg. The twist raises the angle of attack, so the coupled foil
# lifts more than the rigid one of the same buoyancy shape (the paper's Figure 18; here C_L 0.50
# against 0.42); the buoyancy shape itself lifts more than the undeformed foil (0.33), since it is
# already twisted nose-up. The loop converges in a few iterations (the paper: "about 5").
#
# The ratio of relative twist to relative displacement is the bend-twist ratio of the paper's
# Table 4, which fits it over the whole sweep: 35.2 deg/m for the paper's Abaqus 1D model, 31.6 for
# its 3D model, 24.7 measured. This run gives about 36.5 deg/m (the repository's `foilfsi compare`
# fits 36.4 on the full panel mesh).

bend_twist_ratio = relative_twist / relative_displacement  # deg/m

# The linearised coupled map has a dominant eigenvalue below 1: the foil is statically stable, and
# U / sqrt(eigenvalue) estimates the divergence speed, above the tank's top speed of 1.2 m/s.

dominant_eigenvalue = result.dominant_eigenvalue
divergence_speed = result.divergence_speed_estimate  # m/s

print(f"U = {speed} m/s, h/c = {depth_ratio}, alpha = {condition.alpha_deg} deg")
print(f"{iterations} iterations, last change of the tip displacement {last_iteration['eps_s']:.2%}")
print(f"relative station motion: w = {relative_displacement * 1e3:.2f} mm, twist = {relative_twist:.3f} deg")
print(f"no-flow state: w = {reference_displacement * 1e3:.2f} mm, twist = {reference_twist:.3f} deg")
print(
    f"C_L: coupled {lift_coefficient:.4f}, Archimede-shaped {archimede_lift_coefficient:.4f}, "
    f"undeformed {undeformed_lift_coefficient:.4f}"
)
print(f"twist / displacement {bend_twist_ratio:.2f} deg/m (paper Table 4: Abaqus 1D 35.2)")
print(f"dominant eigenvalue {dominant_eigenvalue:.3f}, divergence speed ~ {divergence_speed:.2f} m/s")
