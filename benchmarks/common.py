"""The benchmark JSON contract and small measuring helpers."""

from __future__ import annotations

import argparse
import json
import math
import resource
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from foiltools.files import to_jsonable

__all__ = ["BenchmarkReport", "parse_arguments", "peak_memory_mb", "timed"]


def peak_memory_mb() -> float:
    """Peak resident memory of this process (and its waited-for children), MB."""
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(own, children) / 1024.0  # ru_maxrss is in kB on Linux


@contextmanager
def timed(store: dict[str, float], name: str) -> Iterator[None]:
    """Add the wall time of the block to ``store[name]`` (seconds)."""
    start = time.perf_counter()
    try:
        yield
    finally:
        store[name] = store.get(name, 0.0) + time.perf_counter() - start


def parse_arguments(description: str, argv: list[str] | None = None) -> argparse.Namespace:
    """The common ``--quick`` flag."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true", help="a smaller, faster run")
    return parser.parse_args(argv)


@dataclass
class BenchmarkReport:
    """Collects cases, ratios and timings; `emit` prints the JSON contract as the last line."""

    name: str
    cases: list[dict[str, Any]] = field(default_factory=list)
    ratios: dict[str, float] = field(default_factory=dict)
    time_s: dict[str, float] = field(default_factory=dict)
    extra: dict[str, Any] = field(default_factory=dict)

    def add_case(self, name: str, value: float, reference: float | None, unit: str) -> None:
        """Record a measured value against its reference (rel_error None without a reference)."""
        rel = None
        if reference is not None and reference != 0 and math.isfinite(value):
            rel = abs(value - reference) / abs(reference)
        self.cases.append({"name": name, "value": value, "reference": reference, "unit": unit, "rel_error": rel})

    def as_dict(self) -> dict[str, Any]:
        """The record of CONTRIBUTING.md ("Benchmarks") plus ``extra`` keys."""
        record = {
            "benchmark": self.name,
            "cases": self.cases,
            "ratios": self.ratios,
            "time_s": self.time_s,
            "peak_memory_mb": peak_memory_mb(),
        }
        record.update(self.extra)
        return to_jsonable(record)

    def emit(self) -> dict[str, Any]:
        """Print the JSON object as the last line of stdout and return it."""
        record = self.as_dict()
        sys.stdout.flush()
        print(json.dumps(record))
        return record
