"""Validation of parsed TOML tables: typed getters that name the field and the expected range.

A `TableReader` wraps one TOML table with its dotted path. Each getter consumes a key; `finish()`
rejects the keys nobody asked for, so a typo in a case file is an error rather than a silent default.
Every failure is an `InputError` whose message starts with the dotted key.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Iterator, Mapping
from typing import Any, TypeVar

from foiltools.errors import InputError

__all__ = ["REQUIRED", "TableReader"]

EnumType = TypeVar("EnumType", bound=enum.Enum)


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()


def _type_name(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, Mapping):
        return "a table"
    return type(value).__name__


def _range_text(minimum: float | None, maximum: float | None, exclusive_minimum: bool) -> str:
    low = "" if minimum is None else (f"> {minimum:g}" if exclusive_minimum else f">= {minimum:g}")
    high = "" if maximum is None else f"<= {maximum:g}"
    return " and ".join(part for part in (low, high) if part) or "finite"


class TableReader:
    """Typed, range-checked access to one TOML table.

    Parameters
    ----------
    table
        The parsed table (a mapping).
    path
        Dotted path of the table in the document ("" for the root).
    """

    def __init__(self, table: Any, path: str = "") -> None:
        if not isinstance(table, Mapping):
            raise InputError(path or "case", f"expected a table, got {_type_name(table)}")
        self._table = table
        self._path = path
        self._used: set[str] = set()

    @property
    def path(self) -> str:
        """Dotted path of this table."""
        return self._path

    def key_path(self, key: str) -> str:
        """Dotted path of a key of this table."""
        return f"{self._path}.{key}" if self._path else key

    def __contains__(self, key: str) -> bool:
        return key in self._table

    def keys(self) -> Iterator[str]:
        """The keys present in the table."""
        return iter(self._table.keys())

    def _get(self, key: str, default: Any) -> Any:
        self._used.add(key)
        if key in self._table:
            return self._table[key]
        if default is REQUIRED:
            raise InputError(self.key_path(key), "required key is missing")
        return default

    def number(
        self,
        key: str,
        default: Any = REQUIRED,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        exclusive_minimum: bool = False,
        unit: str = "",
    ) -> float:
        """A finite real number within [minimum, maximum] (or (minimum, maximum] when exclusive)."""
        value = self._get(key, default)
        return self.check_number(self.key_path(key), value, minimum, maximum, exclusive_minimum, unit)

    @staticmethod
    def check_number(
        name: str,
        value: Any,
        minimum: float | None = None,
        maximum: float | None = None,
        exclusive_minimum: bool = False,
        unit: str = "",
    ) -> float:
        """Validate one number against a range; return it as float."""
        expected = f"a number {_range_text(minimum, maximum, exclusive_minimum)}{(' ' + unit) if unit else ''}"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise InputError(name, f"expected {expected}, got {_type_name(value)} {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise InputError(name, f"expected {expected}, got {value!r}")
        too_low = minimum is not None and (value <= minimum if exclusive_minimum else value < minimum)
        too_high = maximum is not None and value > maximum
        if too_low or too_high:
            raise InputError(name, f"expected {expected}, got {value:g}")
        return value

    def integer(
        self, key: str, default: Any = REQUIRED, *, minimum: int | None = None, maximum: int | None = None
    ) -> int:
        """An integer within [minimum, maximum]."""
        value = self._get(key, default)
        expected = f"an integer {_range_text(minimum, maximum, False)}"
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(self.key_path(key), f"expected {expected}, got {_type_name(value)} {value!r}")
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            raise InputError(self.key_path(key), f"expected {expected}, got {value}")
        return value

    def boolean(self, key: str, default: Any = REQUIRED) -> bool:
        """True or false."""
        value = self._get(key, default)
        if not isinstance(value, bool):
            raise InputError(self.key_path(key), f"expected true or false, got {_type_name(value)} {value!r}")
        return value

    def string(self, key: str, default: Any = REQUIRED, *, choices: tuple[str, ...] | None = None) -> str:
        """A string, optionally one of ``choices``."""
        value = self._get(key, default)
        if not isinstance(value, str):
            raise InputError(self.key_path(key), f"expected a string, got {_type_name(value)} {value!r}")
        if choices is not None and value not in choices:
            raise InputError(
                self.key_path(key), f"expected one of {', '.join(repr(c) for c in choices)}, got {value!r}"
            )
        return value

    def choice(self, key: str, enum_type: type[EnumType], default: Any = REQUIRED) -> EnumType:
        """One of an enum's values, given as its string value."""
        fallback = default.value if isinstance(default, enum.Enum) else default
        text = self.string(key, fallback, choices=tuple(str(member.value) for member in enum_type))
        return enum_type(text)

    def numbers(
        self,
        key: str,
        default: Any = REQUIRED,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        exclusive_minimum: bool = False,
        length: int | None = None,
        min_length: int = 1,
        unit: str = "",
    ) -> tuple[float, ...]:
        """An array of numbers, each within the range."""
        value = self._get(key, default)
        name = self.key_path(key)
        if not isinstance(value, list):
            raise InputError(name, f"expected an array of numbers, got {_type_name(value)} {value!r}")
        if length is not None and len(value) != length:
            raise InputError(name, f"expected an array of {length} numbers, got {len(value)}")
        if len(value) < min_length:
            raise InputError(name, f"expected at least {min_length} numbers, got {len(value)}")
        return tuple(
            self.check_number(f"{name}[{i}]", item, minimum, maximum, exclusive_minimum, unit)
            for i, item in enumerate(value)
        )

    def table(self, key: str, required: bool = False) -> TableReader:
        """A sub-table (an empty one when absent and not required)."""
        value = self._get(key, REQUIRED if required else {})
        return TableReader(value, self.key_path(key))

    def tables(self, key: str, default: Any = REQUIRED, *, min_length: int = 1) -> list[TableReader]:
        """An array of tables."""
        value = self._get(key, default)
        name = self.key_path(key)
        if not isinstance(value, list):
            raise InputError(name, f"expected an array of tables, got {_type_name(value)}")
        if len(value) < min_length:
            raise InputError(name, f"expected at least {min_length} entries, got {len(value)}")
        return [TableReader(item, f"{name}[{i}]") for i, item in enumerate(value)]

    def subtables(self) -> list[tuple[str, TableReader]]:
        """Every key of this table read as a named sub-table (e.g. ``[materials.NAME]``)."""
        out = []
        for key in list(self._table.keys()):
            if not isinstance(key, str) or not key:
                raise InputError(self._path, f"expected non-empty names, got {key!r}")
            out.append((key, self.table(key, required=True)))
        return out

    def finish(self) -> None:
        """Reject keys that were not read."""
        unknown = sorted(str(k) for k in self._table.keys() if k not in self._used)
        if unknown:
            known = sorted(self._used)
            hint = f"; known keys here: {', '.join(known)}" if known else ""
            raise InputError(self.key_path(unknown[0]), f"unknown key{hint}")
