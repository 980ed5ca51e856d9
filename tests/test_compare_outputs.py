"""``foilfsi compare`` on a reduced configuration (coarse meshes, alpha 0 and 4 deg) produces every file.

The numbers in compare.json are checked against the records they come from (the differences are
recomputed from the two models' values, the bend-twist ratio from the sweep) and against the physics
the seed paper reports (upward bending twists the default lay-up nose-up, the beam and the 3D model
agree within 6 % at the converged level; on the tip-force load at this coarse level within a loose 15 %).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from foilfsi.studies.compare import OUTPUT_NAMES


def test_every_file_is_written(reduced_compare: tuple[Path, dict]) -> None:
    out, data = reduced_compare
    for name in OUTPUT_NAMES:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    for name in (
        "figure15_station_response.png",
        "figure16_bend_twist.png",
        "figure18_lift.png",
        "structure_loads.png",
    ):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    vtus = sorted(p.name for p in (out / "vtu").glob("*.vtu"))
    assert len(vtus) == 6 and {n.split("-")[1] for n in vtus} == {"1d", "3d"}
    stages = {p.name for p in (out / "stages").glob("*.json")}
    assert "section.json" in stages and "fsi-3d-alpha+4.0.json" in stages and "fsi-1d-alpha+0.0.json" in stages
    assert not [p for p in out.rglob("*") if ".part" in p.name]
    assert data["files"]["recording"] == "compare.rrd"


def test_vtu_files_hold_the_displacement(reduced_compare: tuple[Path, dict]) -> None:
    import meshio

    out, data = reduced_compare
    mesh = meshio.read(out / "vtu" / "structure-3d-tip-force-100-at-0.25.vtu")
    assert "displacement" in mesh.point_data
    station = data["structure"]["tip-force:100@0.25"]["values"]["station_vertical_displacement_m"]["3d"]
    # the largest vertical displacement of the 3D model is at the tip, beyond the station's
    assert np.max(mesh.point_data["displacement"][:, 2]) > station > 0.0


def test_json_holds_inputs_settings_versions_and_figures(reduced_compare: tuple[Path, dict]) -> None:
    _, data = reduced_compare
    assert data["inputs"]["alphas_deg"] == {"1d": [0.0, 4.0], "3d": [0.0, 4.0]}
    assert data["inputs"]["loads"] == ["reference", "tip-force:100@0.25", "tip-torque:5"]
    assert data["settings"]["fem3d_level_used"] == "coarse" and data["settings"]["bem"]["chordwise_panels"] == 24
    assert {"numpy", "rerun-sdk", "python"} <= set(data["versions"])
    figures = data["figures"]
    assert set(figures) == {"figure15_station_response", "figure16_bend_twist", "figure18_lift", "structure_loads"}
    assert figures["figure16_bend_twist"]["paper"] == {"experiment": 24.7, "abaqus_3d": 31.6, "abaqus_1d": 35.2}
    for model in ("1d", "3d"):
        assert figures["figure15_station_response"]["models"][model]["alpha_deg"] == [0.0, 4.0]


def test_differences_and_speedups_follow_from_the_records(reduced_compare: tuple[Path, dict]) -> None:
    _, data = reduced_compare
    for name, entry in data["structure"].items():
        one, three = entry["records"]["1d"], entry["records"]["3d"]
        w1, w3 = one["station"]["vertical_displacement_m"], three["station"]["vertical_displacement_m"]
        assert entry["relative_difference"]["station_vertical_displacement"] == pytest.approx((w1 - w3) / abs(w3))
        assert entry["speedup"] == pytest.approx(three["time_s"]["total"] / one["time_s"]["total"])
        # a ratio of two wall times: its size depends on the machine's load, which is the benchmarks'
        # business (benchmarks/fem3d.py); the test checks only that it is a true ratio
        assert math.isfinite(entry["speedup"]) and entry["speedup"] > 0.0, name
    fsi = data["fsi"]
    for model in ("1d", "3d"):
        series = fsi["series"][model]
        # the least-squares slope, computed here from the stored series (not by the code under test)
        expected = np.polyfit(series["vertical_displacement_m"], series["twist_deg"], 1)[0]
        assert fsi["bend_twist_ratio"][model]["beta_deg_per_m"] == pytest.approx(expected)
    for row in fsi["common_angles"]:
        assert row["relative_difference"]["cl"] == pytest.approx(
            (row["cl"]["1d"] - row["cl"]["3d"]) / abs(row["cl"]["3d"])
        )


def test_physics_of_the_comparison(reduced_compare: tuple[Path, dict]) -> None:
    """Seed paper: upward bending twists the foil nose-up (both models); the beam tracks the 3D model."""
    _, data = reduced_compare
    tip_force = data["structure"]["tip-force:100@0.25"]
    for model in ("1d", "3d"):
        assert tip_force["values"]["station_vertical_displacement_m"][model] > 0.0
        assert tip_force["values"]["station_twist_deg"][model] > 0.0
    # 6 % is the agreement at the converged level (tests/test_fem3d_vs_beam.py); the coarse 3D mesh here gets 15 %
    assert abs(tip_force["relative_difference"]["station_vertical_displacement"]) < 0.15
    assert abs(tip_force["relative_difference"]["station_twist"]) < 0.15
    for model in ("1d", "3d"):
        beta = data["fsi"]["bend_twist_ratio"][model]["beta_deg_per_m"]
        assert math.isfinite(beta) and beta > 0.0  # more lift, more bending, more nose-up twist


def test_report_tables(reduced_compare: tuple[Path, dict]) -> None:
    out, data = reduced_compare
    report = (out / "report.md").read_text()
    for heading in (
        "## Structure under the named load cases",
        "## FSI at the validation condition",
        "## Bend-twist ratio",
    ):
        assert heading in report
    w1 = data["structure"]["tip-force:100@0.25"]["values"]["station_vertical_displacement_m"]["1d"]
    assert f"{1e3 * w1:.4g}" in report
    assert "speed-up" in report and "35.2" in report and "31.6" in report and "24.7" in report
    assert "![figure16](figure16_bend_twist.png)" in report
