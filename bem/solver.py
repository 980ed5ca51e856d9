"""The Morino panel solver: the orchestration of assembly, factorization, Kutta condition and re-solves.

Formulation (Morino and Kuo 1974; Katz and Plotkin 2001 §13; docs/formulations.md). The perturbation
potential is represented by source (sigma = dphi/dn = -U0 . n) and doublet (mu = phi) panels on the
body, doublet panels on the wake and, with the Neumann-Kelvin model, Rankine source panels on z = 0.
Unknowns are mu on the body and the free-surface source densities. The modules, as capytaine splits
its `BEMSolver` from its `MatrixEngine`:

* `bem.assembly`: the equations' rows and columns (body block, wake columns, free-surface rows and the
  constant free-surface block), written in place into the matrix this solver holds;
* `bem.kutta`: the Kutta condition mu_w = mu_upper - mu_lower + delta_k: the linear Morino jump
  (delta = 0) and the pressure-equality correction (Newton iterations on Cp_upper = Cp_lower using
  x(delta) = x_0 + X delta with X = -A^-1 W: one solve with many right-hand sides, so the iterations
  need no further factorization);
* `bem.krylov`: the LU factorization and its refinement, and flexible GMRES with the stale LU (and the
  Schur complement of the linearised Kutta rows) as preconditioner.

Re-solves. `FlowSolver` holds the assembled matrix, its LU factorization, the constant free-surface
block and the Kutta sensitivities. `FlowSolver.solve` with new body vertices rebuilds only the rows and
columns that involve the body (written in place into the matrix by the compiled kernels; the wake
columns are kept aside as a rank-m update), then solves by flexible GMRES preconditioned with the
*stale* LU (a small shape change leaves it an excellent preconditioner, see benchmarks.bem). The pressure Kutta
condition, linearised at the previous solution, is solved in the same Krylov iteration (its Schur
complement J_x X uses the stale sensitivities X), and what remains of it, second order in the shape
change, by quasi-Newton steps. The products apply the constant free-surface block by FFT. When GMRES
does not converge within the settings' limit the matrix is factorized afresh. Results are immutable
`FlowResult` records; the solver object is the only mutable thing (its cache).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from bem.assembly import (
    Assembly,
    FreeSurfaceBlock,
    FreeSurfaceInfluence,
    FreeSurfacePotential,
    Kernels,
    body_block,
    close_body_block,
    free_surface_body_rows,
    free_surface_influence,
    free_surface_source_columns,
    free_surface_terms,
    free_surface_wake_rows,
    image_sign,
    kernel_functions,
    source_strengths,
    wake_columns,
)
from bem.gradient import surface_gradient
from bem.kernels import PanelGeometry
from bem.krylov import (
    BorderedSystem,
    KrylovSolution,
    LuFactorization,
    factorize,
    flexible_gmres,
    refined_solve,
)
from bem.kutta import (
    KuttaRows,
    KuttaSolution,
    QuasiNewtonSolution,
    WakeUpdate,
    impose_morino_jump,
    pressure_jump,
    pressure_jump_at,
    quasi_newton_kutta,
    solve_pressure_kutta,
    trailing_edge_velocities,
    wake_doublets,
)
from bem.mesh import FreeSurfaceGrid, PanelMesh, TrailingEdge, wake_mesh
from bem.problem import FlowProblem, check_below_free_surface
from bem.results import FlowResult, SolveInfo, assemble_result
from bem.settings import BemSettings, FactorizationPrecision, FreeSurfaceModel, FreeSurfaceSettings, KuttaCondition
from foiltools.arrays import FloatArray
from foiltools.errors import InputError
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


@dataclass
class _State:
    solution: FloatArray
    delta: FloatArray
    sensitivity: FloatArray  # X = -A^-1 W, (N, m)
    jacobian: FloatArray  # d(Cp_u - Cp_l)/d delta, (m, m)


@dataclass(frozen=True)
class _Solved:
    """What a cold or a warm solve hands to `FlowSolver._finish`.

    Attributes
    ----------
    assembly
        The system solved.
    solution : (N,)
        Body doublets, then free-surface sources.
    delta : (m,)
        Kutta corrections of the wake strips.
    factorized
        True when this solve factorized the matrix.
    kutta_iterations, kutta_history
        Kutta iterations and the max trailing-edge pressure jump along them.
    gmres_iterations
        Krylov iterations (0 for a direct solve).
    """

    assembly: Assembly
    solution: FloatArray
    delta: FloatArray
    factorized: bool
    kutta_iterations: int
    kutta_history: tuple[float, ...]
    gmres_iterations: int


def _check_influence(problem: FlowProblem, influence: FreeSurfaceInfluence) -> None:
    """Refuse a precomputed free-surface influence of another grid or far-field setting."""
    grid = problem.free_surface_grid
    if grid is None or not (
        np.array_equal(grid.x_edges, influence.grid.x_edges) and np.array_equal(grid.y_edges, influence.grid.y_edges)
    ):
        raise InputError("free_surface_influence", "was computed for a different free-surface grid")
    if influence.far_field_factor != problem.settings.far_field_factor:
        raise InputError(
            "free_surface_influence",
            f"was computed with far_field_factor {influence.far_field_factor:g}, the problem "
            f"uses {problem.settings.far_field_factor:g}",
        )


class FlowSolver:
    """A prepared solver for one `FlowProblem`, holding its factorization cache.

    Build it once per flow condition; call `solve` for the undeformed body (a cold solve: assembly and
    LU factorization), then `solve(vertices)` for each deformed shape of the same topology (an FSI
    iteration): only the body's rows and columns are rebuilt and the system is solved by GMRES
    preconditioned with the first LU factorization. The object is mutable (its cache); every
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
        self._kernels = Kernels.of(self.settings.kernels, self.settings.far_field_factor)
        if free_surface_influence is not None:
            _check_influence(problem, free_surface_influence)
        self._influence = free_surface_influence
        self._matrix: FloatArray | None = None
        self._factorization: LuFactorization | None = None
        self._state: _State | None = None
        self._free_surface_geometry: PanelGeometry | None = None
        self._free_surface_body: FloatArray | None = None  # (n_fs, n_body) buffer of every assembly
        self._free_surface_filled = False
        # The constant free-surface block once it is filled on a uniform grid: the iterative solves then
        # apply it by FFT (`_product`).
        self._free_surface_block: FreeSurfaceBlock | None = None
        # The wake columns when the matrix holds the body columns without them (`_assemble`).
        self._wake_update: WakeUpdate | None = None

    # --- public ---------------------------------------------------------------------------------

    @property
    def factorized(self) -> bool:
        """True once a factorization is cached."""
        return self._factorization is not None

    def solve(self, body_vertices: ArrayLike | None = None, *, refactorize: bool = False) -> FlowResult:
        """Solve on the problem's body, or on a deformed body given by its vertices (nv, 3), m, flow frame.

        The first call (or ``refactorize=True``) assembles and factorizes; later calls with vertices
        re-use the cached factorization as a GMRES preconditioner.
        """
        body = self.problem.body if body_vertices is None else self.problem.body.deformed(body_vertices)
        if self.problem.free_surface is not FreeSurfaceModel.NONE:
            check_below_free_surface(body)
        if refactorize or self._factorization is None or self._state is None:
            return self._cold(body)
        return self._warm(body, self._factorization, self._state)

    # --- assembly -------------------------------------------------------------------------------

    @property
    def _n_free_surface(self) -> int:
        grid = self.problem.free_surface_grid
        return 0 if grid is None else grid.mesh.n_panels

    def _free_surface(self, grid: FreeSurfaceGrid) -> FreeSurfaceInfluence:
        """The influence of the problem's free-surface grid, computed on first use (or the one given)."""
        if self._influence is None:
            self._influence = free_surface_influence(grid, self.settings.kernels, self.settings.far_field_factor)
        return self._influence

    def _system_matrix(self) -> FloatArray:
        """The matrix (N, N) every assembly writes into, allocated on the first one."""
        if self._matrix is None:
            size = self.problem.body.n_panels + self._n_free_surface
            self._matrix = np.empty((size, size))
        return self._matrix

    def _assemble(self, body: PanelMesh, *, wake_in_matrix: bool = True) -> Assembly:
        """Fill the body rows and columns of the matrix (allocating it on the first call).

        The wake enters as mu_w = mu_upper - mu_lower: its columns W are added to the trailing-edge
        panels' columns (for the factorization), or, with ``wake_in_matrix=False`` (iterative
        re-solves), kept aside and applied by `_product` as the rank-m update W (x_upper - x_lower),
        which spares a scattered update of 2 m full matrix columns.
        """
        problem, kernels, matrix = self.problem, self._kernels, self._system_matrix()
        n_body = body.n_panels
        size = len(matrix)
        source_strength = source_strengths(body, problem.condition.speed)
        geometry = PanelGeometry.from_mesh(body)
        gradient = surface_gradient(body)  # before the kernels: sparse work while BLAS threads still spin
        image = image_sign(problem.free_surface)
        doublet = matrix[:n_body, :n_body]
        rhs = np.zeros(size)
        rhs[:n_body], doublet_image = body_block(kernels, body, geometry, source_strength, image, out=doublet)
        trailing = body.trailing_edge
        n_strips = 0 if trailing is None else trailing.n_strips
        wake = None if trailing is None else wake_mesh(body, problem.wake_length, self.settings.wake_panels)
        columns = np.zeros((size, n_strips))
        if wake is not None:
            columns[:n_body] = wake_columns(kernels, body.centers, wake, n_strips, image)
        free_surface = None
        if problem.free_surface_grid is not None:  # the models with free-surface panels (FlowProblem)
            free_surface = self._assemble_free_surface(
                body, problem.free_surface_grid, geometry, source_strength, wake, rhs, columns
            )
        # The diagonal of the body block after all the compiled kernels: its row sums call BLAS, whose
        # worker threads keep spinning for a while after a call and would slow a kernel that follows.
        close_body_block(doublet, body.closed, doublet_image)
        del doublet_image
        self._wake_update = None
        if trailing is not None and wake_in_matrix:
            impose_morino_jump(matrix, columns, trailing)
        elif trailing is not None:
            self._wake_update = WakeUpdate(columns, trailing.upper_panels, trailing.lower_panels)
        return Assembly(body, wake, gradient, rhs, columns, free_surface)

    def _assemble_free_surface(
        self,
        body: PanelMesh,
        grid: FreeSurfaceGrid,
        geometry: PanelGeometry,
        source_strength: FloatArray,
        wake: PanelMesh | None,
        rhs: FloatArray,
        columns: FloatArray,
    ) -> FreeSurfacePotential:
        """Fill the free-surface panels' rows and columns (their constant block once), rhs and wake rows.

        ``rhs`` (N,) and ``columns`` (N, m), the wake columns, receive their free-surface rows.
        """
        problem, kernels, influence = self.problem, self._kernels, self._free_surface(grid)
        matrix, n_body = self._system_matrix(), body.n_panels
        terms = free_surface_terms(problem.free_surface, problem.condition.speed, problem.water.gravity, influence.grid)
        if self._free_surface_geometry is None:
            self._free_surface_geometry = PanelGeometry.from_mesh(influence.grid.mesh)
        free_surface_source_columns(kernels, body.centers, self._free_surface_geometry, out=matrix[:n_body, n_body:])
        if self._free_surface_body is None:
            self._free_surface_body = np.empty((influence.grid.mesh.n_panels, n_body))
        rhs[n_body:], known = free_surface_body_rows(
            kernels, influence, terms, geometry, source_strength, self._free_surface_body, matrix[n_body:, :n_body]
        )
        wake_potential = None
        if wake is not None:
            columns[n_body:], wake_potential = free_surface_wake_rows(kernels, influence, terms, wake, columns.shape[1])
        if not self._free_surface_filled:
            block = FreeSurfaceBlock(influence, terms)
            block.fill(matrix[n_body:, n_body:], kernels.backend)
            self._free_surface_filled = True
            if influence.offset_table is not None:
                self._free_surface_block = block
        return FreeSurfacePotential(self._free_surface_body, known, wake_potential, influence)

    # --- linear algebra ---------------------------------------------------------------------------

    def _product(self, vector: FloatArray) -> FloatArray:
        """A @ vector (N,), reading the matrix blocks in place.

        On a uniform free-surface grid the constant free-surface block is applied by FFT
        (`FreeSurfaceBlock.add_product`); the wake columns kept out of the matrix as a rank-m update.
        """
        matrix = self._system_matrix()
        if self._free_surface_block is None:
            result = matrix @ vector
        else:
            n_body = self.problem.body.n_panels
            result = np.empty_like(vector)
            result[:n_body] = matrix[:n_body] @ vector  # body rows: contiguous
            free_rows = result[n_body:]
            free_rows[...] = matrix[n_body:, :n_body] @ vector[:n_body]
            self._free_surface_block.add_product(vector[n_body:], free_rows)
        if self._wake_update is not None:
            result += self._wake_update.product(vector)
        return result

    def _gmres(self, factorization: LuFactorization, right: FloatArray, start: FloatArray) -> KrylovSolution:
        """Solve A x = right by `flexible_gmres` with the cached factorization as preconditioner.

        Stops when ||right - A x|| <= ``gmres_tolerance`` ||right|| or after ``gmres_max_iterations``.
        """
        target = self.settings.gmres_tolerance * float(np.linalg.norm(right))
        return flexible_gmres(
            self._product, factorization.solve, right, start, target, self.settings.gmres_max_iterations
        )

    def _coupled_solve(
        self,
        assembly: Assembly,
        trailing: TrailingEdge,
        factorization: LuFactorization,
        sensitivity: FloatArray,
        solution: FloatArray,
        delta: FloatArray,
    ) -> tuple[KrylovSolution, FloatArray, FloatArray]:
        """The system and the pressure-Kutta condition, linearised at the previous solution, by one GMRES.

        Unknowns (x, delta): A x + W delta = b and J_x (x - x0) = -jump(x0), where x0 is the previous
        solution on the new geometry and J_x the derivative of Cp_upper - Cp_lower at the trailing edge
        with respect to the doublets there (`KuttaRows`). Preconditioner (`BorderedSystem`): the stale
        factorization with the exact Schur complement of these rows, J_x X = d jump / d delta (X = the
        stale sensitivities of the cold solve). With it the Kutta rows of the preconditioned operator
        are identity rows, so the coupled solve takes the iterations of the plain one and leaves only
        the (second-order) linearisation error to the quasi-Newton steps of `_warm`, which then need no
        new Krylov iterations for a small deformation.

        Returns the solution of x (with its iterations and convergence), delta and J_x X (m, m).
        """
        size, n_strips = len(solution), len(delta)
        body, speed = assembly.body, self.problem.condition.speed
        velocities = trailing_edge_velocities(body, assembly.gradient, speed, solution, sensitivity)
        jump, jacobian = pressure_jump(velocities, np.zeros(n_strips), speed)
        kutta_rows = KuttaRows.at(velocities, assembly.gradient, trailing, speed)
        system = BorderedSystem.with_schur_complement(
            self._product, factorization.solve, assembly.wake_columns, kutta_rows, sensitivity, jacobian
        )
        right = np.concatenate([assembly.rhs, kutta_rows(solution) - jump])
        target = self.settings.gmres_tolerance * float(np.linalg.norm(assembly.rhs - assembly.wake_columns @ delta))
        combined = flexible_gmres(
            system.apply,
            system.precondition,
            right,
            np.concatenate([solution, delta]),
            target,
            self.settings.gmres_max_iterations,
        )
        first = KrylovSolution(combined.solution[:size], combined.iterations, combined.converged)
        return first, combined.solution[size:], jacobian

    # --- solves ---------------------------------------------------------------------------------

    def _cold(self, body: PanelMesh) -> FlowResult:
        """Assemble, factorize, solve for the right-hand side and the wake columns, then the Kutta condition."""
        settings, speed = self.settings, self.problem.condition.speed
        times: dict[str, float] = {}
        start = time.perf_counter()
        assembly = self._assemble(body)
        times["assembly"] = time.perf_counter() - start
        mark = time.perf_counter()
        matrix = self._system_matrix()
        self._factorization = factorization = factorize(matrix, settings.precision)
        times["factorisation"] = time.perf_counter() - mark
        mark = time.perf_counter()
        n_strips = assembly.wake_columns.shape[1]
        right = np.column_stack([assembly.rhs, -assembly.wake_columns])
        combined = refined_solve(matrix, factorization, right, settings.precision)
        base, sensitivity = combined[:, 0], combined[:, 1:]
        times["solve"] = time.perf_counter() - mark
        mark = time.perf_counter()
        kutta = KuttaSolution(np.zeros(n_strips), np.zeros((n_strips, n_strips)), 0, ())
        if n_strips:
            velocities = trailing_edge_velocities(body, assembly.gradient, speed, base, sensitivity)
            kutta = solve_pressure_kutta(velocities, kutta.delta, speed, settings)
        solution = base + sensitivity @ kutta.delta
        times["kutta"] = time.perf_counter() - mark
        self._state = _State(solution, kutta.delta, sensitivity, kutta.jacobian)
        solved = _Solved(assembly, solution, kutta.delta, True, kutta.iterations, kutta.history, 0)
        return self._finish(solved, times, start)

    def _warm(self, body: PanelMesh, factorization: LuFactorization, state: _State) -> FlowResult:
        """Re-assemble the body's rows and columns and solve by GMRES with the stale LU (then Kutta steps).

        ``factorization`` and ``state`` are those of the last solve (the cold one's LU and sensitivities).
        """
        settings, speed = self.settings, self.problem.condition.speed
        times: dict[str, float] = {}
        start = time.perf_counter()
        assembly = self._assemble(body, wake_in_matrix=False)
        times["assembly"] = time.perf_counter() - start
        times["factorisation"] = 0.0
        mark = time.perf_counter()
        trailing = body.trailing_edge  # a lifting body: its wake strips carry the Kutta corrections delta
        if trailing is not None and settings.kutta is KuttaCondition.PRESSURE:
            first, delta, jacobian = self._coupled_solve(
                assembly, trailing, factorization, state.sensitivity, state.solution.copy(), state.delta.copy()
            )
        else:
            delta, jacobian = state.delta.copy(), state.jacobian
            first = self._gmres(factorization, assembly.rhs - assembly.wake_columns @ delta, state.solution.copy())
        kutta = QuasiNewtonSolution.without_steps(first, delta)
        if trailing is not None:
            kutta = quasi_newton_kutta(
                lambda x: pressure_jump_at(body, assembly.gradient, speed, x),
                lambda corrections, guess: self._gmres(
                    factorization, assembly.rhs - assembly.wake_columns @ corrections, guess
                ),
                jacobian,
                state.sensitivity,
                first,
                delta,
                settings,
            )
        if not kutta.converged:  # the stale factorization no longer helps: factorize afresh
            return self._cold(body)
        times["solve"] = time.perf_counter() - mark - kutta.time_s
        times["kutta"] = kutta.time_s
        self._state = _State(kutta.solution, kutta.delta, state.sensitivity, state.jacobian)
        gmres_iterations = first.iterations + kutta.gmres_iterations
        solved = _Solved(
            assembly, kutta.solution, kutta.delta, False, kutta.iterations, kutta.history, gmres_iterations
        )
        return self._finish(solved, times, start)

    def _finish(self, solved: _Solved, times: dict[str, float], start: float) -> FlowResult:
        """The `FlowResult` of a solution; ``times`` (the phases so far, s) and ``start`` (perf_counter)."""
        mark = time.perf_counter()
        assembly = solved.assembly
        body = assembly.body
        n_body = body.n_panels
        doublet = solved.solution[:n_body]
        trailing = body.trailing_edge
        wake_doublet = np.zeros(0) if trailing is None else wake_doublets(doublet, trailing, solved.delta)
        sigma = solved.solution[n_body:]
        if assembly.free_surface is not None:
            fs_potential = assembly.free_surface.evaluate(doublet, sigma, wake_doublet)
        else:
            fs_potential = np.zeros(0)
        history = solved.kutta_history
        times["post"] = time.perf_counter() - mark
        times["total"] = time.perf_counter() - start
        info = SolveInfo(
            factorized=solved.factorized,
            matrix_size=len(solved.solution),
            kutta_iterations=solved.kutta_iterations,
            kutta_residual=history[-1] if history else 0.0,
            gmres_iterations=solved.gmres_iterations,
            time_s=times,
            kutta_history=tuple(history),
        )
        return assemble_result(
            self.problem, body, assembly.wake, doublet, wake_doublet, assembly.gradient, sigma, fs_potential, info
        )


def estimate_flow_problem(
    case,
    free_surface: FreeSurfaceModel | None = None,
    settings: BemSettings = BemSettings(),
    free_surface_settings: FreeSurfaceSettings = FreeSurfaceSettings(),
) -> SizeEstimate:
    """Panels, unknowns and peak memory of a `FlowSolver` on the case's meshes, estimated before meshing.

    The unknowns are the foil's doublets (``chordwise_panels`` x ``spanwise_panels`` side panels and
    two caps of ``chordwise_panels / 2``, `bem.mesh.foil_panel_mesh`) and the free-surface sources
    (``streamwise_panels`` x ``spanwise_panels`` of ``[mesh.free_surface]`` for the models with panels);
    the wake is not an unknown. The solver holds N x N dense arrays: the matrix (float64) and, while
    LAPACK factorizes it, its LU: 4 N^2 bytes for float32 precision (one float32 copy in the Fortran
    order ``getrf`` factorizes in place, `bem.krylov.factorize`), 8 N^2 for float64 (the LAPACK
    wrapper's Fortran-ordered copy). The image models' mirrored doublet block, 8 n_body^2, exists only
    during the assembly, before the LU: their peak is the larger of the two. Besides these: the
    free-surface panels' influence on themselves (8 n_fs^2) and on the foil's rows (8 n_fs n_body),
    and the wake columns (8 N n_strips, twice).

    Calibrated with ``foilfsi flow`` (peak resident memory above the interpreter's 189 MiB, float32
    LU): Neumann-Kelvin with N = 6,420, 8,920 and 13,920 (100, 200 and 400 chordwise panels) gives 702,
    1,230 and 2,712 MiB against 666, 1,181 and 2,639 MiB estimated (3 to 5 % above: allocator and
    interpreter overheads not modelled); the rigid lid with N = 10,000 gives 1,540 against 1,530 MiB
    (the assembly's peak).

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
    lu_bytes = 4.0 if settings.precision is FactorizationPrecision.FLOAT32 else 8.0
    images = model in (FreeSurfaceModel.RIGID_LID, FreeSurfaceModel.ZERO_POTENTIAL)
    factorization_or_images = max(lu_bytes * size**2, 8.0 * n_body**2 if images else 0.0)
    memory = 8.0 * size**2 + factorization_or_images + 8.0 * (n_fs**2 + n_fs * n_body + 2 * size * spanwise)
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
        size=f"{size:,} unknowns ({parts}): a dense {size:,} x {size:,} matrix and its LU factorization",
        memory_bytes=memory,
        advice="use fewer panels (mesh.bem.chordwise_panels, spanwise_panels; mesh.free_surface)",
    )


def prepare(problem: FlowProblem, **options) -> FlowSolver:
    """A `FlowSolver` for a problem (nothing is computed until its first `FlowSolver.solve`)."""
    return FlowSolver(problem, **options)


def solve(problem: FlowProblem, **options) -> FlowResult:
    """Solve a flow problem once (assembly, factorization, Kutta condition)."""
    return FlowSolver(problem, **options).solve()
