"""Flat laminated shell elements with 6 DOF per node, batched over cells.

- `Shell3`: 3-node triangle, OPT membrane with true drilling rotations + DKT bending (Kirchhoff).
- `Shell4`: 4-node quadrilateral, Allman-type membrane with drilling + MITC4 bending and transverse
  shear, rigid-link warping correction.

The element family is chosen by the mesh: (m, 3) cells are Shell3, (m, 4) cells Shell4. Global DOFs are
``6 * node + [ux, uy, uz, rx, ry, rz]``. The laminate of a cell is stacked along its normal e3 (the
right-hand rule of its node order), outer ply first; ply angles follow the planform or contour rule
(`shell_laminate_stiffness`).

Example
-------
>>> frames = element_frames(mesh)                                   # doctest: +SKIP
>>> stiffness = shell_laminate_stiffness(laminate, frames)          # doctest: +SKIP
>>> matrix = assemble_shell_stiffness(mesh, stiffness, frames)      # doctest: +SKIP
>>> load = shell_pressure_load(mesh, pressure)                      # doctest: +SKIP
>>> u = solve_static(matrix, load, fixed_dofs)                      # doctest: +SKIP
>>> strains = recover_strains(mesh, frames, u)                      # doctest: +SKIP
"""

from fem3d.shells.assembly import (
    DEFAULT_DRILLING,
    DrillingStiffness,
    assemble_shell_stiffness,
    shell_edge_load,
    shell_gravity_load,
    shell_pressure_load,
    shell_traction_load,
)
from fem3d.shells.constraints import RigidLink, rigid_link
from fem3d.shells.laminate import PlyStresses, ply_stresses, shell_laminate_stiffness, shell_ply_angles
from fem3d.shells.mesh import (
    DOFS_PER_NODE,
    ShellMesh,
    ShellMeshFile,
    cell_normals,
    element_frames,
    read_shell_mesh,
)
from fem3d.shells.recovery import RigidMotion, ShellStrains, local_displacements, recover_strains, rigid_motion_fit
from fem3d.shells.solve import solve_static

__all__ = [
    "DEFAULT_DRILLING",
    "DOFS_PER_NODE",
    "DrillingStiffness",
    "PlyStresses",
    "RigidLink",
    "RigidMotion",
    "ShellMesh",
    "ShellMeshFile",
    "ShellStrains",
    "assemble_shell_stiffness",
    "cell_normals",
    "element_frames",
    "local_displacements",
    "ply_stresses",
    "read_shell_mesh",
    "recover_strains",
    "rigid_link",
    "rigid_motion_fit",
    "shell_edge_load",
    "shell_gravity_load",
    "shell_laminate_stiffness",
    "shell_ply_angles",
    "shell_pressure_load",
    "shell_traction_load",
    "solve_static",
]
