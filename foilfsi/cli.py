"""The ``foilfsi`` command line (argparse; one module per command in `foilfsi.commands`).

Exit codes (docs/cli.md): 0 success, 2 bad input (one line on stderr naming what to fix),
3 non-convergence, 1 any other failure, 130 interrupted (Ctrl-C), 143 terminated (SIGTERM).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import traceback
from collections.abc import Sequence
from importlib import metadata
from typing import NoReturn

from foiltools.errors import ConvergenceError, InputError

__all__ = ["COMMAND_MODULES", "build_parser", "main"]

# Each module defines ``register(subparsers)``, which adds its sub-command with
# ``set_defaults(run=callable)``; the callable takes the parsed arguments and returns the exit code.
# Modules must stay light at import: heavy imports go inside the run function.
COMMAND_MODULES = (
    "foilfsi.commands.case_show",
    "foilfsi.commands.section",
    "foilfsi.commands.structure",
    "foilfsi.commands.flow",
    "foilfsi.commands.convergence",
    "foilfsi.commands.fsi",
    "foilfsi.commands.compare",
    "foilfsi.commands.sweep",
)

EXIT_OK, EXIT_FAILURE, EXIT_BAD_INPUT, EXIT_NOT_CONVERGED, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


class _OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _version() -> str:
    try:
        return metadata.version("foilfsi")
    except metadata.PackageNotFoundError:
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    """The full parser, with every registered command."""
    parser = _OneLineParser(
        prog="foilfsi",
        description="Static hydroelastic response of composite hydrofoils: 1D equivalent beam vs 3D FE, "
        "coupled to a free-surface panel method.",
    )
    parser.add_argument("--version", action="version", version=f"foilfsi {_version()}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_OneLineParser)
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # --help, --version and usage errors
        return int(stop.code or 0)
    if getattr(args, "run", None) is None:
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    from foilfsi.interruption import handle_stop_signals

    try:
        with handle_stop_signals():
            return int(args.run(args) or 0)
    except InputError as error:
        print(f"foilfsi: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ConvergenceError as error:
        print(f"foilfsi: not converged: {error}", file=sys.stderr)
        return EXIT_NOT_CONVERGED
    except BrokenPipeError:  # e.g. piped into `head`: not an error of ours
        sys.stdout = open(os.devnull, "w")
        return EXIT_OK
    except KeyboardInterrupt as error:  # Ctrl-C (SIGINT) or SIGTERM: foilfsi.interruption
        print("foilfsi: interrupted; finished results were kept, no partial file was written", file=sys.stderr)
        return int(getattr(error, "exit_code", EXIT_INTERRUPTED))
    except Exception as error:  # a bug: say so in one line, the traceback on request
        if os.environ.get("FOILFSI_TRACEBACK"):
            traceback.print_exc()
        print(
            f"foilfsi: internal error: {type(error).__name__}: {error} (set FOILFSI_TRACEBACK=1 for the traceback)",
            file=sys.stderr,
        )
        return EXIT_FAILURE


if __name__ == "__main__":
    sys.exit(main())
