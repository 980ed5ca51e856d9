"""``foilfsi compare --suite``: the 3D-vs-1D benchmark suite over the embedded variants of the paper's foil.

- `run`: `run_suite` (the compare study's runs and analysis per case);
- `result`: `CaseResult`, `SuiteResult` (``suite.json``), `SuiteRun`;
- `verdict`: the differences a verdict rests on and the verdict (good, marginal, not good enough);
- `report`, `recording`: ``suite.md`` and ``suite.rrd``, each a function of the result.
"""

from foilfsi.studies.suite.report import format_suite, suite_markdown
from foilfsi.studies.suite.result import CaseResult, SuiteResult, SuiteRun
from foilfsi.studies.suite.run import (
    SUITE_CASES,
    clear_previous_outputs,
    prepare_output_folders,
    run_suite,
    stage_count,
)
from foilfsi.studies.suite.verdict import (
    ABSOLUTE_FLOORS,
    GOOD_ENOUGH,
    MARGINAL,
    SIGNIFICANT,
    Agreement,
    Verdict,
    agreement,
    verdict,
)

__all__ = [
    "ABSOLUTE_FLOORS",
    "GOOD_ENOUGH",
    "MARGINAL",
    "SIGNIFICANT",
    "SUITE_CASES",
    "Agreement",
    "CaseResult",
    "SuiteResult",
    "SuiteRun",
    "Verdict",
    "agreement",
    "clear_previous_outputs",
    "format_suite",
    "prepare_output_folders",
    "run_suite",
    "stage_count",
    "suite_markdown",
    "verdict",
]
