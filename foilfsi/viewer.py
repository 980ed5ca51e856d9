"""Open recordings in the real rerun viewer, headless, and report what it says about them.

A recording that ``rerun rrd verify`` and the SDK's reader accept can still fail to open in the viewer
(for example two component names that the viewer's tables make equal, `foilfsi.recording.column_name`),
so the recordings foilfsi writes are checked by the viewer itself: `HeadlessViewer` spawns
``rerun`` (the binary installed with rerun-sdk, next to this Python) with no window, opens a file,
waits until it is loaded, collects the views of its blueprint with their reports and every ERROR the
viewer logged meanwhile, and can save a screenshot (PNG) of the whole window.

The viewer renders with Vulkan; without a GPU it needs a software driver (Mesa's lavapipe:
``apt-get install -y mesa-vulkan-drivers``). `vulkan_available` tells whether one is installed.
"""

from __future__ import annotations

import os
import socket
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["HeadlessViewer", "ViewReport", "ViewerReport", "vulkan_available"]

_ICD_FOLDERS = ("/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d", "/usr/local/share/vulkan/icd.d")


def vulkan_available() -> bool:
    """True when a Vulkan driver (ICD) is installed, which the viewer needs to start."""
    if os.environ.get("VK_ICD_FILENAMES") or os.environ.get("VK_DRIVER_FILES"):
        return True
    return any(Path(folder).glob("*.json") for folder in _ICD_FOLDERS if Path(folder).is_dir())


@dataclass(frozen=True)
class ViewReport:
    """One view of the recording's blueprint, as the viewer built it.

    Attributes
    ----------
    view_class, name, origin
        The view's kind (``3D``, ``TimeSeries``, ``BarChart``, ``TextDocument``, ...), title and origin.
    reports
        What the viewer could not visualise in it (empty when the view is healthy).
    """

    view_class: str
    name: str
    origin: str
    reports: tuple[str, ...]


@dataclass(frozen=True)
class ViewerReport:
    """What the viewer made of one recording.

    Attributes
    ----------
    path
        The recording.
    n_stores
        Recordings the viewer loaded from the file (0: it could not load it).
    views
        The views the viewer shows (its blueprint for the recording's application id: a file without
        a blueprint of its own gets the last one the viewer had for that id).
    errors
        Every ERROR the viewer logged while loading and showing the file.
    screenshot
        The PNG of the whole viewer, if one was asked for.
    """

    path: Path
    n_stores: int
    views: tuple[ViewReport, ...]
    errors: tuple[str, ...]
    screenshot: Path | None

    @property
    def opened(self) -> bool:
        """The file loaded and the viewer logged no error."""
        return self.n_stores > 0 and not self.errors

    def describe(self) -> str:
        """A few lines for a failure message or a log."""
        lines = [f"{self.path.name}: {self.n_stores} store(s), {len(self.views)} view(s), {len(self.errors)} error(s)"]
        lines += [f"  error: {error}" for error in self.errors]
        lines += [
            f"  {view.view_class} {view.name!r} ({view.origin}): {view.reports}" for view in self.views if view.reports
        ]
        return "\n".join(lines)


def _first_record(message: str) -> str:
    """A logged message without the log lines the viewer's captured output appends to it (ANSI-coloured)."""
    return message.split("\x1b[", 1)[0].strip()


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


class HeadlessViewer:
    """A rerun viewer with no window; use as a context manager.

    Parameters
    ----------
    port
        gRPC port of the viewer (default: a free one, so that several viewers can run at once).
    timeout_s
        How long to wait for a file to load, s.
    settle_s
        Extra time after the first painted frame, for a screenshot whose views show all their data
        (0 for a check of the logs only; the first frame is the event waited for), s.
    """

    def __init__(self, port: int | None = None, *, timeout_s: float = 60.0, settle_s: float = 0.0) -> None:
        self.port = port or _free_port()
        self.timeout_s = timeout_s
        self.settle_s = settle_s
        self._client: Any = None
        self._last_log = -1

    def __enter__(self) -> HeadlessViewer:
        os.environ.setdefault("XDG_RUNTIME_DIR", tempfile.mkdtemp(prefix="foilfsi-viewer-"))
        from rerun.experimental import ViewerClient

        executable = Path(sys.executable).with_name("rerun")
        self._client = ViewerClient.spawn(
            headless=True,
            port=self.port,
            hide_welcome_screen=True,
            executable_path=str(executable) if executable.exists() else None,
        )
        self._last_log = max((entry.sequence for entry in self._client.get_logs()), default=-1)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._client is not None:
            self._client.quit()
            self._client = None

    def look(self, path: str | Path, screenshot: str | Path | None = None) -> ViewerReport:
        """Open ``path``, wait for it, read the views and the errors, save the screenshot, close it."""
        if self._client is None:
            raise RuntimeError("use HeadlessViewer as a context manager")
        recording = Path(path).resolve()
        opened = self._client.open(str(recording))
        deadline = time.monotonic() + self.timeout_s
        while self._client.get_state().loading and time.monotonic() < deadline:
            time.sleep(0.2)
        # A painted frame is the event to wait for: the viewer has then built its tables (where a bad
        # schema fails) and laid the views out. save_screenshot blocks until the frame is painted.
        target = Path(screenshot) if screenshot is not None else Path(tempfile.mkdtemp()) / "frame.png"
        target.parent.mkdir(parents=True, exist_ok=True)
        self._client.save_screenshot(str(target.resolve()))
        if self.settle_s:
            time.sleep(self.settle_s)  # only for the picture: the views' data streams in after the layout
            if screenshot is not None:
                self._client.save_screenshot(str(target.resolve()))
        if screenshot is None:
            target.unlink(missing_ok=True)
            target.parent.rmdir()
        state = self._client.get_state()
        logs = self._client.get_logs(after_sequence=self._last_log if self._last_log >= 0 else None)
        self._last_log = max((entry.sequence for entry in logs), default=self._last_log)
        views = tuple(
            ViewReport(view.view_class, view.name, view.origin, tuple(str(report) for report in view.reports))
            for view in sorted(state.views, key=lambda view: view.name)
        )
        errors = tuple(f"{entry.target}: {_first_record(entry.message)}" for entry in logs if entry.level == "ERROR")
        self._client.close("all")
        return ViewerReport(
            path=recording,
            n_stores=len(opened.store_ids),
            views=views,
            errors=errors,
            screenshot=Path(screenshot) if screenshot is not None else None,
        )
