"""``foilfsi fsi --out`` writes its own recording through `foilfsi.recording.record_fsi`.

On the reduced case (coarse panels, 12 beam elements): the recorded tip-displacement history equals the
JSON's history, the converged structure and the panels' pressure are there, with static topology.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from foilfsi import recording
from foilfsi.cli import main
from round_off import EPS


def test_fsi_out_writes_the_recording(tmp_path: Path, headless_viewer) -> None:
    from conftest import assert_opens_in_the_viewer, coarse_case_file

    out = tmp_path / "out"
    code = main(
        ["fsi", "--model", "1d", "--case", str(coarse_case_file(tmp_path)), "--no-archimede", "--out", str(out)]
    )
    assert code == 0
    result = json.loads((out / "fsi-1d.json").read_text())
    path = out / "fsi-1d.rrd"
    iterations, tip_mm = recording.read_series(path, "/fsi/history/tip_displacement_mm/tip_displacement_m")
    np.testing.assert_array_equal(iterations, [row["iteration"] for row in result["history"]])
    # float64 both ways, one scaling to mm: 4 eps
    np.testing.assert_allclose(tip_mm, [1e3 * row["tip_displacement_m"] for row in result["history"]], rtol=4 * EPS)
    assert len(recording.read_component(path, "/fsi/structure/surface", "Mesh3D:triangle_indices", static=True)) == 1
    (pressure,) = recording.read_component(path, "/fsi/flow/pressure", "pressure_pa")
    assert pressure.shape == (result["settings"]["n_fluid_panels"],) and np.all(np.isfinite(pressure))
    (summary,) = recording.read_component(path, "/summary", "TextDocument:text")
    assert f"| iterations | {result['iterations']} |" in summary
    assert_opens_in_the_viewer(headless_viewer, path, tmp_path / "fsi.png")
