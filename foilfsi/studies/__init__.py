"""Studies built on the solvers: mesh convergence, 1D-vs-3D comparison, sweeps."""

from foiltools.gci import ConvergenceStudy, grid_convergence

__all__ = ["ConvergenceStudy", "grid_convergence"]
