"""Skin strains per ply and ParaView (VTU) output of the 3D model.

Ply strains are the laminate strains eps(z) = eps0 + z kappa at each ply's mid-thickness (z from the
shell reference surface, the laminate's outer face), rotated into the ply's material axes (fibre,
transverse, in-plane shear; engineering shear), at each laminated skin face's centroid. The membrane
skin has no curvature (kappa = 0).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fem3d.model import FoilModel, FoilResponse
from fem3d.settings import SkinModel
from foiltools.arrays import FloatArray
from foiltools.files import atomic_path

__all__ = ["ply_strains", "skin_strains", "write_vtu"]


def skin_strains(model: FoilModel, response: FoilResponse) -> tuple[FloatArray, FloatArray]:
    """Reference-surface strains and curvatures (k, 3) of every wetted face in its frame.

    Faces without laminate get zeros.
    """
    skin = model.skin
    laminated = skin.region >= 0
    membrane = np.zeros((len(skin.faces), 3))
    curvature = np.zeros((len(skin.faces), 3))
    if model.skin_model is SkinModel.SHELL:
        from fem3d import shells

        shell_points, cells = np.unique(skin.faces[laminated], return_inverse=True)
        shell_mesh = shells.ShellMesh(skin.points[shell_points], cells.reshape(-1, 3))
        dofs = np.column_stack([response.skin_displacements[shell_points], response.skin_rotations[shell_points]])
        strains = shells.recover_strains(shell_mesh, skin.frames[laminated], dofs.ravel())
        membrane[laminated] = strains.membrane
        curvature[laminated] = strains.curvature
        return membrane, curvature
    # constant-strain triangle membrane strains from the translations
    p = skin.points[skin.faces]
    u = response.skin_displacements[skin.faces]
    e1, e2 = skin.frames[:, 0], skin.frames[:, 1]
    rel = p - p[:, :1]
    x = np.einsum("kaj,kj->ka", rel, e1)
    y = np.einsum("kaj,kj->ka", rel, e2)
    area2 = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    b, c = [1, 2, 0], [2, 0, 1]
    dndx = (y[:, b] - y[:, c]) / area2[:, None]
    dndy = (x[:, c] - x[:, b]) / area2[:, None]
    u1 = np.einsum("kaj,kj->ka", u, e1)
    u2 = np.einsum("kaj,kj->ka", u, e2)
    membrane[:, 0] = np.sum(dndx * u1, axis=1)
    membrane[:, 1] = np.sum(dndy * u2, axis=1)
    membrane[:, 2] = np.sum(dndy * u1 + dndx * u2, axis=1)
    membrane[~laminated] = 0.0
    return membrane, curvature


def ply_strains(model: FoilModel, response: FoilResponse) -> FloatArray:
    """Strains (k, n_plies_max, 3) of each ply in its material axes at mid-ply, per wetted face.

    Order [eps_fibre, eps_transverse, gamma_12]; NaN where a face has fewer plies or no laminate.
    """
    skin = model.skin
    membrane, curvature = skin_strains(model, response)
    n_plies = max(len(lam.plies) for lam in skin.laminates)
    out = np.full((len(skin.faces), n_plies, 3), np.nan)
    for index, (laminate, angles) in enumerate(zip(skin.laminates, skin.local_angles(), strict=True)):
        rows = np.flatnonzero(skin.region == index)
        if not len(rows):
            continue
        z = laminate.interfaces() - 0.5 * laminate.thickness  # from the reference (outer) face
        z_mid = 0.5 * (z[:-1] + z[1:])
        for k in range(len(laminate.plies)):
            strain = membrane[rows] + z_mid[k] * curvature[rows]
            theta = np.deg2rad(angles[:, k])
            c, s = np.cos(theta), np.sin(theta)
            e11, e22, g12 = strain[:, 0], strain[:, 1], strain[:, 2]
            out[rows, k, 0] = c * c * e11 + s * s * e22 + c * s * g12
            out[rows, k, 1] = s * s * e11 + c * c * e22 - c * s * g12
            out[rows, k, 2] = 2.0 * c * s * (e22 - e11) + (c * c - s * s) * g12
    return out


def write_vtu(path: str | Path, model: FoilModel, response: FoilResponse) -> Path:
    """Write the foam tetrahedra and the skin triangles with displacements and ply strains (atomic).

    Point data: ``displacement`` (m). Cell data on the skin triangles: ``ply{k}_strain`` (fibre,
    transverse, shear) per ply and ``skin_rotation`` (rad, mean of the face's nodes); zeros on the
    tetrahedra.
    """
    import meshio

    mesh, skin = model.mesh, model.skin
    if model.skin_nodes is not None:
        points = mesh.nodes
        displacement = response.node_displacements
        triangles = model.skin_nodes[skin.faces]
    else:
        points = np.vstack([mesh.nodes, skin.points])
        displacement = np.vstack([response.node_displacements, response.skin_displacements])
        triangles = mesh.n_nodes + skin.faces
    strains = np.nan_to_num(ply_strains(model, response))
    rotation = response.skin_rotations[skin.faces].mean(axis=1)
    n_tets = len(mesh.tetrahedra)
    cell_data = {f"ply{k}_strain": [np.zeros((n_tets, 3)), strains[:, k]] for k in range(strains.shape[1])}
    cell_data["skin_rotation"] = [np.zeros((n_tets, 3)), rotation]
    cell_data["skin_region"] = [np.full(n_tets, -1.0), skin.region.astype(float)]
    vtu = meshio.Mesh(
        points,
        [("tetra", mesh.tetrahedra), ("triangle", triangles)],
        point_data={"displacement": displacement},
        cell_data=cell_data,
    )
    target = Path(path)
    with atomic_path(target) as temporary:
        meshio.write(temporary, vtu, file_format="vtu")
    return target
