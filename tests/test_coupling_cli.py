"""``foilfsi fsi`` command line: bad input exits 2 with one line naming the option (docs/cli.md).

The successful and non-converging runs (exit 0 and 3) are in test_coupling_fsi.py, beside the other
coupled runs.
"""

from __future__ import annotations

import pytest

from foilfsi.cli import main


@pytest.mark.parametrize(
    ("arguments", "named"),
    [
        (["--model", "1d", "--speed", "0"], "--speed"),
        (["--model", "1d", "--depth-ratio", "-1"], "--depth-ratio"),
        (["--model", "1d", "--k45-scale", "3"], "--k45-scale"),
        (["--model", "2d"], "--model"),
        (["--model", "1d", "--alpha", "45"], "alpha"),
    ],
)
def test_bad_fsi_arguments_exit_2_with_one_line(capsys, arguments: list[str], named: str) -> None:
    assert main(["fsi", *arguments]) == 2
    error = capsys.readouterr().err.strip()
    assert len(error.splitlines()) == 1
    assert named in error


def test_unwritable_out_directory_exits_2(capsys, tmp_path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert main(["fsi", "--model", "1d", "--out", str(blocker / "sub")]) == 2
    assert "--out" in capsys.readouterr().err
