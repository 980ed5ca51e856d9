"""Loads on the beam: nodal forces and moments, forces on rigid links, the projection of the seed paper.

Every load is **non-follower**: its direction is fixed in the foil frame during the solve. A load set
has two parts:

* ``nodal`` (n_nodes, 6): forces and moments applied at the nodes, fixed in value;
* forces on **rigid links** (``link_nodes``, ``link_offsets``, ``link_forces``): a force applied at a
  point rigidly attached to a node. Its moment about the node is (R_a r) x F, where r is the
  reference offset and R_a the node's rotation, so under the nonlinear solver the arm turns with the
  section (the seed paper's rigidly linked mass-center nodes). The linear solver uses r x F.

Builders: `nodal_loads`, `projected_point_forces` (seed paper Eq. 7-11, fixed nodal values),
`linked_point_forces`, `weight_and_buoyancy` (half-element lumping of the paper §3.3) and
`named_loads` (the named load cases of docs/conventions.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from beam1d.model import DOFS_PER_NODE, BeamModel
from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.case import Case
from hydrofoil.loads import LoadCase, LoadKind

__all__ = [
    "BeamLoads",
    "linked_point_forces",
    "named_loads",
    "nodal_loads",
    "project_onto_reference_line",
    "projected_point_forces",
    "weight_and_buoyancy",
]


_CHUNK = 4096


@dataclass(frozen=True)
class BeamLoads:
    """A set of non-follower loads on a beam's nodes.

    Attributes
    ----------
    nodal : (n_nodes, 6)
        Fixed nodal forces and moments [Fx, Fy, Fz, Mx, My, Mz], global components, N and N m.
    link_nodes : (m,)
        Node of each rigidly linked force.
    link_offsets : (m, 3)
        Reference offset from the node to the force's point of application, m.
    link_forces : (m, 3)
        The linked forces, N (fixed direction).
    """

    nodal: FloatArray
    link_nodes: NDArray[np.int64]
    link_offsets: FloatArray
    link_forces: FloatArray

    def __post_init__(self) -> None:
        nodal = np.asarray(self.nodal, dtype=float)
        if nodal.ndim != 2 or nodal.shape[1] != DOFS_PER_NODE:
            raise InputError("loads.nodal", f"expected (n_nodes, 6) nodal loads, got shape {nodal.shape}")
        nodes = np.asarray(self.link_nodes, dtype=np.int64).reshape(-1)
        offsets = np.asarray(self.link_offsets, dtype=float).reshape(-1, 3)
        forces = np.asarray(self.link_forces, dtype=float).reshape(-1, 3)
        if not (len(nodes) == len(offsets) == len(forces)):
            raise InputError("loads.link_nodes", "expected as many link nodes, offsets and forces")
        if len(nodes) and (nodes.min() < 0 or nodes.max() >= len(nodal)):
            raise InputError("loads.link_nodes", f"expected node indices in [0, {len(nodal)})")
        if not (np.all(np.isfinite(nodal)) and np.all(np.isfinite(offsets)) and np.all(np.isfinite(forces))):
            raise InputError("loads", "expected finite loads")
        object.__setattr__(self, "nodal", nodal)
        object.__setattr__(self, "link_nodes", nodes)
        object.__setattr__(self, "link_offsets", offsets)
        object.__setattr__(self, "link_forces", forces)

    @classmethod
    def zero(cls, n_nodes: int) -> BeamLoads:
        """No load on ``n_nodes`` nodes."""
        return cls(np.zeros((n_nodes, DOFS_PER_NODE)), np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 3)))

    @property
    def n_nodes(self) -> int:
        """Number of nodes of the beam the loads belong to."""
        return len(self.nodal)

    def __add__(self, other: BeamLoads) -> BeamLoads:
        if not isinstance(other, BeamLoads):
            return NotImplemented
        if other.n_nodes != self.n_nodes:
            raise InputError("loads", f"cannot add loads on {self.n_nodes} and {other.n_nodes} nodes")
        return BeamLoads(
            self.nodal + other.nodal,
            np.concatenate([self.link_nodes, other.link_nodes]),
            np.concatenate([self.link_offsets, other.link_offsets]),
            np.concatenate([self.link_forces, other.link_forces]),
        )

    def scaled(self, factor: float) -> BeamLoads:
        """The loads multiplied by ``factor``."""
        return BeamLoads(self.nodal * factor, self.link_nodes, self.link_offsets, self.link_forces * factor)

    def nodal_vector(self, rotations: FloatArray | None = None) -> FloatArray:
        """Equivalent nodal loads (n_nodes, 6) with the links' moments.

        Parameters
        ----------
        rotations : (n_nodes, 3, 3), optional
            Current nodal rotations; the link arms turn with them (default: the reference arms).
        """
        result = self.nodal.copy()
        arms = self.link_arms(rotations)
        np.add.at(result[:, :3], self.link_nodes, self.link_forces)
        np.add.at(result[:, 3:], self.link_nodes, np.cross(arms, self.link_forces))
        return result

    def link_arms(self, rotations: FloatArray | None = None) -> FloatArray:
        """Current link arms (m, 3): the reference offsets rotated with their nodes."""
        if rotations is None or len(self.link_nodes) == 0:
            return self.link_offsets
        return np.einsum("mij,mj->mi", rotations[self.link_nodes], self.link_offsets)

    def resultant(self, model: BeamModel, about: ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
        """Total force and moment [Fx, Fy, Fz, Mx, My, Mz] (6,) about a point, reference configuration."""
        point = np.asarray(about, dtype=float)
        equivalent = self.nodal_vector()
        force = equivalent[:, :3].sum(axis=0)
        moment = equivalent[:, 3:].sum(axis=0) + np.cross(model.nodes - point, equivalent[:, :3]).sum(axis=0)
        return np.concatenate([force, moment])


def nodal_loads(model: BeamModel, nodes: ArrayLike, loads: ArrayLike) -> BeamLoads:
    """Fixed forces and moments at nodes.

    Parameters
    ----------
    nodes : (m,)
        Node indices (negative indices count from the tip: -1 is the tip node).
    loads : (m, 6) or (6,)
        [Fx, Fy, Fz, Mx, My, Mz] for each node, N and N m.
    """
    index = np.atleast_1d(np.asarray(nodes, dtype=np.int64))
    if np.any(index < -model.n_nodes) or np.any(index >= model.n_nodes):
        raise InputError("nodes", f"expected node indices in [-{model.n_nodes}, {model.n_nodes})")
    values = np.broadcast_to(np.asarray(loads, dtype=float), (len(index), DOFS_PER_NODE))
    result = BeamLoads.zero(model.n_nodes)
    nodal = result.nodal
    np.add.at(nodal, index % model.n_nodes, values)
    return BeamLoads(nodal, result.link_nodes, result.link_offsets, result.link_forces)


def project_onto_reference_line(
    model: BeamModel, points: ArrayLike
) -> tuple[NDArray[np.int64], FloatArray, FloatArray]:
    """Nearest element of each point and the foot of the perpendicular on it (seed paper Eq. 7).

    Parameters
    ----------
    points : (n, 3)
        Points in the reference configuration, m.

    Returns
    -------
    elements : (n,)
        Index of the closest element (distance to the segment).
    xi : (n,)
        Position of the foot on the element, ||N1 Xp|| / ||N1 N2||, clipped to [0, 1].
    feet : (n, 3)
        The projected points X_p, m.
    """
    x = np.asarray(points, dtype=float).reshape(-1, 3)
    if not np.all(np.isfinite(x)):
        raise InputError("points", "expected finite points")
    start = model.nodes[:-1]
    segment = np.diff(model.nodes, axis=0)
    squared = np.einsum("ei,ei->e", segment, segment)
    elements = np.empty(len(x), dtype=np.int64)
    xi = np.empty(len(x))
    for first in range(0, len(x), _CHUNK):  # bounded memory: (chunk, n_elements) at a time
        block = x[first : first + _CHUNK]
        relative = block[:, None, :] - start[None, :, :]
        local = np.clip(np.einsum("pei,ei->pe", relative, segment) / squared, 0.0, 1.0)
        gap = relative - local[:, :, None] * segment[None, :, :]
        nearest = np.argmin(np.einsum("pei,pei->pe", gap, gap), axis=1)
        elements[first : first + len(block)] = nearest
        xi[first : first + len(block)] = local[np.arange(len(block)), nearest]
    feet = start[elements] + xi[:, None] * segment[elements]
    return elements, xi, feet


def projected_point_forces(model: BeamModel, points: ArrayLike, forces: ArrayLike) -> BeamLoads:
    """Point forces projected on the two nodes of their closest element (seed paper Eq. 7-11).

    With xi the position of the point's projection on the element (Eq. 7), the nodal forces are
    F1 = (1 - xi) F and F2 = xi F (Eq. 8-9) and the nodal moments M1 = N1X x F1 and M2 = N2X x F2
    (Eq. 10-11). They are fixed (non-follower). The result has the same total force as the cloud and,
    about any point, the same total moment: N1 x F1 + M1 + N2 x F2 + M2 = X x F.

    Parameters
    ----------
    points : (n, 3)
        Application points in the reference configuration, m.
    forces : (n, 3)
        Force vectors, N.
    """
    x = np.asarray(points, dtype=float).reshape(-1, 3)
    f = np.asarray(forces, dtype=float).reshape(-1, 3)
    if len(x) != len(f):
        raise InputError("forces", f"expected one force per point ({len(x)}), got {len(f)}")
    if not np.all(np.isfinite(f)):
        raise InputError("forces", "expected finite forces")
    elements, xi, _ = project_onto_reference_line(model, x)
    nodal = np.zeros((model.n_nodes, DOFS_PER_NODE))
    for side, weight in ((0, 1.0 - xi), (1, xi)):
        node = elements + side
        share = weight[:, None] * f
        np.add.at(nodal[:, :3], node, share)
        np.add.at(nodal[:, 3:], node, np.cross(x - model.nodes[node], share))
    empty = BeamLoads.zero(model.n_nodes)
    return BeamLoads(nodal, empty.link_nodes, empty.link_offsets, empty.link_forces)


def linked_point_forces(
    model: BeamModel, points: ArrayLike, forces: ArrayLike, nodes: ArrayLike | None = None
) -> BeamLoads:
    """Forces at points rigidly linked to a node (default: the nearest node of each point).

    Parameters
    ----------
    points : (n, 3)
        Application points in the reference configuration, m.
    forces : (n, 3)
        Force vectors, N (fixed direction).
    nodes : (n,), optional
        Node of each link (negative indices count from the tip).
    """
    x = np.asarray(points, dtype=float).reshape(-1, 3)
    f = np.broadcast_to(np.asarray(forces, dtype=float), x.shape)
    if nodes is None:
        elements, xi, _ = project_onto_reference_line(model, x)
        index = elements + (xi > 0.5)
    else:
        index = np.broadcast_to(np.asarray(nodes, dtype=np.int64), (len(x),)) % model.n_nodes
    return BeamLoads(np.zeros((model.n_nodes, DOFS_PER_NODE)), index, x - model.nodes[index], f.copy())


def weight_and_buoyancy(
    model: BeamModel, gravity: ArrayLike = (0.0, 0.0, -9.81), water_density: float = 1000.0
) -> BeamLoads:
    """Weight at the mass centers and buoyancy at the buoyancy centers, lumped on the nodes.

    Each element gives half of its weight m g L and half of its buoyancy -rho_w A g L to each of its
    nodes (the seed paper §3.3: "the half-lengths of the elements linked to this node"), applied at the
    element's mass center and buoyancy center in the plane of the node's section, rigidly linked to
    the node.

    Parameters
    ----------
    gravity : (3,)
        Gravitational acceleration in the foil frame, m/s^2 (pass the gravity rotated by the angle of
        attack when the foil is pitched).
    water_density
        kg/m^3 (0: no buoyancy).
    """
    g = np.asarray(gravity, dtype=float)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise InputError("gravity", f"expected a finite (3,) vector in m/s^2, got {gravity!r}")
    if not (water_density >= 0.0 and np.isfinite(water_density)):
        raise InputError("water_density", f"expected a density >= 0 kg/m^3, got {water_density}")
    half = 0.5 * model.lengths
    weight = (model.mass_per_length * half)[:, None] * g
    buoyancy = -(water_density * model.displaced_areas * half)[:, None] * g
    mass_arms = model.section_offsets(model.mass_centers)
    buoyancy_arms = model.section_offsets(model.buoyancy_centers)
    elements = np.arange(model.n_elements)
    nodes = np.concatenate([elements, elements + 1, elements, elements + 1])
    offsets = np.concatenate([mass_arms, mass_arms, buoyancy_arms, buoyancy_arms])
    forces = np.concatenate([weight, weight, buoyancy, buoyancy])
    keep = np.any(forces != 0.0, axis=1)
    return BeamLoads(np.zeros((model.n_nodes, DOFS_PER_NODE)), nodes[keep], offsets[keep], forces[keep])


def named_loads(model: BeamModel, case: Case, load: LoadCase, gravity: ArrayLike | None = None) -> BeamLoads:
    """The named load cases of docs/conventions.md on a beam built for ``case``.

    ``reference``: weight and buoyancy (gravity along -z of the foil frame unless given; the depth of
    a fully submerged foil does not change its buoyancy, so the case's validation depth plays no part);
    ``tip-force:FZ@XC``: the vertical force FZ through x = XC * chord on the chord line of the tip
    section, rigidly linked to the tip node; ``tip-torque:MY``: the moment MY about +y at the tip node.
    """
    if load.kind is LoadKind.REFERENCE:
        vector = (0.0, 0.0, -case.water.gravity) if gravity is None else gravity
        return weight_and_buoyancy(model, vector, case.water.density)
    if load.kind is LoadKind.TIP_TORQUE:
        return nodal_loads(model, -1, [0.0, 0.0, 0.0, 0.0, load.magnitude, 0.0])
    span = case.foil.span
    chord = float(case.foil.chord_at(span))
    point = case.foil.section_to_global(span, np.array([[load.chord_fraction * chord, 0.0]]))
    return linked_point_forces(model, point, [0.0, 0.0, load.magnitude], nodes=[-1])
