"""The linear algebra of the panel system: LU factorization, refinement and flexible GMRES.

A cold solve factorizes the dense matrix A (float32 by default, `FactorizationPrecision`) and refines
the LU solution to float64 accuracy (`refined_solve`: iterative refinement, N. J. Higham, *Accuracy
and Stability of Numerical Algorithms*, 2nd ed., SIAM, 2002, ch. 12). A re-solve after a deformation
keeps the *stale* LU of the first shape as the preconditioner of a restarted flexible GMRES
(`flexible_gmres`; Y. Saad, "A flexible inner-outer preconditioned GMRES algorithm", *SIAM Journal on
Scientific Computing* 14 (1993) 461-469) on the new matrix. The pressure Kutta condition, linearised,
borders the system with m rows and m columns; `BorderedSystem` preconditions it by a block LU
factorization with the stale LU and the exact Schur complement of the border, so that the Kutta rows
of the preconditioned operator are identity rows.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bem.settings import FactorizationPrecision
from foiltools.arrays import FloatArray
from foiltools.errors import ConvergenceError

__all__ = [
    "BorderedSystem",
    "KrylovSolution",
    "LuFactorization",
    "factorize",
    "flexible_gmres",
    "refined_solve",
]

Operator = Callable[[FloatArray], FloatArray]
REFINEMENT_STEPS = 12
GMRES_RESTART = 8


@dataclass(frozen=True)
class LuFactorization:
    """LU factors of the dense matrix (`scipy.linalg.lu_factor`), in float32 or float64.

    Attributes
    ----------
    lu : (N, N)
        The packed L and U factors, float32 or float64.
    pivots : (N,)
        Row interchanges.
    """

    lu: NDArray[np.floating]
    pivots: NDArray[np.int32]

    def solve(self, right: FloatArray) -> FloatArray:
        """A^-1 right for right (N,) or (N, k), in the factors' precision, returned as float64."""
        import scipy.linalg

        return scipy.linalg.lu_solve(
            (self.lu, self.pivots), right.astype(self.lu.dtype, copy=False), check_finite=False
        ).astype(np.float64)


def factorize(matrix: FloatArray, precision: FactorizationPrecision) -> LuFactorization:
    """LU factorization of the (N, N) float64 matrix, which is kept unchanged.

    In float32 the matrix is copied once, straight into the Fortran order LAPACK's ``getrf`` works
    in, and factorized in place: 4 N^2 bytes besides the matrix (a C-ordered copy would be copied
    again by the LAPACK wrapper). In float64 the wrapper's Fortran-ordered copy is the only one.
    """
    import scipy.linalg

    if precision is FactorizationPrecision.FLOAT32:
        copy = np.asarray(matrix, dtype=np.float32, order="F")
        lu, pivots = scipy.linalg.lu_factor(copy, overwrite_a=True, check_finite=False)
    else:
        lu, pivots = scipy.linalg.lu_factor(matrix, check_finite=False)
    return LuFactorization(lu, pivots)


def refined_solve(
    matrix: FloatArray, factorization: LuFactorization, right: FloatArray, precision: FactorizationPrecision
) -> FloatArray:
    """Solve matrix @ x = right (N, k) with the LU of that matrix, refined to float64 accuracy.

    Each step adds the LU solution of the float64 residual; it stops when every column's residual is
    at most 1e-12 (float64 LU) or 1e-11 (float32 LU) of its right-hand side, after at most
    `REFINEMENT_STEPS` steps, and raises `ConvergenceError` when the residual is still above 1e-6.
    """
    solution = factorization.solve(right)
    scale = np.maximum(np.linalg.norm(right, axis=0), 1e-300)
    tolerance = 1e-12 if precision is FactorizationPrecision.FLOAT64 else 1e-11
    for _ in range(REFINEMENT_STEPS):
        residual = right - matrix @ solution
        if np.all(np.linalg.norm(residual, axis=0) <= tolerance * scale):
            return solution
        solution += factorization.solve(residual)
    residual = right - matrix @ solution
    relative = float(np.max(np.linalg.norm(residual, axis=0) / scale))
    if relative > 1e-6:
        raise ConvergenceError(
            f"iterative refinement of the LU solve stalled at a relative residual {relative:.3g}",
            [{"relative_residual": relative}],
        )
    return solution


@dataclass(frozen=True)
class KrylovSolution:
    """The end of a `flexible_gmres` run.

    Attributes
    ----------
    solution : (N,)
        The last iterate.
    iterations
        Arnoldi steps taken (one product and one preconditioner application each).
    converged
        True when the residual reached the target within the iteration limit.
    """

    solution: FloatArray
    iterations: int
    converged: bool


def flexible_gmres(
    product: Operator, preconditioner: Operator, right: FloatArray, start: FloatArray, target: float, limit: int
) -> KrylovSolution:
    """Restarted flexible GMRES (Saad 1993) with right preconditioning.

    Minimises the true residual ||right - A x|| over x = start + Z y, where Z holds the preconditioned
    Arnoldi vectors. Keeping Z (instead of applying the preconditioner once more to V y) keeps the
    iterate consistent with the Arnoldi relation A Z = V H although a float32 factorization is not an
    exactly linear map, so the least-squares residual is the float64 residual: one iteration costs one
    product and one preconditioner application, and no product is spent on checking. Stops when the
    residual is at most ``target``; the true residual is recomputed at each restart (every
    `GMRES_RESTART` steps).

    Parameters
    ----------
    product, preconditioner
        x -> A x and r -> M^-1 r on (N,) vectors.
    right, start : (N,)
        Right-hand side and first iterate.
    target
        Absolute residual norm to reach.
    limit
        Maximum number of iterations.
    """
    size = len(right)
    solution = np.array(start, dtype=np.float64)
    residual = right - product(solution)
    norm = float(np.linalg.norm(residual))
    iterations = 0
    while norm > target and iterations < limit:
        steps = min(GMRES_RESTART, limit - iterations)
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
            return KrylovSolution(solution, iterations, True)
        residual = right - product(solution)
        norm = float(np.linalg.norm(residual))
    return KrylovSolution(solution, iterations, norm <= target)


@dataclass(frozen=True)
class BorderedSystem:
    """The system bordered by m constraint rows: [[A, W], [J, 0]] (x, delta) = (b, r), of size N + m.

    Its preconditioner is the block factorization with a stale inverse M^-1 ~ A^-1 and stale
    sensitivities X ~ -A^-1 W: y = M^-1 r_1, delta = (J X)^-1 (r_2 - J y), x = y + X delta. With the
    exact Schur complement J X of the new rows the constraint rows of the preconditioned operator are
    identity rows, so the bordered solve takes the iterations of the plain one.

    Attributes
    ----------
    product, preconditioner
        x -> A x and r -> M^-1 r on (N,) vectors.
    columns : (N, m)
        W, the border columns.
    rows
        x -> J x, (N + m,) or (N,) -> (m,) (reads the first N entries).
    sensitivity : (N, m)
        X.
    schur
        `scipy.linalg.lu_factor` of J X (m, m).
    """

    product: Operator
    preconditioner: Operator
    columns: FloatArray
    rows: Operator
    sensitivity: FloatArray
    schur: tuple[FloatArray, NDArray[np.int32]]

    @classmethod
    def with_schur_complement(cls, product, preconditioner, columns, rows, sensitivity, schur_complement):
        """The system with the LU factors of its Schur complement J X (m, m)."""
        import scipy.linalg

        return cls(product, preconditioner, columns, rows, sensitivity, scipy.linalg.lu_factor(schur_complement))

    def apply(self, vector: FloatArray) -> FloatArray:
        """[[A, W], [J, 0]] @ vector (N + m,)."""
        size, n_rows = self.columns.shape
        result = np.empty(size + n_rows)
        result[:size] = self.product(vector[:size]) + self.columns @ vector[size:]
        result[size:] = self.rows(vector)
        return result

    def precondition(self, residual: FloatArray) -> FloatArray:
        """The block preconditioner applied to a residual (N + m,)."""
        import scipy.linalg

        size, n_rows = self.columns.shape
        result = np.empty(size + n_rows)
        inner = self.preconditioner(residual[:size])
        correction = scipy.linalg.lu_solve(self.schur, residual[size:] - self.rows(inner))
        result[:size] = inner + self.sensitivity @ correction
        result[size:] = correction
        return result
