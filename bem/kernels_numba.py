"""Compiled (numba) influence kernels: the formulas of `bem.kernels`, parallel over field points.

Imported lazily (only when the `KernelBackend.NUMBA` backend is used); compiled on first use and cached
on disk (``cache=True``). `potential_influence` and `velocity_influence` have the signatures of their
numpy counterparts, and the tests check that both give the same numbers. Products with source weights
are accumulated inside the loop, so the source matrix is never stored when only S @ sigma is needed.

Speed (the FSI re-solve rebuilds every block that involves the foil): each field point is treated in
two passes over the panels. The first evaluates the multipole far field of *every* panel in one
branch-free loop over unit-stride panel data (`_far_table`), which LLVM compiles to SIMD code, and
flags the near panels; the second overwrites the near panels with the exact formulas. Results go
through a row buffer, so the outputs may be blocks of a larger matrix (the solver writes into its
system matrix in place). Compiled with ``error_model="numpy"``: no zero-division checks in the loops
(the far-field values of near panels may be infinite before they are overwritten).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from bem.kernels import IN_PLANE_TOLERANCE, PanelGeometry

__all__ = ["add_upstream_difference", "free_surface_rows", "potential_influence", "velocity_influence"]

# Source output modes.
_NONE, _MATRIX, _PRODUCT = 0, 1, 2


@numba.njit(cache=True, inline="always", error_model="numpy")
def _triangle_solid_angle(ax, ay, az, la, bx, by, bz, lb, cx, cy, cz, lc):
    """Van Oosterom-Strackee solid angle of the triangle (a, b, c) seen from the origin (vectors, lengths)."""
    numerator = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)
    denominator = la * lb * lc + (ax * bx + ay * by + az * bz) * lc + (ax * cx + ay * cy + az * cz) * lb
    denominator += (bx * cx + by * cy + bz * cz) * la
    return 2.0 * math.atan2(numerator, denominator)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _doublet_exact(px, py, pz, z, corners, valid, diameter):
    if abs(z) <= IN_PLANE_TOLERANCE * diameter:
        return 0.0
    # Corner vectors and distances once: corners 0 and 2 belong to both triangles (0, 1, 2), (0, 2, 3).
    x0, y0, z0 = corners[0, 0] - px, corners[0, 1] - py, corners[0, 2] - pz
    x1, y1, z1 = corners[1, 0] - px, corners[1, 1] - py, corners[1, 2] - pz
    x2, y2, z2 = corners[2, 0] - px, corners[2, 1] - py, corners[2, 2] - pz
    x3, y3, z3 = corners[3, 0] - px, corners[3, 1] - py, corners[3, 2] - pz
    l0 = math.sqrt(x0 * x0 + y0 * y0 + z0 * z0)
    l1 = math.sqrt(x1 * x1 + y1 * y1 + z1 * z1)
    l2 = math.sqrt(x2 * x2 + y2 * y2 + z2 * z2)
    l3 = math.sqrt(x3 * x3 + y3 * y3 + z3 * z3)
    total = 0.0
    if valid[0] > 0.0:
        total += _triangle_solid_angle(x0, y0, z0, l0, x1, y1, z1, l1, x2, y2, z2, l2)
    if valid[1] > 0.0:
        total += _triangle_solid_angle(x0, y0, z0, l0, x2, y2, z2, l2, x3, y3, z3, l3)
    return -total


@numba.njit(cache=True, inline="always", error_model="numpy")
def _edge_sums(x, y, z, local, edges, diameter):
    """(sum h_k L_k, sum ux_k L_k, sum uy_k L_k) over the four edges of the projected panel.

    ``edges`` (4, 3) holds each edge's length and unit direction (ux, uy) (`_edge_table`); the four
    corner distances are computed once and shared by the two edges that meet at each corner.
    """
    z2 = z * z
    r0 = math.sqrt((x - local[0, 0]) ** 2 + (y - local[0, 1]) ** 2 + z2)
    r1 = math.sqrt((x - local[1, 0]) ** 2 + (y - local[1, 1]) ** 2 + z2)
    r2 = math.sqrt((x - local[2, 0]) ** 2 + (y - local[2, 1]) ** 2 + z2)
    r3 = math.sqrt((x - local[3, 0]) ** 2 + (y - local[3, 1]) ** 2 + z2)
    sum_h = 0.0
    sum_ux = 0.0
    sum_uy = 0.0
    for k in range(4):
        length = edges[k, 0]
        if length <= 1e-12 * diameter:
            continue
        if k == 0:
            start, end = r0, r1
        elif k == 1:
            start, end = r1, r2
        elif k == 2:
            start, end = r2, r3
        else:
            start, end = r3, r0
        gap = start + end - length
        if gap < 1e-300:
            gap = 1e-300
        log_term = math.log1p(2.0 * length / gap)
        ux, uy = edges[k, 1], edges[k, 2]
        sum_h += -((x - local[k, 0]) * uy - (y - local[k, 1]) * ux) * log_term
        sum_ux += ux * log_term
        sum_uy += uy * log_term
    return sum_h, sum_ux, sum_uy


def _edge_table(geometry: PanelGeometry) -> np.ndarray:
    """(n, 4, 3): length and unit direction (ux, uy) of each projected edge k -> k + 1 (local frame)."""
    local = geometry.local_corners
    dx = np.roll(local[:, :, 0], -1, axis=1) - local[:, :, 0]
    dy = np.roll(local[:, :, 1], -1, axis=1) - local[:, :, 1]
    length = np.sqrt(dx * dx + dy * dy)
    safe = np.where(length > 0.0, length, 1.0)
    return np.ascontiguousarray(np.stack([length, dx / safe, dy / safe], axis=-1))


# Rows of the far-field table (`_far_table`): one contiguous array per panel quantity, so the far-field
# loop over panels reads unit-stride data and compiles to SIMD code.
_CX, _CY, _CZ, _NX, _NY, _NZ, _AREA, _TRACE, _LIMIT2 = range(9)
_MOMENTS = 9  # rows 9..17: the second moments M[a, b] in row-major order
_TABLE_ROWS = 18


def _far_table(geometry: PanelGeometry, factor: float) -> np.ndarray:
    """(18, n) C-contiguous: centroid, normal, area, trace, (factor d)^2 (+inf when exact), moments."""
    n = geometry.n_panels
    table = np.empty((_TABLE_ROWS, n))
    table[_CX : _CZ + 1] = geometry.centers.T
    table[_NX : _NZ + 1] = geometry.normals.T
    table[_AREA] = geometry.areas
    table[_TRACE] = geometry.moment_traces
    if factor > 0.0:
        limit = factor * geometry.diameters
        table[_LIMIT2] = limit * limit
    else:  # exact everywhere: no criterion exceeds +inf
        table[_LIMIT2] = np.inf
    table[_MOMENTS:] = geometry.moments.reshape(n, 9).T
    return table


@numba.njit(cache=True, inline="always", error_model="numpy")
def _far_moment_terms(rx, ry, rz, table, j):
    """(M R) components and G = 3 R.M.R - R^2 t of panel j ."""
    mx = table[_MOMENTS + 0, j] * rx + table[_MOMENTS + 1, j] * ry + table[_MOMENTS + 2, j] * rz
    my = table[_MOMENTS + 3, j] * rx + table[_MOMENTS + 4, j] * ry + table[_MOMENTS + 5, j] * rz
    mz = table[_MOMENTS + 6, j] * rx + table[_MOMENTS + 7, j] * ry + table[_MOMENTS + 8, j] * rz
    g_term = 3.0 * (rx * mx + ry * my + rz * mz) - (rx * rx + ry * ry + rz * rz) * table[_TRACE, j]
    return mx, my, mz, g_term


# Far-field passes: one loop over all panels per field point, without branches, so that it compiles to
# SIMD code; near panels get values too (finite or not) and are overwritten by the exact pass. The
# variants differ only in the outputs they fill (separate loops keep each one branch-free).


@numba.njit(cache=True, inline="always", error_model="numpy")
def _potential_far_terms(px, py, pz, tx, ty, tz, table, j):
    rx, ry, rz = px - table[_CX, j], py - table[_CY, j], pz - table[_CZ, j]
    distance2 = rx * rx + ry * ry + rz * rz
    along = rx * tx + ry * ty + rz * tz
    criterion = distance2 - along * along
    z = rx * table[_NX, j] + ry * table[_NY, j] + rz * table[_NZ, j]
    inverse = 1.0 / math.sqrt(distance2)  # one division per pair: the divider bounds this loop
    inverse2 = inverse * inverse
    inverse3 = inverse2 * inverse
    _, _, _, g_term = _far_moment_terms(rx, ry, rz, table, j)
    return not (criterion > table[_LIMIT2, j]), z, inverse, inverse2, inverse3, g_term


@numba.njit(cache=True, error_model="numpy")
def _far_potential_both(px, py, pz, tx, ty, tz, table, source_scale, scale, row_s, row_d, near):
    for j in range(table.shape[1]):
        is_near, z, inverse, inverse2, inverse3, g_term = _potential_far_terms(px, py, pz, tx, ty, tz, table, j)
        near[j] = is_near
        area = table[_AREA, j]
        row_s[j] = source_scale * (area * inverse + 0.5 * g_term * inverse3 * inverse2)
        inverse5 = inverse3 * inverse2
        row_d[j] = scale * z * (area * inverse3 + table[_TRACE, j] * inverse5 + 2.5 * g_term * inverse5 * inverse2)


@numba.njit(cache=True, error_model="numpy")
def _far_potential_source(px, py, pz, tx, ty, tz, table, source_scale, row_s, near):
    for j in range(table.shape[1]):
        is_near, _, inverse, inverse2, inverse3, g_term = _potential_far_terms(px, py, pz, tx, ty, tz, table, j)
        near[j] = is_near
        row_s[j] = source_scale * (table[_AREA, j] * inverse + 0.5 * g_term * inverse3 * inverse2)


@numba.njit(cache=True, error_model="numpy")
def _far_potential_doublet(px, py, pz, tx, ty, tz, table, scale, row_d, near):
    for j in range(table.shape[1]):
        is_near, z, _, inverse2, inverse3, g_term = _potential_far_terms(px, py, pz, tx, ty, tz, table, j)
        near[j] = is_near
        inverse5 = inverse3 * inverse2
        row_d[j] = (
            scale * z * (table[_AREA, j] * inverse3 + table[_TRACE, j] * inverse5 + 2.5 * g_term * inverse5 * inverse2)
        )


@numba.njit(cache=True, inline="always", error_model="numpy")
def _velocity_far_terms(px, py, pz, ux, uy, uz, table, j):
    rx, ry, rz = px - table[_CX, j], py - table[_CY, j], pz - table[_CZ, j]
    distance2 = rx * rx + ry * ry + rz * rz
    z = rx * table[_NX, j] + ry * table[_NY, j] + rz * table[_NZ, j]
    normal_dot = table[_NX, j] * ux + table[_NY, j] * uy + table[_NZ, j] * uz
    along = rx * ux + ry * uy + rz * uz
    inverse = 1.0 / math.sqrt(distance2)
    inverse2 = inverse * inverse
    inverse3 = inverse2 * inverse
    inverse5 = inverse3 * inverse2
    inverse7 = inverse5 * inverse2
    mx, my, mz, g_term = _far_moment_terms(rx, ry, rz, table, j)
    moment_u = mx * ux + my * uy + mz * uz
    is_near = not (distance2 > table[_LIMIT2, j])
    return is_near, z, normal_dot, along, inverse2, inverse3, inverse5, inverse7, moment_u, g_term


@numba.njit(cache=True, inline="always", error_model="numpy")
def _velocity_far_source(table, j, along, inverse3, inverse5, inverse7, moment_u, g_term):
    trace = table[_TRACE, j]
    value = -table[_AREA, j] * along * inverse3 + (3.0 * moment_u - trace * along) * inverse5
    value -= 2.5 * g_term * along * inverse7
    return value


@numba.njit(cache=True, inline="always", error_model="numpy")
def _velocity_far_doublet(table, j, z, normal_dot, along, inverse2, inverse3, inverse5, inverse7, moment_u, g_term):
    area, trace = table[_AREA, j], table[_TRACE, j]
    factor_f = area * inverse3 + trace * inverse5 + 2.5 * g_term * inverse7
    gradient_f_u = -3.0 * area * along * inverse5 - 5.0 * trace * along * inverse7
    gradient_f_u += 2.5 * (
        (6.0 * moment_u - 2.0 * trace * along) * inverse7 - 7.0 * g_term * along * inverse7 * inverse2
    )
    return normal_dot * factor_f + z * gradient_f_u


@numba.njit(cache=True, error_model="numpy")
def _far_velocity_both(px, py, pz, ux, uy, uz, table, source_scale, scale, row_s, row_d, near):
    for j in range(table.shape[1]):
        terms = _velocity_far_terms(px, py, pz, ux, uy, uz, table, j)
        is_near, z, normal_dot, along, inverse2, inverse3, inverse5, inverse7, moment_u, g_term = terms
        near[j] = is_near
        row_s[j] = source_scale * _velocity_far_source(table, j, along, inverse3, inverse5, inverse7, moment_u, g_term)
        row_d[j] = scale * _velocity_far_doublet(
            table, j, z, normal_dot, along, inverse2, inverse3, inverse5, inverse7, moment_u, g_term
        )


@numba.njit(cache=True, error_model="numpy")
def _far_velocity_source(px, py, pz, ux, uy, uz, table, source_scale, row_s, near):
    for j in range(table.shape[1]):
        terms = _velocity_far_terms(px, py, pz, ux, uy, uz, table, j)
        is_near, _, _, along, _, inverse3, inverse5, inverse7, moment_u, g_term = terms
        near[j] = is_near
        row_s[j] = source_scale * _velocity_far_source(table, j, along, inverse3, inverse5, inverse7, moment_u, g_term)


@numba.njit(cache=True, error_model="numpy")
def _far_velocity_doublet(px, py, pz, ux, uy, uz, table, scale, row_d, near):
    for j in range(table.shape[1]):
        terms = _velocity_far_terms(px, py, pz, ux, uy, uz, table, j)
        is_near, z, normal_dot, along, inverse2, inverse3, inverse5, inverse7, moment_u, g_term = terms
        near[j] = is_near
        row_d[j] = scale * _velocity_far_doublet(
            table, j, z, normal_dot, along, inverse2, inverse3, inverse5, inverse7, moment_u, g_term
        )


@numba.njit(cache=True, error_model="numpy")
def _near_potential(
    px,
    py,
    pz,
    table,
    first,
    second,
    corners,
    local,
    edges,
    diameters,
    valid,
    want_s,
    want_d,
    source_scale,
    scale,
    row_s,
    row_d,
    near,
):
    """Exact S and D of the near panels into the row buffers."""
    for j in range(len(near)):
        if not near[j]:
            continue
        rx, ry, rz = px - table[_CX, j], py - table[_CY, j], pz - table[_CZ, j]
        z = rx * table[_NX, j] + ry * table[_NY, j] + rz * table[_NZ, j]
        doublet = _doublet_exact(px, py, pz, z, corners[j], valid[j], diameters[j])
        if want_d:
            row_d[j] = scale * doublet
        if want_s:
            x = rx * first[j, 0] + ry * first[j, 1] + rz * first[j, 2]
            y = rx * second[j, 0] + ry * second[j, 1] + rz * second[j, 2]
            sum_h, _, _ = _edge_sums(x, y, z, local[j], edges[j], diameters[j])
            value = sum_h - z * doublet
            row_s[j] = source_scale * value


@numba.njit(cache=True, error_model="numpy")
def _near_velocity(
    px,
    py,
    pz,
    ux,
    uy,
    uz,
    table,
    first,
    second,
    corners,
    local,
    edges,
    diameters,
    valid,
    want_s,
    want_d,
    source_scale,
    scale,
    row_s,
    row_d,
    near,
):
    """Exact u . grad S and u . grad D of the near panels into the row buffers."""
    for j in range(len(near)):
        if not near[j]:
            continue
        rx, ry, rz = px - table[_CX, j], py - table[_CY, j], pz - table[_CZ, j]
        z = rx * table[_NX, j] + ry * table[_NY, j] + rz * table[_NZ, j]
        normal_dot = table[_NX, j] * ux + table[_NY, j] * uy + table[_NZ, j] * uz
        if want_s:
            x = rx * first[j, 0] + ry * first[j, 1] + rz * first[j, 2]
            y = rx * second[j, 0] + ry * second[j, 1] + rz * second[j, 2]
            _, sum_ux, sum_uy = _edge_sums(x, y, z, local[j], edges[j], diameters[j])
            doublet = _doublet_exact(px, py, pz, z, corners[j], valid[j], diameters[j])
            first_dot = first[j, 0] * ux + first[j, 1] * uy + first[j, 2] * uz
            second_dot = second[j, 0] * ux + second[j, 1] * uy + second[j, 2] * uz
            value = -sum_uy * first_dot + sum_ux * second_dot - doublet * normal_dot
            row_s[j] = source_scale * value
        if want_d:
            row_d[j] = -scale * _vortex_ring(px, py, pz, ux, uy, uz, corners[j])


@numba.njit(parallel=True, cache=True, error_model="numpy")
def _potential_kernel(
    points,
    axes,
    table,
    first,
    second,
    corners,
    local,
    edges,
    diameters,
    valid,
    source_mode,
    want_d,
    weights,
    scale,
    out_s,
    row_s0,
    column_s0,
    out_d,
    row_d0,
    column_d0,
    out_product,
):
    """Source/doublet potentials: far-field pass over all panels, then the exact near field."""
    m = points.shape[0]
    n = table.shape[1]
    want_s = source_mode != _NONE
    for i in numba.prange(m):
        px, py, pz = points[i, 0], points[i, 1], points[i, 2]
        tx, ty, tz = axes[i, 0], axes[i, 1], axes[i, 2]
        row_s = np.empty(n if want_s else 1)
        row_d = np.empty(n if want_d else 1)
        near = np.empty(n, dtype=np.bool_)
        source_scale = scale if source_mode == _MATRIX else 1.0
        if want_s and want_d:
            _far_potential_both(px, py, pz, tx, ty, tz, table, source_scale, scale, row_s, row_d, near)
        elif want_s:
            _far_potential_source(px, py, pz, tx, ty, tz, table, source_scale, row_s, near)
        elif want_d:
            _far_potential_doublet(px, py, pz, tx, ty, tz, table, scale, row_d, near)
        _near_potential(
            px,
            py,
            pz,
            table,
            first,
            second,
            corners,
            local,
            edges,
            diameters,
            valid,
            want_s,
            want_d,
            source_scale,
            scale,
            row_s,
            row_d,
            near,
        )
        if source_mode == _PRODUCT:
            accumulated = 0.0
            for j in range(n):
                accumulated += row_s[j] * weights[j]
            out_product[i] = scale * accumulated
        elif source_mode == _MATRIX:
            for j in range(n):
                out_s[row_s0 + i, column_s0 + j] = row_s[j]
        if want_d:
            for j in range(n):
                out_d[row_d0 + i, column_d0 + j] = row_d[j]


@numba.njit(parallel=True, cache=True, error_model="numpy")
def _velocity_kernel(
    points,
    directions,
    table,
    first,
    second,
    corners,
    local,
    edges,
    diameters,
    valid,
    source_mode,
    want_d,
    weights,
    scale,
    out_s,
    row_s0,
    column_s0,
    out_d,
    row_d0,
    column_d0,
    out_product,
):
    """Velocity kernels in two passes per field point, as `_potential_kernel`."""
    m = points.shape[0]
    n = table.shape[1]
    want_s = source_mode != _NONE
    for i in numba.prange(m):
        px, py, pz = points[i, 0], points[i, 1], points[i, 2]
        ux, uy, uz = directions[i, 0], directions[i, 1], directions[i, 2]
        row_s = np.empty(n if want_s else 1)
        row_d = np.empty(n if want_d else 1)
        near = np.empty(n, dtype=np.bool_)
        source_scale = scale if source_mode == _MATRIX else 1.0
        if want_s and want_d:
            _far_velocity_both(px, py, pz, ux, uy, uz, table, source_scale, scale, row_s, row_d, near)
        elif want_s:
            _far_velocity_source(px, py, pz, ux, uy, uz, table, source_scale, row_s, near)
        elif want_d:
            _far_velocity_doublet(px, py, pz, ux, uy, uz, table, scale, row_d, near)
        _near_velocity(
            px,
            py,
            pz,
            ux,
            uy,
            uz,
            table,
            first,
            second,
            corners,
            local,
            edges,
            diameters,
            valid,
            want_s,
            want_d,
            source_scale,
            scale,
            row_s,
            row_d,
            near,
        )
        if source_mode == _PRODUCT:
            accumulated = 0.0
            for j in range(n):
                accumulated += row_s[j] * weights[j]
            out_product[i] = scale * accumulated
        elif source_mode == _MATRIX:
            for j in range(n):
                out_s[row_s0 + i, column_s0 + j] = row_s[j]
        if want_d:
            for j in range(n):
                out_d[row_d0 + i, column_d0 + j] = row_d[j]


@numba.njit(cache=True, error_model="numpy")
def _far_free_surface(
    px,
    py,
    pz,
    tx,
    ty,
    tz,
    ux,
    uy,
    uz,
    table,
    scale,
    potential_s,
    potential_d,
    potential_near,
    vertical_s,
    vertical_d,
    vertical_near,
):
    """`_far_potential_both` (line criterion along t) and `_far_velocity_both` (along u) in one loop: the
    same operations, with the distance, its powers and the moment terms computed once per pair.
    """
    for j in range(table.shape[1]):
        rx, ry, rz = px - table[_CX, j], py - table[_CY, j], pz - table[_CZ, j]
        distance2 = rx * rx + ry * ry + rz * rz
        along_line = rx * tx + ry * ty + rz * tz
        potential_near[j] = not (distance2 - along_line * along_line > table[_LIMIT2, j])
        vertical_near[j] = not (distance2 > table[_LIMIT2, j])
        z = rx * table[_NX, j] + ry * table[_NY, j] + rz * table[_NZ, j]
        normal_dot = table[_NX, j] * ux + table[_NY, j] * uy + table[_NZ, j] * uz
        along = rx * ux + ry * uy + rz * uz
        inverse = 1.0 / math.sqrt(distance2)
        inverse2 = inverse * inverse
        inverse3 = inverse2 * inverse
        inverse5 = inverse3 * inverse2
        inverse7 = inverse5 * inverse2
        mx, my, mz, g_term = _far_moment_terms(rx, ry, rz, table, j)
        moment_u = mx * ux + my * uy + mz * uz
        area = table[_AREA, j]
        potential_s[j] = area * inverse + 0.5 * g_term * inverse3 * inverse2
        potential_d[j] = (
            scale * z * (area * inverse3 + table[_TRACE, j] * inverse5 + 2.5 * g_term * inverse5 * inverse2)
        )
        vertical_s[j] = _velocity_far_source(table, j, along, inverse3, inverse5, inverse7, moment_u, g_term)
        vertical_d[j] = scale * _velocity_far_doublet(
            table, j, z, normal_dot, along, inverse2, inverse3, inverse5, inverse7, moment_u, g_term
        )


@numba.njit(cache=True, inline="always", error_model="numpy")
def _exact_free_surface(px, py, pz, ux, uy, uz, panels, scale, rows):
    """The exact potential and vertical-velocity kernels of the near panels flagged in ``rows``."""
    table, first, second, corners, local, edges, diameters, valid = panels
    potential_s, potential_d, potential_near, vertical_s, vertical_d, vertical_near = rows
    _near_potential(
        px,
        py,
        pz,
        table,
        first,
        second,
        corners,
        local,
        edges,
        diameters,
        valid,
        True,
        True,
        1.0,
        scale,
        potential_s,
        potential_d,
        potential_near,
    )
    _near_velocity(
        px,
        py,
        pz,
        ux,
        uy,
        uz,
        table,
        first,
        second,
        corners,
        local,
        edges,
        diameters,
        valid,
        True,
        True,
        1.0,
        scale,
        vertical_s,
        vertical_d,
        vertical_near,
    )


@numba.njit(cache=True, inline="always", error_model="numpy")
def _free_surface_point(points, axes, directions, k, panels, scale, rows):
    """S and scale D (far-field test across the line along axes[k]) and u . grad S, scale u . grad D (u =
    directions[k]) of every panel at point k into the six buffers of ``rows``: far pass, then near panels.
    """
    potential_s, potential_d, potential_near, vertical_s, vertical_d, vertical_near = rows
    px, py, pz = points[k, 0], points[k, 1], points[k, 2]
    ux, uy, uz = directions[k, 0], directions[k, 1], directions[k, 2]
    _far_free_surface(
        px,
        py,
        pz,
        axes[k, 0],
        axes[k, 1],
        axes[k, 2],
        ux,
        uy,
        uz,
        panels[0],
        scale,
        potential_s,
        potential_d,
        potential_near,
        vertical_s,
        vertical_d,
        vertical_near,
    )
    _exact_free_surface(px, py, pz, ux, uy, uz, panels, scale, rows)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _weighted_sum(row, weights):
    """sum_j row[j] weights[j], in index order."""
    accumulated = 0.0
    for j in range(len(row)):
        accumulated += row[j] * weights[j]
    return accumulated


@numba.njit(cache=True, inline="always", error_model="numpy")
def _store_row(row, out, out_row, column0):
    """out[out_row, column0 + j] = row[j]."""
    for j in range(len(row)):
        out[out_row, column0 + j] = row[j]


@numba.njit(cache=True, inline="always", error_model="numpy")
def _condition_row(i, line_start, potential_d, vertical_d, stencil, terms, potentials, row0, column0):
    """The free-surface row of point i of a grid line in place of vertical_d: vertical_term dphi/dz +
    speed_term D phi + potential_term phi, with D phi from the potential rows of the stencil's upstream
    points of the same line, already stored in ``potentials[row0 + line_start + source, column0:]``.
    """
    stencil_weights, stencil_sources = stencil
    speed_term, vertical_term, potential_term = terms
    n = len(vertical_d)
    for j in range(n):
        vertical_d[j] = vertical_term * vertical_d[j]
    if speed_term != 0.0:
        for s in range(4):
            weight = speed_term * stencil_weights[i, s]
            source = line_start + stencil_sources[i, s]
            for j in range(n):
                vertical_d[j] += weight * potentials[row0 + source, column0 + j]
    if potential_term != 0.0:
        for j in range(n):
            vertical_d[j] += potential_term * potential_d[j]


@numba.njit(parallel=True, cache=True, error_model="numpy")
def _free_surface_rows_kernel(
    points,
    axes,
    directions,
    table,
    first,
    second,
    corners,
    local,
    edges,
    diameters,
    valid,
    weights,
    scale,
    stencil_weights,
    stencil_sources,
    nx,
    speed_term,
    vertical_term,
    potential_term,
    out_potential,
    potential_row0,
    potential_column0,
    out_rows,
    rows_row0,
    rows_column0,
    known_potential,
    known_vertical,
):
    """One pass over the free-surface points, grid line by grid line (a line per thread, in x order, so
    the upstream points of each stencil have just been computed and are still in cache).

    Per point: the kernels of every panel (`_free_surface_point`), the known sources' products, the
    potential row, then the condition's row (`_condition_row`). The helpers are inlined into this
    kernel (``inline="always"``): the compiled code, its compile time and its speed are those of one
    function.
    """
    m = points.shape[0]
    n = table.shape[1]
    panels = (table, first, second, corners, local, edges, diameters, valid)
    stencil = (stencil_weights, stencil_sources)
    terms = (speed_term, vertical_term, potential_term)
    for line in numba.prange(m // nx):
        potential_s, potential_d, vertical_s, vertical_d = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
        potential_near, vertical_near = np.empty(n, dtype=np.bool_), np.empty(n, dtype=np.bool_)
        rows = (potential_s, potential_d, potential_near, vertical_s, vertical_d, vertical_near)
        for i in range(nx):
            k = line * nx + i
            _free_surface_point(points, axes, directions, k, panels, scale, rows)
            known_potential[k] = scale * _weighted_sum(potential_s, weights)
            known_vertical[k] = scale * _weighted_sum(vertical_s, weights)
            _store_row(potential_d, out_potential, potential_row0 + k, potential_column0)
            _condition_row(
                i, line * nx, potential_d, vertical_d, stencil, terms, out_potential, potential_row0, potential_column0
            )
            _store_row(vertical_d, out_rows, rows_row0 + k, rows_column0)


@numba.njit(cache=True, inline="always", error_model="numpy")
def _vortex_ring(px, py, pz, ux, uy, uz, corners):
    """U . (Biot-Savart sum over the four edges of the panel's unit vortex ring), without the sign."""
    total = 0.0
    for k in range(4):
        k1 = (k + 1) % 4
        r1x, r1y, r1z = px - corners[k, 0], py - corners[k, 1], pz - corners[k, 2]
        r2x, r2y, r2z = px - corners[k1, 0], py - corners[k1, 1], pz - corners[k1, 2]
        ex = corners[k1, 0] - corners[k, 0]
        ey = corners[k1, 1] - corners[k, 1]
        ez = corners[k1, 2] - corners[k, 2]
        cx = r1y * r2z - r1z * r2y
        cy = r1z * r2x - r1x * r2z
        cz = r1x * r2y - r1y * r2x
        cross2 = cx * cx + cy * cy + cz * cz
        n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
        n2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
        length2 = ex * ex + ey * ey + ez * ez
        if cross2 <= 1e-24 * (length2 * (n1 * n2 + 1e-300)) or n1 <= 0.0 or n2 <= 0.0:
            continue
        ratio = (ex * r1x + ey * r1y + ez * r1z) / n1 - (ex * r2x + ey * r2y + ez * r2z) / n2
        total += (cx * ux + cy * uy + cz * uz) * ratio / cross2
    return total


def _input(array, dtype=np.float64) -> np.ndarray:
    """A C-contiguous read-only view (a copy only when needed) of a kernel input.

    numba types read-only and writeable arrays differently: handing every input over read-only keeps
    one compiled specialisation per kernel whatever the caller's arrays (mesh data are read-only,
    computed points are not), so the benchmark's warm-up compiles everything.
    """
    view = np.ascontiguousarray(array, dtype=dtype).view()
    view.flags.writeable = False
    return view


def _arguments(geometry: PanelGeometry, factor: float):
    fields = (
        _far_table(geometry, float(factor)),
        geometry.first_axes,
        geometry.second_axes,
        geometry.corners,
        geometry.local_corners,
        _edge_table(geometry),
        geometry.diameters,
        geometry.triangle_valid,
    )
    return tuple(_input(field) for field in fields)


class _Block:
    """An (m, n) output handed to the kernels as a block of a C-contiguous base array.

    The kernels write ``base[row + i, column + j]``, so a block of the solver's matrix is filled in
    place and every call compiles to the same (C layout) specialisation. An array that is not such a
    block gets a scratch base that `finished` copies back.
    """

    def __init__(self, name: str, array, m: int, n: int) -> None:
        if array is None:
            array = np.empty((m, n))
        elif array.shape != (m, n) or array.dtype != np.float64 or not array.flags.writeable:
            raise ValueError(f"{name} must be a writeable float64 array of shape ({m}, {n})")
        self.array = array
        located = _located(array)
        self.copy_back = located is None
        self.base: np.ndarray  # the array itself, the matrix it is a block of, or a scratch base
        self.base, self.row, self.column = (np.empty((m, n)), 0, 0) if located is None else located

    @classmethod
    def unused(cls) -> _Block:
        return cls("unused", np.empty((1, 1)), 1, 1)

    @property
    def arguments(self) -> tuple[np.ndarray, int, int]:
        return self.base, self.row, self.column

    def finished(self) -> np.ndarray:
        if self.copy_back:
            self.array[...] = self.base
        return self.array


def _located(array: np.ndarray) -> tuple[np.ndarray, int, int] | None:
    """(base, row, column) when ``array`` is a block of a C-contiguous 2D float64 array, else None."""
    if array.flags.c_contiguous:
        return array, 0, 0
    base = array.base
    if not (isinstance(base, np.ndarray) and base.ndim == 2 and base.dtype == array.dtype and base.flags.c_contiguous):
        return None
    if array.strides != base.strides:
        return None
    offset = array.__array_interface__["data"][0] - base.__array_interface__["data"][0]
    if offset < 0 or offset % array.itemsize:
        return None
    row, column = divmod(offset // array.itemsize, base.shape[1])
    if row + array.shape[0] > base.shape[0] or column + array.shape[1] > base.shape[1]:
        return None
    return base, row, column


def _outputs(m, n, source, doublet, source_weights, out_source, out_doublet):
    if not source:
        mode, out_s, weights, product = _NONE, _Block.unused(), _input(np.zeros(1)), np.empty(1)
    elif source_weights is None:
        out_s = _Block("out_source", out_source, m, n)
        mode, weights, product = _MATRIX, _input(np.zeros(1)), np.empty(1)
    else:
        weights = _input(np.reshape(source_weights, -1))
        if weights.shape != (n,):
            raise ValueError(f"source_weights must have shape ({n},), got {weights.shape}")
        mode, out_s, product = _PRODUCT, _Block.unused(), np.empty(m)
    out_d = _Block("out_doublet", out_doublet, m, n) if doublet else _Block.unused()
    return mode, out_s, weights, product, out_d


def _returned(mode, out_s, product, doublet, out_d):
    source_result = None if mode == _NONE else (out_s.finished() if mode == _MATRIX else product)
    return source_result, (out_d.finished() if doublet else None)


def potential_influence(
    points,
    geometry,
    *,
    source=True,
    doublet=True,
    line_axes=None,
    far_field_factor=3.0,
    source_weights=None,
    scale=1.0,
    out_source=None,
    out_doublet=None,
):
    """Compiled `bem.kernels.potential_influence` (same arguments and results)."""
    points = _input(np.reshape(points, (-1, 3)))
    m, n = len(points), geometry.n_panels
    axes = _input(np.zeros((m, 3)) if line_axes is None else np.reshape(line_axes, (m, 3)))
    mode, out_s, weights, product, out_d = _outputs(m, n, source, doublet, source_weights, out_source, out_doublet)
    _potential_kernel(
        points,
        axes,
        *_arguments(geometry, far_field_factor),
        mode,
        bool(doublet),
        weights,
        float(scale),
        *out_s.arguments,
        *out_d.arguments,
        product,
    )
    return _returned(mode, out_s, product, doublet, out_d)


def velocity_influence(
    points,
    directions,
    geometry,
    *,
    source=True,
    doublet=True,
    far_field_factor=3.0,
    source_weights=None,
    scale=1.0,
    out_source=None,
    out_doublet=None,
):
    """Compiled `bem.kernels.velocity_influence` (same arguments and results)."""
    points = _input(np.reshape(points, (-1, 3)))
    directions = _input(np.reshape(directions, (-1, 3)))
    m, n = len(points), geometry.n_panels
    mode, out_s, weights, product, out_d = _outputs(m, n, source, doublet, source_weights, out_source, out_doublet)
    _velocity_kernel(
        points,
        directions,
        *_arguments(geometry, far_field_factor),
        mode,
        bool(doublet),
        weights,
        float(scale),
        *out_s.arguments,
        *out_d.arguments,
        product,
    )
    return _returned(mode, out_s, product, doublet, out_d)


@numba.njit(parallel=True, cache=True)
def _upstream_difference_kernel(values, weights, sources, nx, scale, out, row0, column0):
    n_rows = values.shape[0] // nx
    m = values.shape[1]
    for row in numba.prange(n_rows):
        base = row * nx
        accumulated = np.empty(m)
        for i in range(nx):
            target = base + i
            for j in range(m):
                accumulated[j] = out[row0 + target, column0 + j]
            for k in range(4):
                weight = scale * weights[i, k]
                source = base + sources[i, k]
                for j in range(m):
                    accumulated[j] += weight * values[source, j]
            for j in range(m):
                out[row0 + target, column0 + j] = accumulated[j]


def add_upstream_difference(values, weights, sources, scale, out):
    """Out += scale * D @ values for the upstream operator of `FreeSurfaceGrid.upstream_stencil`.

    values : (ny * nx, m) float64 array; out : (ny * nx, m) float64 array (a block of a larger matrix
    will do).
    """
    nx = weights.shape[0]
    values = _input(values)
    block = _Block("out", out, *values.shape)
    if block.copy_back:
        block.base[...] = out
    _upstream_difference_kernel(
        values,
        _input(weights),
        _input(sources, np.int64),
        nx,
        float(scale),
        *block.arguments,
    )
    return block.finished()


def free_surface_rows(
    points,
    axes,
    directions,
    geometry,
    stencil,
    terms,
    *,
    far_field_factor,
    source_weights,
    scale,
    out_potential,
    out_rows,
):
    """The free-surface rows of the body columns in one pass (the solver's composition of three steps).

    Equal to: ``P = potential_influence(points, geometry, line_axes=axes, out_doublet=out_potential,
    ...)``, ``V = velocity_influence(points, directions, geometry, out_doublet=out_rows, ...)`` (both with
    the same source weights and scale), then ``out_rows = vertical_term V + speed_term D P +
    potential_term P`` with D the upstream operator of `FreeSurfaceGrid.upstream_stencil`, evaluated
    with the same operations in the same order.

    Parameters
    ----------
    points, axes, directions : (m, 3)
        Free-surface collocation points (m = ny nx, grid lines along x), line axes of the potential's
        far-field test, directions of the velocity.
    geometry
        The body panels (n).
    stencil
        (weights (nx, 4), sources (nx, 4)) of `FreeSurfaceGrid.upstream_stencil`.
    terms
        (speed_term, vertical_term, potential_term).
    far_field_factor, source_weights, scale
        As in `potential_influence` (source_weights (n,) required).
    out_potential, out_rows : (m, n)
        float64 arrays receiving scale * D (the doublet potential) and the rows.

    Returns
    -------
    potential, vertical : (m,)
        scale * S @ source_weights and scale * (u . grad S) @ source_weights.
    """
    points = _input(np.reshape(points, (-1, 3)))
    m, n = len(points), geometry.n_panels
    stencil_weights, stencil_sources = _input(stencil[0]), _input(stencil[1], np.int64)
    nx = stencil_weights.shape[0]
    if m % nx:
        raise ValueError(f"{m} points do not form lines of {nx} points")
    weights = _input(np.reshape(source_weights, -1))
    if weights.shape != (n,):
        raise ValueError(f"source_weights must have shape ({n},), got {weights.shape}")
    speed_term, vertical_term, potential_term = (float(term) for term in terms)
    known_potential, known_vertical = np.empty(m), np.empty(m)
    potential_block = _Block("out_potential", out_potential, m, n)
    rows_block = _Block("out_rows", out_rows, m, n)
    _free_surface_rows_kernel(
        points,
        _input(np.reshape(axes, (-1, 3))),
        _input(np.reshape(directions, (-1, 3))),
        *_arguments(geometry, far_field_factor),
        weights,
        float(scale),
        stencil_weights,
        stencil_sources,
        nx,
        speed_term,
        vertical_term,
        potential_term,
        *potential_block.arguments,
        *rows_block.arguments,
        known_potential,
        known_vertical,
    )
    potential_block.finished()
    rows_block.finished()
    return known_potential, known_vertical
