"""The shell obstacle course: Scordelis-Lo roof, pinched hemisphere with a hole, twisted beam.

References
----------
R. H. MacNeal, R. L. Harder, "A proposed standard set of problems to test finite element accuracy",
Finite Elem. Anal. Des. 1 (1985) 3-20; T. Belytschko et al., CMAME 51 (1985) 221-258. Reference values as
used by the Altair OptiStruct verification manual (OS-V:0730 Scordelis-Lo 0.3024; OS-V:0700 twisted beam
1.754e-3 for the load along the root's width, 5.424e-3 across it) and code_aster V3.03.106 / SAP2000 for
the hemisphere (0.094). Geometry and material in `fem3d.shells.problems`.

Tolerances: 2 % for Scordelis-Lo, 3 % for the hemisphere and the twisted beam, at the meshes named
in each test. Flat facets converge to these values from below or oscillate slightly around them; the
measured values at these meshes (see benchmarks.shells) are 0.3-1 % off.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from fem3d.shells import assemble_shell_stiffness, solve_static
from fem3d.shells.problems import (
    CellShape,
    pinched_hemisphere,
    scordelis_lo_roof,
    solve_problem,
    twisted_beam,
    twisted_beam_loads,
)
from round_off import solve_tolerance


@pytest.mark.parametrize("shape", list(CellShape), ids=lambda s: s.value)
def test_scordelis_lo_roof_16x16_within_2_percent(shape: CellShape) -> None:
    """Scordelis-Lo roof, quarter model 16 x 16: mid-span free-edge deflection 0.3024 within 2 %."""
    problem = scordelis_lo_roof(16, shape)
    value = solve_problem(problem).outputs["uz_free_edge"]
    reference = problem.references["uz_free_edge"]
    assert abs(value / reference - 1.0) < 0.02


@pytest.mark.parametrize(
    "shape,n", [(CellShape.TRIANGLE, 32), (CellShape.QUADRILATERAL, 16)], ids=["triangle-32", "quad-16"]
)
def test_pinched_hemisphere_18deg_hole_within_3_percent(shape: CellShape, n: int) -> None:
    """Pinched hemisphere with an 18 deg hole, quarter model: radial displacement 0.094 within 3 %.

    Both loaded points move by the same amount (the problem and the mesh are symmetric about x = y, so
    the difference is round-off of the solve: 100 cond(K) eps, 1e-5 and 7e-7; measured 2e-11); the triangles
    need 32 x 32 cells (16 x 16 gives 0.93: flat facets with the optimal OPT membrane are stiff on this
    inextensional bending problem until the mesh resolves it).
    """
    problem = pinched_hemisphere(n, shape)
    outputs = solve_problem(problem).outputs
    assert abs(outputs["ux_A"] / problem.references["ux_A"] - 1.0) < 0.03
    matrix = assemble_shell_stiffness(problem.mesh, problem.stiffness, problem.frames)
    assert abs(outputs["uy_B"] / outputs["ux_A"] + 1.0) < solve_tolerance(matrix, problem.fixed_dofs)


def test_twisted_beam_references_match_beam_theory() -> None:
    """The twisted-beam references (MacNeal & Harder) and our geometry agree with beam theory.

    Euler-Bernoulli bending of the 12 x 1.1 x 0.32 section turning by 90 deg (E = 29e6): the compliance in
    the load direction at x is cos^2/I_strong + sin^2/I_weak (load along the root width) and the reverse
    (load across it). This checks which reference belongs to which load (within 1 %: shear deformation).
    """
    e, length = 29e6, 12.0
    strong, weak = 0.32 * 1.1**3 / 12.0, 1.1 * 0.32**3 / 12.0

    def tip(first: float, second: float) -> float:
        angle = lambda x: 0.5 * np.pi * x / length  # noqa: E731
        integrand = lambda x: (length - x) ** 2 * (np.cos(angle(x)) ** 2 / first + np.sin(angle(x)) ** 2 / second)  # noqa: E731
        return quad(integrand, 0.0, length)[0] / e

    problem = twisted_beam(12, 2)
    assert abs(tip(strong, weak) / problem.references["tip_uy"] - 1.0) < 0.01
    assert abs(tip(weak, strong) / problem.references["tip_uz"] - 1.0) < 0.01


@pytest.mark.parametrize("shape", list(CellShape), ids=lambda s: s.value)
def test_twisted_beam_12x2_within_3_percent(shape: CellShape) -> None:
    """MacNeal & Harder's twisted beam on their 12 x 2 mesh (each cell twisted by 7.5 deg, so the quads are
    warped): tip deflection along each unit load within 3 % of 1.754e-3 (along y) and 5.424e-3 (along z)."""
    problem = twisted_beam(12, 2, shape)
    matrix = assemble_shell_stiffness(problem.mesh, problem.stiffness, problem.frames)
    for direction, load in twisted_beam_loads(problem).items():
        displacement = solve_static(matrix, load, problem.fixed_dofs)
        dofs, weights = problem.outputs[f"tip_u{direction}"]
        value = float(weights @ displacement[dofs])
        assert abs(value / problem.references[f"tip_u{direction}"] - 1.0) < 0.03, direction
