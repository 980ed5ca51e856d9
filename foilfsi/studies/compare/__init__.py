"""``foilfsi compare``: the 1D equivalent beam against the 3D model on one case, run -> analyse -> render.

- `settings`: what a run computes (`compare_settings`, `coarse_flow`);
- `models`: the model runs and what they reuse (`ModelCache`), typed `outcomes`;
- `analysis`: the `Comparison`, pure functions of the outcomes (``compare.json``);
- `report`, `figures`, `recording`: ``report.md``, the PNG figures and ``compare.rrd``, each a function
  of the comparison;
- `run`: `run_compare`, the stages and the output folder.
"""

from foilfsi.studies.compare.analysis import Comparison, compare_case
from foilfsi.studies.compare.models import ModelCache
from foilfsi.studies.compare.report import format_compare, report_markdown
from foilfsi.studies.compare.run import (
    OUTPUT_NAMES,
    CompareRun,
    clear_previous_outputs,
    prepare_output_folders,
    run_compare,
    stage_count,
)
from foilfsi.studies.compare.settings import COMPARE_LOADS, CompareSettings, coarse_flow, compare_settings

__all__ = [
    "COMPARE_LOADS",
    "OUTPUT_NAMES",
    "CompareRun",
    "CompareSettings",
    "Comparison",
    "ModelCache",
    "clear_previous_outputs",
    "coarse_flow",
    "compare_case",
    "compare_settings",
    "format_compare",
    "prepare_output_folders",
    "report_markdown",
    "run_compare",
    "stage_count",
]
