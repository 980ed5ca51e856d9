"""The interface iterates of the partitioned loop and their secant differences (what the strategies read).

Iteration I has the shape the fluid saw, x_(I-1), the shape the structure asks for, x~_I, and the
residual r_I = x~_I - x_(I-1) (fluid-vertex displacements from the reference, m). Quasi-Newton methods
and the divergence monitor work on the differences of consecutive iterations, Delta x, Delta r and
Delta x~ (the V and W of Degroote, Bathe & Vierendeels 2009), filtered so that nearly dependent
columns are dropped (the QR2 filter of Haelterman et al. 2016).

References
----------
J. Degroote, K.-J. Bathe and J. Vierendeels, "Performance of a new partitioned procedure versus a
monolithic procedure in fluid-structure interaction", Comput. Struct. 87 (2009) 793-801.
R. Haelterman, A. Bogaers, K. Scheufele, B. Uekermann, M. Mehl, "Improving the performance of the
partitioned QN-ILS procedure for fluid-structure interaction problems: filtering", Comput. Struct.
171 (2016) 9-17.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from coupling.interfaces import FloatArray

__all__ = ["Iterate", "SecantHistory", "filtered_columns"]


@dataclass(frozen=True)
class Iterate:
    """One coupling iteration's interface shapes, displacements from the reference fluid vertices.

    Attributes
    ----------
    shape : (n_vertices, 3)
        x_(I-1), the shape the fluid solved on before this iteration's structural solve, m.
    target : (n_vertices, 3)
        x~_I, the shape the structure's solve asks for, m.
    residual : (n_vertices, 3)
        r_I = x~_I - x_(I-1), m.
    """

    shape: FloatArray
    target: FloatArray
    residual: FloatArray


@dataclass(frozen=True)
class SecantHistory:
    """The two newest iterates and the secant differences of all iterates so far, oldest first.

    Attributes
    ----------
    newest
        The current iteration's iterate (None before the first).
    previous
        The one before it (None before the second).
    shape_steps, residual_steps, target_steps
        Delta x_i = x_i - x_(i-1), Delta r_i = r_(i+1) - r_i and Delta x~_i = x~_(i+1) - x~_i of each
        pair of consecutive iterations, each flattened to (3 n_vertices,), m.
    """

    newest: Iterate | None = None
    previous: Iterate | None = None
    shape_steps: tuple[FloatArray, ...] = ()
    residual_steps: tuple[FloatArray, ...] = ()
    target_steps: tuple[FloatArray, ...] = ()

    def extended(self, iterate: Iterate) -> SecantHistory:
        """The history with a new iterate (and, from the second, its secant pair with the last one)."""
        last = self.newest
        if last is None:
            return SecantHistory(newest=iterate)
        return SecantHistory(
            newest=iterate,
            previous=last,
            shape_steps=(*self.shape_steps, (iterate.shape - last.shape).ravel()),
            residual_steps=(*self.residual_steps, (iterate.residual - last.residual).ravel()),
            target_steps=(*self.target_steps, (iterate.target - last.target).ravel()),
        )


def filtered_columns(columns: Sequence[FloatArray], limit: float) -> list[int]:
    """Indices of the columns kept by a QR2-type filter, newest (last) first.

    Parameters
    ----------
    columns
        Vectors of one length (n,), oldest first.
    limit
        A column is dropped when its part orthogonal to the newer kept columns is at most ``limit``
        times its norm (Haelterman et al. 2016); zero columns are always dropped.

    Returns
    -------
    list of int
        Indices into ``columns``, newest first.
    """
    kept: list[int] = []
    basis: list[FloatArray] = []
    for index in range(len(columns) - 1, -1, -1):
        column = np.asarray(columns[index], dtype=float)
        norm = float(np.linalg.norm(column))
        if norm == 0.0:
            continue
        orthogonal = column.copy()
        for vector in basis:
            orthogonal -= (vector @ orthogonal) * vector
        remainder = float(np.linalg.norm(orthogonal))
        if remainder > limit * norm:
            basis.append(orthogonal / remainder)
            kept.append(index)
    return kept
