"""Resume, failure records, the summary table, the figures and the missing-dask message (serial engine).

The serial engine runs the same `execute_case` as the dask workers, so the storage rules tested here
are the ones of the distributed runs. The case functions are cheap but real (CLT of the skin, flow
numbers: tests/sweep_functions.py).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import sys
from pathlib import Path

import pytest

from foilfsi.cli import main
from foilfsi.setup import load_setup
from foilfsi.sweeps import (
    CaseState,
    LocalClusterEngine,
    SerialEngine,
    Sweep,
    read_record,
    record_path,
    run_sweep,
    sweep_cases,
)
from foilfsi.sweeps.figures import figure_data, write_figures
from foiltools.errors import InputError
from hydrofoil import laminate_stiffness
from round_off import EPS
from sweep_functions import failing_above_three_degrees, laminate_case

SETUP = load_setup()
CASE = SETUP.case


def _sweep(out: Path, **changes) -> Sweep:
    return dataclasses.replace(Sweep(SETUP, (2.0, 4.0), (0.8, 1.2), (1.0, 2.76), out_dir=out), **changes)


def _files(out: Path) -> dict[str, bytes]:
    # a writer's temporary file (.NAME.json.XXXX.part.json) is not a record
    return {path.name: path.read_bytes() for path in sorted((out / "cases").glob("*.json")) if path.name[0] != "."}


def test_failed_case_is_recorded_and_the_others_go_on(tmp_path: Path) -> None:
    """Cases above 3 deg raise ConvergenceError: their records hold type, message, traceback and history."""
    outcome = run_sweep(_sweep(tmp_path), failing_above_three_degrees, engine=SerialEngine(), figures=False)
    assert (outcome.n_done, outcome.n_failed) == (4, 4)
    failed = outcome.record("1d_U1.2_hc1_a+4")
    assert failed["status"] == "failed" and failed["result"] is None
    assert failed["error"]["type"] == "foiltools.errors.ConvergenceError"
    assert failed["error"]["message"] == "test: no convergence at alpha = 4 deg"
    assert "raise ConvergenceError" in failed["error"]["traceback"]
    assert failed["error"]["history"] == [{"iteration": 1}]
    done = read_record(record_path(tmp_path, "1d_U1.2_hc1_a+2"))
    stiffness = laminate_stiffness(CASE.skin.regions[0].laminate)
    assert done["status"] == "done" and done["result"]["d16_n_m"] == float(stiffness.d[0, 2])
    assert done["result"]["dynamic_pressure_pa"] == pytest.approx(0.5 * 1000.0 * 1.2**2, rel=4 * EPS)  # 3 products


def test_rerun_skips_finished_cases_and_retries_failed_ones(tmp_path: Path) -> None:
    first = run_sweep(_sweep(tmp_path), failing_above_three_degrees, engine=SerialEngine(), figures=False)
    before = _files(tmp_path)
    second = run_sweep(_sweep(tmp_path), failing_above_three_degrees, engine=SerialEngine(), figures=False)
    assert [s.value for s in second.states_before] == ["finished" if a == 2.0 else "failed" for a in (2.0, 4.0) * 4]
    assert (second.n_skipped, second.n_run) == (4, 4)
    after = _files(tmp_path)
    finished = [c.name + ".json" for c, r in zip(first.cases, first.records, strict=True) if r["status"] == "done"]
    assert all(after[name] == before[name] for name in finished)  # not rewritten
    manifest = json.loads(second.manifest_path.read_text())
    assert manifest["counts"] == {"cases": 8, "skipped": 4, "done": 4, "failed": 4, "pending": 0, "retried": 0}


def test_changed_case_is_not_skipped(tmp_path: Path) -> None:
    """A changed setting changes every key: the stored results are stale and run again."""
    run_sweep(_sweep(tmp_path), laminate_case, engine=SerialEngine(), figures=False)
    changed = SETUP.replaced(coupling=dataclasses.replace(SETUP.coupling, max_iterations=12))
    outcome = run_sweep(_sweep(tmp_path, setup=changed), laminate_case, engine=SerialEngine(), figures=False)
    assert set(outcome.states_before) == {CaseState.CHANGED}
    assert outcome.n_run == 8 and outcome.n_done == 8
    # Another lay-up gives other names (new cases), and another function other keys.
    other = run_sweep(
        _sweep(tmp_path, setup=changed), failing_above_three_degrees, engine=SerialEngine(), figures=False
    )
    assert set(other.states_before) == {CaseState.CHANGED}


def test_damaged_or_partial_files_are_rerun(tmp_path: Path) -> None:
    """A truncated record reruns; temporary files of killed writers are removed."""
    run_sweep(_sweep(tmp_path), laminate_case, engine=SerialEngine(), figures=False)
    damaged = record_path(tmp_path, "1d_U0.8_hc1_a+2")
    damaged.write_text(damaged.read_text()[:100])
    leftover = tmp_path / "cases" / ".1d_U0.8_hc1_a+4.json.abc123.part.json"
    leftover.write_text("{")
    outcome = run_sweep(_sweep(tmp_path), laminate_case, engine=SerialEngine(), figures=False)
    assert outcome.n_run == 1 and outcome.states_before[0] is CaseState.MISSING
    assert read_record(damaged)["status"] == "done"
    assert not leftover.exists()


def test_summary_csv_holds_every_case_value_for_value(tmp_path: Path) -> None:
    outcome = run_sweep(_sweep(tmp_path), failing_above_three_degrees, engine=SerialEngine(), figures=False)
    with outcome.summary_path.open() as handle:
        rows = list(csv.DictReader(handle))
    assert [row["name"] for row in rows] == [case.name for case in outcome.cases]
    for row, record in zip(rows, outcome.records, strict=True):
        assert row["status"] == record["status"]
        assert float(row["speed_m_s"]) == record["parameters"]["speed_m_s"]
        if record["status"] == "done":
            assert float(row["result.d11_n_m"]) == record["result"]["d11_n_m"]  # repr: every digit kept
            assert float(row["result.froude_depth"]) == record["result"]["froude_depth"]
        else:
            assert row["error"] == "foiltools.errors.ConvergenceError: test: no convergence at alpha = 4 deg"
            assert row["result.d11_n_m"] == ""


def _synthetic_records(sweep: Sweep) -> list[dict]:
    """Records with the fsi contract's keys, values coding the parameters (to check what is plotted)."""
    records = []
    for case in sweep_cases(sweep):
        cl = 0.1 * case.alpha_deg + case.speed + 0.01 * case.depth_ratio + 0.001 * (case.layup_angle_deg or 0)
        station = {"twist_deg": 10 * cl, "vertical_displacement_m": 1e-3 * cl, "y_m": 1.19}
        failed = case.alpha_deg == 4.0 and case.depth_ratio == 0.5 and case.speed == 1.2
        records.append(
            {
                "status": "failed" if failed else "done",
                "result": None if failed else {"cl": cl, "relative": {"station": station}},
            }
        )
    return records


def test_figures_plot_the_papers_series(tmp_path: Path) -> None:
    """Fig. 12 at the deepest h/c, Figs. 13-14 at alpha = 4 deg, the lay-up figure; failed cases leave gaps."""
    sweep = Sweep(
        SETUP, (-4.0, 0.0, 4.0), (0.8, 1.2), (0.5, 1.0, 2.76), layup_angles_deg=(-30.0, 0.0), out_dir=tmp_path
    )
    cases, records = sweep_cases(sweep), _synthetic_records(sweep)
    figures = {f.file_name: f for f in figure_data(sweep, cases, records)}
    assert set(figures) == {"cl_alpha.png", "cl_depth.png", "deformation_depth.png", "layup.png"}
    ((_, series),) = figures["cl_alpha.png"].panels
    x, y = series["U = 1.2 m/s, UD -30 deg"]
    assert x == (-4.0, 0.0, 4.0)
    assert y == pytest.approx([0.1 * a + 1.2 + 0.0276 - 0.03 for a in x], rel=16 * EPS)  # sums of 4 terms
    _, series = figures["cl_depth.png"].panels[0]
    assert series["U = 1.2 m/s, UD +0 deg"][0] == (1.0, 2.76)  # h/c = 0.5 failed at 1.2 m/s
    assert series["U = 0.8 m/s, UD +0 deg"][0] == (0.5, 1.0, 2.76)
    (twist_label, _), (_, displacement) = figures["deformation_depth.png"].panels
    assert "twist" in twist_label
    assert displacement["U = 0.8 m/s, UD -30 deg"][1] == pytest.approx(
        [1e-3 * (0.4 + 0.8 + 0.01 * h - 0.03) * 1e3 for h in (0.5, 1.0, 2.76)], rel=16 * EPS
    )  # plotted in mm (sums of 4 terms and 2 scalings)
    cl_layup = figures["layup.png"].panels[0][1]["U = 0.8 m/s"]
    assert cl_layup[0] == (-30.0, 0.0)
    paths = write_figures(sweep, cases, records, tmp_path)
    import matplotlib.image

    assert sorted(p.name for p in paths) == ["cl_alpha.png", "cl_depth.png", "deformation_depth.png", "layup.png"]
    assert all(p.parent == tmp_path and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in paths)
    height, width, _ = matplotlib.image.imread(tmp_path / "deformation_depth.png").shape
    assert (width, height) == (1200, 480)  # two panels of 5 x 4 in at 120 dpi


def test_figures_need_two_values_and_the_quantities(tmp_path: Path) -> None:
    sweep = Sweep(SETUP, (4.0,), (0.8,), (1.0, 2.76), out_dir=tmp_path)
    cases = sweep_cases(sweep)
    plain = [{"status": "done", "result": {"d11": 1.0}} for _ in cases]
    assert figure_data(sweep, cases, plain) == ()
    names = [f.file_name for f in figure_data(sweep, cases, _synthetic_records(sweep))]
    assert names == ["cl_depth.png", "deformation_depth.png"]


def test_missing_dask_names_the_install_command(tmp_path: Path, monkeypatch, capsys) -> None:
    """Without dask.distributed, `foilfsi sweep` exits 2 naming ``pip install 'foilfsi[dist]'``."""
    for name in ("dask.distributed", "distributed"):
        monkeypatch.setitem(sys.modules, name, None)  # import raises ImportError
    code = main(["sweep", "--alpha", "4", "--out", str(tmp_path / "out")])
    error = capsys.readouterr().err
    assert code == 2 and error.count("\n") == 1
    assert "pip install 'foilfsi[dist]'" in error
    with pytest.raises(InputError, match=r"foilfsi\[dist\]"):
        run_sweep(_sweep(tmp_path), laminate_case, engine=LocalClusterEngine(workers=1))
    # The serial engine needs no dask.
    assert run_sweep(_sweep(tmp_path), laminate_case, engine=SerialEngine(), figures=False).n_done == 8
