"""Transfers between the fluid and structural meshes: RBF displacements, IDW pressure, cut faces.

References and tolerances
-------------------------
* RBF with a linear polynomial reproduces every affine field exactly (Beckert & Wendland 2001), and a
  rigid motion, however large the rotation, is affine: the error is round-off (1e-10 allows for the
  conditioning of the local systems, whose own round-off is about 1e-15: measured 3e-15 for the
  thin-plate spline, 1.1e-14 for Wendland C2, 2e-15 for the global interpolants).
* The local thin-plate-spline weights are the same interpolant as SciPy's ``RBFInterpolator(neighbors=k,
  kernel="thin_plate_spline", degree=1)`` (the reference implementation); they agree to round-off
  (1e-10 for the local systems' conditioning, as above; measured 2e-14).
* Wendland C2: phi(r) = (1 - r/R)^4 (4 r/R + 1) (Wendland 1995; preCICE BasisFunctions.hpp).
* IDW (Shepard 1968) reproduces constants exactly; for a smooth field carried from panels of the seed
  paper's BEM resolution (100 x 24) to a finer skin, the test asks for the total force within 1 % and
  the moment within 2 % (the IDW smoothing error).
* Cut faces tile their parent with shared straight edges, so their vector areas sum to the parent's
  exactly (round-off), on the undeformed and on any deformed mesh; for planar faces under a uniform
  pressure the moments also agree exactly (both are -p c x A with c the area centroid). Round-off:
  a sub-face's area vector sums the cross products of up to 8 corners, some of them new intersection
  points, and a parent has up to 3 sub-faces: 256 eps of the largest area (measured 26 eps); sums of
  n loads to n eps of their magnitudes.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import RBFInterpolator
from scipy.spatial.transform import Rotation

from coupling.interfaces import FluidLoads
from coupling.transfer.cutting import cut_faces, polygon_geometry
from coupling.transfer.forces import SubfaceForces
from coupling.transfer.idw import InverseDistanceWeighting, pressure_conservation
from coupling.transfer.rbf import RadialBasisTransfer, ThinPlateSpline, WendlandC2
from foil_meshes import foil_surface, smooth_pressure
from foiltools.errors import InputError
from round_off import EPS

SPAN, CHORD = 1.375, 0.25


@pytest.fixture(scope="module")
def skin_and_panels():
    skin, _ = foil_surface(60, 40)  # stands in for the 3D model's skin nodes
    panels, _ = foil_surface(50, 24)  # the BEM vertices: 100 panels around, 24 along the span
    return skin, panels


def _rigid_motion(points: np.ndarray) -> np.ndarray:
    rotation = Rotation.from_rotvec([0.08, 0.3, -0.05]).as_matrix()  # 0.3 rad: far from small
    return points @ rotation.T + np.array([0.01, -0.02, 0.05]) - points


@pytest.mark.parametrize(
    "transfer",
    [
        RadialBasisTransfer(ThinPlateSpline(), neighbours=64),
        RadialBasisTransfer(ThinPlateSpline(), neighbours=16),  # forces the coplanar-neighbourhood fallback
        RadialBasisTransfer(WendlandC2(support_radius=0.06), neighbours=64),
    ],
    ids=["tps-64", "tps-16", "wendland-c2-64"],
)
def test_rbf_reproduces_rigid_motion(skin_and_panels, transfer: RadialBasisTransfer) -> None:
    skin, panels = skin_and_panels
    mapped = transfer.prepared(skin, panels).apply(_rigid_motion(skin))
    assert np.abs(mapped - _rigid_motion(panels)).max() <= 1e-10 * np.abs(_rigid_motion(panels)).max()


def test_global_rbf_reproduces_rigid_motion() -> None:
    skin, _ = foil_surface(12, 8)  # 225 donors: one dense global system
    panels, _ = foil_surface(10, 6)
    for kernel in (ThinPlateSpline(), WendlandC2(support_radius=0.3)):
        mapped = RadialBasisTransfer(kernel, neighbours=None).prepared(skin, panels).apply(_rigid_motion(skin))
        assert np.abs(mapped - _rigid_motion(panels)).max() <= 1e-10 * np.abs(_rigid_motion(panels)).max()


def test_rbf_weights_match_scipy_rbfinterpolator(skin_and_panels) -> None:
    skin, panels = skin_and_panels
    values = np.column_stack([np.sin(20 * skin[:, 0]) * skin[:, 1], 30 * skin[:, 2] ** 2, np.cos(3 * skin[:, 1])])
    receivers = panels[::5]  # SciPy solves one local system per receiver in Python: keep it short
    local = RadialBasisTransfer(ThinPlateSpline(), neighbours=64).prepared(skin, receivers).apply(values)
    reference = RBFInterpolator(skin, values, neighbors=64, kernel="thin_plate_spline", degree=1)(receivers)
    assert np.abs(local - reference).max() <= 1e-10 * np.abs(reference).max()
    small_skin, _ = foil_surface(20, 12)
    small_values = values[: len(small_skin)]
    global_ = RadialBasisTransfer(ThinPlateSpline(), neighbours=None).prepared(small_skin, panels).apply(small_values)
    reference = RBFInterpolator(small_skin, small_values, kernel="thin_plate_spline", degree=1)(panels)
    # The global system over 520 donors is ill-conditioned (2-norm condition 6e7 before the polynomial
    # is scaled, which both codes do): each solve may err by 100 cond eps (1e-6; measured 3e-10).
    system = _interpolation_system(small_skin, ThinPlateSpline())
    assert np.abs(global_ - reference).max() <= 100 * EPS * np.linalg.cond(system) * np.abs(reference).max()


def _interpolation_system(donors: np.ndarray, kernel) -> np.ndarray:
    """The RBF interpolation matrix [[Phi, P], [P', 0]] with the linear polynomial P = [1, x, y, z]."""
    distances = np.linalg.norm(donors[:, None] - donors[None], axis=-1)
    phi = kernel(distances.ravel()).reshape(distances.shape)
    polynomial = np.column_stack([np.ones(len(donors)), donors])
    return np.block([[phi, polynomial], [polynomial.T, np.zeros((4, 4))]])


def test_wendland_c2_kernel() -> None:
    kernel = WendlandC2(support_radius=2.0)
    r = np.array([0.0, 1.0, 2.0, 3.0])
    assert kernel(r) == pytest.approx([1.0, 0.5**4 * 3.0, 0.0, 0.0])
    # C2 at the support: value and first derivative vanish (finite differences): phi(R - h) =
    # (h/R)^4 (5 - 4 h/R) lies between 0 and 5 (h/R)^4, so the difference quotient over h is at most
    # 5 (2h/R)^4 / h = 4e-15, where a kernel that is only C0 or C1 at R would give O(1) or O(h).
    h, support = 1e-4, 2.0
    assert abs(kernel(np.array([support - h]))[0]) <= 5 * (h / support) ** 4
    difference = kernel(np.array([support - h]))[0] - kernel(np.array([support - 2 * h]))[0]
    assert abs(difference) / h <= 5 * (2 * h / support) ** 4 / h


def test_rbf_rejects_coincident_donors_and_flat_global_clouds() -> None:
    donors = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
    with pytest.raises(InputError, match="coincident"):
        RadialBasisTransfer(neighbours=None).prepared(donors, donors[:2])
    flat = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.5, 0.3, 0.0]])
    with pytest.raises(InputError, match="one plane"):
        RadialBasisTransfer(neighbours=None).prepared(flat, flat)


def test_idw_reproduces_constants_and_coincident_points(skin_and_panels) -> None:
    skin, panels = skin_and_panels
    transfer = InverseDistanceWeighting(neighbours=4, power=2.0).prepared(panels, skin)
    # normalised weights of 4 donors: their sum rounds a few times (16 eps)
    assert np.allclose(transfer.row_sums(), 1.0, rtol=0, atol=16 * EPS)
    assert np.allclose(transfer.apply(np.full(len(panels), 42.0)), 42.0, rtol=0, atol=16 * EPS * 42.0)
    values = np.arange(len(panels), dtype=float)
    assert np.array_equal(InverseDistanceWeighting().prepared(panels, panels[:7]).apply(values), values[:7])


def test_idw_same_side_donors_near_the_trailing_edge() -> None:
    """With normals, a skin face on the upper side never takes lower-side pressure (opposite sign)."""
    vertices, faces = foil_surface(50, 24)
    centers, areas = polygon_geometry(vertices, faces)
    skin_vertices, skin_faces = foil_surface(150, 100, triangles=True)
    skin_centers, skin_areas = polygon_geometry(skin_vertices, skin_faces)
    side = np.sign(areas[:, 2])
    transfer = InverseDistanceWeighting(neighbours=8).prepared(centers, skin_centers, areas, skin_areas)
    skin_side = transfer.apply(side)
    # Around the nose the pressure is continuous from one side to the other; the trap is the thin aft part.
    facing = skin_centers[:, 0] > 0.5 * CHORD
    assert np.all(
        skin_side[facing] * np.sign(skin_areas[facing, 2]) > 1.0 - 64 * EPS
    )  # 1 to a weighted mean's round-off


def test_idw_conserves_force_and_moment_of_a_smooth_field() -> None:
    """Panels of the paper's BEM resolution (100 x 24) onto a finer triangulated skin: 1 % and 2 %."""
    vertices, faces = foil_surface(50, 24)
    centers, areas = polygon_geometry(vertices, faces)
    skin_vertices, skin_faces = foil_surface(150, 100, triangles=True)
    skin_centers, skin_areas = polygon_geometry(skin_vertices, skin_faces)
    pressure = smooth_pressure(centers)
    transfer = InverseDistanceWeighting(neighbours=4, power=2.0).prepared(centers, skin_centers, areas, skin_areas)
    errors = pressure_conservation(
        centers, areas, pressure, skin_centers, skin_areas, transfer.apply(pressure), np.array([CHORD / 2, 0.0, 0.0])
    )
    assert errors.force < 0.01
    assert errors.moment < 0.02


def _quad_mesh():
    return foil_surface(50, 24)


def test_cut_faces_tile_their_parents_on_undeformed_and_deformed_meshes() -> None:
    vertices, faces = _quad_mesh()
    nodes_y = np.linspace(0.0, SPAN, 41)
    planes = np.column_stack([np.full(41, CHORD / 2), nodes_y, np.zeros(41)])
    subdivision = cut_faces(vertices, faces, planes, np.tile([0.0, 1.0, 0.0], (41, 1)))
    deformed = vertices + 0.02 * np.sin(7.0 * vertices[:, [1, 2, 0]])
    for mesh in (vertices, deformed):
        _, parent_areas = polygon_geometry(mesh, faces)
        _, areas = subdivision.geometry(mesh)
        summed = np.zeros_like(parent_areas)
        np.add.at(summed, subdivision.parents, areas)
        assert np.abs(summed - parent_areas).max() <= 256 * EPS * np.abs(parent_areas).max()  # module doc
    # Every sub-face lies in the slab its index names.
    corners = subdivision.corners(vertices)
    y = np.where(subdivision.polygons >= 0, corners[subdivision.polygons][..., 1], np.nan)
    low, high = np.nanmin(y, axis=1), np.nanmax(y, axis=1)
    slab = subdivision.slabs
    inner = (slab >= 1) & (slab <= 40)
    on_plane = 4 * EPS * SPAN  # an intersection point lies on its plane to a few roundings (measured 1 eps)
    assert np.all(low[inner] >= nodes_y[slab[inner] - 1] - on_plane)
    assert np.all(high[inner] <= nodes_y[slab[inner]] + on_plane)
    # The 24 panel stations are not on the 41 node planes except at the ends and the middle ones they share.
    assert subdivision.n_subfaces > len(faces)


def test_faces_with_edges_on_the_planes_are_not_split() -> None:
    vertices, faces = _quad_mesh()
    stations = np.linspace(0.0, SPAN, 25)  # the mesh's own stations
    planes = np.column_stack([np.zeros(25), stations, np.zeros(25)])
    subdivision = cut_faces(vertices, faces, planes, np.tile([0.0, 1.0, 0.0], (25, 1)))
    assert subdivision.n_subfaces == len(faces)
    assert np.array_equal(np.sort(subdivision.parents), np.arange(len(faces)))


def test_subface_forces_conserve_force_and_moment_of_planar_faces() -> None:
    """A flat plate (planar faces) under a face-wise pressure: sub-face loads equal the panel loads."""
    x, y = np.meshgrid(np.linspace(0.0, CHORD, 9), np.linspace(0.0, SPAN, 7), indexing="ij")
    vertices = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    index = np.arange(x.size).reshape(x.shape)
    faces = np.column_stack(
        [index[:-1, :-1].ravel(), index[1:, :-1].ravel(), index[1:, 1:].ravel(), index[:-1, 1:].ravel()]
    )
    centers, areas = polygon_geometry(vertices, faces)
    pressure = np.linspace(-300.0, 500.0, len(faces))
    nodes = np.column_stack([np.full(11, CHORD / 2), np.linspace(0.0, SPAN, 11), np.zeros(11)])
    forces = SubfaceForces.from_mesh(vertices, faces, nodes, np.tile([0.0, 1.0, 0.0], (11, 1)))
    loads = FluidLoads(
        vertices=vertices,
        centers=centers,
        area_vectors=areas,
        forces=-pressure[:, None] * areas,
        total_force=(-pressure[:, None] * areas).sum(axis=0),
        lift_coefficient=0.0,
        pressure=pressure,
    )
    point_forces = forces.point_forces(loads)
    origin = np.array([0.0, 0.0, 0.0])
    # sums over the faces: n eps of the magnitudes of the terms (measured 1 eps)
    sums = len(faces) * EPS
    force_terms = np.abs(loads.forces).sum(axis=0).max()
    moment_terms = np.abs(np.cross(centers - origin, loads.forces)).sum(axis=0).max()
    assert np.allclose(point_forces.total_force, loads.total_force, rtol=0, atol=sums * force_terms)
    assert np.allclose(point_forces.moment(origin), loads.moment(origin), rtol=0, atol=sums * moment_terms)


def test_foil_surface_faces_point_outward() -> None:
    vertices, faces = foil_surface(50, 24)
    centers, areas = polygon_geometry(vertices, faces)
    outward = centers - np.column_stack([np.full(len(centers), 0.3 * CHORD), centers[:, 1], np.zeros(len(centers))])
    assert np.all(np.einsum("ij,ij->i", areas, outward) > 0.0)
