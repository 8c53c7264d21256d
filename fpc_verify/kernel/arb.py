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
import operator
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from functools import reduce

import sympy as sp
from flint import arb, ctx, fmpq

from fpc_verify.kernel.taylor import TM

#: Working precision (bits) of every enclosure in the certificate; fixed so that recheck
#: recomputes bit-identical end points.
PREC = 128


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


def lo_float(a: arb | TM) -> float:
    """The largest float <= every point of the ball or Taylor model (-inf when unbounded)."""
    return _outward(a, True)


def hi_float(a: arb | TM) -> float:
    """The smallest float >= every point of the ball or Taylor model (+inf when unbounded)."""
    return _outward(a, False)


def _outward(a: arb | TM, down: bool) -> float:
    a = a.range() if isinstance(a, TM) else a
    if not a.is_finite():
        return -math.inf if down else math.inf
    return _round(a.lower() if down else a.upper(), down)


def mid_float(a: arb) -> float:
    return float(a.mid()) if a.is_finite() else math.nan


def ball(value: float | int | Fraction) -> arb:
    """A ball containing ``value`` as a binary float and as the decimal it prints as."""
    if isinstance(value, Fraction | int):
        return rational_ball(value)
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"not a finite number: {value!r}")
    return arb(v).union(arb(repr(v)))


def interval(lo: float, hi: float) -> arb:
    """A ball containing the real interval [lo, hi] (floats taken exactly)."""
    if lo > hi:
        raise ValueError(f"empty interval [{lo}, {hi}]")
    return arb(lo).union(arb(hi))


def rational_ball(r) -> arb:
    """A ball holding the exact rational ``r`` (sympy Rational, Fraction or int)."""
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


# --------------------------------------------------------------------------- sympy -> arb
#
# THE sympy -> arb compiler of the package (one rule table). Every enclosure a ``proved``
# rests on is evaluated by it: robot models (arb balls and Taylor models), saturations,
# identities' witnesses, one-variable proofs. Rules:
#
# * numbers: a Rational is an exact ball; a Float is the hull of its binary value and of the
#   decimal it prints as (the same rule as :func:`ball` for gains); pi, E as arb constants;
# * + and * fold left; a leading -1 is an exact negation (keeps a clipped ball clipped);
# * powers: integer (even powers of a ball through |b|, so they stay >= 0), half-integer
#   (sqrt), other rational (arb ** fmpq), symbolic (exp(e log b)); negative -> reciprocal;
# * the functions of :data:`UNARY`; Piecewise (an ordered chain x < c1, x <= c2, ... clips the
#   ball to each branch); sign, Min, Max and Piecewise with other conditions (three-valued: a
#   ball that meets several branches gets the hull of their values) in :mod:`.arb_nonsmooth`;
#   a function class with a static ``arb_eval(*balls)`` (e.g. a saturation) is evaluated by it;
# * Taylor models (:mod:`.taylor`) take the smooth subset (``taylor=True`` refuses the rest at
#   compile time).
#
# Outward rounding is Arb's: every operation returns a ball containing the exact result.


class NoBallRule(ValueError):
    """The expression (or its value on these balls) has no rigorous enclosure rule."""


def _abs(a: arb) -> arb:  # a ball only: UNARY and _ipow never pass a Taylor model
    if a >= 0:
        return a
    if a <= 0:
        return -a
    return arb(0).union(a.abs_upper())


def _fn(ball_fn, tm_fn=None):
    def f(x):
        if isinstance(x, TM):
            if tm_fn is None:
                raise NoBallRule("function without a Taylor-model rule")
            return tm_fn(x)
        return ball_fn(x)

    f.smooth = tm_fn is not None
    return f


UNARY = {
    sp.sin: _fn(arb.sin, lambda x: x.compose("sin")),
    sp.cos: _fn(arb.cos, lambda x: x.compose("cos")),
    sp.tan: _fn(arb.tan, lambda x: x.compose("sin") / x.compose("cos")),
    sp.exp: _fn(arb.exp, lambda x: x.compose("exp")),
    sp.tanh: _fn(arb.tanh, lambda x: 1 - 2 / ((2 * x).compose("exp") + 1)),
    sp.atan: _fn(arb.atan, lambda x: x.compose("atan")),
    sp.log: _fn(arb.log),
    sp.sinh: _fn(arb.sinh),
    sp.cosh: _fn(arb.cosh),
    sp.sech: _fn(lambda a: 1 / a.cosh()),
    sp.Abs: _fn(_abs),
}
_SQRT = _fn(arb.sqrt, lambda x: x.compose("sqrt"))


def _ipow(b, n: int):
    r = (_abs(b) if n % 2 == 0 and not isinstance(b, TM) else b) ** abs(n)
    return 1 / r if n < 0 else r


#: Constants of a compiled expression are rounded once, when it is compiled; at this precision
#: (or the caller's, if higher) so that a compiled function gives the same balls whichever
#: working precision (128 or 192 bits) happened to compile it first.
CONST_PREC = 256


def _constant(e: sp.Expr) -> arb:
    with ctx.workprec(max(ctx.prec, CONST_PREC)):
        if e.is_Rational:
            return rational_ball(e)
        if e.is_Float:
            return rational_ball(sp.Rational(e)).union(arb(str(e)))
        if e is sp.pi:
            return arb.pi()
        if e is sp.E:
            return arb(1).exp()
    raise NoBallRule(f"unsupported constant {e}")


def _pow_rule(fb, x: sp.Expr, build):
    if x.is_Integer:
        n = int(x)
        return lambda v: _ipow(fb(v), n)
    if x.is_Rational and x.q == 2:
        p = int(x.p)
        return lambda v: _ipow(_SQRT(fb(v)), p)
    if x.is_Rational:
        q = fmpq(int(x.p), int(x.q))
        return lambda v: _no_tm(fb(v)) ** q
    fe = build(x)
    return lambda v: UNARY[sp.exp](fe(v) * UNARY[sp.log](fb(v)))


def _no_tm(a):
    if isinstance(a, TM):
        raise NoBallRule("rational power of a Taylor model")
    return a


def _fold(parts, op):
    return lambda v: reduce(op, (g(v) for g in parts))  # op(op(p0, p1), p2)...


def _regions(args, index) -> tuple | None:
    """``Piecewise((e1, x < c1), (e2, x <= c2), ..., (ek, True))`` with c1 <= c2 <= ... (the
    shape of the saturations (44)-(46)): the variable's position in ``index`` and each branch's
    closed interval [lo, hi] of x (None = unbounded); None for any other shape."""
    var, lo, out = None, None, []
    for _, c in args:
        if c is sp.true:
            return index[var], out + [(lo, None)]
        if not (
            isinstance(c, sp.StrictLessThan | sp.LessThan)
            and c.lhs in index
            and c.rhs.is_Rational
            and var in (None, c.lhs)
            and (lo is None or c.rhs >= lo)
        ):
            return None
        var = c.lhs
        out.append((lo, c.rhs))
        lo = c.rhs
    return None


def _clip(a: arb, lo: arb | None, hi: arb | None) -> arb | None:
    """The ball ``a`` intersected with [lo, hi], or None when they are disjoint."""
    x = a.lower() if lo is None else a.lower().max(lo)
    y = a.upper() if hi is None else a.upper().min(hi)
    return None if x > y else x.union(y)


def _piecewise(branches, regions):
    """Evaluate each branch on the part of the ball it covers (see :func:`_regions`)."""
    k, bounds = regions
    ends = [tuple(None if e is None else rational_ball(e) for e in b) for b in bounds]

    def clipped(v):
        hit = None
        for fe, (lo, hi) in zip(branches, ends, strict=True):
            z = _clip(_no_tm(v[k]), lo, hi)
            if z is not None:
                val = fe([*v[:k], z, *v[k + 1 :]])
                hit = val if hit is None else hit.union(val)
        return hit

    return clipped


def _compiler(index: dict, taylor: bool):
    memo: dict = {}

    def build(e):
        if e in memo:
            return memo[e]
        if e in index:
            k = index[e]
            f = lambda v: v[k]  # noqa: E731
        elif e.is_Symbol:
            raise NoBallRule(f"free symbol {e} has no value")
        elif e.is_Number or e in (sp.pi, sp.E):
            c = _constant(e)
            f = lambda v: c  # noqa: E731
        elif e.is_Mul and e.args[0] == -1:
            rest = build(sp.Mul(*e.args[1:]))
            f = lambda v: -rest(v)  # noqa: E731
        elif e.is_Add or e.is_Mul:
            f = _fold([build(t) for t in e.args], operator.add if e.is_Add else operator.mul)
        elif e.is_Pow:
            if taylor and not (e.exp.is_Integer or (e.exp.is_Rational and e.exp.q == 2)):
                raise NoBallRule(f"unsupported power for Taylor models: {e}")
            f = _pow_rule(build(e.base), e.exp, build)
        elif type(e) in UNARY:
            fn = UNARY[type(e)]
            if taylor and not fn.smooth:
                raise NoBallRule(f"unsupported for Taylor models: {type(e).__name__} ({e})")
            a0 = build(e.args[0])
            f = lambda v: fn(a0(v))  # noqa: E731
        elif taylor:
            raise NoBallRule(f"unsupported for Taylor models: {type(e).__name__} ({e})")
        elif isinstance(e, sp.Piecewise) and (regions := _regions(e.args, index)) is not None:
            f = _piecewise([build(x) for x, _ in e.args], regions)
        elif isinstance(e, sp.sign | sp.Min | sp.Max | sp.Piecewise):  # rare: loaded when met
            from fpc_verify.kernel.arb_nonsmooth import nonsmooth_rule

            f = nonsmooth_rule(e, build)
        elif hasattr(type(e), "arb_eval"):
            parts, fn = [build(t) for t in e.args], type(e).arb_eval
            f = lambda v: fn(*(p(v) for p in parts))  # noqa: E731
        else:
            raise NoBallRule(f"no ball rule for {type(e).__name__} in {sp.sstr(e)[:80]}")
        memo[e] = f
        return f

    return build


def compile_arb(
    exprs: Sequence[sp.Expr], symbols: Sequence[sp.Basic], *, taylor: bool = False
) -> Callable[..., list]:
    """``f(*balls) -> [enclosure of expr_k over the input balls]`` for each expression.

    ``symbols`` may be symbols or other atoms (e.g. applied undefined functions). Common
    subexpressions are shared (sympy ``cse``), so each is evaluated once per call. With
    ``taylor=True`` the result also runs on Taylor models, and a non-smooth construct is
    refused here (:class:`NoBallRule`, a ``ValueError``).
    """
    index = {s: k for k, s in enumerate(symbols)}
    repl, reduced = sp.cse([sp.sympify(e) for e in exprs], symbols=sp.numbered_symbols("_c"))
    steps = []
    for sym, sub in repl:
        steps.append(_compiler(dict(index), taylor)(sub))
        index[sym] = len(index)
    build = _compiler(index, taylor)
    outs = [build(e) for e in reduced]

    def evaluate(*values) -> list:
        v = list(values)
        for f in steps:
            v.append(f(v))
        return [f(v) for f in outs]

    return evaluate


def compile_expr(expr: sp.Expr, symbols: Sequence[sp.Basic]) -> Callable[..., arb]:
    """One expression: ``f(*balls) -> ball`` (no cse; see :func:`compile_arb` for the rules)."""
    f = _compiler({s: k for k, s in enumerate(symbols)}, False)(sp.sympify(expr))
    return lambda *values: f(values)


def gsf_arb(gsf) -> Callable[[arb], arb]:
    """Enclosure of a saturation function (:class:`fpc_verify.model.saturation.GSF`) over a ball,
    compiled from its one definition (``gsf.expr``) by the one compiler."""
    from fpc_verify.model.saturation import X

    return compile_expr(gsf.expr, [X])


_SATURATIONS: dict[tuple, tuple] = {}


def saturation_arb(kind: str, L, M) -> tuple[Callable[[arb], arb], Callable[[arb], arb]]:
    """(sigma, D sigma) of a built-in saturation over balls, for exact ``L``, ``M``.

    Compiled from the one definition, :func:`fpc_verify.model.saturation.sigma_expr` ((44),
    (45)-(46)), and its sympy derivative; each branch is evaluated on the part of the ball it
    covers, so a ball across a breakpoint gets the hull of both sides.
    """
    from fpc_verify.model.saturation import X, sigma_expr

    key = (kind, sp.Rational(L), sp.Rational(M))
    if key not in _SATURATIONS:
        e = sigma_expr(kind, X, key[1], key[2])
        _SATURATIONS[key] = (compile_expr(e, [X]), compile_expr(sp.diff(e, X), [X]))
    return _SATURATIONS[key]
