"""Steady potential-flow panel method with a Kutta wake and a linearised free surface.

Layers (as capytaine): `bem.mesh` (panel meshes: foil, wake, free-surface grid, test bodies) ->
`bem.problem` (`FlowProblem`: inputs only) -> `bem.kernels` / `bem.kernels_numba` (influence of
source and doublet quadrilaterals) -> `bem.assembly` (the system's rows and columns), `bem.kutta`
(the Kutta condition) and `bem.krylov` (LU, flexible GMRES) -> `bem.solver` (`FlowSolver`: the cache
and the orchestration of cold solves and re-solves after deformation) -> `bem.results` (`FlowResult`:
pressures, forces, elevation) and `bem.output` (VTU).

Typical use::

    from bem import problem_from_case, prepare
    problem = problem_from_case(case, condition)      # foil panels in the flow frame, wake, free surface
    solver = prepare(problem)                         # holds the factorization cache
    result = solver.solve()                           # cold solve
    result = solver.solve(deformed_flow_vertices)     # FSI iteration: re-uses the LU as preconditioner

Depends on `hydrofoil` only (never on beam1d, fem3d or coupling).
Example: docs/examples/sphere_panel_method.py (a sphere in a uniform stream against potential flow).
"""

from bem.gradient import SurfaceGradient, surface_gradient
from bem.kernels import PanelGeometry
from bem.mesh import (
    FreeSurfaceGrid,
    PanelMesh,
    ResolutionWarning,
    TrailingEdge,
    check_wave_resolution,
    foil_panel_mesh,
    free_surface_grid,
    spanwise_stations,
    sphere_mesh,
    spheroid_mesh,
    wake_mesh,
)
from bem.output import write_vtu
from bem.problem import FlowProblem, bent_and_twisted_vertices, default_condition, problem_from_case
from bem.results import FlowResult, SolveInfo
from bem.settings import (
    BemSettings,
    FactorizationPrecision,
    FreeSurfaceModel,
    FreeSurfaceSettings,
    KernelBackend,
    KuttaCondition,
    read_bem_settings,
    read_free_surface_settings,
)
from bem.solver import (
    FlowSolver,
    FreeSurfaceInfluence,
    estimate_flow_problem,
    free_surface_influence,
    prepare,
    solve,
)

__all__ = [
    "BemSettings",
    "FactorizationPrecision",
    "FlowProblem",
    "FlowResult",
    "FlowSolver",
    "FreeSurfaceGrid",
    "FreeSurfaceInfluence",
    "FreeSurfaceModel",
    "FreeSurfaceSettings",
    "KernelBackend",
    "KuttaCondition",
    "PanelGeometry",
    "PanelMesh",
    "ResolutionWarning",
    "SolveInfo",
    "SurfaceGradient",
    "TrailingEdge",
    "bent_and_twisted_vertices",
    "check_wave_resolution",
    "default_condition",
    "estimate_flow_problem",
    "foil_panel_mesh",
    "free_surface_grid",
    "free_surface_influence",
    "prepare",
    "problem_from_case",
    "read_bem_settings",
    "read_free_surface_settings",
    "solve",
    "spanwise_stations",
    "sphere_mesh",
    "spheroid_mesh",
    "surface_gradient",
    "wake_mesh",
    "write_vtu",
]
