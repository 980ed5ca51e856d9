"""Shared test configuration."""

from __future__ import annotations

import json
import os
from importlib import resources
from pathlib import Path

import pytest

# Tests read recordings back; a user's RERUN=off would silently disable them.
os.environ.pop("RERUN", None)


# --- a reduced compare run shared by tests/test_compare_*.py and tests/test_record_compare.py --------

REDUCED_SUBSTITUTIONS = (
    # coarser panels (BEM) and free surface, a shorter beam and a coarser section mesh: the same foil
    ("chordwise_panels = 100          # paper §3.1", "chordwise_panels = 24"),
    ("spanwise_panels = 24            # paper §3.1", "spanwise_panels = 6"),
    ("streamwise_panels = 140         # paper §3.1", "streamwise_panels = 40"),
    ("spanwise_panels = 28            # paper §3.1", "spanwise_panels = 10"),
    ("[beam]\n", "[beam]\nn_elements = 12\n"),
    ("skin_element_size_m = 1.0e-3", "skin_element_size_m = 3.0e-3 #"),
    ("core_element_size_m = 4.0e-3", "core_element_size_m = 1.0e-2"),
)


def reduced_case_file(folder: Path) -> Path:
    """The default case with coarse meshes everywhere (a TOML file in ``folder``)."""
    text = (resources.files("hydrofoil") / "cases" / "ifremer-naca0015.toml").read_text(encoding="utf-8")
    for old, new in REDUCED_SUBSTITUTIONS:
        assert old in text, old
        text = text.replace(old, new)
    text = text.replace('name = "ifremer-naca0015"', 'name = "reduced-naca0015"')
    path = folder / "reduced.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def reduced_compare(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """``foilfsi compare --mesh coarse --alpha 0,4`` on the reduced case: (output directory, compare.json)."""
    from foilfsi.cli import main

    folder = tmp_path_factory.mktemp("compare")
    out = folder / "out"
    case_file = str(reduced_case_file(folder))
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
