"""Linear static solution with prescribed DOFs (a small helper for tests, benchmarks and scripts)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike

from foiltools.arrays import FloatArray
from foiltools.errors import InputError

__all__ = ["solve_static"]


def solve_static(
    matrix: sp.spmatrix, load: ArrayLike, fixed_dofs: ArrayLike, fixed_values: ArrayLike | float = 0.0
) -> FloatArray:
    """Solve K u = f with u prescribed on some DOFs.

    Parameters
    ----------
    matrix : (N, N) sparse
        Stiffness (symmetric positive definite once the fixed DOFs are removed).
    load : (N,)
        Nodal loads.
    fixed_dofs : (k,) int
        Prescribed DOFs (duplicates allowed).
    fixed_values : (k,) or scalar
        Their values (default 0).

    Returns
    -------
    (N,)
        Displacements; the fixed DOFs hold their prescribed values.

    Uses PARDISO (pypardiso) when it is installed, else SuperLU.
    """
    matrix = sp.csr_matrix(matrix)
    load = np.asarray(load, dtype=float)
    size = matrix.shape[0]
    if load.shape != (size,):
        raise InputError("load", f"expected a ({size},) vector, got shape {load.shape}")
    fixed = np.asarray(fixed_dofs, dtype=np.int64).ravel()
    values = np.broadcast_to(np.asarray(fixed_values, dtype=float), fixed.shape)
    if fixed.size and (fixed.min() < 0 or fixed.max() >= size):
        raise InputError("fixed_dofs", f"DOF numbers must lie in [0, {size - 1}]")
    solution = np.zeros(size)
    solution[fixed] = values
    free = np.ones(size, dtype=bool)
    free[fixed] = False
    rhs = load[free] - matrix[free][:, fixed] @ solution[fixed]
    reduced = matrix[free][:, free]
    # Symmetric diagonal scaling: translations and rotations have stiffnesses of very different size
    # (N/m against N m); scaling improves the conditioning by orders of magnitude at no cost.
    diagonal = reduced.diagonal()
    if np.any(diagonal <= 0.0):
        raise InputError(
            "fixed_dofs", "the stiffness has a free DOF without stiffness: fix more DOFs (rigid-body motion)"
        )
    scale = 1.0 / np.sqrt(diagonal)
    scaling = sp.diags(scale)
    solution[free] = scale * _solve((scaling @ reduced @ scaling).tocsr(), scale * rhs)
    return solution


def _solve(matrix: sp.csr_matrix, rhs: FloatArray) -> FloatArray:
    try:
        import pypardiso  # optional, much faster on large systems
    except ImportError:
        pypardiso = None
    if pypardiso is not None and matrix.shape[0] > 2000:
        solver = pypardiso.PyPardisoSolver(mtype=11)
        return np.asarray(solver.solve(matrix, rhs), dtype=float).ravel()
    return np.asarray(spla.spsolve(matrix.tocsc(), rhs), dtype=float)
