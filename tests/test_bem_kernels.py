"""Influence kernels of constant source and doublet quadrilaterals, and the surface gradient.

References
----------
The kernels are the integrals of 1/r and d(1/r)/dn over a planar quadrilateral (J. N. Newman,
"Distributions of sources and normal dipoles over a quadrilateral panel", J. Eng. Math. 20 (1986)
113-126; Hess and Smith 1967): checked here against direct Gauss-Legendre quadrature of the same
integrals, their gradients against central differences, the multipole far field against the exact
near field, and the compiled (numba) kernels against the numpy reference.

Round-off: Newman's closed forms lose digits to cancellation near a panel's edges (arctangents and
logarithms of nearly equal distances), so two implementations of them, compiled in another order of
the operations, differ by up to 1.3e-12 of the largest influence (measured, about 1200 eps):
`KERNEL_ROUND_OFF` = 1e-11 of the largest value, 8 times that. The compiled kernels are parallel
over field points only, so their results do not depend on the thread count.
"""

from __future__ import annotations

import numpy as np
import pytest

from bem import PanelGeometry, PanelMesh, foil_panel_mesh, free_surface_grid, sphere_mesh, surface_gradient
from bem import kernels as reference
from bem.settings import FreeSurfaceSettings
from hydrofoil import FlowCondition, load_case
from round_off import EPS

KERNEL_ROUND_OFF = 1e-11  # relative to the largest influence; numba against numpy (module doc)


def _agree(mine: np.ndarray, theirs: np.ndarray) -> bool:
    """Compiled and reference kernels agree to `KERNEL_ROUND_OFF` of the largest value."""
    return bool(np.max(np.abs(mine - theirs)) <= KERNEL_ROUND_OFF * np.max(np.abs(theirs)))


def _tilted_quad() -> PanelMesh:
    """A non-rectangular planar quad in a tilted plane."""
    local = np.array([[0.0, 0.0], [1.0, 0.1], [1.2, 0.9], [-0.1, 0.8]])
    first = np.array([1.0, 0.2, 0.1])
    first /= np.linalg.norm(first)
    normal = np.cross(first, [0.0, 0.3, 1.0])
    normal /= np.linalg.norm(normal)
    second = np.cross(normal, first)
    corners = np.array([0.3, -0.2, 0.5]) + local[:, :1] * first + local[:, 1:] * second
    return PanelMesh(corners, np.array([[0, 1, 2, 3]]))


def _quadrature(mesh: PanelMesh, point: np.ndarray, order: int = 300) -> tuple[float, float]:
    """Gauss-Legendre integrals of 1/r and (P - Q).n / r^3 over the bilinear quad."""
    gauss, weights = np.polynomial.legendre.leggauss(order)
    u = 0.5 * (gauss + 1.0)
    uu, vv = np.meshgrid(u, u, indexing="ij")
    ww = np.outer(weights, weights) / 4.0
    c = mesh.vertices[mesh.quads[0]]
    position = (
        ((1 - uu) * (1 - vv))[..., None] * c[0]
        + (uu * (1 - vv))[..., None] * c[1]
        + (uu * vv)[..., None] * c[2]
        + ((1 - uu) * vv)[..., None] * c[3]
    )
    d_u = (1 - vv)[..., None] * (c[1] - c[0]) + vv[..., None] * (c[2] - c[3])
    d_v = (1 - uu)[..., None] * (c[3] - c[0]) + uu[..., None] * (c[2] - c[1])
    jacobian = np.linalg.norm(np.cross(d_u, d_v), axis=-1)
    relative = point - position
    distance = np.linalg.norm(relative, axis=-1)
    source = np.sum(ww * jacobian / distance)
    doublet = np.sum(ww * jacobian * (relative @ mesh.normals[0]) / distance**3)
    return float(source), float(doublet)


POINTS = np.array([[0.8, 0.5, 1.5], [0.4, 0.3, 0.6], [2.0, -1.0, -0.5], [0.6, 0.4, 0.45]])


def test_exact_kernels_match_direct_quadrature():
    """S and D of a tilted quad at points above, below and beside it, against 300 x 300-point quadrature.

    The integrands are smooth (the nearest point lies 0.45 panel sizes away), so the quadrature has
    converged and what is left is round-off: that of the 90000-term sum, n eps relative (the terms
    have one sign), 2e-11 (measured 5e-15)."""
    mesh = _tilted_quad()
    geometry = PanelGeometry.from_mesh(mesh)
    source, doublet = reference.potential_influence(POINTS, geometry, far_field_factor=0.0)
    sums = 300**2 * EPS  # the quadrature's order squared
    for i, point in enumerate(POINTS):
        expected_source, expected_doublet = _quadrature(mesh, point, order=300)
        assert source[i, 0] == pytest.approx(expected_source, rel=sums)
        assert doublet[i, 0] == pytest.approx(expected_doublet, rel=sums)


def test_doublet_is_the_solid_angle_with_principal_value_zero_in_plane():
    """Just above/below the panel D -> +/- 2 pi; in its plane (own centroid, or beside it) D = 0.

    Why it matters: atan2(+-0, <0) would give +-pi for in-plane points and wreck the solution. At a
    height h = 1e-9 m the solid angle falls short of 2 pi by O(h / panel size) (measured 2e-9 relative;
    tolerance 1e-6).
    """
    mesh = _tilted_quad()
    geometry = PanelGeometry.from_mesh(mesh)
    center, normal = mesh.centers[0], mesh.normals[0]
    points = np.array([center + 1e-9 * normal, center - 1e-9 * normal, center, center + 3.0 * geometry.first_axes[0]])
    _, doublet = reference.potential_influence(points, geometry, far_field_factor=0.0)
    assert doublet[0, 0] == pytest.approx(2 * np.pi, rel=1e-6)
    assert doublet[1, 0] == pytest.approx(-2 * np.pi, rel=1e-6)
    assert doublet[2, 0] == 0.0 and doublet[3, 0] == 0.0


def test_velocity_kernels_are_gradients_of_the_potential_kernels():
    """u . grad S and u . grad D against central differences (h = 1e-6), near and far: the truncation
    (h / d)^2 (d ~ 0.1 m to the nearest panels) and the cancellation eps |phi| / (h |grad phi|) are about
    1e-10 each (measured 3e-10), so 1e-7 relative leaves a margin of 300."""
    mesh = foil_panel_mesh(load_case(), chordwise_panels=12, spanwise_panels=3)
    geometry = PanelGeometry.from_mesh(mesh)
    rng = np.random.default_rng(3)
    points = mesh.centers[::5] + np.array([0.05, 0.2, 0.3])
    directions = rng.normal(size=points.shape)
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    for factor in (0.0, 2.0):  # exact and multipole far field
        d_source, d_doublet = reference.velocity_influence(points, directions, geometry, far_field_factor=factor)
        step = 1e-6
        plus = reference.potential_influence(points + step * directions, geometry, far_field_factor=factor)
        minus = reference.potential_influence(points - step * directions, geometry, far_field_factor=factor)
        for analytic, up, down in zip((d_source, d_doublet), plus, minus, strict=True):
            numeric = (up - down) / (2 * step)
            assert np.max(np.abs(analytic - numeric)) < 1e-7 * np.max(np.abs(numeric))


def test_multipole_far_field_accuracy_at_three_diameters():
    """Quadrupole far field at 3 panel diameters: S within 5e-4 and D within 1.5e-3 (of A / R^2).

    The expansion error is O((d/R)^4): measured 1.5e-4 and 5e-4 for the foil's panels (kernels.py).
    """
    mesh = foil_panel_mesh(load_case(), chordwise_panels=20, spanwise_panels=6)
    geometry = PanelGeometry.from_mesh(mesh)
    rng = np.random.default_rng(7)
    panels = rng.choice(mesh.n_panels, 60, replace=False)
    worst_source = worst_doublet = 0.0
    for j in panels:
        single = geometry.subset(np.array([j]))
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        point = geometry.centers[j] + 3.01 * geometry.diameters[j] * direction
        exact = reference.potential_influence(point[None], single, far_field_factor=0.0)
        approx = reference.potential_influence(point[None], single, far_field_factor=3.0)
        distance = np.linalg.norm(point - geometry.centers[j])
        worst_source = max(worst_source, abs(approx[0][0, 0] - exact[0][0, 0]) / abs(exact[0][0, 0]))
        worst_doublet = max(worst_doublet, abs(approx[1][0, 0] - exact[1][0, 0]) / (geometry.areas[j] / distance**2))
    assert worst_source < 5e-4
    assert worst_doublet < 1.5e-3


def test_numba_kernels_equal_the_numpy_reference():
    """Compiled and reference kernels agree to round-off (potentials, products, line far field, velocities;
    `KERNEL_ROUND_OFF`)."""
    numba_kernels = pytest.importorskip("bem.kernels_numba")
    case = load_case()
    condition = FlowCondition(0.8, 4.0, 0.25)
    mesh = foil_panel_mesh(case, condition, chordwise_panels=16, spanwise_panels=4)
    geometry = PanelGeometry.from_mesh(mesh)
    grid = free_surface_grid(case, condition, mesh, warn=False)
    points = np.vstack([mesh.centers, grid.mesh.centers[::37]])
    axes = np.zeros_like(points)
    axes[len(mesh.centers) :, 0] = 1.0
    weights = np.random.default_rng(0).normal(size=mesh.n_panels)
    directions = np.tile([0.0, 0.6, 0.8], (len(points), 1))
    lifted = points + np.array([0.0, 0.0, 0.05])
    for factor in (0.0, 3.0):
        options = {"far_field_factor": factor, "line_axes": axes}
        for mine, theirs in zip(
            numba_kernels.potential_influence(points, geometry, **options),
            reference.potential_influence(points, geometry, **options),
            strict=True,
        ):
            assert _agree(mine, theirs)
        product = numba_kernels.potential_influence(points, geometry, source_weights=weights, scale=0.5, **options)
        expected = reference.potential_influence(points, geometry, source_weights=weights, scale=0.5, **options)
        assert _agree(product[0], expected[0])
        assert _agree(product[1], expected[1])
        for mine, theirs in zip(
            numba_kernels.velocity_influence(lifted, directions, geometry, far_field_factor=factor),
            reference.velocity_influence(lifted, directions, geometry, far_field_factor=factor),
            strict=True,
        ):
            assert _agree(mine, theirs)


def test_upstream_difference_operator_numba_equals_sparse():
    """The compiled stencil equals the sparse matrix D of the free-surface grid, to the round-off of its
    four-term sums: 32 eps of the magnitudes of the terms (measured 1.9 eps; where the weights cancel,
    at the first points, D has merged them and the stencil leaves 1e-11 of round-off)."""
    numba_kernels = pytest.importorskip("bem.kernels_numba")
    grid = free_surface_grid(load_case(), None)
    weights, sources = grid.upstream_stencil()
    values = np.random.default_rng(1).normal(size=(grid.mesh.n_panels, 5))
    out = np.zeros_like(values)
    numba_kernels.add_upstream_difference(values, weights, sources, 3.0, out)
    nx, ny = grid.shape
    magnitudes = np.abs(values).reshape(ny, nx, -1)[:, sources, :]  # (ny, nx, 4, m): each term's value
    terms = 3.0 * np.einsum("ik,jikm->jim", np.abs(weights), magnitudes).reshape(ny * nx, -1)
    assert np.all(np.abs(out - 3.0 * (grid.upstream_second_derivative() @ values)) <= 32 * EPS * terms)
    block = np.ones((grid.mesh.n_panels + 4, 9))  # the solver adds into a block of its matrix
    numba_kernels.add_upstream_difference(values, weights, sources, 3.0, block[4:, 2:7])
    assert np.all(np.abs(block[4:, 2:7] - (1.0 + out)) <= 32 * EPS * (1.0 + terms))
    assert np.all(block[:4] == 1.0) and np.all(block[:, :2] == 1.0) and np.all(block[:, 7:] == 1.0)


def test_kernels_write_into_blocks_of_a_larger_matrix():
    """Both backends fill blocks of a larger matrix (as the solver does in place) with the values they
    would return in fresh arrays; the compiled ones also equal the reference there."""
    numba_kernels = pytest.importorskip("bem.kernels_numba")
    case = load_case()
    condition = FlowCondition(0.8, 4.0, 0.25)
    mesh = foil_panel_mesh(case, condition, chordwise_panels=16, spanwise_panels=4)
    geometry = PanelGeometry.from_mesh(mesh)
    grid = free_surface_grid(case, condition, mesh, warn=False)
    points = np.vstack([mesh.centers, grid.mesh.centers[::29]])
    directions = np.tile([0.0, 0.0, 1.0], (len(points), 1))
    lifted = points + np.array([0.0, 0.0, 0.01])
    m, n = len(points), mesh.n_panels
    for module in (reference, numba_kernels):
        fresh_s, fresh_d = module.potential_influence(points, geometry, scale=0.3)
        _, fresh_v = module.velocity_influence(lifted, directions, geometry, source=False)
        big = np.full((m + 7, n + 11), np.nan)
        module.potential_influence(points, geometry, scale=0.3, out_source=big[3 : 3 + m, 5 : 5 + n])
        assert np.array_equal(big[3 : 3 + m, 5 : 5 + n], fresh_s)
        module.potential_influence(points, geometry, source=False, scale=0.3, out_doublet=big[7:, :n])
        assert np.array_equal(big[7:, :n], fresh_d)
        module.velocity_influence(lifted, directions, geometry, source=False, out_doublet=big[:m, 11:])
        assert np.array_equal(big[:m, 11:], fresh_v)
        assert np.isnan(big[:3, :5]).all()  # nothing written outside the blocks
        if module is numba_kernels:
            expected_s, expected_d = reference.potential_influence(points, geometry, scale=0.3)
            assert _agree(fresh_s, expected_s)
            assert _agree(fresh_d, expected_d)


def test_fused_free_surface_rows_equal_the_reference_composition():
    """`kernels_numba.free_surface_rows` (one pass) equals its definition: the reference potential
    (line far field) and vertical velocity of the body doublets at the free-surface points, combined
    as vertical_term dphi/dz + speed_term D phi + potential_term phi with the sparse operator D."""
    numba_kernels = pytest.importorskip("bem.kernels_numba")
    case = load_case()
    for depth in (0.06, 0.25):  # shallow (near-field pairs on the free surface) and deeper
        condition = FlowCondition(0.8, 4.0, depth)
        mesh = foil_panel_mesh(case, condition, chordwise_panels=16, spanwise_panels=4)
        geometry = PanelGeometry.from_mesh(mesh)
        surface = FreeSurfaceSettings(streamwise_panels=24, spanwise_panels=6)
        grid = free_surface_grid(case, condition, mesh, settings=surface, warn=False)
        points = grid.mesh.centers
        axes = np.tile([1.0, 0.0, 0.0], (len(points), 1))
        up = np.tile([0.0, 0.0, 1.0], (len(points), 1))
        weights = np.random.default_rng(2).normal(size=mesh.n_panels)
        options = {"far_field_factor": 3.0, "source_weights": weights, "scale": 0.25}
        known_potential, potential = reference.potential_influence(points, geometry, line_axes=axes, **options)
        known_vertical, vertical = reference.velocity_influence(points, up, geometry, **options)
        operator = grid.upstream_second_derivative()
        for terms in ((0.065, 1.0, 0.0), (0.0, 0.0, 3.0)):
            speed_term, vertical_term, potential_term = terms
            expected = vertical_term * vertical + speed_term * (operator @ potential) + potential_term * potential
            out_potential = np.empty_like(potential)
            big = np.zeros((len(points) + 2, mesh.n_panels + 3))
            got_potential, got_vertical = numba_kernels.free_surface_rows(
                points,
                axes,
                up,
                geometry,
                grid.upstream_stencil(),
                terms,
                out_potential=out_potential,
                out_rows=big[2:, 3:],
                **options,
            )
            assert _agree(big[2:, 3:], expected)
            assert _agree(out_potential, potential)
            assert _agree(got_potential, known_potential)
            assert _agree(got_vertical, known_vertical)
            assert not big[:2].any() and not big[:, :3].any()


def test_upstream_difference_is_second_order_and_upwind():
    """D reproduces phi_xx of a cubic exactly from the fourth point on, using only upstream points.

    Dawson-type four-point operator (weights (2, -5, 4, -1) / dx^2 on a uniform grid; C. W. Dawson, 1977).
    Exact up to the cancellation of its terms of size x^3 / dx^2: 16 eps of |D| |phi| (measured 4 eps).
    """
    grid = free_surface_grid(load_case(), None)
    operator = grid.upstream_second_derivative().toarray()
    nx, ny = grid.shape
    x = np.tile(grid.x_centers, ny)
    cubic = 0.3 * x**3 - x**2 + 2.0 * x + 1.0
    interior = np.tile(np.arange(nx) >= 3, ny)
    square_terms, cubic_terms = np.abs(operator) @ x**2, np.abs(operator) @ np.abs(cubic)
    assert np.all(np.abs(operator @ (x**2) - 2.0)[interior] <= 16 * EPS * square_terms[interior])
    assert np.all(np.abs(operator @ cubic - (1.8 * x - 2.0))[interior] <= 16 * EPS * cubic_terms[interior])
    rows, cols = np.nonzero(operator)
    assert np.all(cols % nx <= rows % nx)  # never a downstream point
    dx = grid.x_edges[1] - grid.x_edges[0]
    # the weights solve a 4x4 Taylor-moment (Vandermonde) system: 100 cond eps (measured 80 eps of 5)
    vandermonde = np.vstack([np.arange(0.0, -4.0, -1.0) ** p for p in range(4)])
    weights_round_off = 100 * EPS * np.linalg.cond(vandermonde) * 5.0
    assert np.allclose(operator[5, 2:6] * dx**2, [-1.0, 4.0, -5.0, 2.0], rtol=0, atol=weights_round_off)
    assert np.all(operator[0] == 0.0)  # first row: no upstream wave, dphi/dz = 0


def test_surface_gradient_is_exact_for_linear_fields_on_the_foil():
    """A linear potential on a prismatic foil: the gradient operator returns its tangential part.

    With the known normal derivative supplied (as the solver does with the source strength), the
    three-point arc-length differences reproduce a linear field on every side panel, the nose included,
    to round-off, that of differences of the potential over the smallest spacing of the panel
    centers, 16 eps |phi| / spacing (3.5e-12; measured 2e-14); without it the nose panels err by the
    lean of the difference direction.
    """
    mesh = foil_panel_mesh(load_case(), chordwise_panels=40, spanwise_panels=6)
    gradient = surface_gradient(mesh)
    field = np.array([0.7, -0.2, 0.4])
    normals = mesh.normals
    tangential = field - (normals @ field)[:, None] * normals
    side = np.arange(40 * 6)
    corrected = gradient(mesh.centers @ field, normals @ field)
    from scipy.spatial import cKDTree

    spacing = cKDTree(mesh.centers).query(mesh.centers, k=2)[0][:, 1].min()
    round_off = 16 * EPS * np.abs(mesh.centers @ field).max() / spacing
    assert np.max(np.linalg.norm(corrected[side] - tangential[side], axis=1)) < round_off
    uncorrected = gradient(mesh.centers @ field)
    assert np.max(np.linalg.norm(uncorrected[side] - tangential[side], axis=1)) > 1e-3


def test_sphere_gauss_identity_holds_after_the_diagonal_correction():
    """Solid angles of a closed cube-sphere sum to -2 pi at each centroid within 2 % before correction.

    Warped panels leak a little solid angle (their centroids lie off their triangles): this bounds the
    leak that the Gauss-identity diagonal of the solver removes.
    """
    mesh = sphere_mesh(1.0, 8)
    _, doublet = reference.potential_influence(mesh.centers, PanelGeometry.from_mesh(mesh), far_field_factor=0.0)
    assert np.allclose(doublet.sum(axis=1), -2 * np.pi, rtol=0.02)
