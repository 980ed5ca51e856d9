"""Cheap, real case functions for the sweep tests (importable by dask workers: put tests/ on PYTHONPATH).

They follow the sweep's case-function protocol ``f(case: SweepCase, recording: Path) -> dict`` and
compute genuine quantities of the case in milliseconds: classical lamination theory of the skin with the
case's lay-up (Jones 1999, Eq. 4.22-4.24, `hydrofoil.laminate_stiffness`) and the flow numbers of the
condition. They stand in for the FSI runner where a test is about distribution, not about FSI.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import time
from pathlib import Path
from typing import Any

from foiltools.errors import ConvergenceError
from hydrofoil import laminate_stiffness

__all__ = [
    "cheap_fsi_setup",
    "dying_once",
    "failing_above_three_degrees",
    "grant_permits",
    "laminate_case",
    "permitted_laminate_case",
]


def cheap_fsi_setup(setup: Any) -> Any:
    """The setup on very coarse meshes with the linear beam (about 1 s per coupled 1D FSI case)."""
    return setup.replaced(
        bem=dataclasses.replace(setup.bem, chordwise_panels=20, spanwise_panels=6),
        free_surface=dataclasses.replace(setup.free_surface, streamwise_panels=24, spanwise_panels=8),
        beam=dataclasses.replace(setup.beam, n_elements=8, nonlinear=False),
        section_mesh=dataclasses.replace(setup.section_mesh, skin_element_size=5e-3, core_element_size=2e-2),
    )


def laminate_case(case: Any, recording: Path) -> dict[str, Any]:
    """Skin A, D terms of the case's lay-up and the condition's flow numbers."""
    laminate = case.case.skin.regions[0].laminate
    stiffness = laminate_stiffness(laminate)
    condition = case.condition
    return {
        "a11_n_m": float(stiffness.a[0, 0]),
        "d11_n_m": float(stiffness.d[0, 0]),
        "d16_n_m": float(stiffness.d[0, 2]),
        "d66_n_m": float(stiffness.d[2, 2]),
        "dynamic_pressure_pa": condition.dynamic_pressure(case.case.water.density),
        "froude_depth": condition.froude_depth(case.case.water.gravity),
        "depth_m": condition.depth,
        "execution": _execution_facts(),
    }


def _execution_facts() -> dict[str, Any]:
    """Where the case ran: the process, and inside a dask worker its threads and memory limit."""
    facts: dict[str, Any] = {
        "pid": os.getpid(),
        "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
        "numba_num_threads": os.environ.get("NUMBA_NUM_THREADS"),
    }
    try:
        from distributed import get_worker

        worker = get_worker()
    except (ImportError, ValueError):  # not in a dask worker
        return facts
    facts.update(
        nthreads=worker.state.nthreads,
        memory_limit=worker.memory_manager.memory_limit,
        local_directory=str(worker.local_directory),
    )
    return facts


def grant_permits(folder: Path, count: int) -> None:
    """Put ``count`` more permits for `permitted_laminate_case` into ``folder`` (created if needed)."""
    folder.mkdir(parents=True, exist_ok=True)
    start = len(list(folder.iterdir()))
    for number in range(start, start + count):
        (folder / f"permit-{number:04d}").touch()


def permitted_laminate_case(case: Any, recording: Path) -> dict[str, Any]:
    """`laminate_case` that finishes only after it has claimed a permit of the folder SWEEP_TEST_PERMITS.

    A permit is a file that the case renames to its own name (an atomic claim: two cases cannot take
    the same one); without a free permit the case waits for the test to grant more. A test that grants
    N permits knows that exactly N cases can finish, however fast or slow the machine runs, so what it
    checks after interrupting the sweep does not depend on timing. Without SWEEP_TEST_PERMITS the case
    runs at once.
    """
    folder = os.environ.get("SWEEP_TEST_PERMITS")
    while folder is not None and not _claim_permit(Path(folder), case.name):
        time.sleep(0.02)  # polls for a permit the test grants: the outcome does not depend on this period
    return laminate_case(case, recording)


def _claim_permit(folder: Path, name: str) -> bool:
    for permit in sorted(folder.glob("permit-*")):
        try:
            permit.rename(folder / f"claimed-{permit.name[len('permit-') :]}-{name}-{os.getpid()}")
        except FileNotFoundError:  # another case claimed it first
            continue
        return True
    return False


def failing_above_three_degrees(case: Any, recording: Path) -> dict[str, Any]:
    """`laminate_case`, but a case above alpha = 3 deg raises ConvergenceError with a history."""
    if case.alpha_deg > 3.0:
        raise ConvergenceError(f"test: no convergence at alpha = {case.alpha_deg:g} deg", [{"iteration": 1}])
    return laminate_case(case, recording)


def dying_once(case: Any, recording: Path) -> dict[str, Any]:
    """`laminate_case`, but the first attempt of the case at alpha = 4 deg kills its own worker process.

    The marker file (in the folder SWEEP_TEST_MARKERS) tells the second attempt, which dask schedules
    on the restarted worker, that the first one died.
    """
    if case.alpha_deg == 4.0:
        marker = Path(os.environ["SWEEP_TEST_MARKERS"]) / f"{case.name}.died"
        if not marker.exists():
            marker.write_text(str(os.getpid()))
            os.kill(os.getpid(), signal.SIGKILL)
    return laminate_case(case, recording)
