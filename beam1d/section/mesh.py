"""The finite element mesh of a cross-section: nodes, element groups and their materials.

A `SectionMesh` lives in the section plane (x, z) of the global frame (beam axis +y). Each element
carries its own 3D stiffness, already rotated into the **global** (x, y, z) frame (Voigt order
[xx, yy, zz, yz, xz, xy], engineering shear strains, Pa), and its density, so the solver needs to know
nothing about plies, fibre angles or contour frames. Elements of one topology form an `ElementGroup`
(bilinear quadrilaterals `QUAD4`, linear triangles `TRI3`); the solver batches each group.

`mesh_quality_errors` lists what makes a mesh unusable for the warping analysis: orphan nodes (a node
in no element makes the warping system singular), duplicate nodes (two nodes at one place cut the
section), inverted or degenerate elements.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError
from hydrofoil.materials import OrthotropicMaterial, rotated_stiffness

__all__ = [
    "ElementGroup",
    "ElementKind",
    "SectionMesh",
    "global_stiffness",
    "i_section_mesh",
    "mesh_quality_errors",
]


class ElementKind(enum.Enum):
    """Element topologies of the section mesh (nodes counter-clockwise in the (x, z) view)."""

    QUAD4 = "quad4"
    TRI3 = "tri3"

    @property
    def n_nodes(self) -> int:
        """Nodes per element."""
        return 4 if self is ElementKind.QUAD4 else 3


def global_stiffness(material: OrthotropicMaterial, axes: FloatArray) -> FloatArray:
    """3D stiffness of a material whose axes 1, 2, 3 are the columns of ``axes``, in the global frame.

    Parameters
    ----------
    material
        The solid.
    axes : (..., 3, 3)
        ``axes[..., :, k]`` is material axis k in global (x, y, z) components (orthonormal, right-handed).

    Returns
    -------
    (..., 6, 6)
        Stiffness in global Voigt order [xx, yy, zz, yz, xz, xy], Pa.
    """
    return rotated_stiffness(material.stiffness_matrix(), np.asarray(axes, dtype=float))


@dataclass(frozen=True)
class ElementGroup:
    """Elements of one topology.

    Attributes
    ----------
    kind
        Topology.
    connectivity : (n_elements, kind.n_nodes)
        Node indices into `SectionMesh.nodes`, counter-clockwise in the (x, z) view.
    stiffness : (n_elements, 6, 6)
        3D stiffness in the global frame, Voigt order [xx, yy, zz, yz, xz, xy], Pa.
    density : (n_elements,)
        kg/m^3.
    labels : (n_elements,)
        Integer label of each element's part (see `SectionMesh.label_names`).
    """

    kind: ElementKind
    connectivity: IntArray
    stiffness: FloatArray
    density: FloatArray
    labels: IntArray

    def __post_init__(self) -> None:
        connectivity = np.asarray(self.connectivity, dtype=np.int64).reshape(-1, self.kind.n_nodes)
        n = len(connectivity)
        stiffness = np.asarray(self.stiffness, dtype=float)
        if stiffness.shape == (6, 6):
            stiffness = np.broadcast_to(stiffness, (n, 6, 6))
        density = np.broadcast_to(np.asarray(self.density, dtype=float), (n,))
        labels = np.broadcast_to(np.asarray(self.labels, dtype=np.int64), (n,))
        if stiffness.shape != (n, 6, 6):
            raise InputError("mesh.stiffness", f"expected ({n}, 6, 6) element stiffnesses, got {stiffness.shape}")
        object.__setattr__(self, "connectivity", connectivity)
        object.__setattr__(self, "stiffness", stiffness)
        object.__setattr__(self, "density", density)
        object.__setattr__(self, "labels", labels)

    def __len__(self) -> int:
        return len(self.connectivity)


@dataclass(frozen=True)
class SectionMesh:
    """A cross-section mesh ready for the warping analysis.

    Attributes
    ----------
    nodes : (n_nodes, 2)
        (x, z) of each node, m, in the section frame.
    groups
        Element groups (at most one per kind is usual, several are allowed).
    label_names
        Name of each element label (e.g. ``"core"``, ``"skin ply 0 (taffeta)"``).
    info
        Mesh metadata (sizes, counts, the trailing-edge rule applied, timings).
    """

    nodes: FloatArray
    groups: tuple[ElementGroup, ...]
    label_names: tuple[str, ...] = ("material",)
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 2:
            raise InputError("mesh.nodes", f"expected (n, 2) node coordinates, got shape {nodes.shape}")
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "groups", tuple(group for group in self.groups if len(group) > 0))

    @property
    def n_elements(self) -> int:
        """Number of elements over all groups."""
        return int(sum(len(group) for group in self.groups))

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return len(self.nodes)

    def element_areas(self) -> list[FloatArray]:
        """Signed area (n_elements,) of each element of each group, m^2 (positive when counter-clockwise)."""
        areas = []
        for group in self.groups:
            p = self.nodes[group.connectivity]  # (n, k, 2)
            q = np.roll(p, -1, axis=1)
            areas.append(0.5 * np.sum(p[..., 0] * q[..., 1] - q[..., 0] * p[..., 1], axis=1))
        return areas

    @property
    def area(self) -> float:
        """Total meshed area, m^2."""
        return float(sum(a.sum() for a in self.element_areas()))


def mesh_quality_errors(mesh: SectionMesh, relative_tolerance: float = 1e-9) -> list[str]:
    """Problems that make a mesh unusable: orphan or duplicate nodes, inverted or degenerate elements.

    Parameters
    ----------
    mesh
        The mesh to check.
    relative_tolerance
        Nodes closer than this times the mesh extent count as duplicates; elements whose corner
        Jacobians are below this times the mean element area count as degenerate.

    Returns
    -------
    list of str
        One line per kind of problem (empty when the mesh is sound).
    """
    problems = []
    used = np.zeros(mesh.n_nodes, dtype=bool)
    for group in mesh.groups:
        if group.connectivity.size and (group.connectivity.min() < 0 or group.connectivity.max() >= mesh.n_nodes):
            problems.append(f"{group.kind.value} connectivity refers to nodes outside 0..{mesh.n_nodes - 1}")
            return problems
        used[group.connectivity.ravel()] = True
    if not used.all():
        problems.append(f"{int((~used).sum())} orphan node(s) belong to no element, e.g. node {int(np.argmin(used))}")
    extent = float(np.ptp(mesh.nodes, axis=0).max()) if mesh.n_nodes else 0.0
    pairs = cKDTree(mesh.nodes).query_pairs(relative_tolerance * max(extent, 1e-300), output_type="ndarray")
    if len(pairs):
        problems.append(f"{len(pairs)} pair(s) of duplicate nodes, e.g. nodes {pairs[0, 0]} and {pairs[0, 1]}")
    total_area = sum(abs(a).sum() for a in mesh.element_areas())
    mean_area = total_area / max(mesh.n_elements, 1)
    for group in mesh.groups:
        p = mesh.nodes[group.connectivity]
        previous, following = np.roll(p, 1, axis=1), np.roll(p, -1, axis=1)
        # corner Jacobian of each vertex: cross product of its two edges (twice the corner triangle)
        corner = (following[..., 0] - p[..., 0]) * (previous[..., 1] - p[..., 1]) - (following[..., 1] - p[..., 1]) * (
            previous[..., 0] - p[..., 0]
        )
        bad = np.any(corner <= relative_tolerance * mean_area, axis=1)
        if bad.any():
            first = int(np.argmax(bad))
            center = p[first].mean(axis=0)
            problems.append(
                f"{int(bad.sum())} inverted, degenerate or non-convex {group.kind.value} element(s), e.g. near "
                f"(x, z) = ({center[0]:.6g}, {center[1]:.6g}) m"
            )
    return problems


def i_section_mesh(width: float, depth: float, wall: float, material: OrthotropicMaterial) -> SectionMesh:
    """A doubly symmetric I section on a square grid of side ``wall`` (one quadrilateral per wall thickness).

    Flanges of ``width`` x ``wall`` at z = +-(depth - wall) / 2, a web of ``wall`` x ``depth`` along z,
    centered on the origin, material axes along the global ones: the thin-walled open section of
    Vlasov's restrained torsion (tests/test_section_end_effects.py, benchmarks.section).
    """
    for name, value in (("width", width), ("depth", depth), ("wall", wall)):
        if not (np.isfinite(value) and value > 0.0):
            raise InputError(f"i_section.{name}", f"expected a positive length in m, got {value}")
    if width / wall % 2 < 0.999 or depth / wall % 2 < 0.999:
        raise InputError("i_section.wall", "expected width and depth odd multiples of the wall thickness")
    xs = np.linspace(-width / 2, width / 2, round(width / wall) + 1)
    zs = np.linspace(-depth / 2, depth / 2, round(depth / wall) + 1)
    grid_x, grid_z = np.meshgrid(xs, zs, indexing="ij")
    index = np.arange(grid_x.size).reshape(grid_x.shape)
    center_x, center_z = np.meshgrid(0.5 * (xs[:-1] + xs[1:]), 0.5 * (zs[:-1] + zs[1:]), indexing="ij")
    inside = (np.abs(center_z) >= depth / 2 - wall * (1 + 1e-9)) | (np.abs(center_x) <= wall / 2 * (1 + 1e-9))
    i, k = np.nonzero(inside)
    quads = np.stack([index[i, k], index[i + 1, k], index[i + 1, k + 1], index[i, k + 1]], axis=1)
    used = np.unique(quads)
    renumbered = np.full(grid_x.size, -1)
    renumbered[used] = np.arange(len(used))
    nodes = np.column_stack([grid_x.ravel(), grid_z.ravel()])[used]
    stiffness = global_stiffness(material, np.eye(3))
    n = len(quads)
    group = ElementGroup(
        ElementKind.QUAD4, renumbered[quads], stiffness, np.full(n, material.density), np.zeros(n, dtype=np.int64)
    )
    return SectionMesh(nodes, (group,), ("material",), {"kind": "I section"})
