"""``compare.rrd`` of the reduced compare run, read back with `rerun.chunk.RrdReader`.

Checks that what was logged equals what the study computed: the FSI tip-displacement series equal the
runs' histories, the spanwise bar charts the models' spanwise records, the surfaces' topology is
static and logged once while positions follow the iterations, the blueprint lays the 3D and 1D views
side by side, the properties hold the case, settings and versions, ``rerun rrd verify`` passes and
the real rerun viewer (headless) opens the file without an error.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from foilfsi import recording
from round_off import EPS


@pytest.fixture(scope="module")
def compare_file(reduced_compare: tuple[Path, dict]) -> tuple[Path, dict]:
    out, data = reduced_compare
    return out / "compare.rrd", data


def test_entities(compare_file) -> None:
    from rerun.chunk import RrdReader

    path, _ = compare_file
    reader = RrdReader(path)
    (entry,) = reader.recordings()
    assert entry.recording_id == "compare-reduced-naca0015"
    entities = set(reader.store().schema().entity_paths())
    expected = {
        "/structure/tip-force-100-at-0.25/3d/skin",
        "/structure/tip-force-100-at-0.25/1d/surface",
        "/structure/tip-force-100-at-0.25/1d/centerline",
        "/structure/reference/spanwise/twist_deg/3d",
        "/fsi/3d/structure/skin",
        "/fsi/1d/structure/surface",
        "/fsi/1d/structure/centerline",
        "/fsi/3d/flow/pressure",
        "/fsi/3d/flow/free_surface",
        "/fsi/spanwise/twist_deg/1d",
        "/fsi/history/tip_displacement_mm/3d/alpha4deg",
        "/sweep/cl/1d",
        "/timing/speedup",
        "/report",
    }
    assert expected <= entities, sorted(expected - entities)


def test_tip_series_equal_the_histories(compare_file) -> None:
    path, data = compare_file
    for model in ("1d", "3d"):
        for run in data["fsi"]["records"][model]:
            label = f"alpha{run['condition']['alpha_deg']:g}deg"
            iterations, tip_mm = recording.read_series(path, f"/fsi/history/tip_displacement_mm/{model}/{label}")
            np.testing.assert_array_equal(iterations, [row["iteration"] for row in run["history"]])
            # float64 both ways, one scaling to mm: 4 eps
            np.testing.assert_allclose(
                tip_mm, [1e3 * row["tip_displacement_m"] for row in run["history"]], rtol=4 * EPS
            )


def test_spanwise_charts_equal_the_spanwise_records(compare_file) -> None:
    path, data = compare_file
    for load, entry in data["structure"].items():
        slug = load.replace(":", "-").replace("@", "-at-")
        for model in ("1d", "3d"):
            spanwise = entry["spanwise"][model]
            (values,) = recording.read_component(
                path, f"/structure/{slug}/spanwise/twist_deg/{model}", "BarChart:values"
            )
            (abscissa,) = recording.read_component(
                path, f"/structure/{slug}/spanwise/twist_deg/{model}", "BarChart:abscissa"
            )
            np.testing.assert_allclose(values, spanwise["twist_deg"], rtol=4 * EPS)  # the same float64 values
            np.testing.assert_allclose(abscissa, spanwise["y_m"], rtol=4 * EPS)


def test_topology_once_positions_per_iteration(compare_file) -> None:
    path, data = compare_file
    entity = "/fsi/3d/structure/skin"
    assert len(recording.read_component(path, entity, "Mesh3D:triangle_indices", static=True)) == 1
    assert recording.read_component(path, entity, "Mesh3D:triangle_indices", static=False) == []
    run = next(r for r in data["fsi"]["records"]["3d"] if r["condition"]["alpha_deg"] == 4.0)
    positions = recording.read_component(path, entity, "Mesh3D:vertex_positions", static=False)
    assert len(positions) == run["iterations"]
    pressures = recording.read_component(path, "/fsi/3d/flow/pressure", "pressure_pa")
    assert len(pressures) == run["iterations"]


def test_blueprint_lays_the_models_side_by_side(compare_file) -> None:
    path, data = compare_file
    views = recording.read_blueprint_views(path)
    assert views["FSI alpha +4.0: 3D model"] == ("3D", "/fsi/3d/structure")
    assert views["FSI alpha +4.0: 1D beam"] == ("3D", "/fsi/1d/structure")
    assert views["Report"] == ("TextDocument", "/report")
    side_by_side = [children for kind, _, children in recording.read_blueprint_containers(path) if kind == "horizontal"]
    for load in data["inputs"]["loads"]:
        assert [f"{load}: 3D model", f"{load}: 1D beam"] in side_by_side
    assert ["FSI alpha +4.0: 3D model", "FSI alpha +4.0: 1D beam"] in side_by_side


def test_properties_and_report(compare_file) -> None:
    from rerun.chunk import RrdReader

    path, _ = compare_file
    columns = RrdReader(path).store().schema().column_names_for(include_properties=True)
    for name in ("property:case:name", "property:settings:bem/chordwise_panels", "property:versions:rerun-sdk"):
        assert name in columns
    (text,) = recording.read_component(path, "/report", "TextDocument:text")
    assert text.startswith("# 1D equivalent beam vs 3D model: reduced-naca0015")


def test_rrd_verify(compare_file, rrd_verify) -> None:
    path, _ = compare_file
    completed = rrd_verify(path)
    assert completed.returncode == 0, completed.stderr


def test_opens_in_the_viewer(compare_file, headless_viewer, tmp_path: Path) -> None:
    from conftest import assert_opens_in_the_viewer

    path, _ = compare_file
    assert_opens_in_the_viewer(headless_viewer, path, tmp_path / "compare.png")


def test_property_names_stay_distinct_in_the_viewer(compare_file) -> None:
    """Every property name of the recording is its own column after the viewer's name normalisation."""
    from rerun.chunk import RrdReader

    path, _ = compare_file
    columns = RrdReader(path).store().schema().column_names_for(include_properties=True)
    names = [column.split(":", 2)[2] for column in columns if column.startswith("property:")]
    assert len(names) > 50 and recording.colliding_names(names) == []
