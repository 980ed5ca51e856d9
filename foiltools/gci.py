"""Observed order of convergence and the grid convergence index (GCI) of Roache.

References
----------
P. J. Roache, "Perspective: a method for uniform reporting of grid refinement studies", J. Fluids
Eng. 116 (1994) 405-413; I. B. Celik et al., "Procedure for estimation and reporting of uncertainty due
to discretization in CFD applications", J. Fluids Eng. 130 (2008) 078001 (the three-grid procedure
with a safety factor of 1.25).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["ConvergenceStudy", "grid_convergence"]


@dataclass(frozen=True)
class ConvergenceStudy:
    """Grid convergence of one quantity over a sequence of meshes, finest last.

    Attributes
    ----------
    sizes : (n,)
        Representative mesh size h of each level (any consistent unit), coarsest first.
    values : (n,)
        The quantity on each level.
    observed_order
        p from the three finest levels (nan when the changes are not monotone).
    extrapolated
        Richardson extrapolation from the two finest levels with order p.
    gci_fine
        GCI of the finest level, relative (1.25 |e21| / (r^p - 1)).
    gci_levels : (n-1,)
        GCI of each level but the coarsest against its coarser neighbour, with the same order p.
    relative_changes : (n-1,)
        |f_i - f_{i-1}| / |f_i| between consecutive levels.
    """

    sizes: np.ndarray
    values: np.ndarray
    observed_order: float
    extrapolated: float
    gci_fine: float
    gci_levels: np.ndarray
    relative_changes: np.ndarray

    def as_dict(self) -> dict:
        """Plain JSON-ready record."""
        return {
            "sizes": self.sizes.tolist(),
            "values": self.values.tolist(),
            "observed_order": self.observed_order,
            "extrapolated": self.extrapolated,
            "gci_fine": self.gci_fine,
            "gci_levels": self.gci_levels.tolist(),
            "relative_changes": self.relative_changes.tolist(),
        }


def _observed_order(h: np.ndarray, f: np.ndarray) -> float:
    """P from three levels (coarse, medium, fine) with possibly non-constant refinement ratio (Celik 2008)."""
    h3, h2, h1 = h
    f3, f2, f1 = f
    e32, e21 = f3 - f2, f2 - f1
    if e21 == 0.0 or e32 == 0.0 or (e32 / e21) <= 0.0:
        return math.nan
    r21, r32 = h2 / h1, h3 / h2
    sign = 1.0
    p = abs(math.log(abs(e32 / e21))) / math.log(r21)
    for _ in range(100):  # fixed point for unequal ratios
        q = math.log((r21**p - sign) / (r32**p - sign))
        p_new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-12:
            break
        p = p_new
    return p


def grid_convergence(sizes: ArrayLike, values: ArrayLike, safety_factor: float = 1.25) -> ConvergenceStudy:
    """Observed order, Richardson extrapolation and GCI of a quantity over refined meshes.

    Parameters
    ----------
    sizes : (n,)
        Mesh sizes h, coarsest first (h decreasing), n >= 3.
    values : (n,)
        The quantity on each level.
    safety_factor
        Fs of the GCI (1.25 for three or more grids).
    """
    h = np.asarray(sizes, dtype=float)
    f = np.asarray(values, dtype=float)
    if h.ndim != 1 or h.shape != f.shape or len(h) < 3:
        raise ValueError("grid_convergence needs at least three (size, value) pairs")
    if np.any(np.diff(h) >= 0):
        raise ValueError("sizes must decrease from the coarsest to the finest level")
    p = _observed_order(h[-3:], f[-3:])
    r = h[-2] / h[-1]
    order = p if math.isfinite(p) else 1.0  # a conservative default when the changes oscillate
    extrapolated = f[-1] + (f[-1] - f[-2]) / (r**order - 1.0)
    ratios = h[:-1] / h[1:]
    relative = np.abs(np.diff(f)) / np.maximum(np.abs(f[1:]), 1e-300)
    gci_levels = safety_factor * relative / (ratios**order - 1.0)
    return ConvergenceStudy(
        sizes=h,
        values=f,
        observed_order=p,
        extrapolated=float(extrapolated),
        gci_fine=float(gci_levels[-1]),
        gci_levels=gci_levels,
        relative_changes=relative,
    )
