"""The Morino panel solver: assembly, factorisation, Kutta condition and re-solves after deformation.

Formulation (Morino and Kuo 1974; Katz and Plotkin 2001 §13; docs/formulations.md). The perturbation potential
is represented by source (sigma = dphi/dn = -U0 . n) and doublet (mu = phi) panels on the body, doublet
panels on the wake and, with the Neumann-Kelvin model, Rankine source panels on z = 0. Unknowns are mu
on the body and the free-surface source densities. Equations:

* body collocation points (internal Dirichlet, phi_inside = 0)::

      sum_j (D_ij / 4pi - delta_ij / 2) mu_j + sum_w D_iw mu_w / 4pi - sum_l S_il sigma_l / 4pi
          = sum_j S_ij sigma_j / 4pi

* free-surface collocation points, (U0 . grad)^2 phi + g dphi/dz = 0 divided by g, with phi_xx from the
  upstream four-point operator of `FreeSurfaceGrid.upstream_second_derivative` applied to the potential
  rows, and dphi/dz from the velocity kernels (a panel's own source gives dphi/dz = -sigma / 2);
* trailing edge: mu_w = mu_upper - mu_lower + delta_k. The linear Morino condition has delta = 0; the
  pressure-equality correction finds delta (one unknown per strip) by Newton iterations on
  Cp_upper = Cp_lower, using x(delta) = x_0 + X delta with X = -A^-1 W (one solve with many right-hand
  sides, so the iterations need no further factorisation).

The free-surface limits are solved by images instead of panels: the kernels are evaluated at the
mirrored collocation points and added (rigid lid, dphi/dz = 0) or subtracted (phi = 0).

Re-solves. `FlowSolver` holds the assembled matrix, its LU factorisation, the constant free-surface
block and the Kutta sensitivities. `FlowSolver.solve` with new body vertices rebuilds only the rows and
columns that involve the body (written in place into the matrix by the compiled kernels; the wake
columns are kept aside as a rank-m update), then solves by flexible GMRES preconditioned with the
*stale* LU (a small shape change leaves it an excellent preconditioner, see benchmarks.bem). The pressure Kutta
condition, linearised at the previous solution, is solved in the same Krylov iteration (its Schur
complement J_x X uses the stale sensitivities X), and what remains of it, second order in the shape
change, by quasi-Newton steps. The products apply the constant free-surface block by FFT. When GMRES
does not converge within the settings' limit the matrix is factorised afresh. Results are immutable
`FlowResult` records; the solver object is the only mutable thing (its cache).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bem.gradient import SurfaceGradient, surface_gradient
from bem.kernels import PanelGeometry
from bem.meshes import FreeSurfaceGrid, PanelMesh, wake_mesh
from bem.problem import FlowProblem, check_below_free_surface
from bem.results import FlowResult, SolveInfo, assemble_result
from bem.settings import (
    BemSettings,
    FactorisationPrecision,
    FreeSurfaceModel,
    FreeSurfaceSettings,
    KernelBackend,
    KuttaCondition,
)
from foiltools.errors import ConvergenceError, InputError
from foiltools.machine import SizeEstimate

__all__ = [
    "FlowSolver",
    "FreeSurfaceInfluence",
    "estimate_flow_problem",
    "free_surface_influence",
    "kernel_functions",
    "prepare",
    "solve",
]

FloatArray = NDArray[np.float64]
FOUR_PI = 4.0 * math.pi
_REFINEMENT_STEPS = 12
_GMRES_RESTART = 8


def kernel_functions(backend: KernelBackend):
    """(potential_influence, velocity_influence) of a backend (numba is imported here, lazily)."""
    if backend is KernelBackend.NUMBA:
        from bem import kernels_numba as module
    else:
        from bem import kernels as module
    return module.potential_influence, module.velocity_influence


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
    second_derivative: object
    far_field_factor: float
    offset_table: FloatArray | None = None

    @functools.cached_property
    def stencil(self) -> tuple[FloatArray, NDArray[np.int64]]:
        """(weights, sources) of the grid's `FreeSurfaceGrid.upstream_stencil`, computed once."""
        return self.grid.upstream_stencil()

    @functools.cached_property
    def _spectrum(self) -> tuple[tuple[int, int], NDArray[np.complex128]]:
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
        if self.offset_table is None:
            return self.source_potential @ values
        import scipy.fft

        nx, ny = self.grid.shape
        shape, spectrum = self._spectrum
        grid_values = np.asarray(values, dtype=np.float64).reshape(ny, nx, -1)
        transformed = scipy.fft.rfft2(grid_values, s=shape, axes=(0, 1))
        transformed *= spectrum[:, :, None]
        full = scipy.fft.irfft2(transformed, s=shape, axes=(0, 1))
        return np.ascontiguousarray(full[ny - 1 : 2 * ny - 1, nx - 1 : 2 * nx - 1]).reshape(np.shape(values))

    def add_second_derivative(self, values: FloatArray, scale: float, out: FloatArray, backend: KernelBackend) -> None:
        """out += scale * D @ values (values and out (k, m) C-contiguous); compiled for the numba backend."""
        if backend is KernelBackend.NUMBA:
            from bem.kernels_numba import add_upstream_difference

            weights, sources = self.stencil
            add_upstream_difference(values, weights, sources, scale, out)
        else:
            out += scale * (self.second_derivative @ values)


def free_surface_influence(
    grid: FreeSurfaceGrid, backend: KernelBackend, far_field_factor: float
) -> FreeSurfaceInfluence:
    """Compute the `FreeSurfaceInfluence` of a grid.

    On a uniform grid the influence of panel l at the centre of panel k depends only on their index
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
        points = np.column_stack([gx.reshape(-1), gy.reshape(-1), np.zeros(gx.size)]) + reference.centres[0]
        axes = np.tile([1.0, 0.0, 0.0], (len(points), 1))
        table, _ = potential(points, reference, doublet=False, line_axes=axes, far_field_factor=far_field_factor)
        table = table.reshape(2 * nx - 1, 2 * ny - 1)
        blocks = np.empty((ny, nx, ny, nx))
        for row_offset in range(-(ny - 1), ny):
            # Toeplitz block: entry (i_k, i_l) = table[i_k - i_l + nx - 1, row_offset + ny - 1].
            block = np.lib.stride_tricks.sliding_window_view(table[:, row_offset + ny - 1], nx)[:, ::-1]
            for row in range(max(0, row_offset), min(ny, ny + row_offset)):
                blocks[row, :, row - row_offset, :] = block
        source = blocks.reshape(nx * ny, nx * ny)
        table.flags.writeable = False
    else:
        table = None
        axes = np.tile([1.0, 0.0, 0.0], (mesh.n_panels, 1))
        source, _ = potential(mesh.centres, geometry, doublet=False, line_axes=axes, far_field_factor=far_field_factor)
    source.flags.writeable = False
    return FreeSurfaceInfluence(grid, source, grid.upstream_second_derivative(), far_field_factor, table)


@dataclass
class _Assembly:
    body: PanelMesh
    wake: PanelMesh | None
    gradient: SurfaceGradient
    rhs: FloatArray
    wake_columns: FloatArray  # (N, m)
    # potential at the free-surface points = fs_body @ mu + fs_sigma @ sigma + fs_wake @ mu_w + fs_known
    fs_body: FloatArray | None = None
    fs_wake: FloatArray | None = None
    fs_known: FloatArray | None = None


@dataclass
class _State:
    solution: FloatArray
    delta: FloatArray
    sensitivity: FloatArray  # X = -A^-1 W, (N, m)
    jacobian: FloatArray  # d(Cp_u - Cp_l)/d delta, (m, m)


def _strip_sum(columns: FloatArray, strip: NDArray[np.int64], n_strips: int) -> FloatArray:
    """Sum the columns of the wake panels of each strip: (rows, n_wake) -> (rows, n_strips)."""
    out = np.zeros((columns.shape[0], n_strips))
    for k in range(n_strips):
        out[:, k] = columns[:, strip == k].sum(axis=1)
    return out


class FlowSolver:
    """A prepared solver for one `FlowProblem`, holding its factorisation cache.

    Build it once per flow condition; call `solve` for the undeformed body (a cold solve: assembly and
    LU factorisation), then `solve(vertices)` for each deformed shape of the same topology (an FSI
    iteration): only the body's rows and columns are rebuilt and the system is solved by GMRES
    preconditioned with the first LU factorisation. The object is mutable (its cache); every
    `FlowResult` it returns is immutable.

    Parameters
    ----------
    problem
        The flow problem.
    free_surface_influence
        A precomputed `FreeSurfaceInfluence` of the problem's grid (optional; computed on first use).
    """

    def __init__(self, problem: FlowProblem, *, free_surface_influence: FreeSurfaceInfluence | None = None) -> None:
        self.problem = problem
        self.settings = problem.settings
        self._potential, self._velocity = kernel_functions(self.settings.kernels)
        self._influence = free_surface_influence
        if free_surface_influence is not None:
            grid = problem.free_surface_grid
            if grid is None or not (
                np.array_equal(grid.x_edges, free_surface_influence.grid.x_edges)
                and np.array_equal(grid.y_edges, free_surface_influence.grid.y_edges)
            ):
                raise InputError("free_surface_influence", "was computed for a different free-surface grid")
            if free_surface_influence.far_field_factor != self.settings.far_field_factor:
                raise InputError(
                    "free_surface_influence",
                    f"was computed with far_field_factor {free_surface_influence.far_field_factor:g}, the problem "
                    f"uses {self.settings.far_field_factor:g}",
                )
        self._matrix: FloatArray | None = None
        self._factorisation = None
        self._state: _State | None = None
        self._free_surface_filled = False
        self._free_surface_geometry: PanelGeometry | None = None
        self._free_surface_body: FloatArray | None = None  # (n_fs, n_body) buffer of every assembly
        # (speed, vertical, potential) terms of the free-surface rows once their constant block is filled
        # on a uniform grid: the iterative solves then apply that block by FFT (`_product`).
        self._free_surface_terms: tuple[float, float, float] | None = None
        # (W, upper, lower) when the matrix holds the body columns without the wake (`_assemble`).
        self._wake_update: tuple[FloatArray, NDArray[np.int64], NDArray[np.int64]] | None = None

    # --- public ---------------------------------------------------------------------------------

    @property
    def factorised(self) -> bool:
        """True once a factorisation is cached."""
        return self._factorisation is not None

    def solve(self, body_vertices: ArrayLike | None = None, *, refactorise: bool = False) -> FlowResult:
        """Solve on the problem's body, or on a deformed body given by its vertices (nv, 3), m, flow frame.

        The first call (or ``refactorise=True``) assembles and factorises; later calls with vertices
        re-use the cached factorisation as a GMRES preconditioner.
        """
        body = self.problem.body if body_vertices is None else self.problem.body.deformed(body_vertices)
        if self.problem.free_surface is not FreeSurfaceModel.NONE:
            check_below_free_surface(body)
        if refactorise or self._factorisation is None or self._state is None:
            return self._cold(body)
        return self._warm(body)

    # --- assembly -------------------------------------------------------------------------------

    @property
    def _n_body(self) -> int:
        return self.problem.body.n_panels

    @property
    def _n_free_surface(self) -> int:
        grid = self.problem.free_surface_grid
        return 0 if grid is None else grid.mesh.n_panels

    def _free_surface(self) -> FreeSurfaceInfluence:
        if self._influence is None:
            self._influence = free_surface_influence(
                self.problem.free_surface_grid, self.settings.kernels, self.settings.far_field_factor
            )
        return self._influence

    def _assemble(self, body: PanelMesh, *, wake_in_matrix: bool = True) -> _Assembly:
        """Fill the body rows and columns of the matrix (allocating it on the first call).

        The wake enters as mu_w = mu_upper - mu_lower: its columns W are added to the trailing-edge
        panels' columns (for the factorisation), or, with ``wake_in_matrix=False`` (iterative
        re-solves), kept aside and applied by `_product` as the rank-m update W (x_upper - x_lower),
        which spares a scattered update of 2 m full matrix columns.
        """
        problem, settings = self.problem, self.settings
        far = settings.far_field_factor
        potential = self._potential
        n_body, n_fs = body.n_panels, self._n_free_surface
        size = n_body + n_fs
        if self._matrix is None:
            self._matrix = np.empty((size, size))
        matrix = self._matrix
        speed = problem.condition.speed
        source_strength = -body.normals @ np.array([speed, 0.0, 0.0])
        geometry = PanelGeometry.from_mesh(body)
        gradient = surface_gradient(body)  # before the kernels: sparse work while BLAS threads still spin
        points = body.centres
        model = problem.free_surface
        image = {FreeSurfaceModel.RIGID_LID: 1.0, FreeSurfaceModel.ZERO_POTENTIAL: -1.0}.get(model, 0.0)
        mirrored = points * np.array([1.0, 1.0, -1.0])
        diagonal = np.diag_indices(n_body)

        # Body rows, body columns: doublets in the matrix (written in place), sources only through the
        # right-hand side.
        doublet = matrix[:n_body, :n_body]
        known, _ = potential(
            points,
            geometry,
            far_field_factor=far,
            source_weights=source_strength,
            scale=1.0 / FOUR_PI,
            out_doublet=doublet,
        )
        doublet_image = None
        if image:
            known_image, doublet_image = potential(
                mirrored, geometry, far_field_factor=far, source_weights=source_strength, scale=image / FOUR_PI
            )
            known += known_image
        rhs = np.zeros(size)
        rhs[:n_body] = known

        wake = None
        trailing = body.trailing_edge
        n_strips = 0 if trailing is None else trailing.n_strips
        wake_columns = np.zeros((size, n_strips))
        if trailing is not None:
            wake = wake_mesh(body, problem.wake_length, settings.wake_panels)
            wake_geometry = PanelGeometry.from_mesh(wake)
            strip = np.arange(wake.n_panels) % n_strips
            _, wake_doublet = potential(points, wake_geometry, source=False, far_field_factor=far, scale=1.0 / FOUR_PI)
            if image:
                _, wake_image = potential(
                    mirrored, wake_geometry, source=False, far_field_factor=far, scale=image / FOUR_PI
                )
                wake_doublet += wake_image
            wake_columns[:n_body] = _strip_sum(wake_doublet, strip, n_strips)

        assembly = _Assembly(body, wake, gradient, rhs, wake_columns)
        if model.has_panels:
            self._assemble_free_surface(body, geometry, source_strength, wake, assembly)

        # The diagonal of the body block after all the compiled kernels: its row sums call BLAS, whose
        # worker threads keep spinning for a while after a call and would slow a kernel that follows.
        if body.closed:
            # Gauss identity: the doublet solid angles of a closed surface sum to -2 pi at a point on it.
            # Imposing it through the diagonal removes the leak of slightly warped panels (whose
            # centroids lie off their two triangles) and the far-field error of the row sum.
            doublet[diagonal] = 0.0
            doublet[diagonal] = -0.5 - doublet @ np.ones(n_body)  # row sums (BLAS, in place)
        if doublet_image is not None:
            doublet += doublet_image
            del doublet_image
        doublet[diagonal] -= 0.5

        self._wake_update = None
        if n_strips:
            upper, lower = trailing.upper_panels, trailing.lower_panels
            if wake_in_matrix:
                matrix[:, upper] += wake_columns
                matrix[:, lower] -= wake_columns
            else:
                self._wake_update = (wake_columns, upper, lower)
        return assembly

    def _assemble_free_surface(self, body, geometry, source_strength, wake, assembly: _Assembly) -> None:
        problem, settings = self.problem, self.settings
        far = settings.far_field_factor
        potential, velocity = self._potential, self._velocity
        influence = self._free_surface()
        grid = influence.grid
        operator = influence.second_derivative
        matrix = self._matrix
        n_body, n_fs = body.n_panels, grid.mesh.n_panels
        speed, gravity = problem.condition.speed, problem.water.gravity
        # Row = speed_term * D phi + vertical_term * dphi/dz + potential_term * phi (NK: the condition / g).
        speed_term, vertical_term, potential_term = {
            FreeSurfaceModel.NEUMANN_KELVIN: (speed**2 / gravity, 1.0, 0.0),
            FreeSurfaceModel.RIGID_LID_PANELS: (0.0, 1.0, 0.0),
            FreeSurfaceModel.ZERO_POTENTIAL_PANELS: (0.0, 0.0, 1.0 / float(np.mean(np.diff(grid.x_edges)))),
        }[problem.free_surface]
        fs_points = grid.mesh.centres
        axes = np.tile([1.0, 0.0, 0.0], (n_fs, 1))
        up = np.tile([0.0, 0.0, 1.0], (n_fs, 1))
        if self._free_surface_geometry is None:
            self._free_surface_geometry = PanelGeometry.from_mesh(grid.mesh)
        fs_geometry = self._free_surface_geometry

        # Body rows: the free-surface sources' potential at the body points (written in place).
        potential(
            body.centres,
            fs_geometry,
            doublet=False,
            far_field_factor=far,
            scale=-1.0 / FOUR_PI,
            out_source=matrix[:n_body, n_body:],
        )

        # Free-surface rows, body columns: potential (line-consistent far field for the differences)
        # and vertical velocity of the body doublets; the body sources enter the right-hand side. The
        # potential block is kept (post-processing needs it) in a buffer re-used by every assembly.
        if self._free_surface_body is None:
            self._free_surface_body = np.empty((n_fs, n_body))
        body_doublet = self._free_surface_body
        rows = matrix[n_body:, :n_body]
        options = {"far_field_factor": far, "source_weights": source_strength, "scale": 1.0 / FOUR_PI}
        if settings.kernels is KernelBackend.NUMBA:  # the three steps below in one compiled pass
            from bem.kernels_numba import free_surface_rows

            known_potential, known_vertical = free_surface_rows(
                fs_points,
                axes,
                up,
                geometry,
                influence.stencil,
                (speed_term, vertical_term, potential_term),
                out_potential=body_doublet,
                out_rows=rows,
                **options,
            )
        else:
            known_potential, _ = potential(fs_points, geometry, line_axes=axes, out_doublet=body_doublet, **options)
            known_vertical, _ = velocity(fs_points, up, geometry, out_doublet=rows, **options)
            if vertical_term != 1.0:
                rows *= vertical_term
            if speed_term:
                influence.add_second_derivative(body_doublet, speed_term, rows, settings.kernels)
            if potential_term:
                rows += potential_term * body_doublet
        known_potential = -known_potential
        known_vertical = -known_vertical
        assembly.rhs[n_body:] = -(
            speed_term * (operator @ known_potential)
            + vertical_term * known_vertical
            + potential_term * known_potential
        )
        assembly.fs_body = body_doublet
        assembly.fs_known = known_potential

        if wake is not None:
            n_strips = body.trailing_edge.n_strips
            strip = np.arange(wake.n_panels) % n_strips
            wake_geometry = PanelGeometry.from_mesh(wake)
            _, wake_doublet = potential(
                fs_points, wake_geometry, source=False, line_axes=axes, far_field_factor=far, scale=1.0 / FOUR_PI
            )
            _, wake_vertical = velocity(
                fs_points, up, wake_geometry, source=False, far_field_factor=far, scale=1.0 / FOUR_PI
            )
            wake_potential = _strip_sum(wake_doublet, strip, n_strips)
            wake_rows = (
                speed_term * (operator @ wake_potential)
                + vertical_term * _strip_sum(wake_vertical, strip, n_strips)
                + potential_term * wake_potential
            )
            assembly.wake_columns[n_body:] = wake_rows
            assembly.fs_wake = wake_potential

        # Free-surface rows, free-surface columns: constant for the problem, filled once.
        if not self._free_surface_filled:
            block = matrix[n_body:, n_body:]
            sigma = influence.source_potential  # phi of a unit source = -S / 4 pi
            if speed_term:
                scratch = np.zeros((n_fs, n_fs))
                influence.add_second_derivative(sigma, -speed_term / FOUR_PI, scratch, settings.kernels)
                block[...] = scratch
                del scratch
            else:
                block[...] = 0.0
            if potential_term:
                block -= (potential_term / FOUR_PI) * sigma
            block[np.diag_indices(n_fs)] -= 0.5 * vertical_term
            self._free_surface_filled = True
            if influence.offset_table is not None:
                self._free_surface_terms = (speed_term, vertical_term, potential_term)

    # --- linear algebra ---------------------------------------------------------------------------

    def _factorise(self) -> None:
        import scipy.linalg

        if self.settings.precision is FactorisationPrecision.FLOAT32:
            self._factorisation = scipy.linalg.lu_factor(
                self._matrix.astype(np.float32), overwrite_a=True, check_finite=False
            )
        else:
            self._factorisation = scipy.linalg.lu_factor(self._matrix, check_finite=False)

    def _apply_factorisation(self, right: FloatArray) -> FloatArray:
        import scipy.linalg

        lu, pivots = self._factorisation
        return scipy.linalg.lu_solve((lu, pivots), right.astype(lu.dtype, copy=False), check_finite=False).astype(
            np.float64
        )

    def _direct_solve(self, right: FloatArray) -> FloatArray:
        """Solve with the current factorisation of the current matrix, refined to float64 accuracy."""
        solution = self._apply_factorisation(right)
        scale = np.maximum(np.linalg.norm(right, axis=0), 1e-300)
        tolerance = 1e-12 if self.settings.precision is FactorisationPrecision.FLOAT64 else 1e-11
        for _ in range(_REFINEMENT_STEPS):
            residual = right - self._matrix @ solution
            if np.all(np.linalg.norm(residual, axis=0) <= tolerance * scale):
                return solution
            solution += self._apply_factorisation(residual)
        residual = right - self._matrix @ solution
        relative = float(np.max(np.linalg.norm(residual, axis=0) / scale))
        if relative > 1e-6:
            raise ConvergenceError(
                f"iterative refinement of the LU solve stalled at a relative residual {relative:.3g}",
                [{"relative_residual": relative}],
            )
        return solution

    def _product(self, vector: FloatArray) -> FloatArray:
        """A @ vector (N,), reading the matrix blocks in place.

        On a uniform free-surface grid the constant free-surface block (U0^2/g D + d/dz) S / 4 pi is
        applied as D and an FFT convolution with S (`FreeSurfaceInfluence.source_product`): the same
        matrix to round-off, without reading its 37 % of the dense entries at every iteration.
        """
        result = self._matrix_product(vector)
        if self._wake_update is not None:
            columns, upper, lower = self._wake_update
            result += columns @ (vector[upper] - vector[lower])
        return result

    def _matrix_product(self, vector: FloatArray) -> FloatArray:
        matrix = self._matrix
        if self._free_surface_terms is None:
            return matrix @ vector
        speed_term, vertical_term, potential_term = self._free_surface_terms
        influence = self._free_surface()
        n_body = self._n_body
        free_part = vector[n_body:]
        result = np.empty_like(vector)
        result[:n_body] = matrix[:n_body] @ vector  # body rows: contiguous
        free_rows = result[n_body:]
        free_rows[...] = matrix[n_body:, :n_body] @ vector[:n_body]
        potential = influence.source_product(free_part)  # S sigma; phi = -S sigma / 4 pi
        if speed_term:
            free_rows -= (speed_term / FOUR_PI) * (influence.second_derivative @ potential)
        if potential_term:
            free_rows -= (potential_term / FOUR_PI) * potential
        free_rows -= (0.5 * vertical_term) * free_part
        return result

    def _gmres(self, right: FloatArray, start: FloatArray) -> tuple[FloatArray, int, bool]:
        """Solve A x = right by `_flexible_gmres` with the cached factorisation as preconditioner.

        Stops when ||right - A x|| <= ``gmres_tolerance`` ||right||. Returns the solution, the number
        of iterations and whether it converged within ``gmres_max_iterations``.
        """
        target = self.settings.gmres_tolerance * float(np.linalg.norm(right))
        return _flexible_gmres(
            self._product, self._apply_factorisation, right, start, target, self.settings.gmres_max_iterations
        )

    def _coupled_solve(self, assembly: _Assembly, solution: FloatArray, delta: FloatArray):
        """The system and the pressure-Kutta condition, linearised at the previous solution, by one GMRES.

        Unknowns (x, delta): A x + W delta = b and J_x (x - x0) = -jump(x0), where x0 is the previous
        solution on the new geometry and J_x the derivative of Cp_upper - Cp_lower at the trailing edge
        with respect to the doublets there (through the surface gradient). Preconditioner: the stale
        factorisation with the exact Schur complement of these rows, J_x X = d jump / d delta (X = the
        stale sensitivities of the cold solve): y = M^-1 r_1, delta = (J_x X)^-1 (r_2 - J_x y),
        x = y + X delta. With it the Kutta rows of the preconditioned operator are identity rows, so the
        coupled solve takes the iterations of the plain one and leaves only the (second-order)
        linearisation error to the quasi-Newton steps of `_warm`, which then need no new Krylov
        iterations for a small deformation.

        Returns x, delta, iterations, converged and J_x X (m, m).
        """
        import scipy.linalg

        sensitivity = self._state.sensitivity
        size, n_strips = len(solution), len(delta)
        body = assembly.body
        n_body = body.n_panels
        trailing = body.trailing_edge
        terms = self._trailing_edge_terms(assembly, solution, sensitivity)
        jump, jacobian = self._pressure_jump(terms, np.zeros(n_strips))
        (velocity_upper, _), (velocity_lower, _) = terms  # trailing-edge velocities at x0 (m, 3)
        rows_upper = assembly.gradient.rows(trailing.upper_panels)
        rows_lower = assembly.gradient.rows(trailing.lower_panels)
        factor = 2.0 / self.problem.condition.speed**2

        def kutta_rows(vector: FloatArray) -> FloatArray:  # J_x vector
            body_part = vector[:n_body]
            change_upper = (rows_upper @ body_part).reshape(-1, 3)
            change_lower = (rows_lower @ body_part).reshape(-1, 3)
            return factor * (
                np.einsum("ij,ij->i", velocity_lower, change_lower)
                - np.einsum("ij,ij->i", velocity_upper, change_upper)
            )

        schur = scipy.linalg.lu_factor(jacobian)
        wake = assembly.wake_columns

        def product(vector: FloatArray) -> FloatArray:
            result = np.empty(size + n_strips)
            result[:size] = self._product(vector[:size]) + wake @ vector[size:]
            result[size:] = kutta_rows(vector)
            return result

        def preconditioner(residual: FloatArray) -> FloatArray:
            result = np.empty(size + n_strips)
            inner = self._apply_factorisation(residual[:size])
            correction = scipy.linalg.lu_solve(schur, residual[size:] - kutta_rows(inner))
            result[:size] = inner + sensitivity @ correction
            result[size:] = correction
            return result

        right = np.concatenate([assembly.rhs, kutta_rows(solution) - jump])
        target = self.settings.gmres_tolerance * float(np.linalg.norm(assembly.rhs - wake @ delta))
        combined, iterations, converged = _flexible_gmres(
            product,
            preconditioner,
            right,
            np.concatenate([solution, delta]),
            target,
            self.settings.gmres_max_iterations,
        )
        return combined[:size], combined[size:], iterations, converged, jacobian

    # --- Kutta condition ------------------------------------------------------------------------

    def _trailing_edge_terms(self, assembly: _Assembly, solution: FloatArray, sensitivity: FloatArray):
        """Velocities at the upper/lower TE panels as a + B delta: a (m, 3), B (m, 3, m) for each side."""
        body = assembly.body
        trailing = body.trailing_edge
        n_body = body.n_panels
        free_stream = np.array([self.problem.condition.speed, 0.0, 0.0])
        terms = []
        for panels in (trailing.upper_panels, trailing.lower_panels):
            normals = body.normals[panels]
            base = free_stream[None, :] - (normals @ free_stream)[:, None] * normals
            rows = assembly.gradient.rows(panels)
            normal_derivative = -(normals @ free_stream)
            offset = base + (rows @ solution[:n_body]).reshape(-1, 3)
            offset += assembly.gradient.normal_rows(panels) * normal_derivative[:, None]
            slope = (rows @ sensitivity[:n_body]).reshape(len(panels), 3, -1)
            terms.append((offset, slope))
        return terms

    def _pressure_jump(self, terms, delta: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Cp_upper - Cp_lower (m,) at delta and its Jacobian (m, m)."""
        speed2 = self.problem.condition.speed**2
        (offset_u, slope_u), (offset_l, slope_l) = terms
        velocity_u = offset_u + slope_u @ delta
        velocity_l = offset_l + slope_l @ delta
        jump = (np.einsum("ij,ij->i", velocity_l, velocity_l) - np.einsum("ij,ij->i", velocity_u, velocity_u)) / speed2
        jacobian = (
            2.0 * (np.einsum("ij,ijk->ik", velocity_l, slope_l) - np.einsum("ij,ijk->ik", velocity_u, slope_u)) / speed2
        )
        return jump, jacobian

    def _pressure_kutta(self, assembly: _Assembly, base: FloatArray, sensitivity: FloatArray, delta: FloatArray):
        """Newton iterations on delta with x = base + sensitivity (delta - delta0); exact Jacobian."""
        settings = self.settings
        terms = self._trailing_edge_terms(assembly, base, sensitivity)
        start = delta.copy()
        history = []
        jump, jacobian = self._pressure_jump(terms, delta - start)
        history.append(float(np.max(np.abs(jump))))
        iterations = 0
        while settings.kutta is KuttaCondition.PRESSURE and history[-1] > settings.kutta_tolerance:
            if iterations >= settings.kutta_max_iterations:
                raise ConvergenceError(
                    f"pressure Kutta condition: max |Cp_upper - Cp_lower| = {history[-1]:.3g} after {iterations} "
                    f"iterations (tolerance {settings.kutta_tolerance:g})",
                    [{"iteration": i, "max_pressure_jump": value} for i, value in enumerate(history)],
                )
            delta = delta - np.linalg.solve(jacobian, jump)
            iterations += 1
            jump, jacobian = self._pressure_jump(terms, delta - start)
            history.append(float(np.max(np.abs(jump))))
        return delta, jacobian, iterations, history

    # --- solves ---------------------------------------------------------------------------------

    def _cold(self, body: PanelMesh) -> FlowResult:
        times: dict[str, float] = {}
        start = time.perf_counter()
        assembly = self._assemble(body)
        times["assembly"] = time.perf_counter() - start
        mark = time.perf_counter()
        self._factorise()
        times["factorisation"] = time.perf_counter() - mark
        mark = time.perf_counter()
        n_strips = assembly.wake_columns.shape[1]
        right = np.column_stack([assembly.rhs, -assembly.wake_columns])
        combined = self._direct_solve(right)
        base, sensitivity = combined[:, 0], combined[:, 1:]
        times["solve"] = time.perf_counter() - mark
        mark = time.perf_counter()
        delta = np.zeros(n_strips)
        iterations, history = 0, []
        jacobian = np.zeros((n_strips, n_strips))
        if n_strips:
            delta, jacobian, iterations, history = self._pressure_kutta(assembly, base, sensitivity, delta)
        solution = base + sensitivity @ delta
        times["kutta"] = time.perf_counter() - mark
        self._state = _State(solution, delta, sensitivity, jacobian)
        return self._finish(assembly, solution, delta, times, start, True, iterations, history, 0)

    def _warm(self, body: PanelMesh) -> FlowResult:
        settings = self.settings
        state = self._state
        times: dict[str, float] = {}
        start = time.perf_counter()
        assembly = self._assemble(body, wake_in_matrix=False)
        times["assembly"] = time.perf_counter() - start
        times["factorisation"] = 0.0
        mark = time.perf_counter()
        delta = state.delta.copy()
        solution = state.solution.copy()
        n_strips = len(delta)
        kutta_iterations, history = 0, []
        kutta_time = 0.0
        if n_strips and settings.kutta is KuttaCondition.PRESSURE:
            solution, delta, gmres_iterations, converged, jacobian = self._coupled_solve(assembly, solution, delta)
        else:
            jacobian = state.jacobian
            solution, gmres_iterations, converged = self._gmres(assembly.rhs - assembly.wake_columns @ delta, solution)
        while converged and n_strips:
            tick = time.perf_counter()
            terms = self._trailing_edge_terms(assembly, solution, np.zeros((len(solution), n_strips)))
            jump, _ = self._pressure_jump(terms, np.zeros(n_strips))
            history.append(float(np.max(np.abs(jump))))
            kutta_time += time.perf_counter() - tick
            if settings.kutta is KuttaCondition.LINEAR or history[-1] <= settings.kutta_tolerance:
                break
            if kutta_iterations >= settings.kutta_max_iterations:
                raise ConvergenceError(
                    f"pressure Kutta condition (re-solve): max |Cp_upper - Cp_lower| = {history[-1]:.3g} after "
                    f"{kutta_iterations} iterations (tolerance {settings.kutta_tolerance:g})",
                    [{"iteration": i, "max_pressure_jump": value} for i, value in enumerate(history)],
                )
            step = -np.linalg.solve(jacobian, jump)  # stale sensitivities: quasi-Newton
            delta = delta + step
            solution = solution + state.sensitivity @ step  # predictor for GMRES
            kutta_iterations += 1
            solution, count, converged = self._gmres(assembly.rhs - assembly.wake_columns @ delta, solution)
            gmres_iterations += count
        if not converged:  # the stale factorisation no longer helps: factorise afresh
            return self._cold(body)
        times["solve"] = time.perf_counter() - mark - kutta_time
        times["kutta"] = kutta_time
        self._state = _State(solution, delta, state.sensitivity, state.jacobian)
        return self._finish(assembly, solution, delta, times, start, False, kutta_iterations, history, gmres_iterations)

    def _finish(self, assembly, solution, delta, times, start, factorised, iterations, history, gmres_iterations):
        mark = time.perf_counter()
        body = assembly.body
        n_body = body.n_panels
        doublet = solution[:n_body]
        trailing = body.trailing_edge
        if trailing is not None:
            wake_doublet = doublet[trailing.upper_panels] - doublet[trailing.lower_panels] + delta
        else:
            wake_doublet = np.zeros(0)
        sigma = solution[n_body:]
        if self.problem.free_surface.has_panels:
            fs_potential = (
                assembly.fs_body @ doublet - self._free_surface().source_product(sigma) / FOUR_PI + assembly.fs_known
            )
            if assembly.fs_wake is not None:
                fs_potential = fs_potential + assembly.fs_wake @ wake_doublet
        else:
            fs_potential = np.zeros(0)
        residual = history[-1] if history else 0.0
        times["post"] = time.perf_counter() - mark
        times["total"] = time.perf_counter() - start
        info = SolveInfo(
            factorised=factorised,
            matrix_size=len(solution),
            kutta_iterations=iterations,
            kutta_residual=residual,
            gmres_iterations=gmres_iterations,
            time_s=times,
            kutta_history=tuple(history),
        )
        return assemble_result(
            self.problem, body, assembly.wake, doublet, wake_doublet, assembly.gradient, sigma, fs_potential, info
        )


def _flexible_gmres(product, preconditioner, right, start, target, limit):
    """Restarted flexible GMRES (Saad 1993) with right preconditioning: (solution, iterations, converged).

    Minimises the true residual ||right - A x|| over x = start + Z y, where Z holds the preconditioned
    Arnoldi vectors. Keeping Z (instead of applying the preconditioner once more to V y) keeps the
    iterate consistent with the Arnoldi relation A Z = V H although a float32 factorisation is not an
    exactly linear map, so the least-squares residual is the float64 residual: one iteration costs one
    product and one preconditioner application, and no product is spent on checking. Stops when the
    residual is at most ``target``; the true residual is recomputed at each restart.
    """
    size = len(right)
    solution = np.array(start, dtype=np.float64)
    residual = right - product(solution)
    norm = float(np.linalg.norm(residual))
    iterations = 0
    while norm > target and iterations < limit:
        steps = min(_GMRES_RESTART, limit - iterations)
        basis = np.empty((steps + 1, size))
        preconditioned = np.empty((steps, size))
        hessenberg = np.zeros((steps + 1, steps))
        basis[0] = residual / norm
        estimate = norm
        for k in range(steps):
            preconditioned[k] = preconditioner(basis[k])
            vector = product(preconditioned[k])
            for _ in range(2):  # classical Gram-Schmidt, repeated once (CGS2)
                projection = basis[: k + 1] @ vector
                vector -= projection @ basis[: k + 1]
                hessenberg[: k + 1, k] += projection
            hessenberg[k + 1, k] = np.linalg.norm(vector)
            iterations += 1
            first = np.zeros(k + 2)
            first[0] = norm
            small = hessenberg[: k + 2, : k + 1]
            coefficients = np.linalg.lstsq(small, first, rcond=None)[0]
            estimate = float(np.linalg.norm(first - small @ coefficients))
            if estimate <= target or hessenberg[k + 1, k] <= 1e-14 * abs(hessenberg[k, k]):
                break
            basis[k + 1] = vector / hessenberg[k + 1, k]
        solution += coefficients @ preconditioned[: k + 1]
        if estimate <= target:
            return solution, iterations, True
        residual = right - product(solution)
        norm = float(np.linalg.norm(residual))
    return solution, iterations, norm <= target


def estimate_flow_problem(
    case,
    free_surface: FreeSurfaceModel | None = None,
    settings: BemSettings = BemSettings(),
    free_surface_settings: FreeSurfaceSettings = FreeSurfaceSettings(),
) -> SizeEstimate:
    """Panels, unknowns and peak memory of a `FlowSolver` on the case's meshes, estimated before meshing.

    The unknowns are the foil's doublets (``chordwise_panels`` x ``spanwise_panels`` side panels and
    two caps of ``chordwise_panels / 2``, `bem.meshes.foil_panel_mesh`) and the free-surface sources
    (``streamwise_panels`` x ``spanwise_panels`` of ``[mesh.free_surface]`` for the models with panels);
    the wake is not an unknown. The solver holds N x N dense arrays: the matrix (float64) and, while
    LAPACK factorises it, its LU: a float32 copy and the Fortran-ordered float32 copy ``getrf`` works
    on (one float64 copy for float64 precision), 16 N^2 bytes in all (the image models' mirrored
    doublet block, 8 n_body^2, exists only during the assembly, before the LU). Besides these: the
    free-surface panels' influence on themselves (8 n_fs^2) and on the foil's rows (8 n_fs n_body),
    and the wake columns (8 N n_strips, twice).

    Calibrated with ``foilfsi flow`` (peak resident memory above the interpreter's 189 MiB): Neumann-
    Kelvin with N = 6,420, 8,920 and 13,920 gives 839, 1,507 and 3,411 MiB against 821, 1,481 and
    3,372 MiB estimated; the rigid lid with N = 10,000 gives 1,545 against 1,526 MiB.

    Parameters
    ----------
    case
        A `hydrofoil.Case`.
    free_surface
        Overrides the settings' free-surface model.
    settings, free_surface_settings
        The foil's panels (``[mesh.bem]``) and the free-surface grid (``[mesh.free_surface]``).
    """
    model = settings.free_surface if free_surface is None else free_surface
    chordwise, spanwise = settings.chordwise_panels, settings.spanwise_panels
    n_body = chordwise * spanwise + chordwise  # side panels and two caps of chordwise / 2
    surface = free_surface_settings
    n_fs = surface.streamwise_panels * surface.spanwise_panels if model.has_panels else 0
    size = n_body + n_fs
    memory = 8.0 * (2 * size**2 + n_fs**2 + n_fs * n_body + 2 * size * spanwise)
    fields = []
    if n_body >= 0.25 * size:
        fields.append("mesh.bem")
    if n_fs >= 0.25 * size:
        fields.append("mesh.free_surface")
    parts = f"{n_body:,} foil panels ({chordwise} x {spanwise} and the tip caps)"
    if n_fs:
        parts += f" + {n_fs:,} free-surface panels"
    return SizeEstimate(
        model="the panel system",
        fields=tuple(fields),
        size=f"{size:,} unknowns ({parts}): a dense {size:,} x {size:,} matrix and its LU factorisation",
        memory_bytes=memory,
        advice="use fewer panels (mesh.bem.chordwise_panels, spanwise_panels; mesh.free_surface)",
    )


def prepare(problem: FlowProblem, **options) -> FlowSolver:
    """A `FlowSolver` for a problem (nothing is computed until its first `FlowSolver.solve`)."""
    return FlowSolver(problem, **options)


def solve(problem: FlowProblem, **options) -> FlowResult:
    """Solve a flow problem once (assembly, factorisation, Kutta condition)."""
    return FlowSolver(problem, **options).solve()
