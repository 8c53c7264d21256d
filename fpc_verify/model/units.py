"""Units of the robot and scenario files: every number with a dimension states its unit.

A unit is a product of base units with integer powers, e.g. ``"N*m*s^2/rad"``. Each value is
converted to SI (radians for angles) by an exact factor, so ``deg`` is ``pi/180`` exactly.
Nothing is guessed: an unknown unit is an error.
"""

from __future__ import annotations

import re

import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.limits import clip, exceeded, limit

#: base unit -> exact factor to SI
BASE: dict[str, sp.Expr] = {
    "1": sp.Integer(1),
    "m": sp.Integer(1),
    "mm": sp.Rational(1, 1000),
    "cm": sp.Rational(1, 100),
    "kg": sp.Integer(1),
    "g": sp.Rational(1, 1000),
    "s": sp.Integer(1),
    "ms": sp.Rational(1, 1000),
    "N": sp.Integer(1),
    "rad": sp.Integer(1),
    "deg": sp.pi / 180,
    "rev": 2 * sp.pi,
    "J": sp.Integer(1),
}

_FACTOR = re.compile(r"^([A-Za-z1]+)(?:\^(-?\d+))?$")


def unit_factor(unit: object, source: str, field: str) -> sp.Expr:
    """Exact factor that converts a value in ``unit`` to SI.

    Examples
    --------
    >>> unit_factor("deg", "f.toml", "q0")
    pi/180
    >>> unit_factor("N*m*s^2/rad", "f.toml", "p")
    1
    """
    if not isinstance(unit, str) or not unit.strip():
        raise InputError(source, field, 'missing unit (state it, e.g. unit = "m")')
    text = unit.replace(" ", "").replace("·", "*")
    factor = sp.Integer(1)
    for i, part in enumerate(text.split("/")):
        for name in part.split("*"):
            m = _FACTOR.match(name)
            if not m or m.group(1) not in BASE:
                raise InputError(source, field, f"unknown unit {clip(unit)!r}")
            digits = (m.group(2) or "1").lstrip("-")
            if len(digits) > 3 or int(digits) > limit("max_unit_power"):  # mm^999999999 hangs
                raise exceeded(source, field, f"unit power in {clip(unit, 40)!r}", "max_unit_power")
            power = int(m.group(2) or 1)
            factor *= BASE[m.group(1)] ** (power if i == 0 else -power)
    return factor


ANGLE_UNITS = {"rad": sp.Integer(1), "deg": sp.pi / 180}
LENGTH_UNITS = {"m": sp.Integer(1), "mm": sp.Rational(1, 1000), "cm": sp.Rational(1, 100)}
#: the units of a joint value, and how an error names them: revolute joints, the others
_REVOLUTE = (ANGLE_UNITS, "an angle unit (rad or deg)")
_PRISMATIC = (LENGTH_UNITS, "a length unit (m, cm or mm)")


def per_joint(unit: object, n: int, source: str, field: str) -> tuple[list, list[str]]:
    """``unit`` once per joint (one unit for all ``n``, or a list of ``n``) and the field naming
    each (``field`` or ``field[i]``)."""
    if not isinstance(unit, list):
        return [unit] * n, [field] * n
    if len(unit) != n:
        raise InputError(source, field, f"wrong shape: expected {n} units, got {len(unit)}")
    return unit, [f"{field}[{i}]" for i in range(n)]


def joint_factors(
    unit: object, types: tuple[str, ...] | list[str], names: list[str], source: str, field: str
) -> list[sp.Expr]:
    """Per-joint factors to SI (rad for revolute, m for prismatic joints) of joint values.

    ``unit`` is one unit for every joint (``"deg"``) or a list with one unit per joint
    (``["deg", "deg", "mm"]``). A revolute joint takes ``rad`` or ``deg``, a prismatic joint
    ``m``, ``cm`` or ``mm``; an angle unit is never applied to a prismatic joint.
    """
    units, keys = per_joint(unit, len(types), source, field)
    out = []
    for u, key, kind, name in zip(units, keys, types, names, strict=True):
        table, allowed = _REVOLUTE if kind == "revolute" else _PRISMATIC
        if u not in table:
            hint = "" if isinstance(unit, list) else '; give one unit per joint, e.g. ["deg", "mm"]'
            raise InputError(source, key, f"{kind} joint {name} needs {allowed}, got {u!r}{hint}")
        out.append(table[u])
    return out
