"""The panel method as a coupled fluid model: foil-frame vertices in, foil-frame loads out.

The BEM works in the flow frame (free surface z = 0, foil pitched by alpha and lowered to depth h); the
structural models work in the foil frame. `PanelMethodFluid` maps the vertices to the flow frame before
each solve and the panel centers, area vectors and forces back (docs/conventions.md, "Frames and
signs"). One `bem.FlowSolver` serves every iteration: the first solve factorizes, later ones re-use the
factorization as a preconditioner for the deformed shapes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coupling.interfaces import FloatArray, FluidLoads
from foiltools.errors import InputError
from hydrofoil.flow import FlowCondition

__all__ = ["PanelMethodFluid"]


class PanelMethodFluid:
    """A prepared `bem.FlowSolver` seen from the foil frame (a `coupling.interfaces.FluidModel`).

    Parameters
    ----------
    solver
        The prepared flow solver of one flow condition.
    chord
        Root chord (the pivot of the angle of attack is the mid-chord), m.

    Attributes
    ----------
    condition
        The flow condition of the solver's problem.
    faces : (n_panels, 4)
        Vertex indices of the panels (a triangle repeats a vertex).
    solves
        Number of solves so far.
    last_result
        The latest `bem.FlowResult` (its free-surface elevation, for a recording), or None.
    """

    def __init__(self, solver: Any, chord: float) -> None:
        self.solver = solver
        self.condition: FlowCondition = solver.problem.condition
        self.chord = float(chord)
        body = solver.problem.body
        self.faces = np.asarray(body.quads)
        self._reference = self.condition.to_foil_frame(np.asarray(body.vertices), self.chord)
        self._reference.flags.writeable = False
        self._reference_centers = self.condition.to_foil_frame(np.asarray(body.centers), self.chord)
        self._reference_areas = self.condition.vectors_to_foil_frame(np.asarray(body.normals) * body.areas[:, None])
        self.solves = 0
        self.last_result: Any = None

    @property
    def reference_vertices(self) -> FloatArray:
        """Undeformed panel vertices (n_vertices, 3), foil frame, m."""
        return self._reference

    @property
    def reference_centers(self) -> FloatArray:
        """Undeformed panel centers (n_panels, 3), foil frame, m."""
        return self._reference_centers

    @property
    def reference_area_vectors(self) -> FloatArray:
        """Undeformed panel area vectors (n_panels, 3), foil frame, m^2."""
        return self._reference_areas

    def solve(self, vertices: FloatArray) -> FluidLoads:
        """Solve on the panels with these foil-frame vertices (n_vertices, 3)."""
        points = np.asarray(vertices, dtype=float)
        if points.shape != self._reference.shape:
            raise InputError("vertices", f"expected shape {self._reference.shape}, got {points.shape}")
        result = self.solver.solve(self.condition.to_flow_frame(points, self.chord))
        self.solves += 1
        self.last_result = result
        return self.loads(result, points)

    def loads(self, result: Any, vertices: FloatArray) -> FluidLoads:
        """Foil-frame `FluidLoads` of a `bem.FlowResult` solved on ``vertices`` (foil frame)."""
        body = result.body
        condition = self.condition
        info = result.info
        extras = {
            "cl_wake": float(result.cl_wake),
            "cd_induced": float(result.cd_induced),
            "lift_n": float(result.lift),
            "drag_n": float(result.drag),
            "gmres_iterations": float(info.gmres_iterations),
            "kutta_iterations": float(info.kutta_iterations),
        }
        return FluidLoads(
            vertices=vertices,
            centers=condition.to_foil_frame(np.asarray(body.centers), self.chord),
            area_vectors=condition.vectors_to_foil_frame(np.asarray(body.normals) * body.areas[:, None]),
            forces=condition.vectors_to_foil_frame(np.asarray(result.panel_forces)),
            total_force=condition.vectors_to_foil_frame(np.asarray(result.force)[None, :])[0],
            lift_coefficient=float(result.cl),
            pressure=np.asarray(result.dynamic_pressure, dtype=float),
            extras=extras,
        )
