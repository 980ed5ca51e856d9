# # A Timoshenko cantilever under a tip force
#
# `beam1d` is the 1D equivalent beam of the seed paper: two-node Timoshenko elements with any coupled
# 6x6 section law, solved with small displacements (`solve_linear`) or geometrically exact
# (`solve_nonlinear`). This example clamps a straight aluminium strip at y = 0, pulls its tip up and
# compares both solutions with their closed forms.
#
# Frames (docs/conventions.md): the beam runs along +y from the clamp, z is up. Nodal loads and
# displacements are in global components [Fx, Fy, Fz, Mx, My, Mz]; a section law is in the section
# order [axial, chordwise shear, vertical shear, torsion, vertical bending, chordwise bending]. SI units.

import numpy as np

from beam1d import linear_stiffness, nodal_loads, solve_linear, solve_nonlinear, straight_beam
from beam1d.section import SectionProperties

# ## The section law
#
# A 50 x 10 mm aluminium strip, 1 m long (S. P. Timoshenko, J. M. Gere, Mechanics of Materials, 1972).
# Instead of a section analysis (see section_box_beam.py) the stiffness is written by hand, diagonal
# about the section's center (the origin): EA, the shear stiffnesses k G A with Timoshenko's k = 5/6
# of a rectangle, GJ with Saint-Venant's J = 0.2913 b h^3 for b/h = 5 (S. P. Timoshenko,
# J. N. Goodier, Theory of Elasticity, 1951), and the two bending stiffnesses EI.

young, shear_modulus, width, height, length = 70.0e9, 26.0e9, 0.05, 0.01, 1.0
area = width * height
shear_factor = 5 / 6
vertical_inertia = width * height**3 / 12  # bending in the (y, z) plane, m^4
chordwise_inertia = height * width**3 / 12
torsion_constant = 0.2913 * width * height**3
stiffness = np.diag(
    [
        young * area,
        shear_factor * shear_modulus * area,
        shear_factor * shear_modulus * area,
        shear_modulus * torsion_constant,
        young * vertical_inertia,
        young * chordwise_inertia,
    ]
)
density = 2700.0  # kg/m^3, only for the mass the model carries (no gravity load here)
section = SectionProperties(np.linalg.inv(stiffness), density * area, np.zeros(2), np.zeros(3), area)

# ## The beam and its load
#
# Forty elements along +y, clamped at the root node. The tip force is chosen so that the load
# parameter P L^2 / EI is 1: large enough that the linear and the exact solutions differ visibly.

model = straight_beam(length, 40, section)
bending_stiffness = young * vertical_inertia
tip_force = bending_stiffness / length**2  # N (292 N)
loads = nodal_loads(model, -1, [0.0, 0.0, tip_force, 0.0, 0.0, 0.0])

# ## Linear solution
#
# Small displacements: the tip deflection of a Timoshenko cantilever is the bending part plus the
# shear part, w = P L^3 / (3 EI) + P L / (k G A), and the tip slope P L^2 / (2 EI) (shear adds no
# rotation). The element is exact for a uniform beam (its one-point integration carries a
# residual-bending correction), so any number of elements gives these values to round-off.

linear = solve_linear(model, loads)
linear_tip_deflection = linear.displacements[-1, 2]  # m, up
linear_tip_rotation = linear.rotation_vectors[-1, 0]  # rad about +x: the tip turns up
deflection_closed_form = tip_force * length**3 / (3 * bending_stiffness) + tip_force * length / (
    shear_factor * shear_modulus * area
)
rotation_closed_form = tip_force * length**2 / (2 * bending_stiffness)
free_stiffness = linear_stiffness(model, free_only=True)  # the clamped system K (for its condition)

# ## Geometrically exact solution
#
# The same load, now followed through large rotations by Newton-Raphson over four load steps. The
# force keeps its direction (vertical) as the beam bends. The reference is the inextensible elastica,
# theta'' = -(P L^2 / EI) cos(theta), whose tip for P L^2 / EI = 1 is (L - y_tip) / L = 0.05643,
# w_tip / L = 0.30172 and theta_tip = 0.46135 rad (K. Mattiasson, Int. J. Numer. Meth. Eng. 17, 1981,
# 145-153, Table 1). The linear solution overestimates the deflection by 10.5 %: the tip also moves
# toward the clamp, and the force's lever arm shortens.

nonlinear = solve_nonlinear(model, loads, load_steps=4)
tip = nonlinear.displacements[-1]
nonlinear_tip = np.array([-tip[1] / length, tip[2] / length, nonlinear.rotation_vectors[-1, 0]])
elastica_tip = np.array([0.05643, 0.30172, 0.46135])
newton_iterations = len(nonlinear.history)

print(f"tip force {tip_force:.1f} N (P L^2 / EI = 1)")
print(f"linear:    w = {linear_tip_deflection:.6f} m (closed form {deflection_closed_form:.6f})")
print(f"           theta = {linear_tip_rotation:.6f} rad (closed form {rotation_closed_form:.6f})")
print(f"nonlinear: (L - y) / L, w / L, theta = {np.array2string(nonlinear_tip, precision=5)}")
print(f"           elastica (Mattiasson 1981)   {np.array2string(elastica_tip, precision=5)}")
print(f"           {newton_iterations} Newton iterations")
