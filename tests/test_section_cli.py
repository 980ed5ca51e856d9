"""``foilfsi section`` and ``foilfsi convergence section``: the JSON contract of docs/cli.md and files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import case_file
from convergence_recordings import check_convergence_recording
from foilfsi.cli import main
from round_off import EPS, solve_tolerance

SECTION_KEYS = {
    "stiffness",
    "compliance",
    "shear_center_m",
    "tension_center_m",
    "mass_center_m",
    "mass_per_length_kg_m",
    "n_elements",
    "time_s",
    "k45_scale",
}


def _run_json(arguments: list[str], capsys: pytest.CaptureFixture) -> dict:
    assert main(arguments) == 0
    return json.loads(capsys.readouterr().out)


def _case_with_k45_scale(tmp_path: Path, scale: float) -> Path:
    return case_file(tmp_path, {"beam.k45_scale": scale}, name="edited.toml")


def test_section_json_holds_the_contract_keys_and_a_consistent_matrix(capsys, tmp_path) -> None:
    """The stiffness is the inverse of the symmetric compliance: K C = I and K = K' to the round-off of
    a 6x6 inversion, 100 cond eps of the Jacobi-scaled matrix (cond 4) relative to the products that
    cancel (measured 4.5 eps and 0.3 eps)."""
    report = _run_json(["section", "--json", "--out", str(tmp_path)], capsys)
    assert SECTION_KEYS <= set(report)
    stiffness, compliance = np.array(report["stiffness"]), np.array(report["compliance"])
    assert stiffness.shape == compliance.shape == (6, 6)
    inversion = solve_tolerance(stiffness)
    terms = np.abs(stiffness) @ np.abs(compliance)  # the size of the products that should cancel
    assert np.all(np.abs(stiffness @ compliance - np.eye(6)) <= inversion * terms)
    scale = np.sqrt(np.outer(np.diag(stiffness), np.diag(stiffness)))
    assert np.all(np.abs(stiffness - stiffness.T) <= inversion * scale)
    assert report["k45_scale"] == 1.0
    assert compliance[3, 4] > 0  # upward bending twists nose-up
    assert 0.0 < report["shear_center_m"][0] < 0.25 and report["n_elements"] > 0
    written = json.loads((tmp_path / "section.json").read_text(encoding="utf-8"))
    assert written["stiffness"] == report["stiffness"]


def test_section_applies_the_case_k45_scale(capsys, tmp_path) -> None:
    """K45 scaled, K44 kept: to the round-off of the 6x6 transforms to the shear center and back (a few
    tens of products, 64 eps; measured 1 eps)."""
    report = _run_json(["section", "--json", "--case", str(_case_with_k45_scale(tmp_path, 0.74))], capsys)
    assert report["k45_scale"] == 0.74
    assert report["stiffness"][3][4] == pytest.approx(0.74 * report["stiffness_uncorrected"][3][4], rel=64 * EPS)
    assert report["stiffness"][3][3] == pytest.approx(report["stiffness_uncorrected"][3][3], rel=64 * EPS)


def test_section_text_output_names_the_twist_direction(capsys) -> None:
    assert main(["section"]) == 0
    assert "nose-up" in capsys.readouterr().out


@pytest.mark.parametrize("command", [["section", "--convergence"], ["convergence", "section"]])
def test_convergence_study_writes_json_and_png(command: list[str], capsys, tmp_path, headless_viewer) -> None:
    """Four levels, every K term and the shear center per level, observed order and GCI, plot and JSON.

    A coarser base mesh (4 mm skin elements, levels 16 ... 2 mm) keeps the test short; the default
    levels run in the benchmark. Discretisation: the second finest level lies within 0.2 % of the
    finest (measured at most 0.028 %, the shear center; the changes fall about 4 times per halving of
    the elements, as h^2).
    """
    case = case_file(tmp_path, {"mesh.section.skin_element_size_m": 4.0e-3}, name="edited.toml")
    record = _run_json([*command, "--case", str(case), "--out", str(tmp_path), "--json"], capsys)
    assert len(record["levels"]) >= 4
    quantities = record["quantities"]
    assert {f"K{i}{j}" for i in range(1, 7) for j in range(i, 7)} <= set(quantities)
    assert "shear_center_x_m" in quantities
    for name in ("K11", "K44", "K55", "K66", "K45", "shear_center_x_m"):
        assert quantities[name]["significant"]
        assert "gci_fine" in quantities[name] and "observed_order" in quantities[name]
        assert len(quantities[name]["values"]) == len(record["levels"])
        assert quantities[name]["relative_change_to_finest"][-2] < 2e-3
    # the coarsest level whose significant terms all lie within the tolerance of the finest (docs/cli.md),
    # found here from the stored values; the second finest is within it (above), so it is at most that one
    significant = np.array([q["values"] for q in quantities.values() if q["significant"]])  # (terms, levels)
    within = np.all(
        np.abs(significant - significant[:, -1:]) < record["converged_tolerance"] * np.abs(significant[:, -1:]), axis=0
    )
    assert record["converged_level"] == int(np.argmax(within)) <= len(record["levels"]) - 2
    png = tmp_path / "section_convergence.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    on_disk = json.loads((tmp_path / "section_convergence.json").read_text(encoding="utf-8"))
    assert on_disk["quantities"]["K44"]["values"] == quantities["K44"]["values"]
    assert not list(tmp_path.glob(".*part*"))  # atomic writes left no temporary file
    summary = check_convergence_recording(
        tmp_path / "section_convergence.rrd",
        quantities,
        {
            "K11": "/convergence/difference/stiffness_diagonal/K11",
            "K44": "/convergence/difference/stiffness_diagonal/K44",
            "K45": "/convergence/difference/coupling_terms/K45",
            "shear_center_x_m": "/convergence/difference/centers/shear_center_x_m",
        },
        "skin element size (µm)",
    )
    left_out = [name for name, quantity in quantities.items() if not quantity["significant"]]
    assert left_out and all(name in summary.split("Not plotted")[1] for name in left_out)
    from conftest import assert_opens_in_the_viewer

    assert_opens_in_the_viewer(headless_viewer, tmp_path / "section_convergence.rrd")


def test_section_bad_case_exits_2(capsys, tmp_path) -> None:
    assert main(["section", "--case", str(tmp_path / "missing.toml")]) == 2
    assert "--case" in capsys.readouterr().err
