"""Settings of the panel method, and their case-file readers (``[mesh.bem]``, ``[mesh.free_surface]``).

`BemSettings`, `FreeSurfaceSettings` and their enums are plain frozen dataclasses and enums: bem runs
without a case file, with these defaults or any values; `read_bem_settings` and
`read_free_surface_settings` validate the case file's tables into them.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from foiltools.errors import InputError
from foiltools.schema import TableReader

__all__ = [
    "BemSettings",
    "FactorizationPrecision",
    "FreeSurfaceModel",
    "FreeSurfaceSettings",
    "KernelBackend",
    "KuttaCondition",
    "read_bem_settings",
    "read_free_surface_settings",
]


# --- bem -----------------------------------------------------------------------------------------


class FreeSurfaceModel(enum.Enum):
    """How the panel method treats the free surface z = 0 of the flow frame.

    ``NEUMANN_KELVIN`` puts Rankine source panels on z = 0 with the linearised condition
    (U0 . grad)^2 phi + g dphi/dz = 0; ``RIGID_LID`` (Fr -> 0, dphi/dz = 0) and ``ZERO_POTENTIAL``
    (Fr -> infinity, phi = 0) are its two limits, solved exactly by the method of images; the
    ``*_PANELS`` members impose the same two limits on the free-surface panels instead (the same grid
    and rows as Neumann-Kelvin, used to validate them against the images). ``NONE`` is the infinite fluid.
    """

    NONE = "none"
    NEUMANN_KELVIN = "neumann-kelvin"
    RIGID_LID = "rigid-lid"
    ZERO_POTENTIAL = "zero-potential"
    RIGID_LID_PANELS = "rigid-lid-panels"
    ZERO_POTENTIAL_PANELS = "zero-potential-panels"

    @property
    def has_panels(self) -> bool:
        """True for the models with source panels on z = 0."""
        return self in (
            FreeSurfaceModel.NEUMANN_KELVIN,
            FreeSurfaceModel.RIGID_LID_PANELS,
            FreeSurfaceModel.ZERO_POTENTIAL_PANELS,
        )

    @property
    def far_wake_image(self) -> float:
        """Sign of the trailing-vortex image in the Trefftz plane (0 without a free surface).

        -1 (rigid lid) also for Neumann-Kelvin: far downstream the trailing vortices do not vary with x,
        so (U0 . grad)^2 phi = 0 and the condition reduces to dphi/dz = 0.
        """
        if self is FreeSurfaceModel.NONE:
            return 0.0
        if self in (FreeSurfaceModel.ZERO_POTENTIAL, FreeSurfaceModel.ZERO_POTENTIAL_PANELS):
            return 1.0
        return -1.0


class KuttaCondition(enum.Enum):
    """Trailing-edge condition: the linear Morino jump only, or with the pressure-equality correction."""

    LINEAR = "linear"
    PRESSURE = "pressure"


class KernelBackend(enum.Enum):
    """Implementation of the influence kernels: compiled (numba) or the numpy reference."""

    NUMBA = "numba"
    NUMPY = "numpy"


class FactorizationPrecision(enum.Enum):
    """Floating-point precision of the dense LU factorization (float32 is refined to float64 accuracy)."""

    FLOAT64 = "float64"
    FLOAT32 = "float32"


@dataclass(frozen=True)
class BemSettings:
    """Panels of the foil and its wake, and the numerical options of the panel method.

    Attributes
    ----------
    chordwise_panels
        Panels around the section (upper + lower surface), cosine-spaced.
    spanwise_panels
        Panels along the span.
    wake_length_chords
        Length of the doublet wake behind the trailing edge, in chords.
    free_surface
        Free-surface model (`FreeSurfaceModel`); ``NONE`` means infinite fluid.
    tip_clustering
        Spanwise spacing: 0 uniform, 1 full cosine clustering at both free ends; in between a blend.
    wake_panels
        Panels along each wake strip (the strips are planar, so one panel is already exact).
    kutta
        Trailing-edge condition (`KuttaCondition`).
    kutta_tolerance
        Pressure-equality Kutta: stop when max |Cp_upper - Cp_lower| at the trailing edge is below this.
    kutta_max_iterations
        Give up (ConvergenceError) after this many pressure-Kutta iterations.
    far_field_factor
        Use the multipole (quadrupole-order) far field beyond this many panel diameters (0 = exact).
    kernels
        `KernelBackend` of the influence kernels.
    precision
        `FactorizationPrecision` of the dense LU.
    gmres_tolerance
        Relative residual of the iterative (re-)solves.
    gmres_max_iterations
        Iterations of a re-solve before the matrix is factorized afresh.
    """

    chordwise_panels: int = 100
    spanwise_panels: int = 24
    wake_length_chords: float = 20.0
    free_surface: FreeSurfaceModel = FreeSurfaceModel.NEUMANN_KELVIN
    tip_clustering: float = 0.5
    wake_panels: int = 1
    kutta: KuttaCondition = KuttaCondition.PRESSURE
    kutta_tolerance: float = 1.0e-6
    kutta_max_iterations: int = 30
    far_field_factor: float = 3.0
    kernels: KernelBackend = KernelBackend.NUMBA
    precision: FactorizationPrecision = FactorizationPrecision.FLOAT32
    gmres_tolerance: float = 1.0e-8
    gmres_max_iterations: int = 40


def read_bem_settings(table: TableReader) -> BemSettings:
    """Read ``[mesh.bem]``."""
    default = BemSettings()
    settings = BemSettings(
        chordwise_panels=table.integer("chordwise_panels", 100, minimum=8, maximum=2000),
        spanwise_panels=table.integer("spanwise_panels", 24, minimum=2, maximum=2000),
        wake_length_chords=table.number("wake_length_chords", 20.0, minimum=0.5, maximum=1000.0),
        free_surface=table.choice("free_surface", FreeSurfaceModel, default.free_surface),
        tip_clustering=table.number("tip_clustering", default.tip_clustering, minimum=0.0, maximum=1.0),
        wake_panels=table.integer("wake_panels", default.wake_panels, minimum=1, maximum=200),
        kutta=table.choice("kutta", KuttaCondition, default.kutta),
        kutta_tolerance=table.number(
            "kutta_tolerance", default.kutta_tolerance, minimum=0.0, maximum=1.0, exclusive_minimum=True
        ),
        kutta_max_iterations=table.integer(
            "kutta_max_iterations", default.kutta_max_iterations, minimum=1, maximum=1000
        ),
        far_field_factor=table.number("far_field_factor", default.far_field_factor, minimum=0.0, maximum=1000.0),
        kernels=table.choice("kernels", KernelBackend, default.kernels),
        precision=table.choice("precision", FactorizationPrecision, default.precision),
        gmres_tolerance=table.number(
            "gmres_tolerance", default.gmres_tolerance, minimum=0.0, maximum=0.1, exclusive_minimum=True
        ),
        gmres_max_iterations=table.integer(
            "gmres_max_iterations", default.gmres_max_iterations, minimum=1, maximum=10000
        ),
    )
    if settings.chordwise_panels % 2:
        raise InputError(
            table.key_path("chordwise_panels"), f"expected an even number, got {settings.chordwise_panels}"
        )
    if 0.0 < settings.far_field_factor < 2.0:
        raise InputError(
            table.key_path("far_field_factor"),
            f"expected 0 (exact everywhere) or at least 2 panel diameters, got {settings.far_field_factor:g}",
        )
    table.finish()
    return settings


@dataclass(frozen=True)
class FreeSurfaceSettings:
    """Panels on the undisturbed free surface z = 0.

    Attributes
    ----------
    upstream_chords, downstream_chords
        Extent ahead of the leading edge and behind the trailing edge, in chords.
    width_spans
        Spanwise extent in spans, centered on mid-span.
    streamwise_panels, spanwise_panels
        Panel counts.
    """

    upstream_chords: float = 2.5
    downstream_chords: float = 7.5
    width_spans: float = 2.2
    streamwise_panels: int = 140
    spanwise_panels: int = 28


def read_free_surface_settings(table: TableReader) -> FreeSurfaceSettings:
    """Read ``[mesh.free_surface]``."""
    settings = FreeSurfaceSettings(
        upstream_chords=table.number("upstream_chords", 2.5, minimum=0.1, maximum=1000.0),
        downstream_chords=table.number("downstream_chords", 7.5, minimum=0.1, maximum=1000.0),
        width_spans=table.number("width_spans", 2.2, minimum=1.0, maximum=100.0),
        streamwise_panels=table.integer("streamwise_panels", 140, minimum=4, maximum=5000),
        spanwise_panels=table.integer("spanwise_panels", 28, minimum=2, maximum=5000),
    )
    table.finish()
    return settings
