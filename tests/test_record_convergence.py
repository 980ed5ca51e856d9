"""The mesh-convergence recording (`foilfsi.recording.record_convergence`) read back with `rerun.chunk.RrdReader`.

The study records here are built with `foiltools.gci.grid_convergence` from closed-form
level values: f(h) = f0 (1 + c (h / h_fine)^2) on sizes halved at every level converges with order 2
to f0, so the Richardson extrapolation is f0 and the plotted difference of level i is exactly
100 c (h_i / h_fine)^2 % (sign of c); a quantity whose last changes alternate in sign has no observed
order and is plotted against its finest value. What is checked: the plotted series are these
percentages on a timeline whose values are the sizes (µm), the GCI series are 100 x the record's
``gci_levels``, symmetry zeros are not plotted, the summary is markdown tables (no Python reprs), and
entity names stay unique under rerun's name normalisation (a collision is refused, no file written).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from foilfsi import recording
from foiltools.gci import grid_convergence
from round_off import EPS

SIZES = np.array([4e-3, 2e-3, 1e-3, 0.5e-3])  # m, refinement ratio 2
TIMELINE = "element size (µm)"
# (f0, c) of the second-order quantities: a large and a small term of opposite signs, as K11 and K45
SECOND_ORDER = {"K11": (3.2e6, 1e-3), "K45": (-327.0, -2e-3)}
OSCILLATING = [1.0, 1.1, 0.95, 1.0]  # changes +0.1, -0.15, +0.05: no observed order
SYMMETRY_ZERO = [1e-9, -2e-9, 1e-10, 3e-11]


def rerun_normalised(name: str) -> str:
    """rerun's normalisation of property and column names: ``.``, ``-`` and spaces become ``_``."""
    return re.sub(r"[.\- ]", "_", name)


def second_order_values(f0: float, c: float) -> np.ndarray:
    return f0 * (1.0 + c * (SIZES / SIZES[-1]) ** 2)


def study_record() -> dict:
    quantities = {
        name: grid_convergence(SIZES, second_order_values(*fc)).as_dict() for name, fc in SECOND_ORDER.items()
    }
    quantities["K16"] = grid_convergence(SIZES, OSCILLATING).as_dict()
    quantities["K13"] = {"values": SYMMETRY_ZERO, "significant": False}
    quantities["K11"]["significant"] = True
    return {"study": "section", "case": "closed-form", "quantities": quantities}


def layout() -> recording.ConvergenceLayout:
    return recording.ConvergenceLayout(
        title="Closed-form convergence",
        sizes=tuple(SIZES),
        size_timeline=TIMELINE,
        size_scale=1e6,
        groups=(
            recording.QuantityGroup("stiffness", {"K11": "K11 EA", "K13": "K13"}),
            recording.QuantityGroup("coupling terms", {"K45": "K45 (bend-twist)", "K16": "K16"}),
        ),
        level_rows=tuple({"level": i, "element (mm)": 1e3 * h, "elements": 100 * 4**i} for i, h in enumerate(SIZES)),
        notes=("Converged level: 2.",),
    )


@pytest.fixture(scope="module")
def convergence_recording(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    path = tmp_path_factory.mktemp("convergence") / "section_convergence.rrd"
    study = study_record()
    outcome = recording.record_convergence(study, path, layout=layout())
    assert outcome.written and outcome.path == path
    return path, study


def entity_paths(path: Path) -> set[str]:
    from rerun.chunk import RrdReader

    return {str(chunk.entity_path) for chunk in RrdReader(path).store().stream().to_chunks()}


def test_plotted_series_are_the_differences_to_the_richardson_value_in_percent(convergence_recording) -> None:
    """Second order to f0: level i lies 100 c (h_i / h_fine)^2 % from f0, at abscissa h_i in µm.

    Tolerance: the order comes from a fixed-point iteration stopped at 1e-12 and the extrapolation
    from differences of values ~1e-3 apart relative to f0, so the extrapolated f0 carries about 1e-12
    relative error: 1e-9 % of absolute error is far above it and far below any wrong reference (the
    finest level lies 100 |c| % = 0.1 % away).
    """
    path, study = convergence_recording
    for name, group in (("K11", "stiffness"), ("K45", "coupling_terms")):
        f0, c = SECOND_ORDER[name]
        sizes_um, logged = recording.read_series(path, f"/convergence/difference/{group}/{name}", timeline=TIMELINE)
        np.testing.assert_array_equal(sizes_um, [500, 1000, 2000, 4000])  # read back sorted by the size
        expected = 100.0 * c * np.sign(f0) * (SIZES[::-1] / SIZES[-1]) ** 2
        np.testing.assert_allclose(logged, expected, rtol=0.0, atol=1e-9)
        # and against the study record itself: (f - extrapolated) / |extrapolated|
        quantity = study["quantities"][name]
        from_record = 100.0 * (np.array(quantity["values"]) - quantity["extrapolated"]) / abs(quantity["extrapolated"])
        # the same float64 operations each way, up to their order: 16 eps of 100 |v| / |v_ref|
        round_off = 16 * EPS * 100.0 * np.abs(quantity["values"]).max() / abs(quantity["extrapolated"])
        np.testing.assert_allclose(logged, from_record[::-1], rtol=0.0, atol=round_off)
        (extrapolated,) = recording.read_component(path, f"/convergence/difference/{group}/{name}", "reference_value")
        assert float(extrapolated[0]) == quantity["extrapolated"]


def test_a_quantity_without_observed_order_is_plotted_against_its_finest_value(convergence_recording) -> None:
    path, study = convergence_recording
    assert np.isnan(study["quantities"]["K16"]["observed_order"])
    sizes_um, logged = recording.read_series(path, "/convergence/difference/coupling_terms/K16", timeline=TIMELINE)
    np.testing.assert_array_equal(sizes_um, [500, 1000, 2000, 4000])
    # exact but for the roundings of (0.95 - 1) / 1 etc. in binary floating point: 16 eps of 100 %
    np.testing.assert_allclose(logged, [0.0, -5.0, 10.0, 0.0], rtol=0.0, atol=16 * EPS * 100.0)


def test_gci_series_are_the_record_gci_of_each_level_in_percent(convergence_recording) -> None:
    path, study = convergence_recording
    sizes_um, logged = recording.read_series(path, "/convergence/gci/stiffness/K11", timeline=TIMELINE)
    np.testing.assert_array_equal(sizes_um, [500, 1000, 2000])  # every level but the coarsest
    np.testing.assert_array_equal(logged, 100.0 * np.array(study["quantities"]["K11"]["gci_levels"])[::-1])


def test_symmetry_zeros_are_not_plotted_and_each_plot_has_the_h0_marker(convergence_recording) -> None:
    path, _ = convergence_recording
    plotted = {p for p in entity_paths(path) if p.startswith("/convergence/")}
    assert not any(p.endswith("/K13") for p in plotted)
    assert plotted == {
        f"/convergence/{kind}/{group}/{name}"
        for kind in ("difference", "gci")
        for group, names in (("stiffness", ["K11"]), ("coupling_terms", ["K45", "K16"]))
        for name in [*names, recording.LIMIT_ENTITY]
    }
    sizes_um, logged = recording.read_series(
        path, f"/convergence/difference/stiffness/{recording.LIMIT_ENTITY}", TIMELINE
    )
    np.testing.assert_array_equal(sizes_um, [0])
    np.testing.assert_array_equal(logged, [0.0])


def test_blueprint_groups_differences_over_gci_beside_the_summary(convergence_recording) -> None:
    path, _ = convergence_recording
    views = recording.read_blueprint_views(path)
    assert views == {
        "stiffness: difference to reference (%)": ("TimeSeries", "/convergence/difference/stiffness"),
        "stiffness: GCI (%)": ("TimeSeries", "/convergence/gci/stiffness"),
        "coupling terms: difference to reference (%)": ("TimeSeries", "/convergence/difference/coupling_terms"),
        "coupling terms: GCI (%)": ("TimeSeries", "/convergence/gci/coupling_terms"),
        "Summary": ("TextDocument", "/summary"),
    }
    containers = recording.read_blueprint_containers(path)
    assert ("vertical", "stiffness", ["stiffness: difference to reference (%)", "stiffness: GCI (%)"]) in containers


def test_summary_is_markdown_tables_without_python_reprs(convergence_recording) -> None:
    path, study = convergence_recording
    (summary,) = recording.read_component(path, "/summary", "TextDocument:text")
    assert "array(" not in summary and "{'" not in summary and "[[" not in summary
    assert "| level | element (mm) | elements |" in summary and "| 3 | 0.5 | 6400 |" in summary
    assert (
        "| quantity | finest value | ref | L0 (%) | L1 (%) | L2 (%) | L3 (%) | order p | extrapolated | GCI fine (%) |"
        in summary
    )
    k11 = study["quantities"]["K11"]
    row = next(line for line in summary.splitlines() if line.startswith("| K11 EA |"))
    cells = [cell.strip() for cell in row.strip("|").split("|")]
    assert cells[1] == f"{k11['values'][-1]:.6g}" and cells[2] == "R"
    assert cells[3:7] == [f"{d:+.3g}" for d in 100.0 * 1e-3 * (SIZES / SIZES[-1]) ** 2]
    assert float(cells[7]) == pytest.approx(2.0, rel=1e-3)  # the order, to the table's 3 digits
    assert float(cells[9]) == pytest.approx(100.0 * k11["gci_fine"], rel=1e-2)
    k16 = next(line for line in summary.splitlines() if line.startswith("| K16 |"))
    assert "| F |" in k16 and "| – |" in k16  # finest reference, no order
    assert "Not plotted" in summary and "K13" in summary and "Converged level: 2." in summary


def test_entity_names_stay_unique_after_rerun_normalisation(convergence_recording, tmp_path: Path) -> None:
    """Entity parts are made of letters, digits and ``_``; names that would collide are refused."""
    path, _ = convergence_recording
    parts = [p.split("/") for p in entity_paths(path)]
    assert all(rerun_normalised(part) == part for parts_of_path in parts for part in parts_of_path)
    fem3d_names = ["tip-force:100@0.25/twist_deg", "tip-force:100@0.25/vertical_displacement_m", "reference/twist_deg"]
    made = [recording.entity_name(name) for name in fem3d_names]
    assert len({rerun_normalised(name) for name in made}) == len(fem3d_names)

    study = grid_convergence(SIZES, second_order_values(1.0, 1e-2)).as_dict()
    colliding = {"study": "fem3d", "quantities": {"tip-force/twist": study, "tip_force.twist": study}}
    target = tmp_path / "colliding.rrd"
    with pytest.raises(ValueError, match="collide"):
        recording.record_convergence(colliding, target, layout=layout())
    assert list(tmp_path.iterdir()) == []


def test_sizes_rounded_too_coarsely_are_refused(tmp_path: Path) -> None:
    coarse = recording.ConvergenceLayout(title="t", sizes=(4.2e-3, 2.1e-3, 1.05e-3), size_timeline="mm", size_scale=1e3)
    study = {"quantities": {"q": grid_convergence(coarse.sizes, [1.3, 1.1, 1.0]).as_dict()}}
    with pytest.raises(ValueError, match="size_scale"):
        recording.record_convergence(study, tmp_path / "coarse.rrd", layout=coarse)


def test_without_layout_the_sizes_come_from_the_quantities(tmp_path: Path) -> None:
    study = grid_convergence(SIZES, second_order_values(2.0, 1e-2))
    path = tmp_path / "plain.rrd"
    recording.record_convergence({"study": "plain", "quantities": {"twist": study.as_dict()}}, path)
    timeline = "mesh size (x 1e-06)"  # the smallest size 5e-4 needs 1e6 to round within 0.5 %
    sizes, logged = recording.read_series(path, "/convergence/difference/other_quantities/twist", timeline=timeline)
    np.testing.assert_array_equal(sizes, [500, 1000, 2000, 4000])
    # the extrapolated value's 1e-12 relative error, as in the first test: 1e-9 % is far above it
    np.testing.assert_allclose(logged, 1.0 * (SIZES[::-1] / SIZES[-1]) ** 2, rtol=0.0, atol=1e-9)


def test_rrd_verify(convergence_recording, rrd_verify) -> None:
    path, _ = convergence_recording
    completed = rrd_verify(path)
    assert completed.returncode == 0, completed.stderr
