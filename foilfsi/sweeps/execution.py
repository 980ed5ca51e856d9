"""Running a sweep: serially, on a local dask cluster, or on an existing dask scheduler.

The unit of work is a **case function** ``function(case: SweepCase, recording: Path) -> dict``: it
computes one case and returns a JSON-able dict (it may raise; it may write its rerun recording at
``recording``, atomically). `execute_case` wraps it where it runs (in the dask worker): it times the
call, turns an exception into a failure record (type, message, traceback and, for a
`ConvergenceError`, the history) and writes the record atomically into the output folder before
returning it. A killed worker or an interrupted client therefore loses no finished case.

`run_sweep` decides what is left to do (`foilfsi.sweeps.storage`: finished cases are skipped),
distributes it with the chosen engine, drives a progress display from ``as_completed``, and writes the
summary table, ``sweep.json`` and the figures.

Engines (strategy objects): `SerialEngine` (this process, one case after the other, with the same
records as the distributed runs), `LocalClusterEngine` (dask ``LocalCluster``: worker processes with
one thread each, BLAS and numba included, a memory limit per worker from the machine's memory, no
dashboard, scratch space inside the output folder; Ctrl-C reaches only the client, which shuts the
cluster down) and `SchedulerEngine` (a running ``dask scheduler``; the scheduler and every
worker must be able to import foilfsi, and the workers must see the output folder or the client
writes the records it receives).
"""

from __future__ import annotations

import datetime
import importlib
import json
import logging
import os
import signal
import socket
import sys
import threading
import time
import traceback
import uuid
from collections.abc import Callable, Generator, Iterator, Mapping, Sequence
from contextlib import closing
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any, Protocol

from foilfsi.sweeps.definition import Sweep, SweepCase, case_key, function_identifier, sweep_cases
from foilfsi.sweeps.storage import (
    RECORD_FORMAT,
    SUMMARY_FILE,
    CaseState,
    attempts_path,
    case_state,
    read_record,
    record_path,
    recording_path,
    remove_attempt_files,
    summary_rows,
    write_summary_csv,
)
from foiltools.errors import ConvergenceError, InputError
from foiltools.files import claimed_directory, remove_partial_files, to_jsonable, write_json_atomically
from foiltools.machine import usable_memory_bytes

__all__ = [
    "DASK_INSTALL_HINT",
    "MANIFEST_FILE",
    "CaseFunction",
    "Engine",
    "LocalClusterEngine",
    "SchedulerEngine",
    "SerialEngine",
    "SweepOutcome",
    "execute_case",
    "require_distributed",
    "run_sweep",
    "usable_cores",
    "usable_memory_bytes",
    "worker_memory_limit",
]

MANIFEST_FILE = "sweep.json"
DASK_INSTALL_HINT = "pip install 'foilfsi[dist]'"
_LOCAL_DIRECTORY = ".dask"


class CaseFunction(Protocol):
    """Computes one case: ``function(case, recording) -> JSON-able dict``; may raise.

    ``recording`` is where the function may write the case's rerun recording (atomically).
    """

    def __call__(self, case: SweepCase, recording: Path) -> Mapping[str, Any]:
        """Run one case, write its recording at ``recording``, return its JSON-ready record."""
        ...


# --- engines -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SerialEngine:
    """Every case in this process, one after the other (same records as the distributed engines)."""

    def describe(self) -> str:
        """One line for reports."""
        return "serial (this process)"


@dataclass(frozen=True)
class LocalClusterEngine:
    """A dask ``LocalCluster`` on this machine.

    Attributes
    ----------
    workers
        Worker processes (one thread each); None for the usable cores (`usable_cores`). Never more
        workers than cases are started.
    memory_limit_bytes
        Memory limit of each worker (dask pauses a worker at 80 % and restarts it at 95 %); None for
        `worker_memory_limit` (the machine's memory shared by the workers).
    """

    workers: int | None = None
    memory_limit_bytes: int | None = None

    def __post_init__(self) -> None:
        if self.workers is not None and not (isinstance(self.workers, int) and self.workers >= 1):
            raise InputError("--workers", f"expected an integer >= 1, got {self.workers!r}")
        if self.memory_limit_bytes is not None and self.memory_limit_bytes <= 0:
            raise InputError("memory_limit_bytes", f"expected a limit > 0 bytes, got {self.memory_limit_bytes}")

    def describe(self) -> str:
        """One line for reports."""
        workers = self.workers or usable_cores()
        limit = self.memory_limit_bytes or worker_memory_limit(workers)
        return f"dask LocalCluster, {workers} worker(s) x 1 thread, memory limit {limit / 2**30:.3g} GiB per worker"


@dataclass(frozen=True)
class SchedulerEngine:
    """An existing dask scheduler (``dask scheduler`` + ``dask worker ADDRESS``).

    Attributes
    ----------
    address
        The scheduler's address, e.g. ``tcp://10.0.0.5:8786``.
    timeout_s
        How long to wait for the connection and for the first worker, s.
    """

    address: str
    timeout_s: float = 30.0

    def __post_init__(self) -> None:
        if not isinstance(self.address, str) or not self.address.strip() or " " in self.address.strip():
            raise InputError("--scheduler", f"expected an address like tcp://HOST:PORT, got {self.address!r}")
        if not self.timeout_s > 0:
            raise InputError("scheduler timeout", f"expected a timeout > 0 s, got {self.timeout_s}")

    def describe(self) -> str:
        """One line for reports."""
        return f"dask scheduler at {self.address}"


Engine = SerialEngine | LocalClusterEngine | SchedulerEngine


def usable_cores() -> int:
    """Cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def worker_memory_limit(workers: int) -> int:
    """The memory limit of each of ``workers`` workers sharing this machine, bytes."""
    return usable_memory_bytes() // max(1, workers)


def require_distributed() -> None:
    """Check that dask.distributed can be imported.

    Raises
    ------
    InputError
        When it is missing, naming the install command.
    """
    try:
        import dask.distributed  # noqa: F401
    except ImportError as error:
        raise InputError(
            "dask.distributed",
            f"not installed ({error}); sweeps run on dask.distributed, install it with: {DASK_INSTALL_HINT}",
        ) from None


# --- the work done in a worker ---------------------------------------------------------------------


def _now() -> str:
    return datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")


def _error_record(error: BaseException, text: str) -> dict[str, Any]:
    record: dict[str, Any] = {
        "type": f"{type(error).__module__}.{type(error).__qualname__}",
        "message": str(error),
        "traceback": text,
    }
    if isinstance(error, ConvergenceError):
        record["history"] = to_jsonable(error.history)
    if isinstance(error, InputError):
        record["field"] = error.field
    return record


def _base_record(function: Callable[..., Any], case: SweepCase, key: str) -> dict[str, Any]:
    return {
        "format": RECORD_FORMAT,
        "name": case.name,
        "index": case.index,
        "key": key,
        "case": case.case.name,
        "function": function_identifier(function),
        "parameters": case.parameters(),
        "foilfsi_version": _version(),
    }


def _version() -> str:
    try:
        return metadata.version("foilfsi")
    except metadata.PackageNotFoundError:
        return "unknown (not installed)"


def execute_case(function: CaseFunction, case: SweepCase, key: str, out_dir: str) -> dict[str, Any]:
    """Run one case where it is scheduled and store its record; returns the record.

    Parameters
    ----------
    function
        The case function.
    case
        The case.
    key
        Its `foilfsi.sweeps.definition.case_key`, stored in the record.
    out_dir
        The sweep's output folder (as seen by this process).

    Returns
    -------
    dict
        ``{"format", "name", "index", "key", "case", "function", "parameters", "status": "done" |
        "failed", "result": dict | None, "error": {"type", "message", "traceback"} | None,
        "recording": file name | None, "worker": {"host", "pid"}, "started_at", "finished_at",
        "time_s"}``. Exceptions of the case function end up in ``error``; only a failure to write
        the record propagates.
    """
    recording = recording_path(Path(out_dir), case.name)
    recording.unlink(missing_ok=True)  # a recording of earlier inputs must not pass for this one
    record = _base_record(function, case, key)
    record["started_at"] = _now()
    attempts = _note_attempt(Path(out_dir), case.name, record["started_at"])
    start = time.perf_counter()
    try:
        result = to_jsonable(dict(function(case, recording)))
        json.dumps(result)  # a result that cannot be stored is a failure of the case, not of the sweep
        record.update(status="done", result=result, error=None)
    except Exception as error:
        record.update(status="failed", result=None, error=_error_record(error, traceback.format_exc()))
    record["time_s"] = time.perf_counter() - start
    record["finished_at"] = _now()
    record["recording"] = recording.name if recording.is_file() else None
    record["worker"] = {"host": socket.gethostname(), "pid": os.getpid()}
    record["attempts"] = attempts
    write_json_atomically(record_path(Path(out_dir), case.name), record)
    attempts_path(Path(out_dir), case.name).unlink(missing_ok=True)
    return record


def _note_attempt(out_dir: Path, name: str, started_at: str) -> list[dict[str, Any]]:
    """Add this attempt to the case's attempt file; returns every attempt so far, this one last.

    A case whose worker died mid-case is run again by dask on another worker: the earlier attempts
    found in the file are the ones that did not finish, and the record reports them.
    """
    path = attempts_path(out_dir, name)
    try:
        earlier = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        earlier = []
    attempts = [
        *(earlier if isinstance(earlier, list) else []),
        {"host": socket.gethostname(), "pid": os.getpid(), "started_at": started_at},
    ]
    write_json_atomically(path, attempts)
    return attempts


def _client_failure_record(
    function: Callable[..., Any], case: SweepCase, key: str, error: BaseException, out_dir: Path
) -> dict:
    """The record of a case whose task failed outside the case function (e.g. its worker died)."""
    record = _base_record(function, case, key)
    text = "".join(traceback.format_exception(error))
    record.update(status="failed", result=None, error=_error_record(error, text), recording=None)
    record.update(started_at=None, finished_at=_now(), time_s=None, worker=None)
    path = attempts_path(out_dir, case.name)
    try:
        record["attempts"] = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        record["attempts"] = []
    return record


# --- engines at work ---------------------------------------------------------------------------------

_Tasks = Sequence[tuple[SweepCase, str]]


def _serial_results(function: CaseFunction, tasks: _Tasks, out_dir: Path) -> Iterator[dict[str, Any]]:
    for case, key in tasks:
        yield execute_case(function, case, key, str(out_dir))


def _dask_results(client: Any, function: CaseFunction, tasks: _Tasks, out_dir: Path) -> Iterator[dict[str, Any]]:
    from dask.distributed import as_completed

    token = uuid.uuid4().hex[:8]  # several clients may run the same sweep on one scheduler
    futures = client.map(
        execute_case,
        [function] * len(tasks),
        [case for case, _ in tasks],
        [key for _, key in tasks],
        [str(out_dir)] * len(tasks),
        key=[f"{case.name}-{token}" for case, _ in tasks],
        pure=False,
    )
    task_of = {future.key: task for future, task in zip(futures, tasks, strict=True)}
    completed = as_completed(futures)
    del futures  # each future is then held only until its record is handled: results do not pile up
    for future in completed:
        case, key = task_of[future.key]
        try:
            record = future.result()
        except Exception as error:  # the worker died, the task was cancelled, ...
            record = _client_failure_record(function, case, key, error, out_dir)
            write_json_atomically(record_path(out_dir, case.name), record)
        else:
            path = record_path(out_dir, case.name)
            if not path.is_file():  # the worker wrote on a disk this client does not see
                write_json_atomically(path, record)
        del future
        yield record


def _local_cluster(engine: LocalClusterEngine, n_tasks: int, out_dir: Path) -> Any:
    import dask
    from dask.distributed import LocalCluster

    workers = max(1, min(engine.workers or usable_cores(), n_tasks))
    limit = engine.memory_limit_bytes or worker_memory_limit(workers)
    # Ctrl-C reaches the whole process group: let only this client see it (it then closes the cluster),
    # not the worker processes, which would print a KeyboardInterrupt traceback each. Ignored signals
    # stay ignored in the spawned workers.
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if in_main_thread else None
    try:
        # One thread per worker also for numba's parallel BEM kernels (dask pins the BLAS ones already).
        with dask.config.set({"distributed.nanny.pre-spawn-environ.NUMBA_NUM_THREADS": 1}):
            return LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                memory_limit=limit,
                dashboard_address=None,
                local_directory=str(out_dir / _LOCAL_DIRECTORY),
                silence_logs=logging.ERROR,
            )
    finally:
        if in_main_thread:
            signal.signal(signal.SIGINT, previous)


def _connect(engine: SchedulerEngine) -> Any:
    from dask.distributed import Client

    try:
        client = Client(engine.address, timeout=engine.timeout_s)
    except (OSError, TimeoutError, ValueError) as error:
        raise InputError("--scheduler", f"cannot connect to a dask scheduler at {engine.address} ({error})") from None
    try:
        client.wait_for_workers(1, timeout=engine.timeout_s)
    except TimeoutError:
        client.close()
        raise InputError(
            "--scheduler",
            f"no worker joined the scheduler at {engine.address} within {engine.timeout_s:g} s; "
            f"start one with: dask worker {engine.address} --nthreads 1",
        ) from None
    return client


def _import_probe(module: str) -> int:
    """Import ``module`` where this runs (the scheduler or a worker); returns the process id."""
    importlib.import_module(module)
    return os.getpid()


def _check_environment(client: Any, function: CaseFunction, address: str) -> None:
    """Scheduler and workers must import foilfsi and the case function's module (both deserialise tasks)."""
    module = function.__module__
    hint = (
        "install foilfsi in the environment of the scheduler and of every worker, or start them with "
        "PYTHONPATH pointing at the folders that hold these modules"
    )
    for where, probe in (("scheduler", client.run_on_scheduler), ("workers", client.run)):
        try:
            probe(_import_probe, module)
        except ImportError as error:
            raise InputError(
                "--scheduler", f"the {where} at {address} cannot import {error.name or module!r} ({error}); {hint}"
            ) from None


def _results(
    engine: Engine, function: CaseFunction, tasks: _Tasks, out_dir: Path
) -> Generator[dict[str, Any], None, None]:
    if isinstance(engine, SerialEngine):
        yield from _serial_results(function, tasks, out_dir)
        return
    require_distributed()
    from dask.distributed import Client

    if isinstance(engine, LocalClusterEngine):
        with _local_cluster(engine, len(tasks), out_dir) as cluster, Client(cluster) as client:
            yield from _dask_results(client, function, tasks, out_dir)
    elif isinstance(engine, SchedulerEngine):
        with _connect(engine) as client:
            _check_environment(client, function, engine.address)
            yield from _dask_results(client, function, tasks, out_dir)
    else:
        raise InputError("engine", f"expected SerialEngine, LocalClusterEngine or SchedulerEngine, got {engine!r}")


# --- progress ------------------------------------------------------------------------------------------


class _Progress:
    """A rich progress bar on stderr (when wanted and available), fed one record at a time."""

    def __init__(self, total: int, done: int, enabled: bool) -> None:
        self._bar: Any = None
        self._task: Any = None
        self._failed = 0
        if not enabled or total == 0:
            return
        try:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )
        except ImportError:
            return
        self._bar = Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TimeRemainingColumn(),
            console=Console(stderr=True),
        )
        self._task = self._bar.add_task("sweep", total=total, completed=done)

    def __enter__(self) -> _Progress:
        if self._bar is not None:
            self._bar.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.stop()

    def advance(self, record: Mapping[str, Any]) -> None:
        if self._bar is None:
            return
        self._failed += record.get("status") != "done"
        failed = f", {self._failed} failed" if self._failed else ""
        self._bar.update(self._task, advance=1, description=f"sweep ({record['name']}{failed})")


# --- the sweep ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SweepOutcome:
    """What a `run_sweep` call found and did.

    Attributes
    ----------
    sweep
        The definition.
    cases
        The cases, in the sweep's order.
    records
        The record of each case (None for a case interrupted before it finished).
    states_before
        What the run found for each case (`CaseState.FINISHED` ones were skipped).
    summary_path, manifest_path
        ``summary.csv`` and ``sweep.json``.
    figure_paths
        The figures written.
    time_s
        Wall time of the call, s.
    engine
        Description of the engine.
    """

    sweep: Sweep
    cases: tuple[SweepCase, ...]
    records: tuple[dict[str, Any] | None, ...]
    states_before: tuple[CaseState, ...]
    summary_path: Path
    manifest_path: Path
    figure_paths: tuple[Path, ...]
    time_s: float
    engine: str

    @property
    def n_skipped(self) -> int:
        """Cases already finished before the call."""
        return sum(state is CaseState.FINISHED for state in self.states_before)

    @property
    def n_run(self) -> int:
        """Cases run by the call."""
        return len(self.cases) - self.n_skipped

    @property
    def n_done(self) -> int:
        """Cases finished successfully (run now or before)."""
        return sum(record is not None and record.get("status") == "done" for record in self.records)

    @property
    def n_failed(self) -> int:
        """Cases recorded as failed."""
        return sum(record is not None and record.get("status") == "failed" for record in self.records)

    @property
    def n_retried(self) -> int:
        """Cases that dask ran again because the worker running them died (their records list the attempts)."""
        return sum(record is not None and len(record.get("attempts") or ()) > 1 for record in self.records)

    def record(self, name: str) -> dict[str, Any] | None:
        """The record of the case called ``name``."""
        for case, record in zip(self.cases, self.records, strict=True):
            if case.name == name:
                return record
        raise KeyError(name)


def _write_manifest(
    path: Path,
    sweep: Sweep,
    cases: Sequence[SweepCase],
    keys: Sequence[str],
    states: Sequence[CaseState],
    records: Sequence[dict[str, Any] | None],
    engine: str,
    function: Callable[..., Any],
    started_at: str,
    finished: bool,
) -> None:
    entries = []
    for case, key, state, record in zip(cases, keys, states, records, strict=True):
        entries.append(
            {
                "name": case.name,
                "key": key,
                "found": state.value,
                "status": "pending" if record is None else record.get("status"),
                "time_s": None if record is None else record.get("time_s"),
                "attempts": None if record is None else len(record.get("attempts") or [None]),
            }
        )
    manifest = {
        "sweep": sweep.description(),
        "function": function_identifier(function),
        "engine": engine,
        "started_at": started_at,
        "finished_at": _now() if finished else None,
        "counts": {
            "cases": len(cases),
            "skipped": sum(state is CaseState.FINISHED for state in states),
            "done": sum(r is not None and r.get("status") == "done" for r in records),
            "failed": sum(r is not None and r.get("status") == "failed" for r in records),
            "pending": sum(r is None for r in records),
            "retried": sum(r is not None and len(r.get("attempts") or ()) > 1 for r in records),
        },
        "cases": entries,
    }
    write_json_atomically(path, manifest)


def _default_case_function() -> CaseFunction:
    from foilfsi.sweeps.fsi import run_fsi_case

    return run_fsi_case


def _stored_states(
    out_dir: Path, cases: Sequence[SweepCase], keys: Sequence[str]
) -> tuple[list[CaseState], list[dict[str, Any] | None]]:
    """Each case's state on disk, and the records of the finished ones (None for the others)."""
    found = [read_record(record_path(out_dir, case.name)) for case in cases]
    states = [case_state(record, key) for record, key in zip(found, keys, strict=True)]
    records = [record if state is CaseState.FINISHED else None for record, state in zip(found, states, strict=True)]
    return states, records


def _run_tasks(
    engine: Engine,
    function: CaseFunction,
    tasks: Sequence[tuple[SweepCase, str]],
    out_dir: Path,
    records: list[dict[str, Any] | None],
    show: bool,
) -> None:
    """Run the tasks on the engine, storing each record in ``records`` (by its case index) as it arrives."""
    if not tasks:
        return
    # closing(): an interrupt shuts the cluster down at once, not when the generator is collected.
    with (
        _Progress(len(records), len(records) - len(tasks), show) as bar,
        closing(_results(engine, function, tasks, out_dir)) as results,
    ):
        for record in results:
            records[int(record["index"])] = record
            bar.advance(record)


def _recover_stored_records(
    out_dir: Path,
    cases: Sequence[SweepCase],
    keys: Sequence[str],
    records: list[dict[str, Any] | None],
    started_at: str,
) -> None:
    """Workers store their records themselves: after an interrupt, some finished cases were stored but not
    yet reported to this client. Take those (finished, or of this run) into ``records``.
    """
    for index, (case, key) in enumerate(zip(cases, keys, strict=True)):
        if records[index] is None:
            stored = read_record(record_path(out_dir, case.name))
            if case_state(stored, key) is CaseState.FINISHED or (
                stored is not None and stored.get("key") == key and (stored.get("finished_at") or "") >= started_at
            ):
                records[index] = stored


def run_sweep(
    sweep: Sweep,
    function: CaseFunction | None = None,
    *,
    engine: Engine | None = None,
    progress: bool | None = None,
    figures: bool = True,
) -> SweepOutcome:
    """Run the cases of a sweep that are not finished yet, then write the summary and the figures.

    Parameters
    ----------
    sweep
        The definition (its ``out_dir`` receives everything).
    function
        The case function; None for the FSI case (`foilfsi.sweeps.fsi.run_fsi_case`).
    engine
        `SerialEngine`, `LocalClusterEngine` (the default: a worker per usable core) or
        `SchedulerEngine`.
    progress
        Show a progress bar on stderr; None shows it when stderr is a terminal.
    figures
        Write the parametric figures (`foilfsi.sweeps.figures.write_figures`).

    Raises
    ------
    InputError
        Unwritable output folder, dask missing, scheduler unreachable.
    KeyboardInterrupt
        After writing the summary of what finished (the finished records are on disk already).
    """
    start = time.perf_counter()
    started_at = _now()
    function = function or _default_case_function()
    engine = engine if engine is not None else LocalClusterEngine()
    if not isinstance(engine, SerialEngine):
        require_distributed()
    # Absolute: the workers of an external cluster do not share this process's working directory.
    with claimed_directory(Path(sweep.out_dir).resolve()) as out_dir:
        remove_attempt_files(out_dir)
        cases = sweep_cases(sweep)
        keys = [case_key(case, function) for case in cases]
        states, records = _stored_states(out_dir, cases, keys)
        tasks = [
            (case, key) for case, key, state in zip(cases, keys, states, strict=True) if state is not CaseState.FINISHED
        ]
        manifest_path = out_dir / MANIFEST_FILE
        summary_path = out_dir / SUMMARY_FILE
        description = engine.describe()

        def write_tables(finished: bool) -> None:
            write_summary_csv(summary_path, summary_rows(records, [case.name for case in cases]))
            _write_manifest(
                manifest_path, sweep, cases, keys, states, records, description, function, started_at, finished
            )

        write_tables(finished=False)
        try:
            _run_tasks(engine, function, tasks, out_dir, records, sys.stderr.isatty() if progress is None else progress)
        finally:
            _recover_stored_records(out_dir, cases, keys, records, started_at)
            remove_attempt_files(out_dir)
            remove_partial_files(out_dir)  # of workers stopped mid-write when the cluster was shut down
            write_tables(finished=True)
        figure_paths: tuple[Path, ...] = ()
        if figures:
            from foilfsi.sweeps.figures import write_figures

            figure_paths = write_figures(sweep, cases, records, out_dir)
    return SweepOutcome(
        sweep=sweep,
        cases=cases,
        records=tuple(records),
        states_before=tuple(states),
        summary_path=summary_path,
        manifest_path=manifest_path,
        figure_paths=figure_paths,
        time_s=time.perf_counter() - start,
        engine=description,
    )
