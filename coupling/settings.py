"""Settings of the partitioned FSI loop and of its transfers, and their case-file reader (``[coupling]``).

`CouplingSettings` and its enums are a plain frozen dataclass and enums; `read_coupling_settings`
validates the case file's table into them.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from foiltools.errors import InputError
from foiltools.schema import TableReader

__all__ = [
    "CouplingSettings",
    "RbfKernelKind",
    "Relaxation",
    "read_coupling_settings",
]


# --- coupling ------------------------------------------------------------------------------------


class Relaxation(enum.Enum):
    """Relaxation of the partitioned fixed-point iteration.

    NONE: plain (Gauss-Seidel) iterations, as the seed paper. AITKEN: Aitken's dynamic relaxation
    (Küttler & Wall 2008). IQN_ILS: interface quasi-Newton with an inverse Jacobian from a least-squares
    model (Degroote, Bathe & Vierendeels 2009), robust near divergence.
    """

    NONE = "none"
    AITKEN = "aitken"
    IQN_ILS = "iqn-ils"


class RbfKernelKind(enum.Enum):
    """Radial kernel of the displacement transfer (3D model -> fluid vertices)."""

    THIN_PLATE_SPLINE = "thin-plate-spline"
    WENDLAND_C2 = "wendland-c2"


@dataclass(frozen=True)
class CouplingSettings:
    """The quasi-static partitioned FSI loop (seed paper §3.4).

    Attributes
    ----------
    eps_structure
        Stop when the relative change of the tip displacement is below this...
    eps_force
        ... and the relative change of the hydrodynamic force magnitude is below this.
    min_iterations
        I_min: structural iterations before convergence may be declared.
    max_iterations
        Give up (ConvergenceError) after this many iterations.
    relaxation
        Fixed-point relaxation.
    initial_relaxation
        Relaxation factor of the first iteration of AITKEN and IQN_ILS (NONE always uses 1).
    idw_neighbours, idw_power
        Pressure transfer to the 3D skin: k nearest fluid panels (same side), weights 1 / d^p.
    rbf_kernel, rbf_neighbours, rbf_support_radius
        Displacement transfer from the 3D skin: kernel, k nearest skin nodes of each local
        interpolant (0: one global interpolant), support radius of the Wendland kernel (m).
    cut_panels
        1D model: cut the fluid panels at the planes through the beam nodes (seed paper §3.4.2);
        false applies each panel's force at its center.
    """

    eps_structure: float = 0.005
    eps_force: float = 0.005
    min_iterations: int = 2
    max_iterations: int = 30
    relaxation: Relaxation = Relaxation.NONE
    initial_relaxation: float = 1.0
    idw_neighbours: int = 4
    idw_power: float = 2.0
    rbf_kernel: RbfKernelKind = RbfKernelKind.THIN_PLATE_SPLINE
    rbf_neighbours: int = 64
    rbf_support_radius: float = 0.05
    cut_panels: bool = True


def read_coupling_settings(table: TableReader) -> CouplingSettings:
    """Read ``[coupling]``."""
    settings = CouplingSettings(
        eps_structure=table.number("eps_structure", 0.005, minimum=0.0, maximum=1.0, exclusive_minimum=True),
        eps_force=table.number("eps_force", 0.005, minimum=0.0, maximum=1.0, exclusive_minimum=True),
        min_iterations=table.integer("min_iterations", 2, minimum=1, maximum=1000),
        max_iterations=table.integer("max_iterations", 30, minimum=1, maximum=10000),
        relaxation=table.choice("relaxation", Relaxation, Relaxation.NONE),
        initial_relaxation=table.number("initial_relaxation", 1.0, minimum=0.0, maximum=1.0, exclusive_minimum=True),
        idw_neighbours=table.integer("idw_neighbours", 4, minimum=1, maximum=1000),
        idw_power=table.number("idw_power", 2.0, minimum=0.0, maximum=16.0, exclusive_minimum=True),
        rbf_kernel=table.choice("rbf_kernel", RbfKernelKind, RbfKernelKind.THIN_PLATE_SPLINE),
        rbf_neighbours=table.integer("rbf_neighbours", 64, minimum=0, maximum=2000),
        rbf_support_radius=table.number(
            "rbf_support_radius_m", 0.05, minimum=0.0, maximum=100.0, exclusive_minimum=True, unit="m"
        ),
        cut_panels=table.boolean("cut_panels", True),
    )
    if 0 < settings.rbf_neighbours < 4:
        raise InputError(
            table.key_path("rbf_neighbours"),
            f"expected 0 (global) or at least 4 neighbours (a linear polynomial needs 4), got {settings.rbf_neighbours}",
        )
    if settings.max_iterations < settings.min_iterations:
        raise InputError(
            table.key_path("max_iterations"),
            f"expected max_iterations >= min_iterations ({settings.min_iterations}), got {settings.max_iterations}",
        )
    table.finish()
    return settings
