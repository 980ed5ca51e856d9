"""The models of a case setup, built and prepared for coupling, and their coupled runs.

`prepared_structure` asks the model's family (`foilfsi.structural_models.family`) to build it (the beam
from its section analysis, the 3D foil meshed, assembled and factorized) and to prepare it for
coupling (the beam's panel cutting, the 3D foil's IDW and RBF transfers). Everything downstream sees a
`coupling.interfaces.HydrofoilStructure` and never asks which one it is.

`run_fsi` is `coupling.fsi.run_fsi` for a setup: it prepares the fluid and the structure unless they
are given, and adds their preparation times (``prepare_*``) to the result's. `alpha_sweep` repeats it
over angles of attack with the structure prepared once (the foil-frame fluid mesh does not depend on
the angle).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from coupling.fsi import FsiResult
from coupling.interfaces import HydrofoilStructure, StructuralModelKind
from coupling.loop import IterationRecord
from fem3d.settings import MeshLevel
from foilfsi.setup import CaseSetup
from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.flow import FlowCondition

__all__ = [
    "SweepResult",
    "alpha_sweep",
    "beam_model",
    "flow_problem",
    "foil_model",
    "prepared_fluid",
    "prepared_structure",
    "run_fsi",
]


def beam_model(setup: CaseSetup, **options: Any) -> Any:
    """The case's equivalent beam (`beam1d.beam_from_case` with the setup's beam and section-mesh settings)."""
    import beam1d

    return beam1d.beam_from_case(setup.case, setup.beam, setup.section_mesh, **options)


def foil_model(setup: CaseSetup, level: MeshLevel | None = None, **options: Any) -> Any:
    """The case's 3D model (`fem3d.build_foil_model` with the setup's ``[mesh.fem3d]`` settings)."""
    import fem3d

    return fem3d.build_foil_model(setup.case, settings=setup.fem3d, level=level, **options)


def flow_problem(setup: CaseSetup, condition: FlowCondition | None = None, **options: Any) -> Any:
    """The case's panel-method problem (`bem.problem_from_case` with the setup's panel settings)."""
    import bem

    return bem.problem_from_case(
        setup.case, condition, settings=setup.bem, free_surface_settings=setup.free_surface, **options
    )


def prepared_fluid(setup: CaseSetup, condition: FlowCondition, *, free_surface_influence: Any = None) -> Any:
    """The panel method of a setup at a condition, as a `coupling.adapters.panels.PanelMethodFluid`."""
    import bem
    from coupling.adapters.panels import PanelMethodFluid

    solver = bem.FlowSolver(flow_problem(setup, condition), free_surface_influence=free_surface_influence)
    return PanelMethodFluid(solver, setup.case.foil.chord)


def prepared_structure(
    setup: CaseSetup,
    kind: StructuralModelKind,
    fluid: Any,
    *,
    level: MeshLevel | None = None,
    k45_scale: float | None = None,
    built: Any = None,
) -> HydrofoilStructure:
    """Build the structural model of a setup (unless ``built`` is given) and prepare its transfers to ``fluid``.

    Parameters
    ----------
    setup
        The case and its settings.
    kind
        1D beam or 3D foil.
    fluid
        A `PanelMethodFluid` (its foil-frame vertices, panels and panel geometry are used).
    level
        3D mesh level (default ``setup.fem3d.level``).
    k45_scale
        1D bend-twist correction (default ``setup.beam.k45_scale``; a correction of the beam's section
        stiffness, which the 3D model ignores).
    built
        An already built `beam1d.BeamModel` or `fem3d.FoilModel` to reuse as it is (a beam keeps its
        K45 correction: no ``k45_scale`` then).

    Returns
    -------
    HydrofoilStructure
        Its ``time_s`` holds the build's stages (``build``, and the beam's ``section`` and ``clamp``; none
        when ``built`` was given) and the preparation's.
    """
    from foilfsi.structural_models import Built, family

    level = setup.fem3d.level if level is None else level
    if built is not None:
        if k45_scale is not None:
            raise InputError("k45_scale", "a built model keeps its own K45; give either built or k45_scale")
        model = Built(built)
    else:
        if k45_scale is not None:
            setup = setup.replaced(beam=dataclasses.replace(setup.beam, k45_scale=k45_scale))
        model = family(kind).build(setup, level)
    structure = family(kind).prepared(setup, model, fluid, level)
    # every prepared structure of coupling.adapters is a frozen dataclass with a time_s field
    return dataclasses.replace(cast(Any, structure), time_s={**model.time_s, **structure.time_s})


def run_fsi(
    setup: CaseSetup,
    kind: StructuralModelKind,
    condition: FlowCondition,
    *,
    level: MeshLevel | None = None,
    structure: HydrofoilStructure | None = None,
    fluid: Any = None,
    archimede: bool = True,
    on_iteration: Callable[[IterationRecord], None] | None = None,
) -> FsiResult:
    """Quasi-static FSI of a setup at one condition (`coupling.fsi.run_fsi`), preparing what is not given.

    Parameters
    ----------
    setup
        The case and its settings (``[coupling]`` for the loop).
    kind
        1D beam or 3D foil.
    condition
        Speed, angle of attack and depth.
    level
        3D mesh level (default ``setup.fem3d.level``).
    structure
        A structure prepared for the same fluid mesh (reused across conditions by `alpha_sweep`).
    fluid
        A prepared fluid model for ``condition`` (default: the setup's panel method).
    archimede
        Also solve the rigid foil on the buoyancy-deformed shape.
    on_iteration
        Called with each coupling iteration record.
    """
    from coupling import fsi

    if condition.speed <= 0.0:
        raise InputError("--speed", f"expected a flow speed > 0 m/s for a coupled run, got {condition.speed}")
    times: dict[str, float] = {}
    clock = time.perf_counter()
    fluid = prepared_fluid(setup, condition) if fluid is None else fluid
    times["prepare_fluid"] = time.perf_counter() - clock
    if structure is None:
        structure = prepared_structure(setup, kind, fluid, level=level)
        times.update({f"prepare_{key}": value for key, value in structure.time_s.items()})
    elif structure.kind is not kind:
        raise InputError("structure", f"prepared for the {structure.kind.value} model, not {kind.value}")
    result = fsi.run_fsi(setup.case, structure, fluid, setup.coupling, archimede=archimede, on_iteration=on_iteration)
    total = result.time_s["total"] + sum(times.values())
    return dataclasses.replace(result, time_s={**times, **result.time_s, "total": total})


@dataclass(frozen=True)
class SweepResult:
    """Coupled runs over angles of attack at one speed and depth.

    Attributes
    ----------
    model
        1D or 3D.
    k45_scale
        Bend-twist correction of the 1D model (1 for the 3D model).
    results
        One `FsiResult` per angle, in the order given.
    """

    model: StructuralModelKind
    k45_scale: float
    results: tuple[FsiResult, ...]

    @property
    def alphas_deg(self) -> FloatArray:
        """Angles of attack, deg."""
        return np.array([r.condition.alpha_deg for r in self.results])

    @property
    def relative_displacements(self) -> FloatArray:
        """Relative station vertical displacements, m."""
        return np.array([r.relative.vertical_displacement for r in self.results])

    @property
    def relative_twists_deg(self) -> FloatArray:
        """Relative station twists, deg."""
        return np.array([r.relative.twist_deg for r in self.results])

    @property
    def lift_coefficients(self) -> FloatArray:
        """C_L of each run."""
        return np.array([r.cl for r in self.results])

    def bend_twist_ratio(self) -> float:
        """Slope of relative twist over relative vertical displacement at the station, deg/m."""
        from hydrofoil.bend_twist import fit_bend_twist

        return fit_bend_twist(self.relative_displacements, self.relative_twists_deg).ratio_deg_per_m

    def zero_lift_angle_deg(self) -> float:
        """Angle of zero lift of the least-squares line C_L(alpha), deg."""
        slope, intercept = np.polyfit(self.alphas_deg, self.lift_coefficients, 1)
        return float(-intercept / slope)

    def as_dict(self) -> dict[str, Any]:
        """JSON record of the sweep."""
        return {
            "model": self.model.value,
            "k45_scale": self.k45_scale,
            "alphas_deg": self.alphas_deg.tolist(),
            "relative_vertical_displacement_m": self.relative_displacements.tolist(),
            "relative_twist_deg": self.relative_twists_deg.tolist(),
            "cl": self.lift_coefficients.tolist(),
            "bend_twist_ratio_deg_m": self.bend_twist_ratio() if len(self.results) > 1 else None,
            "zero_lift_angle_deg": self.zero_lift_angle_deg() if len(self.results) > 1 else None,
            "runs": [r.as_dict() for r in self.results],
        }


def alpha_sweep(
    setup: CaseSetup,
    kind: StructuralModelKind,
    alphas_deg: Sequence[float],
    *,
    speed: float | None = None,
    depth_ratio: float | None = None,
    level: MeshLevel | None = None,
    k45_scale: float | None = None,
    structure: HydrofoilStructure | None = None,
    archimede: bool = False,
) -> SweepResult:
    """Coupled runs over angles of attack, the structure prepared once (default: the paper's §4.3 sweep).

    Parameters
    ----------
    setup
        The case and its settings.
    kind
        1D or 3D.
    alphas_deg
        Angles of attack, deg.
    speed, depth_ratio
        Default: the case's validation speed and depth ratio.
    level
        3D mesh level.
    k45_scale
        1D bend-twist correction (default ``setup.beam.k45_scale``; the paper's corrected model: 0.74).
    structure
        A prepared structure to reuse (its K45 scale then applies).
    archimede
        Also compute the rigid buoyancy-shaped C_L at each angle.
    """
    if not alphas_deg:
        raise InputError("--alpha", "expected at least one angle of attack")
    case = setup.case
    conditions = case.conditions
    speed = conditions.validation_speed if speed is None else speed
    depth_ratio = conditions.validation_depth_ratio if depth_ratio is None else depth_ratio
    results = []
    for alpha in alphas_deg:
        condition = conditions.condition(case.foil.chord, speed, float(alpha), depth_ratio)
        fluid = prepared_fluid(setup, condition)
        if structure is None:
            structure = prepared_structure(setup, kind, fluid, level=level, k45_scale=k45_scale)
        results.append(run_fsi(setup, kind, condition, structure=structure, fluid=fluid, archimede=archimede))
    factor = float(structure.description.get("k45_scale", 1.0)) if structure is not None else 1.0
    return SweepResult(kind, factor if kind is StructuralModelKind.BEAM else 1.0, tuple(results))
