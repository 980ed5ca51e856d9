"""The output folder of a sweep: one result file per case, the resume rule, the summary table.

Layout of ``out_dir``::

    cases/NAME.json   one record per case, written atomically by the worker that ran it
    cases/NAME.rrd    its rerun recording, when the case function writes one
    summary.csv       one row per case of the sweep (parameters, status, scalar results)
    sweep.json        the sweep definition, the counts and the state of each case
    *.png             the parametric figures (`foilfsi.sweeps.figures`)

A case is **finished** when its record exists, parses, has status ``done`` and carries the key of the
current inputs (`foilfsi.sweeps.definition.case_key`). Anything else (no file, a failed case, a
changed case, a damaged file) is run again.
"""

from __future__ import annotations

import csv
import enum
import io
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from foiltools.files import write_text_atomically

__all__ = [
    "CASES_FOLDER",
    "RECORD_FORMAT",
    "SUMMARY_FILE",
    "CaseState",
    "attempts_path",
    "case_state",
    "flatten_scalars",
    "read_record",
    "record_path",
    "recording_path",
    "remove_attempt_files",
    "summary_rows",
    "write_summary_csv",
]

CASES_FOLDER = "cases"
SUMMARY_FILE = "summary.csv"
RECORD_FORMAT = "foilfsi-sweep-case"


class CaseState(enum.Enum):
    """What a rerun finds for a case."""

    FINISHED = "finished"  # done, with the current key: skipped
    MISSING = "missing"  # no readable record
    FAILED = "failed"  # recorded as failed: run again
    CHANGED = "changed"  # done, but for other inputs: run again


def record_path(out_dir: Path, name: str) -> Path:
    """Where the record of case ``name`` lives."""
    return Path(out_dir) / CASES_FOLDER / f"{name}.json"


def recording_path(out_dir: Path, name: str) -> Path:
    """Where the rerun recording of case ``name`` lives."""
    return Path(out_dir) / CASES_FOLDER / f"{name}.rrd"


def read_record(path: Path) -> dict[str, Any] | None:
    """The record at ``path``, or None when it is missing, unreadable or not a sweep record."""
    try:
        record = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    if not isinstance(record, dict) or record.get("format") != RECORD_FORMAT:
        return None
    return record


def case_state(record: Mapping[str, Any] | None, key: str) -> CaseState:
    """Classify a stored record against the key of the current inputs."""
    if record is None:
        return CaseState.MISSING
    if record.get("status") != "done":
        return CaseState.FAILED
    if record.get("key") != key:
        return CaseState.CHANGED
    return CaseState.FINISHED


def attempts_path(out_dir: Path, name: str) -> Path:
    """The attempt file of case ``name`` while it runs (who started it, when; removed with its record)."""
    return Path(out_dir) / CASES_FOLDER / f".{name}.attempts"


def remove_attempt_files(out_dir: Path) -> int:
    """Delete the attempt files of cases that are not running (call with the folder claimed); returns how many."""
    folder = Path(out_dir) / CASES_FOLDER
    removed = 0
    for path in folder.glob(".*.attempts") if folder.is_dir() else ():
        path.unlink(missing_ok=True)
        removed += 1
    return removed


def flatten_scalars(value: Any, prefix: str = "") -> dict[str, Any]:
    """Scalar leaves (numbers, strings, booleans) of nested dicts as ``{"a.b.c": leaf}``; lists are skipped."""
    flat: dict[str, Any] = {}
    if isinstance(value, Mapping):
        for key, item in value.items():
            flat.update(flatten_scalars(item, f"{prefix}{key}."))
    elif isinstance(value, (bool, int, float, str)) and prefix:
        flat[prefix[:-1]] = value
    return flat


_PARAMETER_COLUMNS = ("model", "speed_m_s", "depth_ratio", "alpha_deg", "layup_angle_deg")
# Result columns placed first when present (the fsi keys of docs/cli.md); the rest follow sorted.
_LEADING_RESULT_COLUMNS = (
    "converged",
    "iterations",
    "cl",
    "relative.station.y_m",
    "relative.station.vertical_displacement_m",
    "relative.station.twist_deg",
)


def summary_rows(records: Sequence[Mapping[str, Any] | None], names: Sequence[str]) -> list[dict[str, Any]]:
    """One flat row per case (in the sweep's order); cases without a record have status ``missing``."""
    rows = []
    for name, record in zip(names, records, strict=True):
        row: dict[str, Any] = {"name": name}
        if record is None:
            row["status"] = "missing"
            rows.append(row)
            continue
        row["status"] = record.get("status", "missing")
        row.update({key: record.get("parameters", {}).get(key) for key in _PARAMETER_COLUMNS})
        row["time_s"] = record.get("time_s")
        row["attempts"] = len(record.get("attempts") or [None])
        error = record.get("error") or {}
        row["error"] = f"{error.get('type', '')}: {error.get('message', '')}" if error else ""
        row.update({f"result.{k}": v for k, v in flatten_scalars(record.get("result") or {}).items()})
        rows.append(row)
    return rows


def _columns(rows: Iterable[Mapping[str, Any]]) -> list[str]:
    fixed = ["name", "status", *_PARAMETER_COLUMNS]
    results = {key for row in rows for key in row if key.startswith("result.")}
    leading = [f"result.{key}" for key in _LEADING_RESULT_COLUMNS if f"result.{key}" in results]
    rest = sorted(results - set(leading))
    return [*fixed, *leading, *rest, "time_s", "attempts", "error"]


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return value


def write_summary_csv(path: Path, rows: Sequence[Mapping[str, Any]]) -> Path:
    """Write the summary table atomically (columns: name, status, parameters, ``result.*``, time, error)."""
    columns = _columns(rows)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({column: _cell(row.get(column)) for column in columns})
    return write_text_atomically(path, buffer.getvalue())
