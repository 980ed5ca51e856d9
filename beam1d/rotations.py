"""Finite rotations: the exponential and logarithm of SO(3) and the tangent (Jacobian) operators.

Every function is batched over leading axes and **complex-analytic**: it uses no ``abs``, ``conj`` or
norms on the values it differentiates, so the geometrically nonlinear beam can take its tangent
stiffness by complex-step differentiation (Squire & Trapp, SIAM Review 40, 1998; Martins, Sturdza &
Alonso, ACM TOMS 29, 2003). Near the origin the trigonometric ratios are evaluated by their Taylor
series, elsewhere by the closed forms; branch choices look at real parts only.

Conventions: a rotation vector ``phi`` (..., 3) with angle a = |phi| maps to the rotation matrix
``exp(hat(phi)) = I + sin(a)/a hat(phi) + (1 - cos a)/a^2 hat(phi)^2`` (Rodrigues). The left Jacobian
J(phi) satisfies ``d exp(hat(phi)) exp(hat(phi))^T = hat(J(phi) d phi)``:
``J = I + (1 - cos a)/a^2 hat(phi) + (a - sin a)/a^3 hat(phi)^2`` and
``J^-1 = I - hat(phi)/2 + (1 - (a/2) cot(a/2))/a^2 hat(phi)^2``.
"""

from __future__ import annotations

from typing import overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from foiltools.arrays import FloatArray

__all__ = [
    "axial",
    "exp_map",
    "hat",
    "left_jacobian",
    "left_jacobian_inverse",
    "log_map",
    "rotation_about",
]

Array = NDArray[np.floating] | NDArray[np.complexfloating]
ComplexArray = NDArray[np.complexfloating]
# The public functions are typed by overloads: real float64 in, float64 out; complex in (a complex step),
# complex out; anything else array-like gives `Array`.

# Taylor coefficients in x = a^2 of the ratios below (used where |x| is small).
_SIN_OVER_A = (1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0, -1.0 / 39916800.0)
_A_MINUS_SIN_OVER_A3 = (1.0 / 6.0, -1.0 / 120.0, 1.0 / 5040.0, -1.0 / 362880.0, 1.0 / 39916800.0, -1.0 / 6227020800.0)
# (1 - (a/2) cot(a/2)) / a^2 from the Bernoulli numbers: -sum_n (-1)^n B_2n a^(2n-2) / (2n)!, n >= 1.
_INVERSE_JACOBIAN = (
    1.0 / 12.0,
    1.0 / 720.0,
    1.0 / 30240.0,
    1.0 / 1209600.0,
    1.0 / 47900160.0,
    691.0 / (2730.0 * 479001600.0),
)
# atan(sqrt(x)) / sqrt(x)
_ATAN_RATIO = (1.0, -1.0 / 3.0, 1.0 / 5.0, -1.0 / 7.0, 1.0 / 9.0, -1.0 / 11.0, 1.0 / 13.0)


def _series(x: Array, coefficients: tuple[float, ...]) -> Array:
    result = np.zeros_like(x) + coefficients[-1]
    for coefficient in coefficients[-2::-1]:
        result = result * x + coefficient
    return result


def _small(x: Array, threshold: float) -> NDArray[np.bool_]:
    return np.abs(np.real(x)) < threshold


def _sin_over_a(x: Array) -> Array:
    """sin(a)/a as a function of x = a^2."""
    small = _small(x, 1e-2)
    root = np.sqrt(np.where(small, 1.0, x))
    return np.where(small, _series(x, _SIN_OVER_A), np.sin(root) / root)


def _one_minus_cos_over_a2(x: Array) -> Array:
    """(1 - cos a)/a^2 = (sin(a/2)/(a/2))^2 / 2: no cancellation."""
    return 0.5 * _sin_over_a(0.25 * x) ** 2


def _a_minus_sin_over_a3(x: Array) -> Array:
    """(a - sin a)/a^3 as a function of x = a^2."""
    small = _small(x, 1e-1)
    safe = np.where(small, 1.0, x)
    return np.where(small, _series(x, _A_MINUS_SIN_OVER_A3), (1.0 - _sin_over_a(safe)) / safe)


def _inverse_jacobian_coefficient(x: Array) -> Array:
    """(1 - (a/2) cot(a/2))/a^2 as a function of x = a^2."""
    small = _small(x, 1e-1)
    safe = np.where(small, 1.0, x)
    half_cot = _sin_over_a(safe) / (2.0 * _one_minus_cos_over_a2(safe))  # (a/2) cot(a/2)
    return np.where(small, _series(x, _INVERSE_JACOBIAN), (1.0 - half_cot) / safe)


@overload
def hat(vector: FloatArray) -> FloatArray: ...
@overload
def hat(vector: ComplexArray) -> ComplexArray: ...
@overload
def hat(vector: ArrayLike) -> Array: ...
def hat(vector: ArrayLike) -> Array:
    """Skew matrices (..., 3, 3) with ``hat(v) @ w = v x w`` for vectors (..., 3)."""
    v = np.asarray(vector)
    skew = np.zeros((*v.shape[:-1], 3, 3), dtype=v.dtype)
    skew[..., 0, 1], skew[..., 0, 2] = -v[..., 2], v[..., 1]
    skew[..., 1, 0], skew[..., 1, 2] = v[..., 2], -v[..., 0]
    skew[..., 2, 0], skew[..., 2, 1] = -v[..., 1], v[..., 0]
    return skew


@overload
def axial(matrix: FloatArray) -> FloatArray: ...
@overload
def axial(matrix: ComplexArray) -> ComplexArray: ...
@overload
def axial(matrix: ArrayLike) -> Array: ...
def axial(matrix: ArrayLike) -> Array:
    """Axial vectors (..., 3) of the skew parts of matrices (..., 3, 3): ``axial(hat(v)) = v``."""
    m = np.asarray(matrix)
    return 0.5 * np.stack(
        [m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], axis=-1
    )


def _dot(a: Array, b: Array) -> Array:
    return np.einsum("...i,...i->...", a, b)


@overload
def exp_map(rotation_vector: FloatArray) -> FloatArray: ...
@overload
def exp_map(rotation_vector: ComplexArray) -> ComplexArray: ...
@overload
def exp_map(rotation_vector: ArrayLike) -> Array: ...
def exp_map(rotation_vector: ArrayLike) -> Array:
    """Rotation matrices (..., 3, 3) of rotation vectors (..., 3), rad (Rodrigues' formula)."""
    phi = np.asarray(rotation_vector)
    x = _dot(phi, phi)
    skew = hat(phi)
    identity = np.broadcast_to(np.eye(3), skew.shape)
    return (
        identity + _sin_over_a(x)[..., None, None] * skew + _one_minus_cos_over_a2(x)[..., None, None] * (skew @ skew)
    )


@overload
def log_map(rotation: FloatArray) -> FloatArray: ...
@overload
def log_map(rotation: ComplexArray) -> ComplexArray: ...
@overload
def log_map(rotation: ArrayLike) -> Array: ...
def log_map(rotation: ArrayLike) -> Array:
    """Rotation vectors (..., 3), angle in [0, pi], of rotation matrices (..., 3, 3).

    Uses v = axial(Q) = sin(a) n and cos(a) = (tr Q - 1)/2, so phi = (a / sin a) v with
    a = atan2(|v|, cos a). Angles within about 1e-4 rad of pi (only met by absolute rotations, never
    by the relative rotation of a beam element) take the axis from the symmetric part instead.
    """
    q = np.asarray(rotation)
    v = axial(q)
    cosine = 0.5 * (np.trace(q, axis1=-2, axis2=-1) - 1.0)
    sine_squared = _dot(v, v)
    forward = np.real(cosine) > 0.0
    # a < pi/2: a / sin(a) = h(s^2 / c^2) / c with h(x) = atan(sqrt(x)) / sqrt(x)
    safe_cosine = np.where(forward, cosine, 1.0)
    x = sine_squared / safe_cosine**2
    small = _small(x, 1e-3)
    safe_x = np.where(small, 1.0, x)
    root = np.sqrt(safe_x)
    ratio_forward = np.where(small, _series(x, _ATAN_RATIO), np.arctan(root) / root) / safe_cosine
    # a >= pi/2: a = pi - atan(s / -c)
    sine = np.sqrt(np.where(forward, 1.0, sine_squared))
    safe_sine = np.where(np.abs(np.real(sine)) > 1e-300, sine, 1.0)
    ratio_backward = (np.pi - np.arctan(safe_sine / np.where(forward, -1.0, -cosine))) / safe_sine
    phi = np.where(forward, ratio_forward, ratio_backward)[..., None] * v
    near_pi = (~forward) & (np.real(sine_squared) < 1e-8)
    if np.any(near_pi):
        phi = phi.copy(order="K")
        symmetric = 0.5 * (q[near_pi] + np.swapaxes(q[near_pi], -1, -2)) + np.eye(3)  # = 2 n n^T at a = pi
        column = np.argmax(np.real(np.diagonal(symmetric, axis1=-2, axis2=-1)), axis=-1)
        axis = np.take_along_axis(symmetric, column[..., None, None], axis=-1)[..., 0]
        axis = axis / np.sqrt(_dot(axis, axis))[..., None]
        sign = np.where(np.real(_dot(axis, v[near_pi])) < 0.0, -1.0, 1.0)
        angle = np.pi - np.arcsin(np.sqrt(sine_squared[near_pi]))
        phi[near_pi] = (sign * angle)[..., None] * axis
    return phi


@overload
def left_jacobian(rotation_vector: FloatArray) -> FloatArray: ...
@overload
def left_jacobian(rotation_vector: ComplexArray) -> ComplexArray: ...
@overload
def left_jacobian(rotation_vector: ArrayLike) -> Array: ...
def left_jacobian(rotation_vector: ArrayLike) -> Array:
    """J(phi) (..., 3, 3): the spatial spin of exp(hat(phi)) produced by d phi."""
    phi = np.asarray(rotation_vector)
    x = _dot(phi, phi)
    skew = hat(phi)
    identity = np.broadcast_to(np.eye(3), skew.shape)
    return (
        identity
        + _one_minus_cos_over_a2(x)[..., None, None] * skew
        + _a_minus_sin_over_a3(x)[..., None, None] * (skew @ skew)
    )


@overload
def left_jacobian_inverse(rotation_vector: FloatArray) -> FloatArray: ...
@overload
def left_jacobian_inverse(rotation_vector: ComplexArray) -> ComplexArray: ...
@overload
def left_jacobian_inverse(rotation_vector: ArrayLike) -> Array: ...
def left_jacobian_inverse(rotation_vector: ArrayLike) -> Array:
    """J(phi)^-1 (..., 3, 3): d phi produced by a spatial spin of exp(hat(phi))."""
    phi = np.asarray(rotation_vector)
    x = _dot(phi, phi)
    skew = hat(phi)
    identity = np.broadcast_to(np.eye(3), skew.shape)
    return identity - 0.5 * skew + _inverse_jacobian_coefficient(x)[..., None, None] * (skew @ skew)


def rotation_about(axis: ArrayLike, angle: float) -> FloatArray:
    """Rotation matrix (3, 3) by ``angle`` (rad, right-handed) about the unit vector ``axis``."""
    direction = np.asarray(axis, dtype=float)
    direction = direction / np.linalg.norm(direction)
    return np.asarray(exp_map(angle * direction), dtype=float)
