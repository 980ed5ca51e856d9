"""Panel meshes: quadrilateral panels, the foil surface, its wake and the free-surface grid.

Everything here is geometry in the flow frame of docs/conventions.md (x downstream, y spanwise from the root,
z up, free surface z = 0). A `PanelMesh` is frozen: `PanelMesh.deformed` returns a new mesh of the same
topology (the coupling's deformed foil). Panels are quadrilaterals; a triangle is a quad with one
repeated vertex (the tip caps and the poles of closed bodies use them).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bem.settings import BemSettings, FreeSurfaceSettings
from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError

if TYPE_CHECKING:  # scipy.sparse is imported where a matrix is built
    from scipy.sparse import csr_matrix

__all__ = [
    "FreeSurfaceGrid",
    "PanelMesh",
    "ResolutionWarning",
    "TrailingEdge",
    "check_wave_resolution",
    "foil_panel_mesh",
    "free_surface_grid",
    "spanwise_stations",
    "sphere_mesh",
    "spheroid_mesh",
    "wake_mesh",
]


# Panels whose area is below this fraction of their diameter squared are "collapsed".
_COLLAPSED_AREA_RATIO = 1.0e-10
_MAX_LISTED = 8


class ResolutionWarning(UserWarning):
    """A mesh is too coarse for the physics it must resolve (the message says which and why)."""


def _listed(indices: NDArray[np.int64]) -> str:
    shown = ", ".join(str(int(i)) for i in indices[:_MAX_LISTED])
    more = f" and {len(indices) - _MAX_LISTED} more" if len(indices) > _MAX_LISTED else ""
    return f"[{shown}{more}]"


def _readonly(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


@dataclass(frozen=True)
class TrailingEdge:
    """The sharp trailing edge of a lifting surface, as strips of panel pairs.

    Strip k lies between trailing-edge vertices ``vertices[k]`` and ``vertices[k + 1]``; the upper
    panel traverses that edge from ``vertices[k]`` to ``vertices[k + 1]`` and the lower panel the other
    way (a consistently oriented closed surface). The wake doublet of strip k is
    mu_w = phi_upper - phi_lower.

    Attributes
    ----------
    upper_panels, lower_panels : (m,)
        Panel indices of the upper and lower trailing-edge panel of each strip.
    vertices : (m + 1,)
        Vertex indices along the trailing edge.
    """

    upper_panels: IntArray
    lower_panels: IntArray
    vertices: IntArray

    def __post_init__(self) -> None:
        upper = np.asarray(self.upper_panels, dtype=np.int64).reshape(-1)
        lower = np.asarray(self.lower_panels, dtype=np.int64).reshape(-1)
        chain = np.asarray(self.vertices, dtype=np.int64).reshape(-1)
        if len(upper) == 0 or len(upper) != len(lower) or len(chain) != len(upper) + 1:
            raise InputError(
                "trailing_edge",
                f"expected m upper, m lower panels and m + 1 vertices (m >= 1), got {len(upper)}, {len(lower)}, "
                f"{len(chain)}",
            )
        object.__setattr__(self, "upper_panels", _readonly(upper))
        object.__setattr__(self, "lower_panels", _readonly(lower))
        object.__setattr__(self, "vertices", _readonly(chain))

    @property
    def n_strips(self) -> int:
        """Number of spanwise strips m."""
        return len(self.upper_panels)


@dataclass(frozen=True)
class PanelMesh:
    """Quadrilateral panels with outward normals.

    Parameters
    ----------
    vertices : (nv, 3)
        Vertex coordinates, m.
    quads : (np, 4)
        Vertex indices of each panel, counter-clockwise seen from the side the normal points to
        (outward for a closed body). A triangle repeats one vertex.
    trailing_edge
        The sharp trailing edge of a lifting surface (None for non-lifting bodies and sheets).
    feature_edges : (ne, 2)
        Vertex pairs of sharp edges that surface-gradient stencils must not cross (trailing edge,
        tip-cap edges).
    name
        Label used in messages and output files.

    Attributes
    ----------
    centers : (np, 3)
        Area centroids (collocation points), m.
    normals : (np, 3)
        Unit normals, from the cross product of the diagonals.
    areas : (np,)
        Panel areas (projected on the mean plane), m^2.
    diameters : (np,)
        Largest vertex-to-vertex distance of each panel, m.
    closed
        True when every edge is shared by exactly two panels (a watertight surface).

    Raises
    ------
    InputError
        For non-finite vertices, collapsed panels (zero area), folded or inverted panels, or a closed
        surface whose normals point inward; the message names the panel indices.
    """

    vertices: FloatArray
    quads: IntArray
    trailing_edge: TrailingEdge | None = None
    feature_edges: IntArray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    name: str = "mesh"
    centers: FloatArray = field(init=False, repr=False, compare=False)
    normals: FloatArray = field(init=False, repr=False, compare=False)
    areas: FloatArray = field(init=False, repr=False, compare=False)
    diameters: FloatArray = field(init=False, repr=False, compare=False)
    closed: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        label = self.name
        vertices = np.array(self.vertices, dtype=float)
        quads = np.array(self.quads)
        if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) < 3:
            raise InputError(f"{label}.vertices", f"expected an (nv >= 3, 3) array, got shape {vertices.shape}")
        if quads.ndim != 2 or quads.shape[1] != 4 or len(quads) == 0:
            raise InputError(
                f"{label}.quads", f"expected an (np >= 1, 4) array of vertex indices, got shape {quads.shape}"
            )
        if not np.issubdtype(quads.dtype, np.integer):
            raise InputError(f"{label}.quads", f"expected integer vertex indices, got dtype {quads.dtype}")
        quads = quads.astype(np.int64)
        bad_index = np.flatnonzero(((quads < 0) | (quads >= len(vertices))).any(axis=1))
        if len(bad_index):
            raise InputError(
                f"{label}.quads", f"panels {_listed(bad_index)} use vertex indices outside [0, {len(vertices) - 1}]"
            )
        not_finite = ~np.isfinite(vertices).all(axis=1)
        if not_finite.any():
            panels = np.flatnonzero(not_finite[quads].any(axis=1))
            raise InputError(
                f"{label}.vertices",
                f"panels {_listed(panels)} have non-finite vertex coordinates (vertices "
                f"{_listed(np.flatnonzero(not_finite))})",
            )
        features = np.asarray(self.feature_edges, dtype=np.int64).reshape(-1, 2)
        object.__setattr__(self, "vertices", _readonly(vertices))
        object.__setattr__(self, "quads", _readonly(quads))
        object.__setattr__(self, "feature_edges", _readonly(features))

        corners = vertices[quads]  # (np, 4, 3)
        cross = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
        double_area = np.linalg.norm(cross, axis=1)
        pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
        diameters = np.max([np.linalg.norm(corners[:, a] - corners[:, b], axis=1) for a, b in pairs], axis=0)
        collapsed = (diameters <= 0.0) | (0.5 * double_area <= _COLLAPSED_AREA_RATIO * diameters**2)
        if collapsed.any():
            raise InputError(
                f"{label}.quads",
                f"panels {_listed(np.flatnonzero(collapsed))} are collapsed (zero area); every panel needs "
                "three distinct, non-collinear vertices",
            )
        normals = cross / double_area[:, None]
        folded = _folded_panels(corners)
        if folded.any():
            raise InputError(
                f"{label}.quads",
                f"panels {_listed(np.flatnonzero(folded))} are folded (self-intersecting vertex order); list the "
                "vertices of each panel in order around it",
            )
        inverted = _orientation_conflicts(quads, vertices)
        if inverted.any():
            raise InputError(
                f"{label}.quads",
                f"panels {_listed(np.flatnonzero(inverted))} are inverted (their vertex order, hence their normal, "
                "disagrees with their neighbours')",
            )
        first = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        second = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 0])
        area_first = 0.5 * np.linalg.norm(first, axis=1)
        area_second = 0.5 * np.linalg.norm(second, axis=1)
        total = area_first + area_second
        centroid_first = (corners[:, 0] + corners[:, 1] + corners[:, 2]) / 3.0
        centroid_second = (corners[:, 0] + corners[:, 2] + corners[:, 3]) / 3.0
        centers = (area_first[:, None] * centroid_first + area_second[:, None] * centroid_second) / total[:, None]
        object.__setattr__(self, "centers", _readonly(centers))
        object.__setattr__(self, "normals", _readonly(normals))
        object.__setattr__(self, "areas", _readonly(0.5 * double_area))
        object.__setattr__(self, "diameters", _readonly(diameters))
        object.__setattr__(self, "closed", _is_closed(quads))
        if self.closed and self.enclosed_volume < 0.0:
            raise InputError(
                f"{label}.quads",
                "the surface is closed but its normals point inward (negative enclosed volume); reverse the "
                "vertex order of every panel",
            )
        if self.trailing_edge is not None:
            _check_trailing_edge(self.trailing_edge, quads, label)

    @property
    def n_panels(self) -> int:
        """Number of panels."""
        return len(self.quads)

    @property
    def enclosed_volume(self) -> float:
        """Signed volume (divergence theorem, positive for outward normals of a closed surface), m^3."""
        return float(np.sum(np.einsum("ij,ij->i", self.centers, self.normals) * self.areas) / 3.0)

    def deformed(self, vertices: ArrayLike) -> PanelMesh:
        """The same panels on new vertex positions (nv, 3) (same topology, trailing edge and features)."""
        new = np.asarray(vertices, dtype=float)
        if new.shape != self.vertices.shape:
            raise InputError(
                f"{self.name}.vertices", f"a deformed mesh needs {self.vertices.shape} vertices, got shape {new.shape}"
            )
        return PanelMesh(new, self.quads, self.trailing_edge, self.feature_edges, self.name)

    def translated(self, offset: ArrayLike) -> PanelMesh:
        """The mesh moved by ``offset`` (3,), m."""
        return self.deformed(self.vertices + np.asarray(offset, dtype=float))


def _folded_panels(corners: FloatArray) -> NDArray[np.bool_]:
    """Quads whose two triangulations have opposite normals (bow-ties, re-entrant vertex orders)."""
    folded = np.zeros(len(corners), dtype=bool)
    for a, b, c, d in ((0, 1, 2, 3), (1, 2, 3, 0)):
        first = np.cross(corners[:, b] - corners[:, a], corners[:, c] - corners[:, a])
        second = np.cross(corners[:, c] - corners[:, a], corners[:, d] - corners[:, a])
        scale = np.linalg.norm(first, axis=1) * np.linalg.norm(second, axis=1)
        folded |= np.einsum("ij,ij->i", first, second) < -1e-9 * scale
    return folded


def _directed_edges(quads: IntArray) -> tuple[IntArray, IntArray, IntArray, IntArray]:
    """(panel, local edge, start vertex, end vertex) of every non-degenerate edge."""
    start = quads
    end = np.roll(quads, -1, axis=1)
    panel = np.repeat(np.arange(len(quads)), 4)
    local = np.tile(np.arange(4), len(quads))
    start, end = start.reshape(-1), end.reshape(-1)
    keep = start != end
    return panel[keep], local[keep], start[keep], end[keep]


def _edge_keys(start: IntArray, end: IntArray, n_vertices: int) -> IntArray:
    low, high = np.minimum(start, end), np.maximum(start, end)
    return low * np.int64(n_vertices) + high


def _is_closed(quads: IntArray) -> bool:
    _, _, start, end = _directed_edges(quads)
    keys = _edge_keys(start, end, int(quads.max()) + 1)
    _, counts = np.unique(keys, return_counts=True)
    return bool(np.all(counts == 2))


def _orientation_conflicts(quads: IntArray, vertices: FloatArray) -> NDArray[np.bool_]:
    """Panels that traverse most of their shared edges in the same direction as the neighbour."""
    panel, _, start, end = _directed_edges(quads)
    keys = _edge_keys(start, end, len(vertices))
    order = np.argsort(keys, kind="stable")
    keys_sorted = keys[order]
    same_as_next = keys_sorted[:-1] == keys_sorted[1:]
    unique_pair = same_as_next.copy()
    unique_pair[1:] &= ~same_as_next[:-1]  # not part of a run of three or more
    unique_pair[:-1] &= ~same_as_next[1:]
    first = order[:-1][unique_pair]
    second = order[1:][unique_pair]
    conflict = start[first] == start[second]  # same direction: inconsistent orientation
    agree = np.zeros(len(quads), dtype=np.int64)
    disagree = np.zeros(len(quads), dtype=np.int64)
    for a in (first, second):
        np.add.at(disagree, panel[a], conflict.astype(np.int64))
        np.add.at(agree, panel[a], (~conflict).astype(np.int64))
    return disagree > agree


def _check_trailing_edge(edge: TrailingEdge, quads: IntArray, label: str) -> None:
    n = len(quads)
    for name, panels in (("upper_panels", edge.upper_panels), ("lower_panels", edge.lower_panels)):
        outside = np.flatnonzero((panels < 0) | (panels >= n))
        if len(outside):
            raise InputError(
                f"{label}.trailing_edge.{name}", f"strips {_listed(outside)} name panels outside [0, {n - 1}]"
            )
    start, end = edge.vertices[:-1], edge.vertices[1:]

    def traverses(panels: IntArray, a: IntArray, b: IntArray) -> NDArray[np.bool_]:
        q = quads[panels]
        return ((q == a[:, None]) & (np.roll(q, -1, axis=1) == b[:, None])).any(axis=1)

    bad_upper = np.flatnonzero(~traverses(edge.upper_panels, start, end))
    bad_lower = np.flatnonzero(~traverses(edge.lower_panels, end, start))
    if len(bad_upper) or len(bad_lower):
        strips = np.union1d(bad_upper, bad_lower)
        raise InputError(
            f"{label}.trailing_edge",
            f"strips {_listed(strips)}: the upper panel must run from vertices[k] to vertices[k + 1] along the "
            "trailing edge and the lower panel back",
        )


# --- foil ---------------------------------------------------------------------------------------


def spanwise_stations(span: float, n_panels: int, tip_clustering: float) -> FloatArray:
    """Span stations y (n_panels + 1,), m: a blend of uniform and cosine spacing (refined at both ends)."""
    u = np.linspace(0.0, 1.0, n_panels + 1)
    blended = (1.0 - tip_clustering) * u + tip_clustering * 0.5 * (1.0 - np.cos(math.pi * u))
    blended[0], blended[-1] = 0.0, 1.0
    return span * blended


def foil_panel_mesh(
    case,
    condition=None,
    *,
    settings: BemSettings = BemSettings(),
    chordwise_panels: int | None = None,
    spanwise_panels: int | None = None,
    tip_clustering: float | None = None,
) -> PanelMesh:
    """The closed foil surface of a case: structured quads and flat tip caps.

    Around each section ``chordwise_panels`` panels (half per side, cosine-spaced, so they cluster at
    the leading and trailing edges), a closed sharp trailing edge whose upper and lower panels share
    their trailing-edge vertices, ``spanwise_panels`` strips refined toward both free ends
    (`spanwise_stations`), and a flat cap of ``chordwise_panels / 2`` panels at each end (the clamp is
    not modelled, as in the seed paper).

    Parameters
    ----------
    case
        A `hydrofoil.Case` (its ``foil`` geometry).
    condition
        A `hydrofoil.FlowCondition`: the mesh is placed in its flow frame (angle of attack, depth).
        None keeps the foil frame.
    settings
        The panel counts and spacing (a case file's ``[mesh.bem]``).
    chordwise_panels, spanwise_panels, tip_clustering
        Override the values of ``settings``.

    Returns
    -------
    PanelMesh
        Side panels first, strip by strip from the root (panel ``j * chordwise_panels + i``, i from the
        upper trailing-edge panel around the leading edge to the lower one), then the root cap and the
        tip cap. Its `TrailingEdge` lists the strips.
    """
    n_around = settings.chordwise_panels if chordwise_panels is None else int(chordwise_panels)
    n_span = settings.spanwise_panels if spanwise_panels is None else int(spanwise_panels)
    clustering = settings.tip_clustering if tip_clustering is None else float(tip_clustering)
    if n_around < 8 or n_around % 2:
        raise InputError("mesh.bem.chordwise_panels", f"expected an even number >= 8, got {n_around}")
    if n_span < 2:
        raise InputError("mesh.bem.spanwise_panels", f"expected at least 2, got {n_span}")
    if not (0.0 <= clustering <= 1.0):
        raise InputError("mesh.bem.tip_clustering", f"expected a value in [0, 1], got {clustering}")
    foil = case.foil
    n_side = n_around // 2
    stations = spanwise_stations(foil.span, n_span, clustering)
    sections = []
    for y in stations:
        points = foil.profile_at(float(y), n_side).points
        if len(points) != n_around:
            raise InputError("geometry.closed_trailing_edge", "the BEM needs a closed (sharp) trailing edge")
        sections.append(foil.section_to_global(float(y), points))
    vertices = np.vstack(sections)
    if condition is not None:
        vertices = condition.to_flow_frame(vertices, foil.chord)

    def vertex(i: IntArray, j: IntArray) -> IntArray:
        return j * n_around + np.mod(i, n_around)

    i, j = (grid.reshape(-1) for grid in np.meshgrid(np.arange(n_around), np.arange(n_span), indexing="xy"))
    side = np.column_stack([vertex(i, j), vertex(i, j + 1), vertex(i + 1, j + 1), vertex(i + 1, j)])
    k = np.arange(n_side)
    upper_a, upper_b = k, k + 1
    lower_b, lower_a = (2 * n_side - k - 1) % n_around, (2 * n_side - k) % n_around
    cap_profile = np.column_stack([upper_a, upper_b, lower_b, lower_a])  # counter-clockwise seen from -y
    root_cap = cap_profile  # station 0, outward normal -y
    tip_cap = cap_profile[:, ::-1] + n_span * n_around  # last station, outward normal +y
    quads = np.vstack([side, root_cap, tip_cap]).astype(np.int64)
    stations_index = np.arange(n_span + 1)
    trailing = TrailingEdge(
        upper_panels=np.arange(n_span) * n_around,
        lower_panels=np.arange(n_span) * n_around + n_around - 1,
        vertices=vertex(np.zeros_like(stations_index), stations_index),
    )
    te_edges = np.column_stack([trailing.vertices[:-1], trailing.vertices[1:]])
    ring = np.arange(n_around)
    tip_edges = np.vstack(
        [
            np.column_stack([vertex(ring, np.full_like(ring, s)), vertex(ring + 1, np.full_like(ring, s))])
            for s in (0, n_span)
        ]
    )
    return PanelMesh(vertices, quads, trailing, np.vstack([te_edges, tip_edges]), name="foil")


def wake_mesh(foil: PanelMesh, length: float, panels: int = 1, direction: ArrayLike = (1.0, 0.0, 0.0)) -> PanelMesh:
    """The doublet wake: one strip per trailing-edge strip, from the trailing edge along ``direction``.

    Each strip is a parallelogram (the trailing-edge segment swept along a fixed direction), hence
    planar, cut into ``panels`` equal panels. Normals point to the upper side of the foil. Wake panel
    ``l * m + k`` belongs to strip k (m strips).

    Parameters
    ----------
    foil
        A mesh with a `TrailingEdge`.
    length
        Wake length, m.
    panels
        Panels along each strip.
    direction : (3,)
        Direction of the wake (the free stream), normalised here.
    """
    if foil.trailing_edge is None:
        raise InputError(f"{foil.name}.trailing_edge", "a wake needs a lifting mesh with a trailing edge")
    if not (length > 0.0 and math.isfinite(length)):
        raise InputError("wake.length", f"expected a positive length in m, got {length}")
    if panels < 1:
        raise InputError("wake.panels", f"expected at least 1 panel per strip, got {panels}")
    unit = np.asarray(direction, dtype=float)
    unit = unit / np.linalg.norm(unit)
    edge = foil.vertices[foil.trailing_edge.vertices]  # (m + 1, 3)
    m = len(edge) - 1
    offsets = np.linspace(0.0, length, panels + 1)
    vertices = (edge[None, :, :] + offsets[:, None, None] * unit).reshape(-1, 3)
    row, strip = (grid.reshape(-1) for grid in np.meshgrid(np.arange(panels), np.arange(m), indexing="ij"))

    def w(r: IntArray, s: IntArray) -> IntArray:
        return r * (m + 1) + s

    quads = np.column_stack([w(row, strip + 1), w(row, strip), w(row + 1, strip), w(row + 1, strip + 1)])
    return PanelMesh(vertices, quads, name="wake")


# --- free surface ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class FreeSurfaceGrid:
    """A structured grid of source panels on the undisturbed free surface z = 0.

    Panel ``j * nx + i`` covers [x_edges[i], x_edges[i + 1]] x [y_edges[j], y_edges[j + 1]]; rows of
    constant j run downstream (+x), the direction of the upstream finite differences.

    Attributes
    ----------
    x_edges : (nx + 1,)
        Streamwise panel edges, increasing, m.
    y_edges : (ny + 1,)
        Spanwise panel edges, increasing, m.
    mesh
        The panels (normals +z).
    """

    x_edges: FloatArray
    y_edges: FloatArray
    mesh: PanelMesh = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        x = np.asarray(self.x_edges, dtype=float).reshape(-1)
        y = np.asarray(self.y_edges, dtype=float).reshape(-1)
        for name, edges in (("x_edges", x), ("y_edges", y)):
            if len(edges) < 2 or not np.all(np.isfinite(edges)) or np.any(np.diff(edges) <= 0):
                raise InputError(f"free_surface.{name}", "expected at least two finite, strictly increasing values")
        if len(x) < 5:
            raise InputError("free_surface.x_edges", "expected at least 4 streamwise panels (the upstream stencil)")
        object.__setattr__(self, "x_edges", _readonly(x))
        object.__setattr__(self, "y_edges", _readonly(y))
        nx, ny = len(x) - 1, len(y) - 1
        gx, gy = np.meshgrid(x, y, indexing="xy")
        vertices = np.column_stack([gx.reshape(-1), gy.reshape(-1), np.zeros(gx.size)])
        i, j = (grid.reshape(-1) for grid in np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy"))

        def v(a: IntArray, b: IntArray) -> IntArray:
            return b * (nx + 1) + a

        quads = np.column_stack([v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)])
        object.__setattr__(self, "mesh", PanelMesh(vertices, quads, name="free_surface"))

    @property
    def shape(self) -> tuple[int, int]:
        """(nx, ny) panel counts."""
        return len(self.x_edges) - 1, len(self.y_edges) - 1

    @property
    def x_centers(self) -> FloatArray:
        """Streamwise collocation coordinates (nx,), m."""
        return 0.5 * (self.x_edges[1:] + self.x_edges[:-1])

    @property
    def y_centers(self) -> FloatArray:
        """Spanwise collocation coordinates (ny,), m."""
        return 0.5 * (self.y_edges[1:] + self.y_edges[:-1])

    def upstream_stencil(self) -> tuple[FloatArray, NDArray[np.int64]]:
        """Weights (nx, 4) and streamwise source indices (nx, 4) of the upstream four-point operator.

        (D phi) at streamwise index i of any row is sum_k weights[i, k] * phi[sources[i, k]]: the point
        itself and the three upstream of it (Dawson-type one-sided differences; on a uniform grid the
        weights are (2, -5, 4, -1) / dx^2). The backward bias damps waves ahead of the body, which
        enforces the radiation condition. Ahead of the grid no wave has started: the ghost values
        upstream equal the first one (phi_x = 0), so the first index reduces to dphi/dz = 0 and the next
        two use the first value in place of the missing ones. (Ghosts phi = 0 would be wrong: the
        potential of a lifting body a few chords ahead of it is not small, and the jump excites
        spurious upstream waves.)
        """
        nx, _ = self.shape
        xc = self.x_centers
        first = xc[1] - xc[0]
        extended = np.concatenate([xc[0] - first * np.arange(3, 0, -1), xc])  # ghost points upstream
        weights = np.zeros((nx, 4))
        sources = np.zeros((nx, 4), dtype=np.int64)
        for i in range(nx):
            nodes = extended[i : i + 4][::-1]  # x_i, x_{i-1}, x_{i-2}, x_{i-3}
            weights[i] = _second_derivative_weights(nodes - nodes[0])
            sources[i] = np.maximum(i - np.arange(4), 0)  # ghost points carry the first value
        return weights, sources

    def upstream_second_derivative(self) -> csr_matrix:
        """The upstream four-point operator D (N_F, N_F) of `upstream_stencil` as a scipy CSR matrix."""
        import scipy.sparse

        nx, ny = self.shape
        weights, sources = self.upstream_stencil()
        rows = (np.arange(ny)[:, None, None] * nx + np.arange(nx)[None, :, None]) + np.zeros((1, 1, 4), dtype=np.int64)
        cols = np.arange(ny)[:, None, None] * nx + sources[None, :, :]
        values = np.broadcast_to(weights[None, :, :], (ny, nx, 4))
        n = nx * ny
        return scipy.sparse.csr_matrix((values.reshape(-1), (rows.reshape(-1), cols.reshape(-1))), shape=(n, n))

    def along_x_derivative(self, values: ArrayLike) -> FloatArray:
        """d/dx of panel values (N_F,) along the rows (second-order central, one-sided at the ends)."""
        nx, ny = self.shape
        grid: FloatArray = np.asarray(values, dtype=float).reshape(ny, nx)  # one axis: one derivative back
        return np.gradient(grid, self.x_centers, axis=1, edge_order=2).reshape(-1)


def _second_derivative_weights(offsets: FloatArray) -> FloatArray:
    """Weights w with sum w_k f(x0 + offsets_k) = f''(x0) + O(h^2) for four nodes (Taylor moments)."""
    powers = np.vstack([offsets**p for p in range(len(offsets))])
    target = np.zeros(len(offsets))
    target[2] = 2.0
    return np.asarray(np.linalg.solve(powers, target), dtype=np.float64)


def free_surface_grid(
    case,
    condition,
    foil: PanelMesh | None = None,
    *,
    settings: FreeSurfaceSettings = FreeSurfaceSettings(),
    warn: bool = True,
) -> FreeSurfaceGrid:
    """The free-surface grid of a case (``settings``: a case file's ``[mesh.free_surface]``): uniform panels
    on z = 0.

    It extends ``upstream_chords`` ahead of the leading edge and ``downstream_chords`` behind the
    trailing edge (of ``foil`` when given, else of the foil frame), over ``width_spans`` spans centered
    on mid-span.

    Warns
    -----
    ResolutionWarning
        When the transverse Kelvin wavelength 2 pi U^2 / g holds fewer than 20 streamwise panels.
    """
    chord, span = case.foil.chord, case.foil.span
    if foil is not None:
        leading, trailing = float(foil.vertices[:, 0].min()), float(foil.vertices[:, 0].max())
    else:
        leading, trailing = 0.0, chord
    x_edges = np.linspace(
        leading - settings.upstream_chords * chord,
        trailing + settings.downstream_chords * chord,
        settings.streamwise_panels + 1,
    )
    width = settings.width_spans * span
    y_edges = np.linspace(0.5 * span - 0.5 * width, 0.5 * span + 0.5 * width, settings.spanwise_panels + 1)
    grid = FreeSurfaceGrid(x_edges, y_edges)
    if warn and condition is not None:
        check_wave_resolution(grid, condition.speed, case.water.gravity)
    return grid


def check_wave_resolution(grid: FreeSurfaceGrid, speed: float, gravity: float, minimum: float = 20.0) -> float:
    """Panels per transverse wavelength 2 pi U^2 / g; warns (`ResolutionWarning`) below ``minimum``."""
    wavelength = 2.0 * math.pi * speed**2 / gravity
    spacing = float(np.max(np.diff(grid.x_edges)))
    per_wavelength = wavelength / spacing
    if per_wavelength < minimum:
        warnings.warn(
            f"free surface: the transverse wavelength 2 pi U^2/g = {wavelength:.4g} m at U = {speed:g} m/s holds only "
            f"{per_wavelength:.1f} streamwise panels of {spacing * 1e3:.3g} mm (fewer than {minimum:g}); the upstream "
            "difference operator will make the waves too long and damp them. Raise "
            "mesh.free_surface.streamwise_panels or shorten the grid.",
            ResolutionWarning,
            stacklevel=3,
        )
    return per_wavelength


# --- closed test bodies ---------------------------------------------------------------------------


def sphere_mesh(radius: float = 1.0, panels_per_edge: int = 18, center: ArrayLike = (0.0, 0.0, 0.0)) -> PanelMesh:
    """A cube-sphere: 6 * panels_per_edge^2 near-uniform quads (equiangular gnomonic mapping), outward normals."""
    n = int(panels_per_edge)
    if n < 2:
        raise InputError("panels_per_edge", f"expected at least 2, got {panels_per_edge}")
    angles = np.tan(np.linspace(-math.pi / 4, math.pi / 4, n + 1))
    a, b = np.meshgrid(angles, angles, indexing="ij")
    ones = np.ones_like(a)
    faces: list[FloatArray] = []
    for axis in range(3):
        for sign in (1.0, -1.0):
            coordinates = np.empty((*a.shape, 3))
            coordinates[..., axis] = sign * ones
            others = [k for k in range(3) if k != axis]
            coordinates[..., others[0]], coordinates[..., others[1]] = a, b
            faces.append(coordinates)
    points = np.concatenate([f.reshape(-1, 3) for f in faces])
    points = points / np.linalg.norm(points, axis=1, keepdims=True)
    rounded = np.round(points, 12)
    unique, inverse = np.unique(rounded, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    vertices = np.zeros((len(unique), 3))
    vertices[inverse] = points
    face_quads: list[IntArray] = []
    for face in range(6):
        base = face * (n + 1) ** 2
        i, j = (grid.reshape(-1) for grid in np.meshgrid(np.arange(n), np.arange(n), indexing="ij"))

        def idx(p: IntArray, q: IntArray, base: int = base) -> IntArray:
            return base + p * (n + 1) + q

        face_quads.append(np.column_stack([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)]))
    quads = inverse[np.vstack(face_quads)]
    corners = vertices[quads]
    normal = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
    inward = np.einsum("ij,ij->i", normal, corners.mean(axis=1)) < 0
    quads[inward] = quads[inward][:, ::-1]
    return PanelMesh(radius * vertices + np.asarray(center, dtype=float), quads, name="sphere")


def spheroid_mesh(semi_axis: float, radius: float, n_axial: int = 40, n_around: int = 32) -> PanelMesh:
    """A prolate spheroid x^2/a^2 + (y^2 + z^2)/b^2 = 1 with rings at cosine-spaced stations (dense at the ends).

    Parameters
    ----------
    semi_axis
        a, along x, m.
    radius
        b, m.
    n_axial, n_around
        Panels along the axis and around it; the end panels are triangles meeting at the poles.
    """
    if n_axial < 2 or n_around < 3:
        raise InputError("spheroid", f"expected n_axial >= 2 and n_around >= 3, got {n_axial}, {n_around}")
    t = np.linspace(0.0, math.pi, n_axial + 1)
    x = -semi_axis * np.cos(t)
    ring_radius = radius * np.sin(t)
    theta = np.linspace(0.0, 2.0 * math.pi, n_around, endpoint=False)
    rings = [
        np.column_stack([np.full(n_around, x[i]), ring_radius[i] * np.cos(theta), ring_radius[i] * np.sin(theta)])
        for i in range(1, n_axial)
    ]
    vertices = np.vstack([[[x[0], 0.0, 0.0]], *rings, [[x[-1], 0.0, 0.0]]])
    south, north = 0, len(vertices) - 1

    def ring(i: int, k: IntArray) -> IntArray:  # i = 1 .. n_axial - 1
        return 1 + (i - 1) * n_around + np.mod(k, n_around)

    k = np.arange(n_around)
    first = np.column_stack([np.full(n_around, south), np.full(n_around, south), ring(1, k + 1), ring(1, k)])
    middle = [
        np.column_stack([ring(i, k), ring(i, k + 1), ring(i + 1, k + 1), ring(i + 1, k)]) for i in range(1, n_axial - 1)
    ]
    last = np.column_stack(
        [ring(n_axial - 1, k), ring(n_axial - 1, k + 1), np.full(n_around, north), np.full(n_around, north)]
    )
    quads = np.vstack([first, *middle, last])
    corners = vertices[quads]
    normal = np.cross(corners[:, 2] - corners[:, 0], corners[:, 3] - corners[:, 1])
    if np.einsum("ij,ij->i", normal, corners.mean(axis=1)).sum() < 0:
        quads = quads[:, ::-1]
    return PanelMesh(vertices, quads, name="spheroid")
