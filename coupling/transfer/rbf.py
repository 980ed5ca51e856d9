"""Displacements from the structural skin nodes to the fluid vertices by radial basis functions.

The interpolant of donor values d_j at donor points y_j is

    s(x) = sum_j lambda_j phi(|x - y_j|) + c0 + c . x,   with   sum_j lambda_j = 0,  sum_j lambda_j y_j = 0,

(a radial kernel phi plus a linear polynomial, Beckert & Wendland 2001). Because the linear polynomial
is part of the interpolant, every affine field is reproduced exactly, and a rigid motion
u(x) = (R - I) x + t is affine whatever the size of the rotation: the fluid mesh then moves rigidly
with a rigidly moving skin (the property that makes H^T conserve force and moment: Farhat, Lesoinne
& Le Tallec, CMAME 157 (1998) 95-114).

`RadialBasisTransfer.prepared` returns the interpolation *weights* (receiver values = H @ donor
values), computed once before the FSI loop so that each iteration is a sparse product.
With ``neighbours`` set, each receiver gets its own local interpolant over its k nearest donors
(the same rule as ``scipy.interpolate.RBFInterpolator(neighbors=k)``, against which the tests
check it), batched over receivers; without it, one global interpolant (dense, for small meshes).
SciPy's interpolator gives values, not weights, and has no compactly supported kernel, hence this
module; the thin-plate kernel matches SciPy's ``"thin_plate_spline"``.

References
----------
A. Beckert and H. Wendland, "Multivariate interpolation for fluid-structure-interaction problems
using radial basis functions", Aerosp. Sci. Technol. 5 (2001) 125-134.
H. Wendland, "Piecewise polynomial, positive definite and compactly supported radial functions of
minimal degree", Adv. Comput. Math. 4 (1995) 389-396.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
import scipy.linalg
import scipy.sparse as sparse
from scipy.spatial import cKDTree
from scipy.special import xlogy

from coupling.interfaces import FloatArray
from coupling.transfer.linear import LinearTransfer
from foiltools.arrays import BoolArray
from foiltools.errors import InputError

__all__ = ["RadialBasisTransfer", "RadialKernel", "ThinPlateSpline", "WendlandC2"]


# Global interpolants above this many donors would need a dense (n x n) solve per preparation.
_MAX_GLOBAL_DONORS = 4000
# Bytes of batched local systems assembled at once.
_CHUNK_BYTES = 64 * 2**20


@runtime_checkable
class RadialKernel(Protocol):
    """A radial basis function phi(r), r >= 0 in metres."""

    @property
    def needs_polynomial(self) -> bool:
        """True for conditionally positive definite kernels, which need the linear polynomial."""
        ...

    def __call__(self, distance: FloatArray) -> FloatArray:
        """The kernel's value at each distance (same shape), dimensionless."""
        ...


@dataclass(frozen=True)
class ThinPlateSpline:
    """phi(r) = r^2 log r (Duchon 1977); conditionally positive definite of order 2, scale-free."""

    @property
    def needs_polynomial(self) -> bool:
        """The thin-plate spline needs the linear polynomial."""
        return True

    def __call__(self, distance: FloatArray) -> FloatArray:
        """Kernel values, same shape as ``distance``."""
        r = np.asarray(distance, dtype=float)
        return xlogy(r * r, r)


@dataclass(frozen=True)
class WendlandC2:
    """phi(r) = (1 - r/R)^4 (4 r/R + 1) for r < R, else 0 (Wendland 1995); positive definite in 3D.

    Attributes
    ----------
    support_radius
        R, m. preCICE's guidance: cover 3 to 5 donor spacings in each direction.
    """

    support_radius: float

    def __post_init__(self) -> None:
        if not (self.support_radius > 0.0 and np.isfinite(self.support_radius)):
            raise InputError("coupling.rbf_support_radius", f"expected a radius > 0 m, got {self.support_radius}")

    @property
    def needs_polynomial(self) -> bool:
        """Positive definite: the polynomial is optional (kept here for exact rigid motions)."""
        return False

    def __call__(self, distance: FloatArray) -> FloatArray:
        """Kernel values, same shape as ``distance``."""
        rn = np.minimum(np.asarray(distance, dtype=float) / self.support_radius, 1.0)
        return (1.0 - rn) ** 4 * (4.0 * rn + 1.0)


@dataclass(frozen=True)
class RadialBasisTransfer:
    """RBF interpolation strategy.

    Attributes
    ----------
    kernel
        The radial function (`ThinPlateSpline`, `WendlandC2` or any `RadialKernel`).
    neighbours
        k nearest donors of each receiver's local interpolant; None for one global interpolant.
    polynomial
        Add the linear polynomial (required by the thin-plate spline; gives exact rigid motions).
    """

    kernel: RadialKernel = ThinPlateSpline()
    neighbours: int | None = 64
    polynomial: bool = True

    def __post_init__(self) -> None:
        if self.neighbours is not None and not (isinstance(self.neighbours, int) and 4 <= self.neighbours <= 2000):
            raise InputError(
                "coupling.rbf_neighbours", f"expected an integer in [4, 2000] or none, got {self.neighbours!r}"
            )
        if self.kernel.needs_polynomial and not self.polynomial:
            raise InputError("coupling.rbf_polynomial", f"{type(self.kernel).__name__} needs the linear polynomial")

    def prepared(self, donors: FloatArray, receivers: FloatArray) -> LinearTransfer:
        """Weights (n_receivers, n_donors) for fixed donor and receiver points (n, 3), m.

        Raises
        ------
        InputError
            For coincident donors, donors that cannot carry a linear polynomial (fewer than four or
            all in one plane) or a global interpolant over too many donors.
        """
        donor_points = _checked_points(donors, "rbf.donors")
        receiver_points = _checked_points(receivers, "rbf.receivers")
        size = float(np.ptp(donor_points, axis=0).max())
        if cKDTree(donor_points).query_pairs(1e-9 * max(size, 1e-300)):
            raise InputError("rbf.donors", "coincident donor points: merge duplicated nodes before the transfer")
        if self.neighbours is None or self.neighbours >= len(donor_points):
            if len(donor_points) > _MAX_GLOBAL_DONORS:
                raise InputError(
                    "coupling.rbf_neighbours",
                    f"a global interpolant over {len(donor_points)} donors needs a dense solve; "
                    f"set neighbours (e.g. 64) for meshes above {_MAX_GLOBAL_DONORS} donors",
                )
            weights = self._global_weights(donor_points, receiver_points)
            return LinearTransfer(sparse.csr_array(weights))
        return self._local_weights(donor_points, receiver_points, self.neighbours)

    # --- implementation -----------------------------------------------------------------------

    def _polynomial(self, points: FloatArray, shift: FloatArray, scale: FloatArray) -> FloatArray:
        """[1, (x - shift) / scale] rows (..., 4); shifted and scaled for conditioning, as SciPy does."""
        scaled = (points - shift) / scale
        return np.concatenate([np.ones((*points.shape[:-1], 1)), scaled], axis=-1)

    def _global_weights(self, donors: FloatArray, receivers: FloatArray) -> FloatArray:
        n = len(donors)
        phi = self.kernel(np.linalg.norm(donors[:, None, :] - donors[None, :, :], axis=-1))
        phi_receivers = self.kernel(np.linalg.norm(receivers[:, None, :] - donors[None, :, :], axis=-1))
        if not self.polynomial:
            system, right = phi, phi_receivers.T
        else:
            shift, scale = _shift_and_scale(donors)
            p_donors = self._polynomial(donors, shift, scale)
            _check_unisolvent(p_donors, "rbf.donors")
            p_receivers = self._polynomial(receivers, shift, scale)
            system = np.block([[phi, p_donors], [p_donors.T, np.zeros((4, 4))]])
            right = np.vstack([phi_receivers.T, p_receivers.T])
        # The system is symmetric: weights = ([phi_r p_r] M^-1)[:, :n] = (M^-1 [phi_r p_r]^T)^T[:, :n].
        solution = scipy.linalg.solve(system, right, assume_a="sym")
        return solution[:n].T

    def _local_weights(self, donors: FloatArray, receivers: FloatArray, neighbours: int) -> LinearTransfer:
        tree = cKDTree(donors)
        rows_all, columns_all, weights_all = [], [], []
        pending = np.arange(len(receivers))
        k = neighbours
        # A neighbourhood in one plane (e.g. k points of one section near the leading edge) cannot
        # carry the linear polynomial: those receivers are redone with twice the neighbours.
        while len(pending):
            k = min(k, len(donors))
            _, index = tree.query(receivers[pending], k=k)
            index = index.reshape(len(pending), k)
            size = k + (4 if self.polynomial else 0)
            chunk = max(1, _CHUNK_BYTES // (8 * size * size * 3))
            weights = np.empty((len(pending), k))
            solved = np.ones(len(pending), dtype=bool)
            for start in range(0, len(pending), chunk):
                stop = min(start + chunk, len(pending))
                weights[start:stop], solved[start:stop] = self._local_chunk(
                    donors[index[start:stop]], receivers[pending[start:stop]]
                )
            if not solved.any() and k == len(donors):
                raise InputError(
                    "rbf.donors",
                    "the donors lie in one plane (or on a line): a linear polynomial is not determined",
                )
            rows_all.append(np.repeat(pending[solved], k))
            columns_all.append(index[solved].ravel())
            weights_all.append(weights[solved].ravel())
            pending = pending[~solved]
            k *= 2
        matrix = sparse.csr_array(
            (np.concatenate(weights_all), (np.concatenate(rows_all), np.concatenate(columns_all))),
            shape=(len(receivers), len(donors)),
        )
        return LinearTransfer(matrix)

    def _local_chunk(self, neighbourhoods: FloatArray, receivers: FloatArray) -> tuple[FloatArray, BoolArray]:
        """Weights (m, k) of m receivers (m, 3) over their neighbourhoods (m, k, 3), and which were solvable."""
        m, k, _ = neighbourhoods.shape
        shift = neighbourhoods.mean(axis=1, keepdims=True)
        centered = neighbourhoods - shift
        # Pairwise distances from the Gram matrix of the centered points (no (m, k, k, 3) temporary).
        squared = np.einsum("mki,mki->mk", centered, centered)
        pairwise = np.matmul(centered, np.transpose(centered, (0, 2, 1)))
        pairwise *= -2.0
        pairwise += squared[:, :, None]
        pairwise += squared[:, None, :]
        np.maximum(pairwise, 0.0, out=pairwise)
        np.sqrt(pairwise, out=pairwise)
        phi = self.kernel(pairwise)
        phi_receiver = self.kernel(np.linalg.norm(neighbourhoods - receivers[:, None, :], axis=-1))
        if not self.polynomial:
            return np.asarray(np.linalg.solve(phi, phi_receiver[..., None])[..., 0], dtype=float), np.ones(
                m, dtype=bool
            )
        scale = np.ptp(neighbourhoods, axis=1, keepdims=True).max(axis=2, keepdims=True)
        p_donors = np.concatenate([np.ones((m, k, 1)), centered / scale], axis=2)
        p_receiver = np.concatenate([np.ones((m, 1)), (receivers - shift[:, 0]) / scale[:, 0]], axis=1)
        solvable = _unisolvent(p_donors)
        system = np.zeros((m, k + 4, k + 4))
        system[:, :k, :k] = phi
        system[:, :k, k:] = p_donors
        system[:, k:, :k] = np.transpose(p_donors, (0, 2, 1))
        system[~solvable, k:, k:] = np.eye(4)  # keeps the batch solvable; these rows are redone
        right = np.concatenate([phi_receiver, p_receiver], axis=1)
        return np.linalg.solve(system, right[..., None])[:, :k, 0], solvable


def _checked_points(points: FloatArray, name: str) -> FloatArray:
    array = np.asarray(points, dtype=float)
    if array.ndim != 2 or array.shape[1] != 3 or len(array) == 0 or not np.all(np.isfinite(array)):
        raise InputError(name, f"expected a non-empty, finite (n, 3) array, got shape {array.shape}")
    return array


def _shift_and_scale(points: FloatArray) -> tuple[FloatArray, FloatArray]:
    shift = points.mean(axis=0)
    scale = float(np.ptp(points, axis=0).max()) or 1.0
    return shift, np.full(3, scale)


def _unisolvent(polynomial_rows: FloatArray) -> BoolArray:
    """Whether donors determine a linear polynomial: rank 4 of their [1, x, y, z] rows (..., k, 4)."""
    singular = np.linalg.svd(polynomial_rows, compute_uv=False)
    return singular[..., -1] > 1e-8 * singular[..., 0]


def _check_unisolvent(polynomial_rows: FloatArray, name: str) -> None:
    if not np.all(_unisolvent(polynomial_rows)):
        raise InputError(
            name,
            "the donors lie in one plane (or on a line): a linear polynomial is not determined",
        )
