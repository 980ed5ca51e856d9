"""Killing a worker, then the whole sweep, loses no finished case; a rerun completes the rest.

A sweep of 16 cases runs in a separate process group on a 2-worker LocalCluster. After a few cases we
SIGKILL the worker that ran one of them (the nanny restarts it and its case is retried), then SIGKILL
the whole group (client, scheduler, nannies, workers: an interrupted run). Every record written up to
then must still be there, complete and unchanged, and running the same sweep again (serially) must skip
exactly those and finish the others.

Nothing here depends on timing: a case finishes only with a permit that the test grants
(`sweep_functions.permitted_laminate_case`), and the test waits for the records of the permitted cases
(events) before it kills or interrupts, so exactly that many cases have finished, on a fast or a loaded
machine. The deadlines only guard against a hang.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from foilfsi.setup import load_setup
from foilfsi.sweeps import LocalClusterEngine, SerialEngine, Sweep, read_record, run_sweep
from sweep_functions import dying_once, grant_permits, permitted_laminate_case

# Sweeps in separate process groups that are killed and interrupted (a LocalCluster each): slow.
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
ALPHAS = (-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0)

DRIVER = textwrap.dedent(
    """
    import sys
    from foilfsi.sweeps import LocalClusterEngine, Sweep, run_sweep
    from foilfsi.setup import load_setup
    from sweep_functions import permitted_laminate_case

    if __name__ == "__main__":
        sweep = Sweep(load_setup(), {alphas}, (0.8, 1.2), (2.76,), out_dir=sys.argv[1])
        run_sweep(sweep, permitted_laminate_case, engine=LocalClusterEngine(workers=2), figures=False, progress=False)
    """
)


def _records(out: Path) -> dict[str, bytes]:
    """The stored case records (a writer's temporary file, ``.NAME.json.XXXX.part.json``, is not one)."""
    folder = out / "cases"
    return (
        {p.name: p.read_bytes() for p in folder.glob("*.json") if not p.name.startswith(".")} if folder.is_dir() else {}
    )


def _wait_for(out: Path, count: int, deadline: float) -> dict[str, bytes]:
    """The records once there are ``count`` of them (the deadline only guards against a hang)."""
    while time.monotonic() < deadline:
        found = _records(out)
        if len(found) >= count:
            return found
        time.sleep(0.05)
    raise AssertionError(f"fewer than {count} records after the deadline: {sorted(_records(out))}")


def _driver_environment(tmp_path: Path) -> tuple[dict[str, str], Path]:
    permits = tmp_path / "permits"
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(ROOT / "tests")]))
    environment["SWEEP_TEST_PERMITS"] = str(permits)
    return environment, permits


def test_killed_worker_and_interrupted_sweep_lose_no_finished_case(tmp_path: Path, monkeypatch) -> None:
    out = tmp_path / "out"
    script = tmp_path / "driver.py"
    script.write_text(DRIVER.format(alphas=ALPHAS))
    environment, permits = _driver_environment(tmp_path)
    grant_permits(permits, 2)
    driver = subprocess.Popen(
        [sys.executable, str(script), str(out)], env=environment, start_new_session=True, stderr=subprocess.PIPE
    )
    try:
        deadline = time.monotonic() + 120.0
        early = _wait_for(out, 2, deadline)  # the two permitted cases; the others wait for a permit
        victim = json.loads(next(iter(early.values())))["worker"]["pid"]
        os.kill(victim, signal.SIGKILL)  # a worker dies mid-sweep (in a case waiting for its permit)
        grant_permits(permits, 3)
        before_interrupt = _wait_for(out, 5, deadline)
        os.killpg(driver.pid, signal.SIGKILL)  # the whole sweep is interrupted
        driver.wait(timeout=10)
    finally:
        if driver.poll() is None:
            os.killpg(driver.pid, signal.SIGKILL)
            driver.wait(timeout=10)
        driver.stderr.close()
    survivors = _records(out)
    assert set(early) <= set(before_interrupt) == set(survivors)  # five permits: five finished cases
    assert all(survivors[name] == content for name, content in before_interrupt.items())
    assert all(read_record(out / "cases" / name)["status"] == "done" for name in survivors)

    # The rerun runs serially (same records as the workers write; it saves a cluster start-up).
    monkeypatch.delenv("SWEEP_TEST_PERMITS", raising=False)
    sweep = Sweep(load_setup(), ALPHAS, (0.8, 1.2), (2.76,), out_dir=out)
    outcome = run_sweep(sweep, permitted_laminate_case, engine=SerialEngine(), figures=False)
    assert outcome.n_skipped == len(survivors)
    assert outcome.n_run == 2 * len(ALPHAS) - len(survivors)
    assert outcome.n_done == 2 * len(ALPHAS)
    assert all((out / "cases" / name).read_bytes() == content for name, content in survivors.items())


def test_a_case_whose_worker_died_is_run_again_and_says_so(tmp_path: Path, monkeypatch) -> None:
    """dask runs the task of a dead worker again on the restarted one: the record lists both attempts."""
    monkeypatch.setenv("SWEEP_TEST_MARKERS", str(tmp_path))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT), str(ROOT / "tests")]))
    sweep = Sweep(load_setup(), (2.0, 4.0), (0.8,), (2.76,), out_dir=tmp_path / "out")
    outcome = run_sweep(sweep, dying_once, engine=LocalClusterEngine(workers=1), figures=False, progress=False)
    assert outcome.n_done == 2 and outcome.n_retried == 1
    retried = outcome.record("1d_U0.8_hc2.76_a+4")
    died = int((tmp_path / "1d_U0.8_hc2.76_a+4.died").read_text())
    assert retried["attempts"][0]["pid"] == died
    assert len(retried["attempts"]) == 2 and retried["attempts"][1]["pid"] == retried["worker"]["pid"] != died
    assert len(outcome.record("1d_U0.8_hc2.76_a+2")["attempts"]) == 1
    manifest = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert manifest["counts"]["retried"] == 1
    assert {entry["name"]: entry["attempts"] for entry in manifest["cases"]} == {
        "1d_U0.8_hc2.76_a+2": 1,
        "1d_U0.8_hc2.76_a+4": 2,
    }
    assert not list((tmp_path / "out").rglob(".*.attempts"))


def test_ctrl_c_of_the_client_keeps_the_tables_true_and_no_partial_file(tmp_path: Path) -> None:
    """After Ctrl-C the cluster is shut down; sweep.json and summary.csv call every stored case done."""
    out = tmp_path / "out"
    script = tmp_path / "driver.py"
    script.write_text(DRIVER.format(alphas=ALPHAS))
    environment, permits = _driver_environment(tmp_path)
    grant_permits(permits, 3)
    driver = subprocess.Popen(  # SIGINT as in a terminal's foreground job (see test_compare_command.py)
        [sys.executable, str(script), str(out)],
        env=environment,
        start_new_session=True,
        stderr=subprocess.PIPE,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        _wait_for(out, 3, time.monotonic() + 120.0)  # the three permitted cases; the others wait
        driver.send_signal(signal.SIGINT)  # to the client only: it shuts the cluster down
        driver.wait(timeout=120)
    finally:
        if driver.poll() is None:
            os.killpg(driver.pid, signal.SIGKILL)
            driver.wait(timeout=10)
        driver.stderr.close()
    stored = {Path(name).stem for name in _records(out) if read_record(out / "cases" / name)["status"] == "done"}
    manifest = json.loads((out / "sweep.json").read_text())
    status = {entry["name"]: entry["status"] for entry in manifest["cases"]}
    assert {name for name, state in status.items() if state == "done"} == stored
    assert manifest["counts"]["done"] == len(stored) == 3  # three permits: three finished cases
    with (out / "summary.csv").open() as table:
        rows = {row["name"]: row["status"] for row in csv.DictReader(table)}
    assert {name for name, state in rows.items() if state == "done"} == stored
    assert not [path.name for path in out.rglob("*") if ".part" in path.name or path.name.endswith(".attempts")]
    assert not (out / ".foilfsi.lock").exists()
