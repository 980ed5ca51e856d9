"""The 3D reference model: gmsh meshes, foam solid elements (scikit-fem), laminated shell skin, tie.

Depends on `hydrofoil` only (never on beam1d, bem or coupling). Heavy libraries (gmsh, scikit-fem,
meshio) are imported inside the functions that need them.

Typical use (factorize once, solve many load vectors)::

    model = build_foil_model(case, level=MeshLevel.MEDIUM)
    response = model.solve(model.load_vector(parse_load("tip-force:100@0.25")))
    station = model.station_motion(response)        # vertical displacement and twist (laser sheet)
    write_vtu("foil.vtu", model, response)

The coupling passes pressures per wetted face (``model.wetted_faces`` on ``model.wetted_points``)::

    f = model.pressure_load(pressure) + model.gravity_load(condition) + model.buoyancy_load(condition)
    u = model.solve(f).skin_displacements           # (n_skin, 3) at model.wetted_points

Example: docs/examples/tip_force_3d.py (the default foil under a tip force, beside the 1D beam).
"""

from fem3d.foam import CORE_MATERIAL_AXES, FoamSpace, core_stiffness, foam_body_force, foam_space, foam_stiffness
from fem3d.loads import (
    gravity_in_foil_frame,
    hydrostatic_pressure,
    rigid_distributed_load,
    surface_mass_load,
    surface_pressure_load,
)
from fem3d.mesh import (
    FoilMesh,
    FoilMeshEstimate,
    estimate_foil_mesh,
    foil_mesh,
    span_layer_positions,
    tetrahedron_volumes,
)
from fem3d.model import (
    DofLayout,
    FoilModel,
    FoilResponse,
    build_foil_model,
    estimate_foil_model,
    reference_condition,
)
from fem3d.output import ply_strains, skin_strains, write_vtu
from fem3d.settings import (
    Fem3dMeshSizes,
    Fem3dSettings,
    MeshLevel,
    RootClamp,
    SkinModel,
    SolidElement,
    read_fem3d_settings,
)
from fem3d.skin import SkinSurface, membrane_stiffness, skin_frames, skin_stiffness_matrices, skin_surface
from fem3d.station import SectionMotion, contour_weights, fit_section_motion
from fem3d.tie import SurfaceProjection, closest_points_on_triangles, project_on_surface
from foiltools.sparse_solvers import Factorization, available_solvers, factorize, resolved_solver

__all__ = [
    "CORE_MATERIAL_AXES",
    "DofLayout",
    "Factorization",
    "Fem3dMeshSizes",
    "Fem3dSettings",
    "FoamSpace",
    "FoilMesh",
    "FoilMeshEstimate",
    "FoilModel",
    "FoilResponse",
    "MeshLevel",
    "RootClamp",
    "SectionMotion",
    "SkinModel",
    "SkinSurface",
    "SolidElement",
    "SurfaceProjection",
    "available_solvers",
    "build_foil_model",
    "closest_points_on_triangles",
    "contour_weights",
    "core_stiffness",
    "estimate_foil_mesh",
    "estimate_foil_model",
    "factorize",
    "fit_section_motion",
    "foam_body_force",
    "foam_space",
    "foam_stiffness",
    "foil_mesh",
    "gravity_in_foil_frame",
    "hydrostatic_pressure",
    "membrane_stiffness",
    "ply_strains",
    "project_on_surface",
    "read_fem3d_settings",
    "reference_condition",
    "resolved_solver",
    "rigid_distributed_load",
    "skin_frames",
    "skin_stiffness_matrices",
    "skin_strains",
    "skin_surface",
    "span_layer_positions",
    "surface_mass_load",
    "surface_pressure_load",
    "tetrahedron_volumes",
    "write_vtu",
]
