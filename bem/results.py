"""Results of a flow solve and the post-processing that produces them.

`FlowResult` is an immutable record: per-panel surface velocity, pressure coefficient, dynamic pressure
(hydrostatic excluded) and force, the integrated force and moment, lift from the pressure and from the
wake circulation (Kutta-Joukowski), the Trefftz-plane induced drag, the free-surface elevation, and the
solve's iteration counts and timings. The coupling reads ``body.centers``, ``body.normals``,
``body.areas``, ``dynamic_pressure`` and ``force``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from bem.mesh import PanelMesh
from bem.problem import FlowProblem
from bem.settings import FreeSurfaceModel
from foiltools.arrays import FloatArray

__all__ = ["FlowResult", "SolveInfo", "induced_drag", "kutta_joukowski_force"]


def _frozen(array: ArrayLike) -> FloatArray:
    out = np.array(array, dtype=float)
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class SolveInfo:
    """How a solve went.

    Attributes
    ----------
    factorized
        True when this solve factorized the matrix (a cold solve), False for an iterative re-solve that
        re-used an earlier factorization as preconditioner.
    matrix_size
        Unknowns of the linear system.
    kutta_iterations
        Pressure-equality Kutta iterations (0 with the linear Kutta condition).
    kutta_residual
        Final max |Cp_upper - Cp_lower| over the trailing-edge strips.
    gmres_iterations
        Preconditioned GMRES iterations of a re-solve (0 for a direct solve).
    time_s
        Wall times, s: ``assembly``, ``factorization``, ``solve``, ``kutta``, ``post``, ``total``.
    kutta_history
        Max trailing-edge pressure jump after each Kutta iteration.
    """

    factorized: bool
    matrix_size: int
    kutta_iterations: int
    kutta_residual: float
    gmres_iterations: int
    time_s: dict[str, float]
    kutta_history: tuple[float, ...] = ()


@dataclass(frozen=True)
class FlowResult:
    """The steady flow around a body.

    Attributes
    ----------
    problem
        The problem solved (condition, water, free-surface model, settings).
    body
        The body mesh actually solved (the deformed one after a re-solve).
    wake
        The wake mesh (None for non-lifting bodies).
    doublet : (n,)
        Perturbation potential phi on the body panels (the Morino doublet strength), m^2/s.
    source : (n,)
        Source strength dphi/dn = -U0 . n, m/s.
    wake_doublet : (m,)
        Potential jump mu_w = phi_upper - phi_lower of each wake strip, m^2/s.
    velocity : (n, 3)
        Total surface velocity U0 + grad phi (tangential), m/s.
    pressure_coefficient : (n,)
        Cp = 1 - |V|^2 / U0^2.
    dynamic_pressure : (n,)
        p - p_hydrostatic = q Cp, Pa.
    panel_forces : (n, 3)
        -p n A on each panel, N.
    force : (3,)
        Sum of the panel forces, N.
    moment : (3,)
        Their moment about ``problem.moment_reference``, N m.
    wake_force : (3,)
        Kutta-Joukowski force rho sum mu_w (U0 x dl) of the trailing-edge segments, N.
    induced_drag
        Trefftz-plane induced drag of the trailing vortex sheet, N (with the image sheet of the
        free-surface model: rigid lid for Neumann-Kelvin, whose far wake sees dphi/dz = 0).
    trailing_edge_pressure_jump : (m,)
        Cp_upper - Cp_lower at each trailing-edge strip.
    free_surface_source : (k,)
        Source densities of the free-surface panels, m/s (empty without them).
    free_surface_potential : (k,)
        phi at the free-surface collocation points, m^2/s.
    free_surface_elevation : (k,)
        eta = -U0 dphi/dx / g, m.
    info
        `SolveInfo`.
    """

    problem: FlowProblem
    body: PanelMesh
    wake: PanelMesh | None
    doublet: FloatArray
    source: FloatArray
    wake_doublet: FloatArray
    velocity: FloatArray
    pressure_coefficient: FloatArray
    dynamic_pressure: FloatArray
    panel_forces: FloatArray
    force: FloatArray
    moment: FloatArray
    wake_force: FloatArray
    induced_drag: float
    trailing_edge_pressure_jump: FloatArray
    free_surface_source: FloatArray
    free_surface_potential: FloatArray
    free_surface_elevation: FloatArray
    info: SolveInfo = field(compare=False)

    # --- coefficients -----------------------------------------------------------------------------

    @property
    def _q_area(self) -> float:
        return self.problem.dynamic_pressure * self.problem.reference_area

    @property
    def lift(self) -> float:
        """Pressure-integrated lift (force along +z, normal to the free stream), N."""
        return float(self.force[2])

    @property
    def drag(self) -> float:
        """Pressure-integrated drag (force along +x; induced + wave drag in potential flow), N."""
        return float(self.force[0])

    @property
    def lift_wake(self) -> float:
        """Kutta-Joukowski lift from the wake circulation, N."""
        return float(self.wake_force[2])

    @property
    def cl(self) -> float:
        """Lift coefficient from pressure integration."""
        return self.lift / self._q_area

    @property
    def cl_wake(self) -> float:
        """Lift coefficient from the wake circulation."""
        return self.lift_wake / self._q_area

    @property
    def cd_pressure(self) -> float:
        """Drag coefficient from pressure integration."""
        return self.drag / self._q_area

    @property
    def cd_induced(self) -> float:
        """Induced-drag coefficient (Trefftz plane)."""
        return self.induced_drag / self._q_area

    def moment_about(self, point: ArrayLike) -> FloatArray:
        """Moment (3,) of the panel forces about a point (3,), N m."""
        arm = self.body.centers - np.asarray(point, dtype=float)[None, :]
        return np.cross(arm, self.panel_forces).sum(axis=0)

    def free_surface_grid_values(self, values: ArrayLike) -> FloatArray:
        """Reshape free-surface panel values (k,) to the grid (ny, nx)."""
        grid = self.problem.free_surface_grid
        if grid is None:
            raise ValueError("this result has no free-surface grid")
        nx, ny = grid.shape
        return np.asarray(values, dtype=float).reshape(ny, nx)

    def as_dict(self) -> dict[str, Any]:
        """The ``foilfsi flow --json`` record (the keys of docs/cli.md plus extras)."""
        problem = self.problem
        wake_panels = 0 if self.wake is None else self.wake.n_panels
        settings = problem.settings
        return {
            "cl": self.cl,
            "cl_wake": self.cl_wake,
            "cd_induced": self.cd_induced,
            "cd_pressure": self.cd_pressure,
            "force_n": self.force,
            "moment_nm": self.moment,
            "moment_reference_m": problem.moment_reference,
            "wake_force_n": self.wake_force,
            "n_panels": {
                "foil": self.body.n_panels,
                "wake": wake_panels,
                "free_surface": len(self.free_surface_source),
            },
            "time_s": self.info.time_s,
            "condition": {
                "speed_m_s": problem.condition.speed,
                "alpha_deg": problem.condition.alpha_deg,
                "depth_m": problem.condition.depth,
                "depth_ratio": problem.condition.depth / problem.reference_chord,
            },
            "free_surface": problem.free_surface.value,
            "max_elevation_m": float(np.max(np.abs(self.free_surface_elevation)))
            if len(self.free_surface_elevation)
            else 0.0,
            "kutta": {
                "condition": settings.kutta.value,
                "iterations": self.info.kutta_iterations,
                "max_pressure_jump": self.info.kutta_residual,
            },
            "solver": {
                "matrix_size": self.info.matrix_size,
                "factorised": self.info.factorized,
                "gmres_iterations": self.info.gmres_iterations,
                "precision": settings.precision.value,
                "kernels": settings.kernels.value,
                "far_field_factor": settings.far_field_factor,
            },
            "reference": {"area_m2": problem.reference_area, "chord_m": problem.reference_chord},
            "case": problem.label,
        }


# --- post-processing ------------------------------------------------------------------------------


def kutta_joukowski_force(
    body: PanelMesh, wake_doublet: FloatArray, free_stream: FloatArray, density: float
) -> FloatArray:
    """Rho sum_k mu_k (U0 x dl_k) over the trailing-edge segments dl_k (bound vortex of strength mu_k), N."""
    if body.trailing_edge is None:
        return np.zeros(3)
    edge = body.vertices[body.trailing_edge.vertices]
    segments = edge[1:] - edge[:-1]
    return density * np.sum(wake_doublet[:, None] * np.cross(free_stream[None, :], segments), axis=0)


def _segment_velocity(
    points: FloatArray, start: FloatArray, tangent: FloatArray, length: FloatArray, gamma: FloatArray
):
    """2D velocity (p, 2) of constant vortex sheets (counter-clockwise density gamma) on segments at points (p, 2)."""
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    offset = points[:, None, :] - start[None, :, :]
    xi = np.einsum("ijk,jk->ij", offset, tangent)
    eta = np.einsum("ijk,jk->ij", offset, normal)
    angle = np.arctan2(eta, xi - length[None, :]) - np.arctan2(eta, xi)
    with np.errstate(divide="ignore"):
        ratio = np.log((xi**2 + eta**2) / ((xi - length[None, :]) ** 2 + eta**2))
    along = gamma[None, :] * angle / (2.0 * math.pi)
    across = gamma[None, :] * np.nan_to_num(ratio) / (4.0 * math.pi)
    return np.einsum("ij,jk->ik", along, tangent) + np.einsum("ij,jk->ik", across, normal)


def induced_drag(body: PanelMesh, wake_doublet: FloatArray, density: float, model: FreeSurfaceModel) -> float:
    """Trefftz-plane induced drag D_i = -(rho / 2) integral of mu w ds over the wake trace, N.

    The trace is the trailing edge in the (y, z) plane. The jump mu is taken piecewise linear through
    the strip values at the strip midpoints and zero at the two free ends, i.e. a vortex sheet of
    piecewise-constant density -dmu/ds; its normal velocity w is exact per segment and the integral
    uses 8 Gauss points per segment (0.6 % from the exact elliptic-loading drag at 24 strips, against
    4 % for point vortices at the strip edges). Image sheet at z -> -z: opposite sign for the rigid lid
    and for Neumann-Kelvin (its x-independent far wake satisfies dphi/dz = 0 on z = 0), the same sign
    for phi = 0.
    """
    if body.trailing_edge is None:
        return 0.0
    trace = body.vertices[body.trailing_edge.vertices][:, 1:]  # (m + 1, 2) in (y, z)
    mu = np.asarray(wake_doublet, dtype=float)
    nodes = np.vstack([trace[:1], 0.5 * (trace[1:] + trace[:-1]), trace[-1:]])
    values = np.concatenate([[0.0], mu, [0.0]])
    start, segment = nodes[:-1], nodes[1:] - nodes[:-1]
    length = np.linalg.norm(segment, axis=1)
    tangent = segment / length[:, None]
    gamma = -(values[1:] - values[:-1]) / length
    gauss, weights = np.polynomial.legendre.leggauss(8)
    fraction = 0.5 * (gauss + 1.0)
    points = (start[:, None, :] + fraction[None, :, None] * segment[:, None, :]).reshape(-1, 2)
    velocity = _segment_velocity(points, start, tangent, length, gamma)
    if model.far_wake_image:
        mirror = np.array([1.0, -1.0])
        velocity += _segment_velocity(points, start * mirror, tangent * mirror, length, model.far_wake_image * gamma)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    normal_velocity = np.einsum("ij,ij->i", velocity, np.repeat(normal, len(fraction), axis=0))
    jump = (values[:-1, None] + fraction[None, :] * (values[1:] - values[:-1])[:, None]).reshape(-1)
    ds = (0.5 * weights[None, :] * length[:, None]).reshape(-1)
    return float(-0.5 * density * np.sum(jump * normal_velocity * ds))


def assemble_result(
    problem: FlowProblem,
    body: PanelMesh,
    wake: PanelMesh | None,
    doublet: FloatArray,
    wake_doublet: FloatArray,
    gradient,
    free_surface_source: FloatArray,
    free_surface_potential: FloatArray,
    info: SolveInfo,
) -> FlowResult:
    """Surface velocities, pressures, forces and coefficients from a solution."""
    speed = problem.condition.speed
    free_stream = np.array([speed, 0.0, 0.0])
    normals = body.normals
    source = -normals @ free_stream
    tangential = free_stream[None, :] - np.outer(normals @ free_stream, np.ones(3)) * normals
    velocity = tangential + gradient(doublet, source)
    cp = 1.0 - np.einsum("ij,ij->i", velocity, velocity) / speed**2
    pressure = problem.dynamic_pressure * cp
    forces = -(pressure * body.areas)[:, None] * normals
    arm = body.centers - problem.moment_reference[None, :]
    if body.trailing_edge is not None:
        jump = cp[body.trailing_edge.upper_panels] - cp[body.trailing_edge.lower_panels]
    else:
        jump = np.zeros(0)
    grid = problem.free_surface_grid
    if grid is not None and len(free_surface_potential):
        elevation = -speed / problem.water.gravity * grid.along_x_derivative(free_surface_potential)
    else:
        elevation = np.zeros(0)
    return FlowResult(
        problem=problem,
        body=body,
        wake=wake,
        doublet=_frozen(doublet),
        source=_frozen(source),
        wake_doublet=_frozen(wake_doublet),
        velocity=_frozen(velocity),
        pressure_coefficient=_frozen(cp),
        dynamic_pressure=_frozen(pressure),
        panel_forces=_frozen(forces),
        force=_frozen(forces.sum(axis=0)),
        moment=_frozen(np.cross(arm, forces).sum(axis=0)),
        wake_force=_frozen(kutta_joukowski_force(body, wake_doublet, free_stream, problem.water.density)),
        induced_drag=induced_drag(body, wake_doublet, problem.water.density, problem.free_surface),
        trailing_edge_pressure_jump=_frozen(jump),
        free_surface_source=_frozen(free_surface_source),
        free_surface_potential=_frozen(free_surface_potential),
        free_surface_elevation=_frozen(elevation),
        info=info,
    )
