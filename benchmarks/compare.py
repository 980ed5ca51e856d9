"""The 3D-vs-1D benchmark suite as a benchmark: ``python -m benchmarks.compare [--quick]``.

Runs `foilfsi.studies.suite.run_suite` (every embedded suite case, both models under the named loads
and in FSI at one condition) into a temporary directory and prints the JSON contract as its last line:
one ``case`` per suite case and quantity (the beam's station displacement and twist under each load,
with the 3D model's value as the reference, so ``rel_error`` is the 1D-vs-3D difference), the
3D-over-1D time ratios measured in the same run, and the verdict's normalised differences
(`foilfsi.studies.suite.agreement`) as ratios; ``summary`` holds the verdict table.
"""

from __future__ import annotations

import tempfile
import time

from benchmarks.common import BenchmarkReport, parse_arguments


def main(argv: list[str] | None = None) -> dict:
    """Run the suite and emit the report."""
    from foilfsi.progress import StageProgress
    from foilfsi.studies import suite

    arguments = parse_arguments(__doc__.splitlines()[0], argv)
    report = BenchmarkReport("compare")
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="foilfsi-suite-") as folder:
        with StageProgress(suite.stage_count(quick=arguments.quick), "benchmark compare") as progress:
            run = suite.run_suite(folder, quick=arguments.quick, progress=progress, record=False)
    for case in run.result.cases:
        name = case.name
        for entry in case.structure:
            report.add_case(
                f"{name} {entry.load} station displacement",
                entry.station_vertical_displacement.beam,
                entry.station_vertical_displacement.foil,
                "m",
            )
            report.add_case(
                f"{name} {entry.load} station twist", entry.station_twist_deg.beam, entry.station_twist_deg.foil, "deg"
            )
            report.ratios[f"{name} {entry.load} time 3d/1d"] = entry.speedup
        for row in case.fsi.rows:
            report.add_case(
                f"{name} FSI alpha {row.alpha_deg:+g} station displacement",
                row.vertical_displacement.beam,
                row.vertical_displacement.foil,
                "m",
            )
            report.ratios[f"{name} FSI time 3d/1d"] = row.speedup
        measures = case.verdict.measures
        for quantity in ("vertical_displacement", "twist"):
            report.ratios[f"{name} structure {quantity} difference over the largest response"] = measures.structure[
                quantity
            ][0]
            report.ratios[f"{name} FSI {quantity} difference (floored relative)"] = measures.fsi[quantity]
        report.time_s[name] = case.time_s
    report.time_s["total"] = time.perf_counter() - start
    report.extra["summary"] = run.result.summary()
    print(suite.format_suite(run.result, {}, run.wall_time_s))
    return report.emit()


if __name__ == "__main__":
    main()
