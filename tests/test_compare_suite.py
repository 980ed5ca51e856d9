"""The 3D-vs-1D benchmark suite: the embedded cases, the verdict rule, and a one-case run end to end."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from foilfsi.studies import suite
from foilfsi.studies.compare.analysis import FsiComparison, FsiRow, StructureComparison
from foilfsi.studies.compare.outcomes import PerModel
from hydrofoil import laminate_stiffness, load_case
from round_off import EPS


def test_suite_cases_are_embedded_and_differ_as_documented() -> None:
    """Each case loads and changes what its file says (and nothing of the foil's size)."""
    paper = load_case("ifremer-naca0015")
    cases = {name: load_case(name) for name in suite.SUITE_CASES}
    for case in cases.values():
        assert case.foil.chord == paper.foil.chord and case.foil.span == paper.foil.span
    angles = {name: [p.angle_deg for p in c.skin.regions[0].laminate.plies] for name, c in cases.items()}
    assert angles["naca0015-ud0"] == [0.0, 0.0]
    assert angles["naca0015-ud-plus30"] == [0.0, 30.0]
    assert angles["naca0015-ud-pm45"] == [0.0, 45.0, -45.0]
    # the skin's extension-shear coupling A16 makes the section's bend-twist coupling (the skins carry
    # the bending as membranes); a balanced +-45 pair cancels it, a 0 deg ply has none (to the round-off
    # of ply terms of the paper's A16 size: 64 eps), and +30 deg mirrors -30 deg
    a16 = {name: abs(laminate_stiffness(c.skin.regions[0].laminate).a[0, 2]) for name, c in cases.items()}
    round_off = 64 * EPS * a16["ifremer-naca0015"]
    assert a16["naca0015-ud-pm45"] == pytest.approx(0.0, abs=round_off)
    assert a16["naca0015-ud0"] == pytest.approx(0.0, abs=round_off)
    assert a16["naca0015-ud-plus30"] == pytest.approx(a16["ifremer-naca0015"], abs=round_off)
    carbon = cases["naca0015-carbon"].skin.regions[0].laminate.plies
    assert {p.material.name for p in carbon} == {"carbon-epoxy"} and carbon[1].material.e1 == 181.0e9
    assert cases["naca0015-stiff-foam"].core.e1 == pytest.approx(10.0 * paper.core.e1)
    assert cases["naca0015-tapered"].foil.tip_chord_ratio == 0.5


def _entry(load: str, w1: float, w3: float, t1: float, t3: float) -> StructureComparison:
    """A structural comparison with the station values the verdict reads (the rest is not used)."""
    nothing = PerModel(math.nan, math.nan)
    return StructureComparison(
        load=load,
        station_y=1.19,
        station_vertical_displacement=PerModel(w1, w3),
        station_twist_deg=PerModel(t1, t3),
        tip_vertical_displacement=nothing,
        tip_twist_deg=nothing,
        time_s=nothing,
        n_dofs=PerModel(0, 0),
        spanwise=None,  # type: ignore[arg-type]
        records=None,  # type: ignore[arg-type]
    )


def _fsi(w1: float, w3: float, t1: float, t3: float) -> FsiComparison:
    """One FSI angle with these relative station responses and equal C_L."""
    nothing = PerModel(math.nan, math.nan)
    row = FsiRow(
        alpha_deg=4.0,
        vertical_displacement=PerModel(w1, w3),
        twist_deg=PerModel(t1, t3),
        cl=PerModel(0.5, 0.5),
        iterations=PerModel(4, 4),
        time_s=nothing,
        structure_time_s=nothing,
        largest_response=(abs(w3), abs(t3)),
    )
    return FsiComparison(series=None, rows=(row,), structure_setup_s=nothing, runs=None)  # type: ignore[arg-type]


def test_verdict_normalises_by_the_case_scale() -> None:
    """Structure: |1D - 3D| over the largest 3D response of the loads; a near-zero twist does not explode."""
    loads = (
        _entry("reference", 0.0210, 0.0200, -0.100, 0.019),  # uncoupled lay-up: buoyancy barely twists it
        _entry("tip-torque:5", 0.001, 0.001, 1.20, 1.14),
    )
    result = suite.verdict(loads, None)
    measures = result.measures
    assert measures.scale["twist"] == pytest.approx(1.14)
    assert measures.structure["twist"] == (pytest.approx(0.119 / 1.14), "reference")
    assert measures.structure["vertical_displacement"][0] == pytest.approx(0.001 / 0.020)
    assert result.label == "not good enough" and result.worst_at == "station twist under reference"


def test_verdict_thresholds_and_the_fsi_floor() -> None:
    loads = (_entry("tip-force:100@0.25", 0.102, 0.100, 6.2, 6.0),)  # 2 % and 3.3 % of the scale
    assert suite.verdict(loads, None).label == "good"
    # FSI relative to its own response (0.052 vs 0.050: 4 %; twist 1.25 vs 1.16: 7.8 %): marginal
    marginal = suite.verdict(loads, _fsi(0.052, 0.050, 1.25, 1.16))
    assert marginal.label == "marginal" and marginal.worst_at == "FSI station twist"
    # a tiny FSI twist (0.04 deg, under 10 % of the 6 deg scale) is compared against the floor 0.6 deg
    floored = suite.verdict(loads, _fsi(0.052, 0.050, 0.046, 0.040))
    assert floored.measures.fsi["twist"] == pytest.approx(0.006 / 0.6)
    # and against 0.1 deg when the case's scale is small too (a torsion-stiff lay-up)
    stiff = (_entry("tip-torque:5", 0.001, 0.001, 0.40, 0.39),)
    assert suite.verdict(stiff, _fsi(0.05, 0.05, 0.040, 0.035)).measures.fsi["twist"] == pytest.approx(0.05)
    assert suite.verdict((_entry("reference", math.nan, math.nan, math.nan, math.nan),), None).label == "not compared"


def test_one_case_suite_run_writes_the_summary(tmp_path: Path, headless_viewer) -> None:
    """The suite on the reduced paper foil only: suite.json, suite.md and suite.rrd (which the rerun viewer
    opens without an error), a verdict."""
    from conftest import assert_opens_in_the_viewer, coarse_case_file
    from foilfsi import recording

    case_file = coarse_case_file(tmp_path)
    out = tmp_path / "suite"
    out.mkdir()
    run = suite.run_suite(out, quick=True, cases=[str(case_file)])
    assert {p.name for p in out.iterdir()} >= {"suite.json", "suite.md", "suite.rrd", "stages", "vtu"}
    stored = json.loads((out / "suite.json").read_text())
    (row,) = stored["summary"]["rows"]
    # the label follows from the row's worst difference and the documented thresholds (6 % good, 10 % marginal)
    measures = ("worst_station_displacement", "worst_station_twist", "fsi_displacement", "fsi_twist", "fsi_cl")
    worst = max(row[name] for name in measures if row[name] is not None and math.isfinite(row[name]))
    assert row["verdict"] == ("good" if worst <= 0.06 else "marginal" if worst <= 0.10 else "not good enough")
    assert stored["summary"]["conclusion"]
    # a ratio of wall times: its size depends on the machine's load (the benchmarks measure it)
    assert math.isfinite(row["structure_speedup"]) and row["structure_speedup"] > 0.0
    assert "| reduced-naca0015 |" in (out / "suite.md").read_text()
    (values,) = recording.read_component(
        out / "suite.rrd", "/summary/worst_difference_pct/station_displacement", "BarChart:values"
    )
    assert values[0] == pytest.approx(100 * row["worst_station_displacement"])
    assert stored["cases"]["reduced-naca0015"]["fsi_alpha_deg"] == [4.0] == list(run.result.cases[0].angles)
    assert_opens_in_the_viewer(headless_viewer, out / "suite.rrd", tmp_path / "suite.png")
