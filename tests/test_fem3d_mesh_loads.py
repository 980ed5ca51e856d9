"""The 3D foil mesh, the foam stiffness and the load vectors against exact integrals.

References
----------
- Divergence theorem: for the closed polyhedral boundary of the mesh, sum over faces of (x_c . n) A = 3 V
  exactly (x_c the face centroid), so the outward orientation of every tagged face is checked at once.
- Archimedes (divergence theorem again): a hydrostatic pressure rho g (h - z) on a closed surface
  gives the force rho g V along +z exactly for a linear pressure on flat faces; leaving the clamped root
  face unloaded leaves a spanwise force -int_root p dA.
- Uniform-strain patch: any linear displacement field u = E x is reproduced exactly by TET4 and TET10,
  so u^T K u = V eps^T C eps for any anisotropic C (round-off tolerance).
- scikit-fem's ``linear_elasticity`` form (skfem.models.elasticity) for an isotropic solid.
- The rigid (distributing) load rule: the nodal forces have the requested resultant and moment.

Round-off: the identities are exact, so the tolerances are those of sums of n terms, n eps times the
sum of the magnitudes of the terms (Higham 2002, §4.2; `round_off`), of energies u'Ku, which cancel
to 64 eps of |u|'|K||u|, and of coordinates that the mesher sets exactly (4 eps).
"""

from __future__ import annotations

import numpy as np
import pytest

from fem3d import (
    build_foil_model,
    core_stiffness,
    foam_body_force,
    foam_space,
    foam_stiffness,
    foil_mesh,
    hydrostatic_pressure,
    rigid_distributed_load,
    surface_pressure_load,
    tetrahedron_volumes,
)
from fem3d.model import reference_condition
from fem3d.settings import Fem3dMeshSizes, MeshLevel, SolidElement
from hydrofoil import OrthotropicMaterial, load_case
from round_off import EPS


@pytest.fixture(scope="module")
def case():
    return load_case()


@pytest.fixture(scope="module")
def mesh(case):
    return foil_mesh(case, MeshLevel.COARSE)


@pytest.fixture(scope="module")
def small_mesh(case):
    """A few hundred tetrahedra: enough for exact-integral checks of the element matrices."""
    return foil_mesh(case, sizes=Fem3dMeshSizes(chordwise_nodes=9, span_layers=6, thickness_elements=1))


def test_mesh_groups_and_volume(case, mesh):
    """Root at y = 0, tip at the span, the station layer exactly at 1.19 m, volume of the NACA foil."""
    nodes = mesh.nodes
    assert np.all(tetrahedron_volumes(nodes, mesh.tetrahedra) > 0)
    exact = 4 * EPS * case.foil.span  # coordinates the mesher places on the planes
    assert np.allclose(nodes[mesh.root_nodes, 1], 0.0, rtol=0, atol=exact)
    assert np.allclose(nodes[mesh.tip_nodes, 1], case.foil.span, rtol=0, atol=exact)
    assert mesh.station_y == case.station_y
    assert np.allclose(nodes[np.unique(mesh.station_faces), 1], case.station_y, rtol=0, atol=exact)
    # The contour at the station is the whole section outline: its nodes span the chord.
    contour = nodes[mesh.station_contour_nodes]
    assert contour[:, 0].min() == pytest.approx(0.0, abs=4 * EPS * case.foil.chord)
    assert contour[:, 0].max() == pytest.approx(case.foil.chord, rel=4 * EPS)
    # Prismatic foil: the volume is the area of the contour polygon times the span (exact) ...
    center = contour.mean(axis=0)
    ordered = contour[np.argsort(np.arctan2(contour[:, 2] - center[2], contour[:, 0] - center[0]))]
    x, z = ordered[:, 0], ordered[:, 2]
    polygon_area = 0.5 * abs(np.sum(x * np.roll(z, -1) - np.roll(x, -1) * z))
    assert mesh.volume == pytest.approx(polygon_area * case.foil.span, rel=len(mesh.tetrahedra) * EPS)  # a sum
    # ... and that polygon is inscribed in the NACA contour: 32 chords lose 0.6 % of the area at this level.
    assert mesh.volume == pytest.approx(case.foil.volume(), rel=1e-2)
    assert mesh.volume < case.foil.volume()


def test_boundary_faces_are_outward(mesh):
    """Divergence theorem: sum (x_c . n) A over skin + tip + root = 3 V (outward normals everywhere)."""
    faces = np.vstack([mesh.skin_faces, mesh.tip_faces, mesh.root_faces])
    p = mesh.nodes[faces]
    cross = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])  # 2 A n
    flux = np.einsum("ij,ij->", p.mean(axis=1), cross) / 2.0
    assert flux == pytest.approx(3.0 * mesh.volume, rel=len(faces) * EPS)  # a sum over the faces


@pytest.mark.parametrize("element", list(SolidElement))
def test_foam_uniform_strain_energy_orthotropic(small_mesh, element):
    """u = E x gives u^T K u = V eps^T C eps exactly for an orthotropic core (any C); the energies cancel
    to 64 eps of |u|'|K||u| (measured 1e-3 and 1e-4 of that, 13 and 38 eps of the energy)."""
    material = OrthotropicMaterial("core", 40e6, 25e6, 15e6, 0.3, 0.25, 0.35, 12e6, 9e6, 7e6, 80.0)
    c = core_stiffness(material)
    space = foam_space(small_mesh, element)
    k = foam_stiffness(space, c)
    gradient = np.array([[1.0, 0.3, -0.2], [0.1, -0.5, 0.4], [0.25, 0.05, 0.7]]) * 1e-3
    u = (space.dof_points() @ gradient.T).ravel()
    strain = 0.5 * (gradient + gradient.T)
    voigt = np.array([strain[0, 0], strain[1, 1], strain[2, 2], 2 * strain[1, 2], 2 * strain[0, 2], 2 * strain[0, 1]])
    energy = u @ (k @ u)
    assert energy == pytest.approx(
        small_mesh.volume * voigt @ c @ voigt, abs=64 * EPS * (np.abs(u) @ (abs(k) @ np.abs(u)))
    )
    # rigid motions carry no energy
    rigid = ((space.dof_points() @ np.array([[0, -1, 2], [1, 0, -3], [-2, 3, 0]]).T + [1, 2, 3]) * 1e-3).ravel()
    terms = np.abs(rigid) @ (abs(k) @ np.abs(rigid))
    assert abs(rigid @ (k @ rigid)) <= 64 * EPS * terms
    assert 64 * EPS * terms < 1e-6 * energy  # far below the energy of the 1e-3 strain


@pytest.mark.parametrize("element", list(SolidElement))
def test_foam_matches_skfem_linear_elasticity(case, small_mesh, element):
    """The einsum assembly equals scikit-fem's isotropic linear_elasticity form (the same quadrature in
    another order of the sums: 64 eps of the largest entry; measured 1.5 eps)."""
    from skfem import Basis, ElementTetP1, ElementTetP2, ElementVector, asm
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    space = foam_space(small_mesh, element)
    k = foam_stiffness(space, core_stiffness(case.core))
    scalar = ElementTetP1() if element is SolidElement.TET4 else ElementTetP2()
    basis = Basis(space.skfem_mesh, ElementVector(scalar), intorder=1 if element is SolidElement.TET4 else 2)
    reference = asm(linear_elasticity(*lame_parameters(case.core.e1, case.core.nu12)), basis)
    assert abs(k - reference).max() <= 64 * EPS * abs(reference).max()


def test_body_force_total(mesh):
    """The consistent body force integrates to rho g V (TET10: negative corner loads included); a sum of
    n nodal loads, n eps of their magnitudes (measured 1.5 eps)."""
    space = foam_space(mesh, SolidElement.TET10)
    f = foam_body_force(space, np.array([0.0, 0.0, -600.0])).reshape(-1, 3)
    sums = len(f) * EPS * np.abs(f).sum(axis=0)
    np.testing.assert_allclose(f.sum(axis=0), [0.0, 0.0, -600.0 * mesh.volume], rtol=0, atol=sums.max())


def test_hydrostatic_pressure_gives_archimedes(case, mesh):
    """Pressure rho g depth on lateral skin + tip: F_z = rho g V, F_y = -int_root p dA, F_x = 0.

    The nodal forces of the large depth pressure cancel (their magnitudes sum to 53 times F_z): the
    sums are exact to n eps of those magnitudes (measured 1 eps)."""
    condition = reference_condition(case)
    faces = mesh.surface_faces(include_tip=True)
    pressure = hydrostatic_pressure(mesh.nodes, case.water, condition, case.foil.chord)
    nodal = surface_pressure_load(mesh.nodes, faces, pressure).reshape(-1, 3)
    force, sums = nodal.sum(axis=0), len(nodal) * EPS * np.abs(nodal).sum(axis=0)
    rho_g = case.water.density * case.water.gravity
    p = mesh.nodes[mesh.root_faces]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    root_force = np.sum(area * pressure[mesh.root_faces].mean(axis=1))
    assert force[2] == pytest.approx(rho_g * mesh.volume, abs=sums[2])
    assert force[1] == pytest.approx(-root_force, abs=sums[1] + len(area) * EPS * abs(root_force))
    assert abs(force[0]) <= sums[0]


def test_pressure_per_face_equals_per_point_for_uniform_pressure(mesh):
    """A uniform pressure given per face or per point gives the same nodal forces (to a few roundings of
    each face's share: 64 eps; measured 2 eps)."""
    faces = mesh.skin_faces
    per_face = surface_pressure_load(mesh.nodes, faces, np.full(len(faces), 1234.0))
    per_point = surface_pressure_load(mesh.nodes, faces, np.full(mesh.n_nodes, 1234.0))
    assert np.allclose(per_face, per_point, rtol=0, atol=64 * EPS * abs(per_face).max())


def test_rigid_distributed_load_resultants(mesh):
    """Tip load spread rigidly: exactly the requested force and moment about any point.

    Round-off: the rule computes the tip nodes' centroid and inertia (a 3x3 inverse) and then n nodal
    forces; the sums are exact to a few n eps of the magnitudes of the terms: 16 n eps (measured 0.6 n
    eps)."""
    force = np.array([3.0, -2.0, 100.0])
    point = np.array([0.0625, 1.375, 0.004])
    couple = np.array([0.5, 5.0, -0.25])
    f = rigid_distributed_load(mesh.nodes, mesh.tip_faces, force, point, couple).reshape(-1, 3)
    loaded = len(mesh.tip_nodes)
    assert np.all(np.abs(f.sum(axis=0) - force) <= 16 * loaded * EPS * np.abs(f).sum(axis=0))
    pivot = np.array([0.3, 0.2, -0.1])
    moments = np.cross(mesh.nodes - pivot, f)
    expected = np.cross(point - pivot, force) + couple
    assert np.all(np.abs(moments.sum(axis=0) - expected) <= 16 * loaded * EPS * np.abs(moments).sum(axis=0))
    assert np.all(f[np.setdiff1d(np.arange(mesh.n_nodes), mesh.tip_nodes)] == 0.0)


def test_gravity_load_is_the_foil_weight(case, mesh):
    """Foam (overlap with the skin removed) + skin weight equals the thin-wall section mass x g x span."""
    from hydrofoil import section_summary

    model = build_foil_model(case, mesh)
    weight = model.gravity_load(reference_condition(case))
    foam = weight[: model.layout.n_foam].reshape(-1, 3).sum(axis=0)
    skin = weight[model.layout.n_foam :]
    assert np.all(skin == 0.0)  # the shell rotations carry no weight
    summary = section_summary(case)
    expected = summary.weight_per_length * case.foil.span
    # tip cap adds its laminate (about 0.5 % of the foil's mass); the polygonal mesh loses 0.3 % of the volume
    tip_cap = case.skin.regions[0].laminate.areal_mass * summary.area * case.water.gravity
    assert -foam[2] == pytest.approx(expected + tip_cap, rel=5e-3)
