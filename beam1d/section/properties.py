"""Results of a cross-section analysis: the 6x6 Timoshenko compliance and the section's centers.

Frames and order (docs/conventions.md). The section plane is (x, z) of the global frame (x along the chord
from the leading edge, z up) and the beam axis is +y. Generalised strains and stress resultants are
**global Cartesian components**, listed in the section order [1, 2, 3] = [y, x, z]:

    forces  [F1, F2, F3] = [Fy (axial), Fx (chordwise shear), Fz (vertical shear)]
    moments [M1, M2, M3] = [My (torsion, nose-up positive), Mx (vertical bending), Mz (chordwise bending)]
    strains [gamma11, gamma12, gamma13, kappa1, kappa2, kappa3]
            = [axial strain, shear strain in x, shear strain in z, twist rate d(theta_y)/dy,
               d(theta_x)/dy, d(theta_z)/dy]

The resultants act on the face whose outward normal is +y. Upward bending (tip up, w'' > 0) has
kappa2 > 0 and M2 > 0; a nose-up twist rate has kappa1 > 0. Because the components are the global
ones, ``r x F`` keeps its usual meaning; only the listing order is permuted. K45 couples torsion and
vertical bending.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from foiltools.arrays import FloatArray

__all__ = ["SectionProperties", "reference_transformation"]


def reference_transformation(point: ArrayLike) -> FloatArray:
    """T (6, 6) with strains_origin = T strains_point and resultants_point = T^T resultants_origin.

    Parameters
    ----------
    point : (2,)
        The new reference point (x, z) in the section plane, m, relative to the current origin.

    Notes
    -----
    Moving the reference from the origin O to point P (offset d = P - O in the section plane) leaves
    the curvatures unchanged and changes the strains by the rigid-body term kappa x d:
    gamma_O = gamma_P - kappa x d (global components), and moments M_P = M_O - d x F.
    The compliance about P is S_P = T^-1 S_O T^-T, and T^-1 is the transformation of -d.
    """
    x, z = np.asarray(point, dtype=float)
    d = np.array([x, 0.0, z])  # global (x, y, z) offset
    # global-component cross-product matrix: (kappa x d) = -[d]_x kappa
    cross = np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])
    order = np.array([1, 0, 2])  # section order [y, x, z] -> global index
    permutation = np.zeros((3, 3))
    permutation[np.arange(3), order] = 1.0  # section_vector = P @ global_vector
    block = permutation @ cross @ permutation.T  # acts on section-ordered vectors
    t = np.eye(6)
    t[0:3, 3:6] = block  # gamma_O = gamma_P + [d]_x kappa = gamma_P - kappa x d
    return t


@dataclass(frozen=True)
class SectionProperties:
    """Equivalent beam properties of one cross-section.

    Attributes
    ----------
    compliance : (6, 6)
        Timoshenko compliance S about the section origin (x = 0, z = 0 of the section frame: the
        leading edge on the chord line for a foil), order of the module docstring, SI units.
    mass_per_length
        kg/m.
    mass_center : (2,)
        (x, z) of the mass center, m.
    mass_moments : (3,)
        Mass moments of inertia per length about the mass center, kg m:
        [I_xx = int rho z^2 dA, I_zz = int rho x^2 dA, I_xz = int rho x z dA] with x, z measured from
        the mass center; the polar moment (about the beam axis) is I_xx + I_zz.
    area
        Area of the meshed section, m^2.
    n_elements
        Number of elements of the section mesh.
    info
        Free-form metadata (mesh sizes, timings, BTC correction, ...) recorded into outputs.
    fixed_shear_center : (2,) or None
        Set by `beam1d.section.bend_twist_corrected`: the shear center of the uncorrected section, about
        which the correction was applied. The scaled matrix is not an exact elastic section, so the point
        computed from its compliance would drift slightly; `shear_center` returns this point instead.
    strain_map : (6, 6) or None
        Generalised strains of the Saint-Venant solution per unit resultant about the section origin
        (Giavotto's Y): the rate of the section's rigid motion as the warping constraint defines it
        (the unweighted mean of the nodal displacements, `beam1d.section.solver`). It equals the
        energy compliance except in the shear-force columns, where the warping changes along the beam;
        the restrained-warping clamp uses both (`beam1d.section.end_effects`).
    """

    compliance: FloatArray
    mass_per_length: float
    mass_center: FloatArray
    mass_moments: FloatArray
    area: float
    n_elements: int = 0
    info: dict = field(default_factory=dict)
    fixed_shear_center: FloatArray | None = None
    strain_map: FloatArray | None = None

    def strain_map_about(self, point: ArrayLike) -> FloatArray | None:
        """The strain map (6, 6) about another reference point (x, z), m (None when not computed)."""
        if self.strain_map is None:
            return None
        inverse = reference_transformation(-np.asarray(point, dtype=float))
        return inverse @ self.strain_map @ inverse.T

    @property
    def stiffness(self) -> FloatArray:
        """Timoshenko stiffness K = S^-1 (6, 6) about the section origin."""
        return np.asarray(np.linalg.inv(0.5 * (self.compliance + self.compliance.T)), dtype=np.float64)

    def compliance_about(self, point: ArrayLike) -> FloatArray:
        """Compliance (6, 6) about another reference point (x, z), m."""
        inverse = reference_transformation(-np.asarray(point, dtype=float))
        return inverse @ self.compliance @ inverse.T

    def stiffness_about(self, point: ArrayLike) -> FloatArray:
        """Stiffness (6, 6) about another reference point (x, z), m."""
        return np.asarray(np.linalg.inv(self.compliance_about(point)), dtype=np.float64)

    @property
    def shear_center(self) -> FloatArray:
        """(x, z) of the shear center: a transverse force through it produces no twist, m.

        From the compliance about the origin: a shear force F applied at point P = (x, z) is the force
        F at the origin plus the torque (P x F)_y; zero twist rate (kappa1 = 0) for F = Fx and F = Fz
        gives two linear conditions on (x, z). For bend-twist-corrected properties this is the point
        the correction was applied about (`fixed_shear_center`).
        """
        if self.fixed_shear_center is not None:
            return np.asarray(self.fixed_shear_center, dtype=float).copy()
        s = self.compliance
        # torque about y of a force at (x, z): My = z Fx - x Fz
        # kappa1 = S[3,1] Fx + S[3,3] My  (Fx alone at P)  -> S31 + S33 z = 0
        # kappa1 = S[3,2] Fz + S[3,3] My  (Fz alone at P)  -> S32 - S33 x = 0
        return np.array([s[3, 2] / s[3, 3], -s[3, 1] / s[3, 3]])

    @property
    def tension_center(self) -> FloatArray:
        """(x, z) of the tension (elastic) center: an axial force through it produces no bending, m.

        An axial force F1 at P = (x, z) is F1 at the origin plus the moment d x F, i.e. Mx = -z F1 and
        Mz = x F1; requiring kappa2 = kappa3 = 0 gives a 2x2 linear system for (x, z).
        """
        s = self.compliance
        # kappa2 = S40 F + S44 Mx + S45 Mz = 0, kappa3 = S50 F + S54 Mx + S55 Mz = 0
        matrix = np.array([[s[4, 5], -s[4, 4]], [s[5, 5], -s[5, 4]]])
        rhs = -np.array([s[4, 0], s[5, 0]])
        return np.linalg.solve(matrix, rhs)
