"""The examples of docs/examples run, and give the numbers their text quotes.

Each example is a script whose comment blocks are the tutorial and whose module-level variables are
its results. The test runs it as ``__main__`` (runpy, in a temporary working directory, so that
nothing it might write lands in the repository) and checks its results against references derived
here from the inputs or taken from the literature, the same ones the example's text quotes (a second
test checks that the text still quotes them).

References
----------
Box beam: exact EA and EI of a hollow rectangle; Bredt-Batho's thin-walled GJ = 4 A_m^2 G t / s_m
(R. Bredt, *Z. VDI* 40, 1896; Timoshenko & Goodier, *Theory of Elasticity*, 1951, thin tubes); the
thin-walled single cell of V. Berdichevsky, E. Armanios, A. Badir, *Composites Engineering* 2 (1992)
411-432 (`beam1d.section.thin_walled_stiffness`).
Cantilever: w = P L^3 / (3 EI) + P L / (k G A) (S. P. Timoshenko, J. M. Gere, *Mechanics of Materials*,
1972); the elastica at P L^2 / EI = 1 (K. Mattiasson, *Int. J. Numer. Meth. Eng.* 17 (1981) 145-153,
Table 1).
3D tip force: the 1D/3D agreement of tests/test_fem3d_vs_beam.py (fine level) and the nose-up twist of
the -30 deg lay-up (seed paper, A. Faye et al., *J. Sailing Technology* 9(1), 2024, §4.3).
Sphere: potential flow, Cp = 1 - 9/4 sin^2(theta) (L. M. Milne-Thomson, *Theoretical Hydrodynamics*,
5th ed., 1968, §16.22); added mass rho V / 2 (H. Lamb, *Hydrodynamics*, 6th ed., 1932; J. N. Newman,
*Marine Hydrodynamics*, 1977, ch. 4).
FSI: the seed paper's §3.4 (about 5 iterations), §4.1 (the buoyancy-bent foil twists nose-up) and §4.3
(Figure 18, Table 4).

Time on the shared 2-core machine: 13 s (idle) to 32 s (loaded) for the five with numba's cache of
the panel kernels warm, the FSI run and the 3D tip force taking most of it; 60 s with the cache cold
(a fresh clone: FSI 37 s, sphere 10 s), so the FSI run, which can exceed 30 s, is marked slow.
"""

from __future__ import annotations

import re
import runpy
from pathlib import Path

import numpy as np
import pytest

from hydrofoil.reference_data import PAPER_BEND_TWIST_RATIOS, PAPER_VALIDATION_DEPTH_RATIO, PAPER_VALIDATION_SPEED_M_S
from round_off import EPS, solve_tolerance, warping_solve_tolerance

EXAMPLES = Path(__file__).resolve().parents[1] / "docs" / "examples"


def check_section_box_beam(results: dict) -> None:
    """Aluminium box: EA exact to the round-off of the warping solve (a uniform axial strain and its
    Poisson contraction are linear, which the bilinear elements hold exactly; measured 4e-15); EI
    within 0.1 % (the in-plane Poisson deformation of bending is quadratic, so the elements are stiff
    by O(h^2): measured 9e-5 and 4e-5); GJ above Bredt-Batho and within 2 % of it (the closed form
    omits the corners and the wall's own torsion, terms of order t/b = 0.02: measured 1.4 %); the shear
    center at the box's center by symmetry, to the solve's round-off.

    Composite box: the classical stiffness within 2 % of the thin-walled closed form, the tolerance of
    tests/test_section_closed_forms.py for the same neglected terms (measured: GJ 1.3 %, K45 0.5 %,
    the others below 0.1 %); K45 < 0 and a nose-up twist under upward bending for -30 deg.
    """
    width, height, wall, material = results["width"], results["height"], results["wall"], results["aluminium"]
    inner = (width - 2 * wall, height - 2 * wall)
    stiffness = results["stiffness"]
    round_off = warping_solve_tolerance(results["mesh"])
    assert stiffness[0, 0] == pytest.approx(material.e1 * (width * height - inner[0] * inner[1]), rel=round_off)
    assert stiffness[4, 4] == pytest.approx(material.e1 * (width * height**3 - inner[0] * inner[1] ** 3) / 12, rel=1e-3)
    assert stiffness[5, 5] == pytest.approx(material.e1 * (height * width**3 - inner[1] * inner[0] ** 3) / 12, rel=1e-3)
    midline = (width - wall, height - wall)
    bredt = 4 * (midline[0] * midline[1]) ** 2 * material.g12 * wall / (2 * sum(midline))
    assert bredt < stiffness[3, 3] < 1.02 * bredt
    np.testing.assert_allclose(results["shear_center"], [width / 2, 0.0], rtol=0, atol=round_off * width)

    fe, closed = results["composite_classical"], results["composite_closed_form"]
    for i, j in ((0, 0), (1, 1), (2, 2), (3, 3), (1, 2)):
        assert fe[i, j] == pytest.approx(closed[i, j], rel=0.02), (i, j)
    assert fe[1, 2] < 0 and results["twist_per_curvature"] > 0
    composite_round_off = warping_solve_tolerance(results["composite_mesh"])
    np.testing.assert_allclose(
        results["composite"].shear_center, [width / 2, 0.0], rtol=0, atol=composite_round_off * width
    )


def check_cantilever_beam(results: dict) -> None:
    """Linear tip deflection and slope equal the Timoshenko closed form to the round-off of the solve,
    100 cond(K) eps of the clamped stiffness (the element is exact for a uniform beam; tests/
    test_beam_linear.py). The geometrically exact tip within 1e-3 of Mattiasson's elastica: 40
    one-point elements err by O(1/N^2) ~ 3e-4 and the finite shear stiffness (the elastica is
    shear-rigid) adds P L / (k G A w) ~ 1e-4 (tests/test_beam_nonlinear.py). The linear theory's
    overestimate, 10.5 %, is 0.33336 / 0.30172 - 1 (to 0.5 %, the rounding of the quote).
    """
    e, g, length, force = results["young"], results["shear_modulus"], results["length"], results["tip_force"]
    area = results["width"] * results["height"]
    inertia = results["width"] * results["height"] ** 3 / 12
    tolerance = solve_tolerance(results["free_stiffness"])
    expected = force * length**3 / (3 * e * inertia) + force * length / (5 / 6 * g * area)
    assert results["linear_tip_deflection"] == pytest.approx(expected, rel=tolerance)
    assert results["linear_tip_rotation"] == pytest.approx(force * length**2 / (2 * e * inertia), rel=tolerance)
    assert force * length**2 / (e * inertia) == pytest.approx(1.0, rel=4 * EPS)  # a few roundings
    mattiasson = np.array([0.05643, 0.30172, 0.46135])  # (L - y) / L, w / L, theta at P L^2 / EI = 1
    np.testing.assert_allclose(results["nonlinear_tip"], mattiasson, rtol=1e-3)
    assert results["linear_tip_deflection"] / (mattiasson[1] * length) - 1 == pytest.approx(0.105, abs=0.005)


def check_tip_force_3d(results: dict) -> None:
    """Both models bend up and twist nose-up (the -30 deg UD ply's wash-in, seed paper §4.3). The 1D
    beam within 4 % of the coarse 3D model: the 3 % of tests/test_fem3d_vs_beam.py at the fine level
    plus the coarse level's departure from it under this load (0.2 % in displacement, 0.8 % in twist;
    measured 1D/3D 1.009 and 1.028). Twist over displacement within 3 %: that test's 2 % plus the
    coarse level's 0.6 % on the ratio (measured 1.9 %). The geometrically exact beam is stiffer than
    the linear one at this 15 cm deflection (the force's lever arm shortens, as in the cantilever).
    """
    w3, t3 = results["displacement_3d"], results["twist_3d"]
    w1, t1 = results["displacement_1d"], results["twist_1d"]
    assert w3 > 0 and w1 > 0
    assert t3 > 0 and t1 > 0
    assert w1 == pytest.approx(w3, rel=0.04)
    assert t1 == pytest.approx(t3, rel=0.04)
    assert results["bend_twist_1d"] == pytest.approx(results["bend_twist_3d"], rel=0.03)
    assert 0 < results["nonlinear_displacement_1d"] < w1


def check_sphere_panel_method(results: dict) -> None:
    """Recomputed here from the panel centers: |Cp - (1 - 9/4 sin^2 theta)| < 0.01, the tolerance of
    tests/test_bem_closed_forms.py (second-order error; measured 0.0039); the surface velocity within
    0.004 U of 3/2 of the stream's tangential part (that Cp tolerance over d(V^2)/dV = 3 U at the peak
    speed, rounded up; measured 0.0016 U); the added mass within 0.5 % of rho V / 2 (second order:
    0.29 % at 864 panels, 0.13 % measured at 1944); no net force to n eps of the panel forces (the
    symmetric mesh cancels them; tests/test_bem_closed_forms.py).
    """
    mesh, result, speed = results["mesh"], results["result"], results["speed"]
    radial = mesh.centers / np.linalg.norm(mesh.centers, axis=1, keepdims=True)
    sin_theta = np.sqrt(1.0 - radial[:, 0] ** 2)
    assert np.abs(result.pressure_coefficient - (1.0 - 2.25 * sin_theta**2)).max() < 0.01
    stream = np.array([speed, 0.0, 0.0])
    tangential = stream - (radial @ stream)[:, None] * radial  # the stream's part tangent to the sphere
    assert np.abs(result.velocity - 1.5 * tangential).max() < 0.004 * speed
    assert np.linalg.norm(result.velocity, axis=1).max() == pytest.approx(1.5 * speed, abs=0.004 * speed)
    volume = 4.0 / 3.0 * np.pi * results["radius"] ** 3
    assert results["added_mass"] == pytest.approx(0.5 * result.problem.water.density * volume, rel=5e-3)
    magnitudes = np.abs(result.panel_forces).sum(axis=0).max()
    assert np.abs(results["net_force"]).max() < mesh.n_panels * EPS * magnitudes


def check_fsi_validation_case(results: dict) -> None:
    """The paper's validation condition (§4.3); at most 10 coupling iterations (the paper: "about 5";
    the bound of tests/test_coupling_fsi.py); upward bending and nose-up twist, relative and in the
    no-flow state (§4.1); C_L above the rigid Archimede-shaped foil's (Figure 18), which is above the
    undeformed foil's (its buoyancy shape is twisted nose-up); statically stable, with a divergence
    speed above the tank's 1.2 m/s (tests/test_coupling_fsi.py). Twist over displacement within 5 % of
    the paper's Abaqus 1D bend-twist ratio, 35.2 deg/m (Table 4): a different section analysis of the
    same foil, whose 3D model gives 31.6; the repository's compare fits 36.4 on the full panel mesh and
    this run measures 36.5 (3.6 % above). The last iteration's eps_s, eps_f < 0.5 % is not checked:
    the loop returns only when it holds.
    """
    assert results["speed"] == PAPER_VALIDATION_SPEED_M_S
    assert results["depth_ratio"] == PAPER_VALIDATION_DEPTH_RATIO
    assert results["condition"].alpha_deg == 4.0
    assert 1 <= results["iterations"] <= 10
    assert results["relative_displacement"] > 0 and results["relative_twist"] > 0
    assert results["reference_displacement"] > 0 and results["reference_twist"] > 0
    assert results["lift_coefficient"] > results["archimede_lift_coefficient"] > results["undeformed_lift_coefficient"]
    assert 0 < results["dominant_eigenvalue"] < 1
    assert results["divergence_speed"] > 1.2
    assert results["bend_twist_ratio"] == pytest.approx(PAPER_BEND_TWIST_RATIOS["abaqus_1d"], rel=0.05)


# name, check, what its text must quote (the references the check asserts), marks
EXAMPLE_CASES = (
    ("section_box_beam", check_section_box_beam, ("4 A_m^2 G t / s_m", "(b h^3 - b_i h_i^3) / 12", "Berdichevsky"), ()),
    (
        "cantilever_beam",
        check_cantilever_beam,
        ("P L^3 / (3 EI) + P L / (k G A)", "0.05643", "0.30172", "0.46135", "10.5 %"),
        (),
    ),
    ("tip_force_3d", check_tip_force_3d, ("2.5 %", "nose-up", "2 %"), ()),
    ("sphere_panel_method", check_sphere_panel_method, ("1.5 U sin(theta)", "1 - 9/4 sin^2(theta)", "rho V / 2"), ()),
    (
        "fsi_validation_case",
        check_fsi_validation_case,
        ("U = 0.8 m/s", "h/c = 2.76", "about 5", "35.2", "1.2 m/s"),
        (pytest.mark.slow,),
    ),
)


@pytest.mark.parametrize(
    ("name", "check"), [pytest.param(name, check, id=name, marks=marks) for name, check, _, marks in EXAMPLE_CASES]
)
def test_example_gives_the_numbers_it_quotes(name, check, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    results = runpy.run_path(str(EXAMPLES / f"{name}.py"), run_name="__main__")
    check(results)
    assert not any(tmp_path.iterdir()), "an example wrote files"


@pytest.mark.parametrize(
    ("name", "quoted"), [pytest.param(name, quoted, id=name) for name, _, quoted, _ in EXAMPLE_CASES]
)
def test_example_text_quotes_its_references(name, quoted) -> None:
    comments = "\n".join(
        line.lstrip()[1:].strip()
        for line in (EXAMPLES / f"{name}.py").read_text(encoding="utf-8").splitlines()
        if line.lstrip().startswith("#")
    )
    prose = re.sub(r"\s+", " ", comments)
    assert [text for text in quoted if text not in prose] == []


def test_the_examples_readme_lists_every_example() -> None:
    listed = set(re.findall(r"\]\(([a-z_0-9]+\.py)\)", (EXAMPLES / "README.md").read_text(encoding="utf-8")))
    scripts = {path.name for path in EXAMPLES.glob("*.py")}
    assert listed == scripts == {f"{name}.py" for name, *_ in EXAMPLE_CASES}
