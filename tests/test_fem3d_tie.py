"""Patch tests of the skin-to-foam ties (elimination u = T u_r) and the non-matching tie on the default foil.

References
----------
- Patch tests of a tie (e.g. the requirement on the node-to-surface *TIE of the CalculiX
  and Abaqus manuals): a rigid motion u = a + w x x (skin rotations = w) and a uniform strain
  u = E x of the foam must be carried exactly by the tied DOFs. For the shared-node TET10 model the
  tied DOFs are the mid-edge nodes on the skin (straight-edge average + (theta_a - theta_b) x (x_b - x_a) / 8);
  for a separate skin mesh they are the skin translations (foam interpolation at the projection + the
  rigid link theta x gap). Tolerance: round-off; a row of the tie matrix T has at most 8 terms, so
  64 eps of the field (measured 2.2 eps); the strain energy of a rigid motion cancels to 64 eps of
  the magnitudes of its terms, |u|' |K| |u| (measured 1e-6 of that).
- A non-matching tie changes the default case's station displacement by less than 1 % against
  the matching tie.
"""

from __future__ import annotations

import numpy as np
import pytest

from fem3d import build_foil_model, foil_mesh
from fem3d.settings import Fem3dMeshSizes, MeshLevel
from hydrofoil import load_case, parse_load
from round_off import EPS

OMEGA = np.array([2e-3, -1e-3, 3e-3])
TRANSLATION = np.array([1e-3, -2e-3, 0.5e-3])
STRAIN = np.array([[1.0, 0.3, -0.2], [0.3, -0.5, 0.4], [-0.2, 0.4, 0.7]]) * 1e-3


@pytest.fixture(scope="module")
def case():
    return load_case()


@pytest.fixture(scope="module")
def foam(case):
    return foil_mesh(case, MeshLevel.COARSE)


@pytest.fixture(scope="module")
def matching(case, foam):
    return build_foil_model(case, foam)


@pytest.fixture(scope="module")
def non_matching(case, foam):
    skin = foil_mesh(case, sizes=Fem3dMeshSizes(chordwise_nodes=21, span_layers=20, thickness_elements=2))
    return build_foil_model(case, foam, skin_mesh=skin)


def _field(model, gradient, translation, rotation, skin_points):
    """Full DOF vector of u = translation + gradient x on the foam and the skin, rotations = rotation."""
    full = np.zeros(model.layout.n_full)
    foam_points = model.space.dof_points()
    full[: model.layout.n_foam] = (translation + foam_points @ gradient.T).ravel()
    full[model.layout.skin_translation.ravel()] = (translation + skin_points @ gradient.T).ravel()
    has = model.layout.skin_rotation[:, 0] >= 0
    full[model.layout.skin_rotation[has].ravel()] = np.tile(rotation, int(has.sum()))
    return full


def _skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def test_matching_tie_carries_rigid_motion_and_uniform_strain(matching):
    """TET10 mid-edge ties on the shell edges: rigid motion and uniform strain reproduced exactly."""
    model = matching
    assert model.transformation is not None
    skin_points = model.skin.points
    for gradient, rotation in ((_skew(OMEGA), OMEGA), (STRAIN, np.zeros(3))):
        full = _field(model, gradient, TRANSLATION, rotation, skin_points)
        tied = model.transformation @ full[model.reduced_dofs]
        assert np.abs(tied - full).max() <= 64 * EPS * np.abs(full).max()
    # A rigid motion is strain-free in the assembled (foam + shell) stiffness.
    rigid = _field(model, _skew(OMEGA), TRANSLATION, OMEGA, skin_points)
    deformed = _field(model, STRAIN, np.zeros(3), np.zeros(3), skin_points)
    k = model.stiffness
    terms = np.abs(rigid) @ (abs(k) @ np.abs(rigid))
    assert abs(rigid @ (k @ rigid)) <= 64 * EPS * terms
    assert 64 * EPS * terms < 1e-6 * abs(deformed @ (k @ deformed))  # far below the energy of a 1e-3 strain


def test_non_matching_tie_carries_rigid_motion_and_uniform_strain(non_matching):
    """Skin on its own mesh: the skin translations follow the foam at the projections (+ theta x gap)."""
    model = non_matching
    skin = model.skin.points
    # the skin points lie on the true contour, the foam's faces are chords of it: small gaps
    from fem3d import project_on_surface

    projection = project_on_surface(model.space, model.mesh.surface_faces(), skin)
    assert projection.distance.max() < 0.05 * model.mesh.element_size
    # rigid motion: every skin point moves rigidly, gap included
    full = _field(model, _skew(OMEGA), TRANSLATION, OMEGA, skin)
    tied = model.transformation @ full[model.reduced_dofs]
    assert np.abs(tied - full).max() <= 64 * EPS * np.abs(full).max()
    # uniform strain (no rotation): the skin point takes the foam's value at its projection
    full = _field(model, STRAIN, TRANSLATION, np.zeros(3), skin)
    tied = model.transformation @ full[model.reduced_dofs]
    expected = TRANSLATION + projection.points @ STRAIN.T
    got = tied[model.layout.skin_translation]
    assert np.abs(got - expected).max() <= 64 * EPS * np.abs(expected).max()
    foam_part = slice(0, model.layout.n_foam)
    assert np.abs(tied[foam_part] - full[foam_part]).max() == 0.0


@pytest.mark.parametrize("load", ["reference", "tip-force:100@0.25"])
def test_non_matching_tie_changes_station_displacement_below_one_percent(matching, non_matching, load):
    """Acceptance: |w_non-matching / w_matching - 1| < 1 % at the station."""
    results = []
    for model in (matching, non_matching):
        response = model.solve(model.load_vector(parse_load(load)))
        results.append(model.station_motion(response).vertical_displacement)
    assert results[1] == pytest.approx(results[0], rel=1e-2)
