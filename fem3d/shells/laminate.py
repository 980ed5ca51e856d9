"""Laminate stiffness of shell cells: ply angles in each cell's frame, ABD per cell, ply stresses.

The CLT itself is `hydrofoil.laminates`; this module only maps the ply angles onto the cells.

- ``AngleReference.PLANFORM`` (docs/conventions.md): a ply angle is a rotation about global +z from the span
  axis +y; the fibre direction ``(-sin a, cos a, 0)`` is projected on each cell and its angle is measured
  from the cell's e1 toward e2 (`hydrofoil.laminates.local_ply_angles` with axis 1 = e1, normal = e3).
  A fibre then has the same direction on the upper and lower skins of a foil.
- ``AngleReference.CONTOUR``: the angle is taken as is in every cell's own frame (from e1 toward e2).

In both cases the laminate's thickness coordinate z runs along the cell normal e3, outer ply first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.laminates import (
    AngleReference,
    Laminate,
    LaminateStiffness,
    laminate_stiffness,
    local_ply_angles,
    transformed_reduced_stiffness,
)

__all__ = ["PlyStresses", "ply_stresses", "shell_laminate_stiffness", "shell_ply_angles"]


def _check_frames(frames: ArrayLike) -> FloatArray:
    frames = np.asarray(frames, dtype=float)
    if frames.ndim != 3 or frames.shape[1:] != (3, 3):
        raise InputError("frames", f"expected (m, 3, 3) cell frames (rows e1, e2, e3), got shape {frames.shape}")
    return frames


def shell_ply_angles(
    laminate: Laminate, frames: ArrayLike, angle_reference: AngleReference = AngleReference.PLANFORM
) -> FloatArray:
    """Ply angles in each cell's frame (m, n_plies), deg, from e1 toward e2.

    Parameters
    ----------
    laminate
        The stack (outermost ply first) with its ply angles as defined by ``angle_reference``.
    frames : (m, 3, 3)
        Cell frames, rows e1, e2, e3 (`element_frames`).
    angle_reference
        PLANFORM (fibre = +y rotated about +z, projected on the cell) or CONTOUR (angle from e1).
    """
    frames = _check_frames(frames)
    if angle_reference is AngleReference.PLANFORM:
        return local_ply_angles(laminate.angles_deg, frames[:, 0], frames[:, 2])
    if angle_reference is AngleReference.CONTOUR:
        return np.broadcast_to(laminate.angles_deg, (len(frames), len(laminate.plies))).copy()
    raise InputError("angle_reference", f"expected an AngleReference, got {angle_reference!r}")


def shell_laminate_stiffness(
    laminate: Laminate,
    frames: ArrayLike,
    angle_reference: AngleReference = AngleReference.PLANFORM,
    reference_offset: float = 0.0,
) -> LaminateStiffness:
    """A, B, D and H of the laminate in each cell's frame, batched: arrays (m, 3, 3) and (m, 2, 2).

    Parameters
    ----------
    laminate
        The stack, outermost ply first (the outer ply lies on the +e3 side of the cell).
    frames : (m, 3, 3)
        Cell frames, rows e1, e2, e3 (`element_frames`).
    angle_reference
        How the laminate's ply angles are referenced (module docstring).
    reference_offset
        z of the reference surface (the surface through the mesh nodes) above the laminate mid-plane,
        m, positive along e3; ``-laminate.thickness / 2`` puts the nodes on the inner face (against a
        foam core). As in `hydrofoil.laminates.laminate_stiffness`: B' = B - z0 A, D' = D - 2 z0 B + z0^2 A.
    """
    angles = shell_ply_angles(laminate, frames, angle_reference)
    return laminate_stiffness(laminate, angles, reference_offset=reference_offset)


@dataclass(frozen=True)
class PlyStresses:
    """Plane stresses at the top and bottom face of every ply of every cell (cell centroid).

    Attributes
    ----------
    z : (n_plies, 2)
        Thickness coordinate of the top (outer) and bottom face of each ply above the reference
        surface, m, along e3.
    cell_frame : (m, n_plies, 2, 3)
        [sigma_11, sigma_22, sigma_12] in the cell frame (e1, e2), Pa.
    material_axes : (m, n_plies, 2, 3)
        [sigma_1, sigma_2, tau_12] along the fibre and across it, Pa.
    strains_material_axes : (m, n_plies, 2, 3)
        [eps_1, eps_2, gamma_12] along the fibre and across it (engineering shear).
    """

    z: FloatArray
    cell_frame: FloatArray
    material_axes: FloatArray
    strains_material_axes: FloatArray


def _rotate_to_material(values: FloatArray, angles_deg: FloatArray, engineering_shear: bool) -> FloatArray:
    theta = np.deg2rad(angles_deg)[..., None]
    c, s = np.cos(theta), np.sin(theta)
    xx, yy, xy = values[..., 0], values[..., 1], values[..., 2]
    if engineering_shear:
        xy = 0.5 * xy
    one = c[..., 0] ** 2 * xx + s[..., 0] ** 2 * yy + 2 * c[..., 0] * s[..., 0] * xy
    two = s[..., 0] ** 2 * xx + c[..., 0] ** 2 * yy - 2 * c[..., 0] * s[..., 0] * xy
    shear = -c[..., 0] * s[..., 0] * xx + c[..., 0] * s[..., 0] * yy + (c[..., 0] ** 2 - s[..., 0] ** 2) * xy
    if engineering_shear:
        shear = 2.0 * shear
    return np.stack([one, two, shear], axis=-1)


def ply_stresses(
    laminate: Laminate,
    angles_deg: ArrayLike,
    membrane_strains: ArrayLike,
    curvatures: ArrayLike,
    reference_offset: float = 0.0,
) -> PlyStresses:
    """Ply stresses from the reference-surface strains and curvatures of each cell (CLT).

    Parameters
    ----------
    laminate
        The stack, outermost ply first.
    angles_deg : (m, n_plies)
        Ply angles in each cell frame (`shell_ply_angles`), deg.
    membrane_strains : (m, 3)
        [eps_11, eps_22, gamma_12] of the reference surface in the cell frame (`recover_strains`).
    curvatures : (m, 3)
        [kappa_11, kappa_22, kappa_12] in the cell frame, 1/m (eps(z) = eps0 + z kappa).
    reference_offset
        z of the reference surface above the mid-plane, m, as used for the stiffness.
    """
    angles = np.atleast_2d(np.asarray(angles_deg, dtype=float))
    eps0 = np.atleast_2d(np.asarray(membrane_strains, dtype=float))
    kappa = np.atleast_2d(np.asarray(curvatures, dtype=float))
    if angles.shape[-1] != len(laminate.plies) or eps0.shape[-1] != 3 or kappa.shape != eps0.shape:
        raise InputError(
            "ply_stresses",
            f"expected angles (m, {len(laminate.plies)}), strains and curvatures (m, 3); got "
            f"{angles.shape}, {eps0.shape}, {kappa.shape}",
        )
    z = laminate.interfaces() - reference_offset
    z_faces = np.stack([z[:-1], z[1:]], axis=1)  # (n_plies, 2): top, bottom
    strains = eps0[:, None, None, :] + z_faces[None, :, :, None] * kappa[:, None, None, :]
    stresses = np.empty_like(strains)
    for k, ply in enumerate(laminate.plies):
        q_bar = transformed_reduced_stiffness(ply.material.reduced_stiffness(), angles[:, k])  # (m, 3, 3)
        stresses[:, k] = np.einsum("mij,mfj->mfi", q_bar, strains[:, k])
    angles_b = np.broadcast_to(angles[:, :, None], strains.shape[:-1])
    return PlyStresses(
        z=z_faces,
        cell_frame=stresses,
        material_axes=_rotate_to_material(stresses, angles_b, engineering_shear=False),
        strains_material_axes=_rotate_to_material(strains, angles_b, engineering_shear=True),
    )
