"""The non-smooth rules of the one compiler of :mod:`.arb` that no bundled certificate needs.

``sign``, ``Min``, ``Max`` (a user saturation may be written with them) and ``Piecewise`` with
general conditions: a condition (``And``, ``Or``, ``Not``, ``<``, ``<=``, ``>``, ``>=`` between
expressions) is three-valued over balls, True or False when the whole ball decides it, None
when the ball meets both sides; a ball that meets several branches gets the hull of their
values. The ordered chains ``x < c1``, ``x <= c2``, ... of the saturations (44)-(46) are
clipped exactly by :mod:`.arb` itself. :mod:`.arb` imports this module when it meets one of
these constructs (e.g. the saturation checker's right-sided derivatives); a recheck of a
bundled certificate never does.
"""

from __future__ import annotations

import sympy as sp
from flint import arb

from fpc_verify.kernel.arb import TM, NoBallRule, _fold, _no_tm


def _sign(a):
    if isinstance(a, TM):
        raise NoBallRule("sign of a Taylor model")
    if a > 0:
        return arb(1)
    if a < 0:
        return arb(-1)
    if a.is_exact() and a.is_zero():
        return arb(0)
    return (arb(0) if a >= 0 else arb(-1)).union(arb(0) if a <= 0 else arb(1))


def nonsmooth_rule(e, build):
    """The evaluator of ``sign(a)``, ``Min(...)``, ``Max(...)`` or a general ``Piecewise``."""
    if isinstance(e, sp.sign):
        a0 = build(e.args[0])
        return lambda v: _sign(a0(v))
    if isinstance(e, sp.Min | sp.Max):
        return _fold([build(t) for t in e.args], arb.min if isinstance(e, sp.Min) else arb.max)
    return piecewise(e.args, build)


def _cond(c, build):
    """Three-valued truth of a Piecewise condition over balls: True, False or None."""
    if c is sp.true or c is sp.false:
        val = c is sp.true
        return lambda v: val
    if isinstance(c, sp.And | sp.Or):
        parts, is_and = [_cond(x, build) for x in c.args], isinstance(c, sp.And)

        def junction(v):
            vals = [p(v) for p in parts]
            if is_and:
                return False if False in vals else (True if all(x is True for x in vals) else None)
            return True if True in vals else (False if all(x is False for x in vals) else None)

        return junction
    if isinstance(c, sp.Not):
        inner = _cond(c.args[0], build)
        return lambda v: None if inner(v) is None else not inner(v)
    if isinstance(c, sp.StrictLessThan | sp.LessThan | sp.StrictGreaterThan | sp.GreaterThan):
        diff = build(c.lhs - c.rhs)
        sgn = 1 if isinstance(c, sp.StrictLessThan | sp.LessThan) else -1
        strict = isinstance(c, sp.StrictLessThan | sp.StrictGreaterThan)

        def rel(v):
            d = _no_tm(diff(v)) * sgn  # the condition is d < 0 (strict) or d <= 0
            if (d < 0) if strict else (d <= 0):
                return True
            if (d >= 0) if strict else (d > 0):
                return False
            return None

        return rel
    raise NoBallRule(f"unsupported condition {c}")


def piecewise(args, build):
    """``Piecewise(*args)`` over balls: the hull of the branches whose condition may hold."""
    branches = [(build(x), _cond(c, build)) for x, c in args]

    def f(v):
        hit = None
        for fe, fc in branches:
            c = fc(v)
            if c is False:
                continue
            val = fe(v)
            hit = val if hit is None else hit.union(val)
            if c is True:
                return hit
        return hit if hit is not None else arb("nan")

    return f
