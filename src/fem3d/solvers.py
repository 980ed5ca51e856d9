"""Sparse direct solvers of the 3D system (shared with the section analysis, see `hydrofoil.sparse_solvers`)."""

from hydrofoil.sparse_solvers import Factorization, available_solvers, factorize, resolved_solver

__all__ = ["Factorization", "available_solvers", "factorize", "resolved_solver"]
