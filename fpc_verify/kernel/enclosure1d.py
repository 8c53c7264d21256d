"""Rigorous sign and range proofs for one-variable expressions on intervals of R.

Used by :mod:`fpc_verify.paper.saturation_check` on the analytic pieces of a saturation function.
Three kinds of argument, tried in this order, each named in the evidence it returns:

1. *symbolic*: sympy's assumption system decides the sign (and finiteness) of the expression,
   of it with hyperbolic functions written as exponentials, or of that form cancelled/factored,
   for every real ``x`` (or every ``x = a + y``, ``y > 0``, on a half-line);
2. *enclosure*: arb ball arithmetic (python-flint) over a bounded interval, bisected until every
   box's enclosure has the sign, or the derivative's enclosure has a sign and the end where the
   expression is least passes (so a bound touched at a breakpoint is still proved);
3. *tail by monotonicity and limit*: on ``[T, oo)`` the expression is shown monotone
   symbolically and compared with ``lim_{x->oo}`` (sympy ``limit``) or with its value at ``T``.

A float is never used as a proof here; functions return ``None`` when no proof was found.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable
from fractions import Fraction

import sympy as sp
from flint import arb, fmpq

from fpc_verify.kernel.arb import NoBallRule, compile_expr, saturation_arb
from fpc_verify.kernel.gsf import sym_holds
from fpc_verify.model.saturation import X

_Y = sp.Symbol("y", positive=True)
MAX_BOXES = 3000


#: No ball rule for a construct (the one compiler's error; see :mod:`fpc_verify.kernel.arb`).
NotEnclosable = NoBallRule


def to_fmpq(q: sp.Rational | Fraction | int) -> fmpq:
    q = sp.Rational(q)
    return fmpq(int(q.p), int(q.q))


def exact(a: arb) -> Fraction:
    """The exact dyadic value of an exact arb (such as ``a.lower()``)."""
    m, e = a.mid().man_exp()
    return Fraction(int(m)) * Fraction(2) ** int(e)


def lower(a: arb) -> Fraction:
    return exact(a.lower())


def upper(a: arb) -> Fraction:
    return exact(a.upper())


def hull(a: arb, b: arb) -> arb:
    return a.union(b)


def box(lo: fmpq, hi: fmpq) -> arb:
    """A ball containing ``[lo, hi]``; clipped to the half-line the interval lies in.

    The clip is sound because every point of the exact interval is on that side, and it keeps
    ``sqrt(x)`` on ``[0, 1]`` from seeing the ball's outward rounding below 0.
    """
    b = hull(arb(lo), arb(hi))
    if lo >= 0:
        return b.nonnegative_part()
    if hi <= 0:
        return -((-b).nonnegative_part())
    return b


def compile_arb(expr: sp.Expr, var: sp.Symbol = X) -> Callable[[arb], arb]:
    """A function mapping a ball for ``var`` to a ball enclosing ``expr`` over it.

    The package's one compiler (:func:`fpc_verify.kernel.arb.compile_expr`) with one variable.
    """
    f = compile_expr(sp.sympify(expr), [var])
    return lambda a: f(a)


def at_point(expr: sp.Expr, q: sp.Expr) -> arb | None:
    """An enclosure of ``expr`` at ``x = q`` (q exact), or ``None`` when not finite."""
    try:
        qa = compile_arb(sp.sympify(q), X)(arb(0))
        v = compile_arb(expr, X)(qa)
    except (NotEnclosable, ZeroDivisionError, ValueError):
        return None
    return v if v.is_finite() else None


def _point_holds(e: sp.Expr, f: Callable[[arb], arb], q: fmpq, strict: bool, ends) -> bool:
    """``e(q) >= 0`` (``> 0``) at an exact rational: the ball first; where it touches 0 at an end
    of the whole interval (a bound attained at a breakpoint), the exact sympy sign."""
    try:
        v = f(arb(q))
    except (ZeroDivisionError, ValueError):
        return False
    if not v.is_finite():
        return False
    if v > 0 or (v >= 0 and not strict):
        return True
    if not v.contains(0) or q not in ends:
        return False
    val = e.subs(X, sp.Rational(int(q.p), int(q.q)))  # exact: the ball only touches 0
    return (val.is_positive if strict else val.is_nonnegative) is True


def boxes_hold(e: sp.Expr, lo, hi, strict: bool, max_boxes: int = MAX_BOXES) -> int | None:
    """Bisect ``[lo, hi]`` (exact rationals) until every box encloses ``e >= 0`` (``> 0``).

    A box whose enclosure straddles 0 still passes when the enclosure of ``e'`` on it has a sign
    and ``e`` holds at the end where ``e`` is least (monotonicity test), so a bound touched at an
    endpoint (``M - x`` at ``x = M``) is proved without bisecting forever. Returns the number of
    boxes used, or ``None`` when the budget ran out or a box is certainly of the wrong sign.
    """
    try:
        f = compile_arb(e, X)
        df = compile_arb(sp.diff(e, X), X)
    except NotEnclosable:
        return None
    ends = (to_fmpq(lo), to_fmpq(hi))
    stack, used, tiny = [ends], 0, (ends[1] - ends[0]) / 2**40
    while stack:
        a, b = stack.pop()
        used += 1
        if used > max_boxes or (a < b and b - a < tiny):
            return None
        try:
            bx = box(a, b)
            v = f(bx)
            if v.is_finite() and (v > 0 if strict else v >= 0):
                continue
            if v.is_finite() and a < b and (v < 0 or (strict and v <= 0)):
                return None  # wrong sign on a whole box: no proof exists
            dv = df(bx)
            if dv.is_finite() and dv >= 0 and _point_holds(e, f, a, strict, ends):
                continue
            if dv.is_finite() and dv <= 0 and _point_holds(e, f, b, strict, ends):
                continue
        except (ZeroDivisionError, ValueError):
            pass
        m = (a + b) / 2
        stack += [(a, m), (m, b)]
    return used


def _tail_holds(e: sp.Expr, T: sp.Rational, strict: bool) -> str | None:
    """``e >= 0`` (``> 0``) on ``(T, oo)`` by a symbolic sign or by monotonicity and limit."""
    if sym_holds(e.subs(X, T + _Y), strict):
        return f"sympy sign with x = {T} + y, y > 0"
    de = sp.diff(e, X).subs(X, T + _Y)
    try:
        lim = sp.limit(e, X, sp.oo)
    except Exception:  # sympy gives up: no argument
        lim = None
    if lim is not None and lim.is_real and lim.is_finite:
        # nonincreasing towards lim: e > lim there, or e >= lim
        if (lim.is_positive or (lim.is_nonnegative and not strict)) and sym_holds(-de, False):
            return f"nonincreasing (sympy sign of -e'), limit {lim}"
        if lim.is_nonnegative and sym_holds(-de, True):
            return f"strictly decreasing (sympy sign of -e'), limit {lim}"
    v = at_point(e, T)
    if v is not None and v >= 0:  # nondecreasing from e(T) >= 0
        if (v > 0 or not strict) and sym_holds(de, False):
            return f"nondecreasing (sympy sign of e'), e({T}) in {v}"
        if sym_holds(de, True):
            return f"strictly increasing (sympy sign of e'), e({T}) in {v}"
    return None


def prove_ge(
    e: sp.Expr, lo: sp.Expr, hi: sp.Expr, *, strict: bool = False, scale: sp.Rational = 1
) -> str | None:
    """Prove ``e(x) >= 0`` (``> 0`` if ``strict``) for every ``x`` in the open ``(lo, hi)``.

    ``lo``/``hi`` are exact numbers or ``-oo``/``oo``. Returns the argument in words, or ``None``.
    ``scale`` sets where the bounded part of an unbounded interval ends.
    """
    e = sp.sympify(e)
    if not e.has(X):
        ok = (e.is_positive if strict else e.is_nonnegative) is True
        return f"{e} >= 0 (constant)" if ok else None
    if sym_holds(e, strict):
        return "symbolic (sympy) for every real x"
    lo_q = None if lo == -sp.oo else rational_outer(lo, -1)
    hi_q = None if hi == sp.oo else rational_outer(hi, +1)
    if lo_q is not None and sym_holds(e.subs(X, lo_q + _Y), strict):
        return f"symbolic (sympy) with x = {lo_q} + y, y > 0"
    if hi_q is not None and sym_holds(e.subs(X, hi_q - _Y), strict):
        return f"symbolic (sympy) with x = {hi_q} - y, y > 0"
    if lo_q is not None and hi_q is not None:
        n = boxes_hold(e, lo_q, hi_q, strict)
        return None if n is None else f"ball arithmetic, {n} boxes on [{lo_q}, {hi_q}]"
    mirrored = e.subs(X, -X)
    scale = sp.Integer(max(1, int(sp.ceiling(rational_outer(abs(sp.sympify(scale)), 1)))))
    for mult in (0, 1, 4, 16, 64):
        parts, a, b = [], lo_q, hi_q
        if hi_q is None:  # right tail from T_r
            t_r = (max(lo_q, 0) if lo_q is not None else 0) + mult * scale
            why = _tail_holds(e, t_r, strict)
            if why is None:
                continue
            parts.append(f"(x > {t_r}): {why}")
            b = t_r
        if lo_q is None:  # left tail: x = -u with u > T_l
            t_l = (max(-hi_q, 0) if hi_q is not None else 0) + mult * scale
            why = _tail_holds(mirrored, t_l, strict)
            if why is None:
                continue
            parts.append(f"(x < {-t_l}): {why}")
            a = -t_l
        if a < b or (lo_q is None and hi_q is None):  # the seam point is inside the interval
            n = boxes_hold(e, a, b, strict)
            if n is None:
                continue
            parts.append(f"ball arithmetic, {n} boxes on [{a}, {b}]")
        return "; ".join(parts)
    return None


def rational_outer(c: sp.Expr, direction: int) -> sp.Rational:
    """``c`` itself if rational, else a rational just below (``-1``) or above (``+1``) it."""
    c = sp.sympify(c)
    if c.is_Rational:
        return c
    v = at_point(c, 0)
    if v is None:
        raise NotEnclosable(f"cannot enclose breakpoint {c}")
    return sp.Rational(lower(v) if direction < 0 else upper(v))


def max_enclosure(e: sp.Expr, lo, hi, max_steps: int = 400) -> tuple[Fraction, Fraction] | None:
    """``(seen, bound)`` with ``seen <= max e <= bound`` over ``[lo, hi]`` by branch and bound.

    ``seen`` is a rigorous lower bound of the maximum (the lower end of a point value's ball);
    ``bound`` the largest upper end over boxes covering ``[lo, hi]``, the top box split first.
    """
    try:
        f = compile_arb(e, X)
    except NotEnclosable:
        return None

    def top(a, b):
        v = f(box(a, b))
        return upper(v) if v.is_finite() else None

    a0, b0 = to_fmpq(rational_outer(lo, -1)), to_fmpq(rational_outer(hi, +1))
    u0 = top(a0, b0)
    if u0 is None:
        return None
    heap, seen = [(-u0, 0, a0, b0)], None
    for step in range(max_steps):
        neg_u, _, a, b = heap[0]
        m = (a + b) / 2
        pv = f(arb(m))
        if pv.is_finite():
            seen = lower(pv) if seen is None else max(seen, lower(pv))
        if seen is not None and -neg_u - seen <= Fraction(1, 10**6) * (1 + abs(seen)):
            break
        heapq.heappop(heap)
        for k, (c, d) in enumerate(((a, m), (m, b))):
            u = top(c, d)
            if u is None:
                return None
            heapq.heappush(heap, (-u, 2 * step + k + 1, c, d))
    return (seen, -heap[0][0]) if seen is not None else None


# The built-in saturations over balls, for the proofs' one-variable arguments
def sigma_s_arb(y, L=Fraction(9, 10), M=Fraction(1)):
    """sigma_s(y; L, M) of (45)-(46) over a ball (:func:`~fpc_verify.kernel.arb.saturation_arb`)."""
    return saturation_arb("sigma_s", L, M)[0](y)


def dsigma_s_arb(y, L=Fraction(9, 10), M=Fraction(1)):
    """sigma_s'(y; L, M) over a ball (both one-sided derivatives at +-L)."""
    return saturation_arb("sigma_s", L, M)[1](y)


def sigma_h_arb(y, M=1):
    """sigma_h(y; M) of (44) over a ball."""
    return saturation_arb("sigma_h", M, M)[0](y)


def dsigma_h_arb(y, M=1):
    """D sigma_h(y; M) over a ball ([0, 1] at +-M, where the one-sided derivatives differ)."""
    return saturation_arb("sigma_h", M, M)[1](y)
