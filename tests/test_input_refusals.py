"""Inputs the case reader and the options accept but no run can finish are refused at once (issue 14).

Findings 5 and 6, each with its exact input: exit code 2, one line on stderr naming the field, no
traceback, and before any long work. "Before any long work" is checked without timing: gmsh's mesh
generation and the panel method's assembly are replaced by functions that fail the test if they are
called, so a refusal that came after meshing or allocating would be a failure, not a slow pass. One
subprocess run per size finding checks the real command line (with a generous timeout that only turns
a hang into a failure). The size estimates themselves are checked against the meshes they predict.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from importlib import resources
from pathlib import Path

import pytest

from beam1d.settings import SectionMeshSettings
from conftest import case_file
from coupling.interfaces import StructuralModelKind
from fem3d.settings import Fem3dSettings, MeshLevel
from foilfsi.cli import main
from foilfsi.setup import load_setup
from foiltools.errors import InputError
from foiltools.machine import SizeEstimate, check_fits, usable_memory_bytes
from hydrofoil import load_case

ROOT = Path(__file__).resolve().parents[1]
# The embedded file as text, for the one test of the reader that needs the bytes (a byte-order mark).
DEFAULT_TEXT = (resources.files("hydrofoil") / "cases" / "ifremer-naca0015.toml").read_text(encoding="utf-8")
RUNNING_AS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


@contextlib.contextmanager
def read_only(folder: Path) -> Iterator[None]:
    """``folder`` read-only for this process: mode 0555, and for root (who ignores modes) the immutable
    attribute (``chattr +i``, ext4 and others); skips the test where neither stops a write."""
    folder.chmod(0o555)
    immutable = False
    if RUNNING_AS_ROOT and shutil.which("chattr"):
        immutable = subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode == 0
    try:
        probe = folder / ".probe"
        try:
            probe.write_text("")
        except OSError:
            pass
        else:
            probe.unlink()
            pytest.skip("this file system lets this user write into a read-only folder")
        yield
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(folder)], check=True)
        folder.chmod(0o755)


CHORD_100 = {"geometry.chord_m": 100}
FEM3D_HUGE = {"mesh.fem3d.coarse": {"chordwise_nodes": 2000, "span_layers": 5000, "thickness_elements": 200}}
PANELS_2000 = {"mesh.bem.chordwise_panels": 2000}


def one_line_error(capsys: pytest.CaptureFixture[str], code: int, field: str) -> str:
    """Assert a refusal: exit code 2, one line ``foilfsi: error: FIELD...``, no traceback; return it."""
    captured = capsys.readouterr()
    error = captured.err.strip()
    assert code == 2, captured.err
    assert "\n" not in error and "Traceback" not in error, error
    assert error.startswith("foilfsi: error: ") and field in error.split(": ")[2], error
    return error


@pytest.fixture
def no_long_work(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail the test if a mesh is generated or a panel system assembled."""
    import gmsh

    import bem.solver

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the long work started before the input was refused")

    monkeypatch.setattr(gmsh.model.mesh, "generate", refuse)
    monkeypatch.setattr(bem.solver.FlowSolver, "_assemble", refuse)


# --- finding 5: sizes --------------------------------------------------------------------------------


def test_chord_of_100_m_refuses_the_section_before_meshing(tmp_path, capsys, no_long_work) -> None:
    """``geometry.chord_m = 100`` hung ``foilfsi section`` in gmsh's core mesher."""
    path = case_file(tmp_path, CHORD_100)
    error = one_line_error(capsys, main(["section", "--case", str(path)]), "geometry.chord_m")
    assert "100,000 accepted" in error and "elements" in error and "this machine has" in error


@pytest.mark.parametrize(
    "command",
    [
        ["fsi", "--model", "1d"],
        ["structure", "--model", "1d", "--load", "reference"],
        ["convergence", "section"],
    ],
)
def test_chord_of_100_m_refuses_every_command_that_builds_the_section(
    tmp_path, capsys, no_long_work, command: list[str]
) -> None:
    path = case_file(tmp_path, CHORD_100)
    one_line_error(capsys, main([*command, "--case", str(path)]), "geometry.chord_m")


def test_huge_3d_level_refuses_structure_before_meshing(tmp_path, capsys, no_long_work) -> None:
    """A ``[mesh.fem3d.coarse]`` of 2000 / 5000 / 200 hung ``structure --model 3d``."""
    path = case_file(tmp_path, FEM3D_HUGE)
    code = main(["structure", "--model", "3d", "--load", "reference", "--mesh", "coarse", "--case", str(path)])
    error = one_line_error(capsys, code, "mesh.fem3d.coarse")
    assert "DOFs" in error and "this machine has" in error and "80%" in error


def test_huge_3d_level_refuses_the_fem3d_convergence_study(tmp_path, capsys, no_long_work) -> None:
    path = case_file(tmp_path, FEM3D_HUGE)
    code = main(["convergence", "fem3d", "--case", str(path), "--out", str(tmp_path / "out")])
    one_line_error(capsys, code, "mesh.fem3d.coarse")
    assert not (tmp_path / "out").exists()


def test_2000_chordwise_panels_refuse_flow_before_allocating(tmp_path, capsys, no_long_work) -> None:
    """``[mesh.bem] chordwise_panels = 2000`` made ``flow`` allocate 21.7 GiB (and the LU as much)."""
    path = case_file(tmp_path, PANELS_2000)
    error = one_line_error(capsys, main(["flow", "--case", str(path)]), "mesh.bem")
    assert "53,920 unknowns" in error and "GiB of memory" in error and "this machine has" in error


@pytest.mark.parametrize("command", [["fsi", "--model", "3d"], ["compare"], ["sweep", "--alpha", "0"]])
def test_2000_chordwise_panels_refuse_every_command_with_the_panel_method(
    tmp_path, capsys, no_long_work, command: list[str]
) -> None:
    path = case_file(tmp_path, PANELS_2000)
    code = main([*command, "--case", str(path), "--out", str(tmp_path / "out")])
    one_line_error(capsys, code, "mesh.bem")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("command", "changes", "field"),
    [
        (["section"], CHORD_100, "geometry.chord_m"),
        (["structure", "--model", "3d", "--load", "reference", "--mesh", "coarse"], FEM3D_HUGE, "mesh.fem3d"),
        (["flow"], PANELS_2000, "mesh.bem"),
    ],
)
def test_size_refusals_from_the_command_line(tmp_path, command, changes, field) -> None:
    """The real command: exit 2 and one line (the timeout turns a hang into a failure, it times nothing)."""
    path = case_file(tmp_path, changes)
    result = subprocess.run(
        [sys.executable, "-m", "foilfsi.cli", *command, "--case", str(path)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    assert result.returncode == 2, result.stderr
    assert result.stdout == "" and result.stderr.count("\n") == 1 and field in result.stderr


def test_the_default_case_fits_every_command() -> None:
    """The estimates of the embedded default case, at its finest levels, pass the checks (no false refusal)."""
    from foilfsi.sizes import check_run, check_section_levels
    from foilfsi.studies.section_convergence import DEFAULT_FACTORS

    setup = load_setup()
    check_section_levels(setup, [setup.section_mesh.refined(factor) for factor in DEFAULT_FACTORS])
    models = [(StructuralModelKind.BEAM, None)] + [(StructuralModelKind.FOIL3D, level) for level in MeshLevel]
    check_run(setup, models=models, flow=setup.bem.free_surface)


# --- the estimates against the meshes they predict ---------------------------------------------------


def test_section_mesh_estimate_matches_the_mesher() -> None:
    """Stations and skin elements are exact; the core count is within 15 % (measured -12 % to +7 % over
    chords of 0.25 to 2 m and refinement factors 0.25 to 2, beam1d.section.mesher)."""
    from beam1d.section import estimate_section_mesh, mesh_section, section_from_case

    case = load_case()
    section = section_from_case(case)
    for settings in (SectionMeshSettings(), SectionMeshSettings().refined(0.5)):
        estimate = estimate_section_mesh(section, settings)
        mesh = mesh_section(section, settings)
        core = mesh.info["core_quadrilaterals"] + mesh.info["core_triangles"]
        assert estimate.stations == mesh.info["stations"]
        assert estimate.skin_elements == mesh.n_elements - core
        assert abs(estimate.core_elements / core - 1.0) < 0.15
        assert abs(estimate.nodes / len(mesh.nodes) - 1.0) < 0.15


def test_foil_mesh_estimate_matches_gmsh_and_the_model() -> None:
    """Skin points within 1 %, nodes and tetrahedra within 15 % and DOFs within 15 % at the coarse level
    (the least accurate one: +8 % nodes, +13 % tetrahedra, fem3d.mesh)."""
    from fem3d import build_foil_model, estimate_foil_mesh, foil_mesh

    case = load_case()
    sizes = Fem3dSettings().sizes(MeshLevel.COARSE)
    estimate = estimate_foil_mesh(case, sizes)
    mesh = foil_mesh(case, MeshLevel.COARSE)
    assert abs(estimate.nodes / mesh.n_nodes - 1.0) < 0.15
    assert abs(estimate.tetrahedra / len(mesh.tetrahedra) - 1.0) < 0.15
    model = build_foil_model(case, mesh)
    assert abs(estimate.skin_points / len(model.skin.points) - 1.0) < 0.01
    from fem3d import estimate_foil_model

    size = estimate_foil_model(case, MeshLevel.COARSE).size
    dofs = int(size.split(" and ")[1].split(" DOFs")[0].replace(",", ""))
    assert abs(dofs / model.n_dofs - 1.0) < 0.15


def test_panel_counts_of_the_estimate_are_those_of_the_problem() -> None:
    """The unknowns of the panel system are counted exactly (foil panels with the caps, free surface)."""
    from bem import estimate_flow_problem, problem_from_case
    from bem.settings import FreeSurfaceModel

    case = load_case()
    for model in (FreeSurfaceModel.NEUMANN_KELVIN, FreeSurfaceModel.RIGID_LID):
        problem = problem_from_case(case, free_surface=model, warn=False)
        grid = problem.free_surface_grid
        unknowns = problem.body.n_panels + (0 if grid is None else grid.mesh.n_panels)
        assert estimate_flow_problem(case, model).size.startswith(f"{unknowns:,} unknowns")


# --- foiltools.machine -------------------------------------------------------------------------------


def test_usable_memory_is_capped_by_the_cgroup_limit(monkeypatch) -> None:
    import foiltools.machine as machine

    physical = machine._physical_memory_bytes()
    assert 0 < usable_memory_bytes() <= physical
    monkeypatch.setattr(machine, "_cgroup_memory_limit", lambda: 2**30)
    assert usable_memory_bytes() == min(physical, 2**30)


def test_check_fits_adds_up_what_is_held_and_names_the_largest() -> None:
    small = SizeEstimate("the small model", ("mesh.small",), "10 elements", 3e9)
    large = SizeEstimate("the large model", ("mesh.large",), "1,000 elements", 6e9)
    check_fits([small], available_bytes=10**10)
    check_fits([large], available_bytes=10**10)
    with pytest.raises(InputError) as caught:
        check_fits([small, large], available_bytes=10**10)  # 9e9 > 80 % of 1e10
    assert caught.value.field == "mesh.large, mesh.small"
    assert "the small model: 2.79 GiB" in str(caught.value) and "9.31 GiB" in str(caught.value)


def test_check_fits_applies_the_element_limit_whatever_the_memory() -> None:
    capped = SizeEstimate("the mesh", ("mesh.x",), "about 200 elements", 1.0, count=200, count_limit=100)
    with pytest.raises(InputError, match="more than the 100 accepted") as caught:
        check_fits([capped], available_bytes=10**12)
    assert caught.value.field == "mesh.x"
    check_fits([dataclasses.replace(capped, count=100)], available_bytes=10**12)


# --- finding 6 ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("json_output", [[], ["--json"]])
def test_zero_densities_are_refused(tmp_path, capsys, json_output: list[str]) -> None:
    """All densities 0 crashed ``section`` (TypeError) and gave ``section --json`` a null mass center."""
    massless = {f"materials.{name}.density_kg_m3": 0.0 for name in ("taffeta", "ud-glass", "airex")}
    path = case_file(tmp_path, massless, name="massless.toml")
    error = one_line_error(capsys, main(["section", "--case", str(path), *json_output]), "density_kg_m3")
    assert "materials.taffeta.density_kg_m3" in error and "> 0" in error
    assert capsys.readouterr().out == ""


def test_empty_compare_alpha_is_refused(tmp_path, capsys) -> None:
    """``compare --alpha ""`` was taken as no --alpha."""
    code = main(["compare", "--alpha", "", "--out", str(tmp_path / "out")])
    one_line_error(capsys, code, "--alpha")
    assert not (tmp_path / "out").exists()


def test_compare_alpha_range_is_capped(tmp_path, capsys) -> None:
    """``--alpha=-20:20:1e-5`` was accepted as 4 million FSI stages."""
    code = main(["compare", "--alpha=-20:20:1e-5", "--out", str(tmp_path / "out")])
    error = one_line_error(capsys, code, "--alpha")
    assert "4000001 values" in error and "at most 41" in error


def test_sweep_step_too_small_to_count_is_refused(tmp_path, capsys) -> None:
    """``sweep --alpha 0:4:1e-320`` ended in OverflowError (floor of an infinite quotient)."""
    code = main(["sweep", "--alpha", "0:4:1e-320", "--out", str(tmp_path / "out")])
    error = one_line_error(capsys, code, "--alpha")
    assert "step too small" in error and "10000" in error


@pytest.fixture
def no_compare_run(monkeypatch: pytest.MonkeyPatch) -> None:
    import foilfsi.studies.compare as compare

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("the comparison started before the output folder was checked")

    monkeypatch.setattr(compare, "run_compare", refuse)


def test_compare_refuses_stages_that_is_a_file(tmp_path, capsys, no_compare_run) -> None:
    """``OUT/stages`` a file ended in FileExistsError."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "stages").write_text("in the way", encoding="utf-8")
    error = one_line_error(capsys, main(["compare", "--quick", "--out", str(out)]), "--out")
    assert "stages" in error


def test_compare_refuses_read_only_stages(tmp_path, capsys, no_compare_run) -> None:
    """``OUT/stages`` read-only ended in PermissionError."""
    out = tmp_path / "out"
    (out / "stages").mkdir(parents=True)
    (out / "stages" / "section.json").write_text("{}", encoding="utf-8")
    with read_only(out / "stages"):
        error = one_line_error(capsys, main(["compare", "--quick", "--out", str(out)]), "--out")
    assert "stages" in error and (out / "stages" / "section.json").is_file()


@pytest.mark.parametrize(
    "command",
    [["structure", "--model", "3d", "--load", "reference", "--mesh", "coarse"], ["flow"]],
)
def test_vtu_into_a_directory_is_refused_before_the_solve(tmp_path, capsys, no_long_work, command) -> None:
    """``structure --vtu DIR`` (and ``flow --vtu DIR``) failed only after the whole solve."""
    one_line_error(capsys, main([*command, "--vtu", str(tmp_path)]), "--vtu")


@pytest.mark.parametrize(
    "command",
    [["structure", "--model", "3d", "--load", "reference", "--mesh", "coarse"], ["flow"]],
)
def test_vtu_into_a_read_only_folder_is_refused_before_the_solve(tmp_path, capsys, no_long_work, command) -> None:
    folder = tmp_path / "read-only"
    folder.mkdir()
    with read_only(folder):
        one_line_error(capsys, main([*command, "--vtu", str(folder / "model.vtu")]), "--vtu")


@pytest.mark.parametrize("with_out", [False, True])
def test_fsi_speed_zero_is_one_line_without_a_python_warning(tmp_path, capsys, no_long_work, with_out) -> None:
    """``fsi --speed 0`` printed a raw ResolutionWarning (with ``--out``) before its error."""
    out = ["--out", str(tmp_path / "fsi-out")] if with_out else []
    error = one_line_error(capsys, main(["fsi", "--model", "1d", "--speed", "0", *out]), "--speed")
    assert "Warning" not in error and "> 0 m/s" in error
    assert not (tmp_path / "fsi-out").exists()


def test_case_file_with_a_byte_order_mark_is_read(tmp_path, capsys) -> None:
    """A UTF-8 BOM gave "Invalid statement (at line 1, column 1)"."""
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + DEFAULT_TEXT.encode("utf-8"))
    case = load_case(path)
    assert dataclasses.replace(case, source="") == dataclasses.replace(load_case(), source="")
    assert main(["case", "show", "--case", str(path)]) == 0


def test_sweep_grid_over_the_case_cap_is_refused(tmp_path, capsys) -> None:
    """Each list within its own cap, but their product is more cases than a sweep holds (100 000)."""
    code = main(["sweep", "--alpha", "-20:20:0.01", "--speed", "0.1:10:0.1", "--out", str(tmp_path / "out")])
    error = capsys.readouterr().err.strip()
    assert code == 2 and error.startswith("foilfsi: error: sweep: the grid") and "at most 100000" in error
    assert "\n" not in error and not (tmp_path / "out").exists()
