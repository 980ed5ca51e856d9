"""A sweep on a scheduler and a worker started as separate processes on loopback.

``dask scheduler --host 127.0.0.1 --port P --no-dashboard`` and ``dask worker tcp://127.0.0.1:P
--nworkers 1 --nthreads 1`` run with PYTHONPATH set to src and tests: the scheduler, not only the
worker, must import the task's module (it deserialises the task graph). ``foilfsi sweep --scheduler``
then runs the cases there; a case function the cluster cannot import is refused with one line.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from foilfsi.cli import main
from foilfsi.setup import load_setup
from foilfsi.sweeps import SerialEngine, Sweep, run_sweep
from sweep_functions import laminate_case

ROOT = Path(__file__).resolve().parents[1]
DASK = Path(sys.executable).with_name("dask")


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory) -> Iterator[tuple[str, int]]:
    """A scheduler and one single-threaded worker in their own process groups; killed at the end.

    The fixture waits until the worker has joined the scheduler (an event), so that the tests do not
    depend on how fast the two processes start on a loaded machine (the command itself waits only
    its 30 s connection timeout); the 300 s deadline only guards against a hang."""
    folder = tmp_path_factory.mktemp("cluster")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(ROOT / "tests")]))
    commands = [
        [str(DASK), "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
        [str(DASK), "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
         "--local-directory", str(folder / "worker")],
    ]  # fmt: skip
    processes = []
    try:
        for index, command in enumerate(commands):
            log = (folder / f"process{index}.log").open("w")
            processes.append(
                subprocess.Popen(command, env=environment, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
            )
        from dask.distributed import Client

        with Client(address, timeout=300) as client:  # retries until the scheduler listens
            client.wait_for_workers(1, timeout=300)
        yield address, processes[1].pid
    finally:
        for process in reversed(processes):
            os.killpg(process.pid, signal.SIGTERM)
        for process in processes:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(timeout=10)


def test_sweep_on_a_separate_scheduler_and_worker(scheduler, tmp_path: Path, capsys) -> None:
    """The worker process runs every case and writes its records; they equal the serial results."""
    address, worker_group = scheduler
    out = tmp_path / "out"
    arguments = ["sweep", "--scheduler", address, "--function", "sweep_functions:laminate_case",
                 "--alpha", "0,4", "--speed", "0.8", "--depth-ratio", "1,2.76", "--out", str(out), "--json"]  # fmt: skip
    code = main(arguments)
    outcome = json.loads(capsys.readouterr().out)
    assert code == 0
    assert (outcome["n_cases"], outcome["done"], outcome["failed"]) == (4, 4, 0)
    assert outcome["engine"] == f"dask scheduler at {address}"
    serial = run_sweep(
        Sweep(load_setup(), (0.0, 4.0), (0.8,), (1.0, 2.76), out_dir=tmp_path / "serial"),
        laminate_case,
        engine=SerialEngine(),
        figures=False,
    )
    for case, expected in zip(serial.cases, serial.records, strict=True):
        record = json.loads((out / "cases" / f"{case.name}.json").read_text())
        assert record["worker"]["pid"] not in {os.getpid(), worker_group}  # the worker, not its nanny
        assert {k: v for k, v in record["result"].items() if k != "execution"} == {
            k: v for k, v in expected["result"].items() if k != "execution"
        }
        assert record["key"] == expected["key"]
    # Run again: everything is finished, nothing is sent to the cluster.
    assert main([*arguments[:-1], "--no-figures"]) == 0
    assert "4 already finished, 0 run" in capsys.readouterr().out


def test_case_function_the_cluster_cannot_import_is_refused(scheduler, tmp_path: Path, monkeypatch, capsys) -> None:
    """A module only the client sees: exit 2, one line naming the module and the fix."""
    address, _ = scheduler
    (tmp_path / "client_only_cases.py").write_text(
        "from sweep_functions import laminate_case\n\n\ndef cheap(case, recording):\n"
        "    return laminate_case(case, recording)\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    code = main(["sweep", "--scheduler", address, "--function", "client_only_cases:cheap", "--alpha", "4",
                 "--speed", "0.8", "--depth-ratio", "2.76", "--out", str(tmp_path / "out")])  # fmt: skip
    error = capsys.readouterr().err
    assert code == 2 and error.count("\n") == 1
    assert "the scheduler at" in error and "client_only_cases" in error and "PYTHONPATH" in error
