"""Ball arithmetic for compiled sympy expressions (python-flint arb).

:func:`arb_lambdify` generates, once per model, a Python function from sympy expressions. It runs
unchanged on arb balls (point or interval evaluation) and on Taylor models (:mod:`.taylor`):
``sin``, ``cos``, ... below dispatch on the argument type.

Soundness: python-flint's ``arb`` is midpoint-radius ball arithmetic (the Arb library): every
operation returns a ball containing the exact result for all points of its input balls, the
radius rounded outward. No value passes through a Python float operation: constants are
hoisted as exact arb balls (a Rational p/q as ``arb(p) / arb(q)``, pi as ``arb.pi()``, a sympy
Float by its exact binary value), and :func:`lo_float` / :func:`hi_float` turn a ball into a
float on the safe side (checked exactly against the ball's endpoint).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import sympy as sp
from flint import arb

from fpc_verify.kernel.taylor import TM, tm_atan, tm_cos, tm_exp, tm_sin, tm_sqrt

ZERO = arb(0)
ONE = arb(1)
HALF = arb(0.5)


def sin(x):
    if isinstance(x, TM):
        return tm_sin(x)
    return x.sin()


def cos(x):
    if isinstance(x, TM):
        return tm_cos(x)
    return x.cos()


def tan(x):
    if isinstance(x, TM):
        return tm_sin(x) / tm_cos(x)
    return x.tan()


def exp(x):
    if isinstance(x, TM):
        return tm_exp(x)
    return x.exp()


def sqrt(x):
    if isinstance(x, TM):
        return tm_sqrt(x)
    return x.sqrt()


def tanh(x):
    if isinstance(x, TM):
        return 1 - 2 / (tm_exp(2 * x) + 1)
    return x.tanh()


def atan(x):
    if isinstance(x, TM):
        return tm_atan(x)
    return x.atan()


def value(x):
    """An arb ball enclosing ``x`` (a ball, or a Taylor model over its box)."""
    return x.range() if isinstance(x, TM) else x


def interval(lo: float, hi: float) -> arb:
    """A ball containing the closed interval [lo, hi] (float endpoints, taken as exact)."""
    return arb(lo).union(arb(hi))


def lo_float(x) -> float:
    """A float <= every point of the ball ``x`` (-inf if ``x`` is not finite)."""
    x = value(x)
    if not x.is_finite():
        return -math.inf
    low = x.lower()
    f = float(low)
    while not arb(f) <= low:
        f = math.nextafter(f, -math.inf)
    return f


def hi_float(x) -> float:
    """A float >= every point of the ball ``x`` (+inf if ``x`` is not finite)."""
    x = value(x)
    if not x.is_finite():
        return math.inf
    up = x.upper()
    f = float(up)
    while not arb(f) >= up:
        f = math.nextafter(f, math.inf)
    return f


def exact_arb(r) -> arb:
    """An arb ball containing the exact rational ``r`` (sympy Rational, Fraction or int)."""
    r = sp.Rational(r)
    if r.q == 1:
        return arb(int(r.p))
    return arb(int(r.p)) / arb(int(r.q))


_FUNCS = {
    sp.sin: "sin",
    sp.cos: "cos",
    sp.tan: "tan",
    sp.exp: "exp",
    sp.tanh: "tanh",
    sp.atan: "atan",
}


class _Coder:
    """Python source for a sympy expression in which every number is a hoisted exact arb."""

    def __init__(self, args: Sequence[sp.Symbol]):
        self.names = {a: f"_a{i}" for i, a in enumerate(args)}
        self.consts: dict[str, arb] = {}
        self._const_keys: dict[sp.Expr, str] = {}

    def const(self, e: sp.Expr) -> str:
        key = self._const_keys.get(e)
        if key is None:
            if e == sp.pi:
                ball = arb.pi()
            elif e == sp.E:
                ball = arb(1).exp()
            elif isinstance(e, sp.Float):
                # A Float is a binary number: take its exact value, not a decimal reading.
                ball = exact_arb(sp.Rational(e))
            else:
                ball = exact_arb(e)
            key = f"_k{len(self.consts)}"
            self.consts[key] = ball
            self._const_keys[e] = key
        return key

    def code(self, e: sp.Expr) -> str:
        if e in self.names:
            return self.names[e]
        if isinstance(e, sp.Symbol):
            return e.name
        if e.is_Number or e in (sp.pi, sp.E):
            if e.is_Number and not e.is_finite:
                raise ValueError(f"non-finite constant {e}")
            return self.const(e)
        if isinstance(e, sp.Add):
            return "(" + " + ".join(self.code(a) for a in e.args) + ")"
        if isinstance(e, sp.Mul):
            return "(" + " * ".join(self.code(a) for a in e.args) + ")"
        if isinstance(e, sp.Pow):
            b, x = e.args
            if x.is_Integer:
                n = int(x)
                if n >= 0:
                    return f"({self.code(b)})**{n}"
                return f"({self.const(sp.Integer(1))} / ({self.code(b)})**{-n})"
            if x == sp.Rational(1, 2):
                return f"sqrt({self.code(b)})"
            if x == sp.Rational(-1, 2):
                return f"({self.const(sp.Integer(1))} / sqrt({self.code(b)}))"
            if x.is_Rational and x.q == 2:
                return f"(sqrt({self.code(b)})**{int(x.p)})"
            raise ValueError(f"unsupported power {e}")
        for f, name in _FUNCS.items():
            if isinstance(e, f):
                return f"{name}({self.code(e.args[0])})"
        raise ValueError(f"unsupported in sound evaluation: {e.func.__name__} ({e})")


def arb_lambdify(args: Sequence[sp.Symbol], exprs: Sequence[sp.Expr]) -> Callable[..., list]:
    """Compile ``exprs`` into ``f(*args) -> list`` that evaluates on arb balls or :class:`Jet`.

    Common subexpressions are shared (``sympy.cse``). Raises ``ValueError`` for a function that
    has no rigorous enclosure here (abs, sign, min, max: not differentiable).
    """
    coder = _Coder(args)
    reps, reduced = sp.cse(list(exprs), symbols=sp.numbered_symbols("_t"))
    lines = [f"def _f({', '.join(coder.names[a] for a in args)}):"]
    for sym, e in reps:
        lines.append(f"    {sym.name} = {coder.code(e)}")
    lines.append("    return [" + ", ".join(coder.code(e) for e in reduced) + "]")
    namespace = {
        "sin": sin,
        "cos": cos,
        "tan": tan,
        "exp": exp,
        "sqrt": sqrt,
        "tanh": tanh,
        "atan": atan,
        **coder.consts,
    }
    # The source is generated here from sympy trees (names replaced by _a<i>), not from user text.
    exec(compile("\n".join(lines), "<arb_lambdify>", "exec"), namespace)  # noqa: S102
    return namespace["_f"]
