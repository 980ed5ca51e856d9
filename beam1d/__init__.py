"""The 1D equivalent beam: cross-section analysis and Timoshenko beam finite elements.

Depends on `hydrofoil` only (never on fem3d, bem or coupling).

Beam workflow (seed paper §3.3, §3.4.2)::

    model = beam_from_case(case)                       # or straight_beam / beam_model with SectionProperties
    loads = named_loads(model, case, parse_load("reference"))
    loads = loads + projected_point_forces(model, points, forces)   # Eq. 7-11
    solution = solve(model, loads, BeamSettings())     # or solve_linear / solve_nonlinear
    station = station_motion(solution, case.station_y, point)
    moved = displaced_points(solution, surface_points)

Example: docs/examples/cantilever_beam.py (a Timoshenko cantilever, linear and geometrically exact).
"""

from beam1d.bend_twist import BendTwistRatio, bend_twist_ratio
from beam1d.elements import linear_stiffness
from beam1d.from_case import beam_from_case, scaled_bend_twist
from beam1d.loads import (
    BeamLoads,
    linked_point_forces,
    named_loads,
    nodal_loads,
    project_onto_reference_line,
    projected_point_forces,
    weight_and_buoyancy,
)
from beam1d.model import DOFS_PER_NODE, BeamModel, beam_model, section_frames, straight_beam
from beam1d.output import foil_surface_grid, write_vtu
from beam1d.reconstruction import BeamStationMotion, displaced_points, station_motion, tip_motion
from beam1d.settings import BeamClamp, BeamSettings, SectionMeshSettings, read_beam_settings, read_section_mesh_settings
from beam1d.solver import BeamSolution, Kinematics, Predictor, solve, solve_linear, solve_nonlinear

__all__ = [
    "DOFS_PER_NODE",
    "BeamClamp",
    "BeamLoads",
    "BeamModel",
    "BeamSettings",
    "BeamSolution",
    "BeamStationMotion",
    "BendTwistRatio",
    "Kinematics",
    "Predictor",
    "SectionMeshSettings",
    "beam_from_case",
    "beam_model",
    "bend_twist_ratio",
    "displaced_points",
    "foil_surface_grid",
    "linear_stiffness",
    "linked_point_forces",
    "named_loads",
    "nodal_loads",
    "project_onto_reference_line",
    "projected_point_forces",
    "read_beam_settings",
    "read_section_mesh_settings",
    "scaled_bend_twist",
    "section_frames",
    "solve",
    "solve_linear",
    "solve_nonlinear",
    "station_motion",
    "straight_beam",
    "tip_motion",
    "weight_and_buoyancy",
    "write_vtu",
]
