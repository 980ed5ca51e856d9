"""Case files: the embedded default case, validation messages, and robustness to any TOML document."""

from __future__ import annotations

import copy
import math
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import case_file
from fem3d.settings import MeshLevel
from foilfsi.cli import main
from foilfsi.setup import load_setup, parse_setup
from foiltools.errors import InputError
from hydrofoil import AngleReference, load_case
from hydrofoil.case import embedded_case_names, read_case_document

DEFAULT_DOCUMENT, _ = read_case_document()


def test_default_case_holds_the_paper_tables() -> None:
    """Faye et al. (2024) Tables 1-3 and §2-4."""
    setup = load_setup()
    case = setup.case
    assert "ifremer-naca0015" in embedded_case_names()
    assert case.foil.section.designation == "0015"
    assert (case.foil.chord, case.foil.span) == (0.25, 1.375)
    skin = case.laminates["skin"]
    taffeta, ud = skin.plies
    assert (taffeta.thickness, taffeta.angle_deg) == (0.0945e-3, 0.0)
    assert (ud.thickness, ud.angle_deg) == (0.327e-3, -30.0)
    assert (taffeta.material.e1, taffeta.material.e2, taffeta.material.nu12) == (16.0e9, 16.5e9, 0.108)
    assert (taffeta.material.g12, taffeta.material.g13, taffeta.material.g23) == (1.81e9, 0.9e9, 0.9e9)
    assert (ud.material.e1, ud.material.e2, ud.material.nu12) == (27.4e9, 5.1e9, 0.348)
    assert (ud.material.g12, ud.material.g13, ud.material.g23) == (1.81e9, 1.81e9, 0.9e9)
    assert taffeta.material.density == ud.material.density == 1625.0
    assert case.core is not None and case.core.is_isotropic
    assert (case.core.e1, case.core.nu12, case.core.density) == (25.0e6, 0.4, 60.0)
    assert case.skin.angle_reference is AngleReference.PLANFORM
    assert case.conditions.speeds == (0.8, 1.2)
    assert case.conditions.depth_ratios == (0.5, 0.75, 1.0, 2.76)
    assert case.conditions.alphas_deg == tuple(float(a) for a in range(-4, 5))
    assert case.station_y == 1.19
    assert (setup.bem.chordwise_panels, setup.bem.spanwise_panels) == (100, 24)
    assert (setup.free_surface.streamwise_panels, setup.free_surface.spanwise_panels) == (140, 28)
    assert setup.beam.k45_scale == 1.0 and setup.fem3d.level is MeshLevel.FINE  # the converged 3D level
    assert load_case() == case  # hydrofoil reads the physical part alone, passing over the solver tables
    # Froude numbers on the chord quoted by the paper (§2.2): 0.51 and 0.77
    froude = [c.froude_chord(0.25) for c in (case.conditions.condition(0.25, u, 0.0, 2.76) for u in (0.8, 1.2))]
    assert [round(f, 2) for f in froude] == [0.51, 0.77]


def test_ud_ply_keeps_the_papers_g23_with_an_admissible_nu23() -> None:
    """G23 = 0.9 GPa with E2 = 5.1 GPa would need nu23 = E2 / (2 G23) - 1 = 1.83 under transverse isotropy."""
    ud = load_case().laminates["skin"].plies[1].material
    assert math.isclose(ud.e2 / (2 * ud.g23) - 1, 1.8333, rel_tol=1e-4)  # 1.8333...: four decimals
    assert ud.nu23 == 0.4 and not ud.is_isotropic


def _edited(edit) -> dict:
    document = copy.deepcopy(DEFAULT_DOCUMENT)
    edit(document)
    return document


def _set(path: str, value):
    def edit(document: dict) -> None:
        keys = path.split(".")
        target = document
        for key in keys[:-1]:
            target = target[key]
        if value is DELETE:
            del target[keys[-1]]
        else:
            target[keys[-1]] = value

    return edit


DELETE = object()


def _indefinite_foam(document: dict) -> None:
    """Each |nu| < sqrt(Ei/Ej) = 1 but 1 - nu12^2 - nu13^2 - nu23^2 - 2 nu12 nu13 nu23 < 0."""
    document["materials"]["airex"] = {
        "type": "orthotropic",
        "e1_pa": 25e6,
        "e2_pa": 25e6,
        "e3_pa": 25e6,
        "nu12": 0.9,
        "nu13": 0.9,
        "nu23": 0.9,
        "g12_pa": 9e6,
        "g13_pa": 9e6,
        "g23_pa": 9e6,
        "density_kg_m3": 60.0,
    }


BAD_CASES = {
    "missing key": (_set("geometry.chord_m", DELETE), r"geometry\.chord_m: required key is missing"),
    "unknown key": (_set("geometry.chrod_m", 0.25), r"geometry\.chrod_m: unknown key"),
    "negative thickness": (
        lambda d: d["laminates"]["skin"]["plies"][0].__setitem__("thickness_m", -1e-4),
        r"laminates\.skin\.plies\[0\]\.thickness_m: expected a number > 0",
    ),
    "unstable Poisson ratios": (
        _set("materials.taffeta.nu12", 1.5),
        r"materials\.taffeta\.nu12: \|nu12\| must be below sqrt",
    ),
    "indefinite Poisson set": (_indefinite_foam, r"materials\.airex\.nu23: the Poisson ratios"),
    "text where a number belongs": (
        _set("geometry.span_m", "long"),
        r"geometry\.span_m: expected a number .* got a string",
    ),
    "zero span": (_set("geometry.span_m", 0.0), r"geometry\.span_m: expected a number > 0"),
    "unknown material": (
        lambda d: d["laminates"]["skin"]["plies"][1].__setitem__("material", "kevlar"),
        r"laminates\.skin\.plies\[1\]\.material: unknown material 'kevlar'",
    ),
    "bad profile": (_set("geometry.profile", "00A5"), r"profile: expected a NACA 4-digit designation"),
    "foil through the free surface": (
        _set("conditions.depth_ratios", [0.05, 2.76]),
        r"conditions\.depth_ratios: h/c = 0.05 puts the foil through the free surface",
    ),
    "station beyond the tip": (
        _set("measurement.station_y_m", 2.0),
        r"measurement\.station_y_m: expected a number .*<= 1.375",
    ),
    "bad angle reference": (
        _set("skin.angle_reference", "global"),
        r"skin\.angle_reference: expected one of 'planform', 'contour'",
    ),
    "skin regions leave a gap": (
        _set("skin.regions", [{"laminate": "skin", "surface": "upper"}]),
        r"skin\.regions: the regions leave part of the contour without skin",
    ),
    "skin thicker than the section": (
        lambda d: d["laminates"]["skin"]["plies"][1].__setitem__("thickness_m", 0.02),
        r"laminates: the skin .* must be thinner than half the section thickness",
    ),
    "negative density": (_set("water.density_kg_m3", -1000.0), r"water\.density_kg_m3: expected a number >= 500"),
    "wrong type of table": (_set("mesh.bem", 3), r"mesh\.bem: expected a table, got a number"),
    "odd chordwise panels": (
        _set("mesh.bem.chordwise_panels", 101),
        r"mesh\.bem\.chordwise_panels: expected an even number",
    ),
    "float where an integer belongs": (
        _set("mesh.bem.spanwise_panels", 24.5),
        r"mesh\.bem\.spanwise_panels: expected an integer",
    ),
}


@pytest.mark.parametrize("name", sorted(BAD_CASES))
def test_bad_case_gives_its_specific_message(name: str) -> None:
    edit, message = BAD_CASES[name]
    with pytest.raises(InputError, match=message):
        parse_setup(_edited(edit), "test")


def _write_case(tmp_path: Path, document: dict) -> Path:
    path = tmp_path / "case.toml"
    path.write_text(tomli_w.dumps(document), encoding="utf-8")
    return path


@pytest.mark.parametrize("name", sorted(BAD_CASES))
def test_bad_case_file_exits_2_with_one_line(name: str, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """The CLI prints one line naming the field on stderr and exits 2 (docs/cli.md)."""
    edit, message = BAD_CASES[name]
    document = _edited(edit)
    path = _write_case(tmp_path, document)
    assert tomllib.loads(path.read_text(encoding="utf-8")) == document  # the file holds the edit, nothing else
    assert main(["case", "show", "--case", str(path)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("foilfsi: error: ")
    assert re.search(message, lines[0])
    assert captured.out == ""


def test_invalid_toml_and_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text("name = \n", encoding="utf-8")
    with pytest.raises(InputError, match="not valid TOML"):
        load_case(path)
    with pytest.raises(InputError, match="no embedded case and no file named"):
        load_case(tmp_path / "missing.toml")


def test_cli_process_exit_code_and_no_traceback(tmp_path: Path) -> None:
    """A real process: exit status 2, one stderr line, no Python traceback."""
    path = case_file(tmp_path, {"geometry.span_m": "long"}, name="bad.toml")
    result = subprocess.run(
        [sys.executable, "-m", "foilfsi.cli", "case", "show", "--case", str(path)], capture_output=True, text=True
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert (
        result.stderr.strip()
        == "foilfsi: error: geometry.span_m: expected a number > 0 and <= 1000 m, got a string 'long'"
    )


# --- robustness: whatever the document, only InputError -------------------------------------------

scalars = (
    st.booleans()
    | st.integers(min_value=-(10**6), max_value=10**6)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=8)
)
toml_values = st.recursive(
    scalars,
    lambda children: (
        st.lists(children, max_size=4) | st.dictionaries(st.text(min_size=1, max_size=8), children, max_size=4)
    ),
    max_leaves=12,
)


def _paths(table, prefix=()):
    for key, value in table.items():
        yield (*prefix, key)
        if isinstance(value, dict):
            yield from _paths(value, (*prefix, key))
        elif isinstance(value, list):
            for i, item in enumerate(value):
                if isinstance(item, dict):
                    yield from _paths(item, (*prefix, key, i))


ALL_PATHS = list(_paths(DEFAULT_DOCUMENT))


# Keys of the schema mixed with random ones, so random documents get past the first checks.
KNOWN_KEYS = sorted({key for path in _paths(DEFAULT_DOCUMENT) for key in path if isinstance(key, str)})
keys = st.sampled_from(KNOWN_KEYS) | st.text(min_size=1, max_size=8)
documents = st.recursive(
    scalars,
    lambda children: st.lists(children, max_size=3) | st.dictionaries(keys, children, max_size=5),
    max_leaves=25,
)


# No deadline and no too-slow health check: both time the examples, and the machine may be loaded.
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(keys, documents, max_size=10))
def test_random_documents_raise_only_input_errors(document: dict) -> None:
    """Random TOML-shaped documents never escape as TypeError, KeyError, ... (property-based)."""
    try:
        parse_setup(document, "random")
    except InputError:
        pass


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(ALL_PATHS), st.one_of(st.just(DELETE), toml_values)), min_size=1, max_size=3))
def test_mutated_default_case_raises_only_input_errors(mutations) -> None:
    """The default case with random keys replaced or removed: a Case or an InputError, nothing else."""
    document = copy.deepcopy(DEFAULT_DOCUMENT)
    for path, value in mutations:
        target = document
        try:
            for key in path[:-1]:
                target = target[key]
            if value is DELETE:
                del target[path[-1]]
            else:
                target[path[-1]] = value
        except (KeyError, IndexError, TypeError):
            continue  # an earlier mutation removed or replaced the parent
    try:
        parse_setup(document, "mutated")
    except InputError:
        pass
