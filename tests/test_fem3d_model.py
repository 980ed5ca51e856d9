"""The assembled 3D foil: clamp check, conditioning, bend-twist signs, solvers, station fit, CLI and VTU.

References
----------
- Seed paper §2.1 and §4.3 (and docs/conventions.md): the -30 deg planform lay-up twists the foil nose-up when
  it bends up; with the same fibres on both skins (planform rule, CAS) a +30 deg lay-up twists it the
  other way (bend-twist, not extension-twist, coupling).
- Conditioning: a foam 1000x stiffer or softer than Airex must still solve to round-off
  (normwise backward error, a small multiple of eps for a backward-stable factorization: 64 eps;
  measured 0.5 eps at most), and PARDISO and SuperLU, whose round-off differs (PARDISO's also with
  the thread count), agree to 100 cond(K) eps with cond(K) the 1-norm condition of the
  Jacobi-scaled system, estimated from the model's own factorization (`round_off.factored_condition`:
  5e8 for Airex, 8e9 and 7e7 for the stiff and the soft foam; tolerances 1e-5, 2e-4 and 2e-6,
  measured differences 2e-10, 5e-9 and 9e-11). The solution must follow the two physical limits:
  foam-dominated, w proportional to 1 / (E_foam I + EI_skin) (Euler-Bernoulli, I of the solid NACA
  section and the skin's thin-wall EI between int z^2/a11 ds and int A11 z^2 ds); skin-dominated, w
  independent of the vanishing foam.
- Rigid section fit: a rigid in-plane motion of the contour is recovered exactly (a least-squares fit
  of three parameters to 120 points: 64 eps; measured 1.6 eps).
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from fem3d import build_foil_model, fit_section_motion, foil_mesh
from fem3d.settings import MeshLevel
from foiltools.errors import InputError
from foiltools.sparse_solvers import SparseSolver
from hydrofoil import Laminate, Ply, Skin, SkinRegion, isotropic_material, load_case, parse_load
from round_off import EPS, factored_condition

TIP_FORCE = parse_load("tip-force:100@0.25")


@pytest.fixture(scope="module")
def case():
    return load_case()


@pytest.fixture(scope="module")
def mesh(case):
    return foil_mesh(case, MeshLevel.COARSE)


@pytest.fixture(scope="module")
def model(case, mesh):
    return build_foil_model(case, mesh)


def _station(model, load):
    return model.station_motion(model.solve(model.load_vector(load)))


def test_missing_clamp_is_an_input_error(case, mesh):
    """No clamp (or a clamp on a line) leaves rigid-body motions: a clear InputError, no solve."""
    with pytest.raises(InputError, match="no root clamp"):
        build_foil_model(case, mesh, clamped_nodes=[])
    root = mesh.root_nodes
    line = root[np.abs(mesh.nodes[root, 2]) < 1e-12][:2]  # leading and trailing edge only (on z = 0)
    with pytest.raises(InputError, match=r"no root clamp|collinear"):
        build_foil_model(case, mesh, clamped_nodes=line)


def test_reference_load_bends_up_and_twists_nose_up(model):
    """Net buoyancy bends the foil up; the -30 deg lay-up twists it nose-up (paper §2.1)."""
    station = _station(model, parse_load("reference"))
    assert station.vertical_displacement > 0.0
    assert station.twist_deg > 0.0
    assert station.y == pytest.approx(1.19)


def _with_ud_angle(case, angle):
    laminate = case.skin.regions[0].laminate
    plies = (laminate.plies[0], Ply(laminate.plies[1].material, laminate.plies[1].thickness, angle))
    skin = Skin((SkinRegion(Laminate(plies, name="skin")),), case.skin.angle_reference)
    return case.replaced(skin=skin)


def test_planform_angle_sign_reverses_bend_twist(case, mesh, model):
    """CAS: +30 deg twists the opposite way to -30 deg under the same upward tip force."""
    minus = _station(model, TIP_FORCE)
    plus = _station(build_foil_model(_with_ud_angle(case, 30.0), mesh), TIP_FORCE)
    assert minus.twist_deg > 0.5 and plus.twist_deg < -0.5
    # same bending stiffness of the mirrored lay-up, opposite coupling: twists nearly opposite
    assert plus.vertical_displacement == pytest.approx(minus.vertical_displacement, rel=0.02)


@pytest.mark.parametrize("factor", [1e3, 1e-3])
def test_foam_1000x_stiffer_or_softer_solves_to_round_off(case, mesh, model, factor):
    """Backward error at round-off and the same answer from PARDISO and SuperLU."""
    core = isotropic_material("core", case.core.e1 * factor, case.core.nu12, case.core.density)
    changed = case.replaced(core=core)
    results = []
    for solver in (SparseSolver.PARDISO, SparseSolver.SUPERLU):
        m = build_foil_model(changed, mesh, solver=solver)
        response = m.solve(m.load_vector(TIP_FORCE))
        assert response.backward_error < 64 * EPS
        results.append(response.displacement)
    # forward error <= condition number x backward error: the two factorizations agree to 100 cond eps
    tolerance = 100 * EPS * factored_condition(m.reduced_stiffness, m.factorization.solve)
    assert np.abs(results[0] - results[1]).max() <= tolerance * np.abs(results[1]).max()
    airex = _station(model, TIP_FORCE).vertical_displacement
    changed_w = m.station_motion(m.response(results[0])).vertical_displacement
    assert (changed_w < airex) if factor > 1 else (changed_w > airex)


def test_stiff_and_soft_foam_limits(case, mesh):
    """Foam-dominated: w(1e3 E) / w(1e4 E) within the Euler-Bernoulli bounds; skin-dominated: w converges."""
    from hydrofoil import laminate_stiffness, local_ply_angles

    def station_w(factor):
        core = isotropic_material("core", case.core.e1 * factor, case.core.nu12, case.core.density)
        m = build_foil_model(case.replaced(core=core), mesh)
        return _station(m, TIP_FORCE).vertical_displacement

    profile = case.profile(0.0, 400)
    p, q = profile.points, np.roll(profile.points, -1, axis=0)
    cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    inertia = np.sum((p[:, 1] ** 2 + p[:, 1] * q[:, 1] + q[:, 1] ** 2) * cross) / 12.0  # about the chord line
    normal2 = profile.outward_normals()
    normal = np.column_stack([normal2[:, 0], np.zeros(len(p)), normal2[:, 1]])
    laminate = case.skin.regions[0].laminate
    angles = local_ply_angles(laminate.angles_deg, np.tile([0.0, 1.0, 0.0], (len(p), 1)), normal)
    a = laminate_stiffness(laminate, angles).a
    z2ds = profile.segment_midpoints()[:, 1] ** 2 * np.linalg.norm(q - p, axis=1)
    skin_bounds = (np.sum(z2ds / np.linalg.inv(a)[:, 0, 0]), np.sum(z2ds * a[:, 0, 0]))
    e = case.core.e1
    ratio = station_w(1e3) / station_w(1e4)
    low, high = sorted((1e4 * e * inertia + s) / (1e3 * e * inertia + s) for s in skin_bounds)
    assert low <= ratio <= high
    soft, softer = station_w(1e-3), station_w(1e-5)
    assert softer == pytest.approx(soft, rel=0.02)


def test_pardiso_and_superlu_agree(case, mesh, model):
    """Two independent direct solvers give the same displacements (to 100 cond(K) eps, module doc)."""
    superlu = build_foil_model(case, mesh, solver=SparseSolver.SUPERLU)
    f = model.load_vector(parse_load("reference"))
    u1, u2 = model.solve(f).displacement, superlu.solve(f).displacement
    tolerance = 100 * EPS * factored_condition(superlu.reduced_stiffness, superlu.factorization.solve)
    assert np.abs(u1 - u2).max() <= tolerance * np.abs(u1).max()


def test_section_fit_recovers_rigid_motion():
    """Rigid rotation phi (nose-up) + translation of a NACA contour: exact twist and reference displacement."""
    case = load_case()
    contour = case.profile(0.0, 60).points
    points = np.column_stack([contour[:, 0], np.full(len(contour), 1.19), contour[:, 1]])
    phi, shift = 0.02, np.array([1e-3, 2e-4, 5e-3])
    reference = np.array([0.125, 1.19, 0.0])
    rel = points - reference
    moved_x = reference[0] + np.cos(phi) * rel[:, 0] + np.sin(phi) * rel[:, 2]
    moved_z = reference[2] - np.sin(phi) * rel[:, 0] + np.cos(phi) * rel[:, 2]
    # small-rotation fit of the linearised motion
    u = np.column_stack([phi * rel[:, 2], np.zeros(len(points)), -phi * rel[:, 0]]) + shift
    motion = fit_section_motion(points, u, reference)
    assert motion.twist == pytest.approx(phi, rel=64 * EPS)
    assert motion.displacement == pytest.approx(shift, rel=64 * EPS)
    assert motion.rms_deviation < 64 * EPS * np.abs(u).max()
    # nose-up: the leading edge (x = 0) rises
    assert moved_z[np.argmin(moved_x)] > 0 and motion.twist_deg > 0


def test_cli_structure_3d_json_and_vtu(tmp_path):
    """``foilfsi structure --model 3d`` prints the docs/cli.md record and writes a readable VTU."""
    import meshio

    vtu = tmp_path / "foil.vtu"
    command = [sys.executable, "-m", "foilfsi.cli", "structure", "--model", "3d", "--load", "tip-torque:5"]
    result = subprocess.run([*command, "--mesh", "coarse", "--json", "--vtu", str(vtu)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)
    assert record["model"] == "3d" and record["load"] == "tip-torque:5"
    assert set(record["station"]) >= {"y_m", "vertical_displacement_m", "twist_deg"}
    assert set(record["tip"]) >= {"displacement_m", "twist_deg"} and len(record["tip"]["displacement_m"]) == 3
    assert set(record["time_s"]) >= {"mesh", "assemble", "solve", "total"} and record["n_dofs"] > 1000
    assert record["station"]["twist_deg"] > 0  # a nose-up torque twists nose-up
    data = meshio.read(vtu)
    assert data.point_data["displacement"].shape == (len(data.points), 3)
    assert "ply1_strain" in data.cell_data
    bad = subprocess.run([*command[:-1], "tip-torque:x", "--mesh", "coarse"], capture_output=True, text=True)
    assert bad.returncode == 2 and "--load" in bad.stderr


def test_pressure_per_face_matches_per_point(case, model):
    """The coupling's per-face pressures: hydrostatic pressure sampled at face centroids gives the
    per-point (exactly integrated) buoyancy response to within the face-centroid quadrature (0.5 %)."""
    from fem3d import hydrostatic_pressure
    from fem3d.model import reference_condition

    condition = reference_condition(case)
    centroids = model.wetted_points[model.wetted_faces].mean(axis=1)
    per_face = hydrostatic_pressure(centroids, case.water, condition, case.foil.chord)
    gravity = model.gravity_load(condition)
    by_face = model.station_motion(model.solve(model.pressure_load(per_face) + gravity))
    by_point = model.station_motion(model.solve(model.buoyancy_load(condition) + gravity))
    assert by_face.vertical_displacement == pytest.approx(by_point.vertical_displacement, rel=5e-3)
    assert by_face.twist_deg == pytest.approx(by_point.twist_deg, rel=5e-3)
    assert model.solve(model.pressure_load(per_face)).skin_displacements.shape == model.wetted_points.shape
