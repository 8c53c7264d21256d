"""Jinja2 environments shared by the HTML and LaTeX views; templates are package data."""

from __future__ import annotations

import math
from importlib import resources

import jinja2

PACKAGE = "fpc_verify.report"


def _load(name: str):
    res = resources.files(PACKAGE).joinpath("templates", name)
    if not res.is_file():
        return None
    return res.read_text(encoding="utf-8"), None, lambda: True


def loader() -> jinja2.BaseLoader:
    """Templates read through :mod:`importlib.resources` (works from a wheel or a zip)."""
    return jinja2.FunctionLoader(_load)


def num(v, digits: int = 6) -> str:
    """A number for a table cell: 6 significant digits; None is 'n/a'; lists bracketed."""
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            return "n/a"
        if v.is_integer() and abs(v) < 1e9:  # 1024000 counts, not 1.024e+06
            return str(int(v))
        text = f"{v:.{digits}g}"
        return "0" if text in ("-0", "0") else text
    if isinstance(v, list | tuple):
        return "[" + ", ".join(num(x, digits) for x in v) + "]"
    return str(v)
