"""The skin surface: its triangles, laminate regions, material frames and the membrane-only skin model.

Frames (one per triangle, rows e1, e2, e3): e3 is the outward normal (the right-hand normal of the
cell's node order), e1 the span axis +y projected on the triangle, e2 = e3 x e1. On the tip cap,
whose normal is the span axis, e1 is the chord axis +x projected instead and the ply angles are taken
as given about the outward normal (a planform angle has no meaning there: a 0 deg fibre is normal to
the cap).

The skin geometry is the case's outer contour; the laminate's material lies inward of it (plies
listed from the outer surface inward), so the shell reference surface is the laminate's outer face,
``reference_offset = +t/2`` above the mid-plane. The foam fills the outer contour, so it overlaps the
skin's own thickness (about 1/1000 of the skin's membrane stiffness; its mass is removed by
`foam_density_correction`).

The membrane skin (constant-strain triangles with the laminate's A matrix on the foam's boundary
triangles, sharing the foam's nodes, no extra DOFs) is the cross-check of the shell skin: it leaves out
the skin's bending stiffness D and its coupling B (about 1e-4 of the sandwich bending stiffness here).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from fem3d.mesh import FoilMesh
from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError
from hydrofoil import AngleReference, Case, Laminate, LaminateStiffness, laminate_stiffness, local_ply_angles

__all__ = [
    "SkinSurface",
    "face_areas_and_normals",
    "foam_density_correction",
    "membrane_stiffness",
    "skin_frames",
    "skin_stiffness_matrices",
    "skin_surface",
]


_SPAN = np.array([0.0, 1.0, 0.0])
_CHORD = np.array([1.0, 0.0, 0.0])


@dataclass(frozen=True)
class SkinSurface:
    """The skin's triangles on a set of points.

    Attributes
    ----------
    points : (n, 3)
        Skin node coordinates, m (for the shared-node design, the foam's nodes).
    faces : (k, 3)
        Triangles (indices into ``points``), outward node order.
    region : (k,)
        Index of the case's skin region (laminate) of each face, -1 for a bare (foam) face.
    on_tip : (k,)
        True for the tip-cap faces.
    frames : (k, 3, 3)
        Material frames, rows e1, e2, e3.
    laminates
        The laminate of each region.
    angle_reference
        How the case gives its ply angles.
    """

    points: FloatArray
    faces: IntArray
    region: IntArray
    on_tip: NDArray[np.bool_]
    frames: FloatArray
    laminates: tuple[Laminate, ...]
    angle_reference: AngleReference

    @property
    def thickness(self) -> FloatArray:
        """Laminate thickness of each face (k,), m (0 on faces without laminate, region -1)."""
        values = np.array([lam.thickness for lam in self.laminates])
        return np.where(self.region >= 0, values[np.maximum(self.region, 0)], 0.0)

    @property
    def areal_mass(self) -> FloatArray:
        """Mass per area of each face (k,), kg/m^2 (0 on faces without laminate)."""
        values = np.array([lam.areal_mass for lam in self.laminates])
        return np.where(self.region >= 0, values[np.maximum(self.region, 0)], 0.0)

    def areas(self) -> FloatArray:
        """Face areas (k,), m^2."""
        return face_areas_and_normals(self.points, self.faces)[0]

    def local_angles(self) -> list[FloatArray]:
        """Laminate-frame ply angles per region: a list of (k_region, n_plies) arrays, deg."""
        out = []
        for index, laminate in enumerate(self.laminates):
            rows = self.region == index
            angles = np.tile(laminate.angles_deg, (int(rows.sum()), 1))
            if self.angle_reference is AngleReference.PLANFORM:
                lateral = ~self.on_tip[rows]
                frames = self.frames[rows][lateral]
                if len(frames):
                    angles[lateral] = local_ply_angles(laminate.angles_deg, frames[:, 0], frames[:, 2])
            out.append(angles)
        return out


def face_areas_and_normals(points: FloatArray, faces: IntArray) -> tuple[FloatArray, FloatArray]:
    """Areas (k,) in m^2 and unit right-hand normals (k, 3) of triangles."""
    p = points[faces]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    twice = np.linalg.norm(cross, axis=1)
    return 0.5 * twice, cross / twice[:, None]


def skin_frames(points: FloatArray, faces: IntArray) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Material frames (k, 3, 3) (rows e1, e2, e3) and the tip-cap flag (k,) of outward triangles."""
    _, normal = face_areas_and_normals(points, faces)
    on_tip = np.abs(normal[:, 1]) > 0.9
    hint = np.where(on_tip[:, None], _CHORD, _SPAN)
    e1 = hint - np.sum(hint * normal, axis=1, keepdims=True) * normal
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(normal, e1)
    return np.stack([e1, e2, normal], axis=1), on_tip


def _section_positions(case: Case, points: FloatArray) -> tuple[FloatArray, NDArray[np.bool_], FloatArray]:
    """x/c, upper-surface flag and arc fraction of the nearest contour point of each 3D point."""
    foil = case.foil
    profile = case.profile(0.0, 400)
    contour = profile.points / profile.chord  # unit chord, root orientation
    upper = np.arange(len(contour)) < profile.leading_edge_index
    lengths = np.linalg.norm(np.roll(contour, -1, axis=0) - contour, axis=1)
    arc = np.concatenate([[0.0], np.cumsum(lengths)[:-1]]) / lengths.sum()
    y = points[:, 1]
    chord = np.asarray(foil.chord_at(y))
    twist = np.deg2rad(np.asarray(foil.twist_at(y)))
    # undo section_to_global: x_rel' = c x_rel + s z, z' = -s x_rel + c z about the mid-chord
    xr = points[:, 0] - 0.5 * foil.chord
    zr = points[:, 2]
    cos, sin = np.cos(twist), np.sin(twist)
    x_rel = cos * xr - sin * zr
    z_sec = sin * xr + cos * zr
    unit = np.column_stack([(x_rel + 0.5 * chord) / chord, z_sec / chord])
    _, nearest = cKDTree(contour).query(unit)
    x_min = contour[:, 0].min()
    return contour[nearest, 0] - x_min, upper[nearest], arc[nearest]


def skin_surface(case: Case, points: FloatArray, faces: IntArray) -> SkinSurface:
    """The skin of a case on given outward triangles (laminate regions and frames per face)."""
    frames, on_tip = skin_frames(points, faces)
    centroids = points[faces].mean(axis=1)
    x_over_c, on_upper, arc = _section_positions(case, centroids)
    region = case.skin.region_indices(x_over_c, on_upper, arc)
    if np.any(region < 0):
        raise InputError("skin.regions", "some skin faces are covered by no skin region")
    return SkinSurface(
        points=np.asarray(points, dtype=float),
        faces=np.asarray(faces, dtype=np.int64),
        region=region,
        on_tip=on_tip,
        frames=frames,
        laminates=tuple(r.laminate for r in case.skin.regions),
        angle_reference=case.skin.angle_reference,
    )


def skin_stiffness_matrices(skin: SkinSurface) -> LaminateStiffness:
    """CLT A, B, D, H of every face (k, ...) about the laminate's outer face (the skin geometry)."""
    k = len(skin.faces)
    a, b, d, h = np.zeros((k, 3, 3)), np.zeros((k, 3, 3)), np.zeros((k, 3, 3)), np.zeros((k, 2, 2))
    offsets = set()
    for index, (laminate, angles) in enumerate(zip(skin.laminates, skin.local_angles(), strict=True)):
        rows = skin.region == index
        if not rows.any():
            continue
        offset = 0.5 * laminate.thickness
        offsets.add(offset)
        stiffness = laminate_stiffness(laminate, angles, reference_offset=offset)
        a[rows], b[rows], d[rows], h[rows] = stiffness.a, stiffness.b, stiffness.d, stiffness.h
    return LaminateStiffness(a=a, b=b, d=d, h=h, reference_offset=max(offsets) if offsets else 0.0)


def membrane_stiffness(skin: SkinSurface, membrane: FloatArray, n_points: int | None = None) -> sp.csr_matrix:
    """Stiffness (3 n, 3 n) of constant-strain membrane triangles with extensional stiffness A.

    Parameters
    ----------
    skin
        The skin triangles and frames (strains in the frame axes e1, e2: order [11, 22, 12]).
    membrane : (k, 3, 3)
        A matrix of each face, N/m.
    n_points
        Number of points of the global numbering (translations 3 i + [0, 1, 2]); default all points.
    """
    points, faces, frames = skin.points, skin.faces, skin.frames
    n = len(points) if n_points is None else n_points
    area, _ = face_areas_and_normals(points, faces)
    p = points[faces]  # (k, 3, 3)
    e1, e2 = frames[:, 0], frames[:, 1]
    rel = p - p[:, :1]
    x = np.einsum("kaj,kj->ka", rel, e1)
    y = np.einsum("kaj,kj->ka", rel, e2)
    # CST shape-function gradients: dN/dx = (y_b - y_c) / 2A, dN/dy = (x_c - x_b) / 2A (cyclic a, b, c)
    b_idx, c_idx = [1, 2, 0], [2, 0, 1]
    dndx = (y[:, b_idx] - y[:, c_idx]) / (2.0 * area[:, None])
    dndy = (x[:, c_idx] - x[:, b_idx]) / (2.0 * area[:, None])
    # strain = B u with u the 9 global translations: eps11 = dN/dx e1.u, eps22 = dN/dy e2.u,
    # gamma12 = dN/dy e1.u + dN/dx e2.u
    bmat: FloatArray = np.zeros((len(faces), 3, 3, 3))  # reshaped to (n, 3, 9) below
    bmat[:, 0] = dndx[:, :, None] * e1[:, None, :]
    bmat[:, 1] = dndy[:, :, None] * e2[:, None, :]
    bmat[:, 2] = dndy[:, :, None] * e1[:, None, :] + dndx[:, :, None] * e2[:, None, :]
    bmat = bmat.reshape(len(faces), 3, 9)
    element = np.einsum("kia,kij,kjb,k->kab", bmat, membrane, bmat, area, optimize=True)
    dofs = (3 * faces[:, :, None] + np.arange(3)).reshape(len(faces), 9)
    rows = np.repeat(dofs, 9, axis=1).ravel()
    cols = np.tile(dofs, (1, 9)).ravel()
    return sp.coo_matrix((element.ravel(), (rows, cols)), shape=(3 * n, 3 * n)).tocsr()


def foam_density_correction(case: Case, mesh: FoilMesh, skin: SkinSurface) -> float:
    """Factor on the core density that removes the foam overlapping the skin's thickness.

    The foam fills the outer contour; its true volume is the meshed volume minus the skin's
    (area x thickness of the lateral faces and the tip cap).
    """
    skin_volume = float(np.sum(skin.areas() * skin.thickness))
    return max(0.0, 1.0 - skin_volume / mesh.volume)
