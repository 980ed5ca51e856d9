"""``foilfsi compare``: bad input and interruption give one clear line and leave no half-written file.

The interruption tests start the real command in a subprocess, wait until its 3D stage (a gmsh mesh)
has begun or finished, send SIGINT (Ctrl-C) or SIGTERM and check: exit code 130 or 143, one line on
stderr, the finished stages kept and valid, no summary file, no temporary file, no lock file. While
the first run holds the output folder, a second run into it is refused.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from foilfsi.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _environment(tmp_path: Path) -> dict[str, str]:
    return {
        **os.environ,
        "PYTHONPATH": str(ROOT),
        "FOILFSI_PROGRESS": "plain",
        "MPLCONFIGDIR": str(tmp_path / "mpl"),
    }


def test_unwritable_out_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert main(["compare", "--quick", "--out", str(blocker / "sub")]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("foilfsi: error: --out: cannot write to directory") and "\n" not in error


def test_bad_case_is_one_line_naming_the_embedded_cases(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--case", "no-such-foil", "--out", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err.strip()
    assert "--case" in error and "ifremer-naca0015" in error and "\n" not in error
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_bad_case_file_names_the_key(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from conftest import case_file

    bad = case_file(tmp_path, {"geometry.chord_m": -0.25}, name="bad.toml")
    assert main(["compare", "--case", str(bad), "--out", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err.strip()
    assert "geometry.chord_m" in error and "\n" not in error


def test_bad_alpha_list(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--alpha", "-4:x"]) == 2
    assert "--alpha" in capsys.readouterr().err


def test_suite_refuses_a_case(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--suite", "--case", "ifremer-naca0015"]) == 2
    assert "--case" in capsys.readouterr().err


def _start_compare(out: Path, tmp_path: Path) -> subprocess.Popen[str]:
    """The real command in a subprocess, with SIGINT handled as in a terminal's foreground job.

    A shell without job control (a CI script, ``cmd &``) starts its background jobs with SIGINT
    ignored, and an ignored signal stays ignored in the children (foilfsi keeps that convention):
    the child starts with the default disposition, as a terminal would give it.
    """
    return subprocess.Popen(
        [sys.executable, "-m", "foilfsi.cli", "compare", "--quick", "--out", str(out)],
        env=_environment(tmp_path),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def _wait_for_line(process: subprocess.Popen[str], prefix: str) -> list[str]:
    """Read the progress lines on stderr until one starts with ``prefix`` (the run is then past it)."""
    lines = []
    for line in process.stderr:
        lines.append(line)
        if line.startswith(prefix):
            return lines
    raise AssertionError(f"the run ended before {prefix!r}:\n{''.join(lines)}")


def _finish(process: subprocess.Popen[str], earlier: list[str]) -> str:
    try:
        _, rest = process.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        process.kill()
        raise
    return "".join(earlier) + rest


def _assert_interrupted_cleanly(out: Path, stderr: str) -> None:
    last_line = stderr.strip().splitlines()[-1]
    assert last_line.startswith("foilfsi: interrupted"), stderr
    assert "Traceback" not in stderr and "Exception ignored" not in stderr
    json.loads((out / "stages" / "section.json").read_text())  # the finished stage is complete
    assert not (out / "compare.json").exists() and not (out / "report.md").exists()
    leftovers = [p.name for p in out.rglob("*") if ".part" in p.name or p.name.startswith(".")]
    assert leftovers == []  # no temporary file, and the lock file is gone


@pytest.mark.slow  # a compare subprocess, interrupted
def test_ctrl_c_after_the_3d_mesh_exits_130_and_leaves_no_partial_file(tmp_path: Path) -> None:
    """gmsh must not take Ctrl-C over: the 3D stage (gmsh mesh) has finished when SIGINT is sent."""
    out = tmp_path / "out"
    process = _start_compare(out, tmp_path)
    earlier = _wait_for_line(process, "[ 3/13] 3D structure under reference:")
    process.send_signal(signal.SIGINT)
    stderr = _finish(process, earlier)
    assert process.returncode == 130, stderr
    _assert_interrupted_cleanly(out, stderr)


@pytest.mark.slow  # a compare subprocess, terminated
def test_folder_in_use_is_refused_and_sigterm_exits_143(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A second run into the same --out is refused while the first runs; SIGTERM then stops the first."""
    out = tmp_path / "out"
    leftover = out / "stages" / ".section.json.abc123.part.json"  # a crashed run's temporary file
    leftover.parent.mkdir(parents=True)
    leftover.write_text("{")
    process = _start_compare(out, tmp_path)
    earlier = _wait_for_line(process, "[ 3/13] 3D structure under reference ...")
    try:
        assert main(["compare", "--quick", "--out", str(out)]) == 2
        error = capsys.readouterr().err.strip()
        assert error.startswith("foilfsi: error: --out: directory") and "in use by foilfsi run pid" in error
        assert f"pid {process.pid}" in error and "\n" not in error
    finally:
        process.send_signal(signal.SIGTERM)
    stderr = _finish(process, earlier)
    assert process.returncode == 143, stderr
    assert not leftover.exists()  # the run that claimed the folder removed it
    _assert_interrupted_cleanly(out, stderr)


def test_progress_is_plain_lines_when_not_a_terminal() -> None:
    """Off a terminal the display is one line when a stage starts and one when it ends, with its time."""
    import io

    from foilfsi.progress import StageProgress

    stream = io.StringIO()
    with StageProgress(2, "compare demo", stream=stream) as progress:
        with progress.stage("section analysis"):
            pass
        with progress.stage("1D structure"):
            pass
    lines = stream.getvalue().splitlines()
    assert lines[0] == "compare demo: 2 stages"
    assert lines[1] == "[ 1/2] section analysis ..."
    assert lines[2].startswith("[ 1/2] section analysis: ") and lines[2].endswith(" s")
    assert lines[4].startswith("[ 2/2] 1D structure: ")
    assert set(progress.durations) == {"section analysis", "1D structure"}
