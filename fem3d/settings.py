"""Settings of the 3D reference model, and their case-file reader (``[mesh.fem3d]``).

`Fem3dSettings` and its enums are plain frozen dataclasses and enums: fem3d runs without a case file,
with these defaults or any values; `read_fem3d_settings` validates the case file's table into them.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from foiltools.schema import TableReader
from foiltools.sparse_solvers import SparseSolver

__all__ = [
    "Fem3dMeshSizes",
    "Fem3dSettings",
    "MeshLevel",
    "RootClamp",
    "SkinModel",
    "SolidElement",
    "read_fem3d_settings",
]


# --- fem3d ----------------------------------------------------------------------------------------


class MeshLevel(enum.Enum):
    """Named refinement levels of the 3D reference mesh."""

    COARSE = "coarse"
    MEDIUM = "medium"
    FINE = "fine"


class SolidElement(enum.Enum):
    """Solid element of the foam core: linear (4-node) or quadratic (10-node) tetrahedra."""

    TET4 = "tet4"
    TET10 = "tet10"


class SkinModel(enum.Enum):
    """How the 3D model represents the skin.

    SHELL
        Laminated shell elements (membrane, bending and coupling, fem3d.shells) on the foam surface.
    MEMBRANE
        Membrane-only laminate (the A matrix) on the foam surface: a cross-check without shell DOFs.
    """

    SHELL = "shell"
    MEMBRANE = "membrane"


class RootClamp(enum.Enum):
    """How the 3D model holds its root section.

    DISPLACEMENTS
        Every displacement of the foam and the skin fixed on the root face, the shell rotations free:
        the seed paper's clamp ("the displacements of the skin and the web are constrained to be null").
    FULL
        The displacements and the shell rotations fixed (this also fixes the skin's drilling rotation
        along the clamped edge).
    FREE_WARPING
        In-plane displacements fixed; the spanwise displacements free except for their axial-stiffness
        weighted mean plane, shell rotations free: beam theory's clamp, to measure the warping
        restraint of the real clamp.
    """

    DISPLACEMENTS = "displacements"
    FULL = "full"
    FREE_WARPING = "free-warping"


@dataclass(frozen=True)
class Fem3dMeshSizes:
    """Size controls of one 3D mesh level (swept tetrahedra).

    Attributes
    ----------
    chordwise_nodes
        Nodes along each of the upper and lower surfaces from the leading to the trailing edge
        (inclusive), clustered at both edges.
    span_layers
        Element layers from the root to the tip.
    thickness_elements
        Elements across the maximum section thickness (the section mesh size inside the foam is
        at most max_thickness / thickness_elements).
    """

    chordwise_nodes: int
    span_layers: int
    thickness_elements: int


@dataclass(frozen=True)
class Fem3dSettings:
    """The 3D reference model.

    Attributes
    ----------
    level
        Mesh level used when a command does not name one: ``fine``, the level whose GCI of the
        station displacement and twist is below 2 % (benchmarks/fem3d.py).
    coarse, medium, fine
        Size controls of each level (a uniform refinement ratio of about 1.5 between levels).
    element
        Solid element of the foam (TET10: linear tetrahedra lock in the slender foam, measured in
        benchmarks/fem3d.py).
    skin_model
        Shell (default) or membrane-only skin.
    solver
        Sparse direct solver.
    span_grading
        Ratio of the mid-span to the end element lengths along the span (>= 1; the ends, where the
        clamp restrains warping and the tip load is introduced, get the short elements).
    chord_bump
        gmsh "Bump" coefficient of the chordwise node distribution (smaller clusters more at both edges).
    tip_skin
        Close the tip face with the skin laminate (true) or leave the foam bare there.
    clamp
        How the root is held.
    """

    level: MeshLevel = MeshLevel.FINE
    coarse: Fem3dMeshSizes = Fem3dMeshSizes(chordwise_nodes=17, span_layers=16, thickness_elements=2)
    medium: Fem3dMeshSizes = Fem3dMeshSizes(chordwise_nodes=25, span_layers=24, thickness_elements=3)
    fine: Fem3dMeshSizes = Fem3dMeshSizes(chordwise_nodes=37, span_layers=36, thickness_elements=4)
    element: SolidElement = SolidElement.TET10
    skin_model: SkinModel = SkinModel.SHELL
    solver: SparseSolver = SparseSolver.AUTO
    span_grading: float = 3.0
    chord_bump: float = 0.25
    tip_skin: bool = True
    clamp: RootClamp = RootClamp.DISPLACEMENTS

    def sizes(self, level: MeshLevel) -> Fem3dMeshSizes:
        """The size controls of a level."""
        return {MeshLevel.COARSE: self.coarse, MeshLevel.MEDIUM: self.medium, MeshLevel.FINE: self.fine}[level]


def _read_fem3d_sizes(table: TableReader, default: Fem3dMeshSizes) -> Fem3dMeshSizes:
    sizes = Fem3dMeshSizes(
        chordwise_nodes=table.integer("chordwise_nodes", default.chordwise_nodes, minimum=5, maximum=2000),
        span_layers=table.integer("span_layers", default.span_layers, minimum=2, maximum=5000),
        thickness_elements=table.integer("thickness_elements", default.thickness_elements, minimum=1, maximum=200),
    )
    table.finish()
    return sizes


def read_fem3d_settings(table: TableReader) -> Fem3dSettings:
    """Read ``[mesh.fem3d]`` (with optional sub-tables ``[mesh.fem3d.coarse]`` etc.)."""
    defaults = Fem3dSettings()
    settings = Fem3dSettings(
        level=table.choice("level", MeshLevel, defaults.level),
        coarse=_read_fem3d_sizes(table.table("coarse"), defaults.coarse),
        medium=_read_fem3d_sizes(table.table("medium"), defaults.medium),
        fine=_read_fem3d_sizes(table.table("fine"), defaults.fine),
        element=table.choice("element", SolidElement, defaults.element),
        skin_model=table.choice("skin_model", SkinModel, defaults.skin_model),
        solver=table.choice("solver", SparseSolver, defaults.solver),
        span_grading=table.number("span_grading", defaults.span_grading, minimum=1.0, maximum=20.0),
        chord_bump=table.number("chord_bump", defaults.chord_bump, minimum=0.01, maximum=1.0),
        tip_skin=table.boolean("tip_skin", defaults.tip_skin),
        clamp=table.choice("clamp", RootClamp, defaults.clamp),
    )
    table.finish()
    return settings
