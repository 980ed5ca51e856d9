"""Wall times of named steps: ``with timer("fluid"): ...`` adds the step's time to ``timer.times["fluid"]``."""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["Timer"]


class Timer:
    """Accumulated wall times of named steps.

    Attributes
    ----------
    times
        Step name -> total wall time of the ``with`` blocks of that name so far, s (in first-use order).
    """

    def __init__(self) -> None:
        self.times: dict[str, float] = {}

    @contextmanager
    def __call__(self, name: str) -> Iterator[None]:
        """Time the ``with`` block and add it to ``times[name]`` (also when the block raises)."""
        start = time.perf_counter()
        try:
            yield
        finally:
            self.times[name] = self.times.get(name, 0.0) + (time.perf_counter() - start)
