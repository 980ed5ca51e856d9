"""Mesh and solver settings read from the case file, one frozen dataclass per solver.

Each block below belongs to one solver package and grows with that solver:
add the field to the dataclass (with its default) and read it in the matching ``read_*`` function.
Strategies are enums, never free strings.
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass

from hydrofoil.errors import InputError
from hydrofoil.schema import TableReader

__all__ = [
    "BeamClamp",
    "BeamSettings",
    "BemSettings",
    "CouplingSettings",
    "FactorisationPrecision",
    "Fem3dMeshSizes",
    "Fem3dSettings",
    "FreeSurfaceModel",
    "FreeSurfaceSettings",
    "KernelBackend",
    "KuttaCondition",
    "MeshLevel",
    "RbfKernelKind",
    "Relaxation",
    "RootClamp",
    "SectionMeshSettings",
    "SkinModel",
    "SolidElement",
    "SparseSolver",
    "read_beam_settings",
    "read_bem_settings",
    "read_coupling_settings",
    "read_fem3d_settings",
    "read_free_surface_settings",
    "read_section_mesh_settings",
]


# --- beam1d: cross-section analysis -------------------------------------------------------------


@dataclass(frozen=True)
class SectionMeshSettings:
    """Mesh of the 2D cross-section analysis (`beam1d.section.meshing`).

    Attributes
    ----------
    skin_element_size
        Target element length along the contour, m.
    elements_per_ply
        Elements through the thickness of each ply (structured layers).
    core_element_size
        Largest element size inside the core, m (the core mesh grows to it from the skin's spacing).
    max_turning_angle_deg
        Largest change of direction between two consecutive skin elements along a curved contour, deg:
        refines the elements where the contour is curved (a foil's leading edge).
    sharp_corner_angle_deg
        Corners whose interior angle is below this (a sharp trailing edge) get the wedge rule: the
        two skin stacks are compressed to meet on the corner's split line; wider corners are mitred.
    core_quadrilaterals
        Recombine the core mesh into quadrilaterals (a few triangles remain); false keeps triangles.
    core_growth
        Growth rate of the core element size away from the skin (size increase per unit distance).
    """

    skin_element_size: float = 1.0e-3
    elements_per_ply: int = 1
    core_element_size: float = 4.0e-3
    max_turning_angle_deg: float = 5.0
    sharp_corner_angle_deg: float = 60.0
    core_quadrilaterals: bool = True
    core_growth: float = 0.3

    def refined(self, factor: float) -> SectionMeshSettings:
        """A copy with every element size divided by ``factor`` (and the plies' elements multiplied)."""
        return dataclasses.replace(
            self,
            skin_element_size=self.skin_element_size / factor,
            core_element_size=self.core_element_size / factor,
            elements_per_ply=max(1, round(self.elements_per_ply * factor)),
            max_turning_angle_deg=self.max_turning_angle_deg / factor,
        )


def read_section_mesh_settings(table: TableReader) -> SectionMeshSettings:
    """Read ``[mesh.section]``."""
    settings = SectionMeshSettings(
        skin_element_size=table.number("skin_element_size_m", 1.0e-3, minimum=1e-6, maximum=1.0, unit="m"),
        elements_per_ply=table.integer("elements_per_ply", 1, minimum=1, maximum=20),
        core_element_size=table.number("core_element_size_m", 4.0e-3, minimum=1e-6, maximum=1.0, unit="m"),
        max_turning_angle_deg=table.number(
            "max_turning_angle_deg", 5.0, minimum=0.1, maximum=45.0, exclusive_minimum=False, unit="deg"
        ),
        sharp_corner_angle_deg=table.number("sharp_corner_angle_deg", 60.0, minimum=0.0, maximum=179.0, unit="deg"),
        core_quadrilaterals=table.boolean("core_quadrilaterals", True),
        core_growth=table.number("core_growth", 0.3, minimum=0.01, maximum=10.0),
    )
    table.finish()
    return settings


# --- beam1d: Timoshenko beam --------------------------------------------------------------------


class BeamClamp(enum.Enum):
    """The beam's root clamp.

    FREE_WARPING
        Beam theory's clamp: the root section's rigid motion is held, its warping is free.
    RESTRAINED_WARPING
        The physical clamp (and the 3D model's): every point of the root section is held. The beam
        gets the root section's end compliance (`beam1d.section.end_compliance`), a rigid root motion
        proportional to the root resultants that stiffens the root region; the section motion keeps
        the compliance's (energy) kinematics.
    RESTRAINED_WARPING_SAINT_VENANT
        The same clamp with the section motion in the kinematics the end compliance is defined in
        (`SectionProperties.strain_map`, different for shear forces): exact against the extruded solid
        cantilever under end loads (1e-4), but without the terms a distributed load adds, which cost
        it 1 % of the default foil's FSI lift (docs in `beam1d.section.end_effects`).
    """

    FREE_WARPING = "free-warping"
    RESTRAINED_WARPING = "restrained-warping"
    RESTRAINED_WARPING_SAINT_VENANT = "restrained-warping-saint-venant"


@dataclass(frozen=True)
class BeamSettings:
    """The 1D equivalent beam.

    Attributes
    ----------
    n_elements
        Number of 2-node beam elements from root to tip.
    nonlinear
        Solve with geometric nonlinearity (Newton-Raphson) instead of the linear solve.
    load_steps
        Load increments of the nonlinear solve.
    k45_scale
        Bend-twist correction: factor applied to K45 (and K54) of the section stiffness where the
        beam takes its properties (1.0 = none; the seed paper used 0.74).
    newton_tolerance
        Newton-Raphson convergence: out-of-balance load below this fraction of the applied load.
    max_iterations
        Newton-Raphson iterations allowed per load increment.
    clamp
        Root clamp model (`BeamClamp`): the warping restraint of a real clamp is about 5 % of the
        default foil's response at the laser station.
    """

    n_elements: int = 40
    nonlinear: bool = True
    load_steps: int = 4
    k45_scale: float = 1.0
    newton_tolerance: float = 1e-9
    max_iterations: int = 30
    clamp: BeamClamp = BeamClamp.RESTRAINED_WARPING


def read_beam_settings(table: TableReader) -> BeamSettings:
    """Read ``[beam]``."""
    settings = BeamSettings(
        n_elements=table.integer("n_elements", 40, minimum=1, maximum=5000),
        nonlinear=table.boolean("nonlinear", True),
        load_steps=table.integer("load_steps", 4, minimum=1, maximum=1000),
        k45_scale=table.number("k45_scale", 1.0, minimum=0.0, maximum=2.0),
        newton_tolerance=table.number("newton_tolerance", 1e-9, minimum=0.0, maximum=1e-2, exclusive_minimum=True),
        max_iterations=table.integer("max_iterations", 30, minimum=1, maximum=1000),
        clamp=table.choice("clamp", BeamClamp, BeamClamp.RESTRAINED_WARPING),
    )
    table.finish()
    return settings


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


class SparseSolver(enum.Enum):
    """Sparse direct solver of the 3D model (AUTO: PARDISO when pypardiso imports, else SuperLU)."""

    AUTO = "auto"
    PARDISO = "pardiso"
    SUPERLU = "superlu"
    CHOLMOD = "cholmod"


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


# --- bem -----------------------------------------------------------------------------------------


class FreeSurfaceModel(enum.Enum):
    """How the panel method treats the free surface z = 0 of the flow frame.

    ``NEUMANN_KELVIN`` puts Rankine source panels on z = 0 with the linearised condition
    (U0 . grad)^2 phi + g dphi/dz = 0; ``RIGID_LID`` (Fr -> 0, dphi/dz = 0) and ``ZERO_POTENTIAL``
    (Fr -> infinity, phi = 0) are its two limits, solved exactly by the method of images; the
    ``*_PANELS`` members impose the same two limits on the free-surface panels instead (the same grid
    and rows as Neumann-Kelvin, used to validate them against the images). ``NONE`` is the infinite fluid.
    """

    NONE = "none"
    NEUMANN_KELVIN = "neumann-kelvin"
    RIGID_LID = "rigid-lid"
    ZERO_POTENTIAL = "zero-potential"
    RIGID_LID_PANELS = "rigid-lid-panels"
    ZERO_POTENTIAL_PANELS = "zero-potential-panels"

    @property
    def has_panels(self) -> bool:
        """True for the models with source panels on z = 0."""
        return self in (
            FreeSurfaceModel.NEUMANN_KELVIN,
            FreeSurfaceModel.RIGID_LID_PANELS,
            FreeSurfaceModel.ZERO_POTENTIAL_PANELS,
        )

    @property
    def far_wake_image(self) -> float:
        """Sign of the trailing-vortex image in the Trefftz plane (0 without a free surface).

        -1 (rigid lid) also for Neumann-Kelvin: far downstream the trailing vortices do not vary with x,
        so (U0 . grad)^2 phi = 0 and the condition reduces to dphi/dz = 0.
        """
        if self is FreeSurfaceModel.NONE:
            return 0.0
        if self in (FreeSurfaceModel.ZERO_POTENTIAL, FreeSurfaceModel.ZERO_POTENTIAL_PANELS):
            return 1.0
        return -1.0


class KuttaCondition(enum.Enum):
    """Trailing-edge condition: the linear Morino jump only, or with the pressure-equality correction."""

    LINEAR = "linear"
    PRESSURE = "pressure"


class KernelBackend(enum.Enum):
    """Implementation of the influence kernels: compiled (numba) or the numpy reference."""

    NUMBA = "numba"
    NUMPY = "numpy"


class FactorisationPrecision(enum.Enum):
    """Floating-point precision of the dense LU factorisation (float32 is refined to float64 accuracy)."""

    FLOAT64 = "float64"
    FLOAT32 = "float32"


@dataclass(frozen=True)
class BemSettings:
    """Panels of the foil and its wake, and the numerical options of the panel method.

    Attributes
    ----------
    chordwise_panels
        Panels around the section (upper + lower surface), cosine-spaced.
    spanwise_panels
        Panels along the span.
    wake_length_chords
        Length of the doublet wake behind the trailing edge, in chords.
    free_surface
        Free-surface model (`FreeSurfaceModel`); ``NONE`` means infinite fluid.
    tip_clustering
        Spanwise spacing: 0 uniform, 1 full cosine clustering at both free ends; in between a blend.
    wake_panels
        Panels along each wake strip (the strips are planar, so one panel is already exact).
    kutta
        Trailing-edge condition (`KuttaCondition`).
    kutta_tolerance
        Pressure-equality Kutta: stop when max |Cp_upper - Cp_lower| at the trailing edge is below this.
    kutta_max_iterations
        Give up (ConvergenceError) after this many pressure-Kutta iterations.
    far_field_factor
        Use the multipole (quadrupole-order) far field beyond this many panel diameters (0 = exact).
    kernels
        `KernelBackend` of the influence kernels.
    precision
        `FactorisationPrecision` of the dense LU.
    gmres_tolerance
        Relative residual of the iterative (re-)solves.
    gmres_max_iterations
        Iterations of a re-solve before the matrix is factorised afresh.
    """

    chordwise_panels: int = 100
    spanwise_panels: int = 24
    wake_length_chords: float = 20.0
    free_surface: FreeSurfaceModel = FreeSurfaceModel.NEUMANN_KELVIN
    tip_clustering: float = 0.5
    wake_panels: int = 1
    kutta: KuttaCondition = KuttaCondition.PRESSURE
    kutta_tolerance: float = 1.0e-6
    kutta_max_iterations: int = 30
    far_field_factor: float = 3.0
    kernels: KernelBackend = KernelBackend.NUMBA
    precision: FactorisationPrecision = FactorisationPrecision.FLOAT32
    gmres_tolerance: float = 1.0e-8
    gmres_max_iterations: int = 40


def read_bem_settings(table: TableReader) -> BemSettings:
    """Read ``[mesh.bem]``."""
    default = BemSettings()
    settings = BemSettings(
        chordwise_panels=table.integer("chordwise_panels", 100, minimum=8, maximum=2000),
        spanwise_panels=table.integer("spanwise_panels", 24, minimum=2, maximum=2000),
        wake_length_chords=table.number("wake_length_chords", 20.0, minimum=0.5, maximum=1000.0),
        free_surface=table.choice("free_surface", FreeSurfaceModel, default.free_surface),
        tip_clustering=table.number("tip_clustering", default.tip_clustering, minimum=0.0, maximum=1.0),
        wake_panels=table.integer("wake_panels", default.wake_panels, minimum=1, maximum=200),
        kutta=table.choice("kutta", KuttaCondition, default.kutta),
        kutta_tolerance=table.number(
            "kutta_tolerance", default.kutta_tolerance, minimum=0.0, maximum=1.0, exclusive_minimum=True
        ),
        kutta_max_iterations=table.integer(
            "kutta_max_iterations", default.kutta_max_iterations, minimum=1, maximum=1000
        ),
        far_field_factor=table.number("far_field_factor", default.far_field_factor, minimum=0.0, maximum=1000.0),
        kernels=table.choice("kernels", KernelBackend, default.kernels),
        precision=table.choice("precision", FactorisationPrecision, default.precision),
        gmres_tolerance=table.number(
            "gmres_tolerance", default.gmres_tolerance, minimum=0.0, maximum=0.1, exclusive_minimum=True
        ),
        gmres_max_iterations=table.integer(
            "gmres_max_iterations", default.gmres_max_iterations, minimum=1, maximum=10000
        ),
    )
    if settings.chordwise_panels % 2:
        raise InputError(
            table.key_path("chordwise_panels"), f"expected an even number, got {settings.chordwise_panels}"
        )
    if 0.0 < settings.far_field_factor < 2.0:
        raise InputError(
            table.key_path("far_field_factor"),
            f"expected 0 (exact everywhere) or at least 2 panel diameters, got {settings.far_field_factor:g}",
        )
    table.finish()
    return settings


@dataclass(frozen=True)
class FreeSurfaceSettings:
    """Panels on the undisturbed free surface z = 0.

    Attributes
    ----------
    upstream_chords, downstream_chords
        Extent ahead of the leading edge and behind the trailing edge, in chords.
    width_spans
        Spanwise extent in spans, centred on mid-span.
    streamwise_panels, spanwise_panels
        Panel counts.
    """

    upstream_chords: float = 2.5
    downstream_chords: float = 7.5
    width_spans: float = 2.2
    streamwise_panels: int = 140
    spanwise_panels: int = 28


def read_free_surface_settings(table: TableReader) -> FreeSurfaceSettings:
    """Read ``[mesh.free_surface]``."""
    settings = FreeSurfaceSettings(
        upstream_chords=table.number("upstream_chords", 2.5, minimum=0.1, maximum=1000.0),
        downstream_chords=table.number("downstream_chords", 7.5, minimum=0.1, maximum=1000.0),
        width_spans=table.number("width_spans", 2.2, minimum=1.0, maximum=100.0),
        streamwise_panels=table.integer("streamwise_panels", 140, minimum=4, maximum=5000),
        spanwise_panels=table.integer("spanwise_panels", 28, minimum=2, maximum=5000),
    )
    table.finish()
    return settings


# --- coupling ------------------------------------------------------------------------------------


class Relaxation(enum.Enum):
    """Relaxation of the partitioned fixed-point iteration.

    NONE: plain (Gauss-Seidel) iterations, as the seed paper. AITKEN: Aitken's dynamic relaxation
    (Küttler & Wall 2008). IQN_ILS: interface quasi-Newton with an inverse Jacobian from a least-squares
    model (Degroote, Bathe & Vierendeels 2009), robust near divergence.
    """

    NONE = "none"
    AITKEN = "aitken"
    IQN_ILS = "iqn-ils"


class RbfKernelKind(enum.Enum):
    """Radial kernel of the displacement transfer (3D model -> fluid vertices)."""

    THIN_PLATE_SPLINE = "thin-plate-spline"
    WENDLAND_C2 = "wendland-c2"


@dataclass(frozen=True)
class CouplingSettings:
    """The quasi-static partitioned FSI loop (seed paper §3.4).

    Attributes
    ----------
    eps_structure
        Stop when the relative change of the tip displacement is below this...
    eps_force
        ... and the relative change of the hydrodynamic force magnitude is below this.
    min_iterations
        I_min: structural iterations before convergence may be declared.
    max_iterations
        Give up (ConvergenceError) after this many iterations.
    relaxation
        Fixed-point relaxation.
    initial_relaxation
        Relaxation factor of the first iteration of AITKEN and IQN_ILS (NONE always uses 1).
    idw_neighbours, idw_power
        Pressure transfer to the 3D skin: k nearest fluid panels (same side), weights 1 / d^p.
    rbf_kernel, rbf_neighbours, rbf_support_radius
        Displacement transfer from the 3D skin: kernel, k nearest skin nodes of each local
        interpolant (0: one global interpolant), support radius of the Wendland kernel (m).
    cut_panels
        1D model: cut the fluid panels at the planes through the beam nodes (seed paper §3.4.2);
        false applies each panel's force at its centre.
    """

    eps_structure: float = 0.005
    eps_force: float = 0.005
    min_iterations: int = 2
    max_iterations: int = 30
    relaxation: Relaxation = Relaxation.NONE
    initial_relaxation: float = 1.0
    idw_neighbours: int = 4
    idw_power: float = 2.0
    rbf_kernel: RbfKernelKind = RbfKernelKind.THIN_PLATE_SPLINE
    rbf_neighbours: int = 64
    rbf_support_radius: float = 0.05
    cut_panels: bool = True


def read_coupling_settings(table: TableReader) -> CouplingSettings:
    """Read ``[coupling]``."""
    settings = CouplingSettings(
        eps_structure=table.number("eps_structure", 0.005, minimum=0.0, maximum=1.0, exclusive_minimum=True),
        eps_force=table.number("eps_force", 0.005, minimum=0.0, maximum=1.0, exclusive_minimum=True),
        min_iterations=table.integer("min_iterations", 2, minimum=1, maximum=1000),
        max_iterations=table.integer("max_iterations", 30, minimum=1, maximum=10000),
        relaxation=table.choice("relaxation", Relaxation, Relaxation.NONE),
        initial_relaxation=table.number("initial_relaxation", 1.0, minimum=0.0, maximum=1.0, exclusive_minimum=True),
        idw_neighbours=table.integer("idw_neighbours", 4, minimum=1, maximum=1000),
        idw_power=table.number("idw_power", 2.0, minimum=0.0, maximum=16.0, exclusive_minimum=True),
        rbf_kernel=table.choice("rbf_kernel", RbfKernelKind, RbfKernelKind.THIN_PLATE_SPLINE),
        rbf_neighbours=table.integer("rbf_neighbours", 64, minimum=0, maximum=2000),
        rbf_support_radius=table.number(
            "rbf_support_radius_m", 0.05, minimum=0.0, maximum=100.0, exclusive_minimum=True, unit="m"
        ),
        cut_panels=table.boolean("cut_panels", True),
    )
    if 0 < settings.rbf_neighbours < 4:
        raise InputError(
            table.key_path("rbf_neighbours"),
            f"expected 0 (global) or at least 4 neighbours (a linear polynomial needs 4), got {settings.rbf_neighbours}",
        )
    if settings.max_iterations < settings.min_iterations:
        raise InputError(
            table.key_path("max_iterations"),
            f"expected max_iterations >= min_iterations ({settings.min_iterations}), got {settings.max_iterations}",
        )
    table.finish()
    return settings
