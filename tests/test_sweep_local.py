"""A sweep on a dask LocalCluster gives the serial results value for value.

The cluster is the default engine: worker processes with one thread each (BLAS pinned to one thread by
the nanny), a memory limit per worker from the machine's memory, scratch space inside the output
folder. Results are compared exactly, except where the case ran and how long it took.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from foilfsi.setup import load_setup
from foilfsi.sweeps import (
    LocalClusterEngine,
    SerialEngine,
    Sweep,
    read_record,
    record_path,
    run_sweep,
    worker_memory_limit,
)
from foilfsi.sweeps.fsi import run_fsi_case
from sweep_functions import cheap_fsi_setup, failing_above_three_degrees

ROOT = Path(__file__).resolve().parents[1]

SETUP = load_setup()
CASE = SETUP.case


def _physics(record: dict[str, Any]) -> dict[str, Any]:
    """A record without the keys that depend on where and when it ran."""
    assert len(record["attempts"]) == 1  # no worker died
    kept = {k: v for k, v in record.items() if k not in {"worker", "started_at", "finished_at", "time_s", "attempts"}}
    if kept.get("result"):
        kept["result"] = {k: v for k, v in kept["result"].items() if k != "execution"}
    if kept.get("error"):
        kept["error"] = {k: v for k, v in kept["error"].items() if k != "traceback"}
    return kept


def test_local_cluster_matches_serial_with_failures(tmp_path: Path) -> None:
    """8 cases (2 lay-ups x 2 speeds x 2 angles), 2 failing: the cluster's records equal the serial ones."""
    sweep = Sweep(SETUP, (2.0, 4.0), (0.8, 1.2), (2.76,), layup_angles_deg=(-30.0, 10.0), out_dir=tmp_path / "dask")
    distributed = run_sweep(sweep, failing_above_three_degrees, engine=LocalClusterEngine(workers=2), figures=False)
    serial = run_sweep(
        Sweep(SETUP, (2.0, 4.0), (0.8, 1.2), (2.76,), layup_angles_deg=(-30.0, 10.0), out_dir=tmp_path / "serial"),
        failing_above_three_degrees,
        engine=SerialEngine(),
        figures=False,
    )
    assert (distributed.n_done, distributed.n_failed) == (4, 4)
    assert [_physics(r) for r in distributed.records] == [_physics(r) for r in serial.records]
    # The distributed records come from worker processes with one thread, a memory limit and scratch space.
    ran = [r for r in distributed.records if r["status"] == "done"]
    facts = [r["result"]["execution"] for r in ran]
    assert all(r["worker"]["pid"] != os.getpid() for r in distributed.records)
    assert all(f["nthreads"] == 1 and f["omp_num_threads"] == f["numba_num_threads"] == "1" for f in facts)
    assert {f["memory_limit"] for f in facts} == {worker_memory_limit(2)}
    assert all(Path(f["local_directory"]).is_relative_to(tmp_path / "dask" / ".dask") for f in facts)
    assert all(r["worker"]["pid"] == os.getpid() for r in serial.records)


def _without_timings(value: Any) -> Any:
    """Drop every ``time_s`` entry (wall times differ from run to run), at any depth."""
    if isinstance(value, dict):
        return {k: _without_timings(v) for k, v in value.items() if k != "time_s"}
    if isinstance(value, list):
        return [_without_timings(v) for v in value]
    return value


SERIAL_REFERENCE = """
import sys, warnings
warnings.simplefilter("ignore")
from foilfsi.sweeps import SerialEngine, Sweep, run_sweep
from foilfsi.sweeps.fsi import run_fsi_case
from foilfsi.setup import load_setup
from sweep_functions import cheap_fsi_setup
run_sweep(Sweep(cheap_fsi_setup(load_setup()), (0.0, 4.0), (0.8, 1.2), (2.76,), out_dir=sys.argv[1]),
          run_fsi_case, engine=SerialEngine(), figures=False, progress=False)
"""


@pytest.mark.slow  # a 2-worker LocalCluster and a serial reference subprocess: about 20 s
@pytest.mark.filterwarnings("ignore::UserWarning")  # the coarse free surface resolves the waves poorly
def test_real_1d_fsi_cases_on_a_local_cluster_match_serial(tmp_path: Path, headless_viewer) -> None:
    """4 coupled 1D FSI cases (2 angles x 2 speeds, h/c = 2.76): cluster records == serial records.

    Every case also writes its rerun recording (`foilfsi.recording.record_fsi`).

    The serial reference runs in a process with one BLAS and one numba thread, as the workers do:
    with more threads the reductions add in another order, the structural displacements change in
    the 15th digit and the BEM's iterative re-solves carry that to about 1e-9 in the forces.
    """
    distributed = run_sweep(
        Sweep(cheap_fsi_setup(SETUP), (0.0, 4.0), (0.8, 1.2), (2.76,), out_dir=tmp_path / "dask"),
        run_fsi_case,
        engine=LocalClusterEngine(workers=2),
        figures=False,
    )
    single_thread = {name: "1" for name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")}
    environment = dict(
        os.environ,
        **single_thread,
        NUMBA_NUM_THREADS="1",
        PYTHONPATH=os.pathsep.join([str(ROOT), str(ROOT / "tests")]),
    )
    subprocess.run(
        [sys.executable, "-c", SERIAL_REFERENCE, str(tmp_path / "serial")], env=environment, check=True, timeout=300
    )
    serial = [read_record(record_path(tmp_path / "serial", case.name)) for case in distributed.cases]
    assert distributed.n_done == 4 and all(r["status"] == "done" for r in serial)
    assert [_without_timings(_physics(r)) for r in distributed.records] == [
        _without_timings(_physics(r)) for r in serial
    ]
    first = serial[0]["result"]
    from conftest import assert_stopping_rule_holds

    assert_stopping_rule_holds(first, SETUP.coupling)
    # Lift grows with the angle at both speeds (and the record holds the fsi contract's keys).
    cl = {(r["parameters"]["speed_m_s"], r["parameters"]["alpha_deg"]): r["result"]["cl"] for r in serial}
    assert cl[(0.8, 4.0)] > cl[(0.8, 0.0)] and cl[(1.2, 4.0)] > cl[(1.2, 0.0)]
    assert set(first["relative"]["station"]) == {"y_m", "vertical_displacement_m", "twist_deg"}
    # Each case's rerun recording was written by its worker, beside its record; it holds the history.
    from foilfsi.recording import read_series

    for record in distributed.records:
        path = tmp_path / "dask" / "cases" / record["recording"]
        assert record["recording"] == f"{record['name']}.rrd" and path.is_file()
    last = distributed.records[-1]
    iterations, forces = read_series(tmp_path / "dask" / "cases" / last["recording"], "/fsi/history/force_n/force_n")
    history = last["result"]["history"]
    assert iterations.tolist() == [row["iteration"] for row in history]
    assert forces.tolist() == [row["force_n"] for row in history]
    from conftest import assert_opens_in_the_viewer

    for record in distributed.records:  # each case's recording opens in the real viewer
        assert_opens_in_the_viewer(headless_viewer, tmp_path / "dask" / "cases" / record["recording"])
