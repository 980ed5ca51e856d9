"""Closed-form stiffness of a thin-walled single-cell composite section (a reference for the FE solver).

Membrane theory of a closed single cell (Berdichevsky, Armanios and Badir 1992; Rehfield 1985), written
in the frame and order of `beam1d.section.properties`. The wall is the skin's mid-surface; along it the
contour coordinate s runs counter-clockwise in the (x, z) view, which is laminate axis 2 of
`hydrofoil.laminates` (axis 1 = +y, axis 3 = outward normal). The hoop resultant is free (N22 = 0), so the
wall's membrane law reduces to

    N11 = A_hat eps11 + B_hat gamma12,   N12 = B_hat eps11 + C_hat gamma12,
    A_hat = A11 - A12^2 / A22,  B_hat = A16 - A12 A26 / A22,  C_hat = A66 - A26^2 / A22.

With the global-component strains of the section order, the axial strain is
eps11 = gamma11 - z kappa2 + x kappa3 = phi . e (phi = [1, -z, x], e = [gamma11, kappa2, kappa3]); a
nose-up twist rate kappa1 moves the wall against s, so compatibility of the axial warping round the cell
gives the constant shear flow q = (b . e - 2 A_e kappa1) / I_c, with b = int (B_hat / C_hat) phi ds,
I_c = int ds / C_hat and A_e the area enclosed by the mid-line. The torque is M1 = -2 A_e q, hence the
classical (shear-free) stiffness about the origin, order [gamma11, kappa1, kappa2, kappa3]:

    K_ee = int (A_hat - B_hat^2 / C_hat) phi phi^T ds + b b^T / I_c
    K_e1 = -2 A_e b / I_c,        K_11 = GJ = 4 A_e^2 / I_c   (Bredt's formula with C_hat for G t)

A uniform wall with the same laminate-frame angles everywhere (circumferentially uniform stiffness,
CUS) couples extension and twist: K_{gamma11, kappa1} = -2 A_e B_hat. Planform angles mirror B_hat between
the upper and lower walls (circumferentially asymmetric stiffness, CAS): bend-twist
K_{kappa1, kappa2} = 2 A_e int (B_hat / C_hat) z ds / I_c.

The FE counterpart is the Schur complement of the Timoshenko stiffness with the transverse shear
forces zero: ``inv(S[[0, 3, 4, 5]][:, [0, 3, 4, 5]])`` of the compliance S about the same point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from beam1d.section.contour import segments_intersections
from beam1d.section.model import Section
from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.geometry import polygon_properties
from hydrofoil.laminates import AngleReference, laminate_stiffness, local_ply_angles

__all__ = ["CLASSICAL_INDICES", "ThinWalledStiffness", "thin_walled_stiffness"]


#: indices of [gamma11, kappa1, kappa2, kappa3] in the 6x6 section order
CLASSICAL_INDICES = np.array([0, 3, 4, 5])


@dataclass(frozen=True)
class ThinWalledStiffness:
    """Classical stiffness of a thin-walled closed cell.

    Attributes
    ----------
    stiffness : (4, 4)
        About the section origin, order [gamma11, kappa1, kappa2, kappa3] (EA, GJ, EI_x, EI_z on the
        diagonal), SI units.
    enclosed_area
        Area enclosed by the wall's mid-line A_e, m^2.
    midline_length
        Length of the mid-line, m.
    """

    stiffness: FloatArray
    enclosed_area: float
    midline_length: float


def _cut_folds(points: FloatArray, owner: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Remove the small loops a mid-line offset forms at sharp corners (cut at the crossing)."""
    for _ in range(16):
        hits = segments_intersections(points)
        if not hits:
            return points, owner
        n = len(points)
        cumulative = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.roll(points, -1, axis=0) - points, axis=1))])
        pairs = np.array(hits)
        inside = cumulative[pairs[:, 1] + 1] - cumulative[pairs[:, 0] + 1]
        fold = np.minimum(inside, cumulative[-1] - inside)
        i, j = (int(k) for k in pairs[int(np.argmax(fold))])  # the outermost crossing of the fold
        a, b = points[i], points[(i + 1) % n]
        c, d = points[j], points[(j + 1) % n]
        denominator = (b[0] - a[0]) * (d[1] - c[1]) - (b[1] - a[1]) * (d[0] - c[0])
        t = ((c[0] - a[0]) * (d[1] - c[1]) - (c[1] - a[1]) * (d[0] - c[0])) / denominator
        crossing = a + t * (b - a)
        first = np.arange(i + 1, j + 1)  # vertices i+1..j form one loop with the crossing
        second = np.concatenate([np.arange(j + 1, n), np.arange(0, i + 1)])
        lengths = [np.linalg.norm(np.diff(points[part], axis=0), axis=1).sum() for part in (first, second)]
        keep = first if lengths[0] > lengths[1] else second  # the fold is the short loop
        points = np.vstack([crossing, points[keep]])
        owner = np.concatenate([[owner[i]], owner[keep]])
    raise InputError("thin-walled mid-line", "the wall's mid-line could not be untangled")


def thin_walled_stiffness(section: Section, n_points: int = 2000) -> ThinWalledStiffness:
    """Closed-form classical stiffness of the section's skin as a thin-walled single cell (core ignored).

    Parameters
    ----------
    section
        A section with a skin (the core, if any, is ignored).
    n_points
        Points of the discretised mid-line (the integrals are midpoint sums over its segments).
    """
    if section.skin is None:
        raise InputError(f"{section.name}.skin", "the thin-walled closed form needs a skin")
    contour = section.contour
    perimeter = contour.perimeter
    arc = np.linspace(0.0, perimeter, n_points, endpoint=False)
    arc_vertices = contour.arc_length()
    arc = np.union1d(arc, arc_vertices[:-1])  # keep the corners
    x = np.interp(arc, arc_vertices, np.append(contour.points[:, 0], contour.points[0, 0]))
    z = np.interp(arc, arc_vertices, np.append(contour.points[:, 1], contour.points[0, 1]))
    outer = np.column_stack([x, z])
    regions = section.skin.region_indices(*contour.region_coordinates(arc))
    if np.any(regions < 0):
        raise InputError(f"{section.name}.skin.regions", "the regions leave part of the contour without skin")
    thickness = np.array([section.skin.regions[r].laminate.thickness for r in regions])
    # mitred offset by half the local thickness gives the mid-line
    following = np.roll(outer, -1, axis=0) - outer
    preceding = outer - np.roll(outer, 1, axis=0)
    following /= np.linalg.norm(following, axis=1, keepdims=True)
    preceding /= np.linalg.norm(preceding, axis=1, keepdims=True)
    normal_next = np.column_stack([following[:, 1], -following[:, 0]])
    normal_previous = np.column_stack([preceding[:, 1], -preceding[:, 0]])
    mitre = (normal_next + normal_previous) / (1.0 + np.einsum("ij,ij->i", normal_next, normal_previous))[:, None]
    midline = outer - 0.5 * thickness[:, None] * mitre
    midline, owner = _cut_folds(midline, arc)
    area, _, length = polygon_properties(midline)
    if not (area > 0 and math.isfinite(area)):
        raise InputError(f"{section.name}.skin", "the wall's mid-line encloses no area")

    # one wall element per mid-line segment, its laminate from the outer contour position it came from
    start, end = midline, np.roll(midline, -1, axis=0)
    ds = np.linalg.norm(end - start, axis=1)
    keep = ds > 0
    start, end, ds, owner = start[keep], end[keep], ds[keep], owner[keep]
    middle = 0.5 * (start + end)
    tangent = (end - start) / ds[:, None]
    n_elements = len(ds)
    axis1 = np.tile([0.0, 1.0, 0.0], (n_elements, 1))
    normal = np.column_stack([tangent[:, 1], np.zeros(n_elements), -tangent[:, 0]])
    element_regions = section.skin.region_indices(*contour.region_coordinates(owner))
    a_hat = np.zeros(n_elements)
    b_hat = np.zeros(n_elements)
    c_hat = np.zeros(n_elements)
    for r, region in enumerate(section.skin.regions):
        members = np.nonzero(element_regions == r)[0]
        if not len(members):
            continue
        laminate = region.laminate
        if section.skin.angle_reference is AngleReference.PLANFORM:
            angles = local_ply_angles(laminate.angles_deg, axis1[members], normal[members])
        else:
            angles = np.broadcast_to(laminate.angles_deg, (len(members), len(laminate.plies)))
        a = laminate_stiffness(laminate, angles).a
        a11, a12, a16 = a[:, 0, 0], a[:, 0, 1], a[:, 0, 2]
        a22, a26, a66 = a[:, 1, 1], a[:, 1, 2], a[:, 2, 2]
        a_hat[members] = a11 - a12**2 / a22
        b_hat[members] = a16 - a12 * a26 / a22
        c_hat[members] = a66 - a26**2 / a22
    phi = np.column_stack([np.ones(n_elements), -middle[:, 1], middle[:, 0]])  # [gamma11, kappa2, kappa3]
    g = np.einsum("k,ki,kj->ij", (a_hat - b_hat**2 / c_hat) * ds, phi, phi)
    b = np.einsum("k,ki->i", b_hat / c_hat * ds, phi)
    compliance_loop = float(np.sum(ds / c_hat))
    stiffness = np.zeros((4, 4))
    e = [0, 2, 3]
    stiffness[np.ix_(e, e)] = g + np.outer(b, b) / compliance_loop
    stiffness[1, e] = stiffness[e, 1] = -2.0 * area * b / compliance_loop
    stiffness[1, 1] = 4.0 * area**2 / compliance_loop
    return ThinWalledStiffness(stiffness=stiffness, enclosed_area=float(area), midline_length=float(length))
