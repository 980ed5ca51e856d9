"""The assembled 3D foil: foam + skin + tie + root clamp, factorized once for many load vectors.

Degrees of freedom (the *full* vector, length ``layout.n_full``):

* the foam's translations, 3 s + [0, 1, 2] for each scalar DOF s of the foam space (its nodes, then
  its edges for TET10);
* for a skin on its own mesh (non-matching tie), the translations of the skin points;
* for a shell skin, the three rotations (rotation-vector components, global axes) of each shell node.

Shared nodes (the default): the skin's triangles are the foam's boundary faces, so the skin's
translations are the foam's and only rotations are added. The TET10 mid-edge DOFs on the skin's edges
are tied to the straight-edge interpolation of the corner translations (the shell's edge field), so
foam and skin stay conforming.

Non-matching meshes: every skin point is projected on the nearest foam boundary face; its
translations are the foam's interpolation there plus the rigid offset of the projection gap
(u_skin = sum_j w_j u_j + theta_skin x (x_skin - x_projection) for a shell skin).

Both ties are eliminations u = T u_r with K_r = T^T K T, f_r = T^T f (symmetric positive definite; never
scikit-fem's ``mpc``, which drops the slave equations). The root clamp fixes the foam's DOFs on the root
face and the shell rotations there; a model whose clamp cannot remove the rigid-body motions raises
InputError instead of returning a singular solve. `build_foil_model` composes these steps, each a
function of `fem3d.assembly`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike

from fem3d.assembly import (
    DofLayout,
    assembled_stiffness,
    clamped_dofs,
    dof_layout,
    eliminated,
    mean_plane_constraint,
    root_clamp_nodes,
    tie_constraints,
    wetted_skin,
)
from fem3d.foam import FoamSpace, foam_body_force, foam_space
from fem3d.loads import (
    gravity_in_foil_frame,
    hydrostatic_pressure,
    rigid_distributed_load,
    surface_mass_load,
    surface_pressure_load,
)
from fem3d.mesh import FoilMesh, estimate_foil_mesh, foil_mesh
from fem3d.settings import Fem3dSettings, MeshLevel, RootClamp, SkinModel, SolidElement
from fem3d.skin import SkinSurface, foam_density_correction
from fem3d.station import SectionMotion, fit_section_motion
from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError
from foiltools.machine import SizeEstimate, format_count
from foiltools.sparse_solvers import Factorization, SparseSolver, factorize
from hydrofoil import Case, FlowCondition, LoadCase, LoadKind

__all__ = ["DofLayout", "FoilModel", "FoilResponse", "build_foil_model", "estimate_foil_model", "reference_condition"]


# Memory of `build_foil_model` (`estimate_foil_model`), calibrated on the default foil with TET10 foam,
# shell skin and PARDISO at the coarse, medium and fine levels and one 1.5 times finer (12,291 to
# 390,231 DOFs; peak resident memory above the interpreter's: 159 MB, 470 MB, 1.67 GB, 6.29 GB):
# * assembly: the COO triplets of the element matrices and their CSR copies, 48 to 50 kB per TET10
#   (900 entries), so 56 bytes per element-matrix entry;
# * factorization: 105 bytes per stiffness nonzero (the assembled, tied and clamped matrices kept,
#   and the solver's copy) plus the factor, 110 bytes x DOFs^(4/3): the fill of nested dissection on a
#   3D mesh grows as n^(4/3) (George 1973; Lipton, Rose and Tarjan 1979). Both fit the two finest
#   levels to 2 %; the stiffness has 83 to 85 nonzeros per DOF, 0.376 per element-matrix entry.
_ASSEMBLY_BYTES_PER_ENTRY = 56.0
_HELD_BYTES_PER_NONZERO = 105.0
_FILL_BYTES = 110.0
_NONZEROS_PER_ENTRY = 0.376


@dataclass(frozen=True)
class FoilResponse:
    """Displacements of the 3D model under one load vector.

    Attributes
    ----------
    displacement : (n_full,)
        The full DOF vector, m and rad.
    node_displacements : (n_nodes, 3)
        Translations of the foam mesh nodes, m.
    skin_displacements : (n_skin, 3)
        Translations of the skin points, m.
    skin_rotations : (n_skin, 3)
        Rotations of the skin points, rad (zeros for a membrane skin).
    backward_error
        Normwise backward error ||K u - f|| / (||K|| ||u|| + ||f||) of the solved system (infinity norms).
    """

    displacement: FloatArray
    node_displacements: FloatArray
    skin_displacements: FloatArray
    skin_rotations: FloatArray
    backward_error: float


@dataclass
class FoilModel:
    """An assembled, clamped and factorized 3D foil (build it with `build_foil_model`).

    Attributes
    ----------
    case, mesh, space, skin
        Inputs: the case, the foam mesh and space, the skin surface (wetted faces on the skin points).
    skin_nodes
        Foam node of each skin point (shared nodes), or None for a skin on its own mesh.
    skin_model
        Shell or membrane skin.
    layout
        DOF layout of the full vector.
    stiffness
        Full stiffness (n_full, n_full).
    transformation
        T (n_full, n_reduced) of the ties, or None when there is none.
    reduced_dofs
        Full DOF of each reduced DOF (the masters; all DOFs without ties).
    free
        Reduced DOFs that are not clamped.
    factorization
        The factorized K_r[free, free].
    times
        Wall times of the stages, s.
    """

    case: Case
    mesh: FoilMesh
    space: FoamSpace
    skin: SkinSurface
    skin_nodes: IntArray | None
    skin_model: SkinModel
    layout: DofLayout
    stiffness: sp.csr_matrix
    transformation: sp.csr_matrix | None
    reduced_dofs: IntArray
    free: IntArray
    reduced_stiffness: sp.csr_matrix
    factorization: Factorization
    foam_density_factor: float
    times: dict[str, float] = field(default_factory=dict)

    @property
    def n_dofs(self) -> int:
        """Unknowns of the solved system (free reduced DOFs)."""
        return len(self.free)

    # --- loads ---------------------------------------------------------------------------------

    def _skin_to_full(self, vector: FloatArray) -> FloatArray:
        """Scatter a (3 n_skin,) translation vector of the skin points into the full vector."""
        out = np.zeros(self.layout.n_full)
        np.add.at(out, self.layout.skin_translation.ravel(), vector)
        return out

    def pressure_load(self, pressure: ArrayLike) -> FloatArray:
        """Full load vector of a pressure (Pa, + compresses) per wetted skin face (k,) or skin point (n_skin,)."""
        skin = self.skin
        return self._skin_to_full(surface_pressure_load(skin.points, skin.faces, pressure))

    def gravity_load(self, condition: FlowCondition) -> FloatArray:
        """Weight of foam and skin (full vector) with gravity in the foil frame of ``condition``."""
        g = gravity_in_foil_frame(self.case.water, condition)
        out = np.zeros(self.layout.n_full)
        if self.case.core is not None:
            density = self.case.core.density * self.foam_density_factor
            out[: self.layout.n_foam] = foam_body_force(self.space, density * g)
        skin = self.skin
        laminated = skin.region >= 0
        out += self._skin_to_full(
            surface_mass_load(skin.points, skin.faces[laminated], skin.areal_mass[laminated], g, len(skin.points))
        )
        return out

    def buoyancy_load(self, condition: FlowCondition) -> FloatArray:
        """Hydrostatic pressure of still water on the whole wetted skin (tip included), full vector."""
        skin = self.skin
        pressure = hydrostatic_pressure(skin.points, self.case.water, condition, self.case.foil.chord)
        return self.pressure_load(pressure)

    def tip_section_load(
        self, force: ArrayLike, point_of_action: ArrayLike, moment: ArrayLike = (0, 0, 0)
    ) -> FloatArray:
        """A force and couple on the tip section, spread rigidly over the tip face's foam nodes."""
        mesh = self.mesh
        nodal = rigid_distributed_load(mesh.nodes, mesh.tip_faces, force, point_of_action, moment)
        out = np.zeros(self.layout.n_full)
        out[: 3 * mesh.n_nodes] = nodal
        return out

    def tip_point(self, chord_fraction: float) -> FloatArray:
        """Foil-frame point (3,) on the tip section's chord line at x/c = chord_fraction."""
        foil = self.case.foil
        section = np.array([[chord_fraction * float(foil.chord_at(foil.span)), 0.0]])
        return foil.section_to_global(foil.span, section)[0]

    def load_vector(self, load: LoadCase) -> FloatArray:
        """Full load vector of a named load case (docs/conventions.md)."""
        if load.kind is LoadKind.REFERENCE:
            condition = reference_condition(self.case)
            return self.gravity_load(condition) + self.buoyancy_load(condition)
        if load.kind is LoadKind.TIP_FORCE:
            return self.tip_section_load([0.0, 0.0, load.magnitude], self.tip_point(load.chord_fraction))
        return self.tip_section_load([0.0, 0.0, 0.0], self.tip_point(0.5), [0.0, load.magnitude, 0.0])

    # --- solve ---------------------------------------------------------------------------------

    def solve(self, load: FloatArray) -> FoilResponse:
        """Displacements under a full load vector (factorization reused)."""
        f = np.asarray(load, dtype=float)
        if f.shape != (self.layout.n_full,):
            raise InputError("load", f"expected a full load vector of length {self.layout.n_full}, got shape {f.shape}")
        t = self.transformation
        reduced_load = f if t is None else t.T @ f
        reduced = np.zeros(reduced_load.shape[0])
        rhs = reduced_load[self.free]
        solution = self.factorization.solve(rhs)
        residual = rhs - self.reduced_stiffness @ solution
        # Normwise backward error ||r|| / (||K|| ||u|| + ||f||) (infinity norms): round-off level means
        # the factorization solved the system as accurately as its conditioning allows.
        matrix_norm = float(abs(self.reduced_stiffness).sum(axis=1).max())
        scale = matrix_norm * float(np.abs(solution).max(initial=0.0)) + float(np.abs(rhs).max(initial=0.0))
        backward_error = float(np.abs(residual).max(initial=0.0)) / scale if scale > 0 else 0.0
        reduced[self.free] = solution
        full = reduced if t is None else t @ reduced
        return self.response(full, backward_error)

    # --- outputs -------------------------------------------------------------------------------

    @property
    def wetted_points(self) -> FloatArray:
        """Undeformed skin points (n_skin, 3) of the wetted surface, foil frame, m."""
        return self.skin.points

    @property
    def wetted_faces(self) -> IntArray:
        """Wetted triangles (k, 3) on `wetted_points`, outward (lateral skin and tip)."""
        return self.skin.faces

    def section_points(self, y: float) -> IntArray:
        """Skin points of the lateral surface lying on the section at span position y (the contour)."""
        lateral = np.unique(self.skin.faces[~self.skin.on_tip])
        on_section = np.abs(self.skin.points[lateral, 1] - y) <= 1e-9 * max(self.mesh.span, 1.0)
        points = lateral[on_section]
        if len(points) < 3:
            raise InputError(
                "station", f"no node layer of the mesh at y = {y:g} m; sections exist at the root, station and tip"
            )
        return points

    def section_reference_point(self, y: float) -> FloatArray:
        """Mid-chord point (3,) of the chord line of the section at y."""
        foil = self.case.foil
        return foil.chord_midpoint(y)

    def section_motion(self, response: FoilResponse, y: float) -> SectionMotion:
        """Least-squares rigid motion of the section at y (its lateral skin points), as the laser sheet sees it."""
        points = self.section_points(y)
        return fit_section_motion(
            self.skin.points[points], response.skin_displacements[points], self.section_reference_point(y)
        )

    def station_motion(self, response: FoilResponse) -> SectionMotion:
        """Rigid motion of the measurement station's section."""
        return self.section_motion(response, self.mesh.station_y)

    def tip_motion(self, response: FoilResponse) -> SectionMotion:
        """Rigid motion of the tip section."""
        return self.section_motion(response, self.mesh.span)

    def response(self, full: FloatArray, backward_error: float = 0.0) -> FoilResponse:
        """Wrap a full DOF vector."""
        layout = self.layout
        rotations = np.zeros(layout.skin_rotation.shape)
        has = layout.skin_rotation[:, 0] >= 0
        rotations[has] = full[layout.skin_rotation[has]]
        return FoilResponse(
            displacement=full,
            node_displacements=full[: 3 * self.mesh.n_nodes].reshape(-1, 3),
            skin_displacements=full[layout.skin_translation],
            skin_rotations=rotations,
            backward_error=backward_error,
        )


def reference_condition(case: Case) -> FlowCondition:
    """Still water at the case's validation depth, alpha = 0 (the `reference` load)."""
    depth = case.conditions.validation_depth_ratio * case.foil.chord
    return FlowCondition(speed=0.0, alpha_deg=0.0, depth=depth)


def estimate_foil_model(
    case: Case,
    level: MeshLevel | None = None,
    *,
    settings: Fem3dSettings = Fem3dSettings(),
    element: SolidElement | None = None,
    skin_model: SkinModel | None = None,
) -> SizeEstimate:
    """Tetrahedra, DOFs and peak memory of `build_foil_model` at a level, estimated without meshing.

    The counts come from `estimate_foil_mesh`; the DOFs are the foam's translations (nodes, and edges
    for TET10) and the shell rotations of the skin points, less the TET10 mid-edge DOFs tied to the skin
    and the clamped root; the memory is the larger of the assembly and the factorization stages (the
    calibration is in the comment above `_ASSEMBLY_BYTES_PER_ENTRY`).
    """
    level = settings.level if level is None else level
    element = settings.element if element is None else element
    skin_model = settings.skin_model if skin_model is None else skin_model
    sizes = settings.sizes(level)
    counts = estimate_foil_mesh(case, sizes)
    quadratic = element is SolidElement.TET10
    scalar = counts.nodes + (counts.edges if quadratic else 0)
    root = counts.section_nodes + ((counts.section_nodes + counts.section_triangles - 1) if quadratic else 0)
    tied = counts.skin_edges if quadratic else 0
    rotations = counts.skin_points if skin_model is SkinModel.SHELL else 0
    dofs = 3 * (scalar - tied - root + rotations)
    element_entries = (3 * (10 if quadratic else 4)) ** 2
    entries = element_entries * counts.tetrahedra
    assembly = _ASSEMBLY_BYTES_PER_ENTRY * entries
    factorization = _HELD_BYTES_PER_NONZERO * _NONZEROS_PER_ENTRY * entries + _FILL_BYTES * float(dofs) ** (4.0 / 3.0)
    return SizeEstimate(
        model=f"the 3D model at level '{level.value}'",
        fields=(f"mesh.fem3d.{level.value}",),
        size=(
            f"about {format_count(counts.tetrahedra)} tetrahedra and {format_count(dofs)} DOFs (chordwise_nodes = "
            f"{sizes.chordwise_nodes}, span_layers = {sizes.span_layers}, thickness_elements = "
            f"{sizes.thickness_elements})"
        ),
        memory_bytes=max(assembly, factorization),
        advice="use fewer nodes, layers or thickness elements at that level, or a coarser level (--mesh)",
    )


def build_foil_model(
    case: Case,
    mesh: FoilMesh | None = None,
    *,
    settings: Fem3dSettings = Fem3dSettings(),
    level: MeshLevel | None = None,
    element: SolidElement | None = None,
    skin_model: SkinModel | None = None,
    solver: SparseSolver | None = None,
    skin_mesh: FoilMesh | None = None,
    clamped_nodes: ArrayLike | None = None,
    clamp: RootClamp | None = None,
) -> FoilModel:
    """Mesh (unless given), assemble, tie, clamp and factorize the 3D foil of a case.

    Parameters
    ----------
    case
        The foil, its lay-up and core.
    mesh
        The foam mesh (default: `foil_mesh` at ``level``).
    settings
        The 3D model's settings (a case file's ``[mesh.fem3d]``): they give the defaults of the options
        below.
    level
        Mesh level when meshing here.
    element, skin_model, solver
        Override the case's settings.
    skin_mesh
        A separate mesh whose surface carries the skin (non-matching tie); default: shared nodes.
    clamped_nodes
        Foam nodes fixed at the root (default: the root face's nodes). Fewer than three, or collinear
        ones, raise InputError.
    clamp
        How the root is held (default ``settings.clamp``; see `RootClamp`).
    """
    element = settings.element if element is None else element
    skin_model = settings.skin_model if skin_model is None else skin_model
    solver = settings.solver if solver is None else solver
    clamp = settings.clamp if clamp is None else clamp
    times: dict[str, float] = {}
    start = time.perf_counter()
    if mesh is None:
        mesh = foil_mesh(case, level, settings=settings)
    times["mesh"] = time.perf_counter() - start
    clamped = root_clamp_nodes(mesh, clamped_nodes)
    if case.core is None:
        raise InputError("core", "the 3D model needs a core material filling the skin")

    start = time.perf_counter()
    space = foam_space(mesh, element)
    skin, skin_nodes = wetted_skin(case, mesh, skin_mesh, tip_skin=settings.tip_skin)
    layout = dof_layout(space.n_dofs, skin, skin_nodes, skin_model)
    stiffness = assembled_stiffness(space, case.core, skin, skin_model, layout)  # foam + skin
    constraints = tie_constraints(space, skin, skin_nodes, layout, skin_model)  # tie
    if clamp is RootClamp.FREE_WARPING:  # the root section's u_y held in the mean, free to warp
        constraints += mean_plane_constraint(mesh, skin, skin_nodes, clamped, foam_modulus=case.core.e1)
    tied = eliminated(stiffness, constraints)
    free = tied.free_dofs(clamped_dofs(space, clamped, skin, skin_nodes, layout, clamp))  # clamp
    free_stiffness = tied.stiffness[free][:, free].tocsr()
    times["assemble"] = time.perf_counter() - start

    start = time.perf_counter()
    factorization = factorize(free_stiffness, solver)
    times["factorize"] = time.perf_counter() - start
    return FoilModel(
        case=case,
        mesh=mesh,
        space=space,
        skin=skin,
        skin_nodes=skin_nodes,
        skin_model=skin_model,
        layout=layout,
        stiffness=stiffness,
        transformation=tied.transformation,
        reduced_dofs=tied.masters,
        free=free,
        reduced_stiffness=free_stiffness,
        factorization=factorization,
        foam_density_factor=foam_density_correction(case, mesh, skin),
        times=times,
    )
