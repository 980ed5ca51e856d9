"""``foilfsi flow`` and ``foilfsi convergence bem``: the JSON contract of docs/cli.md, files, errors.

Run on a copy of the embedded case with coarse meshes (the numbers are checked elsewhere; here the
command line, its defaults and outputs).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from convergence_recordings import check_convergence_recording
from foilfsi.cli import main


@pytest.fixture(scope="module")
def coarse_case_file(tmp_path_factory):
    """The coarse case of conftest (24 x 6 foil panels) with 40 x 8 free-surface panels."""
    import conftest

    return str(conftest.coarse_case_file(tmp_path_factory.mktemp("case"), {"mesh.free_surface.spanwise_panels": 8}))


def test_flow_json_record_and_vtu(coarse_case_file, tmp_path, capsys):
    vtu = tmp_path / "flow.vtu"
    assert main(["flow", "--case", coarse_case_file, "--json", "--vtu", str(vtu)]) == 0
    record = json.loads(capsys.readouterr().out)
    for key in ("cl", "cl_wake", "cd_induced", "force_n", "moment_nm", "n_panels", "time_s"):
        assert key in record
    assert record["n_panels"] == {"foil": 24 * 6 + 24, "wake": 6, "free_surface": 40 * 8}
    assert record["condition"] == pytest.approx(
        {"speed_m_s": 0.8, "alpha_deg": 4.0, "depth_m": 0.69, "depth_ratio": 2.76}
    )
    assert record["free_surface"] == "neumann-kelvin"
    assert record["cl"] > 0.2 and len(record["force_n"]) == 3
    meshio = pytest.importorskip("meshio")
    mesh = meshio.read(vtu)
    assert sum(len(block.data) for block in mesh.cells) == 168 + 6 + 320
    surface = np.concatenate(mesh.cell_data["surface"])
    assert set(surface.tolist()) == {0, 1, 2}


def test_flow_options_and_infinite_fluid(coarse_case_file, capsys):
    assert (
        main(["flow", "--case", coarse_case_file, "--no-free-surface", "--alpha", "2", "--speed", "1.2", "--json"]) == 0
    )
    record = json.loads(capsys.readouterr().out)
    assert record["n_panels"]["free_surface"] == 0 and record["free_surface"] == "none"
    assert record["condition"]["alpha_deg"] == 2.0 and record["condition"]["speed_m_s"] == 1.2
    assert main(["flow", "--case", coarse_case_file, "--free-surface", "rigid-lid", "--depth-ratio", "1"]) == 0
    assert "free surface: rigid-lid" in capsys.readouterr().out


def test_flow_bad_input_exits_2_with_one_line(coarse_case_file, capsys):
    assert main(["flow", "--case", coarse_case_file, "--depth-ratio", "0.05"]) == 2
    error = capsys.readouterr().err.strip()
    assert error.count("\n") == 0 and "free surface" in error
    assert main(["flow", "--case", coarse_case_file, "--speed", "0"]) == 2
    assert main(["flow", "--no-free-surface", "--free-surface", "rigid-lid"]) == 2


def test_convergence_bem_writes_json_and_png(coarse_case_file, tmp_path, capsys, headless_viewer):
    out = tmp_path / "study"
    assert main(["convergence", "bem", "--case", coarse_case_file, "--out", str(out), "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert len(record["levels"]) >= 3
    sizes = [level["size"] for level in record["levels"]]
    assert sizes == sorted(sizes, reverse=True)
    for name in ("cl", "cl_wake"):
        assert set(record["convergence"][name]) >= {"observed_order", "gci_fine", "extrapolated"}
    assert (out / "bem_convergence.json").exists() and (out / "bem_convergence.png").stat().st_size > 1000
    assert json.loads((out / "bem_convergence.json").read_text())["levels"] == record["levels"]
    summary = check_convergence_recording(
        out / "bem_convergence.rrd",
        {f"convergence.{name}": study for name, study in record["convergence"].items()},
        {
            "convergence.cl": "/convergence/difference/lift_coefficient/convergence_cl",
            "convergence.cl_wake": "/convergence/difference/lift_coefficient/convergence_cl_wake",
        },
        "h = 1/sqrt(foil side panels) (x 1e-5)",
    )
    assert "| 24 x 6 |" in summary  # the finest level's foil panels in the levels table
    from conftest import assert_opens_in_the_viewer

    assert_opens_in_the_viewer(headless_viewer, out / "bem_convergence.rrd")
