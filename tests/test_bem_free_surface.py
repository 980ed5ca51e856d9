"""The linearised (Neumann-Kelvin) free surface: its two limits, deep submergence, Kelvin waves.

References
----------
Limits of (U0 . grad)^2 phi + g phi_z = 0: Fr -> 0 gives the rigid lid phi_z = 0, Fr -> infinity with
no upstream disturbance gives phi = 0 on z = 0; both are solved exactly by the method of images
(positive / negative image; J. N. Newman, Marine Hydrodynamics (1977) §6.17).
Kelvin transverse waves: wavelength 2 pi U^2 / g behind the body and none ahead of it (the radiation
condition; H. Lamb, Hydrodynamics §256; Newman 1977 §6.19).
Wave resistance of a submerged 6:1 prolate spheroid (length L, radius L/12, axis at depth L/8):
Cw = 5.96e-3 at Fn = 0.5 by Kelvin-source panels (weymouth/NeumannKelvin.jl, its spheroid example).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bem import FlowProblem, FlowSolver, FreeSurfaceGrid, free_surface_influence, problem_from_case, spheroid_mesh
from bem.settings import BemSettings, FreeSurfaceModel, FreeSurfaceSettings, KernelBackend
from hydrofoil import FlowCondition, load_case
from round_off import EPS

COARSE_PANELS = BemSettings(chordwise_panels=32, spanwise_panels=8)


@pytest.fixture(scope="module")
def coarse_case():
    """The default foil at 32 x 8 panels and a 70 x 14 free-surface grid (limits need no wave resolution):
    (case, panel settings, free-surface settings)."""
    return load_case(), COARSE_PANELS, FreeSurfaceSettings(streamwise_panels=70, spanwise_panels=14)


def _cl(coarse, condition, model) -> float:
    case, panels, surface = coarse
    problem = problem_from_case(
        case, condition, free_surface=model, settings=panels, free_surface_settings=surface, warn=False
    )
    return FlowSolver(problem).solve().cl


def test_free_surface_panels_reproduce_the_image_limits(coarse_case):
    """h/c = 1: rigid-lid and phi = 0 conditions on the panels match the images within 1 %.

    The images change CL by +19 % and -15 % here, so the test sees the free-surface rows. Residual:
    truncation of the panelled surface (measured 0.2 % and 0.5 %).
    """
    condition = FlowCondition(speed=0.8, alpha_deg=4.0, depth=0.25)
    infinite = _cl(coarse_case, condition, FreeSurfaceModel.NONE)
    rigid_image = _cl(coarse_case, condition, FreeSurfaceModel.RIGID_LID)
    zero_image = _cl(coarse_case, condition, FreeSurfaceModel.ZERO_POTENTIAL)
    assert rigid_image > 1.1 * infinite and zero_image < 0.9 * infinite
    assert _cl(coarse_case, condition, FreeSurfaceModel.RIGID_LID_PANELS) == pytest.approx(rigid_image, rel=0.01)
    assert _cl(coarse_case, condition, FreeSurfaceModel.ZERO_POTENTIAL_PANELS) == pytest.approx(zero_image, rel=0.01)


def test_neumann_kelvin_tends_to_the_rigid_lid_as_froude_tends_to_zero(coarse_case):
    """Fr_c = 0.013 (U = 0.02 m/s): the Neumann-Kelvin solution equals the rigid lid of the same mesh.

    Within 0.1 %: the speed term U^2 / (g dx^2) = 1e-3 of the vertical-velocity term. (The discrete
    operator's Fr -> infinity limit is not phi = 0: its upstream start, phi_x = 0 ahead of the grid, is
    right for the paper's Froude numbers but fixes no level of phi; the phi = 0 limit is therefore
    imposed on the panels directly, test above.)
    """
    slow = FlowCondition(speed=0.02, alpha_deg=4.0, depth=0.25)
    neumann_kelvin = _cl(coarse_case, slow, FreeSurfaceModel.NEUMANN_KELVIN)
    assert neumann_kelvin == pytest.approx(_cl(coarse_case, slow, FreeSurfaceModel.RIGID_LID_PANELS), rel=1e-3)
    assert neumann_kelvin == pytest.approx(_cl(coarse_case, slow, FreeSurfaceModel.RIGID_LID), rel=0.01)


def test_deep_foil_at_the_validation_condition_sees_only_the_rigid_lid():
    """h/c = 2.76, U = 0.8 m/s (paper's validation point), default free-surface grid.

    Waves are negligible (k0 h = 10.6, e^(-2 k0 h) = 6e-10), so CL is that of the rigid lid within
    1 %. CL within 1 % of infinite fluid cannot hold for this foil: h is half
    the span, and the rigid-lid image of the trailing vortices (ground effect seen from above) raises
    CL by about 3.5 % (an independent Morino code: 0.325 vs 0.315). The test pins that shift between 2 and 5 %.
    """
    case = load_case()
    paper_grid = (case, COARSE_PANELS, FreeSurfaceSettings())
    condition = FlowCondition(speed=0.8, alpha_deg=4.0, depth=2.76 * case.foil.chord)
    neumann_kelvin = _cl(paper_grid, condition, FreeSurfaceModel.NEUMANN_KELVIN)
    rigid_lid = _cl(paper_grid, condition, FreeSurfaceModel.RIGID_LID)
    infinite = _cl(paper_grid, condition, FreeSurfaceModel.NONE)
    assert neumann_kelvin == pytest.approx(rigid_lid, rel=0.01)
    assert 0.02 < neumann_kelvin / infinite - 1.0 < 0.05


def test_kelvin_transverse_waves_behind_the_foil_and_none_ahead():
    """U = 1.2 m/s, h/c = 1, 32 panels per wavelength: lambda within 3 % of 2 pi U^2 / g; ahead of the
    foil (beyond lambda / 4) |eta| < 5 % of the downstream amplitude.

    Tolerances: 3 % and 5 %. The four-point upstream operator lengthens waves by ~3.7 % at
    30 panels per wavelength in its 1D dispersion relation; measured here 0.4 %. At 1.2 m/s the waves
    (e^(-k0 h) = 0.18) dominate the foil's local, non-wave disturbance ahead of it; at 0.8 m/s the
    latter alone is 10 % of the weak wave (e^(-k0 h) = 0.02) one wavelength ahead.
    """
    case = load_case()
    speed, gravity = 1.2, case.water.gravity
    wavelength = 2 * math.pi * speed**2 / gravity
    condition = FlowCondition(speed=speed, alpha_deg=4.0, depth=case.foil.chord)
    base = problem_from_case(case, condition, free_surface=FreeSurfaceModel.NONE, settings=COARSE_PANELS)
    leading, trailing = base.body.vertices[:, 0].min(), base.body.vertices[:, 0].max()
    x_edges = np.arange(leading - 1.5 * wavelength, trailing + 3.2 * wavelength + 1e-9, wavelength / 32)
    span = case.foil.span
    grid = FreeSurfaceGrid(x_edges, np.linspace(-0.6 * span, 1.6 * span, 17))
    result = FlowSolver(base.replaced(free_surface=FreeSurfaceModel.NEUMANN_KELVIN, free_surface_grid=grid)).solve()
    elevation = result.free_surface_grid_values(result.free_surface_elevation)
    row = elevation[np.argmin(np.abs(grid.y_centers - 0.5 * span))]
    x = grid.x_centers
    behind = (x > trailing + 0.5 * wavelength) & (x < x[-1] - 0.25 * wavelength)
    values, positions = row[behind], x[behind]
    crossing = np.flatnonzero(np.sign(values[:-1]) != np.sign(values[1:]))
    zeros = positions[crossing] - values[crossing] * (positions[crossing + 1] - positions[crossing]) / (
        values[crossing + 1] - values[crossing]
    )
    assert len(zeros) >= 4
    measured = 2.0 * (zeros[-1] - zeros[0]) / (len(zeros) - 1)
    assert measured == pytest.approx(wavelength, rel=0.03)
    amplitude = np.max(np.abs(values))
    ahead = x < leading - 0.25 * wavelength
    assert np.max(np.abs(row[ahead])) < 0.05 * amplitude


def test_submerged_spheroid_wave_resistance():
    """6:1 spheroid, Fn = 0.5, 31 panels per wavelength: Cw within 15 % of the Kelvin-source value 5.96e-3.

    Tolerance: Rankine panels with the upstream difference damp the waves (4 % amplitude per wavelength
    at 30 panels per wavelength, in 1D) and the grid is truncated 2 lengths downstream and
    1.5 to the side: measured -13 % here, -8 % on a grid twice as large. Potential flow has no drag in
    infinite fluid: the fore-aft symmetric body's panel forces cancel, to n eps of their magnitudes
    each carrying the relative round-off of the well-conditioned panel solve, 100 eps (4e-14 q m^2;
    measured 1.7e-16).
    """
    length = 1.0
    body = spheroid_mesh(0.5 * length, length / 12, n_axial=30, n_around=16).translated([0.0, 0.0, -length / 8])
    speed = 0.5 * math.sqrt(9.81 * length)
    wavelength = 2 * math.pi * speed**2 / 9.81
    grid = FreeSurfaceGrid(np.arange(-1.0, 3.5 + 1e-9, 0.05), np.linspace(-1.5, 1.5, 31))
    assert wavelength / 0.05 > 30
    problem = FlowProblem(
        body,
        FlowCondition(speed, 0.0, length / 8),
        free_surface=FreeSurfaceModel.NEUMANN_KELVIN,
        free_surface_grid=grid,
    )
    result = FlowSolver(problem).solve()
    wave_resistance = result.force[0] / (0.5 * problem.water.density * speed**2 * length**2)
    assert wave_resistance == pytest.approx(5.96e-3, rel=0.15)
    infinite = FlowSolver(problem.replaced(free_surface=FreeSurfaceModel.NONE, free_surface_grid=None)).solve()
    magnitudes = np.abs(infinite.panel_forces[:, 0]).sum()
    assert abs(infinite.force[0]) < 100 * len(infinite.panel_forces) * EPS * magnitudes


def test_free_surface_source_product_by_fft_equals_the_dense_matrix():
    """On a uniform grid S @ sigma is a 2D convolution with the offset table: the FFT product equals the
    dense matrix to the round-off of the transforms, of order log2(N) eps of the magnitudes |S| |sigma|
    (Higham 2002, §24.1): 16 log2(N) eps (measured 0.8 eps), for one and for several vectors. A
    stretched grid has no table and multiplies by the matrix itself."""
    grid = FreeSurfaceGrid(np.linspace(-0.6, 2.0, 53), np.linspace(-0.7, 2.1, 15))
    influence = free_surface_influence(grid, KernelBackend.NUMBA, 3.0)
    assert influence.offset_table is not None
    values = np.random.default_rng(3).normal(size=(grid.mesh.n_panels, 3))
    dense = influence.source_potential @ values
    magnitudes = np.abs(influence.source_potential) @ np.abs(values)
    round_off = 16 * np.log2(grid.mesh.n_panels) * EPS * magnitudes.max()
    assert np.max(np.abs(influence.source_product(values) - dense)) < round_off
    assert np.max(np.abs(influence.source_product(values[:, 0]) - dense[:, 0])) < round_off
    stretched = FreeSurfaceGrid(np.linspace(-0.6, 2.0, 53) ** 3 / 4.0, np.linspace(-0.7, 2.1, 15))
    other = free_surface_influence(stretched, KernelBackend.NUMBA, 3.0)
    assert other.offset_table is None
    assert np.array_equal(other.source_product(values), other.source_potential @ values)
