"""The packages type-check: mypy, configured by pyproject.toml's ``[tool.mypy]``, finds no error in them.

mypy reads every module the checked packages import, hydrofoil included, and reports the errors it
finds there too; the test fails on those of the checked packages. Its cache (``.mypy_cache`` at the
repository root) makes a rerun take about a second; a first run reads numpy's stubs and takes about
half a minute.
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Every package but hydrofoil, the one left: 43 errors when this test was written (41 in
# hydrofoil/case.py: the TableReader keyword arguments and boolean masks typed as float arrays; one in
# geometry.py, one in materials.py). Add it here once it is clean.
CHECKED = ("foiltools", "beam1d", "fem3d", "bem", "coupling", "foilfsi")
ERROR_LINE = re.compile(r"^(?P<path>[^:\s]+\.py):\d+(?::\d+)?: error: ")


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is not installed (the test extra has it)")
def test_packages_have_no_type_error() -> None:
    """``mypy -p PACKAGE ...`` reports no error in a checked package."""
    arguments = [argument for package in CHECKED for argument in ("-p", package)]
    result = subprocess.run(
        [sys.executable, "-m", "mypy", *arguments], cwd=ROOT, capture_output=True, text=True, check=False
    )
    output = result.stdout + result.stderr
    assert result.returncode in (0, 1), output  # 2: mypy could not run (configuration, crash)
    found = [match for match in map(ERROR_LINE.match, result.stdout.splitlines()) if match]
    # exit code 1 means errors somewhere: the pattern must find them, or it no longer reads mypy's output
    assert bool(found) == (result.returncode == 1), output
    errors = [match.string for match in found if Path(match["path"]).parts[0] in CHECKED]
    assert not errors, "\n".join(errors)
