"""Input limits: every bound on the size of an input, checked before the work it would cost.

Each limit has a name; the error line of a violated limit names it, e.g.
``error: robot.toml: dynamics.H[0][0]: expression has 20001 characters (limit max_expr_chars =
10000)``. ``docs/file-format.md`` has the table of all of them (kept in sync by
``tests/hostile/test_limits_doc.py``).

The values are far above what a real robot, scenario or certificate needs and far below what
would exhaust time or memory (or reach Python's recursion limit and its 4300-digit limit on
integer-to-text conversion).
"""

from __future__ import annotations

from dataclasses import dataclass

from fpc_verify.errors import InputError


@dataclass(frozen=True)
class Limit:
    name: str
    value: int | float
    what: str

    def text(self) -> str:
        v = self.value
        shown = f"{v:g}" if isinstance(v, float) else (f"{v:,}".replace(",", "_"))
        return f"limit {self.name} = {shown}"


_ALL = (
    Limit("max_toml_bytes", 1 << 20, "size of a robot or scenario file (1 MiB)"),
    Limit("max_certificate_bytes", 16 << 20, "size of a certificate file (16 MiB)"),
    Limit("max_nesting", 32, "nesting depth of TOML/JSON arrays and tables, and of --set values"),
    Limit("max_expr_chars", 10_000, "characters of one expression"),
    Limit("max_expr_depth", 50, "nesting depth of an expression (parentheses, calls, signs)"),
    Limit("max_literal_digits", 100, "digits of any number literal (file, expression, option)"),
    Limit(
        "max_literal_exponent",
        300,
        "abs(E) of a literal 1.5eE, and log10 of the absolute value of a power of numbers",
    ),
    Limit("max_exponent", 64, "abs(exponent) of a power in an expression (x^64)"),
    Limit("max_magnitude", 1e15, "absolute value of every number, after unit conversion"),
    Limit("max_number_bits", 2048, "bits of numerator/denominator of an exact number"),
    Limit("max_unit_power", 12, "abs(power) of a unit factor (mm^3)"),
    Limit("max_option_chars", 100_000, "characters of one command-line value"),
    Limit("max_samples", 1_000_000, "--samples, --certify-samples (10^6 samples: ~0.6 GB, ~1 min)"),
    Limit("max_steps", 1_000_000, "simulation duration / sample_time (sample steps)"),
    Limit("max_substeps", 1_000, "simulation substeps per sample step"),
)
LIMITS: dict[str, Limit] = {lim.name: lim for lim in _ALL}


def limit(name: str) -> int | float:
    """The value of the limit ``name``."""
    return LIMITS[name].value


def exceeded(source: str, field: str, what: str, name: str) -> InputError:
    """The error for a violated limit: ``FIELD: WHAT (limit NAME = VALUE)``."""
    return InputError(source, field, f"{what} ({LIMITS[name].text()})")


def check_count(value: int, source: str, field: str, name: str, lo: int = 1) -> int:
    """An integer option such as ``--samples``: ``lo <= value <= limit``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(source, field, f"expected an integer, got {type(value).__name__}")
    if value < lo:
        raise InputError(source, field, f"must be an integer >= {lo}, got {value}")
    if value > LIMITS[name].value:
        raise exceeded(source, field, f"{value} is too large", name)
    return value


def clip(text: str, width: int = 80) -> str:
    """``text`` cut to about ``width`` characters for an error line (a huge input stays short)."""
    text = str(text)
    return text if len(text) <= width else f"{text[: width - 20]}...({len(text)} characters)"


def markdown_table() -> str:
    """The limits as a Markdown table (the one in ``docs/file-format.md``)."""
    rows = ["| limit | value | bounds |", "|---|---|---|"]
    for lim in _ALL:
        rows.append(f"| `{lim.name}` | {lim.text().split(' = ')[1]} | {lim.what} |")
    return "\n".join(rows)
