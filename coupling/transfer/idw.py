"""Pressure from the fluid panels to the structural skin by inverse distance weighting (paper §3.4.1).

Each receiver takes the pressure of its k nearest donors (a `scipy.spatial.cKDTree` query) weighted
by 1 / d^p (Shepard 1968). The weights of a receiver sum to one, so a constant pressure is reproduced
exactly; nothing more is, so the total force and moment carried to the skin differ from the fluid's
(global Shepard weights carry a long-range bias that can put the pitching moment off by tens of percent;
a local k-nearest rule with p >= 2 does far better). `pressure_conservation` measures that difference, and the
3D adapter records it at every iteration.

A thin foil adds a trap: near the trailing edge the nearest panels of a skin point on the upper
surface include panels of the lower surface, whose pressure has the opposite sign. Given the outward
normals of donors and receivers, only donors facing the same way (n_donor . n_receiver above
``minimum_normal_cosine``) are used.

References
----------
D. Shepard, "A two-dimensional interpolation function for irregularly-spaced data", Proc. 23rd ACM
National Conference, 1968, pp. 517-524.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse
from scipy.spatial import cKDTree

from coupling.interfaces import FloatArray
from coupling.transfer.linear import LinearTransfer
from foiltools.errors import InputError

__all__ = ["ConservationErrors", "InverseDistanceWeighting", "pressure_conservation"]


@dataclass(frozen=True)
class InverseDistanceWeighting:
    """Local Shepard interpolation.

    Attributes
    ----------
    neighbours
        Number k of nearest donors per receiver.
    power
        Exponent p of the weights 1 / d^p.
    minimum_normal_cosine
        With normals given, donors whose outward normal makes a cosine at or below this with the
        receiver's are skipped (0: only donors on the same side).
    """

    neighbours: int = 4
    power: float = 2.0
    minimum_normal_cosine: float = 0.0

    def __post_init__(self) -> None:
        if not (isinstance(self.neighbours, int) and 1 <= self.neighbours <= 1000):
            raise InputError("coupling.idw_neighbours", f"expected an integer in [1, 1000], got {self.neighbours!r}")
        if not (0.0 < self.power <= 16.0):
            raise InputError("coupling.idw_power", f"expected a power in (0, 16], got {self.power}")
        if not (-1.0 <= self.minimum_normal_cosine < 1.0):
            raise InputError(
                "coupling.idw_minimum_normal_cosine", f"expected a cosine in [-1, 1), got {self.minimum_normal_cosine}"
            )

    def prepared(
        self,
        donors: FloatArray,
        receivers: FloatArray,
        donor_normals: FloatArray | None = None,
        receiver_normals: FloatArray | None = None,
    ) -> LinearTransfer:
        """The weight matrix (n_receivers, n_donors) for fixed donor and receiver points (n, 3), m.

        Parameters
        ----------
        donors, receivers : (n, 3)
            Points, m.
        donor_normals, receiver_normals : (n, 3), optional
            Outward normals (any length); given both, only same-side donors are used.

        Notes
        -----
        A receiver that coincides with a donor (distance below 1e-12 of the donor cloud's size) takes
        that donor's value. A receiver with no same-side donor among its 8 k nearest falls back to
        its k nearest.
        """
        donor_points = np.asarray(donors, dtype=float)
        receiver_points = np.asarray(receivers, dtype=float)
        for name, points in (("donors", donor_points), ("receivers", receiver_points)):
            if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
                raise InputError(f"idw.{name}", f"expected a non-empty (n, 3) array, got shape {points.shape}")
        n_receivers = len(receiver_points)
        k = min(self.neighbours, len(donor_points))
        tree = cKDTree(donor_points)
        use_normals = donor_normals is not None and receiver_normals is not None
        candidates = min(8 * k, len(donor_points)) if use_normals else k
        distance, index = tree.query(receiver_points, k=candidates)
        distance = distance.reshape(n_receivers, candidates)
        index = index.reshape(n_receivers, candidates)
        if use_normals:
            donor_unit = _unit(donor_normals, len(donor_points), "idw.donor_normals")
            receiver_unit = _unit(receiver_normals, n_receivers, "idw.receiver_normals")
            cosine = np.einsum("rkc,rc->rk", donor_unit[index], receiver_unit)
            allowed = cosine > self.minimum_normal_cosine
            allowed[~allowed.any(axis=1)] = True  # no same-side donor nearby: plain nearest
            # Stable sort: allowed donors first, each group still by increasing distance.
            order = np.argsort(~allowed, axis=1, kind="stable")[:, :k]
            distance = np.take_along_axis(distance, order, axis=1)
            index = np.take_along_axis(index, order, axis=1)
            valid = np.take_along_axis(allowed, order, axis=1)
            valid[:, 0] = True
        else:
            valid = np.ones((n_receivers, k), dtype=bool)
        size = float(np.ptp(donor_points, axis=0).max()) or 1.0
        coincident = distance[:, 0] <= 1e-12 * size
        weights = np.zeros_like(distance)
        far = ~coincident
        weights[far] = np.where(valid[far], np.maximum(distance[far], 1e-300) ** -self.power, 0.0)
        weights[coincident, 0] = 1.0
        weights /= weights.sum(axis=1, keepdims=True)
        rows = np.repeat(np.arange(n_receivers), k)
        matrix = sparse.csr_array((weights.ravel(), (rows, index.ravel())), shape=(n_receivers, len(donor_points)))
        matrix.eliminate_zeros()
        return LinearTransfer(matrix)


def _unit(vectors: FloatArray | None, rows: int, name: str) -> FloatArray:
    array = np.asarray(vectors, dtype=float)
    if array.shape != (rows, 3):
        raise InputError(name, f"expected shape {(rows, 3)}, got {array.shape}")
    norm = np.linalg.norm(array, axis=1, keepdims=True)
    if np.any(norm == 0.0):
        raise InputError(name, "expected non-zero normals")
    return array / norm


@dataclass(frozen=True)
class ConservationErrors:
    """Relative differences between the loads of two discretisations of the same pressure field.

    Attributes
    ----------
    force
        |F_receiver - F_donor| / |F_donor| of the resultant pressure forces.
    moment
        |M_receiver - M_donor| / |M_donor| of the resultant moments about the reference point.
    torque
        Same for the component of the moment along +y (the torque about the span axis through the
        reference point).
    """

    force: float
    moment: float
    torque: float

    def as_dict(self, prefix: str = "") -> dict[str, float]:
        """``{prefix + "force_error": ..., ...}`` for history records."""
        return {
            f"{prefix}force_error": self.force,
            f"{prefix}moment_error": self.moment,
            f"{prefix}torque_error": self.torque,
        }


def _resultants(centers: FloatArray, area_vectors: FloatArray, pressure: FloatArray, point: FloatArray):
    forces = -np.asarray(pressure, dtype=float)[:, None] * np.asarray(area_vectors, dtype=float)
    moment = np.cross(np.asarray(centers, dtype=float) - point, forces).sum(axis=0)
    return forces.sum(axis=0), moment


def _relative(difference: FloatArray | float, reference: FloatArray | float) -> float:
    scale = float(np.linalg.norm(reference))
    return float(np.linalg.norm(difference)) / scale if scale > 0.0 else float(np.linalg.norm(difference))


def pressure_conservation(
    donor_centers: FloatArray,
    donor_area_vectors: FloatArray,
    donor_pressure: FloatArray,
    receiver_centers: FloatArray,
    receiver_area_vectors: FloatArray,
    receiver_pressure: FloatArray,
    moment_point: FloatArray,
) -> ConservationErrors:
    """Compare the resultant force and moment of a pressure field on two face sets.

    Parameters
    ----------
    donor_centers, donor_area_vectors : (n_donors, 3)
        Face centers (m) and outward area vectors (m^2) of the fluid faces.
    donor_pressure : (n_donors,)
        Pa.
    receiver_centers, receiver_area_vectors : (n_receivers, 3)
        Same for the structural faces.
    receiver_pressure : (n_receivers,)
        The transferred pressure, Pa.
    moment_point : (3,)
        Reference point of the moments, m.
    """
    point = np.asarray(moment_point, dtype=float)
    force_d, moment_d = _resultants(donor_centers, donor_area_vectors, donor_pressure, point)
    force_r, moment_r = _resultants(receiver_centers, receiver_area_vectors, receiver_pressure, point)
    return ConservationErrors(
        force=_relative(force_r - force_d, force_d),
        moment=_relative(moment_r - moment_d, moment_d),
        torque=_relative(moment_r[1] - moment_d[1], moment_d[1]),
    )
