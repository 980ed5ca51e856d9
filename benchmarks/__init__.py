"""Accuracy and speed benchmarks: ``python -m benchmarks.NAME [--quick]``.

Each prints, as its last line, one JSON object (CONTRIBUTING.md, "Benchmarks"):
``{"benchmark", "cases": [{"name", "value", "reference", "unit", "rel_error"}], "ratios": {...},
"time_s": {...}, "peak_memory_mb"}``. Use `benchmarks.common.BenchmarkReport`.
"""
