"""The packages type-check: mypy, configured by pyproject.toml's ``[tool.mypy]``, finds no error in them.

All seven packages are checked and the test fails on any error. Its cache (``.mypy_cache`` at the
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
CHECKED = ("foiltools", "hydrofoil", "beam1d", "fem3d", "bem", "coupling", "foilfsi")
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
    found = [match.string for match in map(ERROR_LINE.match, result.stdout.splitlines()) if match]
    # exit code 1 means errors: the pattern must find them, or it no longer reads mypy's output
    assert bool(found) == (result.returncode == 1), output
    assert not found, "\n".join(found)
