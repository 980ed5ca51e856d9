"""The bend-twist ratio: the slope of a section's twist against its vertical displacement.

Seed paper §4.3 and Table 4 (A. Faye et al., J. Sailing Technology 9(1), 2024): the twist at the
measurement station plotted against its vertical displacement, over the alpha sweep (or over a family
of loads), is a straight line; its slope beta (deg/m) is the bend-twist ratio, 24.7 deg/m measured,
31.6 for the paper's 3D model and 35.2 for its 1D model. `fit_bend_twist` is its least-squares fit,
the one every model and study of foilfsi uses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from foiltools.errors import InputError

__all__ = ["BendTwistFit", "fit_bend_twist"]


@dataclass(frozen=True)
class BendTwistFit:
    """The least-squares line twist = beta w + intercept over a set of station responses.

    Attributes
    ----------
    ratio_deg_per_m
        beta, deg of twist (nose-up) per m of vertical displacement (up).
    intercept_deg
        Twist at zero displacement, deg.
    r_squared
        Coefficient of determination of the line (1: the points are on it).
    n_points
        Responses fitted.
    """

    ratio_deg_per_m: float
    intercept_deg: float
    r_squared: float
    n_points: int

    def as_record(self) -> dict[str, float]:
        """``beta_deg_per_m``, ``intercept_deg``, ``r_squared``, ``n_points``."""
        return {
            "beta_deg_per_m": self.ratio_deg_per_m,
            "intercept_deg": self.intercept_deg,
            "r_squared": self.r_squared,
            "n_points": self.n_points,
        }


def fit_bend_twist(vertical_displacements_m: ArrayLike, twists_deg: ArrayLike) -> BendTwistFit:
    """Fit the bend-twist line to station responses: minimise sum (t_i - beta w_i - c)^2.

    Parameters
    ----------
    vertical_displacements_m : (n,)
        Vertical displacements w_i of the station, m.
    twists_deg : (n,)
        Twists t_i of the station, deg.

    Raises
    ------
    InputError
        Fewer than two distinct finite displacements, or arrays of different lengths: the slope is not
        defined.
    """
    w = np.asarray(vertical_displacements_m, dtype=float)
    twist = np.asarray(twists_deg, dtype=float)
    if w.shape != twist.shape or w.ndim != 1:
        raise InputError(
            "bend-twist ratio", f"expected as many twists as displacements, got {w.shape} and {twist.shape}"
        )
    if not (np.all(np.isfinite(w)) and np.all(np.isfinite(twist))) or len(w) < 2 or np.ptp(w) == 0.0:
        raise InputError("bend-twist ratio", "needs at least two finite station responses with different displacements")
    slope, intercept = np.polyfit(w, twist, 1)
    residual = twist - (slope * w + intercept)
    spread = float(np.sum((twist - twist.mean()) ** 2))
    r_squared = 1.0 - float(np.sum(residual**2)) / spread if spread > 0.0 else 1.0
    return BendTwistFit(float(slope), float(intercept), r_squared, len(w))
