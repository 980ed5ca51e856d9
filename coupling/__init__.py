"""Fluid-structure coupling: the FSI library.

The only library package that may import the solver packages (beam1d, fem3d, bem); it does so lazily,
inside the functions that need them. The application (command line, studies, sweeps, recordings) is
the `foilfsi` package, which builds on this one.

Coupling layers: `coupling.interfaces` (protocols and the data crossing them) -> `coupling.transfer`
(IDW, RBF, cut faces) -> `coupling.adapters` (beam1d, fem3d, bem behind the protocols) ->
`coupling.acceleration` and `coupling.convergence` (the loop's strategies: constant, Aitken and IQN-ILS
relaxation; the convergence criterion and the divergence monitor, over the iterates of
`coupling.secants` and the records of `coupling.records`) -> `coupling.loop` (the partitioned
iteration) -> `coupling.fsi` (reference state and coupled run).
Example: docs/examples/fsi_validation_case.py (one run at the seed paper's validation condition).
"""

from coupling.acceleration import Acceleration, AitkenRelaxation, ConstantRelaxation, InterfaceQuasiNewton
from coupling.adapters.beam import BeamStructure
from coupling.adapters.foil3d import Foil3dStructure
from coupling.adapters.panels import PanelMethodFluid
from coupling.convergence import ConvergenceCriterion, DivergenceMonitor
from coupling.fsi import FsiResult, loads_at_rest, run_fsi
from coupling.interfaces import (
    FluidLoads,
    FluidModel,
    HydrofoilFluid,
    HydrofoilStructure,
    StationMotion,
    StructuralModel,
    StructuralModelKind,
    StructuralState,
)
from coupling.loop import (
    CouplingResult,
    CouplingScheme,
    IterationRecord,
    StaticDivergenceError,
    couple,
    coupling_scheme,
    dominant_eigenvalue,
)
from coupling.settings import CouplingSettings, RbfKernelKind, Relaxation, read_coupling_settings
from coupling.strip import StripTheory

__all__ = [
    "Acceleration",
    "AitkenRelaxation",
    "BeamStructure",
    "ConstantRelaxation",
    "ConvergenceCriterion",
    "CouplingResult",
    "CouplingScheme",
    "CouplingSettings",
    "DivergenceMonitor",
    "FluidLoads",
    "FluidModel",
    "Foil3dStructure",
    "FsiResult",
    "HydrofoilFluid",
    "HydrofoilStructure",
    "InterfaceQuasiNewton",
    "IterationRecord",
    "PanelMethodFluid",
    "RbfKernelKind",
    "Relaxation",
    "StaticDivergenceError",
    "StationMotion",
    "StripTheory",
    "StructuralModel",
    "StructuralModelKind",
    "StructuralState",
    "couple",
    "coupling_scheme",
    "dominant_eigenvalue",
    "loads_at_rest",
    "read_coupling_settings",
    "run_fsi",
]
