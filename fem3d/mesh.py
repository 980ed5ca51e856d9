"""Swept tetrahedral meshes of the foil built with gmsh.

The section of the case (its NACA contour at the root chord) is a gmsh surface in the plane y = 0
whose upper and lower curves carry a clustered node distribution (size control along the chord);
the foam inside is meshed with triangles no larger than max_thickness / thickness_elements (size
control across the thickness) and the surface is extruded along +y in graded layers (size control
along the span), first to the measurement station, then to the tip, so that the station is a layer
of nodes. gmsh splits every prism into three tetrahedra conformingly. Physical groups: ``foam``
(volume), ``skin`` (the lateral wetted surface), ``root``, ``tip`` and ``station`` (surfaces).

A tapered or twisted foil is meshed as the prismatic root-chord foil and then each node layer is
scaled about the mid-chord and twisted by `hydrofoil.Foil.section_to_global`.

Foil frame (docs/conventions.md): leading edge at x = 0, chord line on z = 0, span along +y from the clamp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from fem3d.settings import Fem3dMeshSizes, Fem3dSettings, MeshLevel
from foiltools import gmsh_session
from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError
from hydrofoil import Case

__all__ = [
    "FoilMesh",
    "FoilMeshEstimate",
    "estimate_foil_mesh",
    "face_keys",
    "foil_mesh",
    "oriented_faces",
    "span_layer_positions",
    "tetrahedron_volumes",
]


_TET_FACES = np.array([[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]])  # outward for a positive tetrahedron
#: interior nodes of gmsh's section mesh per A / h^2 (A the section area, h the smaller of the mean
#: boundary spacing and the size limit): 1 / 1.2, fitted on the default foil's coarse to 1.5 x fine
#: levels (1 / 1.5, 1 / 1.24, 1 / 1.20, 1 / 1.16); an equilateral mesh of edge h would have 1 / 0.87
_SECTION_NODES_PER_AREA = 1.0 / 1.2


@dataclass(frozen=True)
class FoilMesh:
    """A tetrahedral mesh of the foam with its tagged surfaces.

    Attributes
    ----------
    nodes : (n, 3)
        Node coordinates in the foil frame, m.
    tetrahedra : (m, 4)
        Node indices of the 4-node tetrahedra, positively oriented.
    skin_faces : (k, 3)
        Triangles of the lateral (wetted) surface, node order giving the outward normal.
    tip_faces : (k_tip, 3)
        Triangles of the tip face (outward normal +y).
    root_faces : (k_root, 3)
        Triangles of the root face (outward normal -y), where the foil is clamped.
    station_faces : (k_station, 3)
        Triangles of the internal section at the measurement station (normal +y).
    station_y
        Span position of the station, m.
    span
        Span, m.
    sizes
        The size controls the mesh was built with.
    level
        The named level, or None for explicit sizes.
    """

    nodes: FloatArray
    tetrahedra: IntArray
    skin_faces: IntArray
    tip_faces: IntArray
    root_faces: IntArray
    station_faces: IntArray
    station_y: float
    span: float
    sizes: Fem3dMeshSizes
    level: MeshLevel | None = None
    info: dict = field(default_factory=dict, compare=False)

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return len(self.nodes)

    @property
    def volume(self) -> float:
        """Foam volume, m^3."""
        return float(tetrahedron_volumes(self.nodes, self.tetrahedra).sum())

    @property
    def element_size(self) -> float:
        """Representative element size h = (volume / n_tetrahedra)^(1/3), m (for grid convergence)."""
        return (self.volume / len(self.tetrahedra)) ** (1.0 / 3.0)

    def surface_faces(self, include_tip: bool = True) -> IntArray:
        """The skin triangles (lateral surface, and the tip face when ``include_tip``), outward (k, 3)."""
        return np.vstack([self.skin_faces, self.tip_faces]) if include_tip else self.skin_faces

    @property
    def root_nodes(self) -> IntArray:
        """Nodes on the clamped root face."""
        return np.unique(self.root_faces)

    @property
    def tip_nodes(self) -> IntArray:
        """Nodes on the tip face."""
        return np.unique(self.tip_faces)

    @property
    def station_contour_nodes(self) -> IntArray:
        """Skin nodes of the station section (the points a laser sheet sees), sorted."""
        return np.intersect1d(np.unique(self.station_faces), np.unique(self.skin_faces))


def tetrahedron_volumes(nodes: FloatArray, tetrahedra: IntArray) -> FloatArray:
    """Signed volumes (m,) of tetrahedra, m^3 (positive when (1-0, 2-0, 3-0) is right-handed)."""
    p = nodes[tetrahedra]
    return np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0]) / 6.0


def face_keys(faces: IntArray, n_nodes: int) -> NDArray[np.int64]:
    """An integer key per triangle, independent of its node order (for matching faces)."""
    s = np.sort(np.asarray(faces, dtype=np.int64), axis=1)
    return (s[:, 0] * n_nodes + s[:, 1]) * n_nodes + s[:, 2]


def oriented_faces(nodes: FloatArray, tetrahedra: IntArray, faces: IntArray) -> IntArray:
    """Boundary triangles reordered so that their right-hand normal points out of their tetrahedron.

    Raises
    ------
    InputError
        When a face is not a face of any tetrahedron.
    """
    faces = np.asarray(faces, dtype=np.int64)
    n = len(nodes)
    all_faces = tetrahedra[:, _TET_FACES].reshape(-1, 3)
    opposite = tetrahedra[:, [0, 1, 2, 3]].reshape(-1)
    keys = face_keys(all_faces, n)
    order = np.argsort(keys)
    wanted = face_keys(faces, n)
    position = np.searchsorted(keys[order], wanted)
    position = np.minimum(position, len(keys) - 1)
    found = keys[order][position] == wanted
    if not found.all():
        raise InputError("mesh.faces", f"{int((~found).sum())} surface triangles are not faces of the tetrahedra")
    tip_node = opposite[order[position]]
    a, b, c = nodes[faces[:, 0]], nodes[faces[:, 1]], nodes[faces[:, 2]]
    normal = np.cross(b - a, c - a)
    inward = np.einsum("ij,ij->i", normal, nodes[tip_node] - a) > 0.0
    out = faces.copy()
    out[inward, 1], out[inward, 2] = faces[inward, 2], faces[inward, 1]
    return out


def span_layer_positions(span: float, station_y: float, n_layers: int, grading: float) -> FloatArray:
    """Layer positions y (n_layers + 1,) from 0 to the span, graded toward both ends, one on the station.

    y = L (xi - a sin(2 pi xi) / (2 pi)) with a = (g - 1) / (g + 1), so the mid-span layers are g times
    thicker than those at the ends; the layer nearest the station is then moved onto it.
    """
    if not (0.0 < station_y < span):
        raise InputError(
            "measurement.station_y_m", f"expected a station inside the span (0, {span:g}) m, got {station_y:g}"
        )
    a = (grading - 1.0) / (grading + 1.0)
    xi = np.linspace(0.0, 1.0, n_layers + 1)
    y = span * (xi - a * np.sin(2.0 * math.pi * xi) / (2.0 * math.pi))
    k = int(np.argmin(np.abs(y[1:-1] - station_y))) + 1
    y[k] = station_y
    return y


@dataclass(frozen=True)
class FoilMeshEstimate:
    """Counts of `foil_mesh`, estimated without meshing (`estimate_foil_mesh`).

    Attributes
    ----------
    section_nodes, section_boundary_nodes, section_triangles
        The section's triangulation (swept along the span).
    span_layers
        Element layers along the span.
    nodes, tetrahedra, edges
        The swept mesh: one node layer per span station, three tetrahedra per prism, and the edges of
        the layers, of the span direction and of the prisms' lateral diagonals.
    skin_points
        Nodes of the wetted surface (lateral surface and tip face).
    skin_edges
        Edges on the wetted surface.
    """

    section_nodes: int
    section_boundary_nodes: int
    section_triangles: int
    span_layers: int
    nodes: int
    tetrahedra: int
    edges: int
    skin_points: int
    skin_edges: int


def estimate_foil_mesh(case: Case, sizes: Fem3dMeshSizes) -> FoilMeshEstimate:
    """The counts of the swept mesh of ``sizes``, in microseconds whatever the sizes.

    The section's boundary carries ``chordwise_nodes`` on each surface (exact); its interior nodes are
    ``_SECTION_NODES_PER_AREA`` A / h^2 with A the section area and h the smaller of the mean boundary
    spacing and max_thickness / thickness_elements (gmsh extends the boundary sizes inward, up to that
    limit); Euler's formula gives the triangles (2 n - n_boundary - 2) and edges (n + triangles - 1).
    The sweep is exact from there. On the default foil's three levels and a level 1.5 times finer the
    nodes are within -4 % to +8 % of gmsh's, the tetrahedra within -5 % to +13 % (coarse level).
    """
    foil = case.foil
    profile = case.profile(0.0, 200)
    closed = foil.section.closed_trailing_edge
    boundary = 2 * sizes.chordwise_nodes - (2 if closed else 1)
    limit = foil.section.thickness * foil.chord / sizes.thickness_elements
    spacing = min(limit, profile.perimeter / boundary)
    interior = math.ceil(_SECTION_NODES_PER_AREA * profile.area / spacing**2)
    section_nodes = boundary + interior
    triangles = 2 * section_nodes - boundary - 2
    section_edges = section_nodes + triangles - 1
    layers = sizes.span_layers
    edges = (layers + 1) * section_edges + layers * section_nodes + layers * section_edges
    return FoilMeshEstimate(
        section_nodes=section_nodes,
        section_boundary_nodes=boundary,
        section_triangles=triangles,
        span_layers=layers,
        nodes=(layers + 1) * section_nodes,
        tetrahedra=3 * triangles * layers,
        edges=edges,
        skin_points=boundary * (layers + 1) + interior,
        skin_edges=boundary * (layers + 1) + 2 * boundary * layers + section_edges,
    )


@dataclass(frozen=True)
class _FoamEntities:
    """gmsh tags of the swept foam: the two extruded volumes and their bounding surfaces."""

    root: int
    station: int
    tip: int
    volumes: list[int]
    lateral: list[int]


@dataclass(frozen=True)
class _MeshArrays:
    """Node coordinates (n, 3) and the elements as node indices: tetrahedra (m, 4), triangles (k, 3)."""

    nodes: FloatArray
    tetrahedra: IntArray
    skin: IntArray
    root: IntArray
    tip: IntArray
    station: IntArray

    def renumbered(self, renumber: IntArray, nodes: FloatArray) -> _MeshArrays:
        """The same elements on new nodes, ``renumber`` mapping old node indices to new ones."""
        skin, root, tip, station = (renumber[a] for a in (self.skin, self.root, self.tip, self.station))
        return _MeshArrays(nodes, renumber[self.tetrahedra], skin, root, tip, station)


def _section_curves(case: Case, gmsh_geo, n_points: int) -> list[int]:
    """Gmsh curves of the root section: upper and lower splines, and the base of a blunt trailing edge."""
    profile = case.profile(0.0, n_points)
    points = profile.points
    le = profile.leading_edge_index
    tags = [gmsh_geo.addPoint(float(x), 0.0, float(z)) for x, z in points]
    upper = gmsh_geo.addSpline(tags[: le + 1])
    if case.foil.section.closed_trailing_edge:
        return [upper, gmsh_geo.addSpline([*tags[le:], tags[0]])]
    lower = gmsh_geo.addSpline(tags[le:])
    return [upper, lower, gmsh_geo.addLine(tags[-1], tags[0])]


def _section_surface(case: Case, gmsh_geo, sizes: Fem3dMeshSizes, chord_bump: float) -> int:
    """The root section as a plane surface whose upper and lower curves carry ``chordwise_nodes`` each,
    clustered toward the leading and trailing edges (gmsh's "Bump" of coefficient ``chord_bump``); a
    blunt trailing edge's base is one element.
    """
    curves = _section_curves(case, gmsh_geo, 200)
    section = gmsh_geo.addPlaneSurface([gmsh_geo.addCurveLoop(curves)])
    for curve in curves[:2]:
        gmsh_geo.mesh.setTransfiniteCurve(curve, sizes.chordwise_nodes, "Bump", chord_bump)
    if len(curves) == 3:
        gmsh_geo.mesh.setTransfiniteCurve(curves[2], 2)
    return section


def _extruded_foam(gmsh_geo, section: int, y_layers: FloatArray, k_station: int, span: float) -> _FoamEntities:
    """Sweep the section along +y in one element layer per interval of ``y_layers``: to the station
    (layer ``k_station``), then on to the tip, so the station is a surface of the geometry.
    """
    y_station = y_layers[k_station]
    first = y_layers[1 : k_station + 1] / y_station
    second = (y_layers[k_station + 1 :] - y_station) / (span - y_station)
    inner = gmsh_geo.extrude([(2, section)], 0.0, y_station, 0.0, [1] * len(first), list(first), False)
    station = inner[0][1]
    outer = gmsh_geo.extrude([(2, station)], 0.0, span - y_station, 0.0, [1] * len(second), list(second), False)
    return _FoamEntities(
        root=section,
        station=station,
        tip=outer[0][1],
        volumes=[inner[1][1], outer[1][1]],
        lateral=[e[1] for e in inner[2:]] + [e[1] for e in outer[2:]],
    )


def _tag_physical_groups(gmsh, foam: _FoamEntities) -> None:
    gmsh.model.addPhysicalGroup(3, foam.volumes, name="foam")
    gmsh.model.addPhysicalGroup(2, foam.lateral, name="skin")
    gmsh.model.addPhysicalGroup(2, [foam.root], name="root")
    gmsh.model.addPhysicalGroup(2, [foam.tip], name="tip")
    gmsh.model.addPhysicalGroup(2, [foam.station], name="station")


def _mesh_arrays(gmsh, foam: _FoamEntities) -> _MeshArrays:
    """Gmsh's nodes and the elements of the tagged entities, in gmsh's node order (0-based)."""
    tags, coordinates, _ = gmsh.model.mesh.getNodes()
    index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(len(tags))

    def elements(entities: list[int], element_type: int, n_per: int) -> IntArray:
        blocks = []
        for entity in entities:
            _, node_tags = gmsh.model.mesh.getElementsByType(element_type, entity)
            blocks.append(index[node_tags.astype(np.int64)].reshape(-1, n_per))
        return np.vstack(blocks) if blocks else np.zeros((0, n_per), dtype=np.int64)

    triangle, tetrahedron = 2, 4  # gmsh element types
    return _MeshArrays(
        nodes=coordinates.reshape(-1, 3).copy(),
        tetrahedra=elements(foam.volumes, tetrahedron, 4),
        skin=elements(foam.lateral, triangle, 3),
        root=elements([foam.root], triangle, 3),
        tip=elements([foam.tip], triangle, 3),
        station=elements([foam.station], triangle, 3),
    )


def _without_unused_nodes(mesh: _MeshArrays) -> _MeshArrays:
    """Drop the nodes no tetrahedron uses (gmsh keeps one on every geometry point, the splines'
    control points), numbering the others in their order.
    """
    used = np.unique(mesh.tetrahedra)
    renumber = np.full(len(mesh.nodes), -1, dtype=np.int64)
    renumber[used] = np.arange(len(used))
    return mesh.renumbered(renumber, mesh.nodes[used])


def _oriented(mesh: _MeshArrays) -> _MeshArrays:
    """Positive tetrahedra, outward skin, root and tip triangles, station triangles with normal +y.

    Raises
    ------
    InputError
        When a tetrahedron is degenerate (volume below 1e-14 of the largest).
    """
    nodes, tetrahedra, station = mesh.nodes, mesh.tetrahedra.copy(), mesh.station.copy()
    volumes = tetrahedron_volumes(nodes, tetrahedra)
    negative = volumes < 0
    tetrahedra[negative, 2], tetrahedra[negative, 3] = tetrahedra[negative, 3].copy(), tetrahedra[negative, 2].copy()
    if np.any(np.abs(volumes) <= 1e-14 * np.abs(volumes).max()):
        raise InputError("mesh.fem3d", "the mesh has degenerate tetrahedra; change the size controls")
    station_normal = np.cross(nodes[station[:, 1]] - nodes[station[:, 0]], nodes[station[:, 2]] - nodes[station[:, 0]])
    flip = station_normal[:, 1] < 0
    station[flip, 1], station[flip, 2] = station[flip, 2].copy(), station[flip, 1].copy()
    return _MeshArrays(
        nodes=nodes,
        tetrahedra=tetrahedra,
        skin=oriented_faces(nodes, tetrahedra, mesh.skin),
        root=oriented_faces(nodes, tetrahedra, mesh.root),
        tip=oriented_faces(nodes, tetrahedra, mesh.tip),
        station=station,
    )


def foil_mesh(
    case: Case,
    level: MeshLevel | None = None,
    sizes: Fem3dMeshSizes | None = None,
    *,
    settings: Fem3dSettings = Fem3dSettings(),
) -> FoilMesh:
    """Mesh the foam of a case with swept tetrahedra.

    Parameters
    ----------
    case
        The case (geometry and station).
    level
        Named level (default ``settings.level``); ignored when ``sizes`` is given.
    sizes
        Explicit size controls.
    settings
        The 3D model's settings (a case file's ``[mesh.fem3d]``): the levels, the span grading and the
        chordwise clustering.

    Returns
    -------
    FoilMesh
    """
    if sizes is None:
        level = settings.level if level is None else level
        sizes = settings.sizes(level)
    else:
        level = None
    foil = case.foil
    y_layers = span_layer_positions(foil.span, case.station_y, sizes.span_layers, settings.span_grading)
    k_station = int(np.argmin(np.abs(y_layers - case.station_y)))
    max_size = foil.section.thickness * foil.chord / sizes.thickness_elements
    options = {
        "General.NumThreads": 1,
        "Mesh.MeshSizeMax": max_size,
        "Mesh.MeshSizeExtendFromBoundary": 1,
        "Mesh.Algorithm": 6,  # Frontal-Delaunay: regular triangles in the section
    }
    with gmsh_session("fem3d-foil", options) as gmsh:
        section = _section_surface(case, gmsh.model.geo, sizes, settings.chord_bump)
        foam = _extruded_foam(gmsh.model.geo, section, y_layers, k_station, foil.span)
        gmsh.model.geo.synchronize()
        _tag_physical_groups(gmsh, foam)
        gmsh.model.mesh.generate(3)
        arrays = _without_unused_nodes(_mesh_arrays(gmsh, foam))
    if not foil.is_prismatic:
        arrays = replace(arrays, nodes=_tapered_and_twisted(case, arrays.nodes))
    arrays = _oriented(arrays)
    return FoilMesh(
        nodes=arrays.nodes,
        tetrahedra=arrays.tetrahedra,
        skin_faces=arrays.skin,
        tip_faces=arrays.tip,
        root_faces=arrays.root,
        station_faces=arrays.station,
        station_y=float(y_layers[k_station]),
        span=float(foil.span),
        sizes=sizes,
        level=level,
        info={"span_layers": y_layers, "max_section_size_m": max_size},
    )


def _tapered_and_twisted(case: Case, nodes: FloatArray) -> FloatArray:
    """Map the prismatic root-chord mesh onto a tapered/twisted foil, layer by layer."""
    foil = case.foil
    out = np.empty_like(nodes)
    for y in np.unique(nodes[:, 1]):
        rows = nodes[:, 1] == y
        scale = float(foil.chord_at(y)) / foil.chord
        section_points = nodes[rows][:, [0, 2]] * scale
        out[rows] = foil.section_to_global(float(y), section_points)
    return out
