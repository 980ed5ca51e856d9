"""The transfer strategy objects that the ``[coupling]`` settings name (enums at the boundary, objects inside)."""

from __future__ import annotations

from coupling.settings import CouplingSettings, RbfKernelKind
from coupling.transfer.idw import InverseDistanceWeighting
from coupling.transfer.rbf import RadialBasisTransfer, ThinPlateSpline, WendlandC2

__all__ = ["transfer_strategies"]


def transfer_strategies(settings: CouplingSettings) -> tuple[InverseDistanceWeighting, RadialBasisTransfer]:
    """The IDW pressure transfer and the RBF displacement transfer described by the settings."""
    idw = InverseDistanceWeighting(neighbours=settings.idw_neighbours, power=settings.idw_power)
    kernel = (
        ThinPlateSpline()
        if settings.rbf_kernel is RbfKernelKind.THIN_PLATE_SPLINE
        else WendlandC2(settings.rbf_support_radius)
    )
    rbf = RadialBasisTransfer(kernel, neighbours=settings.rbf_neighbours or None)
    return idw, rbf
