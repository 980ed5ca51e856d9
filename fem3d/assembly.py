"""The steps of `fem3d.build_foil_model`: skin, DOF layout, stiffness, ties, clamp.

The model is foam + skin + tie + clamp (`fem3d.model` describes the DOF vector and the two ties):

1. `wetted_skin`: the skin points (the foam's wetted nodes, or those of a separate skin mesh) and
   the laminate of each wetted face;
2. `dof_layout`: where the foam translations, the skin translations and the shell rotations sit in
   the full vector;
3. `assembled_stiffness`: K = foam + skin, scattered to the full vector;
4. `tie_constraints` (and `mean_plane_constraint` for the free-warping clamp): the slave DOFs as
   `Constraints`, eliminated by `eliminated` into u = T u_r, K_r = T^T K T;
5. `clamped_dofs`: the DOFs the root clamp fixes, removed by `TiedSystem.free_dofs`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from fem3d.foam import FoamSpace, core_stiffness, foam_stiffness
from fem3d.mesh import FoilMesh
from fem3d.settings import RootClamp, SkinModel, SolidElement
from fem3d.skin import SkinSurface, membrane_stiffness, skin_stiffness_matrices, skin_surface
from fem3d.station import contour_weights
from fem3d.tie import project_on_surface
from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError
from hydrofoil import Case, OrthotropicMaterial

__all__ = [
    "Constraints",
    "DofLayout",
    "TiedSystem",
    "assembled_stiffness",
    "clamped_dofs",
    "dof_layout",
    "edge_constraints",
    "eliminated",
    "mean_plane_constraint",
    "projection_constraints",
    "root_clamp_nodes",
    "skin_stiffness",
    "tie_constraints",
    "wetted_skin",
]


# Cyclic and anticyclic (c, d, e, sign) of the Levi-Civita symbol: (theta x v)_c = sum eps_cde theta_d v_e.
_CROSS_TERMS = ((0, 1, 2, 1.0), (0, 2, 1, -1.0), (1, 2, 0, 1.0), (1, 0, 2, -1.0), (2, 0, 1, 1.0), (2, 1, 0, -1.0))


@dataclass(frozen=True)
class DofLayout:
    """Where each kind of DOF sits in the full vector.

    Attributes
    ----------
    n_foam
        Foam translations, 3 per scalar DOF.
    skin_translation : (n_skin, 3)
        Full DOF of each skin point's translations.
    skin_rotation : (n_skin, 3)
        Full DOF of each skin point's rotations (-1 where the point carries none).
    n_full
        Length of the full vector.
    """

    n_foam: int
    skin_translation: IntArray
    skin_rotation: IntArray
    n_full: int

    @property
    def shell_points(self) -> IntArray:
        """Skin points carrying rotations (n_shell,), sorted: the nodes of the shell skin."""
        return np.flatnonzero(self.skin_rotation[:, 0] >= 0)

    @property
    def shell_dofs(self) -> IntArray:
        """Full DOF (6 n_shell,) of each shell DOF 6 i + [ux, uy, uz, rx, ry, rz] of shell node i."""
        points = self.shell_points
        return np.column_stack([self.skin_translation[points], self.skin_rotation[points]]).ravel()


@dataclass(frozen=True)
class Constraints:
    """Linear ties u[slave] = sum_j c_j u[master_j], one term per (slave, master) pair.

    A slave DOF appears in as many terms as it has masters; a master may itself be a slave of another
    term (`eliminated` substitutes it).

    Attributes
    ----------
    rows : (n_terms,)
        Full slave DOF of each term.
    cols : (n_terms,)
        Full master DOF of each term.
    values : (n_terms,)
        Coefficient of each term (m for a rotation master of a translation slave, else dimensionless).
    """

    rows: IntArray
    cols: IntArray
    values: FloatArray

    @classmethod
    def none(cls) -> Constraints:
        """No constraint."""
        return cls(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros(0))

    @classmethod
    def combined(cls, parts: Iterable[Constraints]) -> Constraints:
        """All terms of several sets, in their order (the order in which duplicates are summed)."""
        parts = list(parts)
        if not parts:
            return cls.none()
        return cls(
            np.concatenate([part.rows for part in parts]),
            np.concatenate([part.cols for part in parts]),
            np.concatenate([part.values for part in parts]),
        )

    @classmethod
    def rigid_offset(cls, slave: IntArray, rotation: IntArray, offset: FloatArray) -> Constraints:
        """The terms of u_slave += theta x offset (a rigid link of lever arm ``offset``).

        Parameters
        ----------
        slave : (n, 3)
            Full translation DOFs of the slaves.
        rotation : (n, 3)
            Full rotation DOFs theta of their masters.
        offset : (n, 3)
            Lever arm of each link, m.
        """
        return cls.combined(cls(slave[:, c], rotation[:, d], sign * offset[:, e]) for c, d, e, sign in _CROSS_TERMS)

    def __add__(self, other: Constraints) -> Constraints:
        return Constraints.combined((self, other))

    @property
    def is_empty(self) -> bool:
        """True when there is no term."""
        return len(self.rows) == 0


@dataclass(frozen=True)
class TiedSystem:
    """The ties eliminated: u = T u_r and K_r = T^T K T.

    Attributes
    ----------
    transformation : (n_full, n_reduced) or None
        T, or None when there is no tie (u_r = u).
    masters : (n_reduced,)
        Full DOF of each reduced DOF.
    reduced_index : (n_full,)
        Reduced DOF of each full DOF, -1 for a slave.
    stiffness : (n_reduced, n_reduced)
        K_r, N/m, N and N m per unit DOF.
    """

    transformation: sp.csr_matrix | None
    masters: IntArray
    reduced_index: IntArray
    stiffness: sp.csr_matrix

    def free_dofs(self, fixed: IntArray) -> IntArray:
        """Reduced DOFs (sorted) that are not among the ``fixed`` full DOFs (slaves among them are ignored)."""
        reduced = self.reduced_index[fixed]
        return np.setdiff1d(np.arange(self.stiffness.shape[0]), np.unique(reduced[reduced >= 0]))


# --- the parts: skin, DOF layout, stiffness ------------------------------------------------------


def root_clamp_nodes(mesh: FoilMesh, clamped_nodes: ArrayLike | None = None) -> IntArray:
    """The clamped foam nodes (sorted): the root face's, or the given ones once checked.

    Raises
    ------
    InputError
        Fewer than three, or collinear, nodes: the clamp would leave a rigid-body motion.
    """
    clamped = mesh.root_nodes if clamped_nodes is None else np.unique(np.asarray(clamped_nodes, dtype=np.int64))
    _check_clamp(mesh.nodes[clamped])
    return clamped


def wetted_skin(
    case: Case, mesh: FoilMesh, skin_mesh: FoilMesh | None = None, *, tip_skin: bool = True
) -> tuple[SkinSurface, IntArray | None]:
    """The skin on the wetted faces (lateral surface and tip) and the foam node of each skin point.

    Parameters
    ----------
    case
        Its skin regions give each face's laminate.
    mesh
        The foam mesh.
    skin_mesh
        A separate mesh whose surface carries the skin (non-matching tie); default: the foam's surface.
    tip_skin
        False leaves the tip faces bare (region -1), a foam tip.

    Returns
    -------
    skin
        The skin surface on its points (n_skin, 3).
    skin_nodes : (n_skin,) or None
        Foam node of each skin point (shared nodes), None on a separate skin mesh.
    """
    surface_mesh = mesh if skin_mesh is None else skin_mesh
    wetted, on_tip = _skin_faces(surface_mesh)
    point_nodes, faces = np.unique(wetted, return_inverse=True)
    skin = skin_surface(case, surface_mesh.nodes[point_nodes], faces.reshape(-1, 3))
    if not tip_skin:
        skin = _without_tip_laminate(skin, on_tip)
    return skin, (point_nodes if skin_mesh is None else None)


def dof_layout(n_foam: int, skin: SkinSurface, skin_nodes: IntArray | None, skin_model: SkinModel) -> DofLayout:
    """The full vector: foam translations, then the skin's own translations (separate skin mesh only),
    then three rotations per laminated skin point of a shell skin.

    Parameters
    ----------
    n_foam
        Foam translations (3 per scalar DOF of the foam space).
    skin, skin_nodes
        The skin and the foam node of each of its points (`wetted_skin`); shared nodes carry the
        foam's translations.
    skin_model
        A shell adds rotations; a membrane does not.
    """
    n_skin = len(skin.points)
    if skin_nodes is not None:
        skin_translation = 3 * skin_nodes[:, None] + np.arange(3)
        next_dof = n_foam
    else:
        skin_translation = n_foam + 3 * np.arange(n_skin)[:, None] + np.arange(3)
        next_dof = n_foam + 3 * n_skin
    skin_rotation = np.full((n_skin, 3), -1, dtype=np.int64)
    if skin_model is SkinModel.SHELL:
        shell_points = np.unique(skin.faces[skin.region >= 0])
        skin_rotation[shell_points] = next_dof + 3 * np.arange(len(shell_points))[:, None] + np.arange(3)
        next_dof += 3 * len(shell_points)
    return DofLayout(n_foam, skin_translation, skin_rotation, next_dof)


def assembled_stiffness(
    space: FoamSpace, core: OrthotropicMaterial, skin: SkinSurface, skin_model: SkinModel, layout: DofLayout
) -> sp.csr_matrix:
    """K (n_full, n_full) = foam + skin, before the ties and the clamp."""
    n_full = layout.n_full
    foam = _scatter(foam_stiffness(space, core_stiffness(core)), np.arange(layout.n_foam), n_full)
    return sp.csr_matrix((n_full, n_full)) + foam + skin_stiffness(skin, skin_model, layout)


def skin_stiffness(skin: SkinSurface, skin_model: SkinModel, layout: DofLayout) -> sp.csr_matrix:
    """Stiffness (n_full, n_full) of the laminated faces: shells on the shell DOFs or membranes on the translations."""
    laminated = skin.region >= 0
    if skin_model is SkinModel.SHELL:
        return _scatter(_shell_stiffness(skin, laminated), layout.shell_dofs, layout.n_full)
    a = skin_stiffness_matrices(skin).a
    faces = SkinSurface(
        skin.points,
        skin.faces[laminated],
        skin.region[laminated],
        skin.on_tip[laminated],
        skin.frames[laminated],
        skin.laminates,
        skin.angle_reference,
    )
    return _scatter(membrane_stiffness(faces, a[laminated]), layout.skin_translation.ravel(), layout.n_full)


def _skin_faces(mesh: FoilMesh) -> tuple[IntArray, NDArray[np.bool_]]:
    """Wetted faces (lateral + tip) and the tip flag."""
    faces = mesh.surface_faces(include_tip=True)
    return faces, np.concatenate([np.zeros(len(mesh.skin_faces), bool), np.ones(len(mesh.tip_faces), bool)])


def _without_tip_laminate(skin: SkinSurface, on_tip: NDArray[np.bool_]) -> SkinSurface:
    region = skin.region.copy()
    region[on_tip] = -1
    return SkinSurface(skin.points, skin.faces, region, skin.on_tip, skin.frames, skin.laminates, skin.angle_reference)


def _shell_stiffness(skin: SkinSurface, laminated: NDArray[np.bool_]) -> sp.csr_matrix:
    """Shell stiffness (6 n_shell, 6 n_shell) of the laminated faces, nodes in `DofLayout.shell_points` order."""
    from fem3d import shells
    from hydrofoil import LaminateStiffness

    shell_points, cells = np.unique(skin.faces[laminated], return_inverse=True)
    shell_mesh = shells.ShellMesh(skin.points[shell_points], cells.reshape(-1, 3))
    stiffness = skin_stiffness_matrices(skin)
    subset = LaminateStiffness(
        a=stiffness.a[laminated],
        b=stiffness.b[laminated],
        d=stiffness.d[laminated],
        h=stiffness.h[laminated],
        reference_offset=stiffness.reference_offset,
    )
    return sp.csr_matrix(shells.assemble_shell_stiffness(shell_mesh, subset, skin.frames[laminated]))


def _scatter(matrix: sp.spmatrix, index: IntArray, n: int) -> sp.csr_matrix:
    """P^T M P for a DOF map index (local -> full)."""
    coo = sp.coo_matrix(matrix)
    return sp.coo_matrix((coo.data, (index[coo.row], index[coo.col])), shape=(n, n)).tocsr()


# --- ties ----------------------------------------------------------------------------------------


def tie_constraints(
    space: FoamSpace, skin: SkinSurface, skin_nodes: IntArray | None, layout: DofLayout, skin_model: SkinModel
) -> Constraints:
    """The ties of skin and foam: `edge_constraints` on shared TET10 nodes, `projection_constraints`
    for a skin on its own mesh, none for shared TET4 nodes (conforming as they are).
    """
    if skin_nodes is None:
        return projection_constraints(space, skin, layout, skin_model)
    if space.element is SolidElement.TET10:
        return edge_constraints(space, skin, skin_nodes, layout, skin_model)
    return Constraints.none()


def edge_constraints(
    space: FoamSpace, skin: SkinSurface, skin_nodes: IntArray, layout: DofLayout, skin_model: SkinModel
) -> Constraints:
    """TET10 mid-edge foam DOFs on the laminated skin's edges follow the skin's edge field.

    The straight-edge average of the end translations plus, for a shell, (theta_a - theta_b) x
    (x_b - x_a) / 8 (Allman's quadratic in-plane edge mode and the cubic Hermite edge deflection of
    DKT, both exact for rigid motions), so foam and skin stay conforming.
    """
    mesh = space.mesh
    edge_dofs, ends = _edge_ties(space, skin_nodes[skin.faces[skin.region >= 0]])
    parts = [
        Constraints(3 * edge_dofs + c, 3 * ends[:, end] + c, np.full(len(edge_dofs), 0.5))
        for c in range(3)
        for end in range(2)
    ]
    if skin_model is SkinModel.SHELL:
        skin_of_node = np.full(mesh.n_nodes, -1, dtype=np.int64)
        skin_of_node[skin_nodes] = np.arange(len(skin_nodes))
        chord = mesh.nodes[ends[:, 1]] - mesh.nodes[ends[:, 0]]
        slave = 3 * edge_dofs[:, None] + np.arange(3)
        for end, scale in ((0, 0.125), (1, -0.125)):
            rotation = layout.skin_rotation[skin_of_node[ends[:, end]]]
            parts.append(Constraints.rigid_offset(slave, rotation, scale * chord))
    return Constraints.combined(parts)


def projection_constraints(
    space: FoamSpace, skin: SkinSurface, layout: DofLayout, skin_model: SkinModel
) -> Constraints:
    """Skin translations of a separate skin mesh follow the foam at their projection on its surface.

    u_skin = sum_j w_j u_j (the foam's interpolation on the nearest boundary face), plus for a shell
    theta_skin x (x_skin - x_projection): a rigid link across the projection gap.
    """
    projection = project_on_surface(space, space.mesh.surface_faces(include_tip=True), skin.points)
    translation = layout.skin_translation
    per_point = projection.dofs.shape[1]
    parts = [
        Constraints(
            np.repeat(translation[:, c], per_point), (3 * projection.dofs + c).ravel(), projection.weights.ravel()
        )
        for c in range(3)
    ]
    if skin_model is SkinModel.SHELL:
        has = layout.skin_rotation[:, 0] >= 0
        gap = skin.points - projection.points
        parts.append(Constraints.rigid_offset(translation[has], layout.skin_rotation[has], gap[has]))
    return Constraints.combined(parts)


def mean_plane_constraint(
    mesh: FoilMesh, skin: SkinSurface, skin_nodes: IntArray | None, clamped: IntArray, *, foam_modulus: float
) -> Constraints:
    """Root u_y: three slaves from sum_i w_i [1, x_i, z_i] u_y,i = 0 (the axial-stiffness-weighted mean plane).

    w_i is the axial stiffness the node represents: E_foam x its lumped root-face area, plus A11 of the
    skin x its contour length for the skin nodes, so the constraint transmits the resultants as beam
    theory's plane sections do, in the mean, and leaves the warping free. The slaves are the root
    corner nodes at the leading-most, trailing-most and highest positions.

    Parameters
    ----------
    mesh, skin, skin_nodes
        The foam mesh, the skin and the foam node of each skin point (None for a separate skin mesh,
        whose stiffness is then left out of the weights).
    clamped
        The clamped root nodes.
    foam_modulus
        E_foam along the span, Pa.
    """
    nodes = mesh.nodes
    p = nodes[mesh.root_faces]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    weight = np.zeros(mesh.n_nodes)
    np.add.at(weight, mesh.root_faces.ravel(), np.repeat(foam_modulus * area / 3.0, 3))
    if skin_nodes is not None:
        contour = skin_nodes[np.abs(skin.points[:, 1]) <= 1e-12]
        a11 = float(np.mean([_axial_membrane_stiffness(lam) for lam in skin.laminates]))
        weight[contour] += a11 * contour_weights(nodes[contour])
    corners = clamped[weight[clamped] > 0]
    x, z = nodes[corners, 0], nodes[corners, 2]
    slaves = np.unique([corners[np.argmin(x)], corners[np.argmax(x)], corners[np.argmax(np.abs(z))]])
    if len(slaves) < 3:
        raise InputError("clamp", "could not pick three distinct root nodes for the free-warping clamp")
    others = np.setdiff1d(corners, slaves)
    shape = lambda index: weight[index] * np.stack([np.ones(len(index)), nodes[index, 0], nodes[index, 2]])  # noqa: E731
    coefficients = -np.linalg.solve(shape(slaves), shape(others))  # (3 slaves, n_others)
    return Constraints.combined(
        Constraints(np.full(len(others), 3 * slave + 1), 3 * others + 1, coefficients[k])
        for k, slave in enumerate(slaves)
    )


def eliminated(stiffness: sp.csr_matrix, constraints: Constraints) -> TiedSystem:
    """U = T u_r with T = [I; D] (slaves resolved to masters) and K_r = T^T K T (symmetric positive definite).

    Never scikit-fem's ``mpc``, which drops the slave equations.
    """
    n_full = stiffness.shape[0]
    if constraints.is_empty:
        return TiedSystem(None, np.arange(n_full), np.arange(n_full), stiffness)
    masters = np.setdiff1d(np.arange(n_full), np.unique(constraints.rows))
    reduced_index = np.full(n_full, -1, dtype=np.int64)
    reduced_index[masters] = np.arange(len(masters))
    dependency = _resolved(constraints, n_full)[:, masters]
    identity = sp.coo_matrix((np.ones(len(masters)), (masters, np.arange(len(masters)))), shape=(n_full, len(masters)))
    transformation = (identity + dependency).tocsr()
    return TiedSystem(transformation, masters, reduced_index, (transformation.T @ stiffness @ transformation).tocsr())


def _edge_ties(space: FoamSpace, faces: IntArray) -> tuple[IntArray, IntArray]:
    """TET10 edge DOFs (scalar) on the given faces' edges and their two end nodes."""
    n_nodes = space.mesh.n_nodes
    edges = space.edges
    face_edges = np.sort(faces[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
    keys = face_edges[:, 0] * n_nodes + face_edges[:, 1]
    sorted_edges = np.sort(edges, axis=1)
    edge_keys = sorted_edges[:, 0] * n_nodes + sorted_edges[:, 1]
    order = np.argsort(edge_keys)
    position = order[np.searchsorted(edge_keys[order], np.unique(keys))]
    return n_nodes + position, sorted_edges[position]


def _axial_membrane_stiffness(laminate) -> float:
    """Axial membrane stiffness 1 / a11 of a laminate with its own angles (N/m)."""
    from hydrofoil import laminate_stiffness

    return float(1.0 / np.linalg.inv(laminate_stiffness(laminate).a)[0, 0])


def _resolved(constraints: Constraints, n: int) -> sp.csr_matrix:
    """Dependency matrix D (slave rows) with the slaves removed from its columns by substitution."""
    d = sp.coo_matrix((constraints.values, (constraints.rows, constraints.cols)), shape=(n, n)).tocsr()
    is_slave = np.zeros(n, bool)
    is_slave[np.unique(constraints.rows)] = True
    for _ in range(10):
        through = d[:, np.flatnonzero(is_slave)]
        if through.nnz == 0:
            return d
        keep = sp.diags((~is_slave).astype(float))
        d = d @ keep + through @ d[np.flatnonzero(is_slave), :]
    raise InputError("tie", "the ties depend on each other in a cycle")


# --- clamp ---------------------------------------------------------------------------------------


def clamped_dofs(
    space: FoamSpace,
    clamped: IntArray,
    skin: SkinSurface,
    skin_nodes: IntArray | None,
    layout: DofLayout,
    clamp: RootClamp,
) -> IntArray:
    """Full DOFs the root clamp fixes.

    The foam's DOFs on the root (its nodes and, for TET10, the edges between them): all three
    translations, or u_x and u_z only for the free-warping clamp (u_y then follows
    `mean_plane_constraint`); and for the full clamp also the shell rotations of the root's skin points.
    """
    mesh = space.mesh
    is_clamped = np.zeros(mesh.n_nodes, bool)
    is_clamped[clamped] = True
    scalar = [clamped]
    if space.element is SolidElement.TET10:
        scalar.append(mesh.n_nodes + np.flatnonzero(is_clamped[space.edges].all(axis=1)))
    components = np.array([0, 2]) if clamp is RootClamp.FREE_WARPING else np.arange(3)
    foam = (3 * np.concatenate(scalar)[:, None] + components).ravel()
    if clamp is not RootClamp.FULL:
        return foam
    if skin_nodes is not None:
        root_skin = is_clamped[skin_nodes]
    else:
        root_skin = np.abs(skin.points[:, 1] - mesh.nodes[clamped, 1].max()) <= 1e-9 * mesh.span
    rotation = layout.skin_rotation[root_skin & (layout.skin_rotation[:, 0] >= 0)].ravel()
    return np.concatenate([foam, rotation])


def _check_clamp(points: FloatArray) -> None:
    if len(points) < 3:
        raise InputError(
            "clamp",
            f"the model has no root clamp ({len(points)} clamped nodes): a free foil has rigid-body motions and no "
            "static solution; clamp the root face (y = 0)",
        )
    centered = points - points.mean(axis=0)
    singular = np.linalg.svd(centered, compute_uv=False)
    if singular[1] <= 1e-9 * max(singular[0], 1e-300):
        raise InputError("clamp", "the clamped nodes are collinear: the foil could rotate about that line")
