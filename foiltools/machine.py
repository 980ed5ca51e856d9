"""The machine a run is on: its usable memory, and the check that a model's estimated size fits it.

Every solver package estimates, before it meshes or allocates anything, what a model of a case would
cost (`SizeEstimate`: the counts, the memory, and the case keys that set them): `beam1d.section`
for the cross-section mesh and the clamp's prism, `fem3d` for the 3D model, `bem` for the panel
system. `check_fits` refuses, with one `InputError` that names those keys, a model whose memory
exceeds `SAFE_MEMORY_FRACTION` of the machine's memory, or whose element count exceeds the limit its
package sets where time, not memory, is what grows out of hand. The commands call it before any
long work.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from foiltools.errors import InputError

__all__ = [
    "SAFE_MEMORY_FRACTION",
    "SizeEstimate",
    "check_fits",
    "format_bytes",
    "format_count",
    "usable_memory_bytes",
]

#: share of the machine's memory one run may plan to use; the rest is for the interpreter, the
#: libraries, the operating system and the estimates' own error (they are calibrated to ~15 %)
SAFE_MEMORY_FRACTION = 0.8

_CGROUP_LIMITS = ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes")


def _cgroup_memory_limit() -> int | None:
    """The memory limit of this process's control group (v2, else v1), bytes; None when there is none."""
    for path in _CGROUP_LIMITS:
        try:
            text = Path(path).read_text().strip()
        except OSError:
            continue
        if text.isdigit():
            return int(text)
    return None


def _physical_memory_bytes() -> int:
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):  # not POSIX: psutil, when it is installed
        import psutil

        return int(psutil.virtual_memory().total)


def usable_memory_bytes() -> int:
    """Physical memory of the machine, capped by a cgroup (container) limit, bytes."""
    total = _physical_memory_bytes()
    limit = _cgroup_memory_limit()
    return min(total, limit) if limit else total


def format_bytes(value: float) -> str:
    """``23.5 GiB``, ``512 MiB``: binary units, three significant digits."""
    for unit, size in (("EiB", 2**60), ("PiB", 2**50), ("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if abs(value) >= size:
            return f"{value / size:.3g} {unit}"
    return f"{value:.0f} B"


def format_count(value: float) -> str:
    """An estimated count to three significant digits, with thousands separators: ``85,900,000``."""
    value = round(float(value))
    if abs(value) < 1000:
        return f"{value:,}"
    digits = len(str(abs(value))) - 3
    return f"{round(value, -digits):,}"


@dataclass(frozen=True)
class SizeEstimate:
    """What a model of a case would cost, estimated before it is built.

    Attributes
    ----------
    model
        What is estimated, as a phrase: ``"the section mesh"``, ``"the 3D model at level 'fine'"``.
    fields
        The case keys (or command-line options) that set the size, most responsible first.
    size
        The estimated counts in words, e.g. ``"about 10,300,000 elements and 10,100,000 nodes"``.
    memory_bytes
        Estimated peak memory of the model's build and solve, bytes.
    count
        The count the element limit applies to (elements, panels ...), 0 when none does.
    count_limit
        The largest accepted ``count``, or None for no limit.
    limit_reason
        Why the limit is there (what grows out of hand above it), for the message.
    advice
        What to change, for the message.
    """

    model: str
    fields: tuple[str, ...]
    size: str
    memory_bytes: float
    count: int = 0
    count_limit: int | None = None
    limit_reason: str = ""
    advice: str = ""

    @property
    def field(self) -> str:
        """The fields as one name for an `InputError`."""
        return ", ".join(self.fields)


def check_fits(
    estimates: Sequence[SizeEstimate],
    available_bytes: int | None = None,
    *,
    fraction: float = SAFE_MEMORY_FRACTION,
    where: str = "this machine",
) -> None:
    """Refuse models that exceed their element limit, or together more than ``fraction`` of the memory.

    Parameters
    ----------
    estimates
        The models one run holds at the same time (their memory adds up).
    available_bytes
        Memory the run may use (default `usable_memory_bytes`).
    fraction
        Share of ``available_bytes`` the run may plan to use.
    where
        What ``available_bytes`` is, for the message (e.g. ``"each of the 2 dask workers"``).

    Raises
    ------
    InputError
        Naming the fields of the model that exceeds its limit, or of the models that need the most
        memory, with the estimate, the machine's memory and the accepted share.
    """
    available = usable_memory_bytes() if available_bytes is None else int(available_bytes)
    for estimate in estimates:
        if estimate.count_limit is not None and estimate.count > estimate.count_limit:
            reason = f" ({estimate.limit_reason})" if estimate.limit_reason else ""
            advice = f"; {estimate.advice}" if estimate.advice else ""
            raise InputError(
                estimate.field,
                f"{estimate.model} would have {estimate.size}, more than the {estimate.count_limit:,} accepted"
                f"{reason}, and need about {format_bytes(estimate.memory_bytes)} of memory ({where} has "
                f"{format_bytes(available)}){advice}",
            )
    total = sum(estimate.memory_bytes for estimate in estimates)
    if total <= fraction * available:
        return
    ranked = sorted(estimates, key=lambda estimate: estimate.memory_bytes, reverse=True)
    largest = ranked[0]
    others = [estimate for estimate in ranked[1:] if estimate.memory_bytes > 0.01 * total]
    fields = [largest.field] + [estimate.field for estimate in others if estimate.memory_bytes > 0.25 * total]
    together = (
        " (with "
        + ", ".join(f"{e.model}: {format_bytes(e.memory_bytes)}" for e in others)
        + f"; {format_bytes(total)} in all)"
        if others
        else ""
    )
    advice = f"; {largest.advice}" if largest.advice else ""
    raise InputError(
        ", ".join(dict.fromkeys(fields)),
        f"{largest.model} would have {largest.size} and need about {format_bytes(largest.memory_bytes)} of memory"
        f"{together}; {where} has {format_bytes(available)} and a run may use {fraction:.0%} of it "
        f"({format_bytes(fraction * available)}){advice}",
    )
