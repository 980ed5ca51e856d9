"""Sweeps: many independent FSI cases over angle, speed, depth and lay-up angle, on dask.distributed.

`definition` (what to run: `Sweep`, `SweepCase`, stable names and input keys), `storage` (the output
folder, the resume rule, the summary table), `execution` (`run_sweep` and its engines) and `figures`
(the seed paper's Figures 12-14). dask and matplotlib are imported only when a sweep runs.
"""

from foilfsi.sweeps.definition import (
    Sweep,
    SweepCase,
    case_key,
    default_sweep,
    parse_values,
    sweep_cases,
    unidirectional_plies,
    with_layup_angle,
)
from foilfsi.sweeps.execution import (
    CaseFunction,
    LocalClusterEngine,
    SchedulerEngine,
    SerialEngine,
    SweepOutcome,
    execute_case,
    require_distributed,
    run_sweep,
    usable_cores,
    usable_memory_bytes,
    worker_memory_limit,
)
from foilfsi.sweeps.storage import CaseState, read_record, record_path, recording_path

__all__ = [
    "CaseFunction",
    "CaseState",
    "LocalClusterEngine",
    "SchedulerEngine",
    "SerialEngine",
    "Sweep",
    "SweepCase",
    "SweepOutcome",
    "case_key",
    "default_sweep",
    "execute_case",
    "parse_values",
    "read_record",
    "record_path",
    "recording_path",
    "require_distributed",
    "run_sweep",
    "sweep_cases",
    "unidirectional_plies",
    "usable_cores",
    "usable_memory_bytes",
    "with_layup_angle",
    "worker_memory_limit",
]
