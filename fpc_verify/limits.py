"""Input limits: every bound on the size of an input, checked before the work it would cost.

Each limit has a name; the error line of a violated limit names it, e.g.
``error: robot.toml: dynamics.H[0][0]: expression has 20001 characters (limit max_expr_chars =
10000)``. ``docs/file-format.md`` has the table of all of them (kept in sync by
``tests/hostile/test_guard.py``).

The values are far above what a real robot, scenario or certificate needs and far below what
would exhaust time or memory (or reach Python's recursion limit and its 4300-digit limit on
integer-to-text conversion).
"""

from __future__ import annotations

from fpc_verify.errors import InputError

#: name -> value. ``docs/file-format.md`` has the table of what each one bounds (its rows name
#: these values; ``tests/hostile/test_guard.py`` keeps the two in sync).
LIMITS: dict[str, int | float] = {
    "max_toml_bytes": 1 << 20,
    "max_certificate_bytes": 16 << 20,
    "max_nesting": 32,
    "max_expr_chars": 10_000,
    "max_expr_depth": 50,
    "max_literal_digits": 100,
    "max_literal_exponent": 300,
    "max_exponent": 64,
    "max_magnitude": 1e15,
    "max_number_bits": 2048,
    "max_unit_power": 12,
    "max_option_chars": 100_000,
    "max_samples": 1_000_000,
    "max_steps": 1_000_000,
    "max_substeps": 1_000,
}


def limit(name: str) -> int | float:
    """The value of the limit ``name``."""
    return LIMITS[name]


def shown(name: str) -> str:
    """The value of the limit ``name`` as the error lines and the docs print it (``1_000``)."""
    v = LIMITS[name]
    return f"{v:g}" if isinstance(v, float) else f"{v:,}".replace(",", "_")


def exceeded(source: str, field: str, what: str, name: str) -> InputError:
    """The error for a violated limit: ``FIELD: WHAT (limit NAME = VALUE)``."""
    return InputError(source, field, f"{what} (limit {name} = {shown(name)})")


def clip(text: str, width: int = 80) -> str:
    """``text`` cut to about ``width`` characters for an error line (a huge input stays short)."""
    text = str(text)
    return text if len(text) <= width else f"{text[: width - 20]}...({len(text)} characters)"
