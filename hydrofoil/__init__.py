"""The physical hydrofoil: geometry, materials, laminates, water, flow conditions and case files.

This package depends on numpy, scipy and the bottom layer `foiltools` only; every solver package builds
on it. It knows no solver: each solver package owns its settings. The errors of `foiltools.errors`
are re-exported here for convenience.
"""

from foiltools.errors import ConvergenceError, FoilfsiError, InputError
from hydrofoil.bend_twist import BendTwistFit, fit_bend_twist
from hydrofoil.case import (
    DEFAULT_CASE,
    Case,
    ConditionMatrix,
    Skin,
    SkinRegion,
    Surface,
    case_document,
    embedded_case_names,
    load_case,
    parse_case,
)
from hydrofoil.flow import FlowCondition, Water
from hydrofoil.geometry import Foil, NacaProfile, Profile, naca_profile, polygon_properties
from hydrofoil.laminates import (
    AngleReference,
    Laminate,
    LaminateStiffness,
    Ply,
    laminate_stiffness,
    local_ply_angles,
    planform_fibre_direction,
    transformed_reduced_stiffness,
    transformed_shear_stiffness,
)
from hydrofoil.loads import LoadCase, LoadKind, parse_load
from hydrofoil.materials import (
    OrthotropicMaterial,
    bond_matrix,
    isotropic_material,
    rotated_stiffness,
    transversely_isotropic_material,
)
from hydrofoil.motion import StationMotion
from hydrofoil.properties import SectionSummary, net_upward_force, section_summary

__all__ = [
    "DEFAULT_CASE",
    "AngleReference",
    "BendTwistFit",
    "Case",
    "ConditionMatrix",
    "ConvergenceError",
    "FlowCondition",
    "Foil",
    "FoilfsiError",
    "InputError",
    "Laminate",
    "LaminateStiffness",
    "LoadCase",
    "LoadKind",
    "NacaProfile",
    "OrthotropicMaterial",
    "Ply",
    "Profile",
    "SectionSummary",
    "Skin",
    "SkinRegion",
    "StationMotion",
    "Surface",
    "Water",
    "bond_matrix",
    "case_document",
    "embedded_case_names",
    "fit_bend_twist",
    "isotropic_material",
    "laminate_stiffness",
    "load_case",
    "local_ply_angles",
    "naca_profile",
    "net_upward_force",
    "parse_case",
    "parse_load",
    "planform_fibre_direction",
    "polygon_properties",
    "rotated_stiffness",
    "section_summary",
    "transformed_reduced_stiffness",
    "transformed_shear_stiffness",
    "transversely_isotropic_material",
]
