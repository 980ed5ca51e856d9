"""Wall times of named steps, the one timer of every package.

``with timer("fluid"): ...`` adds the block's wall time to ``timer.times["fluid"]``; `Timer.total` is
the time since the timer was made.
"""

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
        self._start = time.perf_counter()

    @property
    def total(self) -> float:
        """Seconds since the timer was made."""
        return time.perf_counter() - self._start

    @contextmanager
    def __call__(self, name: str) -> Iterator[None]:
        """Time the ``with`` block and add it to ``times[name]`` (also when the block raises)."""
        start = time.perf_counter()
        try:
            yield
        finally:
            self.times[name] = self.times.get(name, 0.0) + (time.perf_counter() - start)
