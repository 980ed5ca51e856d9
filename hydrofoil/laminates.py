"""Plies, laminates and classical lamination theory (CLT).

Laminate frame: axis 1 along the laminate reference direction (for a hydrofoil skin: the span),
axis 3 along the **outward** normal, axis 2 = 3 x 1. The thickness coordinate z runs along the outward
normal from the mid-plane; plies are listed **from the outer surface inward**, so ply 0 occupies
z in [t/2 - t_0, t/2]. A ply angle rotates the fibre from axis 1 toward axis 2 (counter-clockwise seen
from outside).

Hydrofoil skins give their ply angles in **planform** (docs/conventions.md): the angle is a rotation about
the global +z axis from the span axis +y, so the fibre direction is ``(-sin a, cos a, 0)`` and a fibre
has the same direction on the upper and lower skins (bend-twist coupling). With this sign a negative
angle points the fibres from root to tip toward the trailing edge: under upward bending the
compressed upper skin and the stretched lower skin then shear so that the section twists nose-up
(wash-in), which is what the seed paper reports for its -30 deg lay-up. `local_ply_angles` converts
planform angles into laminate-frame angles on any surface element.

References
----------
R. M. Jones, *Mechanics of Composite Materials*, 2nd ed., 1999: Eq. 2.84 (transformed reduced
stiffness), Eq. 4.22-4.24 (A, B, D).
J. N. Reddy, *Mechanics of Laminated Composite Plates and Shells*, 2nd ed., 2004, Eq. 3.4.23
(transverse shear stiffness with the shear correction factor 5/6).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.materials import OrthotropicMaterial

__all__ = [
    "AngleReference",
    "Laminate",
    "LaminateStiffness",
    "Ply",
    "laminate_stiffness",
    "local_ply_angles",
    "planform_fibre_direction",
    "transformed_reduced_stiffness",
    "transformed_shear_stiffness",
]


SHEAR_CORRECTION = 5.0 / 6.0


class AngleReference(enum.Enum):
    """How the ply angles of a skin are referenced.

    PLANFORM
        Rotation about global +z from the span axis (docs/conventions.md; bend-twist coupling with a
        same-direction lay-up on both skins).
    CONTOUR
        Rotation in each wall's local frame (axis 1 = beam axis, axis 3 = outward normal), the
        BECAS/VABS convention; the same angle everywhere couples extension and twist.
    """

    PLANFORM = "planform"
    CONTOUR = "contour"


@dataclass(frozen=True)
class Ply:
    """One ply: a material, a thickness (m) and a fibre angle (deg, see the module docstring)."""

    material: OrthotropicMaterial
    thickness: float
    angle_deg: float

    def __post_init__(self) -> None:
        if not (isinstance(self.thickness, (int, float)) and math.isfinite(self.thickness) and self.thickness > 0):
            raise InputError("ply.thickness", f"expected a thickness > 0 m, got {self.thickness!r}")
        if not (isinstance(self.angle_deg, (int, float)) and math.isfinite(self.angle_deg)):
            raise InputError("ply.angle_deg", f"expected a finite angle in degrees, got {self.angle_deg!r}")
        if not isinstance(self.material, OrthotropicMaterial):
            raise InputError("ply.material", f"expected an OrthotropicMaterial, got {type(self.material).__name__}")


@dataclass(frozen=True)
class Laminate:
    """A stack of plies listed from the outer surface inward.

    Attributes
    ----------
    plies
        The plies, outermost first.
    name
        Label used in messages and outputs.
    """

    plies: tuple[Ply, ...]
    name: str = "laminate"

    def __post_init__(self) -> None:
        if len(self.plies) == 0:
            raise InputError(f"{self.name}.plies", "a laminate needs at least one ply")
        object.__setattr__(self, "plies", tuple(self.plies))

    @property
    def thickness(self) -> float:
        """Total thickness, m."""
        return float(sum(p.thickness for p in self.plies))

    @property
    def areal_mass(self) -> float:
        """Mass per unit area, kg/m^2."""
        return float(sum(p.thickness * p.material.density for p in self.plies))

    @property
    def angles_deg(self) -> FloatArray:
        """Ply angles (n_plies,), deg, outermost first."""
        return np.array([p.angle_deg for p in self.plies])

    def interfaces(self) -> FloatArray:
        """Ply interface coordinates z (n_plies + 1,), m, from the outer surface (+t/2) inward."""
        z = np.empty(len(self.plies) + 1)
        z[0] = 0.5 * self.thickness
        z[1:] = z[0] - np.cumsum([p.thickness for p in self.plies])
        return z

    def is_symmetric(self, tolerance: float = 1e-12) -> bool:
        """True when plies mirror about the mid-plane (same material, thickness and angle)."""
        plies = self.plies
        for a, b in zip(plies, reversed(plies), strict=True):
            if a.material != b.material or abs(a.thickness - b.thickness) > tolerance * self.thickness:
                return False
            if abs(a.angle_deg - b.angle_deg) > 1e-9:
                return False
        return True


@dataclass(frozen=True)
class LaminateStiffness:
    """CLT stiffness of a laminate about a reference surface.

    N = A eps0 + B kappa and M = B eps0 + D kappa, with strains eps = eps0 + z kappa (engineering
    shear, order [11, 22, 12]); Q = H gamma for the transverse shear resultants (order [23, 13]).

    Attributes
    ----------
    a : (..., 3, 3)
        Extensional stiffness, N/m.
    b : (..., 3, 3)
        Extension-bending coupling, N.
    d : (..., 3, 3)
        Bending stiffness, N m.
    h : (..., 2, 2)
        Transverse shear stiffness including the correction factor 5/6, N/m.
    reference_offset
        z of the reference surface above the mid-plane, m (positive outward).
    """

    a: FloatArray
    b: FloatArray
    d: FloatArray
    h: FloatArray
    reference_offset: float = 0.0

    def abd(self) -> FloatArray:
        """The (…, 6, 6) block matrix [[A, B], [B, D]]."""
        top = np.concatenate([self.a, self.b], axis=-1)
        bottom = np.concatenate([self.b, self.d], axis=-1)
        return np.concatenate([top, bottom], axis=-2)


def transformed_reduced_stiffness(q: ArrayLike, angle_deg: ArrayLike) -> FloatArray:
    """Q-bar: reduced stiffness (3, 3) rotated by the ply angle(s), Jones Eq. 2.84.

    Parameters
    ----------
    q : (3, 3)
        Reduced stiffness in material axes, order [11, 22, 12].
    angle_deg : (...)
        Fibre angle(s) from laminate axis 1 toward axis 2, deg.

    Returns
    -------
    (..., 3, 3)
    """
    q = np.asarray(q, dtype=float)
    theta = np.deg2rad(np.asarray(angle_deg, dtype=float))
    c, s = np.cos(theta), np.sin(theta)
    q11, q12, q22, q66 = q[0, 0], q[0, 1], q[1, 1], q[2, 2]
    c2, s2 = c * c, s * s
    out = np.empty((*theta.shape, 3, 3))
    out[..., 0, 0] = q11 * c2 * c2 + 2.0 * (q12 + 2.0 * q66) * s2 * c2 + q22 * s2 * s2
    out[..., 0, 1] = (q11 + q22 - 4.0 * q66) * s2 * c2 + q12 * (s2 * s2 + c2 * c2)
    out[..., 1, 1] = q11 * s2 * s2 + 2.0 * (q12 + 2.0 * q66) * s2 * c2 + q22 * c2 * c2
    out[..., 0, 2] = (q11 - q12 - 2.0 * q66) * s * c2 * c + (q12 - q22 + 2.0 * q66) * s2 * s * c
    out[..., 1, 2] = (q11 - q12 - 2.0 * q66) * s2 * s * c + (q12 - q22 + 2.0 * q66) * s * c2 * c
    out[..., 2, 2] = (q11 + q22 - 2.0 * q12 - 2.0 * q66) * s2 * c2 + q66 * (s2 * s2 + c2 * c2)
    out[..., 1, 0] = out[..., 0, 1]
    out[..., 2, 0] = out[..., 0, 2]
    out[..., 2, 1] = out[..., 1, 2]
    return out


def transformed_shear_stiffness(g: ArrayLike, angle_deg: ArrayLike) -> FloatArray:
    """Transverse shear stiffness (2, 2), order [23, 13], rotated by the ply angle(s).

    Parameters
    ----------
    g : (2, 2)
        diag(G23, G13) in material axes.
    angle_deg : (...)
        Fibre angle(s), deg.
    """
    g = np.asarray(g, dtype=float)
    theta = np.deg2rad(np.asarray(angle_deg, dtype=float))
    c, s = np.cos(theta), np.sin(theta)
    g23, g13 = g[0, 0], g[1, 1]
    out = np.empty((*theta.shape, 2, 2))
    out[..., 0, 0] = g23 * c * c + g13 * s * s
    out[..., 1, 1] = g13 * c * c + g23 * s * s
    out[..., 0, 1] = out[..., 1, 0] = (g13 - g23) * c * s
    return out


def laminate_stiffness(
    laminate: Laminate, angles_deg: ArrayLike | None = None, reference_offset: float = 0.0
) -> LaminateStiffness:
    """A, B, D and H of a laminate, batched over any number of angle sets.

    Parameters
    ----------
    laminate
        The stack (outermost ply first).
    angles_deg : (..., n_plies), optional
        Ply angles in the laminate frame to use instead of the plies' own angles, e.g. one row per
        shell element after `local_ply_angles`.
    reference_offset
        z of the reference surface above the mid-plane, m (positive outward); ``-t/2`` puts the
        reference on the inner face. B' = B - z0 A, D' = D - 2 z0 B + z0^2 A.

    Returns
    -------
    LaminateStiffness
        Arrays of shape (..., 3, 3) and (..., 2, 2).
    """
    angles = laminate.angles_deg if angles_deg is None else np.asarray(angles_deg, dtype=float)
    if angles.shape[-1] != len(laminate.plies):
        raise InputError(
            f"{laminate.name}.angles_deg",
            f"expected {len(laminate.plies)} angles per set (one per ply), got shape {angles.shape}",
        )
    z = laminate.interfaces() - reference_offset
    z_top, z_bottom = z[:-1], z[1:]
    a = np.zeros((*angles.shape[:-1], 3, 3))
    b = np.zeros_like(a)
    d = np.zeros_like(a)
    h = np.zeros((*angles.shape[:-1], 2, 2))
    for k, ply in enumerate(laminate.plies):
        q_bar = transformed_reduced_stiffness(ply.material.reduced_stiffness(), angles[..., k])
        g_bar = transformed_shear_stiffness(ply.material.transverse_shear_stiffness(), angles[..., k])
        a += q_bar * (z_top[k] - z_bottom[k])
        b += q_bar * (z_top[k] ** 2 - z_bottom[k] ** 2) / 2.0
        d += q_bar * (z_top[k] ** 3 - z_bottom[k] ** 3) / 3.0
        h += g_bar * (z_top[k] - z_bottom[k])
    return LaminateStiffness(a=a, b=b, d=d, h=SHEAR_CORRECTION * h, reference_offset=float(reference_offset))


def planform_fibre_direction(angle_deg: ArrayLike) -> FloatArray:
    """Fibre direction (..., 3) of a planform ply angle: +y rotated about +z by the angle."""
    theta = np.deg2rad(np.asarray(angle_deg, dtype=float))
    return np.stack([-np.sin(theta), np.cos(theta), np.zeros_like(theta)], axis=-1)


def local_ply_angles(planform_angles_deg: ArrayLike, axis1: ArrayLike, normal: ArrayLike) -> FloatArray:
    """Laminate-frame ply angles of planform fibre directions projected on surface elements.

    Parameters
    ----------
    planform_angles_deg : (n_plies,)
        Ply angles in planform, deg.
    axis1 : (n, 3)
        Laminate axis 1 of each element (for a foil skin, the span axis projected on the element).
    normal : (n, 3)
        Outward unit normal of each element.

    Returns
    -------
    (n, n_plies)
        Angle of each projected fibre from axis 1 toward axis 2 = normal x axis 1, deg. Where a fibre
        is normal to the element (no projection) the angle is 0 (along axis 1).
    """
    e1 = np.atleast_2d(np.asarray(axis1, dtype=float))
    n = np.atleast_2d(np.asarray(normal, dtype=float))
    e1 = e1 - np.sum(e1 * n, axis=1, keepdims=True) * n
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(n, e1)
    fibre = planform_fibre_direction(planform_angles_deg)  # (n_plies, 3)
    along1 = e1 @ fibre.T
    along2 = e2 @ fibre.T
    return np.rad2deg(np.arctan2(along2, along1))
