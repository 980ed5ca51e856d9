"""Meshing a `Section`: structured ply layers laid inward from the contour, an unstructured core (gmsh).

Rules (each one is what the code below does; it applies them as 1, 3, 4, 2, 6, 5, 6: the corners are
settled on the stations before the layers are laid, and the skin is checked before the core is meshed
against it):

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

Where each rule is: `_place_stations` (1); `_stack_layers` and `_lay_skin` (2); `_clear_mitred_corners`
and `_mitred_offset` (3); `_split_sharp_corner`, `_compress_wedge_columns` and `_collapse_degenerate`
(4); `_skin_inner_boundary` and `_mesh_core` (5); `_merge_coincident`, `_check_skin_elements`,
`_check_core_boundary`, `_assembled` and `_checked` (6). `_stations` applies rules 1, 3 and 4 to the
contour; `mesh_section` composes the stations, the skin, the core and the checks.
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
from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError
from hydrofoil.case import Skin
from hydrofoil.geometry import polygon_properties
from hydrofoil.laminates import AngleReference, Laminate, local_ply_angles
from hydrofoil.materials import OrthotropicMaterial

__all__ = ["CORE_AXES", "SectionMeshEstimate", "estimate_section_mesh", "mesh_section"]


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


# --- rule 1: stations along the contour ------------------------------------------------------------


def _closed(values: FloatArray) -> FloatArray:
    return np.concatenate([values, values[:1]])


def _points_at(contour: Contour, arc_positions: FloatArray) -> FloatArray:
    """Points (k, 2) of the contour at arc positions (k,) from point 0, m."""
    arc = contour.arc_length()
    s = np.mod(arc_positions, arc[-1])
    return np.column_stack(
        [np.interp(s, arc, _closed(contour.points[:, 0])), np.interp(s, arc, _closed(contour.points[:, 1]))]
    )


def _place_stations(contour: Contour, settings: SectionMeshSettings) -> tuple[FloatArray, IntArray]:
    """Rule 1: arc positions (n,) of the stations, m, and the contour vertex of each break station (n,).

    A break station (contour point 0, the leading edge, a corner) carries its contour vertex index;
    the stations between breaks carry -1.
    """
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


def _signed_distance(arcs: FloatArray, origin: float, perimeter: float) -> FloatArray:
    """Arc distances (n,) from ``origin`` to ``arcs`` along the closed contour, in [-perimeter/2, perimeter/2), m."""
    return np.mod(arcs - origin + 0.5 * perimeter, perimeter) - 0.5 * perimeter


@dataclass(frozen=True)
class _Corners:
    """The contour's corners at break stations, by the rule that applies to them (3 or 4)."""

    interior: FloatArray  # (n_vertices,) interior angle at each contour vertex, rad
    sharp: list[int]  # contour vertices below ``sharp_corner_angle_deg``: the wedge rule (4)
    mitred: list[int]  # the other convex corners: the mitre rule (3)


def _classified_corners(contour: Contour, vertex: IntArray, settings: SectionMeshSettings) -> _Corners:
    """The corners among the break stations' vertices (n,), sharp (rule 4) or mitred (rule 3)."""
    turning = contour.turning_angles()
    interior = math.pi - turning  # interior angle at each contour vertex
    corner_vertices = [int(v) for v in vertex if v >= 0 and abs(turning[v]) > _CORNER_TURNING_RAD]
    sharp_limit = math.radians(settings.sharp_corner_angle_deg)
    sharp = [v for v in corner_vertices if interior[v] < sharp_limit]
    mitred = [v for v in corner_vertices if interior[v] >= sharp_limit and interior[v] < math.pi]
    return _Corners(interior, sharp, mitred)


# --- rule 3: mitred corners ------------------------------------------------------------------------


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


def _mitred_offset(outer: FloatArray, depth: float) -> FloatArray:
    """Rule 3: inner points (n, 2) of the stations (n, 2), the polygon's mitred inward offset by depth (m)."""
    return outer - depth * _mitre_vectors(outer)


def _clear_mitred_corners(
    contour: Contour, arcs: FloatArray, vertex: IntArray, corners: _Corners, depth: float
) -> tuple[FloatArray, IntArray]:
    """Rule 3: the stations (arcs (n,), vertices (n,)) without those too close to a mitred corner.

    A station closer to a mitred corner than 1.5 depth cot(angle/2) would make the corner's
    quadrilaterals non-convex; the break stations always stay.
    """
    perimeter = contour.perimeter
    contour_arc = contour.arc_length()
    keep = np.ones(len(arcs), dtype=bool)
    for v in corners.mitred:
        clearance = _MITRE_CLEARANCE * depth / math.tan(0.5 * corners.interior[v])
        keep &= (np.abs(_signed_distance(arcs, contour_arc[v], perimeter)) >= clearance) | (vertex >= 0)
    return arcs[keep], vertex[keep]


# --- rule 4: sharp corners (the trailing-edge wedge) -----------------------------------------------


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


@dataclass(frozen=True)
class _RegularStations:
    """The stations before the wedge rule, each with its mitred inner point."""

    arcs: FloatArray  # (n,) arc positions from contour point 0, m
    vertex: IntArray  # (n,) contour vertex of a break station, -1 elsewhere
    inner: FloatArray  # (n, 2) mitred inner points (rule 3), m


@dataclass(frozen=True)
class _Wedge:
    """The wedge of one sharp corner: the stations it replaces and the pairs it adds (rule 4)."""

    apex_index: int  # index of the apex station among the stations the wedge replaces from
    apex: FloatArray  # (2,) the corner A, m: the inner point of its zero-depth column
    replaced: NDArray[np.bool_]  # (n,) stations between the feet of X on both sides
    split: FloatArray  # (k, 2) inner nodes B_0 = X ... B_(k-1) on the split line, m
    next_arcs: FloatArray  # (k,) arc positions of the stations after the apex that end at B_j, m
    previous_arcs: FloatArray  # (k,) the same before the apex, m
    record: dict  # what ``info["sharp_corners"]`` records of the corner


def _meeting_point(regular_inner: FloatArray, apex_index: int, distance: FloatArray, window: float) -> FloatArray:
    """The point X (2,) where the inner offsets of the two sides of a sharp corner meet, m.

    ``regular_inner`` (n, 2) are the stations' mitred inner points, ``distance`` (n,) their signed arc
    distances from the apex; the stations within ``window`` of the apex on each side form the two
    inner polylines, both starting at the apex's inner point.
    """
    order_next = np.nonzero((distance > 0) & (distance <= window))[0]
    order_next = order_next[np.argsort(distance[order_next])]
    order_previous = np.nonzero((distance < 0) & (distance >= -window))[0]
    order_previous = order_previous[np.argsort(-distance[order_previous])]
    upper = np.vstack([regular_inner[apex_index], regular_inner[order_next]])
    lower = np.vstack([regular_inner[apex_index], regular_inner[order_previous]])
    return _first_crossing(upper, lower)


def _split_sharp_corner(
    contour: Contour,
    settings: SectionMeshSettings,
    depth: float,
    stations: _RegularStations,
    v: int,
    interior_angle: float,
) -> _Wedge:
    """Rule 4 at the sharp corner of contour vertex v (interior angle in rad): the split line and its stations."""
    arcs, vertex, regular_inner = stations.arcs, stations.vertex, stations.inner
    perimeter = contour.perimeter
    contour_arc = contour.arc_length()
    apex_index = int(np.nonzero(vertex == v)[0][0])
    apex = contour.points[v]
    apex_arc = contour_arc[v]
    window = 4.0 * depth / math.tan(0.5 * interior_angle) + 4.0 * settings.skin_element_size
    distance = _signed_distance(arcs, apex_arc, perimeter)
    meeting = _meeting_point(regular_inner, apex_index, distance, window)

    # the two sides of the corner as dense polylines (arc positions unwrapped around the apex)
    dense_distance = _signed_distance(contour_arc[:-1], apex_arc, perimeter)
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
    replaced = (distance > foot_previous_arc[0] - apex_arc - margin) & (distance < foot_next_arc[0] - apex_arc + margin)
    replaced[apex_index] = False
    record = {
        "apex_m": apex.tolist(),
        "meeting_point_m": meeting.tolist(),
        "wedge_length_m": length,
        "feet_m": [foot_previous[0].tolist(), foot_next[0].tolist()],
        "wedge_columns_per_side": n_wedge,
        "interior_angle_deg": math.degrees(interior_angle),
    }
    return _Wedge(apex_index, apex, replaced, split, next_station_arcs, previous_station_arcs, record)


# --- the stations of rules 1, 3 and 4 --------------------------------------------------------------


@dataclass(frozen=True)
class _Stations:
    """Stations along the contour: outer points, arc positions, inner points, kind."""

    outer: FloatArray  # (n, 2)
    arc: FloatArray  # (n,) arc position from contour point 0, m (unwrapped into [0, perimeter))
    inner: FloatArray  # (n, 2): the end of each station's column (mitred offset or split-line node), m
    sharp_corners: list[dict]
    wedge: NDArray[np.bool_]  # (n,): station of a sharp-corner wedge (inner point on the split line or the apex)


def _stations(contour: Contour, settings: SectionMeshSettings, depth: float) -> _Stations:
    """Stations with their inner points (rules 1, 3 and 4 of the module docstring), for a skin depth in m."""
    arcs, vertex = _place_stations(contour, settings)
    if depth <= 0.0:
        n = len(arcs)
        return _Stations(_points_at(contour, arcs), arcs, np.full((n, 2), np.nan), [], np.zeros(n, dtype=bool))
    corners = _classified_corners(contour, vertex, settings)
    arcs, vertex = _clear_mitred_corners(contour, arcs, vertex, corners, depth)
    regular = _RegularStations(arcs, vertex, _mitred_offset(_points_at(contour, arcs), depth))
    wedges = [_split_sharp_corner(contour, settings, depth, regular, v, corners.interior[v]) for v in corners.sharp]
    return _stations_with_wedges(contour, arcs, wedges, depth)


def _stations_with_wedges(contour: Contour, arcs: FloatArray, wedges: list[_Wedge], depth: float) -> _Stations:
    """The stations at arc positions (n,) with each wedge's stations in place of those it replaces.

    The apex of a wedge keeps its station with a zero-depth column; every other station that is not
    on a split line ends at the mitred offset of the final station polygon (rule 3).
    """
    perimeter = contour.perimeter
    remove = np.zeros(len(arcs), dtype=bool)
    inner = np.full((len(arcs), 2), np.nan)  # NaN: mitred offset, computed on the final stations
    extra_arcs, extra_inner = [], []
    for wedge in wedges:
        remove |= wedge.replaced
        extra_arcs += [wedge.next_arcs, wedge.previous_arcs]
        extra_inner += [wedge.split, wedge.split]
        inner[wedge.apex_index] = wedge.apex  # zero-depth column at the apex
    arcs_all = np.concatenate([arcs[~remove], *extra_arcs]) if extra_arcs else arcs
    inner_all = np.vstack([inner[~remove], *extra_inner]) if extra_inner else inner
    arcs_all = np.mod(arcs_all, perimeter)
    order = np.argsort(arcs_all, kind="stable")
    arcs_all, inner_all = arcs_all[order], inner_all[order]
    on_split_line = ~np.isnan(inner_all[:, 0])
    outer_all = _points_at(contour, arcs_all)
    inner_all = np.where(np.isnan(inner_all), _mitred_offset(outer_all, depth), inner_all)
    return _Stations(outer_all, arcs_all, inner_all, [wedge.record for wedge in wedges], on_split_line)


# --- rule 2: layers and materials ------------------------------------------------------------------


@dataclass(frozen=True)
class _Layers:
    """Through-thickness structure shared by every station."""

    levels: FloatArray  # (n_union + 1,) depths of the union of ply interfaces, m
    fractions: FloatArray  # (n_sub + 1,) node levels as fractions of the deepest level
    union_of_sublayer: IntArray  # (n_sub,)
    ply_of_region: IntArray  # (n_regions, n_union): ply index, -1 below the laminate

    @property
    def depth(self) -> float:
        return float(self.levels[-1])


def _stack_layers(section: Section, elements_per_ply: int) -> _Layers:
    """Rule 2: the through-thickness levels of the skin (the union of the ply interfaces), its sub-layers."""
    if section.skin is None:
        return _Layers(np.zeros(1), np.zeros(1), np.zeros(0, dtype=np.int64), np.zeros((0, 0), dtype=np.int64))
    interface_depths = [0.0]
    for region in section.skin.regions:
        interface_depths += np.cumsum([ply.thickness for ply in region.laminate.plies]).tolist()
    depths = np.sort(np.asarray(interface_depths))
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


@dataclass(frozen=True)
class _Elements:
    """Elements of one topology with their material."""

    connectivity: IntArray  # (n, k) node numbers in the whole mesh
    stiffness: FloatArray  # (n, 6, 6) global-frame stiffness, Voigt order, Pa
    density: FloatArray  # (n,) kg/m^3
    labels: IntArray  # (n,) index into the mesh's label names


def _no_elements(n_nodes: int) -> _Elements:
    """No element of a topology with n_nodes nodes."""
    return _Elements(
        np.zeros((0, n_nodes), dtype=np.int64), np.zeros((0, 6, 6)), np.zeros(0), np.zeros(0, dtype=np.int64)
    )


@dataclass(frozen=True)
class _Part:
    """The nodes a part of the mesh (the skin or the core) adds, and its elements."""

    nodes: FloatArray  # (m, 2) (x, z), m; numbered after those of the parts before it
    quadrilaterals: _Elements
    triangles: _Elements


@dataclass(frozen=True)
class _CoreBoundary:
    """The closed node loop that bounds the core (counter-clockwise)."""

    ids: IntArray  # (k,) node numbers in the skin part
    points: FloatArray  # (k, 2) (x, z), m


@dataclass(frozen=True)
class _Skin:
    """The skin's part of the mesh, the names of its plies and the boundary it leaves to the core."""

    part: _Part
    label_names: tuple[str, ...]  # "core" first (label 0), then one per laminate and ply
    core_boundary: _CoreBoundary


@dataclass(frozen=True)
class _PlyAssignment:
    """The material of every element of the skin's columns (n_columns, n_sub)."""

    stiffness: FloatArray  # (n_columns, n_sub, 6, 6), Pa
    density: FloatArray  # (n_columns, n_sub), kg/m^3
    labels: IntArray  # (n_columns, n_sub)
    filled: NDArray[np.bool_]  # (n_columns, n_sub): a ply, or the core below a thinner laminate
    label_names: tuple[str, ...]

    def elements(self, connectivity: IntArray, selected: NDArray[np.bool_]) -> _Elements:
        """The filled elements chosen by ``selected`` (among the filled ones), with ``connectivity``."""
        return _Elements(
            connectivity,
            self.stiffness[self.filled][selected],
            self.density[self.filled][selected],
            self.labels[self.filled][selected],
        )


def _column_nodes(section: Section, skin: Skin, stations: _Stations, layers: _Layers) -> FloatArray:
    """Rule 2: the nodes (n_stations, n_levels, 2) of every station's column, from outer to inner point, m.

    The levels are a fraction of the column everywhere, except in sharp-corner wedges (rule 4).
    """
    column = stations.inner - stations.outer
    length = np.linalg.norm(column, axis=1)
    position = layers.fractions[None, :] * length[:, None]
    if stations.wedge.any():
        position = _compress_wedge_columns(section, skin, stations, layers, position, length)
    direction = column / np.where(length > 0, length, 1.0)[:, None]
    return stations.outer[:, None, :] + position[:, :, None] * direction[:, None, :]


def _compress_wedge_columns(
    section: Section, skin: Skin, stations: _Stations, layers: _Layers, position: FloatArray, length: FloatArray
) -> FloatArray:
    """Rule 4: node depths (n_stations, n_levels) with the wedge columns (of lengths (n_stations,)) compressed.

    In a wedge column the local laminate keeps its thickness while there is room and the deeper (core)
    levels are compressed first; where there is no room the plies share what there is.
    """
    level_depth = layers.fractions * layers.depth
    contour = section.contour
    station_region = skin.region_indices(*contour.region_coordinates(stations.arc))
    region_thickness = np.array([region.laminate.thickness for region in skin.regions] + [layers.depth])
    thickness = region_thickness[station_region]  # index -1 (no region) takes the full depth
    compressed = position.copy()
    for i in np.nonzero(stations.wedge)[0]:
        t, available = thickness[i], length[i]
        if available >= t and layers.depth > t * (1 + 1e-9):
            core_share = (available - t) / (layers.depth - t)
            compressed[i] = np.where(level_depth <= t, level_depth, t + (level_depth - t) * core_share)
        else:
            compressed[i] = np.minimum(level_depth * available / t, available)
    return compressed


def _column_quadrilaterals(ids: IntArray) -> IntArray:
    """Rule 2: the elements (n_columns, n_sub, 4) between the column nodes ids (n_stations, n_levels).

    Column i joins station i to i + 1 (counter-clockwise), sub-layer s joins level s to s + 1 (inward).
    """
    following = np.roll(np.arange(len(ids)), -1)
    return np.stack(
        [ids[:, None, :-1], ids[following][:, None, :-1], ids[following][:, None, 1:], ids[:, None, 1:]], axis=-1
    )[:, 0]


def _column_regions(section: Section, skin: Skin, stations: _Stations) -> IntArray:
    """Rule 2: the skin region (n_columns,) containing each column's mid-point; every column needs one."""
    contour = section.contour
    mid_arc = stations.arc + 0.5 * np.mod(np.roll(stations.arc, -1) - stations.arc, contour.perimeter)
    region = skin.region_indices(*contour.region_coordinates(mid_arc))
    if np.any(region < 0):
        first = _points_at(contour, mid_arc[region < 0][:1])[0]
        raise InputError(
            f"{section.name}.skin.regions",
            f"no skin region covers the contour near (x, z) = ({first[0]:.5g}, {first[1]:.5g}) m; "
            "cover the whole contour (e.g. a last region without range)",
        )
    return region


def _ply_angles(skin: Skin, laminate: Laminate, axis1: FloatArray, axis3: FloatArray) -> FloatArray:
    """Ply angles (n_columns, n_plies) of a laminate in columns of axes 1 and 3 (n_columns, 3), deg."""
    if skin.angle_reference is AngleReference.PLANFORM:
        return local_ply_angles(laminate.angles_deg, axis1, axis3)
    return np.broadcast_to(laminate.angles_deg, (len(axis1), len(laminate.plies)))


def _ply_axes(angle_deg: FloatArray, axis1: FloatArray, axis2: FloatArray, axis3: FloatArray) -> FloatArray:
    """Material axes (n, 3, 3) (columns: fibre, transverse, normal) of plies at angles (n,) deg from axis 1."""
    theta = np.deg2rad(angle_deg)[:, None]
    fibre = np.cos(theta) * axis1 + np.sin(theta) * axis2
    transverse = -np.sin(theta) * axis1 + np.cos(theta) * axis2
    return np.stack([fibre, transverse, axis3], axis=-1)


def _assign_plies(section: Section, skin: Skin, layers: _Layers, outer: FloatArray, region: IntArray) -> _PlyAssignment:
    """Rule 2: each element of the columns takes its region's ply in its column's frame, or the core below.

    ``outer`` (n_stations, 2) are the stations, ``region`` (n_columns,) the region of each column.
    """
    ply = layers.ply_of_region[region][:, layers.union_of_sublayer]  # (n_columns, n_sub)
    axis1, axis2, axis3 = _column_frames(outer)
    stiffness = np.zeros((*ply.shape, 6, 6))
    density = np.zeros(ply.shape)
    labels = np.zeros(ply.shape, dtype=np.int64)
    present = ply >= 0
    if section.core is not None:
        stiffness[~present] = global_stiffness(section.core, CORE_AXES)
        density[~present] = section.core.density
    label_names = ["core"]
    label_of: dict[tuple[str, int], int] = {}
    for r, skin_region in enumerate(skin.regions):
        columns = np.nonzero(region == r)[0]
        if not len(columns):
            continue
        laminate = skin_region.laminate
        angles = _ply_angles(skin, laminate, axis1[columns], axis3[columns])
        for p, layer_ply in enumerate(laminate.plies):
            axes = _ply_axes(angles[:, p], axis1[columns], axis2[columns], axis3[columns])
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
    return _PlyAssignment(stiffness, density, labels, filled, tuple(label_names))


def _lay_skin(section: Section, skin: Skin, stations: _Stations, layers: _Layers) -> _Skin:
    """Rules 2, 4 and 6 for the skin: its nodes merged, its elements with their plies, checked."""
    extent = float(np.ptp(section.contour.points, axis=0).max())
    nodes, ids = _merged_nodes(_column_nodes(section, skin, stations, layers), 1e-9 * extent)
    region = _column_regions(section, skin, stations)
    plies = _assign_plies(section, skin, layers, stations.outer, region)
    quads = _column_quadrilaterals(ids)[plies.filled]
    genuine, triangles, is_quad, is_triangle = _collapse_degenerate(quads)
    _check_skin_elements(section, nodes, genuine, triangles)
    part = _Part(nodes, plies.elements(genuine, is_quad), plies.elements(triangles, is_triangle))
    return _Skin(part, plies.label_names, _skin_inner_boundary(section, stations, ids, nodes))


def _bare_contour(stations: _Stations) -> _Skin:
    """No skin: the stations are the mesh's first nodes and bound the core (rule 5)."""
    n = len(stations.arc)
    part = _Part(stations.outer, _no_elements(4), _no_elements(3))
    return _Skin(part, ("core",), _CoreBoundary(np.arange(n), stations.outer))


# --- rule 5: the core ------------------------------------------------------------------------------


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


def _skin_inner_boundary(section: Section, stations: _Stations, ids: IntArray, nodes: FloatArray) -> _CoreBoundary:
    """Rule 5: the skin's inner boundary (the core's), without the split lines of sharp corners; checked.

    ``ids`` (n_stations, n_levels) number the column nodes in ``nodes`` (m, 2).
    """
    loop = ids[:, -1].tolist()
    safe_start = 0  # start the loop away from every apex, so no spike straddles its ends
    if stations.sharp_corners:
        apexes = np.array([record["apex_m"] for record in stations.sharp_corners])
        far = np.min(np.linalg.norm(stations.outer[:, None, :] - apexes[None], axis=2), axis=1)
        safe_start = int(np.argmax(far))
    inner_loop = _without_spikes(loop, safe_start)
    inner_points = nodes[inner_loop]
    _check_core_boundary(section, inner_points)
    return _CoreBoundary(np.asarray(inner_loop), inner_points)


def _mesh_core(core: OrthotropicMaterial, skin: _Skin, settings: SectionMeshSettings) -> _Part:
    """Rule 5: the core meshed inside the skin's inner boundary, numbered after the skin's nodes."""
    boundary = skin.core_boundary
    interior, triangles, quads = _mesh_polygon(
        boundary.points, settings.core_element_size, settings.core_growth, settings.core_quadrilaterals
    )
    mapping = np.concatenate([boundary.ids, len(skin.part.nodes) + np.arange(len(interior))])
    core_stiffness = global_stiffness(core, CORE_AXES)

    def core_elements(connectivity: IntArray) -> _Elements:
        n = len(connectivity)
        return _Elements(
            mapping[connectivity],
            np.broadcast_to(core_stiffness, (n, 6, 6)),
            np.full(n, core.density),
            np.zeros(n, dtype=np.int64),
        )

    return _Part(interior, core_elements(quads), core_elements(triangles))


def _mesh_polygon(
    boundary: FloatArray, max_size: float, growth: float, quadrilaterals: bool
) -> tuple[FloatArray, IntArray, IntArray]:
    """Gmsh mesh of a simple counter-clockwise polygon whose vertices are the only boundary nodes.

    Returns the interior nodes (m, 2) and the triangles and quadrilaterals, with node numbers < n for the
    boundary vertices (in order) and n + k for interior node k.
    """
    node_tags, coordinates, element_types, element_nodes = _generate_polygon_mesh(
        boundary, max_size, growth, quadrilaterals
    )
    # gmsh tags -> our numbering: boundary vertices by position, the others appended
    n = len(boundary)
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
    for element_type, nodes in zip(element_types, element_nodes, strict=True):
        connectivity = tag_to_local[np.asarray(nodes, dtype=np.int64)]
        if element_type == 2:
            triangles = connectivity.reshape(-1, 3)
        elif element_type == 3:
            quads = connectivity.reshape(-1, 4)
        else:
            raise RuntimeError(f"unexpected gmsh element type {element_type}")
    return coordinates[~on_boundary], triangles, quads


def _generate_polygon_mesh(
    boundary: FloatArray, max_size: float, growth: float, quadrilaterals: bool
) -> tuple[IntArray, FloatArray, list[int], list[IntArray]]:
    """Gmsh's mesh of the polygon (n, 2): node tags (m,), their (x, z) (m, 2), element types and nodes.

    Every edge is a transfinite curve of two nodes; the size grows from the boundary's spacing to
    ``max_size`` (m) over (max_size - smallest boundary size) / growth (gmsh "Extend" field).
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
        element_types, _, element_nodes = gmsh.model.mesh.getElements(2, surface)
    return node_tags, coordinates, element_types, element_nodes


# --- rule 6: node merging and checks ---------------------------------------------------------------


def _merge_coincident(points: FloatArray, tolerance: float) -> tuple[IntArray, int]:
    """Representative index (n,) of every point after merging points closer than tolerance."""
    pairs = cKDTree(points).query_pairs(tolerance, output_type="ndarray")
    n = len(points)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n)) if len(pairs) else None
    if graph is None:
        return np.arange(n), n
    count, component = connected_components(graph, directed=False)
    return component.astype(np.int64), count


def _merged_nodes(column_nodes: FloatArray, tolerance: float) -> tuple[FloatArray, IntArray]:
    """Rule 6: the distinct nodes (m, 2) of the columns (n_stations, n_levels, 2) and each one's number.

    Nodes closer than ``tolerance`` (m) are one: the shared split-line nodes, the collapsed apex column.
    """
    flat = column_nodes.reshape(-1, 2)
    representative, _ = _merge_coincident(flat, tolerance)
    nodes = np.zeros((int(representative.max()) + 1, 2))
    nodes[representative] = flat
    return nodes, representative.reshape(column_nodes.shape[:2])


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


def _check_skin_elements(section: Section, nodes: FloatArray, quads: IntArray, triangles: IntArray) -> None:
    """Rule 6: raise `InputError` where a skin element (connectivity into nodes (m, 2)) is inverted."""
    for connectivity, kind in ((quads, "quadrilateral"), (triangles, "triangle")):
        if not len(connectivity):
            continue
        p = nodes[connectivity]
        previous, nxt = np.roll(p, 1, axis=1), np.roll(p, -1, axis=1)
        corner = (nxt[..., 0] - p[..., 0]) * (previous[..., 1] - p[..., 1]) - (nxt[..., 1] - p[..., 1]) * (
            previous[..., 0] - p[..., 0]
        )
        bad = np.any(corner <= 0.0, axis=1)
        if bad.any():
            raise _skin_too_thick(section, p[int(np.argmax(bad))].mean(axis=0), f"a skin {kind} is inverted")


def _check_core_boundary(section: Section, points: FloatArray) -> None:
    """Rule 6: raise `InputError` when the skin's inner boundary (k, 2) encloses nothing or crosses itself."""
    if len(points) < 3 or polygon_properties(points)[0] <= 0:
        raise _skin_too_thick(section, section.contour.points.mean(axis=0), "its inner surface encloses no area")
    crossings = segments_intersections(points)
    if crossings:
        raise _skin_too_thick(section, points[crossings[0][0]], "its inner surface crosses itself")


def _counter_clockwise(nodes: FloatArray, connectivity: IntArray) -> IntArray:
    """Connectivity with every element ordered counter-clockwise."""
    p = nodes[connectivity]
    q = np.roll(p, -1, axis=1)
    area = 0.5 * np.sum(p[..., 0] * q[..., 1] - q[..., 0] * p[..., 1], axis=1)
    out = connectivity.copy()
    out[area < 0] = out[area < 0, ::-1]
    return out


def _assembled(parts: list[_Part]) -> tuple[FloatArray, tuple[ElementGroup, ...]]:
    """Rule 6: the nodes and element groups of the parts, without the nodes in no element, renumbered.

    Dropped: the merged duplicates and the empty layers of a hollow section.
    """
    nodes = np.vstack([part.nodes for part in parts])
    quadrilaterals = [part.quadrilaterals for part in parts]
    triangles = [part.triangles for part in parts]
    quad_connectivity = np.vstack([elements.connectivity for elements in quadrilaterals])
    triangle_connectivity = np.vstack([elements.connectivity for elements in triangles])
    used = np.zeros(len(nodes), dtype=bool)
    used[quad_connectivity.ravel()] = True
    used[triangle_connectivity.ravel()] = True
    renumber = np.cumsum(used) - 1
    nodes = nodes[used]
    groups = []
    for kind, connectivity, blocks in (
        (ElementKind.QUAD4, renumber[quad_connectivity], quadrilaterals),
        (ElementKind.TRI3, renumber[triangle_connectivity], triangles),
    ):
        if len(connectivity):
            groups.append(
                ElementGroup(
                    kind,
                    _counter_clockwise(nodes, connectivity),
                    np.concatenate([block.stiffness for block in blocks]),
                    np.concatenate([block.density for block in blocks]),
                    np.concatenate([block.labels for block in blocks]),
                )
            )
    return nodes, tuple(groups)


def _checked(section: Section, mesh: SectionMesh) -> SectionMesh:
    """Rule 6: the mesh, or `InputError` listing what makes it unusable (`mesh_quality_errors`)."""
    problems = mesh_quality_errors(mesh)
    if problems:
        raise InputError(f"{section.name} mesh", "; ".join(problems))
    return mesh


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
    arcs, _ = _place_stations(contour, settings)
    stations = len(arcs)
    layers = _stack_layers(section, settings.elements_per_ply)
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
        reach = max(size - smallest, 0.0) / settings.core_growth  # gmsh's DistMax (`_generate_polygon_mesh`)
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
    layers = _stack_layers(section, settings.elements_per_ply)
    stations = _stations(section.contour, settings, layers.depth)
    skin = _lay_skin(section, section.skin, stations, layers) if section.skin is not None else _bare_contour(stations)
    skin_time = time.perf_counter()
    core = _mesh_core(section.core, skin, settings) if section.core is not None else None
    core_time = time.perf_counter()
    nodes, groups = _assembled([skin.part] if core is None else [skin.part, core])
    times = {"skin": skin_time - start, "core": core_time - skin_time, "mesh": time.perf_counter() - start}
    info = _mesh_info(section, settings, stations, layers, core, times)
    return _checked(section, SectionMesh(nodes, groups, skin.label_names, info))


def _mesh_info(
    section: Section,
    settings: SectionMeshSettings,
    stations: _Stations,
    layers: _Layers,
    core: _Part | None,
    times: dict[str, float],
) -> dict:
    """What ``SectionMesh.info`` records: the settings, the stations and layers, the corner rules, timings (s)."""
    spacing = np.linalg.norm(np.roll(stations.outer, -1, axis=0) - stations.outer, axis=1)
    core_info = {}
    if core is not None:
        core_info = {
            "core_quadrilaterals": len(core.quadrilaterals.connectivity),
            "core_triangles": len(core.triangles.connectivity),
        }
    return {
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
        "stations": len(stations.arc),
        "station_spacing_m": {"min": float(spacing.min()), "max": float(spacing.max())},
        "skin_depth_m": layers.depth,
        "skin_sublayers": max(len(layers.fractions) - 1, 0),
        "sharp_corners": stations.sharp_corners,
        **core_info,
        "time_s": times,
    }
