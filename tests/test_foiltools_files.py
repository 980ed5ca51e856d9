"""Atomic result files (foiltools.files)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from foiltools.errors import InputError
from foiltools.files import atomic_path, ensure_writable_directory, write_json_atomically, write_text_atomically


def test_interrupted_write_leaves_the_previous_file_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "result.json"
    write_text_atomically(target, "old")
    with pytest.raises(KeyboardInterrupt), atomic_path(target) as temporary:
        temporary.write_text("half a", encoding="utf-8")
        raise KeyboardInterrupt
    assert target.read_text(encoding="utf-8") == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]


def test_results_get_the_umask_permissions(tmp_path: Path) -> None:
    umask = os.umask(0o022)
    try:
        path = write_json_atomically(tmp_path / "r.json", {"a": 1})
    finally:
        os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o644


def test_unwritable_directory_is_an_input_error(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x", encoding="utf-8")
    with pytest.raises(InputError, match="--out: cannot write to directory"):
        ensure_writable_directory(blocker / "sub")


def test_to_jsonable_serialises_results_at_the_edge() -> None:
    """Dataclasses through their ``as_record`` (else their fields), enums as values (keys too), numpy
    values as numbers, every non-finite float as null (JSON has no NaN)."""
    import dataclasses
    import enum
    import json

    import numpy as np

    from foiltools.files import to_jsonable

    class Kind(enum.Enum):
        BEAM = "1d"

    @dataclasses.dataclass(frozen=True)
    class Plain:
        kind: Kind
        values: np.ndarray

    @dataclasses.dataclass(frozen=True)
    class Recorded:
        x: float

        def as_record(self) -> dict:
            return {"x_m": self.x}

    data = {Kind.BEAM: Plain(Kind.BEAM, np.array([1.0, np.nan])), "r": Recorded(2.0), "n": np.float64("nan")}
    assert to_jsonable(data) == {"1d": {"kind": "1d", "values": [1.0, None]}, "r": {"x_m": 2.0}, "n": None}
    json.dumps(to_jsonable(data), allow_nan=False)  # valid JSON
