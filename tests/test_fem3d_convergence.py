"""``foilfsi convergence fem3d``: three levels, observed order and GCI (Roache 1994), PNG + JSON.

The study runs here on three small levels given in a case file (``[mesh.fem3d.coarse]`` ...), so the
test checks the plumbing and the GCI arithmetic; the real levels' GCI (< 2 % at the comparison level)
is measured by ``python -m benchmarks.fem3d`` and ``foilfsi convergence fem3d``. The arithmetic is
checked against the definitions (Celik et al., J. Fluids Eng. 130 (2008) 078001, Eqs. 3-4 and 7-8):
the recorded order p solves p ln r21 = |ln|e32/e21| + ln((r21^p - 1)/(r32^p - 1))| and the fine GCI is
1.25 |f1 - f2| / |f1| / (r21^p - 1), both evaluated here from the recorded level values.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

from conftest import case_file
from convergence_recordings import check_convergence_recording


def _level(chordwise_nodes: int, span_layers: int, thickness_elements: int) -> dict[str, int]:
    return {"chordwise_nodes": chordwise_nodes, "span_layers": span_layers, "thickness_elements": thickness_elements}


SMALL_LEVELS = {
    "mesh.fem3d.coarse": _level(9, 8, 1),
    "mesh.fem3d.medium": _level(13, 12, 2),
    "mesh.fem3d.fine": _level(17, 16, 2),
}


def _check_gci(study: dict, sizes: list[float], values: list[float]) -> None:
    """The recorded order and fine GCI against Celik's definitions (module docstring).

    The order is the fixed point of an iteration stopped at 1e-12: its equation holds to 1e-9 of
    p ln r21; the GCI is then a few float64 operations on it (1e-9 relative, the order's error
    amplified by r^p ln r / (r^p - 1) ~ 2).
    """
    (h3, h2, h1), (f3, f2, f1) = sizes[-3:], values[-3:]
    r21, r32 = h2 / h1, h3 / h2
    p = study["observed_order"]
    if (f3 - f2) / (f2 - f1) > 0:  # monotone changes: an order exists
        residual = p * math.log(r21) - abs(math.log(abs((f3 - f2) / (f2 - f1))) + math.log((r21**p - 1) / (r32**p - 1)))
        assert abs(residual) <= 1e-9 * p * math.log(r21)
    else:  # no order: the GCI takes p = 1 (the conservative default of foiltools.gci)
        assert math.isnan(p)
        p = 1.0
    assert math.isclose(study["gci_fine"], 1.25 * abs(f1 - f2) / abs(f1) / (r21**p - 1), rel_tol=1e-9)


def test_convergence_command_writes_json_and_png(tmp_path, headless_viewer):
    small = case_file(tmp_path, SMALL_LEVELS, name="small.toml")
    out = tmp_path / "study"
    command = [
        sys.executable,
        "-m",
        "foilfsi.cli",
        "convergence",
        "fem3d",
        "--case",
        str(small),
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
        _check_gci(study, sizes, values)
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
