"""Patch tests and rigid-body modes of the shell elements Shell3 (OPT + DKT) and Shell4 (Allman-type + MITC4).

References
----------
R. H. MacNeal, R. L. Harder, "A proposed standard set of problems to test finite element accuracy",
Finite Elem. Anal. Des. 1 (1985) 3-20: the distorted 0.24 x 0.12 patch with interior nodes at
(0.04, 0.02), (0.18, 0.03), (0.16, 0.08), (0.08, 0.08), the membrane field u = 1e-3 (x + y/2),
v = 1e-3 (y + x/2) and the bending field w = 1e-3 (x^2 + xy + y^2)/2.
Pure-moment patch test of classical lamination theory: the foil laminate (taffeta 0 deg over UD -30 deg,
B != 0) under a uniform moment M11 = 1 N m/m with free supports must give the CLT strains
[eps0; kappa] = ABD^-1 [0, 0, 0, 1, 0, 0] exactly; it checks B, D16 and the sign conventions together.

Both elements pass the patch test exactly, so only round-off remains. A backward-stable solve of
K u = f has a relative error up to about cond(K) eps (Higham, "Accuracy and Stability of Numerical
Algorithms", 2nd ed., 2002, §7.1), with the condition number of the free block after Jacobi scaling
(which removes the units mixed in one system: rotations and translations, membrane and bending);
the tolerance is 100 cond(K) eps, the factor for the strain recovery and for the differences of
summation order between solver builds and thread counts (`round_off.solve_tolerance`). It ranges from
5e-13 (flat patch) to 3e-8 (rotated patch), far below the errors of a failed patch test (1e-3 and more). Errors are measured
on the strains at the laminate faces (eps0 + z kappa at z = +-t/2) relative to their largest value,
and on the nodal translations relative to the largest one, so that quantities of different units are
not mixed.
"""

from __future__ import annotations

import numpy as np
import pytest

from fem3d.shells import (
    ShellMesh,
    assemble_shell_stiffness,
    element_frames,
    recover_strains,
    shell_edge_load,
    shell_laminate_stiffness,
    solve_static,
)
from hydrofoil.case import load_case
from hydrofoil.laminates import Laminate, Ply, laminate_stiffness
from hydrofoil.materials import isotropic_material
from round_off import EPS, solve_tolerance

PATCH_NODES = np.array(
    [[0.0, 0.0], [0.24, 0.0], [0.24, 0.12], [0.0, 0.12], [0.04, 0.02], [0.18, 0.03], [0.16, 0.08], [0.08, 0.08]]
)
PATCH_QUADS = np.array([[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7], [4, 5, 6, 7]])
PATCH_TRIANGLES = np.concatenate([PATCH_QUADS[:, [0, 1, 2]], PATCH_QUADS[:, [0, 2, 3]]])
BOUNDARY = np.arange(4)


def foil_laminate() -> Laminate:
    return load_case("ifremer-naca0015").laminates["skin"]


def rotation(seed: int) -> np.ndarray:
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q if np.linalg.det(q) > 0 else -q


def patch_mesh(cells: np.ndarray, axes: np.ndarray) -> ShellMesh:
    """The patch in the plane of axes[:, 0], axes[:, 1] (columns of a rotation)."""
    return ShellMesh(PATCH_NODES @ axes[:, :2].T + np.array([0.3, -0.2, 0.5]), cells)


def exact_field(kind: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodal DOFs (8, 6) in the patch axes, membrane strains and curvatures of a linear-strain field."""
    x, y = PATCH_NODES[:, 0], PATCH_NODES[:, 1]
    dofs = np.zeros((8, 6))
    if kind == "membrane":
        dofs[:, 0] = 1e-3 * (x + y / 2)
        dofs[:, 1] = 1e-3 * (y + x / 2) + 2e-3 * x  # plus a rigid rotation 1e-3
        dofs[:, 5] = 0.5 * (1e-3 / 2 + 2e-3 - 1e-3 / 2)
        return dofs, np.array([1e-3, 1e-3, 3e-3]), np.zeros(3)
    a, b, c = 1e-3, 2e-3, -0.7e-3
    dofs[:, 2] = 0.5 * (a * x * x + b * x * y + c * y * y)
    dofs[:, 3] = b * x / 2 + c * y  # theta_x = w,y
    dofs[:, 4] = -(a * x + b * y / 2)  # theta_y = -w,x
    return dofs, np.zeros(3), np.array([-a, -c, -b])  # kappa = -[w,xx, w,yy, 2 w,xy]


def face_strains(membrane: np.ndarray, curvature: np.ndarray, thickness: float) -> np.ndarray:
    return np.stack([membrane + s * 0.5 * thickness * curvature for s in (1.0, -1.0)])


@pytest.mark.parametrize("cells", [PATCH_TRIANGLES, PATCH_QUADS], ids=["Shell3", "Shell4"])
@pytest.mark.parametrize("kind", ["membrane", "bending"])
@pytest.mark.parametrize("seed", [None, 3], ids=["flat-xy", "rotated"])
def test_macneal_harder_patch_displacement(cells: np.ndarray, kind: str, seed: int | None) -> None:
    """MacNeal & Harder (1985) patch: boundary DOFs of a constant-strain field give it exactly inside."""
    axes = np.eye(3) if seed is None else rotation(seed)
    mesh = patch_mesh(cells, axes)
    frames = element_frames(mesh, axis_hint=axes[:, 0])
    laminate = foil_laminate()
    matrix = assemble_shell_stiffness(mesh, shell_laminate_stiffness(laminate, frames), frames)
    local, membrane, curvature = exact_field(kind)
    exact = np.concatenate([local[:, :3] @ axes.T, local[:, 3:] @ axes.T], axis=1).ravel()
    fixed = (6 * BOUNDARY[:, None] + np.arange(6)).ravel()
    solution = solve_static(matrix, np.zeros(mesh.n_dofs), fixed, exact[fixed])
    translation = (np.arange(mesh.n_dofs) % 6) < 3
    error_u = np.abs(solution - exact)[translation].max() / np.abs(exact[translation]).max()
    strains = recover_strains(mesh, frames, solution)
    expected = face_strains(membrane, curvature, laminate.thickness)
    found = face_strains(strains.membrane, strains.curvature, laminate.thickness)
    error_strain = np.abs(found - expected[:, None, :]).max() / np.abs(expected).max()
    tolerance = solve_tolerance(matrix, fixed)
    assert error_u < tolerance
    assert error_strain < tolerance


@pytest.mark.parametrize("cells", [PATCH_TRIANGLES, PATCH_QUADS], ids=["Shell3", "Shell4"])
def test_pure_moment_patch_foil_laminate(cells: np.ndarray) -> None:
    """CLT: M11 = 1 N m/m on a free patch of the foil laminate gives ABD^-1 [0, 0, 0, 1, 0, 0].

    The patch lies in the global x-y plane with e1 = +y (the span), e2 = -x, e3 = +z, so the planform
    angles are the laminate-frame angles (-30 deg UD). Edge moments are lumped consistently: the normal
    rotation is linear along an edge in both elements, so an edge of length l gets M l / 2 at each end.
    """
    e1, e2 = np.array([0.0, 1.0, 0.0]), np.array([-1.0, 0.0, 0.0])
    axes = np.column_stack([e1, e2, np.cross(e1, e2)])
    mesh = patch_mesh(cells, axes)
    frames = element_frames(mesh)
    assert np.allclose(frames[:, 0], e1) and np.allclose(frames[:, 2], [0.0, 0.0, 1.0])
    laminate = foil_laminate()
    stiffness = shell_laminate_stiffness(laminate, frames)
    matrix = assemble_shell_stiffness(mesh, stiffness, frames)
    load = np.zeros(mesh.n_dofs)
    edge = 0.12  # edges at s1 = 0 (nodes 0, 3) and s1 = 0.24 (nodes 1, 2)
    for node, sign in ((0, -1.0), (3, -1.0), (1, 1.0), (2, 1.0)):
        load[6 * node + 3 : 6 * node + 6] += sign * 0.5 * edge * e2  # moment about e2 bends along e1
    # Statically determinate supports: node 0 all translations, node 1 two, node 3 one.
    fixed = [0, 1, 2, 6 * 1 + 0, 6 * 1 + 2, 6 * 3 + 2]
    solution = solve_static(matrix, load, fixed)
    strains = recover_strains(mesh, frames, solution)
    reference = laminate_stiffness(laminate)  # frame = planform for this patch
    expected = np.linalg.solve(reference.abd(), [0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    assert abs(expected[5]) > 0.5 * abs(expected[3])  # D16 matters: a real bend-twist check
    assert np.abs(reference.b).max() > 1.0  # B != 0 (N)
    found = face_strains(strains.membrane, strains.curvature, laminate.thickness)
    wanted = face_strains(expected[:3], expected[3:], laminate.thickness)
    assert np.abs(found - wanted[:, None, :]).max() / np.abs(wanted).max() < solve_tolerance(matrix, fixed)


@pytest.mark.parametrize("cells", [PATCH_TRIANGLES, PATCH_QUADS], ids=["Shell3", "Shell4"])
def test_membrane_force_patch_foil_laminate(cells: np.ndarray) -> None:
    """Uniform resultants N = (N11, N22, N12) = (1, -0.5, 0.3) kN/m on the edges of a free patch of the foil
    laminate give [eps0; kappa] = ABD^-1 [N; 0] exactly (the laminate bends too: B != 0).

    The edge loads come from `shell_edge_load`, which adds the drilling moments of the Allman-type edge
    field (without them the membrane force patch test fails).
    """
    e1, e2 = np.array([0.0, 1.0, 0.0]), np.array([-1.0, 0.0, 0.0])
    axes = np.column_stack([e1, e2, np.cross(e1, e2)])
    mesh = patch_mesh(cells, axes)
    frames = element_frames(mesh)
    laminate = foil_laminate()
    matrix = assemble_shell_stiffness(mesh, shell_laminate_stiffness(laminate, frames), frames)
    resultants = np.array([1000.0, -500.0, 300.0])
    tensor = np.array([[resultants[0], resultants[2]], [resultants[2], resultants[1]]])
    load = np.zeros(mesh.n_dofs)
    for i, j in ((0, 1), (1, 2), (2, 3), (3, 0)):
        along = PATCH_NODES[j] - PATCH_NODES[i]
        outward = np.array([along[1], -along[0]]) / np.linalg.norm(along)
        traction = tensor @ outward  # in patch axes
        load += shell_edge_load(mesh, [[i, j]], traction[0] * e1 + traction[1] * e2)
    fixed = [0, 1, 2, 6 * 1 + 0, 6 * 1 + 2, 6 * 3 + 2]
    solution = solve_static(matrix, load, fixed)
    strains = recover_strains(mesh, frames, solution)
    expected = np.linalg.solve(laminate_stiffness(laminate).abd(), np.concatenate([resultants, np.zeros(3)]))
    found = face_strains(strains.membrane, strains.curvature, laminate.thickness)
    wanted = face_strains(expected[:3], expected[3:], laminate.thickness)
    assert np.abs(found - wanted[:, None, :]).max() / np.abs(wanted).max() < solve_tolerance(matrix, fixed)


def rigid_body_modes(nodes: np.ndarray) -> np.ndarray:
    """The six rigid-body motions (6, 6 n) in global axes."""
    modes = np.zeros((6, len(nodes), 6))
    for axis in range(3):
        modes[axis, :, axis] = 1.0
        rotation_vector = np.eye(3)[axis]
        modes[3 + axis, :, :3] = np.cross(rotation_vector, nodes)
        modes[3 + axis, :, 3 + axis] = 1.0
    return modes.reshape(6, -1)


@pytest.mark.parametrize(
    "cells,nodes",
    [
        ([[0, 1, 2]], [[0.0, 0.0, 0.0], [1.2, 0.1, 0.0], [0.3, 0.9, 0.0]]),
        ([[0, 1, 2, 3]], [[0.0, 0.0, 0.0], [1.2, 0.1, 0.0], [1.1, 0.9, 0.0], [0.1, 1.0, 0.0]]),
        ([[0, 1, 2, 3]], [[0.0, 0.0, 0.0], [1.2, 0.1, 0.06], [1.1, 0.9, 0.0], [0.1, 1.0, 0.06]]),
        (PATCH_TRIANGLES, np.column_stack([PATCH_NODES, 0.02 * PATCH_NODES[:, 0] ** 2])),
        (PATCH_TRIANGLES, np.column_stack([PATCH_NODES, np.zeros(8)])),
        (PATCH_QUADS, np.column_stack([PATCH_NODES, np.zeros(8)])),
    ],
    ids=["Shell3", "Shell4", "Shell4-warped", "Shell3-patch-curved", "Shell3-patch-flat", "Shell4-patch-flat"],
)
def test_rigid_body_modes_six_zero_eigenvalues(cells: list, nodes: list) -> None:
    """A free element (or patch) has exactly six zero eigenvalues, and they are the rigid-body motions.

    The flat patches are where a CST + DKT shell would be singular (no stiffness about the normal at nodes
    whose cells are coplanar): the true drilling rotations of OPT and of the Allman-type quadrilateral
    make them regular.

    Isotropic steel plate, t = 10 mm, rotated arbitrarily in space. Round-off: an entry of the matrix
    is a sum of a few tens of products, so symmetry and K r = 0 hold to 64 eps of the terms (measured
    0 and 1.5 eps); a computed eigenvalue errs by a small multiple of n eps max|lambda| (Weyl's theorem
    with the backward error of the symmetric eigensolver; Golub & Van Loan, "Matrix Computations", 4th
    ed., 2013, §8.1), so zero means below 100 n eps max|lambda| (measured 0.03 n eps), and the seventh
    must lie 1000 times above it (measured 3e-8 of the largest: no spurious drilling mode).
    """
    axes = rotation(7)
    points = np.asarray(nodes, dtype=float) @ axes.T
    mesh = ShellMesh(points, np.asarray(cells))
    frames = element_frames(mesh)
    steel = isotropic_material("steel", 200e9, 0.3, 7800.0)
    stiffness = laminate_stiffness(Laminate((Ply(steel, 0.01, 0.0),)))
    matrix = assemble_shell_stiffness(mesh, stiffness, frames).toarray()
    assert np.abs(matrix - matrix.T).max() <= 64 * EPS * np.abs(matrix).max()
    eigenvalues = np.linalg.eigvalsh(matrix)
    zero = 100 * len(eigenvalues) * EPS * np.abs(eigenvalues).max()
    assert np.sum(np.abs(eigenvalues) < zero) == 6
    assert eigenvalues[6] > 1e3 * zero
    modes = rigid_body_modes(points)
    assert np.abs(matrix @ modes.T).max() <= 64 * EPS * (np.abs(matrix) @ np.abs(modes.T)).max()
