"""Reading TOML files with errors that name the file and the field.

:class:`Table` wraps one parsed TOML table and knows its dotted path, so every accessor can
raise an :class:`~fpc_verify.errors.InputError` pointing at the exact key.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fpc_verify.errors import InputError
from fpc_verify.limits import clip, exceeded, limit
from fpc_verify.model.files import check_nesting, parse_limited, read_text_limited

_MISSING = object()


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file; a missing, oversized, non-regular or malformed file is an InputError.

    Limits (``docs/file-format.md``): ``max_toml_bytes``, ``max_literal_digits`` (checked on the
    text, before ``tomllib`` converts a literal) and ``max_nesting``.
    """
    return _loads(read_text_limited(path, "max_toml_bytes"), str(path), "")


def _loads(text: str, source: str, field: str) -> dict[str, Any]:
    data = parse_limited(text, source, field, "TOML", tomllib.loads)
    check_nesting(data, source, field)
    return data


@dataclass(frozen=True)
class Table:
    """A TOML table with its file and dotted path, for precise error messages."""

    data: Mapping[str, Any]
    source: str
    path: str = ""

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def error(self, name: str, problem: str) -> InputError:
        return InputError(self.source, self.key(name), problem)

    def has(self, name: str) -> bool:
        return name in self.data

    def get(self, name: str, default: Any = _MISSING) -> Any:
        if name not in self.data and default is _MISSING:
            raise self.error(name, "missing field")
        return self.data.get(name, default)

    def table(self, name: str, default: Any = _MISSING, keys: set[str] | None = None) -> Table:
        """The sub-table ``name``; with ``keys``, a key it has beyond those is an error."""
        value = self.get(name, {} if default is not _MISSING else _MISSING)
        if not isinstance(value, Mapping):
            raise self.error(name, "expected a table")
        tab = Table(value, self.source, self.key(name))
        if keys is not None:
            tab.unknown_keys(keys)
        return tab

    def string(self, name: str, default: Any = _MISSING, choices=None) -> str:
        value = self.get(name, default)
        if not isinstance(value, str):
            raise self.error(name, f"expected a string, got {type(value).__name__}")
        if choices is not None and value not in choices:
            raise self.error(
                name, f"must be one of {', '.join(map(repr, choices))}, got {clip(repr(value))}"
            )
        return value

    def number(self, name: str, default: Any = _MISSING, positive=False, nonneg=False) -> float:
        value = self.get(name, default)
        return check_number(value, self.source, self.key(name), positive, nonneg)

    def list(self, name: str, length: int | None = None, default: Any = _MISSING) -> list:
        value = self.get(name, default)
        if not isinstance(value, list):
            raise self.error(name, f"expected a list, got {type(value).__name__}")
        if length is not None and len(value) != length:
            raise self.error(name, f"wrong shape: expected {length} entries, got {len(value)}")
        return value

    def numbers(self, name: str, length: int | None = None, positive=False, nonneg=False):
        values = self.list(name, length)
        return [
            check_number(v, self.source, f"{self.key(name)}[{i}]", positive, nonneg)
            for i, v in enumerate(values)
        ]

    def unknown_keys(self, allowed: set[str]) -> None:
        extra = sorted(set(self.data) - allowed)
        if extra:
            raise self.error(extra[0], f"unknown field (allowed: {', '.join(sorted(allowed))})")


def check_number(value: Any, source: str, field: str, positive=False, nonneg=False) -> float:
    """A finite real number within ``max_magnitude`` (ints are checked before ``float()``)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(source, field, f"expected a number, got {type(value).__name__}")
    big = limit("max_magnitude")
    if isinstance(value, int) and abs(value) > big:
        raise exceeded(source, field, "number too large", "max_magnitude")
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise InputError(source, field, "must be finite")
    if abs(value) > big:
        raise exceeded(source, field, f"|{value:g}| is too large", "max_magnitude")
    if positive and value <= 0:
        raise InputError(source, field, f"must be positive, got {value:g}")
    if nonneg and value < 0:
        raise InputError(source, field, f"must not be negative, got {value:g}")
    return value
