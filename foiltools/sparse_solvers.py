"""Sparse direct solvers for symmetric positive definite systems: factorize once, solve many.

Shared by the 3D model (`fem3d`) and the restrained-warping prism of the section analysis
(`beam1d.section.end_effects`).

PARDISO (MKL, through pypardiso) was the fastest solver measured on this machine
(``benchmarks/fem3d.py`` keeps the table of DOFs, time and memory per solver); SuperLU (scipy, in
symmetric mode) is the fallback that always imports. CHOLMOD is used when scikit-sparse or
sksparse-minimal imports.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from foiltools.arrays import FloatArray
from foiltools.errors import InputError

__all__ = ["Factorization", "SparseSolver", "available_solvers", "factorize", "resolved_solver"]


class SparseSolver(enum.Enum):
    """Sparse direct solver (AUTO: PARDISO when pypardiso imports, else SuperLU)."""

    AUTO = "auto"
    PARDISO = "pardiso"
    SUPERLU = "superlu"
    CHOLMOD = "cholmod"


@dataclass(frozen=True)
class Factorization:
    """A factorized matrix: ``solve(rhs)`` for rhs of shape (n,) or (n, k).

    Attributes
    ----------
    solver
        Which solver made it.
    size
        Order n of the matrix.
    """

    solver: SparseSolver
    size: int
    _solve: Callable[[FloatArray], FloatArray]

    def solve(self, rhs: FloatArray) -> FloatArray:
        """Solve for one or several right-hand sides."""
        b = np.asarray(rhs, dtype=float)
        if b.shape[0] != self.size:
            raise InputError("rhs", f"expected {self.size} rows, got shape {b.shape}")
        if b.ndim == 2:
            return np.column_stack([self._solve(np.ascontiguousarray(b[:, j])) for j in range(b.shape[1])])
        return self._solve(b)


def _pardiso_imports() -> bool:
    try:
        import pypardiso  # noqa: F401
    except Exception:  # any failure to load MKL counts as unavailable
        return False
    return True


def _cholmod_module() -> str | None:
    """``sksparse.cholmod`` (scikit-sparse) or ``sksparse_minimal`` (cholespy's CHOLMOD), whichever imports."""
    for name in ("sksparse.cholmod", "sksparse_minimal"):
        try:
            __import__(name)
        except Exception:
            continue
        return name
    return None


def _cholmod_imports() -> bool:
    return _cholmod_module() is not None


def available_solvers() -> list[SparseSolver]:
    """The solvers that import in this environment (SuperLU always)."""
    out = [SparseSolver.SUPERLU]
    if _pardiso_imports():
        out.insert(0, SparseSolver.PARDISO)
    if _cholmod_imports():
        out.append(SparseSolver.CHOLMOD)
    return out


def resolved_solver(solver: SparseSolver, field: str = "mesh.fem3d.solver") -> SparseSolver:
    """AUTO -> PARDISO when it imports, else SuperLU; an unavailable explicit choice is an InputError."""
    available = available_solvers()
    if solver is SparseSolver.AUTO:
        return available[0]
    if solver not in available:
        raise InputError(
            field,
            f"{solver.value!r} does not import here; available: {', '.join(s.value for s in available)}",
        )
    return solver


def factorize(matrix: sp.spmatrix, solver: SparseSolver = SparseSolver.AUTO) -> Factorization:
    """Factorize a symmetric positive definite sparse matrix.

    Parameters
    ----------
    matrix : (n, n)
        The SPD matrix (full storage).
    solver
        Which solver; AUTO picks the fastest available.
    """
    chosen = resolved_solver(solver)
    a = sp.csr_matrix(matrix)
    n = a.shape[0]
    if chosen is SparseSolver.PARDISO:
        import pypardiso

        upper = sp.triu(a, format="csr")
        upper.sort_indices()
        engine = pypardiso.PyPardisoSolver(mtype=2)  # real symmetric positive definite
        engine.set_statistical_info_off()
        engine.factorize(upper)

        def solve(b: FloatArray) -> FloatArray:
            return np.asarray(engine.solve(upper, b), dtype=float).reshape(-1)

        return Factorization(chosen, n, solve)
    if chosen is SparseSolver.CHOLMOD:
        if _cholmod_module() == "sksparse.cholmod":
            from sksparse.cholmod import cholesky

            factor = cholesky(sp.csc_matrix(a))
            return Factorization(chosen, n, lambda b: np.asarray(factor(b), dtype=float).reshape(-1))
        from sksparse_minimal import SparseCholesky

        cholesky_factor = SparseCholesky(sp.csc_matrix(a))
        return Factorization(chosen, n, lambda b: np.asarray(cholesky_factor.solve_A(b), dtype=float).reshape(-1))
    from scipy.sparse.linalg import splu

    # SPD: symmetric ordering and no pivoting keep the fill of a Cholesky factor (30x faster than the
    # default partial pivoting measured on the coarse foil).
    lu = splu(sp.csc_matrix(a), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    return Factorization(chosen, n, lambda b: lu.solve(b))
