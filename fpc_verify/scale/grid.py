"""Sweep points: ``FIELD=SPEC`` parsing, grids, random designs, and per-point ``--set`` overrides.

FIELD is any scenario field ``--set`` accepts (``gains.K_D``, ``environment.K_e``,
``workspace.q1``), optionally one entry of a list field (``gains.M_E[1]``, 0-based). A scalar
value for a list field sets every entry (``gains.K_D=3`` means ``[3, 3]`` on a 2-D task).
SPEC is ``lo:hi:n`` (n values, linear), ``lo:hi:n:log`` (n values, geometric) or a TOML list
(``[1, 2, 5]``, each entry a value of the field).
"""

from __future__ import annotations

import copy
import itertools
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from fpc_verify.errors import InputError
from fpc_verify.model.scenario_input import parse_value
from fpc_verify.model.tomlio import read_toml

_FIELD = re.compile(r"^([A-Za-z_][A-Za-z_0-9]*(?:\.[A-Za-z_][A-Za-z_0-9]*)+)(?:\[(\d+)\])?$")

#: Grid sizes above this are refused (bounded time and memory on bad input).
MAX_POINTS = 1_000_000


@dataclass(frozen=True)
class Axis:
    """One swept field: its name, the values of a grid, and the range/scale of a random design."""

    field: str
    values: tuple[Any, ...]
    lo: float | None = None
    hi: float | None = None
    log: bool = False

    @property
    def key(self) -> str:
        return self.field.split("[")[0]

    @property
    def index(self) -> int | None:
        m = _FIELD.match(self.field)
        return None if m.group(2) is None else int(m.group(2))

    def sample(self, rng: np.random.Generator, n: int) -> list[Any]:
        """n random values: uniform (log-uniform for ``:log``) in [lo, hi], or picks of a list."""
        if self.lo is None:
            return [self.values[i] for i in rng.integers(0, len(self.values), n)]
        if self.log:
            return [float(v) for v in np.exp(rng.uniform(math.log(self.lo), math.log(self.hi), n))]
        return [float(v) for v in rng.uniform(self.lo, self.hi, n)]


def parse_axis(text: str) -> Axis:
    """``gains.K_D=0.5:20:10:log`` -> :class:`Axis`."""
    field, sep, spec = text.partition("=")
    field, spec = field.strip(), spec.strip()
    if not sep or not _FIELD.match(field):
        raise InputError("command line", "--grid", f"expected section.key[i]=SPEC, got {text!r}")
    flag = f"--grid {field}"
    if spec.startswith("["):
        vals = parse_value(spec, "command line", flag)
        if not isinstance(vals, list) or not vals:
            raise InputError("command line", flag, "expected a non-empty list of values")
        return Axis(field, tuple(vals))
    parts = spec.split(":")
    if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] != "log"):
        raise InputError("command line", flag, f"expected lo:hi:n[:log] or a list, got {spec!r}")
    try:
        lo, hi = float(parts[0]), float(parts[1])
        n = int(parts[2])
    except ValueError:
        raise InputError("command line", flag, f"lo, hi numbers, n an integer: {spec!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or n < 1 or n > MAX_POINTS:
        raise InputError("command line", flag, f"need finite lo, hi and 1 <= n <= {MAX_POINTS}")
    if n > 1 and not lo < hi:
        raise InputError("command line", flag, f"need lo < hi, got {lo:g} >= {hi:g}")
    log = len(parts) == 4
    if log and not lo > 0:
        raise InputError("command line", flag, "a log scale needs lo > 0")
    if n == 1:
        vals = (lo,)
    elif log:
        vals = tuple(float(v) for v in np.geomspace(lo, hi, n))
    else:
        vals = tuple(float(v) for v in np.linspace(lo, hi, n))
    return Axis(field, vals, lo, hi, log)


def design(axes: list[Axis], random: int | None = None, seed: int = 0) -> list[dict[str, Any]]:
    """The points: the full grid (cartesian product, first axis slowest), or ``random`` points."""
    if not axes:
        raise InputError("command line", "--grid", "give at least one FIELD=SPEC")
    names = [a.field for a in axes]
    if len(set(names)) != len(names):
        raise InputError("command line", "--grid", "a field is given twice")
    if random is not None:
        if not 1 <= random <= MAX_POINTS:
            raise InputError("command line", "--random", f"need 1 <= N <= {MAX_POINTS}")
        rng = np.random.default_rng(seed)
        cols = [a.sample(rng, random) for a in axes]
        return [dict(zip(names, vals, strict=True)) for vals in zip(*cols, strict=True)]
    size = math.prod(len(a.values) for a in axes)
    if size > MAX_POINTS:
        raise InputError("command line", "--grid", f"{size} points (at most {MAX_POINTS})")
    return [dict(zip(names, p, strict=True)) for p in itertools.product(*(a.values for a in axes))]


def _toml(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float | np.floating | np.integer):
        return repr(float(v)) if isinstance(v, float | np.floating) else str(int(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    raise InputError("command line", "--grid", f"cannot write {v!r} as a TOML value")


def _get(data: dict, dotted: str) -> Any:
    node: Any = data
    for p in dotted.split("."):
        if not isinstance(node, dict) or p not in node:
            return None
        node = node[p]
    return node


def overrides(scenario_path: str, point: dict[str, Any], base: list[str] = ()) -> list[str]:
    """``--set`` strings that apply ``point`` on top of the file (and the ``base`` overrides).

    Indexed fields and scalars for list fields are resolved against the file's current value,
    so the result is the whole list, e.g. ``gains.M_E[1]=12`` -> ``gains.M_E=[11.5, 12.0]``.
    """
    from fpc_verify.model.scenario_input import _set_override  # the same parser --set uses

    data = copy.deepcopy(read_toml(scenario_path))
    for item in base:
        _set_override(data, item)
    out = list(base)
    for field, value in point.items():
        ax_key = field.split("[")[0]
        m = _FIELD.match(field)
        idx = None if m.group(2) is None else int(m.group(2))
        cur = _get(data, ax_key)
        if idx is not None:
            if not isinstance(cur, list) or idx >= len(cur):
                raise InputError(
                    scenario_path, ax_key, f"{field}: not a list with an entry {idx} in the file"
                )
            new: Any = list(cur)
            new[idx] = value
        elif isinstance(cur, list) and not isinstance(value, list):
            new = [value] * len(cur)
        else:
            new = value
        item = f"{ax_key}={_toml(new)}"
        _set_override(data, item)
        out.append(item)
    return out
