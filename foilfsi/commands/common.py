"""Helpers shared by the command modules."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from coupling.interfaces import StructuralModelKind
from foiltools.files import to_jsonable

__all__ = ["MODEL_WORDS", "add_case_argument", "print_json"]

#: The words of ``--model``: the values of `coupling.interfaces.StructuralModelKind` (1d beam, 3d model).
MODEL_WORDS = tuple(kind.value for kind in StructuralModelKind)


def add_case_argument(parser: argparse.ArgumentParser) -> None:
    """The ``--case`` option: an embedded case name or a TOML file (default: the seed paper's foil)."""
    parser.add_argument(
        "--case",
        default=None,
        metavar="CASE",
        help="embedded case name or path to a TOML case file (default: ifremer-naca0015)",
    )


def print_json(data: Any) -> None:
    """Print one JSON object on stdout."""
    json.dump(to_jsonable(data), sys.stdout, indent=2)
    sys.stdout.write("\n")
