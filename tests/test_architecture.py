"""Architecture rules of CONTRIBUTING.md and docs/architecture.md: the dependency direction and no heavy work at import.

hydrofoil <- beam1d, fem3d, bem <- coupling <- benchmarks. Solver packages never import each other or
coupling; hydrofoil imports only numpy and scipy (and the standard library).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCE = ROOT / "src"
PACKAGES = ("foiltools", "hydrofoil", "beam1d", "fem3d", "bem", "coupling")
ALLOWED = {
    "foiltools": {"foiltools"},
    "hydrofoil": {"foiltools", "hydrofoil"},
    "beam1d": {"foiltools", "hydrofoil", "beam1d"},
    "fem3d": {"foiltools", "hydrofoil", "fem3d"},
    "bem": {"foiltools", "hydrofoil", "bem"},
    "coupling": {"foiltools", "hydrofoil", "beam1d", "fem3d", "bem", "coupling"},
}
HYDROFOIL_THIRD_PARTY = {"numpy", "scipy"}
# optional sparse direct solvers of hydrofoil.sparse_solvers (shared by fem3d and the section's prism),
# each imported inside a function and only when it is chosen: SuperLU (scipy) always works
HYDROFOIL_OPTIONAL_SOLVERS = {"pypardiso", "sksparse", "sksparse_minimal"}
# hydrofoil.machine reads the physical memory with os.sysconf; psutil only where that does not exist
HYDROFOIL_OPTIONAL_MACHINE = {"psutil"}


def _imported_top_levels(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package", PACKAGES)
def test_dependency_direction(package: str) -> None:
    """No module of a package imports a project package it must not depend on."""
    offenders = []
    for path in sorted((SOURCE / package).rglob("*.py")):
        forbidden = (_imported_top_levels(path) & set(PACKAGES)) - ALLOWED[package]
        if forbidden:
            offenders.append(f"{path.relative_to(ROOT)} imports {sorted(forbidden)}")
    assert not offenders, "\n".join(offenders)


def test_hydrofoil_uses_numpy_and_scipy_only() -> None:
    """The physical model stays light: standard library, numpy and scipy (plus the optional solvers)."""
    stdlib = set(sys.stdlib_module_names)
    offenders = []
    for path in sorted((SOURCE / "hydrofoil").rglob("*.py")):
        extra = _imported_top_levels(path) - stdlib - HYDROFOIL_THIRD_PARTY - {"hydrofoil", "__future__"}
        if path.name == "sparse_solvers.py":
            extra -= HYDROFOIL_OPTIONAL_SOLVERS
        if path.name == "machine.py":
            extra -= HYDROFOIL_OPTIONAL_MACHINE
        if extra:
            offenders.append(f"{path.relative_to(ROOT)} imports {sorted(extra)}")
    assert not offenders, "\n".join(offenders)


def test_import_is_light() -> None:
    """Importing every package and the CLI loads neither gmsh, rerun, numba nor dask (lazy imports)."""
    code = (
        "import sys, foiltools, hydrofoil, beam1d, fem3d, bem, coupling, coupling.cli\n"
        "coupling.cli.build_parser()\n"
        "heavy = {'gmsh', 'rerun', 'numba', 'dask', 'distributed', 'matplotlib', 'skfem', 'meshio'}\n"
        "print(sorted(heavy & set(sys.modules)))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]", result.stdout


@pytest.mark.parametrize("package", PACKAGES)
def test_public_names_exist(package: str) -> None:
    """Every name in a package's __all__ is defined."""
    module = __import__(package)
    missing = [name for name in getattr(module, "__all__", []) if not hasattr(module, name)]
    assert not missing


def test_ruff_lint_clean() -> None:
    """The tree passes ruff (configured in pyproject.toml)."""
    ruff = Path(sys.executable).with_name("ruff")
    command = [str(ruff)] if ruff.exists() else [sys.executable, "-m", "ruff"]
    result = subprocess.run([*command, "check", "--quiet", str(ROOT)], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
