"""Assembly of the panel system: the body block, the wake columns, the free-surface rows and blocks.

Unknowns (N = n_body + n_fs): the doublets mu on the body, then the source densities sigma of the
free-surface panels. With S and D the source and doublet kernels of `bem.kernels` (a source density
sigma induces phi = -sigma S / 4 pi, a doublet density mu induces phi = mu D / 4 pi):

* body rows (internal Dirichlet, phi_inside = 0; Morino and Kuo 1974, Katz and Plotkin 2001 §13)::

      sum_j (D_ij / 4pi - delta_ij / 2) mu_j + sum_w D_iw mu_w / 4pi - sum_l S_il sigma_l / 4pi
          = sum_j S_ij sigma_j / 4pi

  with the body's known sources sigma_j = -U0 . n_j on the right (`body_block`, `close_body_block`);
  the wake doublets mu_w of each strip enter through the wake columns W (`wake_columns`) and the
  Kutta condition (`bem.kutta`); the free-surface sources through `free_surface_source_columns`;
* free-surface rows: speed D_x phi + vertical dphi/dz + potential phi = 0 (`FreeSurfaceTerms`; the
  Neumann-Kelvin condition (U0 . grad)^2 phi + g dphi/dz = 0 divided by g, with phi_xx from the upstream
  four-point operator D_x of `FreeSurfaceGrid.upstream_second_derivative`; the panel models of the two
  limits), on the body's doublets and sources (`free_surface_body_rows`), the wake
  (`free_surface_wake_rows`) and the free-surface sources themselves (`FreeSurfaceBlock`, constant for
  a grid; a panel's own source gives dphi/dz = -sigma / 2).

The image models (rigid lid, phi = 0) have no free-surface unknowns: the kernels are evaluated at the
mirrored collocation points and added (rigid lid) or subtracted (phi = 0).

The functions write into blocks of the solver's matrix in place (the compiled kernels accept blocks
of a larger array), so the dense N x N matrix exists once.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from bem.gradient import SurfaceGradient
from bem.kernels import PanelGeometry
from bem.mesh import FreeSurfaceGrid, PanelMesh
from bem.settings import FreeSurfaceModel, KernelBackend
from foiltools.arrays import FloatArray

if TYPE_CHECKING:  # scipy.sparse is imported where a matrix is built
    from scipy.sparse import csr_matrix

__all__ = [
    "Assembly",
    "FreeSurfaceBlock",
    "FreeSurfaceInfluence",
    "FreeSurfacePotential",
    "FreeSurfaceTerms",
    "Kernels",
    "body_block",
    "close_body_block",
    "free_surface_body_rows",
    "free_surface_influence",
    "free_surface_source_columns",
    "free_surface_terms",
    "free_surface_wake_rows",
    "image_sign",
    "kernel_functions",
    "source_strengths",
    "wake_columns",
]

FOUR_PI = 4.0 * math.pi
_X_AXIS = (1.0, 0.0, 0.0)
_UP = (0.0, 0.0, 1.0)


#: `bem.kernels.potential_influence` or `velocity_influence` (or its compiled copy): the pair (S, D) or
#: their derivatives, each None unless asked for (the caller knows which it asked for).
InfluenceKernel = Callable[..., tuple[Any, Any]]


def kernel_functions(backend: KernelBackend) -> tuple[InfluenceKernel, InfluenceKernel]:
    """(potential_influence, velocity_influence) of a backend (numba is imported here, lazily)."""
    if backend is KernelBackend.NUMBA:
        from bem import kernels_numba

        return kernels_numba.potential_influence, kernels_numba.velocity_influence
    from bem import kernels

    return kernels.potential_influence, kernels.velocity_influence


@dataclass(frozen=True)
class Kernels:
    """The influence kernels of one backend and the far-field setting they are evaluated with.

    Attributes
    ----------
    potential, velocity
        `bem.kernels.potential_influence` and `velocity_influence` or their compiled copies.
    backend
        Which of the two.
    far_field_factor
        Panel diameters beyond which the multipole expansion replaces the exact integrals.
    """

    potential: InfluenceKernel
    velocity: InfluenceKernel
    backend: KernelBackend
    far_field_factor: float

    @classmethod
    def of(cls, backend: KernelBackend, far_field_factor: float) -> Kernels:
        """The kernels of a backend (numba is imported here, lazily)."""
        return cls(*kernel_functions(backend), backend, far_field_factor)


def _tiled(vector: tuple[float, float, float], count: int) -> FloatArray:
    return np.tile(list(vector), (count, 1))


def _mirrored(points: FloatArray) -> FloatArray:
    """Points mirrored in z = 0."""
    return points * np.array([1.0, 1.0, -1.0])


def _strip_sum(columns: FloatArray, strip: NDArray[np.int64], n_strips: int) -> FloatArray:
    """Sum the columns of the wake panels of each strip: (rows, n_wake) -> (rows, n_strips)."""
    out = np.zeros((columns.shape[0], n_strips))
    for k in range(n_strips):
        out[:, k] = columns[:, strip == k].sum(axis=1)
    return out


# --- the body block and the wake columns ------------------------------------------------------------


def image_sign(model: FreeSurfaceModel) -> float:
    """+1 for the rigid lid (dphi/dz = 0), -1 for phi = 0 (images), 0 without images."""
    return {FreeSurfaceModel.RIGID_LID: 1.0, FreeSurfaceModel.ZERO_POTENTIAL: -1.0}.get(model, 0.0)


def source_strengths(body: PanelMesh, speed: float) -> FloatArray:
    """The body's known sources sigma = dphi/dn = -U0 . n (n_body,), m/s, for U0 along +x."""
    return -body.normals @ np.array([speed, 0.0, 0.0])


def body_block(
    kernels: Kernels,
    body: PanelMesh,
    geometry: PanelGeometry,
    source_strength: FloatArray,
    image: float,
    out: FloatArray,
) -> tuple[FloatArray, FloatArray | None]:
    """The body's doublets on itself into ``out`` (n_body, n_body), D / 4 pi without the diagonal terms.

    Returns the known right-hand side S sigma / 4 pi (n_body,) (images included) and, for the image
    models, the mirrored doublet block (n_body, n_body) that `close_body_block` adds.
    """
    options = {"far_field_factor": kernels.far_field_factor, "source_weights": source_strength}
    known, _ = kernels.potential(body.centers, geometry, scale=1.0 / FOUR_PI, out_doublet=out, **options)
    doublet_image = None
    if image:
        known_image, doublet_image = kernels.potential(
            _mirrored(body.centers), geometry, scale=image / FOUR_PI, **options
        )
        known += known_image
    return known, doublet_image


def close_body_block(block: FloatArray, closed: bool, doublet_image: FloatArray | None) -> None:
    """Complete the body block in place: the diagonal (-1/2 of the internal Dirichlet condition) and images.

    On a closed surface the Gauss identity (the doublet solid angles sum to -2 pi at a point on it) is
    imposed through the diagonal: it removes the leak of slightly warped panels (whose centroids lie
    off their two triangles) and the far-field error of the row sum.
    """
    diagonal = np.diag_indices(len(block))
    if closed:
        block[diagonal] = 0.0
        block[diagonal] = -0.5 - block @ np.ones(len(block))  # row sums (BLAS, in place)
    if doublet_image is not None:
        block += doublet_image
    block[diagonal] -= 0.5


def wake_columns(kernels: Kernels, points: FloatArray, wake: PanelMesh, n_strips: int, image: float) -> FloatArray:
    """W (len(points), n_strips): the potential D / 4 pi of each wake strip's unit doublet at the points."""
    far = kernels.far_field_factor
    geometry = PanelGeometry.from_mesh(wake)
    strip = np.arange(wake.n_panels) % n_strips
    _, doublet = kernels.potential(points, geometry, source=False, far_field_factor=far, scale=1.0 / FOUR_PI)
    if image:
        _, doublet_image = kernels.potential(
            _mirrored(points), geometry, source=False, far_field_factor=far, scale=image / FOUR_PI
        )
        doublet += doublet_image
    return _strip_sum(doublet, strip, n_strips)


# --- the free surface -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class FreeSurfaceInfluence:
    """The free-surface panels' influence on themselves: depends on the grid only, computed once.

    Share it between problems on the same grid (a depth or speed sweep) via ``FlowSolver(...,
    free_surface_influence=...)``.

    Attributes
    ----------
    grid
        The free-surface grid.
    source_potential : (k, k)
        S of every free-surface panel at every free-surface collocation point (line-consistent far field).
    second_derivative
        The upstream operator D (CSR, k x k).
    far_field_factor
        Far-field setting used.
    offset_table : (2 nx - 1, 2 ny - 1), optional
        On a uniform grid, S of a panel at the collocation point offset by (i, j) panels:
        ``source_potential[k, l] = offset_table[ix_k - ix_l + nx - 1, iy_k - iy_l + ny - 1]`` with panel
        k = iy_k nx + ix_k. `source_product` then multiplies by FFT convolution instead of the dense
        matrix. None on other grids.
    """

    grid: FreeSurfaceGrid
    source_potential: FloatArray
    second_derivative: csr_matrix
    far_field_factor: float
    offset_table: FloatArray | None = None

    @functools.cached_property
    def stencil(self) -> tuple[FloatArray, NDArray[np.int64]]:
        """(weights, sources) of the grid's `FreeSurfaceGrid.upstream_stencil`, computed once."""
        return self.grid.upstream_stencil()

    @functools.cached_property
    def _spectrum(self) -> tuple[tuple[int, int], NDArray[np.complex128]] | None:
        """The zero-padded FFT shape and the offset table's spectrum, computed once (None without a table)."""
        if self.offset_table is None:
            return None
        import scipy.fft

        nx, ny = self.grid.shape
        shape = (scipy.fft.next_fast_len(3 * ny - 2, real=True), scipy.fft.next_fast_len(3 * nx - 2, real=True))
        return shape, scipy.fft.rfft2(self.offset_table.T, s=shape)

    def source_product(self, values: FloatArray) -> FloatArray:
        """S @ values for values (k,) or (k, m): a 2D convolution by FFT on a uniform grid.

        The sum over l of offset_table[ix_k - ix_l + nx - 1, iy_k - iy_l + ny - 1] values_l is the
        linear convolution of the values on the (ny, nx) grid with the table, evaluated by real FFTs
        zero-padded to at least 3 n - 2 points in each direction (no wrap-around). It agrees with the
        dense product to round-off (about 1e-15 relative) at a small fraction of its memory traffic.
        """
        padded_spectrum = self._spectrum
        if padded_spectrum is None:
            return self.source_potential @ values
        import scipy.fft

        nx, ny = self.grid.shape
        shape, spectrum = padded_spectrum
        grid_values = np.asarray(values, dtype=np.float64).reshape(ny, nx, -1)
        transformed = scipy.fft.rfft2(grid_values, s=shape, axes=(0, 1))
        transformed *= spectrum[:, :, None]
        full = scipy.fft.irfft2(transformed, s=shape, axes=(0, 1))
        return np.ascontiguousarray(full[ny - 1 : 2 * ny - 1, nx - 1 : 2 * nx - 1]).reshape(np.shape(values))

    def add_second_derivative(self, values: FloatArray, scale: float, out: FloatArray, backend: KernelBackend) -> None:
        """Out += scale * D @ values (values and out (k, m) C-contiguous); compiled for the numba backend."""
        if backend is KernelBackend.NUMBA:
            from bem.kernels_numba import add_upstream_difference

            weights, sources = self.stencil
            add_upstream_difference(values, weights, sources, scale, out)
        else:
            out += scale * (self.second_derivative @ values)


def _offset_table_matrix(table: FloatArray, nx: int, ny: int) -> FloatArray:
    """The (k, k) matrix of a uniform grid gathered from its (2 nx - 1, 2 ny - 1) offset table."""
    blocks = np.empty((ny, nx, ny, nx))
    for row_offset in range(-(ny - 1), ny):
        # Toeplitz block: entry (i_k, i_l) = table[i_k - i_l + nx - 1, row_offset + ny - 1].
        block = np.lib.stride_tricks.sliding_window_view(table[:, row_offset + ny - 1], nx)[:, ::-1]
        for row in range(max(0, row_offset), min(ny, ny + row_offset)):
            blocks[row, :, row - row_offset, :] = block
    return blocks.reshape(nx * ny, nx * ny)


def free_surface_influence(
    grid: FreeSurfaceGrid, backend: KernelBackend, far_field_factor: float
) -> FreeSurfaceInfluence:
    """Compute the `FreeSurfaceInfluence` of a grid.

    On a uniform grid the influence of panel l at the center of panel k depends only on their index
    offsets (the far-field test too, since it uses the distance across the x lines): one row of
    (2 nx - 1) (2 ny - 1) offsets is evaluated and the (k, k) matrix gathered from it.
    """
    potential, _ = kernel_functions(backend)
    mesh = grid.mesh
    nx, ny = grid.shape
    dx, dy = np.diff(grid.x_edges), np.diff(grid.y_edges)
    uniform = np.allclose(dx, dx[0], rtol=1e-12) and np.allclose(dy, dy[0], rtol=1e-12)
    geometry = PanelGeometry.from_mesh(mesh)
    if uniform and mesh.n_panels > 64:
        reference = geometry.subset(np.array([0]))
        offset_x = np.arange(-(nx - 1), nx) * dx[0]
        offset_y = np.arange(-(ny - 1), ny) * dy[0]
        gx, gy = np.meshgrid(offset_x, offset_y, indexing="ij")
        points = np.column_stack([gx.reshape(-1), gy.reshape(-1), np.zeros(gx.size)]) + reference.centers[0]
        axes = _tiled(_X_AXIS, len(points))
        table, _ = potential(points, reference, doublet=False, line_axes=axes, far_field_factor=far_field_factor)
        table = table.reshape(2 * nx - 1, 2 * ny - 1)
        source = _offset_table_matrix(table, nx, ny)
        table.flags.writeable = False
    else:
        table = None
        axes = _tiled(_X_AXIS, mesh.n_panels)
        source, _ = potential(mesh.centers, geometry, doublet=False, line_axes=axes, far_field_factor=far_field_factor)
    source.flags.writeable = False
    return FreeSurfaceInfluence(grid, source, grid.upstream_second_derivative(), far_field_factor, table)


@dataclass(frozen=True)
class FreeSurfaceTerms:
    """Coefficients of a free-surface row: speed D_x phi + vertical dphi/dz + potential phi = 0.

    Attributes
    ----------
    speed
        U0^2 / g, m (Neumann-Kelvin), else 0.
    vertical
        1 (Neumann-Kelvin, rigid-lid panels) or 0 (phi = 0 panels).
    potential
        1 / dx, 1/m (phi = 0 panels: the condition scaled like the others), else 0.
    """

    speed: float
    vertical: float
    potential: float


def free_surface_terms(
    model: FreeSurfaceModel, speed: float, gravity: float, grid: FreeSurfaceGrid
) -> FreeSurfaceTerms:
    """The `FreeSurfaceTerms` of a panel model (Neumann-Kelvin divided by g)."""
    return {
        FreeSurfaceModel.NEUMANN_KELVIN: FreeSurfaceTerms(speed**2 / gravity, 1.0, 0.0),
        FreeSurfaceModel.RIGID_LID_PANELS: FreeSurfaceTerms(0.0, 1.0, 0.0),
        FreeSurfaceModel.ZERO_POTENTIAL_PANELS: FreeSurfaceTerms(0.0, 0.0, 1.0 / float(np.mean(np.diff(grid.x_edges)))),
    }[model]


def free_surface_source_columns(
    kernels: Kernels, points: FloatArray, free_surface: PanelGeometry, out: FloatArray
) -> None:
    """The free-surface sources' potential -S / 4 pi at the body points into ``out`` (n_body, n_fs)."""
    kernels.potential(
        points,
        free_surface,
        doublet=False,
        far_field_factor=kernels.far_field_factor,
        scale=-1.0 / FOUR_PI,
        out_source=out,
    )


def _composed_body_rows(kernels, influence, terms, geometry, options, out_potential, out_rows):
    """The free-surface rows of the body columns in three steps (numpy kernels): phi, dphi/dz, the sum."""
    points = influence.grid.mesh.centers
    count = len(points)
    known_potential, _ = kernels.potential(
        points, geometry, line_axes=_tiled(_X_AXIS, count), out_doublet=out_potential, **options
    )
    known_vertical, _ = kernels.velocity(points, _tiled(_UP, count), geometry, out_doublet=out_rows, **options)
    if terms.vertical != 1.0:
        out_rows *= terms.vertical
    if terms.speed:
        influence.add_second_derivative(out_potential, terms.speed, out_rows, kernels.backend)
    if terms.potential:
        out_rows += terms.potential * out_potential
    return known_potential, known_vertical


def _fused_body_rows(influence, terms, geometry, options, out_potential, out_rows):
    """The same rows in one compiled pass over the free-surface points (`kernels_numba.free_surface_rows`)."""
    from bem.kernels_numba import free_surface_rows

    points = influence.grid.mesh.centers
    count = len(points)
    return free_surface_rows(
        points,
        _tiled(_X_AXIS, count),
        _tiled(_UP, count),
        geometry,
        influence.stencil,
        (terms.speed, terms.vertical, terms.potential),
        out_potential=out_potential,
        out_rows=out_rows,
        **options,
    )


def free_surface_body_rows(
    kernels: Kernels,
    influence: FreeSurfaceInfluence,
    terms: FreeSurfaceTerms,
    geometry: PanelGeometry,
    source_strength: FloatArray,
    out_potential: FloatArray,
    out_rows: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """The free-surface rows of the body columns, and what the body's known sources contribute.

    Writes the body doublets' potential D / 4 pi at the free-surface points (line-consistent far field
    for the differences) into ``out_potential`` (n_fs, n_body) (post-processing needs it) and the rows
    of the condition into ``out_rows`` (n_fs, n_body).

    Returns
    -------
    rhs : (n_fs,)
        The free-surface rows' right-hand side: minus the condition applied to the known sources' phi.
    known_potential : (n_fs,)
        The potential -S sigma / 4 pi of the body's known sources at the free-surface points.
    """
    options = {
        "far_field_factor": kernels.far_field_factor,
        "source_weights": source_strength,
        "scale": 1.0 / FOUR_PI,
    }
    if kernels.backend is KernelBackend.NUMBA:
        known_potential, known_vertical = _fused_body_rows(influence, terms, geometry, options, out_potential, out_rows)
    else:
        known_potential, known_vertical = _composed_body_rows(
            kernels, influence, terms, geometry, options, out_potential, out_rows
        )
    known_potential = -known_potential
    known_vertical = -known_vertical
    rhs = -(
        terms.speed * (influence.second_derivative @ known_potential)
        + terms.vertical * known_vertical
        + terms.potential * known_potential
    )
    return rhs, known_potential


def free_surface_wake_rows(
    kernels: Kernels, influence: FreeSurfaceInfluence, terms: FreeSurfaceTerms, wake: PanelMesh, n_strips: int
) -> tuple[FloatArray, FloatArray]:
    """The free-surface rows (n_fs, n_strips) of the wake columns and the strips' potential there (n_fs, n_strips)."""
    far = kernels.far_field_factor
    points = influence.grid.mesh.centers
    count = len(points)
    strip = np.arange(wake.n_panels) % n_strips
    geometry = PanelGeometry.from_mesh(wake)
    _, doublet = kernels.potential(
        points, geometry, source=False, line_axes=_tiled(_X_AXIS, count), far_field_factor=far, scale=1.0 / FOUR_PI
    )
    _, vertical = kernels.velocity(
        points, _tiled(_UP, count), geometry, source=False, far_field_factor=far, scale=1.0 / FOUR_PI
    )
    potential = _strip_sum(doublet, strip, n_strips)
    rows = (
        terms.speed * (influence.second_derivative @ potential)
        + terms.vertical * _strip_sum(vertical, strip, n_strips)
        + terms.potential * potential
    )
    return rows, potential


@dataclass(frozen=True)
class FreeSurfaceBlock:
    """The free-surface rows of the free-surface columns: constant for a grid and a model.

    A unit source has phi = -S / 4 pi and dphi/dz = -1/2 on its own panel (0 on the others, all in
    z = 0), so the block is -(speed D_x + potential) S / 4 pi - vertical I / 2.

    Attributes
    ----------
    influence
        The grid's `FreeSurfaceInfluence` (S and D_x).
    terms
        The model's `FreeSurfaceTerms`.
    """

    influence: FreeSurfaceInfluence
    terms: FreeSurfaceTerms

    def fill(self, out: FloatArray, backend: KernelBackend) -> None:
        """Write the dense block into ``out`` (n_fs, n_fs)."""
        sigma = self.influence.source_potential  # phi of a unit source = -S / 4 pi
        if self.terms.speed:
            scratch = np.zeros(out.shape)
            self.influence.add_second_derivative(sigma, -self.terms.speed / FOUR_PI, scratch, backend)
            out[...] = scratch
            del scratch
        else:
            out[...] = 0.0
        if self.terms.potential:
            out -= (self.terms.potential / FOUR_PI) * sigma
        out[np.diag_indices(len(out))] -= 0.5 * self.terms.vertical

    def add_product(self, sources: FloatArray, out: FloatArray) -> None:
        """Out += block @ sources (n_fs,), with S applied by FFT (`FreeSurfaceInfluence.source_product`).

        The same matrix to round-off, without reading its dense entries (37 % of the system's on the
        default problem) at every iteration.
        """
        potential = self.influence.source_product(sources)  # S sigma; phi = -S sigma / 4 pi
        if self.terms.speed:
            out -= (self.terms.speed / FOUR_PI) * (self.influence.second_derivative @ potential)
        if self.terms.potential:
            out -= (self.terms.potential / FOUR_PI) * potential
        out -= (0.5 * self.terms.vertical) * sources


@dataclass(frozen=True)
class FreeSurfacePotential:
    """The potential at the free-surface points as a function of the unknowns (for the elevation).

    phi_fs = body @ mu - S sigma / 4 pi + wake @ mu_w + known.

    Attributes
    ----------
    body : (n_fs, n_body)
        The body doublets' potential D / 4 pi.
    known : (n_fs,)
        The body's known sources' potential.
    wake : (n_fs, n_strips), optional
        The wake strips' potential (None without a wake).
    influence
        The free-surface panels' influence on themselves (S).
    """

    body: FloatArray
    known: FloatArray
    wake: FloatArray | None
    influence: FreeSurfaceInfluence

    def evaluate(self, doublet: FloatArray, sources: FloatArray, wake_doublet: FloatArray) -> FloatArray:
        """phi_fs (n_fs,), m^2/s, from mu (n_body,), sigma (n_fs,) and mu_w (n_strips,)."""
        potential = self.body @ doublet - self.influence.source_product(sources) / FOUR_PI + self.known
        if self.wake is not None:
            potential = potential + self.wake @ wake_doublet
        return potential


@dataclass(frozen=True)
class Assembly:
    """What an assembly produces beside the matrix (which the solver holds and the steps fill in place).

    Attributes
    ----------
    body, wake
        The body the system was assembled on and its wake (None for a non-lifting body).
    gradient
        The body's surface gradient.
    rhs : (N,)
        Right-hand side.
    wake_columns : (N, n_strips)
        W: the rows' dependence on the wake doublets mu_w of each strip.
    free_surface
        The free-surface potential's parts (None without free-surface panels).
    """

    body: PanelMesh
    wake: PanelMesh | None
    gradient: SurfaceGradient
    rhs: FloatArray
    wake_columns: FloatArray
    free_surface: FreeSurfacePotential | None = None
