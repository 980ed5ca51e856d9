"""``foilfsi fsi`` command line (docs/cli.md): bad input exits 2 with one line naming the option; a run
writes the result JSON, whose history satisfies the stopping rule; a run that does not converge exits 3
and writes its history instead. The runs use a coarse BEM (60 x 16 panels, infinite fluid).
"""

from __future__ import annotations

import json

import pytest

from conftest import assert_stopping_rule_holds, case_file
from foilfsi.cli import main
from foilfsi.setup import load_setup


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


# --- the command line ---------------------------------------------------------------------------------


FAST_BEM = {"mesh.bem.free_surface": "none", "mesh.bem.chordwise_panels": 60, "mesh.bem.spanwise_panels": 16}


@pytest.fixture(scope="module")
def fast_case_file(tmp_path_factory):
    """The default case on a coarse BEM (60 x 16 panels, infinite fluid), as a TOML file."""
    return case_file(tmp_path_factory.mktemp("cases"), FAST_BEM, name="fast.toml")


def test_cli_writes_the_result_json(fast_case_file, tmp_path, capsys) -> None:
    assert (
        main(
            ["fsi", "--model", "1d", "--case", str(fast_case_file), "--no-archimede", "--json", "--out", str(tmp_path)]
        )
        == 0
    )
    printed = json.loads(capsys.readouterr().out)
    written = json.loads((tmp_path / "fsi-1d.json").read_text())
    for record in (printed, written):
        assert {"model", "converged", "iterations", "history", "relative", "cl", "time_s"} <= set(record)
        assert {"y_m", "vertical_displacement_m", "twist_deg"} <= set(record["relative"]["station"])
        assert {"iteration", "tip_displacement_m", "force_n", "eps_s", "eps_f"} <= set(record["history"][0])
    assert_stopping_rule_holds(written, load_setup().coupling)


def test_cli_non_convergence_exits_3_and_writes_the_history(tmp_path, capsys) -> None:
    iterations = {"coupling.min_iterations": 1, "coupling.max_iterations": 1}
    limited = case_file(tmp_path, {**FAST_BEM, **iterations}, name="limited.toml")
    assert main(["fsi", "--model", "1d", "--case", str(limited), "--no-archimede", "--out", str(tmp_path)]) == 3
    assert "not converged" in capsys.readouterr().err
    history = json.loads((tmp_path / "fsi-1d-history.json").read_text())
    assert set(history) == {"model", "converged", "message", "history"} and len(history["history"]) == 1
    assert not (tmp_path / "fsi-1d.json").exists()
