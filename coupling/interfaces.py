"""What the partitioned FSI loop needs from a fluid model and a structural model.

The loop (`coupling.loop.couple`) is one pure function over two protocols, so that the 1D beam and
the 3D foil (and the panel method or a strip-theory load) plug in through small adapters, the way
capytaine plugs Green functions in. Everything that crosses this boundary is in the **foil frame**
(docs/conventions.md: the structural models' frame, leading edge at x = 0, chord line on z = 0); the fluid
adapter maps to and from its own flow frame.

Data flow of one iteration (seed paper §3.4)::

    fluid.solve(vertices)            -> FluidLoads on the current (deformed) fluid mesh
    structure.solve(loads)           -> StructuralState; the adapter carries the loads back to the
                                        undeformed structure (paper §3.4.1 and §3.4.2)
    structure.displaced(state, pts)  -> the fluid mesh vertices moved with the structure
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, TypeVar, runtime_checkable

import numpy as np

from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.motion import StationMotion

__all__ = [
    "FloatArray",
    "FluidLoads",
    "FluidModel",
    "HydrofoilFluid",
    "HydrofoilStructure",
    "StateT",
    "StationMotion",
    "StructuralModel",
    "StructuralModelKind",
    "StructuralState",
]


def _points(value: object, name: str, rows: int | None = None) -> FloatArray:
    array = np.asarray(value, dtype=float)
    if array.ndim != 2 or array.shape[1] != 3 or (rows is not None and array.shape[0] != rows):
        expected = f"({rows}, 3)" if rows is not None else "(n, 3)"
        raise InputError(name, f"expected an array of shape {expected}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InputError(name, "expected finite values")
    return array


@dataclass(frozen=True)
class FluidLoads:
    """Hydrodynamic loads on the faces of the current fluid surface, foil frame, SI units.

    Attributes
    ----------
    vertices : (n_vertices, 3)
        The fluid surface vertices these loads were computed on, m.
    centers : (n_faces, 3)
        Face centers on that surface, m.
    area_vectors : (n_faces, 3)
        Outward normal times area of each face, m^2.
    forces : (n_faces, 3)
        Force of the fluid on each face, N (for a pressure-only model ``-pressure * area_vectors``).
    total_force : (3,)
        Resultant hydrodynamic force, N (the fluid model's own integral; equal to ``forces.sum(0)``
        for a panel method).
    lift_coefficient
        C_L in the fluid model's definition (lift normal to the free stream over q S).
    pressure : (n_faces,) or None
        Face pressure (dynamic, hydrostatic part excluded), Pa; None for models that give forces only
        (strip theory). Consistent transfers (IDW) need it.
    extras
        Further scalar outputs of the fluid model (e.g. ``cl_wake``, ``cd_induced``), recorded as is.
    """

    vertices: FloatArray
    centers: FloatArray
    area_vectors: FloatArray
    forces: FloatArray
    total_force: FloatArray
    lift_coefficient: float
    pressure: FloatArray | None = None
    extras: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "vertices", _points(self.vertices, "loads.vertices"))
        centers = _points(self.centers, "loads.centers")
        n_faces = len(centers)
        object.__setattr__(self, "centers", centers)
        object.__setattr__(self, "area_vectors", _points(self.area_vectors, "loads.area_vectors", n_faces))
        object.__setattr__(self, "forces", _points(self.forces, "loads.forces", n_faces))
        total = np.asarray(self.total_force, dtype=float)
        if total.shape != (3,) or not np.all(np.isfinite(total)):
            raise InputError("loads.total_force", f"expected 3 finite components, got {total!r}")
        object.__setattr__(self, "total_force", total)
        if self.pressure is not None:
            pressure = np.asarray(self.pressure, dtype=float)
            if pressure.shape != (n_faces,) or not np.all(np.isfinite(pressure)):
                raise InputError(
                    "loads.pressure", f"expected {n_faces} finite face pressures, got shape {pressure.shape}"
                )
            object.__setattr__(self, "pressure", pressure)

    @property
    def n_faces(self) -> int:
        """Number of faces."""
        return len(self.centers)

    @property
    def force_magnitude(self) -> float:
        """|total_force|, N (the quantity of the seed paper's eps_f)."""
        return float(np.linalg.norm(self.total_force))

    def moment(self, point: FloatArray) -> FloatArray:
        """Resultant moment (3,) of the face forces about ``point``, N m."""
        return np.cross(self.centers - np.asarray(point, dtype=float), self.forces).sum(axis=0)


@runtime_checkable
class StructuralState(Protocol):
    """A solved structural state.

    Attributes
    ----------
    tip_displacement : (3,)
        Displacement of the tip reference point (foil frame), m: the seed paper's u^tip.
    diagnostics
        Scalars recorded in the loop's history (e.g. the IDW force and moment conservation errors).
    """

    @property
    def tip_displacement(self) -> FloatArray:
        """Displacement (3,) of the tip reference point, foil frame, m."""
        ...

    @property
    def diagnostics(self) -> Mapping[str, float]:
        """Scalars for the loop's history."""
        ...


class StructuralModelKind(enum.Enum):
    """The two structural models of a hydrofoil: the 1D equivalent beam and the 3D foam-and-skin model.

    The value is the word of the command line (``--model 1d``) and of the records (``"model": "1d"``).
    """

    BEAM = "1d"
    FOIL3D = "3d"


#: The solved state of one structural model (its `StructuralState`): each model reads its own states.
StateT = TypeVar("StateT", bound=StructuralState)


@runtime_checkable
class StructuralModel(Protocol[StateT]):
    """A structural model prepared for coupling (1D beam or 3D foil, with its transfers): what the loop needs.

    Generic in the model's solved state (`StateT`): `solve` returns it, `displaced` and
    `station_motion` read it. Implementations always solve on the **undeformed** structure (paper
    §3.4: each structural computation begins from the undeformed mesh) and carry the fluid loads back
    to it themselves.
    """

    def wetted_points(self) -> FloatArray:
        """Undeformed points (n, 3) of the wetted surface that receive the fluid loads, m."""
        ...

    def solve(self, loads: FluidLoads) -> StateT:
        """Solve under the fluid loads (plus the model's own gravity and buoyancy, if any)."""
        ...

    def displaced(self, state: StateT, points: FloatArray) -> FloatArray:
        """Positions (n, 3) of undeformed foil-frame points moved with the solved structure, m."""
        ...

    def station_motion(self, state: StateT, y: float) -> StationMotion:
        """Vertical displacement and twist of the section at span station y (m)."""
        ...


@runtime_checkable
class HydrofoilStructure(StructuralModel[StateT], Protocol[StateT]):
    """A hydrofoil's structural model for a coupled run (`coupling.fsi.run_fsi`): the loop's protocol plus
    what the run reports and the weight and buoyancy it adds for each condition.
    """

    @property
    def kind(self) -> StructuralModelKind:
        """Which structural model this is."""
        ...

    @property
    def description(self) -> Mapping[str, Any]:
        """Sizes and settings of the model and its transfers, recorded into results."""
        ...

    @property
    def time_s(self) -> Mapping[str, float]:
        """What preparing the model for coupling took (building, meshing, transfers), s."""
        ...

    @property
    def model(self) -> Any:
        """The solver's own model (a `beam1d.BeamModel`, a `fem3d.FoilModel`)."""
        ...

    def with_weight_and_buoyancy(self, condition: Any, water: Any) -> HydrofoilStructure[StateT]:
        """The model with its weight and buoyancy at a flow condition's angle and depth (speed unused)."""
        ...


@runtime_checkable
class FluidModel(Protocol):
    """A fluid model prepared for coupling: a fixed surface topology, re-solved for moved vertices."""

    @property
    def reference_vertices(self) -> FloatArray:
        """Undeformed fluid surface vertices (n_vertices, 3), foil frame, m."""
        ...

    def solve(self, vertices: FloatArray) -> FluidLoads:
        """Loads on the surface with its vertices moved to ``vertices`` (n_vertices, 3)."""
        ...


@runtime_checkable
class HydrofoilFluid(FluidModel, Protocol):
    """A fluid model for a coupled run of a hydrofoil (`coupling.fsi.run_fsi`): the loop's protocol plus the
    condition it solves and the undeformed panels' geometry, which the no-flow reference state loads.
    """

    @property
    def condition(self) -> Any:
        """The flow condition (speed, angle of attack, depth), a `hydrofoil.FlowCondition`."""
        ...

    @property
    def reference_centers(self) -> FloatArray:
        """Undeformed panel centers (n_panels, 3), foil frame, m."""
        ...

    @property
    def reference_area_vectors(self) -> FloatArray:
        """Undeformed panel area vectors (n_panels, 3), foil frame, m^2."""
        ...
