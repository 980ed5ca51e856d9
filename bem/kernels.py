"""Influence kernels of constant-strength quadrilateral panels (numpy reference implementation).

For a field point P and a panel Q with unit normal n (vertices counter-clockwise seen from the normal
side), the kernels are

* source potential      S(P) = integral over the panel of 1 / |P - Q| dS,
* doublet potential     D(P) = integral of d/dn_Q (1 / |P - Q|) dS = integral of (P - Q) . n / |P - Q|^3 dS,

so a source density sigma induces phi = -sigma S / (4 pi) and a doublet density mu induces
phi = mu D / (4 pi). D is the solid angle the panel subtends at P: +2 pi just above it (normal side),
-2 pi just below; at points in the panel's own plane it is set to its principal value 0.

Near field (exact, panel projected on its mean plane for S): with local coordinates (x, y, z) of P,
edges k from corner k to k + 1 of length d_k and corner distances r_k,

    S = sum_k h_k ln((r_k + r_{k+1} + d_k) / (r_k + r_{k+1} - d_k)) - z D,
    h_k = -((x - x_k) dy_k - (y - y_k) dx_k) / d_k,

and D = -(Omega_1 + Omega_2), the Van Oosterom-Strackee solid angles of the triangles (0, 1, 2) and
(0, 2, 3) of the actual corners. Far field (beyond ``far_field_factor`` panel diameters from the
centroid, R = P - centroid, M the panel's second area moment about its centroid, t = trace M,
G = 3 R.M.R - R^2 t): the multipole expansion to quadrupole order,

    S = A / R + G / (2 R^5),     D = (n . R) (A / R^3 + t / R^5 + 5 G / (2 R^7))

(the first moment vanishes about the centroid; M n = 0 for a planar panel). At 3 diameters its
relative error is about 2e-4 for S and 5e-4 for D, ten times below the monopole/dipole at 5 diameters.
The gradients with respect to P (velocity kernels) are the edge-log formulas of Hess and Smith for S,
the Biot-Savart law of the panel's vortex ring for D, and the gradients of the expansions.

References: J. L. Hess and A. M. O. Smith, Prog. Aerospace Sci. 8 (1967) 1-138; J. N. Newman,
J. Eng. Math. 20 (1986) 113-126; A. van Oosterom and J. Strackee, IEEE Trans. Biomed. Eng. 30 (1983)
125-126; J. Katz and A. Plotkin, Low-Speed Aerodynamics (2001) §10.4.

The compiled kernels of `bem.kernels_numba` evaluate exactly the same formulas; the tests compare them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bem.mesh import PanelMesh
from foiltools.arrays import FloatArray

__all__ = ["PanelGeometry", "potential_influence", "velocity_influence"]


# Points closer to a panel's plane than this fraction of its diameter are "in plane" (D = 0).
IN_PLANE_TOLERANCE = 1.0e-12
_CHUNK_PAIRS = 400_000


@dataclass(frozen=True)
class PanelGeometry:
    """Panel data laid out for the kernels (all (n, ...) float64 arrays, C-contiguous).

    Attributes
    ----------
    centers, normals, first_axes, second_axes : (n, 3)
        Centroid and local orthonormal frame (first_axes, second_axes, normals).
    corners : (n, 4, 3)
        Actual corner coordinates, m.
    local_corners : (n, 4, 2)
        Corners projected on the mean plane, in the local frame, m.
    areas, diameters : (n,)
        m^2 and m.
    triangle_valid : (n, 2)
        1.0 where the triangles (0, 1, 2) and (0, 2, 3) have non-zero area (triangles from quads with a
        repeated vertex drop one), else 0.0.
    moments : (n, 3, 3)
        Second area moments about the centroid of the projected panel, integral of r r^T dA, m^4.
    moment_traces : (n,)
        Their traces, m^4.
    """

    centers: FloatArray
    normals: FloatArray
    first_axes: FloatArray
    second_axes: FloatArray
    corners: FloatArray
    local_corners: FloatArray
    areas: FloatArray
    diameters: FloatArray
    triangle_valid: FloatArray
    moments: FloatArray
    moment_traces: FloatArray

    @classmethod
    def from_mesh(cls, mesh: PanelMesh) -> PanelGeometry:
        """Kernel data of a mesh."""
        corners = np.ascontiguousarray(mesh.vertices[mesh.quads])
        normals = np.ascontiguousarray(mesh.normals)
        # First axis: from the mid-point of edge 3 to that of edge 1, made orthogonal to the normal.
        guess = (corners[:, 1] + corners[:, 2]) - (corners[:, 0] + corners[:, 3])
        fallback = corners[:, 2] - corners[:, 0]
        guess = np.where((np.linalg.norm(guess, axis=1) > 1e-12 * mesh.diameters)[:, None], guess, fallback)
        guess -= np.einsum("ij,ij->i", guess, normals)[:, None] * normals
        first = guess / np.linalg.norm(guess, axis=1, keepdims=True)
        second = np.cross(normals, first)
        relative = corners - mesh.centers[:, None, :]
        local = np.stack([np.einsum("ikj,ij->ik", relative, first), np.einsum("ikj,ij->ik", relative, second)], axis=-1)
        triangle_one = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
        triangle_two = np.linalg.norm(np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 0]), axis=1)
        scale = mesh.diameters**2
        valid = np.column_stack([triangle_one > 1e-12 * scale, triangle_two > 1e-12 * scale]).astype(float)
        local_moments = _triangle_moments(local[:, 0], local[:, 1], local[:, 2]) + _triangle_moments(
            local[:, 0], local[:, 2], local[:, 3]
        )
        frame = np.stack([first, second], axis=1)  # (n, 2, 3)
        moments = np.einsum("nai,nab,nbj->nij", frame, local_moments, frame)
        return cls(
            centers=np.ascontiguousarray(mesh.centers),
            normals=normals,
            first_axes=np.ascontiguousarray(first),
            second_axes=np.ascontiguousarray(second),
            corners=corners,
            local_corners=np.ascontiguousarray(local),
            areas=np.ascontiguousarray(mesh.areas),
            diameters=np.ascontiguousarray(mesh.diameters),
            triangle_valid=np.ascontiguousarray(valid),
            moments=np.ascontiguousarray(moments),
            moment_traces=np.ascontiguousarray(np.trace(moments, axis1=1, axis2=2)),
        )

    @property
    def n_panels(self) -> int:
        """Number of panels."""
        return len(self.areas)

    def subset(self, indices: NDArray[np.int64]) -> PanelGeometry:
        """The geometry of some panels."""
        return PanelGeometry(*(np.ascontiguousarray(getattr(self, name)[indices]) for name in _FIELDS))


_FIELDS = (
    "centers",
    "normals",
    "first_axes",
    "second_axes",
    "corners",
    "local_corners",
    "areas",
    "diameters",
    "triangle_valid",
    "moments",
    "moment_traces",
)


def _triangle_moments(a: FloatArray, b: FloatArray, c: FloatArray) -> FloatArray:
    """Second moments (n, 2, 2) about the origin of planar triangles with corners (n, 2)."""
    area = 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    total = a + b + c
    outer = sum(np.einsum("ni,nj->nij", v, v) for v in (a, b, c, total))
    return area[:, None, None] * outer / 12.0


def _far_terms(relative: FloatArray, geometry: PanelGeometry):
    """R, R^2, G = 3 R.M.R - R^2 t and M R for every (point, panel) pair."""
    distance2 = np.einsum("ijk,ijk->ij", relative, relative)
    moment_r = np.einsum("jkl,ijl->ijk", geometry.moments, relative)
    quadratic = np.einsum("ijk,ijk->ij", relative, moment_r)
    g_term = 3.0 * quadratic - distance2 * geometry.moment_traces[None, :]
    return np.sqrt(distance2), distance2, g_term, moment_r


def _far_mask(relative: FloatArray, line_axes: FloatArray | None, geometry: PanelGeometry, factor: float):
    if factor <= 0.0:
        return np.zeros(relative.shape[:2], dtype=bool)
    distance2 = np.einsum("ijk,ijk->ij", relative, relative)
    if line_axes is not None:
        along = np.einsum("ijk,ik->ij", relative, line_axes)
        distance2 = distance2 - along**2
    return distance2 > (factor * geometry.diameters[None, :]) ** 2


def _solid_angle(points: FloatArray, geometry: PanelGeometry, z: FloatArray) -> FloatArray:
    """D = -(Omega_VOS of both triangles), 0 in the panel plane. points (m, 3) -> (m, n)."""
    vectors = geometry.corners[None, :, :, :] - points[:, None, None, :]  # (m, n, 4, 3)
    lengths = np.linalg.norm(vectors, axis=-1)
    total = np.zeros(z.shape)
    for t, (i, j, k) in enumerate(((0, 1, 2), (0, 2, 3))):
        a, b, c = vectors[:, :, i], vectors[:, :, j], vectors[:, :, k]
        la, lb, lc = lengths[:, :, i], lengths[:, :, j], lengths[:, :, k]
        numerator = np.einsum("ijk,ijk->ij", a, np.cross(b, c))
        denominator = (
            la * lb * lc
            + np.einsum("ijk,ijk->ij", a, b) * lc
            + np.einsum("ijk,ijk->ij", a, c) * lb
            + np.einsum("ijk,ijk->ij", b, c) * la
        )
        total += 2.0 * np.arctan2(numerator, denominator) * geometry.triangle_valid[None, :, t]
    doublet = -total
    doublet[np.abs(z) <= IN_PLANE_TOLERANCE * geometry.diameters[None, :]] = 0.0
    return doublet


def _edge_logs(x: FloatArray, y: FloatArray, z: FloatArray, geometry: PanelGeometry):
    """Per edge k (4, m, n): the log term L_k, the edge direction (dx, dy) / d and h_k."""
    xk = geometry.local_corners[None, :, :, 0]
    yk = geometry.local_corners[None, :, :, 1]
    dxk = np.roll(geometry.local_corners[:, :, 0], -1, axis=1) - geometry.local_corners[:, :, 0]
    dyk = np.roll(geometry.local_corners[:, :, 1], -1, axis=1) - geometry.local_corners[:, :, 1]
    length = np.hypot(dxk, dyk)
    valid = length > 1e-12 * geometry.diameters[:, None]
    safe = np.where(valid, length, 1.0)
    r = np.sqrt((x[:, :, None] - xk) ** 2 + (y[:, :, None] - yk) ** 2 + z[:, :, None] ** 2)  # (m, n, 4)
    r_next = np.roll(r, -1, axis=2)
    gap = np.maximum(r + r_next - safe[None], 1e-300)
    logs = np.where(valid[None], np.log1p(2.0 * safe[None] / gap), 0.0)
    ux, uy = np.where(valid, dxk / safe, 0.0)[None], np.where(valid, dyk / safe, 0.0)[None]
    h = -((x[:, :, None] - xk) * uy - (y[:, :, None] - yk) * ux)
    return logs, ux, uy, h


@np.errstate(divide="ignore", invalid="ignore", over="ignore")
def _potential_chunk(points, line_axes, geometry, factor, source, doublet):
    relative = points[:, None, :] - geometry.centers[None, :, :]
    far = _far_mask(relative, line_axes, geometry, factor)
    x = np.einsum("ijk,jk->ij", relative, geometry.first_axes)
    y = np.einsum("ijk,jk->ij", relative, geometry.second_axes)
    z = np.einsum("ijk,jk->ij", relative, geometry.normals)
    distance, _, g_term, _ = _far_terms(relative, geometry)
    distance = np.maximum(distance, 1e-100)
    solid = _solid_angle(points, geometry, z)
    out_s = out_d = None
    area = geometry.areas[None, :]
    if doublet:
        far_d = z * (area / distance**3 + geometry.moment_traces[None, :] / distance**5 + 2.5 * g_term / distance**7)
        out_d = np.where(far, far_d, solid)
    if source:
        logs, _, _, h = _edge_logs(x, y, z, geometry)
        exact = np.sum(h * logs, axis=2) - z * solid
        out_s = np.where(far, area / distance + 0.5 * g_term / distance**5, exact)
    return out_s, out_d


def _finish_outputs(out_s, out_d, source_weights, scale, out_source, out_doublet):
    if out_s is not None:
        if source_weights is not None:
            out_s = out_s @ np.asarray(source_weights, dtype=float)
            out_s = out_s * scale if scale != 1.0 else out_s
        elif out_source is not None:
            np.multiply(out_s, scale, out=out_source)
            out_s = out_source
        elif scale != 1.0:
            out_s = out_s * scale
    if out_d is not None:
        if out_doublet is not None:
            np.multiply(out_d, scale, out=out_doublet)
            out_d = out_doublet
        elif scale != 1.0:
            out_d = out_d * scale
    return out_s, out_d


def potential_influence(
    points: FloatArray,
    geometry: PanelGeometry,
    *,
    source: bool = True,
    doublet: bool = True,
    line_axes: FloatArray | None = None,
    far_field_factor: float = 3.0,
    source_weights: FloatArray | None = None,
    scale: float = 1.0,
    out_source: FloatArray | None = None,
    out_doublet: FloatArray | None = None,
) -> tuple[FloatArray | None, FloatArray | None]:
    """Source and doublet potential kernels S, D (m, n) of every panel at every point.

    Parameters
    ----------
    points : (m, 3)
        Field points, m.
    geometry
        The panels.
    source, doublet
        Which kernels to return (the other is None).
    line_axes : (m, 3), optional
        Unit vectors: the far-field test then uses the distance from the panel centroid to the line
        through the point along its axis, so a whole grid line (a finite-difference stencil) gets the
        same approximation. Zero rows mean the plain distance.
    far_field_factor
        Multipole far field beyond this many panel diameters (0 = exact everywhere).
    source_weights : (n,), optional
        Return the product S @ source_weights (m,) instead of the source matrix (it is not stored).
    scale
        Factor applied to both outputs.
    out_source, out_doublet : (m, n), optional
        float64 arrays (a block of a larger matrix will do) that receive scale * S (when no
        ``source_weights`` are given) and scale * D; they are returned.

    Returns
    -------
    S, D
        S (m, n) in m (integral of 1/r dS), or S @ weights (m,); D (m, n) dimensionless (solid angle).
    """
    points = np.ascontiguousarray(points, dtype=float).reshape(-1, 3)
    m, n = len(points), geometry.n_panels
    out_s = np.empty((m, n)) if source else None
    out_d = np.empty((m, n)) if doublet else None
    step = max(1, _CHUNK_PAIRS // max(n, 1))
    for start in range(0, m, step):
        stop = min(m, start + step)
        axes = None if line_axes is None else np.asarray(line_axes, dtype=float)[start:stop]
        s, d = _potential_chunk(points[start:stop], axes, geometry, far_field_factor, source, doublet)
        if out_s is not None:
            out_s[start:stop] = s
        if out_d is not None:
            out_d[start:stop] = d
    return _finish_outputs(out_s, out_d, source_weights, scale, out_source, out_doublet)


@np.errstate(divide="ignore", invalid="ignore", over="ignore")
def _velocity_chunk(points, directions, geometry, factor, source, doublet):
    relative = points[:, None, :] - geometry.centers[None, :, :]
    far = _far_mask(relative, None, geometry, factor)
    distance, _, g_term, moment_r = _far_terms(relative, geometry)
    distance = np.maximum(distance, 1e-60)
    moment_u = np.einsum("ijk,ik->ij", moment_r, directions)  # u . M R
    trace = geometry.moment_traces[None, :]
    area = geometry.areas[None, :]
    along = np.einsum("ijk,ik->ij", relative, directions)  # R . u
    normal_dot = np.einsum("jk,ik->ij", geometry.normals, directions)  # n . u
    z = np.einsum("ijk,jk->ij", relative, geometry.normals)
    out_s = out_d = None
    if source:
        x = np.einsum("ijk,jk->ij", relative, geometry.first_axes)
        y = np.einsum("ijk,jk->ij", relative, geometry.second_axes)
        solid = _solid_angle(points, geometry, z)
        logs, ux, uy, _ = _edge_logs(x, y, z, geometry)
        gradient_x = -np.sum(uy * logs, axis=2)
        gradient_y = np.sum(ux * logs, axis=2)
        gradient_z = -solid
        first_dot = np.einsum("jk,ik->ij", geometry.first_axes, directions)
        second_dot = np.einsum("jk,ik->ij", geometry.second_axes, directions)
        exact = gradient_x * first_dot + gradient_y * second_dot + gradient_z * normal_dot
        far_s = (
            -area * along / distance**3
            + (3.0 * moment_u - trace * along) / distance**5
            - 2.5 * g_term * along / distance**7
        )
        out_s = np.where(far, far_s, exact)
    if doublet:
        total = np.zeros(relative.shape[:2])
        corners = geometry.corners
        for k in range(4):
            r1 = points[:, None, :] - corners[None, :, k, :]
            r2 = points[:, None, :] - corners[None, :, (k + 1) % 4, :]
            edge = corners[:, (k + 1) % 4, :] - corners[:, k, :]
            cross = np.cross(r1, r2)
            cross2 = np.einsum("ijk,ijk->ij", cross, cross)
            n1 = np.linalg.norm(r1, axis=-1)
            n2 = np.linalg.norm(r2, axis=-1)
            scale = np.einsum("jk,ijk->ij", edge, r1 / np.maximum(n1, 1e-300)[..., None]) - np.einsum(
                "jk,ijk->ij", edge, r2 / np.maximum(n2, 1e-300)[..., None]
            )
            length2 = np.einsum("jk,jk->j", edge, edge)
            ok = cross2 > 1e-24 * (length2[None, :] * (n1 * n2 + 1e-300))
            total += np.where(ok, np.einsum("ijk,ik->ij", cross, directions) * scale / np.where(ok, cross2, 1.0), 0.0)
        exact = -total
        factor_f = area / distance**3 + trace / distance**5 + 2.5 * g_term / distance**7
        gradient_f_u = (
            -3.0 * area * along / distance**5
            - 5.0 * trace * along / distance**7
            + 2.5 * ((6.0 * moment_u - 2.0 * trace * along) / distance**7 - 7.0 * g_term * along / distance**9)
        )
        far_d = normal_dot * factor_f + z * gradient_f_u
        out_d = np.where(far, far_d, exact)
    return out_s, out_d


def velocity_influence(
    points: FloatArray,
    directions: FloatArray,
    geometry: PanelGeometry,
    *,
    source: bool = True,
    doublet: bool = True,
    far_field_factor: float = 3.0,
    source_weights: FloatArray | None = None,
    scale: float = 1.0,
    out_source: FloatArray | None = None,
    out_doublet: FloatArray | None = None,
) -> tuple[FloatArray | None, FloatArray | None]:
    """Directional derivatives u_i . grad_P of the kernels S and D (m, n).

    Parameters
    ----------
    points : (m, 3)
        Field points (not on a panel: the kernels are singular there), m.
    directions : (m, 3)
        Unit direction u_i of the derivative at each point.
    geometry, source, doublet, far_field_factor, source_weights, scale, out_source, out_doublet
        As in `potential_influence`.

    Returns
    -------
    dS, dD
        dS (m, n) dimensionless, or dS @ weights (m,); dD (m, n) in 1/m.
    """
    points = np.ascontiguousarray(points, dtype=float).reshape(-1, 3)
    directions = np.ascontiguousarray(directions, dtype=float).reshape(-1, 3)
    m, n = len(points), geometry.n_panels
    out_s = np.empty((m, n)) if source else None
    out_d = np.empty((m, n)) if doublet else None
    step = max(1, _CHUNK_PAIRS // max(n, 1))
    for start in range(0, m, step):
        stop = min(m, start + step)
        s, d = _velocity_chunk(points[start:stop], directions[start:stop], geometry, far_field_factor, source, doublet)
        if out_s is not None:
            out_s[start:stop] = s
        if out_d is not None:
            out_d[start:stop] = d
    return _finish_outputs(out_s, out_d, source_weights, scale, out_source, out_doublet)
