# # Cross-section analysis of a thin-walled box beam
#
# `beam1d.section` turns a cross-section (a contour, a skin laminate and an optional core) into the
# 6x6 Timoshenko stiffness of an equivalent beam, by a finite element solve of the section's warping
# (Giavotto et al. 1983; BECAS). This example analyses a rectangular box, first in aluminium, whose
# stiffness has closed forms, then with a composite wall whose fibres couple bending and torsion, the
# mechanism of the seed paper's foil.
#
# Frames (docs/conventions.md): the section lies in the (x, z) plane, x along the chord and z up, and
# the beam axis is +y. The 6x6 order is [F1, F2, F3, M1, M2, M3] = [axial, chordwise shear, vertical
# shear, torsion (nose-up positive), vertical bending, chordwise bending]. SI units.

import numpy as np

from beam1d.section import Section, analyze_mesh, mesh_section, rectangle_contour, thin_walled_stiffness, uniform_skin
from beam1d.settings import SectionMeshSettings
from hydrofoil import Laminate, OrthotropicMaterial, Ply, isotropic_material

# ## An aluminium box
#
# A 100 x 50 mm box (outer dimensions) with a 1 mm wall. The contour is the outer surface and the
# skin grows inward from it. The box is placed with its left wall on x = 0, as a foil's leading edge
# is, so that the centers the analysis finds are not trivially at the origin.

width, height, wall = 0.100, 0.050, 1.0e-3
aluminium = isotropic_material("aluminium", 70.0e9, 0.3, 2700.0)
contour = rectangle_contour(width, height, center=(width / 2, 0.0))
isotropic_box = Section(contour, uniform_skin(Laminate((Ply(aluminium, wall, 0.0),), "1 mm wall")))

# The mesher places structured quadrilaterals through the wall (one per ply here) every 2.5 mm
# along it; the solver returns the compliance about the section origin.

settings = SectionMeshSettings(skin_element_size=2.5e-3)
mesh = mesh_section(isotropic_box, settings)
isotropic = analyze_mesh(mesh)

# The beam's stiffness is usually wanted about the shear center, the point where a transverse force
# bends the beam without twisting it. For this doubly symmetric box it is the box's center.

shear_center = isotropic.shear_center  # (x, z), m
stiffness = isotropic.stiffness_about(shear_center)  # (6, 6)

# Closed forms. The tension and bending stiffnesses of the hollow rectangle are exact, EA = E A and
# EI = E (b h^3 - b_i h_i^3) / 12 with b x h the outer and b_i x h_i the inner width and height (and
# b, h swapped for chordwise bending). The torsion stiffness is Bredt-Batho's thin-walled one,
# GJ = 4 A_m^2 G t / s_m, with A_m the area enclosed by the wall's mid-line and s_m its length
# (R. Bredt, Z. VDI 40, 1896; Timoshenko & Goodier, Theory of Elasticity, 1951, torsion of thin tubes).

inner_width, inner_height = width - 2 * wall, height - 2 * wall
area = width * height - inner_width * inner_height
axial_closed_form = aluminium.e1 * area
vertical_bending_closed_form = aluminium.e1 * (width * height**3 - inner_width * inner_height**3) / 12
chordwise_bending_closed_form = aluminium.e1 * (height * width**3 - inner_height * inner_width**3) / 12
enclosed_area = (width - wall) * (height - wall)
midline_length = 2 * (width - wall) + 2 * (height - wall)
torsion_closed_form = 4 * enclosed_area**2 * aluminium.g12 * wall / midline_length

# The finite elements give EA to round-off and EI within 1e-4 (the Poisson contraction under bending
# varies quadratically across the wall, which bilinear elements only approximate). Bredt-Batho leaves
# out the corners and the wall's own Saint-Venant torsion, both of order t/b: the finite element GJ
# lies above it by about 1.4 % here (0.9 % on a mesh eight times finer).

torsion_excess = stiffness[3, 3] / torsion_closed_form - 1

# ## A composite box with bend-twist coupling
#
# The same box with eight 0.125 mm plies of AS4/3501-6 graphite/epoxy at -30 deg. The angle is given
# in planform (the default, as for the foil's skin): a rotation about +z from the span axis, so the
# fibres point the same way in space on the upper and the lower wall. Under upward bending the
# upper wall is compressed and the lower one stretched, they shear in opposite senses, and the box
# twists: a circumferentially asymmetric stiffness (CAS) lay-up.

graphite = OrthotropicMaterial(
    "AS4/3501-6", 141.9e9, 9.79e9, 9.79e9, 0.42, 0.42, 0.5, 6.13e9, 6.13e9, 4.8e9, 1600.0
)  # E1, E2, E3, nu12, nu13, nu23, G12, G13, G23 (Pa), density (kg/m^3)
laminate = Laminate(tuple(Ply(graphite, 0.125e-3, -30.0) for _ in range(8)), "[-30]8")
composite_box = Section(contour, uniform_skin(laminate))
composite_mesh = mesh_section(composite_box, settings)
composite = analyze_mesh(composite_mesh)

# The membrane theory of a thin-walled single cell (V. Berdichevsky, E. Armanios, A. Badir, Composites
# Engineering 2, 1992, 411-432) gives the classical, shear-free stiffness in the order [axial strain,
# twist rate, vertical curvature, chordwise curvature]. Its finite element counterpart has the
# transverse shear forces free: the inverse of the compliance restricted to those four strains.
# They agree within 1.3 % (GJ) and 0.5 % (the bend-twist term), and the shear center is still the
# box's center, by symmetry.

classical = [0, 3, 4, 5]
composite_classical = np.linalg.inv(composite.compliance[np.ix_(classical, classical)])
composite_closed_form = thin_walled_stiffness(composite_box).stiffness

# The bend-twist coupling is K45, between the twist rate and the vertical curvature. A pure bending
# moment M2 gives the strains S [0, 0, 0, 0, M2, 0]: the beam twists by kappa1 / kappa2 = S45 / S55
# (about -K45 / GJ) radians per unit of bending curvature, nose-up for the -30 deg lay-up (wash-in,
# as the seed paper's foil).

bend_twist_coupling = composite_classical[1, 2]
twist_per_curvature = composite.compliance[3, 4] / composite.compliance[4, 4]

print(f"aluminium box: shear center ({shear_center[0] * 1e3:.3f}, {shear_center[1] * 1e3:.3f}) mm")
for name, index, closed in (
    ("EA", 0, axial_closed_form),
    ("GJ", 3, torsion_closed_form),
    ("EI vertical", 4, vertical_bending_closed_form),
    ("EI chordwise", 5, chordwise_bending_closed_form),
):
    print(f"  {name:13s} {stiffness[index, index]:.5e}  closed form {closed:.5e}")
print(f"composite box: K45 {bend_twist_coupling:.4e} N m^2, closed form {composite_closed_form[1, 2]:.4e}")
print(f"  twist per unit bending curvature {twist_per_curvature:.4f} (nose-up)")
