"""The 1D equivalent beam: a polyline reference line with one section law per element.

Frames
------
The structural model works in the foil frame of docs/conventions.md (x along the chord from the leading
edge, y spanwise from the clamp, z up). Each element carries a **section frame**, the right-handed
orthonormal triad whose columns are the section's chord axis x, its beam axis y (the element's unit
tangent) and its normal z, written in global components. For the straight, untwisted foil every
section frame is the identity. Section laws come in the section order of
`beam1d.section.SectionProperties` ([y, x, z] components: axial, chordwise shear, vertical shear,
torsion, vertical bending, chordwise bending); the elements permute them to the frame order
[x, y, z] internally.

Degrees of freedom
------------------
Six per node, global components: ``[ux, uy, uz, theta_x, theta_y, theta_z]`` (m, rad), node i owning
DOFs ``6 i ... 6 i + 5``. Node 0 is the clamped root. ``theta_y`` is the twist (nose-up positive) and
``theta_x`` the slope of upward bending of a foil along +y.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from beam1d.section.end_effects import EndCompliance
from beam1d.section.properties import SectionProperties
from foiltools.arrays import FloatArray
from foiltools.errors import InputError

__all__ = [
    "DOFS_PER_NODE",
    "BeamModel",
    "beam_model",
    "section_frames",
    "straight_beam",
]


DOFS_PER_NODE = 6


@dataclass(frozen=True)
class BeamModel:
    """A clamped beam of 2-node elements along a polyline reference line.

    Attributes
    ----------
    nodes : (n_nodes, 3)
        Undeformed reference line (through the sections' shear centers for a foil), m. Element e joins
        nodes e and e + 1; node 0 is clamped.
    stiffness : (n_elements, 6, 6)
        Timoshenko section stiffness of each element about the reference line, section order
        [F1, F2, F3, M1, M2, M3] (module docstring), components in the element's section frame, SI.
    frames : (n_elements, 3, 3)
        Section frames: columns are the section's x (chord), y (beam axis = element tangent) and z axes
        in global components.
    reference_points : (n_elements, 2)
        (x, z) of the reference line in each section's own coordinates (origin at the leading edge on
        the chord line for a foil), m.
    mass_per_length : (n_elements,)
        kg/m.
    mass_centers : (n_elements, 2)
        (x, z) of the mass centers in section coordinates, m.
    displaced_areas : (n_elements,)
        Displaced (enclosed) section areas for buoyancy, m^2 (0: no buoyancy).
    buoyancy_centers : (n_elements, 2)
        (x, z) of the displaced areas' centroids in section coordinates, m.
    root_compliance : (6, 6)
        End compliance of the clamp about the root reference point (section order, element 0's
        frame): the root moves rigidly by q = root_compliance @ R, R the root stress resultants
        (`beam1d.section.end_compliance`: a clamp that also holds the section's warping). Zero (the
        default) is beam theory's clamp.
    strain_corrections : (n_elements, 6, 6)
        With the end compliance in Saint-Venant kinematics: strain map minus compliance of each element's section about its
        reference point (`SectionProperties.strain_map`), nonzero in the shear-force columns. The
        reported section motion integrates the strains (S + correction) R, the kinematics in which the
        end compliance is defined; the equilibrium uses S alone. Zero without an end compliance (the
        default; a single (6, 6) map is given to every element).
    k45_scale
        The bend-twist correction of the torsion/vertical-bending coupling K45 the stiffness carries
        (seed paper §4.3: 0.74; 1: none).
    info
        Provenance recorded into outputs (section analysis, clamp, timings).
    """

    nodes: FloatArray
    stiffness: FloatArray
    frames: FloatArray
    reference_points: FloatArray
    mass_per_length: FloatArray
    mass_centers: FloatArray
    displaced_areas: FloatArray
    buoyancy_centers: FloatArray
    root_compliance: FloatArray = field(default_factory=lambda: np.zeros((6, 6)))
    strain_corrections: FloatArray = field(default_factory=lambda: np.zeros((6, 6)))
    k45_scale: float = 1.0
    info: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        nodes = np.asarray(self.nodes, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] != 3 or len(nodes) < 2:
            raise InputError("beam.nodes", f"expected (n_nodes >= 2, 3) node positions, got shape {nodes.shape}")
        n = len(nodes) - 1
        arrays = {
            "stiffness": (n, 6, 6),
            "frames": (n, 3, 3),
            "reference_points": (n, 2),
            "mass_per_length": (n,),
            "mass_centers": (n, 2),
            "displaced_areas": (n,),
            "buoyancy_centers": (n, 2),
            "root_compliance": (6, 6),
        }
        if np.shape(self.strain_corrections) == (6, 6):
            object.__setattr__(self, "strain_corrections", np.broadcast_to(self.strain_corrections, (n, 6, 6)).copy())
        arrays["strain_corrections"] = (n, 6, 6)
        for name, shape in arrays.items():
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != shape:
                raise InputError(f"beam.{name}", f"expected shape {shape} for {n} elements, got {value.shape}")
            if not np.all(np.isfinite(value)):
                raise InputError(f"beam.{name}", "expected finite values")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "nodes", nodes)
        lengths = np.linalg.norm(np.diff(nodes, axis=0), axis=1)
        if np.any(lengths <= 1e-12 * max(1.0, float(lengths.max()))):
            raise InputError("beam.nodes", "expected distinct consecutive nodes (elements of positive length)")
        tangents = np.diff(nodes, axis=0) / lengths[:, None]
        orthogonality = np.einsum("eji,ejk->eik", self.frames, self.frames) - np.eye(3)
        if np.abs(orthogonality).max() > 1e-9 or np.any(np.linalg.det(self.frames) < 0):
            raise InputError("beam.frames", "expected right-handed orthonormal section frames")
        if np.abs(self.frames[:, :, 1] - tangents).max() > 1e-9:
            raise InputError("beam.frames", "expected each frame's second column (beam axis) along its element")
        symmetric = 0.5 * (self.stiffness + np.swapaxes(self.stiffness, 1, 2))
        if np.abs(self.stiffness - symmetric).max() > 1e-8 * np.abs(self.stiffness).max():
            raise InputError("beam.stiffness", "expected symmetric section stiffness matrices")
        if np.any(np.linalg.eigvalsh(symmetric) <= 0.0):
            raise InputError("beam.stiffness", "expected positive definite section stiffness matrices")
        object.__setattr__(self, "stiffness", symmetric)
        if np.any(self.mass_per_length < 0) or np.any(self.displaced_areas < 0):
            raise InputError("beam.mass_per_length", "expected non-negative masses and displaced areas")

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return len(self.nodes)

    @property
    def n_elements(self) -> int:
        """Number of elements."""
        return len(self.nodes) - 1

    @property
    def n_dofs(self) -> int:
        """Number of DOFs including the clamped root's."""
        return DOFS_PER_NODE * self.n_nodes

    @property
    def free_dofs(self) -> NDArray[np.int64]:
        """Indices of the unconstrained DOFs (all but the root node's six)."""
        return np.arange(DOFS_PER_NODE, self.n_dofs)

    @property
    def lengths(self) -> FloatArray:
        """Element lengths (n_elements,), m."""
        return np.linalg.norm(np.diff(self.nodes, axis=0), axis=1)

    @property
    def tangents(self) -> FloatArray:
        """Element unit tangents (n_elements, 3)."""
        return np.diff(self.nodes, axis=0) / self.lengths[:, None]

    @property
    def compliance(self) -> FloatArray:
        """Section compliance (n_elements, 6, 6) about the reference line, section order."""
        return np.asarray(np.linalg.inv(self.stiffness), dtype=np.float64)

    def section_offsets(self, section_points: ArrayLike, elements: ArrayLike | None = None) -> FloatArray:
        """Global offsets (n, 3) from the reference line to section points.

        Parameters
        ----------
        section_points : (n, 2) or (2,)
            (x, z) in section coordinates, m.
        elements : (n,), optional
            Element of each point (default: point i in element i, for n = n_elements).
        """
        points = np.atleast_2d(np.asarray(section_points, dtype=float))
        index = np.arange(self.n_elements) if elements is None else np.asarray(elements, dtype=int)
        points = np.broadcast_to(points, (len(index), 2))
        relative = points - self.reference_points[index]
        local = np.column_stack([relative[:, 0], np.zeros(len(index)), relative[:, 1]])
        return np.einsum("nij,nj->ni", self.frames[index], local)

    def component_dofs(self, component: int) -> NDArray[np.int64]:
        """DOF indices (n_nodes,) of one component at every node, root first (4: the twists theta_y)."""
        if not (0 <= component < DOFS_PER_NODE):
            raise InputError("component", f"expected a component in [0, 6), got {component}")
        return DOFS_PER_NODE * np.arange(self.n_nodes) + component

    def dof(self, node: int, component: int) -> int:
        """Global DOF index of ``component`` (0-5: ux, uy, uz, theta_x, theta_y, theta_z) at ``node``."""
        if not (0 <= component < DOFS_PER_NODE) or not (-self.n_nodes <= node < self.n_nodes):
            raise InputError("dof", f"expected node in [0, {self.n_nodes}) and component in [0, 6)")
        return DOFS_PER_NODE * (node % self.n_nodes) + component


def section_frames(nodes: ArrayLike, chord_direction: ArrayLike = (1.0, 0.0, 0.0)) -> FloatArray:
    """Section frames (n_elements, 3, 3) of a polyline: y along each element, x the chord direction.

    The chord axis is ``chord_direction`` made orthogonal to the element (Gram-Schmidt), and
    z = x cross y completes the right-handed triad.
    """
    points = np.asarray(nodes, dtype=float)
    segments = np.diff(points, axis=0)
    axis_y = segments / np.linalg.norm(segments, axis=1, keepdims=True)
    chord = np.broadcast_to(np.asarray(chord_direction, dtype=float), axis_y.shape)
    axis_x = chord - np.einsum("ei,ei->e", chord, axis_y)[:, None] * axis_y
    norms = np.linalg.norm(axis_x, axis=1, keepdims=True)
    if np.any(norms < 1e-6):
        raise InputError("chord_direction", "expected a chord direction not parallel to any element")
    axis_x = axis_x / norms
    axis_z = np.cross(axis_x, axis_y)
    return np.stack([axis_x, axis_y, axis_z], axis=-1)


def _per_element(sections: SectionProperties | Sequence[SectionProperties], n_elements: int) -> list:
    if isinstance(sections, SectionProperties):
        return [sections] * n_elements
    sections = list(sections)
    if len(sections) != n_elements:
        raise InputError("sections", f"expected one SectionProperties or {n_elements} (one per element)")
    return sections


def _strain_corrections(sections: list[SectionProperties], references: FloatArray) -> FloatArray:
    """Strain map minus compliance of each element about its reference point (zero when not computed)."""
    out = np.zeros((len(sections), 6, 6))
    for index, (section, point) in enumerate(zip(sections, references, strict=True)):
        strain_map = section.strain_map_about(point)
        if strain_map is not None:
            out[index] = strain_map - section.compliance_about(point)
    return out


def beam_model(
    nodes: ArrayLike,
    sections: SectionProperties | Sequence[SectionProperties],
    *,
    reference_points: ArrayLike | None = None,
    displaced_areas: ArrayLike | float = 0.0,
    buoyancy_centers: ArrayLike | None = None,
    frames: ArrayLike | None = None,
    end_compliance: EndCompliance | None = None,
    saint_venant_kinematics: bool = False,
    k45_scale: float = 1.0,
    info: dict | None = None,
) -> BeamModel:
    """A beam from its reference line and explicit section properties.

    Parameters
    ----------
    nodes : (n_nodes, 3)
        Reference line, m; node 0 is clamped.
    sections
        One `SectionProperties` for every element, or one per element.
    reference_points : (2,) or (n_elements, 2), optional
        Where the reference line crosses each section, (x, z) in section coordinates; default: each
        section's shear center. The stiffness is taken about this point.
    displaced_areas : float or (n_elements,)
        Areas for buoyancy, m^2 (default 0: no buoyancy).
    buoyancy_centers : (2,) or (n_elements, 2), optional
        Centroids of the displaced areas in section coordinates (default: the mass centers).
    frames : (n_elements, 3, 3), optional
        Section frames (default `section_frames(nodes)`).
    end_compliance
        The clamp's warping restraint (`beam1d.section.end_compliance` of the root section); default
        none: beam theory's clamp.
    saint_venant_kinematics
        With an end compliance: report the section motion in the kinematics of the sections' strain
        maps (``strain_corrections``, `beam1d.settings.BeamClamp.RESTRAINED_WARPING_SAINT_VENANT`).
    k45_scale
        The bend-twist correction the sections' K45 already carries (recorded; 1: none).
    info
        Provenance to record.
    """
    points = np.asarray(nodes, dtype=float)
    n_elements = len(points) - 1
    per_element = _per_element(sections, n_elements)
    if reference_points is None:
        references = np.array([section.shear_center for section in per_element])
    else:
        references = np.broadcast_to(np.asarray(reference_points, dtype=float), (n_elements, 2)).copy()
    stiffness = np.array([s.stiffness_about(p) for s, p in zip(per_element, references, strict=True)])
    mass_centers = np.array([section.mass_center for section in per_element], dtype=float).reshape(n_elements, 2)
    centers = (
        mass_centers
        if buoyancy_centers is None
        else np.broadcast_to(np.asarray(buoyancy_centers, dtype=float), (n_elements, 2)).copy()
    )
    return BeamModel(
        nodes=points,
        stiffness=stiffness,
        frames=section_frames(points) if frames is None else np.asarray(frames, dtype=float),
        reference_points=references,
        mass_per_length=np.array([section.mass_per_length for section in per_element], dtype=float),
        mass_centers=mass_centers,
        displaced_areas=np.broadcast_to(np.asarray(displaced_areas, dtype=float), (n_elements,)).copy(),
        buoyancy_centers=centers,
        root_compliance=np.zeros((6, 6)) if end_compliance is None else end_compliance.about(references[0]),
        strain_corrections=(
            _strain_corrections(per_element, references)
            if end_compliance is not None and saint_venant_kinematics
            else np.zeros((6, 6))
        ),
        k45_scale=float(k45_scale),
        info=dict(info or {}),
    )


def straight_beam(
    length: float,
    n_elements: int,
    section: SectionProperties | Sequence[SectionProperties],
    *,
    reference_point: ArrayLike | None = None,
    displaced_area: float = 0.0,
    buoyancy_center: ArrayLike | None = None,
    end_compliance: EndCompliance | None = None,
    saint_venant_kinematics: bool = False,
    info: dict | None = None,
) -> BeamModel:
    """A straight beam along +y from y = 0 (clamp) to ``length``, through the sections' reference point.

    The reference line lies at the global (x, z) of the reference point (default: the shear center of
    the first section), so section coordinates coincide with the global x and z.
    """
    if not (length > 0 and np.isfinite(length)):
        raise InputError("length", f"expected a positive length in m, got {length}")
    if not (isinstance(n_elements, int | np.integer) and n_elements >= 1):
        raise InputError("n_elements", f"expected an integer >= 1, got {n_elements!r}")
    first = section if isinstance(section, SectionProperties) else next(iter(section))
    point = first.shear_center if reference_point is None else np.asarray(reference_point, dtype=float)
    y = np.linspace(0.0, length, n_elements + 1)
    nodes = np.column_stack([np.full_like(y, point[0]), y, np.full_like(y, point[1])])
    return beam_model(
        nodes,
        section,
        reference_points=point,
        displaced_areas=displaced_area,
        buoyancy_centers=buoyancy_center,
        end_compliance=end_compliance,
        saint_venant_kinematics=saint_venant_kinematics,
        info=info,
    )
