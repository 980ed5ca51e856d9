"""The array types of every package's signatures: float64, int64 and boolean numpy arrays.

Shapes and units are in each docstring (``points : (n, 3)``, m); these aliases only name the dtype.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["BoolArray", "FloatArray", "IntArray"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]
