"""ShellMesh validation, element frames, the planform ply-angle rule, loads, ply stresses and the gmsh reader.

These check the API contract of fem3d.shells (docs/conventions.md conventions) against quantities computed by
hand: frame definitions, resultants of consistent loads (total force = integral of the traction; exact
for linear fields), CLT ply stresses (Jones, *Mechanics of Composite Materials*, 1999, Eq. 2.84 and the
stress rotation Eq. 2.76), and physical groups of a gmsh mesh. Tolerances are round-off: a few
roundings of a unit vector or a product (16 eps), sums over the n cells or nodes (4 n eps of the
total), and for the stretched strip the solve's `round_off.solve_tolerance` (100 cond(K) eps).
"""

from __future__ import annotations

import numpy as np
import pytest

from fem3d.shells import (
    DrillingStiffness,
    ShellMesh,
    assemble_shell_stiffness,
    cell_normals,
    element_frames,
    ply_stresses,
    read_shell_mesh,
    recover_strains,
    shell_edge_load,
    shell_gravity_load,
    shell_laminate_stiffness,
    shell_ply_angles,
    shell_pressure_load,
    shell_traction_load,
    solve_static,
)
from fem3d.shells.problems import CellShape, structured_mesh
from foiltools.errors import InputError
from hydrofoil.case import load_case
from hydrofoil.laminates import AngleReference, Laminate, Ply, planform_fibre_direction
from hydrofoil.materials import isotropic_material
from round_off import EPS, solve_tolerance

SQUARE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])


@pytest.mark.parametrize(
    "nodes,cells,field",
    [
        (SQUARE, [[0, 1, 4]], "mesh.cells"),  # index out of range
        (SQUARE, [[0, 1, 1]], "mesh.cells"),  # repeated node
        (np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]), [[0, 1, 2]], "mesh.cells"),  # zero area
        (SQUARE, [[0, 2, 1, 3]], "mesh.cells"),  # bow-tie quadrilateral
        (np.array([[0.0, 0], [1, 0], [0, 1]]), [[0, 1, 2]], "mesh.nodes"),  # 2D coordinates
        (np.array([[np.nan, 0, 0], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]], "mesh.nodes"),
    ],
)
def test_shell_mesh_rejects_bad_input(nodes: np.ndarray, cells: list, field: str) -> None:
    """Bad meshes raise InputError naming the field."""
    with pytest.raises(InputError) as error:
        ShellMesh(nodes, np.asarray(cells))
    assert error.value.field == field


def test_shell_mesh_is_frozen() -> None:
    mesh = ShellMesh(SQUARE, np.array([[0, 1, 2, 3]]))
    with pytest.raises(ValueError):
        mesh.nodes[0, 0] = 1.0
    assert mesh.n_dofs == 24 and mesh.cell_dofs().shape == (1, 24)


def test_element_frames_definition() -> None:
    """e3 by the right-hand rule of the node order, e1 = hint projected, e2 = e3 x e1; fallback when parallel.
    Unit vectors from a few products and a normalisation: 16 eps."""
    tilted = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.3], [0.0, 1.0, 0.1]])
    mesh = ShellMesh(np.vstack([tilted, tilted + np.array([0.0, 0.0, 5.0])]), np.array([[0, 1, 2], [3, 5, 4]]))
    frames = element_frames(mesh, axis_hint=(0.0, 1.0, 0.0))
    normal = np.cross(tilted[1] - tilted[0], tilted[2] - tilted[0])
    normal /= np.linalg.norm(normal)
    unit = 16 * EPS
    assert np.allclose(frames[0, 2], normal, rtol=0, atol=unit)
    assert np.allclose(frames[1, 2], -normal, rtol=0, atol=unit)
    for frame in frames:
        assert np.allclose(frame @ frame.T, np.eye(3), rtol=0, atol=unit)
        assert np.isclose(np.linalg.det(frame), 1.0, rtol=0, atol=unit)
        assert np.allclose(frame[1], np.cross(frame[2], frame[0]), rtol=0, atol=unit)
        hint = np.array([0.0, 1.0, 0.0]) - frame[2] @ [0.0, 1.0, 0.0] * frame[2]
        assert np.allclose(frame[0], hint / np.linalg.norm(hint), rtol=0, atol=unit)
    # A hint normal to the cell falls back to the projection of global x.
    flat = ShellMesh(SQUARE, np.array([[0, 1, 2]]))
    assert np.allclose(element_frames(flat, axis_hint=(0.0, 0.0, 1.0))[0], np.eye(3), rtol=0, atol=unit)


def test_planform_rule_same_fibre_on_upper_and_lower_skin() -> None:
    """Planform angles give the same global fibre direction on cells with opposite normals (CAS lay-up);
    contour angles are taken as they are in each cell frame."""
    upper = SQUARE + np.array([0.0, 0.0, 0.1])
    lower = SQUARE - np.array([0.0, 0.0, 0.1])
    mesh = ShellMesh(np.vstack([upper, lower]), np.array([[0, 1, 2], [4, 6, 5]]))  # normals +z, -z
    frames = element_frames(mesh)
    laminate = load_case("ifremer-naca0015").laminates["skin"]
    angles = shell_ply_angles(laminate, frames, AngleReference.PLANFORM)
    for cell in range(2):
        for ply, planform in enumerate(laminate.angles_deg):
            a = np.deg2rad(angles[cell, ply])
            fibre = np.cos(a) * frames[cell, 0] + np.sin(a) * frames[cell, 1]
            assert np.allclose(fibre, planform_fibre_direction(planform))
    assert np.allclose(angles[0], [0.0, -30.0]) and np.allclose(angles[1], [0.0, 30.0])
    contour = shell_ply_angles(laminate, frames, AngleReference.CONTOUR)
    assert np.allclose(contour, laminate.angles_deg)
    stiffness = shell_laminate_stiffness(laminate, frames, reference_offset=-0.5 * laminate.thickness)
    assert stiffness.a.shape == (2, 3, 3) and stiffness.reference_offset == -0.5 * laminate.thickness


@pytest.mark.parametrize("shape", list(CellShape), ids=lambda s: s.value)
def test_consistent_loads_resultants(shape: CellShape) -> None:
    """Pressure, traction and gravity loads sum to the integrals of the applied fields.

    A warped, curved patch: the total force of a uniform pressure is -p sum(A_c e3_c); a linear nodal
    pressure p = x integrates exactly with the linear interpolation (force and its moment about the
    origin on a flat plate); gravity gives m g. Sums over the n nodes: 4 n eps of the total (a few
    roundings per term).
    """
    mesh, _ = structured_mesh(5, 4, lambda s, t: np.column_stack([s, 0.8 * t, 0.2 * s * t]), shape)
    areas, normals = mesh.cell_areas(), cell_normals(mesh)
    sums = 4 * mesh.n_nodes * EPS
    load = shell_pressure_load(mesh, np.full(mesh.n_cells, 2.0)).reshape(-1, 6)
    pressure_force = -2.0 * (areas[:, None] * normals).sum(axis=0)
    assert np.allclose(load[:, :3].sum(axis=0), pressure_force, rtol=0, atol=sums * np.abs(pressure_force).max())
    gravity = shell_gravity_load(mesh, np.full(mesh.n_cells, 3.0), (0.0, 0.0, -9.81)).reshape(-1, 6)
    weight = 9.81 * 3.0 * areas.sum()
    assert np.allclose(gravity[:, :3].sum(axis=0), [0.0, 0.0, -weight], rtol=0, atol=sums * weight)
    traction = shell_traction_load(mesh, np.tile([1.0, -2.0, 0.5], (mesh.n_nodes, 1))).reshape(-1, 6)
    total = np.array([1.0, -2.0, 0.5]) * areas.sum()
    assert np.allclose(traction[:, :3].sum(axis=0), total, rtol=0, atol=sums * np.abs(total).max())

    plate, _ = structured_mesh(4, 3, lambda s, t: np.column_stack([2.0 * s, t, 0 * s]), shape)
    x = plate.nodes[:, 0]
    nodal = shell_pressure_load(plate, x).reshape(-1, 6)  # p = x on [0, 2] x [0, 1]
    plate_sums = 4 * plate.n_nodes * EPS
    assert np.isclose(nodal[:, 2].sum(), -2.0, rtol=plate_sums, atol=0)  # -int x dA
    # -int x^2 dA (exact: linear p, linear N)
    assert np.isclose((nodal[:, 2] * x).sum(), -8.0 / 3.0, rtol=plate_sums, atol=0)


def test_ply_stresses_single_ply_by_hand() -> None:
    """A 30 deg ply stretched along e1: sigma = Qbar eps and the stress rotated into the fibre axes
    (the same products in another order: 16 eps)."""
    glass = load_case("ifremer-naca0015").materials["ud-glass"]
    laminate = Laminate((Ply(glass, 1e-3, 30.0),))
    eps = np.array([[1e-3, 0.0, 0.0]])
    result = ply_stresses(laminate, [[30.0]], eps, np.zeros((1, 3)))
    q = glass.reduced_stiffness()
    c, s = np.cos(np.deg2rad(30.0)), np.sin(np.deg2rad(30.0))
    strain_12 = np.array([c * c * 1e-3, s * s * 1e-3, -2 * c * s * 1e-3])  # [eps1, eps2, gamma12]
    sigma_12 = q @ strain_12
    unit = 16 * EPS
    assert np.allclose(result.strains_material_axes[0, 0, 0], strain_12, rtol=0, atol=unit * 1e-3)
    assert np.allclose(result.material_axes[0, 0, 0], sigma_12, rtol=0, atol=unit * np.abs(sigma_12).max())
    # Rotated back to the cell frame: sigma_x = c^2 s1 + s^2 s2 - 2 c s t12.
    sigma_x = c * c * sigma_12[0] + s * s * sigma_12[1] - 2 * c * s * sigma_12[2]
    assert np.isclose(result.cell_frame[0, 0, 0, 0], sigma_x, rtol=0, atol=unit * np.abs(sigma_12).max())
    assert np.allclose(result.z[0], [0.5e-3, -0.5e-3], rtol=0, atol=unit * 1e-3)


@pytest.mark.parametrize("shape", list(CellShape), ids=lambda s: s.value)
def test_recovered_strains_and_ply_stresses_of_a_stretched_strip(shape: CellShape) -> None:
    """An isotropic strip pulled along e1 by N = 1 kN/m (root free to contract): eps11 = N / (E t),
    eps22 = -nu eps11, no curvature, and a uniform ply stress sigma11 = N / t (the element is exact for
    this field: round-off of the solve, 100 cond(K) eps)."""
    steel = isotropic_material("steel", 200e9, 0.3, 7800.0)
    laminate = Laminate((Ply(steel, 2e-3, 0.0),))
    mesh, parameters = structured_mesh(6, 2, lambda s, t: np.column_stack([0.1 * (0.5 - t), 0.6 * s, 0 * s]), shape)
    frames = element_frames(mesh)
    matrix = assemble_shell_stiffness(mesh, shell_laminate_stiffness(laminate, frames), frames)
    s = parameters[:, 0]
    tip, root = np.flatnonzero(np.isclose(s, 1.0)), np.flatnonzero(np.isclose(s, 0.0))
    tip = tip[np.argsort(mesh.nodes[tip, 0])]
    load = shell_edge_load(mesh, np.column_stack([tip[:-1], tip[1:]]), (0.0, 1000.0, 0.0))
    assert np.isclose(load.reshape(-1, 6)[:, 1].sum(), 1000.0 * 0.1, rtol=4 * len(tip) * EPS, atol=0)
    center = root[np.argmin(np.abs(mesh.nodes[root, 0]))]
    out_of_plane = (6 * np.arange(mesh.n_nodes)[:, None] + np.array([2, 3, 4])).ravel()
    # The root holds u_y and the drilling rotation (the exact field has none; the reactions then include
    # the drilling moments of the consistent edge load), and one node across.
    fixed = np.concatenate([6 * root + 1, 6 * root + 5, [6 * center], out_of_plane])
    u = solve_static(matrix, load, fixed)
    tolerance = solve_tolerance(matrix, fixed)
    strains = recover_strains(mesh, frames, u)
    eps = 1000.0 / (200e9 * 2e-3)
    assert np.allclose(strains.membrane, [eps, -0.3 * eps, 0.0], rtol=0, atol=tolerance * eps)
    stresses = ply_stresses(laminate, shell_ply_angles(laminate, frames), strains.membrane, strains.curvature)
    assert np.allclose(stresses.cell_frame[..., 0], 1000.0 / 2e-3, rtol=tolerance, atol=0)


def test_drilling_factor_must_be_positive() -> None:
    with pytest.raises(InputError):
        DrillingStiffness(0.0)


def test_read_shell_mesh_gmsh_physical_groups(tmp_path) -> None:
    """A gmsh rectangle with a physical surface and a physical root curve, read back through meshio."""
    gmsh = pytest.importorskip("gmsh")
    path = tmp_path / "plate.msh"
    gmsh.initialize(interruptible=False)  # keep pytest's Ctrl-C handler
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("plate")
        surface = gmsh.model.occ.addRectangle(0.0, 0.0, 0.0, 1.0, 0.2)
        gmsh.model.occ.synchronize()
        curves = [tag for _, tag in gmsh.model.getBoundary([(2, surface)], oriented=False)]
        root = [c for c in curves if abs(gmsh.model.occ.getCenterOfMass(1, c)[0]) < 0.25]  # x = 0, not 0.5 or 1
        gmsh.model.addPhysicalGroup(2, [surface], name="skin")
        gmsh.model.addPhysicalGroup(1, root, name="root")
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.1)
        gmsh.model.mesh.generate(2)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    result = read_shell_mesh(path)
    mesh = result.mesh
    assert mesh.nodes_per_cell == 3 and mesh.n_cells > 10
    assert np.isclose(mesh.cell_areas().sum(), 0.2, rtol=4 * mesh.n_cells * EPS, atol=0)  # a sum of n cells
    assert set(result.cell_groups) == {"skin"} and len(result.cell_groups["skin"]) == mesh.n_cells
    root_nodes = result.node_groups["root"]
    assert len(root_nodes) >= 2 and np.allclose(mesh.nodes[root_nodes, 0], 0.0, rtol=0, atol=16 * EPS)
    assert len(result.node_ids) == mesh.n_nodes
    with pytest.raises(InputError):
        read_shell_mesh(tmp_path / "missing.msh")
