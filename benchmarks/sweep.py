"""Sweep throughput: 1D FSI cases per minute on a 2-worker dask LocalCluster against serial, in one run.

    python -m benchmarks.sweep [--quick]

The same cases (the seed paper's foil, 1D model, h/c = 2.76; full: alpha = 0, 2, 4 deg at 0.8 and
1.2 m/s, 6 cases on the case's own meshes, about a minute each; ``--quick``: 4 cases on coarser panel meshes)
run from scratch, first serially in this process (`SerialEngine`), then on a `LocalClusterEngine` with
2 worker processes of one thread each, each run into its own output folder. Cases per minute count the
whole call, cluster start-up included (what a user waits for); the ideal ratio on a free 2-core
machine approaches 2 for long cases. Two cases compare the runs (reference 0): the largest relative
difference of C_L, twist and displacement, and of every scalar of the records. The serial run uses this
process's BLAS and numba threads, the workers one each, so sums add in another order and the BEM's
iterative re-solves carry it to about 1e-9 in the forces (more in small differences such as eps_f);
a single-thread serial run matches the workers exactly (tests/test_sweep_local.py).
"""

from __future__ import annotations

import dataclasses
import math
import sys
import tempfile
from pathlib import Path
from typing import Any

from benchmarks.common import BenchmarkReport, parse_arguments, timed


def _scalars(record: dict[str, Any] | None) -> dict[str, Any]:
    from foilfsi.sweeps.storage import flatten_scalars

    if record is None or record.get("status") != "done":
        return {"status": None if record is None else record.get("status")}
    return {k: v for k, v in flatten_scalars(record["result"]).items() if not k.startswith("time_s")}


def quick_setup(setup: Any) -> Any:
    """The setup on coarser panel meshes and beam (a few seconds per FSI case)."""
    return setup.replaced(
        bem=dataclasses.replace(setup.bem, chordwise_panels=40, spanwise_panels=12),
        free_surface=dataclasses.replace(setup.free_surface, streamwise_panels=60, spanwise_panels=16),
        beam=dataclasses.replace(setup.beam, n_elements=20),
    )


def main(argv: list[str] | None = None) -> dict:
    """Run the benchmark and print the JSON contract as the last line."""
    arguments = parse_arguments(__doc__.splitlines()[0], argv)
    from coupling.interfaces import StructuralModelKind
    from foilfsi.setup import load_setup
    from foilfsi.sweeps import LocalClusterEngine, SerialEngine, Sweep, run_sweep
    from foilfsi.sweeps.fsi import run_fsi_case

    setup = load_setup()
    if arguments.quick:
        setup, alphas, speeds = quick_setup(setup), (0.0, 4.0), (0.8, 1.2)
    else:
        alphas, speeds = (0.0, 2.0, 4.0), (0.8, 1.2)
    report = BenchmarkReport("sweep")
    outcomes = {}
    with tempfile.TemporaryDirectory(prefix="foilfsi-sweep-benchmark-") as scratch:
        for name, engine in (("serial", SerialEngine()), ("2_workers", LocalClusterEngine(workers=2))):
            sweep = Sweep(setup, alphas, speeds, (2.76,), StructuralModelKind.BEAM, out_dir=Path(scratch) / name)
            with timed(report.time_s, name):
                outcome = run_sweep(sweep, run_fsi_case, engine=engine, progress=False, figures=False)
            outcomes[name] = outcome
            print(f"{name}: {outcome.n_done}/{len(outcome.cases)} done in {report.time_s[name]:.1f} s", file=sys.stderr)
    serial, distributed = outcomes["serial"], outcomes["2_workers"]
    n_cases = len(serial.cases)
    per_minute = {name: 60.0 * n_cases / report.time_s[name] for name in outcomes}
    report.ratios["cases_per_minute_2_workers_over_serial"] = per_minute["2_workers"] / per_minute["serial"]
    outputs = ("cl", "relative.station.vertical_displacement_m", "relative.station.twist_deg")
    largest = {"outputs": 0.0, "all_scalars": 0.0}
    for a, b in zip(serial.records, distributed.records, strict=True):
        left, right = _scalars(a), _scalars(b)
        for key in set(left) | set(right):
            x, y = left.get(key), right.get(key)
            if isinstance(x, float) and isinstance(y, float):
                difference = abs(x - y) / max(abs(x), abs(y), 1e-300)
            else:
                difference = 0.0 if x == y else math.inf
            largest["all_scalars"] = max(largest["all_scalars"], difference)
            if key in outputs:
                largest["outputs"] = max(largest["outputs"], difference)
    report.add_case("max_relative_difference_cl_twist_displacement", largest["outputs"], 0.0, "")
    report.add_case("max_relative_difference_all_scalars", largest["all_scalars"], 0.0, "")
    report.add_case("cases_done_2_workers", float(distributed.n_done), float(n_cases), "cases")
    case_times = [r["time_s"] for r in serial.records if r is not None and r.get("time_s") is not None]
    report.time_s["mean_serial_case"] = sum(case_times) / max(len(case_times), 1)
    report.extra["cases_per_minute"] = per_minute
    report.extra["n_cases"] = n_cases
    report.extra["quick"] = arguments.quick
    report.extra["note"] = "timings on a shared machine; the ratio is measured in one run"
    return report.emit()


if __name__ == "__main__":
    main()
