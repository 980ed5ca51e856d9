"""Meshing a `Section`: structured ply layers laid inward from the contour, an unstructured core (gmsh).

Rules (each one is what the code below does, in this order):

1. **Stations.** The contour is resampled into stations: its point 0, its leading edge and every corner
   (a vertex turning by more than 20 deg) are kept; between them stations are spaced by
   ``skin_element_size``, reduced where the contour is curved so consecutive elements turn by at most
   ``max_turning_angle_deg``.
2. **Layers.** The through-thickness levels are the union of the ply interfaces of all skin laminates
   (depth from the outer surface); each layer between two levels gets ``elements_per_ply`` elements.
   A region whose laminate is thinner than the deepest level fills the remaining layers with core (or
   leaves them empty in a hollow section). Every station carries one node per level, on the segment from
   the station to its inner point; each element column between two stations takes the laminate of the
   region containing its mid-point and the material frame of its outer edge (laminate axis 1 = +y,
   axis 3 = outward normal, axis 2 = 3 x 1 along the contour).
3. **Mitred corners.** A station's inner point is the mitred inward offset of the station polygon by the
   skin depth: every inner edge is parallel to its outer edge at exactly the skin depth, and at a corner
   the plies wrap round along the bisector. Stations closer to a mitred corner than 1.5 depth
   cot(angle/2) are dropped so the corner quadrilaterals stay convex.
4. **Sharp corners (the trailing-edge rule).** At a corner whose interior angle is below
   ``sharp_corner_angle_deg`` (a closed trailing edge) the two stacks cannot both keep their thickness:
   the inner offsets of the two sides meet at a point X a few millimetres before the apex A. Aft of X
   the section is solid skin: the stacks of the two sides butt against each other on the straight split
   line from X to A. The stations between the feet of X on both sides are replaced by pairs of stations
   that share one inner node B_k on the split line (B_0 = X ... B_n = A, spaced by the skin element
   size); each such column is compressed in proportion so that all plies keep their share of the
   available depth. At A the column has zero depth and its elements are triangles. The core ends at X.
   The mesh records X, A and the wedge length in ``info["sharp_corners"]``.
5. **Core.** The inner boundary of the skin (one node per station at the deepest level) bounds the core.
   gmsh meshes it with exactly those boundary nodes (every boundary segment is a transfinite curve with
   two nodes, so the meshes conform); the size grows from the skin's spacing to ``core_element_size``
   (gmsh "Extend" field); elements are recombined into quadrilaterals unless ``core_quadrilaterals`` is
   false. A section without skin is meshed the same way from the contour stations.
6. **Checks.** Coincident nodes are merged (the shared split-line nodes, the collapsed apex column),
   nodes in no element are removed, and the skin elements, the skin's inner boundary and the final mesh
   are checked: an inverted skin element or a self-intersecting inner boundary means the skin is too
   thick for the section there, and raises `InputError` naming where.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from beam1d.section.contour import Contour, segments_intersections
from beam1d.section.mesh import ElementGroup, ElementKind, SectionMesh, global_stiffness, mesh_quality_errors
from beam1d.section.model import Section
from beam1d.settings import SectionMeshSettings
from foiltools import gmsh_session
from foiltools.errors import InputError
from hydrofoil.geometry import polygon_properties
from hydrofoil.laminates import AngleReference, local_ply_angles

__all__ = ["CORE_AXES", "SectionMeshEstimate", "estimate_section_mesh", "mesh_section"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

#: material axes of the core (columns, global components): 1 = +y (beam axis), 2 = -x, 3 = +z
CORE_AXES = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])

_CORNER_TURNING_RAD = math.radians(20.0)
_MITRE_CLEARANCE = 1.5
#: area of a triangle (equilateral) and of a quadrilateral (two of them) of edge h, in units of h^2
_TRIANGLE_AREA, _QUADRILATERAL_AREA = math.sqrt(3.0) / 4.0, math.sqrt(3.0) / 2.0
#: gmsh's core meshes have this many more elements than the size field's area predicts (its edges come
#: out shorter than the target): measured 1.08 to 1.30 on the default foil at chords 0.25 to 2 m and
#: refinement factors 0.25 to 2, quadrilaterals and triangles (`estimate_section_mesh`)
_GMSH_ELEMENT_EXCESS = 1.15


# --- contour resampling ----------------------------------------------------------------------------


def _closed(values: FloatArray) -> FloatArray:
    return np.concatenate([values, values[:1]])


def _points_at(contour: Contour, arc_positions: FloatArray) -> FloatArray:
    """Points (k, 2) of the contour at arc positions (k,) from point 0, m."""
    arc = contour.arc_length()
    s = np.mod(arc_positions, arc[-1])
    return np.column_stack(
        [np.interp(s, arc, _closed(contour.points[:, 0])), np.interp(s, arc, _closed(contour.points[:, 1]))]
    )


def _station_arcs(contour: Contour, settings: SectionMeshSettings) -> tuple[FloatArray, IntArray]:
    """Arc positions of the stations and the contour vertex index of each break station (-1 elsewhere)."""
    points = contour.points
    n = len(points)
    arc = contour.arc_length()
    segment = np.diff(arc)
    turning = contour.turning_angles()
    corner = np.abs(turning) > _CORNER_TURNING_RAD
    curvature = np.where(corner, 0.0, np.abs(turning) / (0.5 * (segment + np.roll(segment, 1))))
    max_turning = math.radians(settings.max_turning_angle_deg)
    vertex_size = np.minimum(settings.skin_element_size, max_turning / np.maximum(curvature, 1e-300))
    segment_size = np.minimum(vertex_size, np.roll(vertex_size, -1))
    breaks = sorted({0, contour.leading_edge_index, *np.nonzero(corner)[0].tolist()})
    arcs, vertices = [], []
    for k, start in enumerate(breaks):
        end = breaks[k + 1] if k + 1 < len(breaks) else n
        tau = np.concatenate([[0.0], np.cumsum(segment[start:end] / segment_size[start:end])])
        count = max(1, math.ceil(tau[-1] - 1e-9))
        targets = np.linspace(0.0, tau[-1], count + 1)[:-1]
        arcs.append(np.interp(targets, tau, arc[start : end + 1]))
        vertex = np.full(count, -1)
        vertex[0] = start
        vertices.append(vertex)
    return np.concatenate(arcs), np.concatenate(vertices)


def _mitre_vectors(points: FloatArray) -> FloatArray:
    """Mitre vectors (n, 2) of a closed counter-clockwise polygon: P - d m is its inward offset by d."""
    following = np.roll(points, -1, axis=0) - points
    preceding = points - np.roll(points, 1, axis=0)
    following /= np.linalg.norm(following, axis=1, keepdims=True)
    preceding /= np.linalg.norm(preceding, axis=1, keepdims=True)
    normal_next = np.column_stack([following[:, 1], -following[:, 0]])
    normal_previous = np.column_stack([preceding[:, 1], -preceding[:, 0]])
    denominator = 1.0 + np.einsum("ij,ij->i", normal_next, normal_previous)
    return (normal_next + normal_previous) / np.maximum(denominator, 1e-12)[:, None]


def _project(points: FloatArray, polyline: FloatArray, arcs: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Closest points (k, 2) on an open polyline (m, 2) and their arc positions (k,)."""
    start, end = polyline[:-1], polyline[1:]
    direction = end - start
    length2 = np.maximum(np.einsum("ij,ij->i", direction, direction), 1e-300)
    t = np.einsum("kij,ij->ki", points[:, None, :] - start[None], direction) / length2
    t = np.clip(t, 0.0, 1.0)
    foot = start[None] + t[..., None] * direction[None]
    distance = np.linalg.norm(foot - points[:, None, :], axis=2)
    best = np.argmin(distance, axis=1)
    rows = np.arange(len(points))
    foot_best = foot[rows, best]
    arc_best = arcs[best] + t[rows, best] * (arcs[best + 1] - arcs[best])
    return foot_best, arc_best


def _first_crossing(upper: FloatArray, lower: FloatArray) -> FloatArray:
    """Crossing of two polylines that start at the same point, farthest along both (their start if none)."""
    a, da = upper[:-1], np.diff(upper, axis=0)
    b, db = lower[:-1], np.diff(lower, axis=0)
    offset = b[None, :, :] - a[:, None, :]
    denominator = da[:, None, 0] * db[None, :, 1] - da[:, None, 1] * db[None, :, 0]
    safe = np.where(np.abs(denominator) > 1e-300, denominator, np.inf)
    t = (offset[..., 0] * db[None, :, 1] - offset[..., 1] * db[None, :, 0]) / safe
    u = (offset[..., 0] * da[:, None, 1] - offset[..., 1] * da[:, None, 0]) / safe
    tolerance = 1e-9
    valid = (t >= -tolerance) & (t <= 1 + tolerance) & (u >= -tolerance) & (u <= 1 + tolerance)
    valid &= np.isfinite(safe)
    valid[0, 0] = False
    if not valid.any():
        return upper[0].copy()
    i, j = np.nonzero(valid)
    score = i + j + 0.5 * (t[i, j] + u[i, j])
    best = int(np.argmax(score))
    return a[i[best]] + t[i[best], j[best]] * da[i[best]]


def _corner_side(
    contour: Contour, apex_arc: float, dense_distance: FloatArray, reach: float, sign: int
) -> tuple[FloatArray, FloatArray]:
    """One side of a corner as a polyline from the apex (points (k, 2), unwrapped arc positions (k,))."""
    mask = (sign * dense_distance > 0) & (sign * dense_distance <= reach)
    index = np.nonzero(mask)[0]
    index = index[np.argsort(sign * dense_distance[index])]
    side_arc = np.concatenate([[apex_arc], apex_arc + dense_distance[index], [apex_arc + sign * reach]])
    return _points_at(contour, side_arc), side_arc


@dataclass
class _Stations:
    """Stations along the contour: outer points, arc positions, inner points, kind."""

    outer: FloatArray  # (n, 2)
    arc: FloatArray  # (n,) arc position from contour point 0, m (unwrapped into [0, perimeter))
    inner: FloatArray  # (n, 2): NaN where the mitred offset applies
    sharp_corners: list[dict]
    wedge: NDArray[np.bool_]  # (n,): station of a sharp-corner wedge (inner point on the split line)


def _stations(contour: Contour, settings: SectionMeshSettings, depth: float) -> _Stations:
    """Stations with their inner points (rules 1, 3 and 4 of the module docstring)."""
    perimeter = contour.perimeter
    arcs, vertex = _station_arcs(contour, settings)
    if depth <= 0.0:
        n = len(arcs)
        return _Stations(_points_at(contour, arcs), arcs, np.full((n, 2), np.nan), [], np.zeros(n, dtype=bool))
    turning = contour.turning_angles()
    interior = math.pi - turning  # interior angle at each contour vertex
    corner_vertices = [int(v) for v in vertex if v >= 0 and abs(turning[v]) > _CORNER_TURNING_RAD]
    sharp_limit = math.radians(settings.sharp_corner_angle_deg)
    sharp = [v for v in corner_vertices if interior[v] < sharp_limit]
    mitred = [v for v in corner_vertices if interior[v] >= sharp_limit and interior[v] < math.pi]
    contour_arc = contour.arc_length()

    def signed_distance(s: FloatArray, origin: float) -> FloatArray:
        return np.mod(s - origin + 0.5 * perimeter, perimeter) - 0.5 * perimeter

    keep = np.ones(len(arcs), dtype=bool)
    for v in mitred:
        clearance = _MITRE_CLEARANCE * depth / math.tan(0.5 * interior[v])
        keep &= (np.abs(signed_distance(arcs, contour_arc[v])) >= clearance) | (vertex >= 0)
    arcs, vertex = arcs[keep], vertex[keep]

    outer = _points_at(contour, arcs)
    regular_inner = outer - depth * _mitre_vectors(outer)
    extra_arcs, extra_inner, remove = [], [], np.zeros(len(arcs), dtype=bool)
    inner = np.full((len(arcs), 2), np.nan)  # NaN: mitred offset, computed on the final stations
    records = []
    for v in sharp:
        apex_index = int(np.nonzero(vertex == v)[0][0])
        apex = contour.points[v]
        apex_arc = contour_arc[v]
        half = 0.5 * interior[v]
        window = 4.0 * depth / math.tan(half) + 4.0 * settings.skin_element_size
        distance = signed_distance(arcs, apex_arc)
        order_next = np.nonzero((distance > 0) & (distance <= window))[0]
        order_next = order_next[np.argsort(distance[order_next])]
        order_previous = np.nonzero((distance < 0) & (distance >= -window))[0]
        order_previous = order_previous[np.argsort(-distance[order_previous])]
        upper = np.vstack([regular_inner[apex_index], regular_inner[order_next]])
        lower = np.vstack([regular_inner[apex_index], regular_inner[order_previous]])
        meeting = _first_crossing(upper, lower)

        # the two sides of the corner as dense polylines (arc positions unwrapped around the apex)
        dense_distance = signed_distance(contour_arc[:-1], apex_arc)
        reach = window + settings.skin_element_size

        next_points, next_arcs = _corner_side(contour, apex_arc, dense_distance, reach, +1)
        previous_points, previous_arcs = _corner_side(contour, apex_arc, dense_distance, reach, -1)
        foot_next, foot_next_arc = _project(meeting[None], next_points, next_arcs)
        foot_previous, foot_previous_arc = _project(meeting[None], previous_points, previous_arcs)
        length = float(np.linalg.norm(meeting - apex))
        n_wedge = max(1, round(length / settings.skin_element_size))
        split = meeting[None] + (apex - meeting)[None] * (np.arange(n_wedge) / n_wedge)[:, None]
        _, next_station_arcs = _project(split, next_points, next_arcs)
        _, previous_station_arcs = _project(split, previous_points, previous_arcs)
        margin = 0.5 * settings.skin_element_size
        inside = (distance > foot_previous_arc[0] - apex_arc - margin) & (
            distance < foot_next_arc[0] - apex_arc + margin
        )
        inside[apex_index] = False
        remove |= inside
        extra_arcs += [next_station_arcs, previous_station_arcs]
        extra_inner += [split, split]
        inner[apex_index] = apex  # zero-depth column at the apex
        records.append(
            {
                "apex_m": apex.tolist(),
                "meeting_point_m": meeting.tolist(),
                "wedge_length_m": length,
                "feet_m": [foot_previous[0].tolist(), foot_next[0].tolist()],
                "wedge_columns_per_side": n_wedge,
                "interior_angle_deg": math.degrees(interior[v]),
            }
        )
    arcs_all = np.concatenate([arcs[~remove], *extra_arcs]) if extra_arcs else arcs
    inner_all = np.vstack([inner[~remove], *extra_inner]) if extra_inner else inner
    arcs_all = np.mod(arcs_all, perimeter)
    order = np.argsort(arcs_all, kind="stable")
    arcs_all, inner_all = arcs_all[order], inner_all[order]
    wedge = ~np.isnan(inner_all[:, 0])
    outer_all = _points_at(contour, arcs_all)
    mitre_inner = outer_all - depth * _mitre_vectors(outer_all)
    inner_all = np.where(np.isnan(inner_all), mitre_inner, inner_all)
    return _Stations(outer_all, arcs_all, inner_all, records, wedge)


# --- layers and materials ---------------------------------------------------------------------------


@dataclass
class _Layers:
    """Through-thickness structure shared by every station."""

    levels: FloatArray  # (n_union + 1,) depths of the union of ply interfaces, m
    fractions: FloatArray  # (n_sub + 1,) node levels as fractions of the deepest level
    union_of_sublayer: IntArray  # (n_sub,)
    ply_of_region: IntArray  # (n_regions, n_union): ply index, -1 below the laminate

    @property
    def depth(self) -> float:
        return float(self.levels[-1])


def _layers(section: Section, elements_per_ply: int) -> _Layers:
    if section.skin is None:
        return _Layers(np.zeros(1), np.zeros(1), np.zeros(0, dtype=np.int64), np.zeros((0, 0), dtype=np.int64))
    depths = [0.0]
    for region in section.skin.regions:
        depths += np.cumsum([ply.thickness for ply in region.laminate.plies]).tolist()
    depths = np.sort(np.asarray(depths))
    tolerance = 1e-9 * depths[-1]
    levels = depths[np.concatenate([[True], np.diff(depths) > tolerance])]
    n_union = len(levels) - 1
    middles = 0.5 * (levels[:-1] + levels[1:])
    ply_of_region = np.full((len(section.skin.regions), n_union), -1, dtype=np.int64)
    for r, region in enumerate(section.skin.regions):
        interfaces = np.concatenate([[0.0], np.cumsum([ply.thickness for ply in region.laminate.plies])])
        index = np.searchsorted(interfaces, middles) - 1
        ply_of_region[r] = np.where(middles < interfaces[-1], index, -1)
    step = np.linspace(0.0, 1.0, elements_per_ply + 1)[:-1]
    node_depths = np.concatenate([(levels[:-1, None] + np.diff(levels)[:, None] * step).ravel(), levels[-1:]])
    return _Layers(
        levels=levels,
        fractions=node_depths / levels[-1],
        union_of_sublayer=np.repeat(np.arange(n_union), elements_per_ply),
        ply_of_region=ply_of_region,
    )


def _column_frames(outer: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Laminate axes 1, 2, 3 (each (n, 3), global components) of the columns between stations."""
    tangent = np.roll(outer, -1, axis=0) - outer
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    n = len(outer)
    axis1 = np.tile([0.0, 1.0, 0.0], (n, 1))
    axis2 = np.column_stack([tangent[:, 0], np.zeros(n), tangent[:, 1]])
    axis3 = np.column_stack([tangent[:, 1], np.zeros(n), -tangent[:, 0]])  # outward normal (dz, -dx)
    return axis1, axis2, axis3


# --- node merging, core meshing -----------------------------------------------------------------------


def _merge_coincident(points: FloatArray, tolerance: float) -> tuple[IntArray, int]:
    """Representative index (n,) of every point after merging points closer than tolerance."""
    pairs = cKDTree(points).query_pairs(tolerance, output_type="ndarray")
    n = len(points)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)) if len(pairs) else None
    if graph is None:
        return np.arange(n), n
    count, component = connected_components(graph, directed=False)
    return component.astype(np.int64), count


def _collapse_degenerate(quads: IntArray) -> tuple[IntArray, IntArray, NDArray[np.bool_], NDArray[np.bool_]]:
    """Split quads (n, 4) into genuine quads and triangles (a collapsed edge); drop the rest."""
    same_next = quads == np.roll(quads, -1, axis=1)
    n_same = same_next.sum(axis=1)
    ordered = np.sort(quads, axis=1)
    distinct = 1 + np.count_nonzero(np.diff(ordered, axis=1), axis=1)
    is_quad = (n_same == 0) & (distinct == 4)
    is_triangle = (n_same == 1) & (distinct == 3)
    rows = quads[is_triangle]
    drop = (np.argmax(same_next[is_triangle], axis=1) + 1) % 4  # the second node of the collapsed edge
    keep = np.arange(4)[None, :] != drop[:, None]
    triangle_array = rows[keep].reshape(-1, 3)
    return quads[is_quad], triangle_array, is_quad, is_triangle


def _without_spikes(loop: list[int], start: int) -> list[int]:
    """A cyclic node loop without repeated nodes and out-and-back spikes (the wedge's split line)."""
    sequence = loop[start:] + loop[:start]
    stack: list[int] = []
    for node in sequence:
        if stack and stack[-1] == node:
            continue
        if len(stack) >= 2 and stack[-2] == node:
            stack.pop()
            continue
        stack.append(node)
    while len(stack) >= 2 and stack[-1] == stack[0]:
        stack.pop()
    return stack


def _mesh_polygon(
    boundary: FloatArray, max_size: float, growth: float, quadrilaterals: bool
) -> tuple[FloatArray, IntArray, IntArray]:
    """gmsh mesh of a simple counter-clockwise polygon whose vertices are the only boundary nodes.

    Returns the interior nodes (m, 2) and the triangles and quadrilaterals, with node numbers < n for the
    boundary vertices (in order) and n + k for interior node k.
    """
    n = len(boundary)
    spacing = np.linalg.norm(np.roll(boundary, -1, axis=0) - boundary, axis=1)
    sizes = 0.5 * (spacing + np.roll(spacing, 1))
    options = {
        "Mesh.MeshSizeExtendFromBoundary": 0,
        "Mesh.MeshSizeFromPoints": 0,
        "Mesh.MeshSizeFromCurvature": 0,
        "Mesh.Algorithm": 6 if quadrilaterals else 5,
        "Mesh.RecombinationAlgorithm": 1,
    }
    # nests inside a gmsh session of the caller (e.g. the 3D model in the same process)
    with gmsh_session("beam1d-section-core", options) as gmsh:
        geo = gmsh.model.geo
        tags = [
            geo.addPoint(float(x), float(z), 0.0, float(size)) for (x, z), size in zip(boundary, sizes, strict=True)
        ]
        lines = [geo.addLine(tags[i], tags[(i + 1) % n]) for i in range(n)]
        surface = geo.addPlaneSurface([geo.addCurveLoop(lines)])
        geo.synchronize()
        for line in lines:
            gmsh.model.mesh.setTransfiniteCurve(line, 2)
        field = gmsh.model.mesh.field.add("Extend")
        gmsh.model.mesh.field.setNumbers(field, "CurvesList", lines)
        gmsh.model.mesh.field.setNumber(field, "DistMax", max(max_size - float(sizes.min()), 0.0) / growth + 1e-12)
        gmsh.model.mesh.field.setNumber(field, "SizeMax", max_size)
        gmsh.model.mesh.field.setNumber(field, "Power", 1.0)
        gmsh.model.mesh.field.setAsBackgroundMesh(field)
        if quadrilaterals:
            gmsh.model.mesh.setRecombine(2, surface)
        gmsh.model.mesh.generate(2)
        on_curves = gmsh.model.mesh.getNodes(1, -1)[0]
        if len(on_curves):
            raise RuntimeError(f"gmsh added {len(on_curves)} nodes on the core boundary")
        node_tags, coordinates, _ = gmsh.model.mesh.getNodes()
        coordinates = np.asarray(coordinates).reshape(-1, 3)[:, :2]
        types, _, element_nodes = gmsh.model.mesh.getElements(2, surface)
    # gmsh tags -> our numbering: boundary vertices by position, the others appended
    tree = cKDTree(boundary)
    distance, nearest = tree.query(coordinates)
    tolerance = 1e-9 * float(np.ptp(boundary, axis=0).max())
    on_boundary = distance <= tolerance
    interior_index = np.cumsum(~on_boundary) - 1
    local = np.where(on_boundary, nearest, n + interior_index)
    tag_to_local = np.zeros(int(np.max(node_tags)) + 1, dtype=np.int64)
    tag_to_local[np.asarray(node_tags, dtype=np.int64)] = local
    triangles = np.zeros((0, 3), dtype=np.int64)
    quads = np.zeros((0, 4), dtype=np.int64)
    for element_type, nodes in zip(types, element_nodes, strict=True):
        connectivity = tag_to_local[np.asarray(nodes, dtype=np.int64)]
        if element_type == 2:
            triangles = connectivity.reshape(-1, 3)
        elif element_type == 3:
            quads = connectivity.reshape(-1, 4)
        else:
            raise RuntimeError(f"unexpected gmsh element type {element_type}")
    return coordinates[~on_boundary], triangles, quads


def _counter_clockwise(nodes: FloatArray, connectivity: IntArray) -> IntArray:
    """Connectivity with every element ordered counter-clockwise."""
    p = nodes[connectivity]
    q = np.roll(p, -1, axis=1)
    area = 0.5 * np.sum(p[..., 0] * q[..., 1] - q[..., 0] * p[..., 1], axis=1)
    out = connectivity.copy()
    out[area < 0] = out[area < 0, ::-1]
    return out


def _skin_too_thick(section: Section, where: FloatArray, what: str) -> InputError:
    hint = ""
    turning = section.contour.turning_angles()
    corners = section.contour.points[np.abs(turning) > _CORNER_TURNING_RAD]
    if len(corners) and np.min(np.linalg.norm(corners - where, axis=1)) < 4 * section.skin_thickness:
        hint = (
            " (this is at a corner: a blunt trailing edge thinner than twice the skin cannot be mitred; close it, "
            "e.g. geometry.closed_trailing_edge = true, so the sharp-corner rule applies)"
        )
    return InputError(
        f"{section.name}.skin",
        f"the skin ({section.skin_thickness * 1e3:.4g} mm) is thicker than the section allows near "
        f"(x, z) = ({where[0]:.5g}, {where[1]:.5g}) m: {what}; use a thinner laminate there or a larger "
        f"section{hint}",
    )


# --- size estimate (before meshing) ----------------------------------------------------------------


@dataclass(frozen=True)
class SectionMeshEstimate:
    """Element and node counts of `mesh_section`, estimated without meshing (`estimate_section_mesh`).

    Attributes
    ----------
    stations
        Stations along the contour (exact: rule 1 of the module docstring, before the corner rules).
    skin_elements
        Stations x skin sub-layers (exact up to the corner rules).
    core_elements
        Estimated core elements (quadrilaterals, or triangles when ``core_quadrilaterals`` is false).
    nodes
        Estimated nodes.
    """

    stations: int
    skin_elements: int
    core_elements: int
    nodes: int

    @property
    def elements(self) -> int:
        """Skin and core elements."""
        return self.skin_elements + self.core_elements


def estimate_section_mesh(section: Section, settings: SectionMeshSettings | None = None) -> SectionMeshEstimate:
    """Element and node counts of the section's mesh, in milliseconds and whatever the section's size.

    The stations are computed exactly (rule 1, on the contour alone); the skin has one element per
    station and sub-layer. The core's element count is the integral of 1 / (a h(d)^2) over the core
    (a = the element area in units of h^2: sqrt(3)/4 for a triangle, twice that for a quadrilateral),
    with the size h(d) growing as gmsh's "Extend" field does, linearly from the mean station spacing on
    the skin's inner boundary to ``core_element_size`` at the field's ``DistMax``, and the core
    described by its level sets: at distance d from the boundary their length is L(d) = P (1 - d / d*),
    P the inner perimeter and d* = 2 A / P, so that they sweep the core area A exactly. Against gmsh on
    the default foil (chords 0.25 to 2 m, refinement factors 0.25 to 2, quadrilaterals and triangles)
    the core counts are within -12 % to +7 % (the element counts -7 % to +6 %, the nodes 0 to +9 %) after
    the measured excess `_GMSH_ELEMENT_EXCESS`.

    Parameters
    ----------
    section
        The section (contour, skin, core).
    settings
        Mesh settings (default `SectionMeshSettings()`).
    """
    settings = settings or SectionMeshSettings()
    contour = section.contour
    arcs, _ = _station_arcs(contour, settings)
    stations = len(arcs)
    layers = _layers(section, settings.elements_per_ply)
    sublayers = len(layers.fractions) - 1 if section.skin is not None else 0
    skin_elements = stations * sublayers
    nodes = stations * (sublayers + 1)
    core_elements = 0
    if section.core is not None:
        perimeter = contour.perimeter
        area = max(contour.area - perimeter * layers.depth, 0.0)
        boundary_size = perimeter / stations
        smallest = float(np.min(np.diff(np.concatenate([arcs, [perimeter]]))))
        size = settings.core_element_size
        reach = max(size - smallest, 0.0) / settings.core_growth  # gmsh's DistMax (`_mesh_polygon`)
        extent = 2.0 * area / perimeter  # d*
        distance = np.linspace(0.0, extent, 2001)
        if size > boundary_size:
            ramp = np.minimum(distance / reach, 1.0) if reach > 0.0 else np.ones_like(distance)
            local = boundary_size + (size - boundary_size) * ramp
        else:
            local = np.full_like(distance, size)
        density = perimeter * (1.0 - distance / extent) / local**2
        element_area = _QUADRILATERAL_AREA if settings.core_quadrilaterals else _TRIANGLE_AREA
        integral = float(np.sum(0.5 * (density[1:] + density[:-1]) * np.diff(distance)))
        core_elements = math.ceil(_GMSH_ELEMENT_EXCESS * integral / element_area)
        # interior nodes: one per quadrilateral, one per two triangles (Euler's formula)
        nodes += core_elements if settings.core_quadrilaterals else core_elements // 2
    return SectionMeshEstimate(stations, skin_elements, core_elements, nodes)


# --- the mesher ---------------------------------------------------------------------------------------


def mesh_section(section: Section, settings: SectionMeshSettings | None = None) -> SectionMesh:
    """The finite element mesh of a section (rules in the module docstring).

    Parameters
    ----------
    section
        Contour, skin and core.
    settings
        Element sizes and meshing rules (default `SectionMeshSettings()`).

    Returns
    -------
    SectionMesh
        Nodes (x, z), quadrilateral and triangle groups with their global-frame stiffness and density;
        ``info`` records the station and layer counts, the sharp-corner rule applied and timings.

    Raises
    ------
    InputError
        When the skin does not fit in the section, a part of the contour has no skin region, or the
        resulting mesh is unusable.
    """
    start = time.perf_counter()
    settings = settings or SectionMeshSettings()
    contour = section.contour
    layers = _layers(section, settings.elements_per_ply)
    stations = _stations(contour, settings, layers.depth)
    n_stations = len(stations.arc)
    extent = float(np.ptp(contour.points, axis=0).max())
    tolerance = 1e-9 * extent
    label_names = ["core"]
    label_of: dict[tuple[str, int], int] = {}

    node_list = [stations.outer]
    elements_quads, elements_triangles = [], []
    quad_stiffness, triangle_stiffness = [], []
    quad_density, triangle_density, quad_labels, triangle_labels = [], [], [], []
    core_boundary = stations.outer
    if section.skin is not None:
        fractions = layers.fractions
        n_levels = len(fractions)
        # node positions along each column: a fraction of the column everywhere, except in sharp-corner
        # wedges, where the local laminate keeps its thickness while there is room and the deeper
        # (core) levels are compressed first; where there is no room the plies share what there is
        column = stations.inner - stations.outer
        length = np.linalg.norm(column, axis=1)
        level_depth = fractions * layers.depth
        position = fractions[None, :] * length[:, None]
        if stations.wedge.any():
            station_region = section.skin.region_indices(*contour.region_coordinates(stations.arc))
            region_thickness = np.array([region.laminate.thickness for region in section.skin.regions] + [layers.depth])
            thickness = region_thickness[station_region]  # index -1 (no region) takes the full depth
            for i in np.nonzero(stations.wedge)[0]:
                t, available = thickness[i], length[i]
                if available >= t and layers.depth > t * (1 + 1e-9):
                    core_share = (available - t) / (layers.depth - t)
                    position[i] = np.where(level_depth <= t, level_depth, t + (level_depth - t) * core_share)
                else:
                    position[i] = np.minimum(level_depth * available / t, available)
        direction = column / np.where(length > 0, length, 1.0)[:, None]
        nodes = stations.outer[:, None, :] + position[:, :, None] * direction[:, None, :]
        flat = nodes.reshape(-1, 2)
        representative, _ = _merge_coincident(flat, tolerance)
        ids = representative.reshape(n_stations, n_levels)

        # element columns: station i -> i + 1 (counter-clockwise), sub-layer s -> s + 1 (inward)
        following = np.roll(np.arange(n_stations), -1)
        s = np.arange(n_levels - 1)
        quads = np.stack(
            [ids[:, None, :-1], ids[following][:, None, :-1], ids[following][:, None, 1:], ids[:, None, 1:]], axis=-1
        )[:, 0]  # (n_columns, n_sub, 4)
        mid_arc = stations.arc + 0.5 * np.mod(np.roll(stations.arc, -1) - stations.arc, contour.perimeter)
        region = section.skin.region_indices(*contour.region_coordinates(mid_arc))
        if np.any(region < 0):
            first = _points_at(contour, mid_arc[region < 0][:1])[0]
            raise InputError(
                f"{section.name}.skin.regions",
                f"no skin region covers the contour near (x, z) = ({first[0]:.5g}, {first[1]:.5g}) m; "
                "cover the whole contour (e.g. a last region without range)",
            )
        ply = layers.ply_of_region[region][:, layers.union_of_sublayer[s]]  # (n_columns, n_sub)
        axis1, axis2, axis3 = _column_frames(stations.outer)
        stiffness = np.zeros((*ply.shape, 6, 6))
        density = np.zeros(ply.shape)
        labels = np.zeros(ply.shape, dtype=np.int64)
        present = ply >= 0
        if section.core is not None:
            stiffness[~present] = global_stiffness(section.core, CORE_AXES)
            density[~present] = section.core.density
        for r, skin_region in enumerate(section.skin.regions):
            columns = np.nonzero(region == r)[0]
            if not len(columns):
                continue
            laminate = skin_region.laminate
            if section.skin.angle_reference is AngleReference.PLANFORM:
                angles = local_ply_angles(laminate.angles_deg, axis1[columns], axis3[columns])
            else:
                angles = np.broadcast_to(laminate.angles_deg, (len(columns), len(laminate.plies)))
            for p, layer_ply in enumerate(laminate.plies):
                theta = np.deg2rad(angles[:, p])[:, None]
                fibre = np.cos(theta) * axis1[columns] + np.sin(theta) * axis2[columns]
                transverse = -np.sin(theta) * axis1[columns] + np.cos(theta) * axis2[columns]
                axes = np.stack([fibre, transverse, axis3[columns]], axis=-1)
                column_stiffness = global_stiffness(layer_ply.material, axes)
                key = (laminate.name, p)
                if key not in label_of:
                    label_of[key] = len(label_names)
                    label_names.append(f"{laminate.name} ply {p} ({layer_ply.material.name})")
                rows, sublayers = np.nonzero(ply[columns] == p)
                stiffness[columns[rows], sublayers] = column_stiffness[rows]
                density[columns[rows], sublayers] = layer_ply.material.density
                labels[columns[rows], sublayers] = label_of[key]
        filled = present | (section.core is not None)
        quads, stiffness, density, labels = quads[filled], stiffness[filled], density[filled], labels[filled]
        genuine, triangles, is_quad, is_triangle = _collapse_degenerate(quads)
        merged_coordinates = np.zeros((int(representative.max()) + 1, 2))
        merged_coordinates[representative] = flat
        for connectivity, kind in ((genuine, "quadrilateral"), (triangles, "triangle")):
            if not len(connectivity):
                continue
            p = merged_coordinates[connectivity]
            previous, nxt = np.roll(p, 1, axis=1), np.roll(p, -1, axis=1)
            corner = (nxt[..., 0] - p[..., 0]) * (previous[..., 1] - p[..., 1]) - (nxt[..., 1] - p[..., 1]) * (
                previous[..., 0] - p[..., 0]
            )
            bad = np.any(corner <= 0.0, axis=1)
            if bad.any():
                raise _skin_too_thick(section, p[int(np.argmax(bad))].mean(axis=0), f"a skin {kind} is inverted")
        node_list = [merged_coordinates]
        elements_quads.append(genuine)
        elements_triangles.append(triangles)
        quad_stiffness.append(stiffness[is_quad])
        triangle_stiffness.append(stiffness[is_triangle])
        quad_density.append(density[is_quad])
        triangle_density.append(density[is_triangle])
        quad_labels.append(labels[is_quad])
        triangle_labels.append(labels[is_triangle])

        # the skin's inner boundary (the core boundary), without the split lines of sharp corners
        loop = ids[:, -1].tolist()
        safe_start = 0
        if stations.sharp_corners:
            apexes = np.array([record["apex_m"] for record in stations.sharp_corners])
            far = np.min(np.linalg.norm(stations.outer[:, None, :] - apexes[None], axis=2), axis=1)
            safe_start = int(np.argmax(far))
        inner_loop = _without_spikes(loop, safe_start)
        inner_points = merged_coordinates[inner_loop]
        if len(inner_loop) < 3 or polygon_properties(inner_points)[0] <= 0:
            raise _skin_too_thick(section, contour.points.mean(axis=0), "its inner surface encloses no area")
        crossings = segments_intersections(inner_points)
        if crossings:
            raise _skin_too_thick(section, inner_points[crossings[0][0]], "its inner surface crosses itself")
        core_boundary_ids = np.asarray(inner_loop)
        core_boundary = inner_points
    else:
        core_boundary_ids = np.arange(n_stations)
    skin_time = time.perf_counter()

    core_info = {}
    if section.core is not None:
        interior, triangles, quads = _mesh_polygon(
            core_boundary, settings.core_element_size, settings.core_growth, settings.core_quadrilaterals
        )
        offset = len(node_list[0])
        mapping = np.concatenate([core_boundary_ids, offset + np.arange(len(interior))])
        node_list.append(interior)
        core_stiffness = global_stiffness(section.core, CORE_AXES)
        for connectivity, store_elements, store_stiffness, store_density, store_labels in (
            (quads, elements_quads, quad_stiffness, quad_density, quad_labels),
            (triangles, elements_triangles, triangle_stiffness, triangle_density, triangle_labels),
        ):
            store_elements.append(mapping[connectivity])
            store_stiffness.append(np.broadcast_to(core_stiffness, (len(connectivity), 6, 6)))
            store_density.append(np.full(len(connectivity), section.core.density))
            store_labels.append(np.zeros(len(connectivity), dtype=np.int64))
        core_info = {"core_quadrilaterals": len(quads), "core_triangles": len(triangles)}
    core_time = time.perf_counter()

    all_nodes = np.vstack(node_list)
    quads_all = np.vstack(elements_quads) if elements_quads else np.zeros((0, 4), dtype=np.int64)
    triangles_all = np.vstack(elements_triangles) if elements_triangles else np.zeros((0, 3), dtype=np.int64)
    # drop nodes in no element (merged duplicates, empty layers of a hollow section) and renumber
    used = np.zeros(len(all_nodes), dtype=bool)
    used[quads_all.ravel()] = True
    used[triangles_all.ravel()] = True
    renumber = np.cumsum(used) - 1
    all_nodes = all_nodes[used]
    quads_all, triangles_all = renumber[quads_all], renumber[triangles_all]
    groups = []
    if len(quads_all):
        groups.append(
            ElementGroup(
                ElementKind.QUAD4,
                _counter_clockwise(all_nodes, quads_all),
                np.concatenate(quad_stiffness),
                np.concatenate(quad_density),
                np.concatenate(quad_labels),
            )
        )
    if len(triangles_all):
        groups.append(
            ElementGroup(
                ElementKind.TRIANGLE3,
                _counter_clockwise(all_nodes, triangles_all),
                np.concatenate(triangle_stiffness),
                np.concatenate(triangle_density),
                np.concatenate(triangle_labels),
            )
        )
    spacing = np.linalg.norm(np.roll(stations.outer, -1, axis=0) - stations.outer, axis=1)
    info = {
        "section": section.name,
        "settings": {
            "skin_element_size_m": settings.skin_element_size,
            "elements_per_ply": settings.elements_per_ply,
            "core_element_size_m": settings.core_element_size,
            "max_turning_angle_deg": settings.max_turning_angle_deg,
            "sharp_corner_angle_deg": settings.sharp_corner_angle_deg,
            "core_quadrilaterals": settings.core_quadrilaterals,
            "core_growth": settings.core_growth,
        },
        "stations": n_stations,
        "station_spacing_m": {"min": float(spacing.min()), "max": float(spacing.max())},
        "skin_depth_m": layers.depth,
        "skin_sublayers": max(len(layers.fractions) - 1, 0),
        "sharp_corners": stations.sharp_corners,
        **core_info,
        "time_s": {"skin": skin_time - start, "core": core_time - skin_time, "mesh": time.perf_counter() - start},
    }
    mesh = SectionMesh(all_nodes, tuple(groups), tuple(label_names), info)
    problems = mesh_quality_errors(mesh)
    if problems:
        raise InputError(f"{section.name} mesh", "; ".join(problems))
    return mesh
