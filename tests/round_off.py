"""Round-off tolerances shared by the tests (not a test module).

A tolerance that is only there for round-off is written from the precision of float64 and, for a
linear solve, from the condition of the system, so that its size has a reason:

* ``EPS`` (2.2e-16) is the machine epsilon of float64, twice the unit round-off u.
* An identity evaluated in a few operations (a closed form recomputed, a rotation applied, a sum of
  n terms) errs by at most about (number of operations) x u x (size of the terms); a sum of n terms
  by n u sum |terms| (N. J. Higham, "Accuracy and Stability of Numerical Algorithms", 2nd ed., SIAM,
  2002, §4.2). Tests write such tolerances as ``count * EPS * scale`` with the count said beside.
* A backward-stable solve of K u = f has a relative forward error up to about cond(K) u (Higham
  2002, §7.1) and a residual ||K u - f|| of a small multiple of u ||K|| ||u||. The condition that
  matters is that of K after Jacobi scaling (the sparse direct solvers equilibrate the system, and
  the scaling removes the units mixed in one system: rotations and translations, membrane and
  bending). `solve_tolerance` is 100 cond(D K D) EPS: the factor 100 covers the recovery of strains
  or reactions from the solution and the different summation orders of solver builds, BLAS kernels
  and thread counts (the machine may run other jobs, so a multithreaded solver need not repeat its
  round-off from one run to the next).
* Up to 1000 unknowns the condition number is the dense 2-norm one; above, it is the 1-norm one,
  estimated from a sparse factorization with Hager's method as refined by Higham and Tisseur
  (SIAM J. Matrix Anal. Appl. 21 (2000) 1185-1201; `scipy.sparse.linalg.onenormest` with one probe
  vector, which makes it deterministic; within a small factor of the true value). A model that
  holds its own factorization (the 3D foil) gives it to `factored_condition`, which needs no other.
* The warping system of a section analysis is a saddle-point system (the rigid warping modes are
  constrained): `warping_condition` estimates its 1-norm condition the same way after Jacobi scaling,
  and `warping_solve_tolerance` is 100 times it times EPS. Thin walls, small elements and soft cores
  make it large (1e3 for a 10 x 10 square, 3e8 for the default foil), so it bounds what a solve may
  do, well above what the tests measure.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "EPS",
    "factored_condition",
    "one_norm_condition",
    "scaled_condition",
    "solve_tolerance",
    "warping_condition",
    "warping_solve_tolerance",
]

EPS = float(np.finfo(float).eps)


DENSE_LIMIT = 1000  # unknowns up to which the condition number is computed densely (2-norm)


def scaled_condition(matrix, fixed=()) -> float:
    """Condition number of the free block of ``matrix`` after symmetric Jacobi scaling.

    Parameters
    ----------
    matrix
        Square matrix (n, n), dense or scipy.sparse.
    fixed
        Indices of the prescribed DOFs, removed from both sides.

    Returns
    -------
    float
        The 2-norm condition number up to `DENSE_LIMIT` free unknowns, else the estimated 1-norm one
        (`one_norm_condition`).
    """
    import scipy.sparse as sparse

    n = matrix.shape[0]
    free = np.setdiff1d(np.arange(n), np.asarray(fixed, dtype=int))
    if len(free) > DENSE_LIMIT and sparse.issparse(matrix):
        import scipy.sparse.linalg as sparse_linalg

        block = sparse.csc_matrix(matrix)[free][:, free]
        return factored_condition(block, sparse_linalg.splu(block).solve)
    dense = matrix.toarray() if sparse.issparse(matrix) else np.asarray(matrix, dtype=float)
    block = dense[np.ix_(free, free)]
    scale = 1.0 / np.sqrt(np.abs(np.diag(block)))
    return float(np.linalg.cond(block * np.outer(scale, scale)))


def factored_condition(matrix, solve) -> float:
    """Estimated 1-norm condition number of D K D, D = diag(K)^-1/2, from a solver of K (module doc).

    Parameters
    ----------
    matrix
        Sparse square matrix K (n, n) with a positive diagonal.
    solve
        A function returning K^-1 b for a vector b (n,), e.g. a model's factorization; (D K D)^-1 is
        applied as D^-1 K^-1 D^-1, so no other factorization is made. K must be symmetric (the
        transposed products use the same solve).
    """
    import scipy.sparse as sparse
    import scipy.sparse.linalg as sparse_linalg

    root = np.sqrt(np.abs(sparse.csr_matrix(matrix).diagonal()))
    scale = sparse.diags(1.0 / root)
    scaled = scale @ matrix @ scale
    n = matrix.shape[0]

    def inverse_product(vector):
        return root * np.asarray(solve(root * np.ravel(vector)), dtype=float).ravel()

    inverse = sparse_linalg.LinearOperator((n, n), matvec=inverse_product, rmatvec=inverse_product, dtype=float)
    return float(sparse_linalg.onenormest(scaled, t=1) * sparse_linalg.onenormest(inverse, t=1))


def one_norm_condition(matrix, **splu_options) -> float:
    """Estimated 1-norm condition number ||A||_1 ||A^-1||_1 of a sparse matrix (module doc).

    ``splu_options`` are passed to `scipy.sparse.linalg.splu` (the factorization that applies A^-1).
    """
    import scipy.sparse as sparse
    import scipy.sparse.linalg as sparse_linalg

    matrix = sparse.csc_matrix(matrix)
    factor = sparse_linalg.splu(matrix, **splu_options)
    n = matrix.shape[0]
    inverse = sparse_linalg.LinearOperator(
        (n, n), matvec=factor.solve, rmatvec=lambda rhs: factor.solve(rhs, trans="T"), dtype=float
    )
    return float(sparse_linalg.onenormest(matrix, t=1) * sparse_linalg.onenormest(inverse, t=1))


def solve_tolerance(matrix, fixed=(), factor: float = 100.0) -> float:
    """``factor`` cond(D K_ff D) EPS: the relative round-off a backward-stable solve may show (module doc)."""
    return factor * EPS * scaled_condition(matrix, fixed)


def warping_condition(mesh) -> float:
    """Estimated 1-norm condition number of the Jacobi-scaled warping system of a section mesh.

    The system is [[E, D], [D', 0]] of `beam1d.section.solver` (E the in-plane warping stiffness, D
    the six rigid warping modes), with E scaled by diag(E)^-1/2 on both sides and each mode scaled to
    unit norm (module doc).
    """
    import scipy.sparse as sparse

    from beam1d.section.solver import assemble_warping_system

    system = assemble_warping_system(mesh)
    scale = 1.0 / np.sqrt(system.e.diagonal())
    modes = system.rigid_modes() * scale[:, None]
    modes = sparse.csc_matrix(modes / np.linalg.norm(modes, axis=0))
    stiffness = sparse.diags(scale) @ system.e @ sparse.diags(scale)
    saddle = sparse.bmat([[stiffness, modes], [modes.T, None]], format="csc")
    # the section solver's own factorization: symmetric mode keeps the zero block's pivots last
    return one_norm_condition(
        saddle, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
    )


def warping_solve_tolerance(mesh, factor: float = 100.0) -> float:
    """``factor`` cond(warping system) EPS: the relative round-off a section analysis may show (module doc)."""
    return factor * EPS * warping_condition(mesh)
