"""Is a robot's model finite and real where the tool evaluates it?

An expression can be well formed and still be ``sqrt(q1 - 3)`` (complex for q1 < 3),
``1/(L1 - 0.35)`` with ``L1 = 0.35`` (division by zero once the parameter is substituted) or
``exp(1000*q1)`` (overflow). The parser refuses constants of that kind; what depends on q is
checked here, at the points the tool will use: the corners, the centre and a fixed set of
points of the scenario's workspace box (and ``q(0)``), or the configuration ``--q`` names.
Each failure is one :class:`~fpc_verify.errors.InputError` naming the robot file, the field
and the configuration, e.g. ``dynamics.H: H[0][0] is not finite at q = (0.1, 0.2) rad``.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np
import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.model.expr import check_constant

if TYPE_CHECKING:  # robot.py calls check_substituted: no import cycle at run time
    from fpc_verify.model.robot import Robot

#: random points of the box checked besides its corners and centre (fixed seed: reproducible)
BOX_POINTS = 64
_MAX_CORNERS = 256


#: the file field of each model part of an explicit robot (one derived from a DH table or
#: another description is blamed on that table: the field is its form)
_EXPLICIT = {"x": "kinematics.x", "H": "dynamics.H", "g": "dynamics.g", "F": "dynamics.friction"}


def _fields(robot: Robot) -> list[tuple[str, str, sp.Matrix]]:
    """(file field, matrix name, matrix) of the model parts read from the file."""
    form = robot.form
    return [(_EXPLICIT[n] if form == "explicit" else form, n, getattr(robot, n)) for n in "xHgF"]


def box_points(box: Sequence[tuple[float, float]], extra: Iterable[Sequence[float]] = ()):
    """Corners (up to 256), centre, ``BOX_POINTS`` seeded random points and ``extra``."""
    lo = np.array([b[0] for b in box], dtype=float)
    hi = np.array([b[1] for b in box], dtype=float)
    pts = [(lo + hi) / 2]
    corners = itertools.islice(itertools.product(*box), _MAX_CORNERS)
    pts.extend(np.array(corner, dtype=float) for corner in corners)
    rng = np.random.default_rng(20260101)
    pts.extend(lo + (hi - lo) * rng.random((BOX_POINTS, len(box))))
    pts.extend(np.asarray(e, dtype=float) for e in extra)
    return np.array(pts)


def check_substituted(robot: Robot) -> None:
    """The checks that need the parameter values, at load, for every command: constant
    friction not negative, no symbol without a value, and x, H, g, F finite once the parameters
    take their values (``1/(L1 - 0.35)`` with ``L1 = 0.35`` is not)."""
    vals = robot.values
    for i in range(robot.n):
        f = robot.F[i, i].subs(vals)
        if f.is_number and f < 0:
            key = {"explicit": "dynamics", "dh": "dh", "urdf": "urdf"}[robot.form] + ".friction"
            raise InputError(
                robot.source, f"{key}[{i}]", f"friction must not be negative, got {float(f):g}"
            )
    free = set().union(*(e.free_symbols for e in (robot.H, robot.x, robot.g, robot.F)))
    unknown = free - set(vals) - set(robot.q)
    if unknown:
        raise InputError(
            robot.source, "parameters", f"symbol without value: {sorted(map(str, unknown))}"
        )
    for par in robot.parameters:  # after unit conversion ("mm^-12" multiplies by 1e36)
        check_constant(par.value, robot.source, f"parameters.{par.symbol.name}")
    lim = "dynamics.torque_limits" if robot.form == "explicit" else robot.form
    for i, t in enumerate(robot.T):
        check_constant(t, robot.source, f"{lim}[{i}]")
    for field, name, M in _fields(robot):
        for k, e in enumerate(M):
            if e.xreplace(vals).has(sp.zoo, sp.nan, sp.oo, -sp.oo):
                raise InputError(
                    robot.source,
                    field,
                    f"{_entry(name, M, k)} is not finite once the parameters are substituted",
                )


def check_finite_at(robot: Robot, Q: np.ndarray, unit: str = "rad") -> None:
    """Every entry of x, H, g, F finite and real at every row of ``Q`` (radians).

    Raises
    ------
    InputError
        The first entry that is not, with the configuration (in ``unit``).
    """
    vals = robot.values
    Q = np.atleast_2d(np.asarray(Q, dtype=float))  # (check_substituted ran at load_robot)
    for field, name, M in _fields(robot):
        M = M.xreplace(vals)
        f = sp.lambdify(list(robot.q), list(M), modules="numpy")
        with np.errstate(all="ignore"):
            try:
                out = f(*Q.T)
            except (ArithmeticError, ValueError, TypeError, NameError, KeyError):
                out = None  # e.g. a float overflow inside math, or an unprintable constant
        if out is None:
            raise InputError(robot.source, field, f"{name} cannot be evaluated at {_q(Q[0], unit)}")
        for k, v in enumerate(out):
            arr = np.broadcast_to(np.asarray(v), (len(Q),))
            if arr.dtype == object:
                bad = np.array([not _finite_real(x) for x in arr])
            else:
                bad = ~np.isfinite(arr) | (np.abs(np.imag(arr)) > 0)
            if bad.any():
                i = int(np.argmax(bad))
                raise InputError(
                    robot.source,
                    field,
                    f"{_entry(name, M, k)} is not finite (or not real) at {_q(Q[i], unit)}",
                )


def _entry(name: str, M: sp.Matrix, k: int) -> str:
    r, c = divmod(k, M.shape[1])
    return f"{name}[{r}][{c}]" if M.shape[1] > 1 else f"{name}[{r}]"


def _finite_real(x) -> bool:
    try:
        z = complex(x)
    except (TypeError, ValueError, OverflowError):
        return False
    return z.imag == 0 and np.isfinite(z.real)


def _q(q: np.ndarray, unit: str) -> str:
    vals = np.degrees(q) if unit == "deg" else q
    return "q = (" + ", ".join(f"{v:.6g}" for v in vals) + f") {unit}"
