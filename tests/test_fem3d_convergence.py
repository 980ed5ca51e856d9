"""``foilfsi convergence fem3d``: three levels, observed order and GCI (Roache 1994), PNG + JSON.

The study runs here on three small levels given in a case file (``[mesh.fem3d.coarse]`` ...), so the
test checks the plumbing and the GCI arithmetic; the real levels' GCI (< 2 % at the comparison level)
is measured by ``python -m benchmarks.fem3d`` and ``foilfsi convergence fem3d``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from importlib import resources

from convergence_recordings import check_convergence_recording
from foiltools.gci import grid_convergence


def test_convergence_command_writes_json_and_png(tmp_path, headless_viewer):
    text = (resources.files("hydrofoil") / "cases" / "ifremer-naca0015.toml").read_text(encoding="utf-8")
    text += (
        "\n[mesh.fem3d.coarse]\nchordwise_nodes = 9\nspan_layers = 8\nthickness_elements = 1\n"
        "[mesh.fem3d.medium]\nchordwise_nodes = 13\nspan_layers = 12\nthickness_elements = 2\n"
        "[mesh.fem3d.fine]\nchordwise_nodes = 17\nspan_layers = 16\nthickness_elements = 2\n"
    )
    case_file = tmp_path / "small.toml"
    case_file.write_text(text, encoding="utf-8")
    out = tmp_path / "study"
    command = [
        sys.executable,
        "-m",
        "foilfsi.cli",
        "convergence",
        "fem3d",
        "--case",
        str(case_file),
        "--out",
        str(out),
    ]
    result = subprocess.run([*command, "--json"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout)
    assert (out / "fem3d_convergence.png").read_bytes()[:4] == b"\x89PNG"
    assert json.loads((out / "fem3d_convergence.json").read_text())["study"] == "fem3d"
    assert [level["level"] for level in record["levels"]] == ["coarse", "medium", "fine"]
    dofs = [level["n_dofs"] for level in record["levels"]]
    assert dofs == sorted(dofs)
    for name, study in record["quantities"].items():
        load, key = name.split("/")
        values = [level["results"][load][key] for level in record["levels"]]
        sizes = [level["element_size_m"] for level in record["levels"]]
        assert study["values"] == values
        assert study["gci_fine"] == grid_convergence(sizes, values).gci_fine
    assert record["gci_fine_max"] == max(q["gci_fine"] for q in record["quantities"].values())
    check_convergence_recording(
        out / "fem3d_convergence.rrd",
        record["quantities"],
        {
            "tip-force:100@0.25/vertical_displacement_m": "/convergence/difference/station_vertical_displacement/"
            "tip_force_100_0_25_vertical_displacement_m",
            "tip-torque:5/twist_deg": "/convergence/difference/station_twist/tip_torque_5_twist_deg",
        },
        "element size (µm)",
    )
    from conftest import assert_opens_in_the_viewer

    assert_opens_in_the_viewer(headless_viewer, out / "fem3d_convergence.rrd")
