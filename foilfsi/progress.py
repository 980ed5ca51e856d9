"""A progress display for long studies: a rich bar on a terminal, plain lines otherwise.

The display goes to stderr, so that ``--json`` output on stdout stays clean. ``FOILFSI_PROGRESS=plain``
forces plain lines and ``FOILFSI_PROGRESS=off`` silences the display.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, TextIO

from foilfsi.interruption import raise_if_interrupted

__all__ = ["StageProgress"]


class StageProgress:
    """Counts the stages of a run and shows which one is running and how long each took.

    Parameters
    ----------
    total
        Number of stages expected (the bar's length; more stages may be added with `add`).
    title
        Shown before the bar or as the first plain line.
    stream
        Where to write (stderr by default).
    enabled
        False silences the display.

    Examples
    --------
    >>> progress = StageProgress(2, "demo", enabled=False)
    >>> with progress.stage("first"):
    ...     pass
    >>> progress.durations["first"] >= 0.0
    True
    """

    def __init__(self, total: int, title: str = "", *, stream: TextIO | None = None, enabled: bool = True) -> None:
        mode = os.environ.get("FOILFSI_PROGRESS", "").strip().lower()
        self.total = max(int(total), 1)
        self.title = title
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and mode != "off"
        self.done = 0
        self.durations: dict[str, float] = {}
        self._start = time.perf_counter()
        self._rich: Any = None
        self._task: Any = None
        is_terminal = bool(getattr(self.stream, "isatty", lambda: False)())
        if self.enabled and is_terminal and mode != "plain":
            try:
                from rich.console import Console
                from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
            except ImportError:  # rich comes with meshio; plain lines without it
                self._rich = None
            else:
                self._rich = Progress(
                    TextColumn("[bold]{task.description}"),
                    BarColumn(),
                    MofNCompleteColumn(),
                    TimeElapsedColumn(),
                    console=Console(file=self.stream),
                    transient=False,
                )
                self._rich.start()
                self._task = self._rich.add_task(title or "running", total=self.total)
        elif self.enabled and title:
            self._print(f"{title}: {self.total} stages")

    def _print(self, text: str) -> None:
        print(text, file=self.stream, flush=True)

    def add(self, stages: int) -> None:
        """Expect more stages."""
        self.total += int(stages)
        if self._rich is not None:
            self._rich.update(self._task, total=self.total)

    @contextmanager
    def stage(self, description: str) -> Iterator[None]:
        """Time one stage and show it while it runs."""
        raise_if_interrupted()
        index = self.done + 1
        if self.enabled:
            if self._rich is not None:
                self._rich.update(
                    self._task, description=f"{self.title} | {description}" if self.title else description
                )
            else:
                self._print(f"[{index:>2}/{self.total}] {description} ...")
        start = time.perf_counter()
        try:
            yield
        finally:
            elapsed = time.perf_counter() - start
            self.durations[description] = self.durations.get(description, 0.0) + elapsed
        raise_if_interrupted()
        self.done += 1
        if self.enabled:
            if self._rich is not None:
                self._rich.advance(self._task)
                self._rich.console.print(f"  {description}: {elapsed:.1f} s")
            else:
                self._print(f"[{index:>2}/{self.total}] {description}: {elapsed:.1f} s")

    def note(self, text: str) -> None:
        """A line of information between stages."""
        if not self.enabled:
            return
        if self._rich is not None:
            self._rich.console.print(text)
        else:
            self._print(text)

    @property
    def elapsed(self) -> float:
        """Seconds since the display was created."""
        return time.perf_counter() - self._start

    def close(self) -> None:
        """Stop the bar (safe to call twice)."""
        if self._rich is not None:
            self._rich.stop()
            self._rich = None

    def __enter__(self) -> StageProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
