"""The standard shell benchmarks as ready-to-solve problems (used by the tests and benchmarks.shells).

Each builder returns a `ShellProblem` on a structured mesh of n x n cells (triangles or quadrilaterals),
with its loads, prescribed DOFs, the DOF combinations that give the reported quantities, and their
published reference values.

References
----------
R. H. MacNeal, R. L. Harder, "A proposed standard set of problems to test finite element accuracy",
Finite Elem. Anal. Des. 1 (1985) 3-20 (Scordelis-Lo roof, pinched hemisphere with an 18 deg hole,
twisted beam); T. Belytschko et al., "Stress projection for membrane and shear locking in shell finite
elements", CMAME 51 (1985) 221-258 (the "obstacle course"). Reference values as quoted by the Altair
OptiStruct verification manual OS-V:0730 (Scordelis-Lo, 0.3024) and OS-V:0700 (twisted beam: 1.754e-3
for the tip load along the root's width, 5.424e-3 across it), and the code_aster validation case
V3.03.106 / SAP2000 / CATIA reports of MacNeal & Harder's hemisphere (0.094).
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from fem3d.shells.assembly import DEFAULT_DRILLING, DrillingStiffness, assemble_shell_stiffness, shell_traction_load
from fem3d.shells.laminate import shell_laminate_stiffness
from fem3d.shells.mesh import ShellMesh, element_frames
from fem3d.shells.solve import solve_static
from foiltools.arrays import FloatArray, IntArray
from foiltools.errors import InputError
from hydrofoil.case import Case
from hydrofoil.laminates import AngleReference, Laminate, LaminateStiffness, Ply
from hydrofoil.materials import isotropic_material

__all__ = [
    "CellShape",
    "FoilSkinMesh",
    "ShellProblem",
    "ShellSolution",
    "clamped_strip",
    "foil_skin_mesh",
    "pinched_hemisphere",
    "scordelis_lo_roof",
    "simply_supported_plate",
    "solve_problem",
    "structured_mesh",
    "twisted_beam",
]


class CellShape(enum.Enum):
    """Which element a structured mesh uses."""

    TRIANGLE = "triangle"
    QUADRILATERAL = "quadrilateral"


@dataclass(frozen=True)
class ShellProblem:
    """A linear static shell problem with named outputs.

    Attributes
    ----------
    name
        Label.
    mesh, frames, stiffness
        The shell (`element_frames`, `shell_laminate_stiffness`).
    load : (6 n,)
        Nodal loads.
    fixed_dofs : (k,)
        DOFs held at zero.
    outputs
        Name -> (dofs, weights): the output is sum(weights * u[dofs]).
    references
        Name -> published or closed-form value of the output.
    """

    name: str
    mesh: ShellMesh
    frames: FloatArray
    stiffness: LaminateStiffness
    load: FloatArray
    fixed_dofs: IntArray
    outputs: dict[str, tuple[IntArray, FloatArray]] = field(default_factory=dict)
    references: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class ShellSolution:
    """Displacements (6 n,) of a `ShellProblem` and its outputs."""

    displacement: FloatArray
    outputs: dict[str, float]


def solve_problem(problem: ShellProblem, drilling: DrillingStiffness | float = DEFAULT_DRILLING) -> ShellSolution:
    """Assemble, solve and evaluate the outputs of a problem."""
    matrix = assemble_shell_stiffness(problem.mesh, problem.stiffness, problem.frames, drilling=drilling)
    displacement = solve_static(matrix, problem.load, problem.fixed_dofs)
    outputs = {name: float(np.dot(weights, displacement[dofs])) for name, (dofs, weights) in problem.outputs.items()}
    return ShellSolution(displacement=displacement, outputs=outputs)


def structured_mesh(
    n1: int, n2: int, mapping: Callable[[FloatArray, FloatArray], FloatArray], shape: CellShape
) -> tuple[ShellMesh, FloatArray]:
    """An n1 x n2 grid on the unit square mapped to 3D.

    Parameters
    ----------
    n1, n2
        Cells along the two parameters s, t in [0, 1].
    mapping
        (s, t) arrays (N,) -> points (N, 3); the cell normal is along d/ds x d/dt.
    shape
        Quadrilaterals, or triangles made by cutting each quadrilateral along alternating diagonals
        (a "herringbone" pattern that avoids a preferred direction).

    Returns
    -------
    mesh, parameters
        The mesh and the (s, t) of each node (n, 2); node (i, j) is number i * (n2 + 1) + j.
    """
    if n1 < 1 or n2 < 1:
        raise InputError("mesh.divisions", f"expected at least one cell per direction, got {n1} x {n2}")
    s, t = np.meshgrid(np.linspace(0.0, 1.0, n1 + 1), np.linspace(0.0, 1.0, n2 + 1), indexing="ij")
    parameters = np.column_stack([s.ravel(), t.ravel()])
    nodes = np.asarray(mapping(parameters[:, 0], parameters[:, 1]), dtype=float)
    i, j = (grid.ravel() for grid in np.meshgrid(np.arange(n1), np.arange(n2), indexing="ij"))
    n00 = i * (n2 + 1) + j
    n10, n11, n01 = n00 + (n2 + 1), n00 + (n2 + 2), n00 + 1
    quads = np.column_stack([n00, n10, n11, n01])
    if shape is CellShape.QUADRILATERAL:
        return ShellMesh(nodes, quads), parameters
    flip = (i + j) % 2 == 1
    first = np.where(flip[:, None], np.column_stack([n00, n10, n01]), np.column_stack([n00, n10, n11]))
    second = np.where(flip[:, None], np.column_stack([n10, n11, n01]), np.column_stack([n00, n11, n01]))
    return ShellMesh(nodes, np.concatenate([first, second])), parameters


def _isotropic(e: float, nu: float, thickness: float) -> Laminate:
    return Laminate((Ply(isotropic_material("isotropic", e, nu, 1.0), thickness, 0.0),), name="isotropic")


def _dofs(nodes: NDArray, components: tuple[int, ...]) -> IntArray:
    nodes = np.asarray(nodes, dtype=np.int64)
    return (6 * nodes[:, None] + np.asarray(components)[None, :]).ravel()


UX, UY, UZ, RX, RY, RZ = range(6)


def scordelis_lo_roof(n: int, shape: CellShape = CellShape.TRIANGLE) -> ShellProblem:
    """Scordelis-Lo roof, quarter model with n x n cells (MacNeal & Harder 1985).

    Cylinder of radius 25 along x, length 50, 80 deg arc (+-40 deg from the crown), t = 0.25,
    E = 4.32e8, nu = 0, self weight 90 per unit area (-z), rigid diaphragms at the ends (uy = uz = 0,
    and rx = 0 which w = 0 along the end implies). Quarter x in [0, 25] (x = 25 is mid-span),
    phi in [0, 40 deg] (phi = 0 the crown). Output "uz_free_edge": vertical displacement at mid-span of the
    free edge, reference -0.3024 (OptiStruct OS-V:0730; MacNeal & Harder quote 0.3086 for the deep-shell
    theory, most codes normalise with 0.3024).
    """
    radius, half_length, half_angle = 25.0, 25.0, np.deg2rad(40.0)

    def mapping(s: FloatArray, t: FloatArray) -> FloatArray:
        phi = half_angle * t
        return np.column_stack([half_length * s, radius * np.sin(phi), radius * np.cos(phi)])

    mesh, parameters = structured_mesh(n, n, mapping, shape)
    frames = element_frames(mesh, axis_hint=(1.0, 0.0, 0.0))
    stiffness = shell_laminate_stiffness(_isotropic(4.32e8, 0.0, 0.25), frames, AngleReference.CONTOUR)
    s, t = parameters[:, 0], parameters[:, 1]
    on = lambda mask: np.flatnonzero(mask)  # noqa: E731
    fixed = np.concatenate(
        [
            _dofs(on(np.isclose(s, 0.0)), (UY, UZ, RX)),  # diaphragm
            _dofs(on(np.isclose(s, 1.0)), (UX, RY, RZ)),  # symmetry x = 25
            _dofs(on(np.isclose(t, 0.0)), (UY, RX, RZ)),  # symmetry y = 0
        ]
    )
    load = shell_traction_load(mesh, np.tile([0.0, 0.0, -90.0], (mesh.n_cells, 1)))
    point = int(on(np.isclose(s, 1.0) & np.isclose(t, 1.0))[0])
    return ShellProblem(
        name=f"scordelis-lo-{shape.value}-{n}x{n}",
        mesh=mesh,
        frames=frames,
        stiffness=stiffness,
        load=load,
        fixed_dofs=fixed,
        outputs={"uz_free_edge": (np.array([6 * point + UZ]), np.ones(1))},
        references={"uz_free_edge": -0.3024},
    )


def pinched_hemisphere(n: int, shape: CellShape = CellShape.TRIANGLE) -> ShellProblem:
    """Pinched hemisphere with an 18 deg hole, quarter model with n x n cells (MacNeal & Harder 1985).

    R = 10, t = 0.04, E = 6.825e7, nu = 0.3; latitude 0 (equator) to 72 deg, longitude 0 to 90 deg.
    Radial point loads of 1 (half of the full model's 2, the symmetry planes cut the loaded points):
    outward (+x) at A = (10, 0, 0), inward (-y) at B = (0, 10, 0). Symmetry on x = 0 and y = 0; uz held
    at one node of the hole (the loads have no z resultant). Output "ux_A", reference 0.094.
    """
    radius, top = 10.0, np.deg2rad(72.0)

    def mapping(s: FloatArray, t: FloatArray) -> FloatArray:
        longitude, latitude = 0.5 * np.pi * s, top * t
        return radius * np.column_stack(
            [np.cos(latitude) * np.cos(longitude), np.cos(latitude) * np.sin(longitude), np.sin(latitude)]
        )

    mesh, parameters = structured_mesh(n, n, mapping, shape)
    frames = element_frames(mesh, axis_hint=(0.0, 0.0, 1.0))
    stiffness = shell_laminate_stiffness(_isotropic(6.825e7, 0.3, 0.04), frames, AngleReference.CONTOUR)
    s, t = parameters[:, 0], parameters[:, 1]
    on = lambda mask: np.flatnonzero(mask)  # noqa: E731
    point_a = int(on(np.isclose(s, 0.0) & np.isclose(t, 0.0))[0])
    point_b = int(on(np.isclose(s, 1.0) & np.isclose(t, 0.0))[0])
    hole = int(on(np.isclose(s, 0.0) & np.isclose(t, 1.0))[0])
    fixed = np.concatenate(
        [
            _dofs(on(np.isclose(s, 0.0)), (UY, RX, RZ)),  # plane y = 0
            _dofs(on(np.isclose(s, 1.0)), (UX, RY, RZ)),  # plane x = 0
            np.array([6 * hole + UZ]),
        ]
    )
    load = np.zeros(mesh.n_dofs)
    load[6 * point_a + UX] = 1.0
    load[6 * point_b + UY] = -1.0
    return ShellProblem(
        name=f"pinched-hemisphere-{shape.value}-{n}x{n}",
        mesh=mesh,
        frames=frames,
        stiffness=stiffness,
        load=load,
        fixed_dofs=fixed,
        outputs={
            "ux_A": (np.array([6 * point_a + UX]), np.ones(1)),
            "uy_B": (np.array([6 * point_b + UY]), np.ones(1)),
        },
        references={"ux_A": 0.094, "uy_B": -0.094},
    )


def twisted_beam(n_length: int, n_width: int, shape: CellShape = CellShape.QUADRILATERAL) -> ShellProblem:
    """MacNeal & Harder's twisted beam (90 deg pretwist), clamped root, unit tip loads.

    Length 12 along x, width 1.1, thickness 0.32, E = 29e6, nu = 0.22. The width direction turns from y at
    the root to z at the tip. Two load cases in one problem would need two solves, so the problem holds
    the load along y; `twisted_beam_loads` gives both. Outputs "tip_uy" and "tip_uz" (consistent average
    over the tip nodes); references: 1.754e-3 (load along y, the root's width) and 5.424e-3 (load along z),
    OptiStruct OS-V:0700, MacNeal & Harder (1985). Euler-Bernoulli theory with the rotating section gives
    1.746e-3 and 5.426e-3 (shear deformation adds about 0.5 % to the first).
    """
    length, width, twist = 12.0, 1.1, 0.5 * np.pi

    def mapping(s: FloatArray, t: FloatArray) -> FloatArray:
        angle = twist * s
        across = width * (t - 0.5)
        return np.column_stack([length * s, across * np.cos(angle), across * np.sin(angle)])

    mesh, parameters = structured_mesh(n_length, n_width, mapping, shape)
    frames = element_frames(mesh, axis_hint=(1.0, 0.0, 0.0))
    stiffness = shell_laminate_stiffness(_isotropic(29e6, 0.22, 0.32), frames, AngleReference.CONTOUR)
    s, t = parameters[:, 0], parameters[:, 1]
    root = np.flatnonzero(np.isclose(s, 0.0))
    tip = np.flatnonzero(np.isclose(s, 1.0))
    order = np.argsort(t[tip])
    tip = tip[order]
    weights = np.full(len(tip), 1.0 / (len(tip) - 1))
    weights[[0, -1]] *= 0.5  # consistent lumping of a uniform edge load
    load = np.zeros(mesh.n_dofs)
    load[6 * tip + UY] = weights
    return ShellProblem(
        name=f"twisted-beam-{shape.value}-{n_length}x{n_width}",
        mesh=mesh,
        frames=frames,
        stiffness=stiffness,
        load=load,
        fixed_dofs=_dofs(root, tuple(range(6))),
        outputs={"tip_uy": (6 * tip + UY, weights), "tip_uz": (6 * tip + UZ, weights)},
        references={"tip_uy": 1.754e-3, "tip_uz": 5.424e-3},
    )


def twisted_beam_loads(problem: ShellProblem) -> dict[str, FloatArray]:
    """The two unit tip loads of a `twisted_beam` problem: "y" (along the root's width) and "z"."""
    dofs, weights = problem.outputs["tip_uy"]
    along_z = np.zeros_like(problem.load)
    along_z[dofs + (UZ - UY)] = weights
    return {"y": problem.load, "z": along_z}


def simply_supported_plate(
    n: int,
    laminate: Laminate,
    side: float,
    pressure: float,
    shape: CellShape = CellShape.TRIANGLE,
    angle_ply: bool = False,
) -> ShellProblem:
    """A square laminated plate, simply supported on all edges, under uniform pressure (full plate, n x n).

    The plate lies in the x-y plane (normal +z), laminate axis 1 = x (contour angles). The load pushes
    along +z (traction +q e3), so the output "uz_center" is positive. Supports (Reddy 2004, §6.2):
    SS-1 (cross-ply): w = 0, tangential in-plane displacement = 0 and rotation about the edge normal = 0;
    SS-2 (``angle_ply``): w = 0, normal in-plane displacement = 0 and rotation about the edge normal = 0.
    """
    if n % 2:
        raise InputError("mesh.divisions", f"expected an even number of cells per side (a center node), got {n}")

    def mapping(s: FloatArray, t: FloatArray) -> FloatArray:
        return np.column_stack([side * s, side * t, np.zeros_like(s)])

    mesh, parameters = structured_mesh(n, n, mapping, shape)
    frames = element_frames(mesh, axis_hint=(1.0, 0.0, 0.0))
    stiffness = shell_laminate_stiffness(laminate, frames, AngleReference.CONTOUR)
    s, t = parameters[:, 0], parameters[:, 1]
    x_edges = np.flatnonzero(np.isclose(s, 0.0) | np.isclose(s, 1.0))
    y_edges = np.flatnonzero(np.isclose(t, 0.0) | np.isclose(t, 1.0))
    if angle_ply:
        fixed = np.concatenate([_dofs(x_edges, (UX, UZ, RX)), _dofs(y_edges, (UY, UZ, RY))])
    else:
        fixed = np.concatenate([_dofs(x_edges, (UY, UZ, RX)), _dofs(y_edges, (UX, UZ, RY))])
    load = shell_traction_load(mesh, np.tile([0.0, 0.0, pressure], (mesh.n_cells, 1)))
    center = int(np.flatnonzero(np.isclose(s, 0.5) & np.isclose(t, 0.5))[0])
    return ShellProblem(
        name=f"ss-plate-{'ss2' if angle_ply else 'ss1'}-{shape.value}-{n}x{n}",
        mesh=mesh,
        frames=frames,
        stiffness=stiffness,
        load=load,
        fixed_dofs=fixed,
        outputs={"uz_center": (np.array([6 * center + UZ]), np.ones(1))},
    )


def clamped_strip(
    n_length: int,
    n_width: int,
    laminate: Laminate,
    length: float,
    width: float,
    force: float,
    shape: CellShape = CellShape.TRIANGLE,
) -> ShellProblem:
    """A cantilever strip along +y (the span; planform ply angles), clamped at y = 0, tip force along +z.

    The strip lies in the x-y plane with normal +z, x in [-width/2, width/2], so its cells have e1 = +y,
    e2 = -x, e3 = +z and the planform angles are the laminate-frame angles. The force is spread
    uniformly along the tip edge (consistent lumping). Outputs: "tip_uz" (mean of the tip nodes, m) and
    "tip_twist" (mean rotation about +y of the tip nodes, rad; right-handed about laminate axis 1).
    """

    def mapping(s: FloatArray, t: FloatArray) -> FloatArray:
        return np.column_stack([width * (0.5 - t), length * s, np.zeros_like(s)])

    mesh, parameters = structured_mesh(n_length, n_width, mapping, shape)
    frames = element_frames(mesh)
    stiffness = shell_laminate_stiffness(laminate, frames, AngleReference.PLANFORM)
    s = parameters[:, 0]
    root = np.flatnonzero(np.isclose(s, 0.0))
    tip = np.flatnonzero(np.isclose(s, 1.0))
    lumped = np.full(len(tip), 1.0 / (len(tip) - 1))
    lumped[np.argsort(parameters[tip, 1])[[0, -1]]] *= 0.5
    load = np.zeros(mesh.n_dofs)
    load[6 * tip + UZ] = force * lumped
    mean = np.full(len(tip), 1.0 / len(tip))
    return ShellProblem(
        name=f"clamped-strip-{shape.value}-{n_length}x{n_width}",
        mesh=mesh,
        frames=frames,
        stiffness=stiffness,
        load=load,
        fixed_dofs=_dofs(root, tuple(range(6))),
        outputs={"tip_uz": (6 * tip + UZ, mean), "tip_twist": (6 * tip + RY, mean)},
    )


@dataclass(frozen=True)
class FoilSkinMesh:
    """A structured shell mesh of a prismatic foil's skin (no caps).

    Attributes
    ----------
    mesh
        Cells with outward normals (counter-clockwise seen from outside).
    rings : (n_span + 1, n_contour)
        Node numbers of each span station's contour ring, root first.
    stations : (n_span + 1,)
        Span coordinate of each ring, m.
    ring_weights : (n_contour,)
        Tributary contour length of each ring node, m.
    """

    mesh: ShellMesh
    rings: IntArray
    stations: FloatArray
    ring_weights: FloatArray


def foil_skin_mesh(
    case: Case, n_per_side: int, n_span: int, shape: CellShape = CellShape.QUADRILATERAL
) -> FoilSkinMesh:
    """The skin of a case's (prismatic, untwisted) foil: contour points of `Case.profile` (cosine spaced,
    ``n_per_side`` panels per side) swept along the span in ``n_span`` uniform steps; triangles cut each
    quadrilateral along one diagonal.
    """
    if not case.foil.is_prismatic:
        raise InputError("geometry", "foil_skin_mesh builds prismatic foils only (no taper or twist)")
    profile = case.profile(0.0, n_per_side).points
    count = len(profile)
    stations = np.linspace(0.0, case.foil.span, n_span + 1)
    nodes = np.concatenate([case.foil.section_to_global(float(y), profile) for y in stations])
    i, j = (grid.ravel() for grid in np.meshgrid(np.arange(count), np.arange(n_span), indexing="ij"))
    here, ahead = j * count + i, j * count + (i + 1) % count
    # Contour counter-clockwise in (x, z): (span step) x (contour step) points outward.
    quads = np.column_stack([here, here + count, ahead + count, ahead])
    cells = quads if shape is CellShape.QUADRILATERAL else np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    segment = np.linalg.norm(np.roll(profile, -1, axis=0) - profile, axis=1)
    return FoilSkinMesh(
        mesh=ShellMesh(nodes, cells),
        rings=np.arange((n_span + 1) * count).reshape(n_span + 1, count),
        stations=stations,
        ring_weights=0.5 * (segment + np.roll(segment, 1)),
    )
