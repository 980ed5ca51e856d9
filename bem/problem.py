"""Flow problems: a body mesh in the flow frame, the free stream and the free-surface model.

A `FlowProblem` holds inputs only (no results, no matrices). Build one from a case with
`problem_from_case`, or directly from any `PanelMesh` (a sphere, a deformed foil) and a
`hydrofoil.FlowCondition`; `bem.solver.solve` turns it into a `bem.results.FlowResult`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from bem.mesh import FreeSurfaceGrid, PanelMesh, foil_panel_mesh, free_surface_grid, wake_mesh
from bem.settings import BemSettings, FreeSurfaceModel, FreeSurfaceSettings
from foiltools.arrays import FloatArray
from foiltools.errors import InputError
from hydrofoil.flow import FlowCondition, Water

__all__ = [
    "FlowProblem",
    "bent_and_twisted_vertices",
    "default_condition",
    "problem_from_case",
]


DEFAULT_ALPHA_DEG = 4.0


@dataclass(frozen=True)
class FlowProblem:
    """A steady potential-flow problem around one body.

    Attributes
    ----------
    body
        The body surface in the flow frame (free surface z = 0, free stream along +x). A body with a
        `TrailingEdge` is lifting and gets a doublet wake with a Kutta condition.
    condition
        Free-stream speed (its angle of attack and depth are recorded; the mesh already carries them).
    water
        Density and gravity.
    free_surface
        `FreeSurfaceModel`.
    free_surface_grid
        Source panels on z = 0, required for ``NEUMANN_KELVIN``.
    wake_length
        Length of the wake behind the trailing edge, m (lifting bodies only).
    reference_area, reference_chord
        Normalisation of the coefficients, m^2 and m.
    moment_reference : (3,)
        Point about which the result's moment is taken, m (flow frame).
    settings
        Numerical settings (`hydrofoil.BemSettings`; its mesh counts are not used here).
    label
        Name for reports (e.g. the case name).
    """

    body: PanelMesh
    condition: FlowCondition
    water: Water = field(default_factory=Water)
    free_surface: FreeSurfaceModel = FreeSurfaceModel.NONE
    free_surface_grid: FreeSurfaceGrid | None = None
    wake_length: float = 0.0
    reference_area: float = 1.0
    reference_chord: float = 1.0
    moment_reference: FloatArray = field(default_factory=lambda: np.zeros(3))
    settings: BemSettings = field(default_factory=BemSettings)
    label: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.free_surface, FreeSurfaceModel):
            raise InputError("free_surface", f"expected a FreeSurfaceModel, got {self.free_surface!r}")
        if not self.condition.speed > 0.0:
            raise InputError("condition.speed_m_s", f"expected a free-stream speed > 0 m/s, got {self.condition.speed}")
        for name in ("reference_area", "reference_chord"):
            value = getattr(self, name)
            if not (value > 0.0 and math.isfinite(value)):
                raise InputError(name, f"expected a positive finite value, got {value}")
        reference = np.asarray(self.moment_reference, dtype=float).reshape(-1)
        if reference.shape != (3,) or not np.all(np.isfinite(reference)):
            raise InputError("moment_reference", f"expected a finite point (3,), got {self.moment_reference!r}")
        reference.flags.writeable = False
        object.__setattr__(self, "moment_reference", reference)
        if self.lifting and not (self.wake_length > 0.0 and math.isfinite(self.wake_length)):
            raise InputError("wake_length", f"a lifting body needs a wake length > 0 m, got {self.wake_length}")
        if self.free_surface is not FreeSurfaceModel.NONE:
            check_below_free_surface(self.body)
        if self.free_surface.has_panels:
            if self.free_surface_grid is None:
                raise InputError(
                    "free_surface_grid", f"the {self.free_surface.value} model needs a FreeSurfaceGrid on z = 0"
                )
        elif self.free_surface_grid is not None:
            raise InputError(
                "free_surface_grid", f"the {self.free_surface.value} model has no free-surface panels; pass no grid"
            )

    @property
    def lifting(self) -> bool:
        """True when the body has a trailing edge (wake and Kutta condition)."""
        return self.body.trailing_edge is not None

    @property
    def wake(self) -> PanelMesh | None:
        """The wake mesh (from the body's trailing edge along +x), None for a non-lifting body."""
        if not self.lifting:
            return None
        return wake_mesh(self.body, self.wake_length, self.settings.wake_panels)

    @property
    def dynamic_pressure(self) -> float:
        """Q = rho U0^2 / 2, Pa."""
        return self.condition.dynamic_pressure(self.water.density)

    def deformed(self, vertices: ArrayLike) -> FlowProblem:
        """The same problem on a deformed body (same topology), vertices (nv, 3) in the flow frame, m."""
        return dataclasses.replace(self, body=self.body.deformed(vertices))

    def replaced(self, **changes) -> FlowProblem:
        """A copy with some fields replaced."""
        return dataclasses.replace(self, **changes)


def check_below_free_surface(body: PanelMesh) -> None:
    """Raise `InputError` when any panel of the body reaches the free surface z = 0."""
    above = body.vertices[body.quads][:, :, 2].max(axis=1) >= 0.0
    if above.any():
        panels = np.flatnonzero(above)
        shown = ", ".join(str(int(i)) for i in panels[:8]) + (f" and {len(panels) - 8} more" if len(panels) > 8 else "")
        raise InputError(
            f"{body.name}.vertices",
            f"panels [{shown}] reach z = {body.vertices[:, 2].max():.4g} m >= 0: the body pierces or lies above the "
            "free surface z = 0; expected it fully submerged (increase the depth)",
        )


def default_condition(case) -> FlowCondition:
    """The case's validation speed and depth ratio at alpha = 4 deg (the ``foilfsi flow`` defaults)."""
    conditions = case.conditions
    return conditions.condition(
        case.foil.chord, conditions.validation_speed, DEFAULT_ALPHA_DEG, conditions.validation_depth_ratio
    )


def problem_from_case(
    case,
    condition: FlowCondition | None = None,
    *,
    free_surface: FreeSurfaceModel | None = None,
    settings: BemSettings = BemSettings(),
    free_surface_settings: FreeSurfaceSettings = FreeSurfaceSettings(),
    warn: bool = True,
) -> FlowProblem:
    """The flow problem of a case: its foil panels, wake and (when modelled) free-surface grid.

    Parameters
    ----------
    case
        A `hydrofoil.Case` (the foil and the water).
    condition
        Speed, angle and depth; default `default_condition`.
    free_surface
        Overrides ``settings.free_surface``.
    settings
        The foil's panels, the wake and the solver options (a case file's ``[mesh.bem]``).
    free_surface_settings
        The free-surface grid (a case file's ``[mesh.free_surface]``).
    warn
        Warn (`bem.mesh.ResolutionWarning`) when the free-surface grid is too coarse for the waves.
    """
    model = settings.free_surface if free_surface is None else free_surface
    condition = default_condition(case) if condition is None else condition
    body = foil_panel_mesh(case, condition, settings=settings)
    warn_waves = warn and model is FreeSurfaceModel.NEUMANN_KELVIN
    grid = (
        free_surface_grid(case, condition, body, settings=free_surface_settings, warn=warn_waves)
        if model.has_panels
        else None
    )
    foil = case.foil
    area = foil.chord * foil.span * 0.5 * (1.0 + foil.tip_chord_ratio)
    reference = condition.to_flow_frame(np.array([[0.5 * foil.chord, 0.0, 0.0]]), foil.chord)[0]
    return FlowProblem(
        body=body,
        condition=condition,
        water=case.water,
        free_surface=model,
        free_surface_grid=grid,
        wake_length=settings.wake_length_chords * foil.chord,
        reference_area=area,
        reference_chord=area / foil.span,
        moment_reference=reference,
        settings=dataclasses.replace(settings, free_surface=model),
        label=case.name,
    )


def bent_and_twisted_vertices(problem: FlowProblem, tip_fraction: float, twist_deg: float) -> np.ndarray:
    """Flow-frame foil vertices (nv, 3) of a synthetic FSI-like deformation, for re-solve checks.

    The foil is bent up quadratically along the span (the tip by ``tip_fraction`` x span, m) and twisted
    nose-up linearly (``twist_deg`` at the tip) about the problem's moment reference point.
    """
    vertices = problem.body.vertices
    span = vertices[:, 1].max()
    eta = vertices[:, 1] / span
    pivot = problem.moment_reference
    angle = np.radians(twist_deg) * eta
    x, z = vertices[:, 0] - pivot[0], vertices[:, 2] - pivot[2]
    out = vertices.copy()
    out[:, 0] = pivot[0] + np.cos(angle) * x + np.sin(angle) * z
    out[:, 2] = pivot[2] - np.sin(angle) * x + np.cos(angle) * z + tip_fraction * span * eta**2
    return out
