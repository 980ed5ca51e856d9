"""Screenshots of the compare and suite recordings in the rerun viewer, for the README.

    python docs/make_screenshots.py [--compare DIR] [--suite DIR] [--quick]

With ``--compare DIR`` (``--suite DIR``) it takes the recording of an earlier ``foilfsi compare``
(``foilfsi compare --suite``) run in DIR; otherwise it runs the command first, into a temporary folder
(``--quick`` runs the quick variants: minutes instead of half an hour for the suite). The screenshots are
taken by the real viewer, headless (`foilfsi.viewer.HeadlessViewer`; it needs a Vulkan driver, e.g.
``apt-get install -y mesa-vulkan-drivers``), and written to docs/compare_recording.png and
docs/suite_recording.png. The script exits 1 if the viewer logs an error for either file.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent


def _recording(folder: Path | None, name: str, command: list[str], scratch: Path) -> Path:
    if folder is None:
        folder = scratch / name.removesuffix(".rrd")
        subprocess.run([sys.executable, "-m", "foilfsi.cli", *command, "--out", str(folder)], check=True)
    path = folder / name
    if not path.is_file():
        raise SystemExit(f"make_screenshots: no {name} in {folder}")
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--compare", type=Path, default=None, metavar="DIR", help="output folder of foilfsi compare")
    parser.add_argument("--suite", type=Path, default=None, metavar="DIR", help="output folder of compare --suite")
    parser.add_argument("--quick", action="store_true", help="run the quick variants when a folder is not given")
    args = parser.parse_args()
    from foilfsi.viewer import HeadlessViewer, vulkan_available

    if not vulkan_available():
        print("make_screenshots: no Vulkan driver; install one, e.g. apt-get install -y mesa-vulkan-drivers")
        return 2
    quick = ["--quick"] if args.quick else []
    with tempfile.TemporaryDirectory(prefix="foilfsi-screenshots-") as scratch:
        recordings = {
            "compare_recording.png": _recording(args.compare, "compare.rrd", ["compare", *quick], Path(scratch)),
            "suite_recording.png": _recording(args.suite, "suite.rrd", ["compare", "--suite", *quick], Path(scratch)),
        }
        failed = False
        with HeadlessViewer(settle_s=6.0) as viewer:
            for png, path in recordings.items():
                report = viewer.look(path, DOCS / png)
                print(report.describe())
                failed |= not report.opened
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
