"""Sweep definition: the paper's campaign as cases, stable names and input keys, value lists, lay-up copies.

References: Faye et al. (2024) §4.1-4.3 (9 angles x 2 speeds x 4 depths); Jones, *Mechanics of Composite
Materials* (1999) Eq. 2.84 (Q16 bar is odd in the ply angle, so D16 of a laminate whose other plies are
at 0 deg changes sign with the UD angle and vanishes at 0 deg).
"""

from __future__ import annotations

import dataclasses

import pytest

from coupling.interfaces import StructuralModelKind
from foilfsi.cli import build_parser, main
from foilfsi.setup import load_setup
from foilfsi.sweeps import (
    Sweep,
    case_key,
    default_sweep,
    parse_values,
    sweep_cases,
    unidirectional_plies,
    with_layup_angle,
)
from foiltools.errors import InputError
from hydrofoil import laminate_stiffness
from round_off import EPS
from sweep_functions import failing_above_three_degrees, laminate_case

SETUP = load_setup()
CASE = SETUP.case


def test_default_sweep_is_the_papers_campaign() -> None:
    """9 angles x 2 speeds x 4 depths = 72 cases (paper §4), unique stable names, in the paper's order."""
    cases = sweep_cases(default_sweep(SETUP))
    assert len(cases) == 72
    assert len({case.name for case in cases}) == 72
    assert [case.index for case in cases] == list(range(72))
    # Angle varies fastest, then depth, then speed.
    assert [case.alpha_deg for case in cases[:9]] == [-4.0, -3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0, 4.0]
    assert cases[8].name == "1d_U0.8_hc0.5_a+4"
    assert cases[-1].name == "1d_U1.2_hc2.76_a+4"
    condition = cases[-1].condition
    assert condition.depth == pytest.approx(2.76 * 0.25) and condition.speed == 1.2 and condition.alpha_deg == 4.0
    again = sweep_cases(default_sweep(load_setup()))
    assert [c.name for c in again] == [c.name for c in cases]
    assert [case_key(c, laminate_case) for c in again] == [case_key(c, laminate_case) for c in cases]


def test_layup_sweep_names_and_modified_copies() -> None:
    """Lay-up angles multiply the cases; each case carries its own modified copy, the base is untouched."""
    sweep = Sweep(SETUP, (0.0, 4.0), (0.8,), (2.76,), StructuralModelKind.FOIL3D, (-30.0, 0.0, 15.5))
    cases = sweep_cases(sweep)
    assert sweep.size == len(cases) == 6
    assert [c.name for c in cases[:2]] == ["3d_U0.8_hc2.76_a+0_ply-30", "3d_U0.8_hc2.76_a+4_ply-30"]
    assert cases[-1].name == "3d_U0.8_hc2.76_a+4_ply+15.5"
    assert [c.case.skin.regions[0].laminate.plies[1].angle_deg for c in cases] == [-30, -30, 0, 0, 15.5, 15.5]
    assert CASE.skin.regions[0].laminate.plies[1].angle_deg == -30.0


def test_unidirectional_ply_is_the_most_anisotropic_one() -> None:
    """In the seed foil's skin (taffeta 0 deg, UD glass -30 deg) the UD ply is ply 1 (E1/E2 5.4 vs 0.97)."""
    assert unidirectional_plies(CASE) == {"skin": (1,)}


def test_layup_angle_flips_bend_twist_term() -> None:
    """D16 is odd in the UD angle and zero at 0 deg (Jones Eq. 2.84: Q16 bar odd in theta; taffeta at 0 deg),
    to the round-off of the few tens of products of the lamination sums (64 eps of D11)."""

    def d16(angle: float) -> float:
        return float(laminate_stiffness(with_layup_angle(CASE, angle).skin.regions[0].laminate).d[0, 2])

    reference = laminate_stiffness(CASE.skin.regions[0].laminate).d
    assert d16(-30.0) == reference[0, 2]
    assert d16(30.0) == pytest.approx(-d16(-30.0), abs=64 * EPS * abs(reference[0, 0]))
    assert abs(d16(0.0)) <= 64 * EPS * abs(reference[0, 0])
    modified = with_layup_angle(CASE, 45.0)
    assert modified.laminates["skin"] == modified.skin.regions[0].laminate
    assert modified.skin.regions[0].laminate.plies[0] == CASE.skin.regions[0].laminate.plies[0]


def test_case_key_tracks_every_input() -> None:
    """Same inputs give the same key; a changed setting, lay-up, parameter or function gives another."""
    base = sweep_cases(Sweep(SETUP, (4.0,), (0.8,), (2.76,)))[0]
    key = case_key(base, laminate_case)
    relabelled = dataclasses.replace(
        base, setup=SETUP.replaced(case=CASE.replaced(source="/elsewhere/copy.toml")), index=7, name="x"
    )
    assert case_key(relabelled, laminate_case) == key
    changes = {
        "coupling setting": dataclasses.replace(
            base, setup=SETUP.replaced(coupling=dataclasses.replace(SETUP.coupling, eps_force=0.001))
        ),
        "lay-up": dataclasses.replace(base, setup=SETUP.replaced(case=with_layup_angle(CASE, -29.0))),
        "angle": dataclasses.replace(base, alpha_deg=3.0),
        "model": dataclasses.replace(base, model=StructuralModelKind.FOIL3D),
    }
    keys = {name: case_key(changed, laminate_case) for name, changed in changes.items()}
    keys["function"] = case_key(base, failing_above_three_degrees)
    assert key not in keys.values()
    assert len(set(keys.values())) == len(keys)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("-4:4:1", tuple(float(a) for a in range(-4, 5))),
        ("0:0.3:0.1", (0.0, 0.1, 0.2, 0.3)),  # round-off of 3 x 0.1 must not drop the stop value
        ("4:0:-2", (4.0, 2.0, 0.0)),
        ("0:1:0.4", (0.0, 0.4, 0.8)),  # the stop is not reached by the steps: not added
        ("0.8, 1.2", (0.8, 1.2)),
        ("2.76", (2.76,)),
    ],
)
def test_parse_values(text: str, expected: tuple[float, ...]) -> None:
    """Lists and inclusive START:STOP:STEP ranges."""
    assert parse_values(text, "--alpha") == expected


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1,,2", "comma-separated"),
        ("a,b", "expected a number"),
        ("0:4:0", "step"),
        ("0:4:-1", "step"),
        ("0:4", "START:STOP:STEP"),
        ("1,1.0", "repeated value 1"),
        ("nan", "finite"),
        ("40", "<= 30 deg"),
    ],
)
def test_parse_values_errors_name_the_option(text: str, message: str) -> None:
    with pytest.raises(InputError, match=message) as caught:
        parse_values(text, "--alpha", minimum=-30.0, maximum=30.0, unit="deg")
    assert caught.value.field == "--alpha"


def test_values_starting_with_minus_are_accepted_after_the_option() -> None:
    """``--alpha -4:4:1`` and ``--layup-angle -30,-15`` are values, not unknown options."""
    args = build_parser().parse_args(["sweep", "--alpha", "-4:4:1", "--layup-angle", "-30,-15", "--speed", "0.8"])
    assert (args.alpha, args.layup_angle, args.speed) == ("-4:4:1", "-30,-15", "0.8")


@pytest.mark.parametrize(
    ("arguments", "option"),
    [
        (["--alpha", "-4:4:0"], "--alpha"),
        (["--alpha", "31"], "--alpha"),
        (["--speed", "0"], "--speed"),
        (["--speed", "1,x"], "--speed"),
        (["--depth-ratio", "0.05"], "--depth-ratio"),  # h/c below t/2c = 0.075: through the free surface
        (["--layup-angle", "-90:100:10"], "--layup-angle"),
        (["--workers", "0"], "--workers"),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--workers"),
        (["--function", "no_such_module:f"], "--function"),
        (["--function", "sweep_functions"], "--function"),
        (["--model", "2d"], "--model"),
    ],
)
def test_cli_bad_values_exit_2_with_one_line(arguments: list[str], option: str, tmp_path, capsys) -> None:
    """Bad option values stop before any work: exit code 2 and one line naming the option."""
    code = main(["sweep", "--out", str(tmp_path / "out"), *arguments])
    error = capsys.readouterr().err
    assert code == 2
    assert error.count("\n") == 1 and option in error
    assert not (tmp_path / "out").exists()


def test_sweep_rejects_bad_definitions() -> None:
    with pytest.raises(InputError, match="repeated value 4"):
        Sweep(SETUP, (4.0, 4.0), (0.8,), (2.76,))
    with pytest.raises(InputError, match=r"sweep.depth_ratios"):
        Sweep(SETUP, (4.0,), (0.8,), (0.07,))
    with pytest.raises(InputError, match=r"sweep.speeds"):
        Sweep(SETUP, (4.0,), (), (1.0,))
