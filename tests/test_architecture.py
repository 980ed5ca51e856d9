"""Architecture rules of CONTRIBUTING.md and docs/architecture.md: layers, cycles, sizes, light imports.

foiltools <- hydrofoil <- beam1d, fem3d, bem <- coupling <- foilfsi <- benchmarks. A package imports
only the packages below it (the solver packages never each other); `hydrofoil` and `foiltools` import
only numpy and scipy (and optional solvers, each inside the function that uses it). No package has an
import cycle between its own modules, lazy imports inside functions included. `coupling` is the FSI
library, not the application: at most 15 % of the library's lines. No function is longer than 100
lines.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("foiltools", "hydrofoil", "beam1d", "fem3d", "bem", "coupling", "foilfsi")
ALLOWED = {
    "foiltools": {"foiltools"},
    "hydrofoil": {"foiltools", "hydrofoil"},
    "beam1d": {"foiltools", "hydrofoil", "beam1d"},
    "fem3d": {"foiltools", "hydrofoil", "fem3d"},
    "bem": {"foiltools", "hydrofoil", "bem"},
    "coupling": {"foiltools", "hydrofoil", "beam1d", "fem3d", "bem", "coupling"},
    "foilfsi": {"foiltools", "hydrofoil", "beam1d", "fem3d", "bem", "coupling", "foilfsi"},
}
LIGHT_THIRD_PARTY = {"numpy", "scipy"}
# foiltools' optional back ends, each imported inside the function that uses it: the sparse direct
# solvers (SuperLU of scipy always works), psutil where os.sysconf cannot read the memory, gmsh
OPTIONAL = {
    "sparse_solvers.py": {"pypardiso", "sksparse", "sksparse_minimal"},
    "machine.py": {"psutil"},
    "gmsh_session.py": {"gmsh"},
}
MAX_FUNCTION_LINES = 100
COUPLING_SHARE = 0.15


def _python_files(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Every module a file imports, anywhere in it (module level or inside functions), fully qualified."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


def _module_imports(path: Path, modules: Mapping[str, Path]) -> set[str]:
    """The modules among ``modules`` that a file imports, anywhere in it: ``from a.b import c`` is the
    module a.b.c when there is one (a submodule imported from its package), else a.b."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found: set[str] = set()

    def add(name: str) -> None:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        if name:
            found.add(name)

    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            for alias in node.names:
                submodule = f"{node.module}.{alias.name}"
                add(submodule if submodule in modules else node.module)
    return found


def _top_levels(path: Path) -> set[str]:
    return {name.split(".")[0] for name in _imports(path)}


@pytest.mark.parametrize("package", PACKAGES)
def test_dependency_direction(package: str) -> None:
    """No module of a package imports a project package it must not depend on (lazy imports included)."""
    offenders = []
    for path in _python_files(package):
        forbidden = (_top_levels(path) & set(PACKAGES)) - ALLOWED[package]
        if forbidden:
            offenders.append(f"{path.relative_to(ROOT)} imports {sorted(forbidden)}")
    assert not offenders, "\n".join(offenders)


@pytest.mark.parametrize("package", ["foiltools", "hydrofoil"])
def test_bottom_layers_use_numpy_and_scipy_only(package: str) -> None:
    """The bottom layers stay light: the standard library, numpy and scipy (plus optional back ends)."""
    stdlib = set(sys.stdlib_module_names)
    offenders = []
    for path in _python_files(package):
        extra = _top_levels(path) - stdlib - LIGHT_THIRD_PARTY - ALLOWED[package] - {"__future__"}
        extra -= OPTIONAL.get(path.name, set()) if package == "foiltools" else set()
        if extra:
            offenders.append(f"{path.relative_to(ROOT)} imports {sorted(extra)}")
    assert not offenders, "\n".join(offenders)


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for successor in graph[node]:
            if successor not in index:
                visit(successor)
                low[node] = min(low[node], low[successor])
            elif successor in on_stack:
                low[node] = min(low[node], index[successor])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


@pytest.mark.parametrize("package", PACKAGES)
def test_no_import_cycle_inside_a_package(package: str) -> None:
    """The modules of a package import each other one way only, lazy imports included.

    A package's ``__init__`` gathers the names of its modules; a module that imports the package
    itself (``from coupling import X``) therefore closes a cycle through the ``__init__``.
    """
    modules = {_module_name(path): path for path in _python_files(package)}
    graph = {name: _module_imports(path, modules) - {name} for name, path in modules.items()}
    cycles = _cycles(graph)
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(cycle) for cycle in cycles)


def _library_lines(package: str) -> int:
    return sum(len(path.read_text(encoding="utf-8").splitlines()) for path in _python_files(package))


def test_coupling_is_the_fsi_library_only() -> None:
    """coupling holds the FSI library (interfaces, transfers, adapters, the loop): at most 15 % of the lines."""
    library = {package: _library_lines(package) for package in PACKAGES}
    share = library["coupling"] / sum(library.values())
    assert share <= COUPLING_SHARE, f"coupling is {100 * share:.1f} % of the library's lines: {library}"


def test_no_function_longer_than_100_lines() -> None:
    """Every function outside tests/ reads in one screen or two: at most 100 lines, docstring included."""
    long = []
    for folder in (*PACKAGES, "benchmarks", "docs"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
            for node in ast.walk(tree):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    length = node.end_lineno - node.lineno + 1
                    if length > MAX_FUNCTION_LINES:
                        long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({length} lines)")
    assert not long, "\n".join(long)


def test_import_is_light() -> None:
    """Importing every package and the CLI loads neither gmsh, rerun, numba nor dask (lazy imports)."""
    code = (
        "import sys, foiltools, hydrofoil, beam1d, fem3d, bem, coupling, foilfsi, foilfsi.cli\n"
        "foilfsi.cli.build_parser()\n"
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


def test_every_imported_name_exists() -> None:
    """Every ``from MODULE import NAME`` of the packages, benchmarks and examples, lazy ones included,
    names something the module has: a renamed function breaks here, not in a benchmark run weeks later."""
    import importlib

    missing = []
    folders = [*PACKAGES, "benchmarks", "docs/examples"]
    for folder in folders:
        for path in sorted((ROOT / folder).rglob("*.py")):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            for node in ast.walk(tree):
                if not isinstance(node, ast.ImportFrom) or node.level or node.module is None:
                    continue
                if node.module.split(".")[0] not in (*PACKAGES, "benchmarks"):
                    continue
                module = importlib.import_module(node.module)
                for alias in node.names:
                    if alias.name != "*" and not hasattr(module, alias.name):
                        try:
                            importlib.import_module(f"{node.module}.{alias.name}")
                        except ModuleNotFoundError:
                            missing.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.module}.{alias.name}")
    assert not missing, "\n".join(missing)
