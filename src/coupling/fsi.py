"""Quasi-static FSI of a case with either structural model, reported as the experiment reports it.

For one flow condition (seed paper §3.4 and §4.1):

1. **Reference state**: the structure under its weight and buoyancy alone (no flow) at the condition's
   angle and depth. "A value of displacement relative to the reference configuration (where the foil
   is only subjected to its buoyancy) is obtained by subtracting the displacement computed with flow
   velocity with the displacement computed without flow velocity." (§4.1)
2. **Archimede shaped**: one rigid BEM solve on the buoyancy-deformed shape (§4.3, Figure 18): the lift
   the foil would have if the flow did not deform it further.
3. **Coupled solve** (`coupling.loop.couple`): initial BEM on the undeformed foil, then structure,
   deformation, BEM, ... with weight and buoyancy present in every structural solve.
4. **Outputs**: station (1.19 m) vertical displacement and twist, absolute and relative to the reference
   state; tip motion; C_L; forces; iterations; timings; settings.

`alpha_sweep` repeats this over angles of attack with the structure prepared once (the foil-frame fluid
mesh does not depend on the angle), and `bend_twist_ratio` is the slope of the relative twist over the
relative vertical displacement at the station (deg/m, paper Table 4).
"""

from __future__ import annotations

import dataclasses
import enum
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from coupling.interfaces import FloatArray, FluidLoads, StationResponse
from coupling.loop import CouplingResult, IterationRecord, couple
from hydrofoil.case import Case
from hydrofoil.errors import InputError
from hydrofoil.flow import FlowCondition
from hydrofoil.settings import CouplingSettings, MeshLevel, RbfKernelKind

__all__ = [
    "PAPER_BEND_TWIST_CORRECTION",
    "FsiResult",
    "PreparedStructure",
    "StructureKind",
    "SweepResult",
    "alpha_sweep",
    "bend_twist_ratio",
    "loads_at_rest",
    "prepare_fluid",
    "prepare_structure",
    "run_fsi",
    "transfer_strategies",
]

PAPER_BEND_TWIST_CORRECTION = 0.74  # seed paper §4.3: K45 x 0.74 brings the 1D model onto the measurements


class StructureKind(enum.Enum):
    """The structural model of a coupled run."""

    BEAM = "1d"
    FOIL3D = "3d"


def transfer_strategies(settings: CouplingSettings) -> tuple[Any, Any]:
    """The IDW and RBF strategy objects described by the ``[coupling]`` settings."""
    from coupling.transfer.idw import InverseDistanceWeighting
    from coupling.transfer.rbf import RadialBasisTransfer, ThinPlateSpline, WendlandC2

    idw = InverseDistanceWeighting(neighbours=settings.idw_neighbours, power=settings.idw_power)
    kernel = (
        ThinPlateSpline()
        if settings.rbf_kernel is RbfKernelKind.THIN_PLATE_SPLINE
        else WendlandC2(settings.rbf_support_radius)
    )
    rbf = RadialBasisTransfer(kernel, neighbours=settings.rbf_neighbours or None)
    return idw, rbf


def prepare_fluid(case: Case, condition: FlowCondition) -> Any:
    """The panel method of a case at a condition, as a `coupling.adapters.panels.PanelMethodFluid`."""
    import bem
    from coupling.adapters.panels import PanelMethodFluid

    problem = bem.problem_from_case(case, condition)
    return PanelMethodFluid(bem.FlowSolver(problem), case.foil.chord)


@dataclass(frozen=True)
class PreparedStructure:
    """A structural model with its transfers to the (foil-frame) fluid mesh, without static loads.

    Attributes
    ----------
    kind
        1D beam or 3D foil.
    adapter
        `BeamStructure` or `Foil3dStructure` (static loads unset).
    fluid_vertices : (n_vertices, 3)
        The foil-frame fluid vertices the transfers were prepared for, m.
    description
        Sizes and settings recorded into results.
    time_s
        Preparation times (section analysis, meshing, factorisation, transfers), s.
    """

    kind: StructureKind
    adapter: Any
    fluid_vertices: FloatArray
    description: Mapping[str, Any] = field(default_factory=dict)
    time_s: Mapping[str, float] = field(default_factory=dict)

    def with_static_loads(self, case: Case, condition: FlowCondition) -> Any:
        """The adapter with the weight and buoyancy of ``condition`` (angle and depth; speed unused)."""
        gravity = condition.vectors_to_foil_frame(np.array([[0.0, 0.0, -case.water.gravity]]))[0]
        if self.kind is StructureKind.BEAM:
            import beam1d

            static = beam1d.weight_and_buoyancy(self.adapter.model, gravity, case.water.density)
            return dataclasses.replace(self.adapter, static_loads=static)
        model = self.adapter.model
        static = model.gravity_load(condition) + model.buoyancy_load(condition)
        return dataclasses.replace(self.adapter, static_load=static)


def prepare_structure(
    case: Case,
    kind: StructureKind,
    fluid: Any,
    *,
    level: MeshLevel | None = None,
    k45_scale: float | None = None,
    beam_model: Any = None,
    foil_model: Any = None,
) -> PreparedStructure:
    """Build the structural model of a case and prepare its transfers to ``fluid``'s mesh.

    Parameters
    ----------
    case
        The case (``[beam]``, ``[mesh.fem3d]`` and ``[coupling]`` settings).
    kind
        1D beam or 3D foil.
    fluid
        A `PanelMethodFluid` (its foil-frame vertices, panels and panel geometry are used).
    level
        3D mesh level (default ``case.fem3d.level``).
    k45_scale
        1D bend-twist correction (default ``case.beam.k45_scale``).
    beam_model, foil_model
        Already built models to reuse as they are (the beam1d `BeamModel`, whose K45 correction is
        kept, or the fem3d `FoilModel`).
    """
    settings = case.coupling
    times: dict[str, float] = {}
    description: dict[str, Any] = {"model": kind.value, "n_fluid_panels": len(fluid.faces)}
    if kind is StructureKind.BEAM:
        import beam1d
        from coupling.adapters.beam import BeamStructure
        from coupling.transfer.forces import FaceForces, SubfaceForces

        start = time.perf_counter()
        if beam_model is None:
            factor = case.beam.k45_scale if k45_scale is None else k45_scale
            model = beam1d.beam_from_case(case, k45_scale=factor)
        else:
            model = beam_model
            factor = float(model.info.get("k45_scale", case.beam.k45_scale))
            if k45_scale is not None and k45_scale != factor:
                raise InputError("k45_scale", f"the given beam has K45 x {factor:g}; build a new one for {k45_scale:g}")
        times["beam"] = time.perf_counter() - start
        start = time.perf_counter()
        if settings.cut_panels:
            tangents = model.tangents
            normals = np.vstack([tangents[:1], 0.5 * (tangents[:-1] + tangents[1:]), tangents[-1:]])
            forces: Any = SubfaceForces.from_mesh(fluid.reference_vertices, fluid.faces, model.nodes, normals)
            description["n_subfaces"] = forces.subdivision.n_subfaces
        else:
            forces = FaceForces(fluid.reference_centers)
        times["transfer"] = time.perf_counter() - start
        chord = float(case.foil.chord)
        adapter: Any = BeamStructure(model, forces, case.beam, None, np.array([0.5 * chord, 0.0]))
        description.update(
            n_beam_elements=model.n_elements,
            k45_scale=factor,
            nonlinear=case.beam.nonlinear,
            cut_panels=settings.cut_panels,
        )
    elif kind is StructureKind.FOIL3D:
        import fem3d
        from coupling.adapters.foil3d import Foil3dStructure

        start = time.perf_counter()
        model = foil_model if foil_model is not None else fem3d.build_foil_model(case, level=level)
        times["fem3d"] = time.perf_counter() - start
        times.update({f"fem3d_{key}": value for key, value in model.times.items()})
        start = time.perf_counter()
        idw, rbf = transfer_strategies(settings)
        adapter = Foil3dStructure.prepare(
            model, fluid.reference_vertices, fluid.reference_centers, fluid.reference_area_vectors, idw=idw, rbf=rbf
        )
        times["transfer"] = time.perf_counter() - start
        description.update(
            n_dofs=int(model.n_dofs),
            n_skin_points=len(model.wetted_points),
            level=(level or case.fem3d.level).value,
            idw={"neighbours": idw.neighbours, "power": idw.power},
            rbf={"kernel": settings.rbf_kernel.value, "neighbours": rbf.neighbours},
        )
    else:  # pragma: no cover - closed enum
        raise InputError("model", f"unknown structural model {kind!r}")
    return PreparedStructure(kind, adapter, np.array(fluid.reference_vertices), description, times)


@dataclass(frozen=True)
class FsiResult:
    """A converged quasi-static FSI solution at one condition.

    Attributes
    ----------
    model
        1D or 3D.
    condition
        Speed, angle of attack and depth.
    iterations
        Coupling iterations.
    station, reference_station
        Station response with flow (absolute: flow, weight and buoyancy) and in the no-flow reference
        state.
    tip_displacement, reference_tip_displacement : (3,)
        Tip (mid-chord) displacement with flow and in the reference state, foil frame, m.
    tip_twist_deg, reference_tip_twist_deg
        Tip twist with flow and in the reference state, deg, nose-up positive.
    cl
        Lift coefficient of the last fluid solve.
    initial_cl
        Lift coefficient on the undeformed foil (first fluid solve).
    archimede_cl
        Lift coefficient of the rigid foil with the buoyancy-deformed shape (None when not computed).
    force : (3,)
        Hydrodynamic force in the flow frame [drag, side, lift], N.
    dominant_eigenvalue
        Estimated dominant eigenvalue of the coupled fixed-point map (< 1: statically stable).
    history
        One record per iteration (plain dicts).
    time_s
        Wall times, s.
    settings
        Coupling settings and model sizes.
    loads
        The last fluid loads (foil frame; not part of `as_dict`).
    """

    model: StructureKind
    condition: FlowCondition
    iterations: int
    station: StationResponse
    reference_station: StationResponse
    tip_displacement: FloatArray
    reference_tip_displacement: FloatArray
    tip_twist_deg: float
    reference_tip_twist_deg: float
    cl: float
    initial_cl: float
    archimede_cl: float | None
    force: FloatArray
    dominant_eigenvalue: float | None
    history: tuple[Mapping[str, Any], ...]
    time_s: Mapping[str, float]
    settings: Mapping[str, Any]
    loads: FluidLoads | None = field(default=None, repr=False, compare=False)

    @property
    def converged(self) -> bool:
        """Always True (a run that does not converge raises)."""
        return True

    @property
    def relative(self) -> StationResponse:
        """Station response relative to the reference state (what the laser sheet measures)."""
        return self.station.relative_to(self.reference_station)

    @property
    def divergence_speed_estimate(self) -> float | None:
        """U / sqrt(dominant eigenvalue), m/s: the static divergence speed of the linearised coupled model.

        The eigenvalue of a model linear in the dynamic pressure grows as q = rho U^2 / 2 and reaches 1
        at divergence. With the free surface the BEM also depends on the Froude number, so this is the
        divergence speed at the current Froude number's wave pattern, an estimate.
        """
        eigenvalue = self.dominant_eigenvalue
        if eigenvalue is None or eigenvalue <= 0.0:
            return None
        return float(self.condition.speed / np.sqrt(eigenvalue))

    @property
    def relative_tip_displacement(self) -> FloatArray:
        """Tip displacement relative to the reference state, m."""
        return self.tip_displacement - self.reference_tip_displacement

    def as_dict(self) -> dict[str, Any]:
        """The ``fsi`` JSON record of docs/cli.md, plus extras."""

        def station(response: StationResponse) -> dict[str, float]:
            return {
                "y_m": response.y,
                "vertical_displacement_m": response.vertical_displacement,
                "twist_deg": response.twist_deg,
            }

        return {
            "model": self.model.value,
            "converged": True,
            "iterations": self.iterations,
            "history": [dict(record) for record in self.history],
            "relative": {
                "station": station(self.relative),
                "tip": {
                    "displacement_m": self.relative_tip_displacement.tolist(),
                    "twist_deg": self.tip_twist_deg - self.reference_tip_twist_deg,
                },
            },
            "absolute": {
                "station": station(self.station),
                "tip": {"displacement_m": self.tip_displacement.tolist(), "twist_deg": self.tip_twist_deg},
            },
            "reference": {
                "station": station(self.reference_station),
                "tip": {
                    "displacement_m": self.reference_tip_displacement.tolist(),
                    "twist_deg": self.reference_tip_twist_deg,
                },
            },
            "cl": self.cl,
            "initial_cl": self.initial_cl,
            "archimede_cl": self.archimede_cl,
            "force_n": self.force.tolist(),
            "condition": {
                "speed_m_s": self.condition.speed,
                "alpha_deg": self.condition.alpha_deg,
                "depth_m": self.condition.depth,
            },
            "dominant_eigenvalue": self.dominant_eigenvalue,
            "divergence_speed_estimate_m_s": self.divergence_speed_estimate,
            "time_s": dict(self.time_s),
            "settings": dict(self.settings),
        }


def loads_at_rest(fluid: Any) -> FluidLoads:
    """Zero fluid loads on the undeformed mesh of ``fluid``: the no-flow reference solve's input."""
    vertices = fluid.reference_vertices
    centers = fluid.reference_centers
    return FluidLoads(
        vertices=vertices,
        centers=centers,
        area_vectors=fluid.reference_area_vectors,
        forces=np.zeros_like(centers),
        total_force=np.zeros(3),
        lift_coefficient=0.0,
        pressure=np.zeros(len(centers)),
    )


def _settings_record(settings: CouplingSettings) -> dict[str, Any]:
    return {key: getattr(value, "value", value) for key, value in dataclasses.asdict(settings).items()}


def run_fsi(
    case: Case,
    kind: StructureKind,
    condition: FlowCondition,
    *,
    level: MeshLevel | None = None,
    structure: PreparedStructure | None = None,
    fluid: Any = None,
    archimede: bool = True,
    settings: CouplingSettings | None = None,
    on_iteration: Callable[[IterationRecord], None] | None = None,
) -> FsiResult:
    """Quasi-static FSI of a case at one condition (reference state, Archimede shape, coupled solve).

    Parameters
    ----------
    case
        The case.
    kind
        1D beam or 3D foil.
    condition
        Speed, angle of attack and depth.
    level
        3D mesh level (default ``case.fem3d.level``).
    structure
        A structure prepared for the same fluid mesh (reused across conditions by `alpha_sweep`).
    fluid
        A prepared fluid model for ``condition`` (default: the case's panel method).
    archimede
        Also solve the rigid foil on the buoyancy-deformed shape.
    settings
        Coupling settings (default ``case.coupling``).
    on_iteration
        Called with each coupling iteration record.

    Raises
    ------
    ConvergenceError
        Not converged (or `coupling.loop.StaticDivergenceError`); carries the history.
    """
    if condition.speed <= 0.0:
        raise InputError("--speed", f"expected a flow speed > 0 m/s for a coupled run, got {condition.speed}")
    start = time.perf_counter()
    times: dict[str, float] = {}
    clock = time.perf_counter()
    fluid = prepare_fluid(case, condition) if fluid is None else fluid
    times["prepare_fluid"] = time.perf_counter() - clock
    if structure is None:
        structure = prepare_structure(case, kind, fluid, level=level)
        times.update({f"prepare_{key}": value for key, value in structure.time_s.items()})
    elif structure.kind is not kind:
        raise InputError("structure", f"prepared for the {structure.kind.value} model, not {kind.value}")
    elif structure.fluid_vertices.shape != fluid.reference_vertices.shape or not np.allclose(
        structure.fluid_vertices, fluid.reference_vertices, rtol=0.0, atol=1e-9
    ):
        raise InputError("structure", "was prepared for a different fluid mesh")
    adapter = structure.with_static_loads(case, condition)
    station_y = case.station_y
    span = case.foil.span

    clock = time.perf_counter()
    reference_state = adapter.solve(loads_at_rest(fluid))
    reference_station = adapter.station_response(reference_state, station_y)
    reference_tip = adapter.station_response(reference_state, span)
    times["reference"] = time.perf_counter() - clock

    archimede_cl = None
    if archimede:
        clock = time.perf_counter()
        shape = adapter.displaced(reference_state, fluid.reference_vertices)
        archimede_cl = float(fluid.solve(shape).lift_coefficient)
        times["archimede"] = time.perf_counter() - clock

    coupling_settings = case.coupling if settings is None else settings
    result: CouplingResult = couple(adapter, fluid, coupling_settings, on_iteration=on_iteration)
    times.update({f"coupling_{key}": value for key, value in result.time_s.items()})
    station = adapter.station_response(result.state, station_y)
    tip = adapter.station_response(result.state, span)
    force_flow = condition.vectors_to_flow_frame(result.loads.total_force[None, :])[0]
    times["total"] = time.perf_counter() - start
    return FsiResult(
        model=kind,
        condition=condition,
        iterations=result.iterations,
        station=station,
        reference_station=reference_station,
        tip_displacement=np.asarray(result.state.tip_displacement, dtype=float),
        reference_tip_displacement=np.asarray(reference_state.tip_displacement, dtype=float),
        tip_twist_deg=tip.twist_deg,
        reference_tip_twist_deg=reference_tip.twist_deg,
        cl=float(result.loads.lift_coefficient),
        initial_cl=float(result.initial_loads.lift_coefficient),
        archimede_cl=archimede_cl,
        force=force_flow,
        dominant_eigenvalue=result.dominant_eigenvalue,
        history=tuple(result.history_dicts()),
        time_s=times,
        settings={"coupling": _settings_record(coupling_settings), **structure.description},
        loads=result.loads,
    )


def bend_twist_ratio(displacements_m: Sequence[float], twists_deg: Sequence[float]) -> float:
    """Slope (deg/m) of the least-squares line of twist over vertical displacement (paper §4.3, Table 4)."""
    w = np.asarray(displacements_m, dtype=float)
    twist = np.asarray(twists_deg, dtype=float)
    if len(w) < 2 or len(w) != len(twist) or np.ptp(w) == 0.0:
        raise InputError("sweep", "the bend-twist ratio needs at least two runs with different displacements")
    return float(np.polyfit(w, twist, 1)[0])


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

    model: StructureKind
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
        return bend_twist_ratio(self.relative_displacements, self.relative_twists_deg)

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
    case: Case,
    kind: StructureKind,
    alphas_deg: Sequence[float],
    *,
    speed: float | None = None,
    depth_ratio: float | None = None,
    level: MeshLevel | None = None,
    k45_scale: float | None = None,
    structure: PreparedStructure | None = None,
    archimede: bool = False,
) -> SweepResult:
    """Coupled runs over angles of attack, the structure prepared once (default: the paper's §4.3 sweep).

    Parameters
    ----------
    case
        The case.
    kind
        1D or 3D.
    alphas_deg
        Angles of attack, deg.
    speed, depth_ratio
        Default: the case's validation speed and depth ratio.
    level
        3D mesh level.
    k45_scale
        1D bend-twist correction (default ``case.beam.k45_scale``; the paper's corrected model: 0.74).
    structure
        A prepared structure to reuse (its K45 scale then applies).
    archimede
        Also compute the rigid buoyancy-shaped C_L at each angle.
    """
    if not alphas_deg:
        raise InputError("--alpha", "expected at least one angle of attack")
    conditions = case.conditions
    speed = conditions.validation_speed if speed is None else speed
    depth_ratio = conditions.validation_depth_ratio if depth_ratio is None else depth_ratio
    results = []
    for alpha in alphas_deg:
        condition = conditions.condition(case.foil.chord, speed, float(alpha), depth_ratio)
        fluid = prepare_fluid(case, condition)
        if structure is None:
            structure = prepare_structure(case, kind, fluid, level=level, k45_scale=k45_scale)
        results.append(run_fsi(case, kind, condition, structure=structure, fluid=fluid, archimede=archimede))
    factor = float(structure.description.get("k45_scale", 1.0)) if structure is not None else 1.0
    return SweepResult(kind, factor if kind is StructureKind.BEAM else 1.0, tuple(results))
