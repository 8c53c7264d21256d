"""Ball-arithmetic (python-flint ``arb``) helpers for the certificate: exact inputs, outward floats.

Used by :mod:`fpc_verify.certify` and :mod:`fpc_verify.recheck` to turn sound bounds and gains into
rigorous enclosures of the derived quantities (18)-(26), (41), and by
:mod:`fpc_verify.paper.equilibrium` / :mod:`fpc_verify.paper.env_range` to evaluate x(q), J(q)
over boxes.

Soundness rules kept here:

* a gain written as a decimal (``162.65``) is enclosed by a ball containing both the decimal and
  its binary float, so the result holds for the value the user wrote and the one the code runs;
* a ball is turned into floats only through :func:`lo_float` / :func:`hi_float`, which round
  outward (the float is on the safe side of the exact end point);
* robot expressions are compiled from sympy once; rationals become exact balls, never floats.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction

import sympy as sp
from flint import arb, fmpq

#: Working precision (bits) of every enclosure in the certificate; fixed so that recheck
#: recomputes bit-identical end points.
PREC = 128


def exact_fraction(a: arb) -> Fraction:
    """The exact dyadic value of an exact ball (e.g. ``a.lower()``)."""
    m, e = a.man_exp()
    return Fraction(int(m)) * Fraction(2) ** int(e)


def _round(x: arb, down: bool) -> float:
    """The float next to the exact point ``x`` on the safe side (exact arb comparisons)."""
    inf = -math.inf if down else math.inf
    f = float(x)
    if math.isinf(f) and (f > 0) == down:  # beyond the float range on the unsafe side
        f = math.copysign(1.7976931348623157e308, f)
    # step until f is on the safe side, then as close as possible (at most a step or two)
    while math.isfinite(f) and (arb(f) > x if down else arb(f) < x):
        f = math.nextafter(f, inf)
    while True:
        g = math.nextafter(f, -inf)
        if not math.isfinite(g) or (arb(g) > x if down else arb(g) < x):
            return f
        f = g


def lo_float(a: arb) -> float:
    """The largest float <= every point of the ball (-inf when unbounded)."""
    if not a.is_finite():
        return -math.inf
    return _round(a.lower(), True)


def hi_float(a: arb) -> float:
    """The smallest float >= every point of the ball (+inf when unbounded)."""
    if not a.is_finite():
        return math.inf
    return _round(a.upper(), False)


def mid_float(a: arb) -> float:
    return float(a.mid()) if a.is_finite() else math.nan


def hull(a: arb, b: arb) -> arb:
    return a.union(b)


def ball(value: float | int | Fraction) -> arb:
    """A ball containing ``value`` as a binary float and as the decimal it prints as."""
    if isinstance(value, Fraction):
        return arb(fmpq(value.numerator, value.denominator))
    if isinstance(value, int):
        return arb(value)
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"not a finite number: {value!r}")
    return hull(arb(v), arb(repr(v)))


def interval(lo: float, hi: float) -> arb:
    """A ball containing the real interval [lo, hi] (floats taken exactly)."""
    if lo > hi:
        raise ValueError(f"empty interval [{lo}, {hi}]")
    return hull(arb(lo), arb(hi))


def rational_ball(r: sp.Rational) -> arb:
    r = sp.Rational(r)
    return arb(fmpq(int(r.p), int(r.q)))


@dataclass(frozen=True)
class Enclosure:
    """A rigorous enclosure ``[lower, upper]`` of a real quantity, end points rounded outward."""

    lower: float
    upper: float

    @classmethod
    def of(cls, a: arb) -> Enclosure:
        return cls(lo_float(a), hi_float(a))

    @property
    def value(self) -> float:
        return 0.5 * (self.lower + self.upper)

    def to_dict(self) -> dict[str, float]:
        return {"value": self.value, "lower": self.lower, "upper": self.upper}

    def arb(self) -> arb:
        return interval(self.lower, self.upper)


# --------------------------------------------------------------------------- sympy -> arb


def _pow(b: arb, e: sp.Expr) -> arb:
    if e.is_Integer:
        k = int(e)
        r = b ** abs(k) if k % 2 else (abs(b)) ** abs(k)
        return 1 / r if k < 0 else r
    if e.is_Rational and e.q == 2:
        r = b.sqrt() ** abs(int(e.p))
        return 1 / r if e.p < 0 else r
    raise ValueError(f"no ball rule for exponent {e}")


_UNARY = {
    sp.sin: arb.sin,
    sp.cos: arb.cos,
    sp.tan: arb.tan,
    sp.exp: arb.exp,
    sp.tanh: arb.tanh,
    sp.sqrt: arb.sqrt,
    sp.Abs: abs,
}


def _compile(expr: sp.Expr, index: dict[sp.Symbol, int]) -> Callable[[Sequence[arb]], arb]:
    if expr.is_Symbol:
        if expr not in index:
            raise ValueError(f"free symbol {expr} has no value")
        k = index[expr]
        return lambda v: v[k]
    if expr.is_Rational:
        c = rational_ball(expr)
        return lambda v: c
    if expr is sp.pi:
        return lambda v: arb.pi()
    if expr.is_Float:
        c = arb(str(expr))  # decimal as written (exact Floats are rare: parse_expr gives Rationals)
        return lambda v: c
    if expr.is_Add or expr.is_Mul:
        fs = [_compile(t, index) for t in expr.args]
        if expr.is_Add:

            def add(v):
                r = fs[0](v)
                for f in fs[1:]:
                    r = r + f(v)
                return r

            return add

        def mul(v):
            r = fs[0](v)
            for f in fs[1:]:
                r = r * f(v)
            return r

        return mul
    if expr.is_Pow:
        fb, e = _compile(expr.base, index), expr.exp
        return lambda v: _pow(fb(v), e)
    for head, fn in _UNARY.items():
        if isinstance(expr, head):
            f0 = _compile(expr.args[0], index)
            return lambda v: fn(f0(v))
    raise ValueError(f"no ball rule for {type(expr).__name__} in {expr}")


def compile_arb(exprs: Sequence[sp.Expr], symbols: Sequence[sp.Symbol]) -> Callable[..., list[arb]]:
    """``f(*balls) -> [ball enclosing expr_k over the input balls]`` for each expression.

    Common subexpressions are shared (sympy ``cse``), so each is evaluated once per call.
    """
    index = {s: k for k, s in enumerate(symbols)}
    repl, reduced = sp.cse([sp.sympify(e) for e in exprs])
    steps = []
    for sym, sub in repl:
        steps.append(_compile(sub, index))
        index[sym] = len(index)
    outs = [_compile(e, index) for e in reduced]

    def evaluate(*values: arb) -> list[arb]:
        v = list(values)
        for f in steps:
            v.append(f(v))
        return [f(v) for f in outs]

    return evaluate


def _ordered_pieces(expr: sp.Expr, X: sp.Symbol):
    """Pieces of ``Piecewise((e1, X < c1), (e2, X <= c2), ..., (ek, True))`` with c1 <= c2 <= ...

    The built-in saturations (44)-(46) have this form; reading it directly avoids sympy's slow
    set solving. Returns ``None`` for any other shape.
    """
    if not isinstance(expr, sp.Piecewise):
        return None
    out, lo = [], -sp.oo
    for e, cond in expr.args:
        if cond is sp.true:
            out.append((e, lo, sp.oo))
            return out
        if not (
            isinstance(cond, (sp.StrictLessThan, sp.LessThan))
            and cond.lhs == X
            and cond.rhs.is_Rational
            and (lo == -sp.oo or cond.rhs >= lo)
        ):
            return None
        out.append((e, lo, cond.rhs))
        lo = cond.rhs
    return None


def gsf_arb(gsf) -> Callable[[arb], arb]:
    """Enclosure of a saturation function (:class:`fpc_verify.model.saturation.GSF`) over a ball.

    Each analytic piece is compiled; a ball that meets several pieces gets the hull of their
    enclosures (sound: sigma is continuous and every point's value is given by one of the pieces
    whose closed interval contains it).
    """
    X = next(iter(gsf.expr.free_symbols))
    raw = _ordered_pieces(gsf.expr, X)
    if raw is None:
        raw = [(p.expr, p.lo, p.hi) for p in gsf.pieces]
    pieces = [
        (
            _compile(e, {X: 0}),
            None if lo == -sp.oo else rational_ball(lo),
            None if hi == sp.oo else rational_ball(hi),
        )
        for e, lo, hi in raw
    ]

    def evaluate(a: arb) -> arb:
        out = None
        for f, lo, hi in pieces:
            if (lo is not None and a < lo) or (hi is not None and a > hi):
                continue
            r = f([a])
            out = r if out is None else hull(out, r)
        return out

    return evaluate
