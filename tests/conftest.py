"""Shared test configuration."""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pytest
import tomli_w

from foilfsi.setup import CaseSetup, load_setup, setup_document

# Tests read recordings back; a user's RERUN=off would silently disable them.
os.environ.pop("RERUN", None)


# --- case files: the embedded default case, written back with changes --------------------------------


def set_keys(document: dict[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    """``document`` with each dotted case-file key of ``changes`` set to its TOML value (created where
    missing; an integer part indexes an array, ``laminates.skin.plies.0.angle_deg``). In place."""
    for dotted, value in changes.items():
        *parents, last = dotted.split(".")
        target: Any = document
        for key in parents:
            target = target[int(key)] if isinstance(target, list) else target.setdefault(key, {})
        target[int(last) if isinstance(target, list) else last] = value
    return document


def case_file(
    folder: Path, changes: Mapping[str, Any] | None = None, setup: CaseSetup | None = None, name: str = "case.toml"
) -> Path:
    """A case file in ``folder``: ``setup`` (default: the embedded default case) as `dump_setup` writes
    it, with ``changes`` (dotted keys, `set_keys`) set first, valid or not (the refusal tests use it)."""
    document = setup_document(setup if setup is not None else load_setup())
    path = folder / name
    path.write_text(tomli_w.dumps(set_keys(document, changes or {})), encoding="utf-8")
    return path


def coarse_setup() -> CaseSetup:
    """The default case on coarse meshes everywhere, named reduced-naca0015: the same foil, its panels
    (24 x 6 on the foil, 40 x 10 on the free surface), a 12-element beam and a coarser section mesh."""
    setup = load_setup()
    return setup.replaced(
        case=setup.case.replaced(name="reduced-naca0015"),
        section_mesh=dataclasses.replace(setup.section_mesh, skin_element_size=3.0e-3, core_element_size=1.0e-2),
        beam=dataclasses.replace(setup.beam, n_elements=12),
        bem=dataclasses.replace(setup.bem, chordwise_panels=24, spanwise_panels=6),
        free_surface=dataclasses.replace(setup.free_surface, streamwise_panels=40, spanwise_panels=10),
    )


def coarse_case_file(folder: Path, changes: Mapping[str, Any] | None = None, name: str = "reduced.toml") -> Path:
    """`coarse_setup` as a case file in ``folder``, with ``changes`` (dotted keys, `set_keys`)."""
    return case_file(folder, changes, coarse_setup(), name)


# --- what a converged FSI record must show ------------------------------------------------------------


def assert_stopping_rule_holds(record: Mapping[str, Any], coupling: Any) -> None:
    """The seed paper's stopping rule (§3.4) recomputed with numpy from an ``fsi`` record's history, not
    read from the loop: eps_s = |u_I - u_(I-1)| / |u_I| (tip displacement vectors) and eps_f =
    |F_I - F_(I-1)| / |F_I| (force magnitudes) are below ``coupling``'s tolerances at the last iteration
    and at no earlier one from I_min on, and ``iterations`` counts the history's rows."""
    import numpy as np

    history = record["history"]
    assert record["iterations"] == len(history) >= max(2, coupling.min_iterations)
    tips = np.array([row["tip_vector_m"] for row in history])
    forces = np.array([row["force_n"] for row in history])
    eps_s = np.linalg.norm(np.diff(tips, axis=0), axis=1) / np.linalg.norm(tips[1:], axis=1)
    eps_f = np.abs(np.diff(forces)) / np.abs(forces[1:])
    iteration = np.arange(2, len(history) + 1)
    met = (iteration >= coupling.min_iterations) & (eps_s < coupling.eps_structure) & (eps_f < coupling.eps_force)
    assert met[-1] and not met[:-1].any(), (eps_s, eps_f)


# --- a reduced compare run shared by tests/test_compare_*.py and tests/test_record_compare.py --------


@pytest.fixture(scope="session")
def reduced_compare(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """``foilfsi compare --mesh coarse --alpha 0,4`` on the reduced case: (output directory, compare.json)."""
    from foilfsi.cli import main

    folder = tmp_path_factory.mktemp("compare")
    out = folder / "out"
    case_file = str(coarse_case_file(folder))
    code = main(["compare", "--case", case_file, "--mesh", "coarse", "--alpha", "0,4", "--out", str(out)])
    assert code == 0
    return out, json.loads((out / "compare.json").read_text())


@pytest.fixture
def rrd_verify(tmp_path: Path):
    """Run ``rerun rrd verify PATH`` (the CLI installed next to this python); HOME redirected because
    the rerun CLI writes analytics files there. Returns the completed process."""
    import subprocess
    import sys

    rerun_cli = Path(sys.executable).with_name("rerun")
    if not rerun_cli.exists():
        pytest.skip("the rerun CLI is not installed next to this python")
    environment = {
        **os.environ,
        "HOME": str(tmp_path),
        "XDG_CONFIG_HOME": str(tmp_path),
        "XDG_DATA_HOME": str(tmp_path),
    }

    def verify(path: Path) -> subprocess.CompletedProcess:
        return subprocess.run(
            [str(rerun_cli), "rrd", "verify", str(path)], capture_output=True, text=True, env=environment, timeout=120
        )

    return verify


@pytest.fixture(scope="session")
def headless_viewer():
    """The real rerun viewer, headless (`foilfsi.viewer.HeadlessViewer`), shared by the session.

    It needs a Vulkan driver: without a GPU, Mesa's software one (``apt-get install -y
    mesa-vulkan-drivers``, which .ci/run installs when apt is there). Without one the viewer cannot
    start and the tests that use it are skipped, saying so.
    """
    import sys

    from foilfsi.viewer import HeadlessViewer, vulkan_available

    if not Path(sys.executable).with_name("rerun").exists():
        pytest.skip("the rerun viewer is not installed next to this python")
    if not vulkan_available():
        pytest.skip("no Vulkan driver for the rerun viewer: apt-get install -y mesa-vulkan-drivers")
    with HeadlessViewer() as viewer:
        yield viewer


def assert_opens_in_the_viewer(viewer, path: Path, screenshot: Path | None = None) -> None:
    """The viewer loads ``path`` and logs no error (its report is the failure message)."""
    report = viewer.look(path, screenshot)
    assert report.opened, report.describe()
