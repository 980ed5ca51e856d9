"""What every result file records about how it was made: the case, the settings and the versions."""

from __future__ import annotations

import dataclasses
import platform
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

from foilfsi.setup import CaseSetup
from hydrofoil.case import Case

__all__ = ["case_record", "settings_record", "software_versions"]

_PACKAGES = ("foilfsi", "numpy", "scipy", "scikit-fem", "gmsh", "meshio", "rerun-sdk", "matplotlib", "numba")


def software_versions() -> dict[str, str]:
    """Versions of Python, foilfsi and its main dependencies, plus the git commit when run from a checkout."""
    versions = {"python": platform.python_version(), "platform": platform.platform()}
    for name in _PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    root = Path(__file__).resolve().parents[1]  # the checkout's root, which holds the packages (flat layout)
    if (root / ".git").exists():
        try:
            commit = subprocess.run(
                ["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=5
            )
            if commit.returncode == 0:
                versions["git_commit"] = commit.stdout.strip()
        except (OSError, subprocess.SubprocessError):
            pass
    return versions


def case_record(case: Case) -> dict[str, Any]:
    """Name, description, source and the main geometry of a case."""
    return {
        "name": case.name,
        "description": case.description,
        "source": case.source,
        "chord_m": case.foil.chord,
        "span_m": case.foil.span,
        "tip_chord_ratio": case.foil.tip_chord_ratio,
        "station_y_m": case.station_y,
        "skin": [
            {
                "laminate": region.laminate.name,
                "plies": [
                    {"material": ply.material.name, "thickness_m": ply.thickness, "angle_deg": ply.angle_deg}
                    for ply in region.laminate.plies
                ],
            }
            for region in case.skin.regions
        ],
        "core": case.core.name if case.core is not None else None,
    }


def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if hasattr(value, "value") and hasattr(type(value), "__members__"):
        return value.value
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def settings_record(setup: CaseSetup) -> dict[str, Any]:
    """Every solver settings block of a setup, as plain values."""
    blocks = ("section_mesh", "beam", "fem3d", "bem", "free_surface", "coupling")
    return {name: _plain(getattr(setup, name)) for name in blocks}
