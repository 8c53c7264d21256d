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

_MISSING = object()


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file; a missing or malformed file is an :class:`InputError`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(str(path), "", "no such file") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise InputError(str(path), "", f"cannot read: {exc.__class__.__name__}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(path), "", f"malformed TOML: {exc}") from None


def parse_value(text: str, source: str, field: str) -> Any:
    """A TOML value written on the command line (``[0.1, 0.1]``, ``2.5``, ``"deg"``).

    A bare word that is not valid TOML is taken as a string, so ``--set env.type=plane`` works.
    """
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        if text.replace("_", "").replace("-", "").isalnum():
            return text
        raise InputError(source, field, f"not a TOML value: {text!r}") from None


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
        if name not in self.data:
            if default is _MISSING:
                raise self.error(name, "missing field")
            return default
        return self.data[name]

    def table(self, name: str, default: Any = _MISSING) -> Table:
        value = self.get(name, {} if default is not _MISSING else _MISSING)
        if not isinstance(value, Mapping):
            raise self.error(name, "expected a table")
        return Table(value, self.source, self.key(name))

    def string(self, name: str, default: Any = _MISSING, choices=None) -> str:
        value = self.get(name, default)
        if not isinstance(value, str):
            raise self.error(name, f"expected a string, got {type(value).__name__}")
        if choices is not None and value not in choices:
            raise self.error(name, f"must be one of {', '.join(map(repr, choices))}, got {value!r}")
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

    def numbers(
        self,
        name: str,
        length: int | None = None,
        default: Any = _MISSING,
        positive=False,
        nonneg=False,
    ) -> list[float]:
        values = self.list(name, length, default)
        return [
            check_number(v, self.source, f"{self.key(name)}[{i}]", positive, nonneg)
            for i, v in enumerate(values)
        ]

    def unknown_keys(self, allowed: set[str]) -> None:
        extra = sorted(set(self.data) - allowed)
        if extra:
            raise self.error(extra[0], f"unknown field (allowed: {', '.join(sorted(allowed))})")


def check_number(value: Any, source: str, field: str, positive=False, nonneg=False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(source, field, f"expected a number, got {type(value).__name__}")
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise InputError(source, field, "must be finite")
    if positive and value <= 0:
        raise InputError(source, field, f"must be positive, got {value:g}")
    if nonneg and value < 0:
        raise InputError(source, field, f"must not be negative, got {value:g}")
    return value
