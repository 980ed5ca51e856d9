"""The recording layer (`foilfsi.recording`) read back with `rerun.chunk.RrdReader`.

These tests check the RECORDING itself, so they feed it a surface built from the real foil geometry
(the embedded case's NACA0015 sections) moved by a known rigid-section field (a cantilever bending
shape w(y) = w_tip (y/L)^2 (3 - y/L)/2 with a proportional nose-up twist), and a known geometric FSI
history. What is checked: the logged values equal what was given (exactly, up to float32 storage of
positions), topology is static and logged once, the blueprint is stored and lays views out, the file
passes ``rerun rrd verify``, and the file is written atomically.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from coupling.fsi import FsiResult
from coupling.interfaces import StationMotion, StructuralModelKind
from foilfsi import recording
from foilfsi.fields import FaceField, ModelFields, SurfaceState
from hydrofoil import FlowCondition, load_case
from round_off import EPS

TIP_DEFLECTION = 0.04  # m, a plausible tip deflection of the default foil under 4 deg of incidence
TIP_TWIST_DEG = 1.5


def foil_surface(n_span: int = 9, n_per_side: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) and quads (m, 4) of the default foil's skin from its real sections."""
    case = load_case(None)
    foil = case.foil
    stations = np.linspace(0.0, foil.span, n_span)
    rings = [foil.section_to_global(float(y), case.profile(float(y), n_per_side).points) for y in stations]
    n_ring = len(rings[0])
    vertices = np.concatenate(rings)
    i = np.arange(n_ring)
    quads = [
        np.column_stack(
            [k * n_ring + i, k * n_ring + (i + 1) % n_ring, (k + 1) * n_ring + (i + 1) % n_ring, (k + 1) * n_ring + i]
        )
        for k in range(n_span - 1)
    ]
    return vertices, np.concatenate(quads)


def rigid_section_displacement(vertices: np.ndarray, span: float, chord: float) -> np.ndarray:
    """A cantilever bending shape with a proportional nose-up twist about the mid-chord line."""
    eta = vertices[:, 1] / span
    w = TIP_DEFLECTION * eta**2 * (3.0 - eta) / 2.0
    theta = math.radians(TIP_TWIST_DEG) * eta
    x_rel = vertices[:, 0] - 0.5 * chord
    # nose-up rotation about +y through mid-chord: the leading edge (x_rel < 0) goes up
    ux = x_rel * (np.cos(theta) - 1.0) + vertices[:, 2] * np.sin(theta)
    uz = -x_rel * np.sin(theta) + vertices[:, 2] * (np.cos(theta) - 1.0) + w
    return np.column_stack([ux, np.zeros_like(ux), uz])


def fsi_history(n: int = 6) -> list[dict]:
    """A fixed-point history converging geometrically (ratio 0.3) to the tip deflection."""
    tip = TIP_DEFLECTION * (1.0 - 0.3 ** np.arange(1, n + 1))
    force = 60.0 * (1.0 + 0.1 * (1.0 - 0.3 ** np.arange(1, n + 1)))
    history = []
    for k in range(n):
        eps_s = abs(tip[k] - tip[k - 1]) / abs(tip[k]) if k else 1.0
        eps_f = abs(force[k] - force[k - 1]) / abs(force[k]) if k else 1.0
        history.append(
            {
                "iteration": k + 1,
                "tip_displacement_m": [0.0, 0.0, tip[k]],
                "force_n": force[k],
                "eps_s": eps_s,
                "eps_f": eps_f,
            }
        )
    return history


@pytest.fixture(scope="module")
def fsi_recording(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, FsiResult, ModelFields]:
    case = load_case(None)
    vertices, quads = foil_surface()
    displacement = rigid_section_displacement(vertices, case.foil.span, case.foil.chord)
    pressure = -320.0 * np.cos(np.linspace(0.0, 2.0 * np.pi, len(quads)))  # q = 320 Pa at 0.8 m/s
    fs_vertices = np.array([[-1.0, -1.0, 0.0], [2.0, -1.0, 0.0], [2.0, 3.0, 0.0], [-1.0, 3.0, 0.0]])
    point = np.array([0.125, 1.19, 0.0])
    station = StationMotion(1.19, point, np.array([0.0, 0.0, 0.031]), math.radians(1.2))
    at_rest = StationMotion(1.19, point, np.zeros(3), 0.0)
    result = FsiResult(
        model=StructuralModelKind.FOIL3D,
        condition=FlowCondition(0.8, 4.0, 0.69),
        iterations=6,
        station=station,
        reference_station=at_rest,
        tip_displacement=np.array([0.0, 0.0, 0.04]),
        reference_tip_displacement=np.zeros(3),
        tip_twist_deg=1.3,
        reference_tip_twist_deg=0.0,
        cl=0.3123,
        initial_cl=0.31,
        archimede_cl=None,
        force=np.array([1.0, 0.0, 60.0]),
        dominant_eigenvalue=0.3,
        history=tuple(fsi_history()),
        time_s={"total": 12.5},
        settings={},
    )
    fields = ModelFields(
        surface=SurfaceState(vertices, recording.triangulated(quads), displacement),
        centerline=np.column_stack([np.full(9, 0.11), np.linspace(0, 1.375, 9), np.zeros(9)]),
        centerline_displacement=np.zeros((9, 3)),
        pressure=FaceField(vertices + displacement, quads, pressure),
        free_surface=FaceField(fs_vertices, np.array([[0, 1, 2, 3]]), np.array([0.002])),
    )
    path = tmp_path_factory.mktemp("record") / "fsi.rrd"
    properties = {"case": {"name": case.name, "chord_m": case.foil.chord}, "versions": {"numpy": np.__version__}}
    outcome = recording.record_fsi(result, path, properties=properties, fields=fields)
    assert outcome.written and outcome.path == path
    return path, result, fields


def test_tip_series_equals_the_history(fsi_recording) -> None:
    """The logged tip displacement (mm) on the iteration timeline is the result's history, exactly."""
    path, result, _ = fsi_recording
    iterations, tip_mm = recording.read_series(path, "/fsi/history/tip_displacement_mm/tip_displacement_m")
    expected = [1e3 * np.linalg.norm(row["tip_displacement_m"]) for row in result.history]
    np.testing.assert_array_equal(iterations, [row["iteration"] for row in result.history])
    np.testing.assert_allclose(tip_mm, expected, rtol=4 * EPS)  # float64, the same few operations
    _, eps_f = recording.read_series(path, "/fsi/history/residual/eps_f")
    np.testing.assert_allclose(eps_f, [row["eps_f"] for row in result.history], rtol=4 * EPS)


def test_surface_topology_is_static_and_logged_once(fsi_recording) -> None:
    """Triangles static, once; deformed positions equal undeformed + displacement (float32 storage)."""
    path, _, fields = fsi_recording
    surface = fields.surface
    entity = "/fsi/structure/surface"
    static_triangles = recording.read_component(path, entity, "Mesh3D:triangle_indices", static=True)
    temporal_triangles = recording.read_component(path, entity, "Mesh3D:triangle_indices", static=False)
    assert len(static_triangles) == 1 and not temporal_triangles
    np.testing.assert_array_equal(static_triangles[0], surface.triangles)
    (positions,) = recording.read_component(path, entity, "Mesh3D:vertex_positions", static=False)
    deformed = surface.deformed
    # float32 positions: half a float32 ulp of the largest coordinate
    np.testing.assert_allclose(
        positions, deformed, rtol=0, atol=0.5 * np.finfo(np.float32).eps * np.abs(deformed).max()
    )
    (magnitude,) = recording.read_component(path, entity, "displacement_m")
    np.testing.assert_allclose(magnitude, np.linalg.norm(surface.displacement, axis=1), rtol=4 * EPS)
    # at the tip the nose-up twist lifts the leading edge above the bending deflection; the clamp is at rest
    y = surface.vertices[:, 1]
    assert magnitude[y == y.max()].max() > TIP_DEFLECTION
    assert magnitude[y == 0.0].max() == 0.0  # w(0) = 0 and no twist at the root: exactly


def test_pressure_faces_are_flat_coloured_with_values_stored(fsi_recording) -> None:
    """Per-panel pressure: one value per panel stored, the three corners of a triangle share a colour."""
    path, _, fields = fsi_recording
    (pressure,) = recording.read_component(path, "/fsi/flow/pressure", "pressure_pa")
    np.testing.assert_array_equal(pressure, fields.pressure.values)
    (colours,) = recording.read_component(path, "/fsi/flow/pressure", "Mesh3D:vertex_colors")
    per_triangle = np.asarray(colours).reshape(-1, 3)
    assert np.all(per_triangle[:, 0] == per_triangle[:, 1]) and np.all(per_triangle[:, 1] == per_triangle[:, 2])
    (elevation,) = recording.read_component(path, "/fsi/flow/free_surface", "elevation_m")
    np.testing.assert_array_equal(elevation, [0.002])


def test_blueprint_properties_and_summary(fsi_recording) -> None:
    path, result, _ = fsi_recording
    from rerun.chunk import RrdReader

    reader = RrdReader(path)
    (entry,) = reader.recordings()
    assert (entry.application_id, entry.recording_id) == ("foilfsi-fsi", "fsi-3d")
    assert len(reader.blueprints()) == 1
    views = recording.read_blueprint_views(path)
    assert views["Deformed foil"] == ("3D", "/fsi/structure")
    assert views["Tip displacement (mm)"] == ("TimeSeries", "/fsi/history/tip_displacement_mm")
    columns = reader.store().schema().column_names_for(include_properties=True)
    assert "property:case:name" in columns and "property:versions:numpy" in columns
    (summary,) = recording.read_component(path, "/summary", "TextDocument:text")
    assert f"{result.cl:.4f}" in summary and "| iterations | 6 |" in summary


def test_rrd_verify(fsi_recording, rrd_verify) -> None:
    """The rerun CLI can load the file (`rerun rrd verify`)."""
    path, _, _ = fsi_recording
    completed = rrd_verify(path)
    assert completed.returncode == 0, completed.stderr
    assert "verified without error" in completed.stdout + completed.stderr


def test_interrupted_recording_leaves_no_file(tmp_path: Path) -> None:
    """A block that raises (here KeyboardInterrupt) leaves neither the target nor a temporary file."""
    target = tmp_path / "run.rrd"
    with (
        pytest.raises(KeyboardInterrupt),
        recording.open_recording(target, "interrupted", recording.RecordingKind.FSI) as stream,
    ):
        recording.log_markdown(stream, "/summary", "half done")
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_rerun_off_writes_nothing(fsi_recording, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """RERUN=off disables rerun; the recording reports it was not written and leaves nothing behind."""
    monkeypatch.setenv("RERUN", "off")
    outcome = recording.record_fsi(fsi_recording[1], tmp_path / "off.rrd")
    assert not outcome.written
    assert list(tmp_path.iterdir()) == []


def test_colormap_and_triangulation() -> None:
    """Viridis end points; a quad splits into two triangles sharing the diagonal."""
    colours = recording.colormap([0.0, 0.5, 1.0], (0.0, 1.0))
    np.testing.assert_array_equal(colours[0], [68, 1, 84])
    np.testing.assert_array_equal(colours[-1], [253, 231, 37])
    np.testing.assert_array_equal(recording.triangulated([[0, 1, 2, 3]]), [[0, 1, 2], [0, 2, 3]])
    with pytest.raises(ValueError, match="faces"):
        recording.triangulated([[0, 1]])


def test_convergence_quantities_are_found_at_any_depth() -> None:
    """The convergence command records whatever a study returns: every mapping with a list of values."""
    study = {"sizes": [3.0, 2.0, 1.0], "values": [1.3, 1.1, 1.0]}
    found = recording.convergence_quantities(
        {
            "study": "fem3d",
            "quantities": {"twist": study, "k45": {"values": [2.0, 1.5, 1.4], "significant": True}},
            "extra": {"station": {"w": study}, "labels": {"values": ["a", "b"]}},
            "n": 3,
        }
    )
    assert sorted(found) == ["extra.station.w", "k45", "twist"]
