"""A prepared linear transfer: a sparse matrix from donor values to receiver values."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse

from coupling.interfaces import FloatArray
from foiltools.errors import InputError

__all__ = ["LinearTransfer"]


@dataclass(frozen=True)
class LinearTransfer:
    """Receiver values = ``matrix @ donor values``, prepared once for fixed donor and receiver points.

    Attributes
    ----------
    matrix : (n_receivers, n_donors) scipy.sparse.csr_array
        Transfer weights.
    """

    matrix: sparse.csr_array

    @property
    def n_donors(self) -> int:
        """Number of donor points."""
        return int(self.matrix.shape[1])

    @property
    def n_receivers(self) -> int:
        """Number of receiver points."""
        return int(self.matrix.shape[0])

    def apply(self, values: FloatArray) -> FloatArray:
        """Donor values (n_donors,) or (n_donors, k) -> receiver values (n_receivers,) or (n_receivers, k)."""
        array = np.asarray(values, dtype=float)
        if array.shape[:1] != (self.n_donors,):
            raise InputError("transfer.values", f"expected {self.n_donors} donor values, got shape {array.shape}")
        return np.asarray(self.matrix @ array)

    def row_sums(self) -> FloatArray:
        """Sum of the weights of each receiver (n_receivers,): 1 where constants are reproduced."""
        return np.asarray(self.matrix.sum(axis=1)).ravel()
