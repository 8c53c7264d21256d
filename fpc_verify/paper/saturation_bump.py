"""Definition 1, item 1, against its counterexample: D+sigma computed from the function itself.

:func:`right_derivatives` takes exact right derivatives of a Piecewise/Min/Max/Abs expression
(conditions linear in ``x``); :func:`bump_item1_claim` applies it to the expression of
:class:`fpc_verify.model.saturation.BumpSaturation` (no derivative is typed in anywhere).
"""

from __future__ import annotations

from fractions import Fraction

import sympy as sp

from fpc_verify.kernel.status import ERROR, NOT_REFUTED, REFUTED, Claim
from fpc_verify.model.saturation import X
from fpc_verify.model.saturation_forms import BumpSaturation

_OPS = {"<=": lambda v: v <= 0, "<": lambda v: v < 0, ">=": lambda v: v >= 0, ">": lambda v: v > 0}


class _Branches:
    """``expr`` (rewritten with Piecewise) with every condition compiled to an exact test.

    Every condition must be a relation linear in ``x`` with rational coefficients (or ``True``);
    anything else raises ``ValueError``: D+ is then not computed, never guessed.
    """

    def __init__(self, expr: sp.Expr, x: sp.Symbol):
        self.x, self.e = x, expr.rewrite(sp.Piecewise)
        self.tests: dict[sp.Basic, tuple] = {}
        self.breaks: set[sp.Rational] = set()
        for pw in self.e.atoms(sp.Piecewise):
            for _, cond in pw.args:
                if cond is sp.true or cond in self.tests:
                    continue
                if not isinstance(cond, sp.core.relational.Relational) or cond.rel_op not in _OPS:
                    raise ValueError(f"condition {cond} is not a single linear relation")
                poly = sp.Poly(cond.lhs - cond.rhs, x)
                if poly.degree() != 1 or not all(c.is_Rational for c in poly.all_coeffs()):
                    raise ValueError(f"condition {cond} is not linear with a rational break point")
                b1, b0 = poly.all_coeffs()
                self.tests[cond] = (b1, b0, _OPS[cond.rel_op])
                self.breaks.add(-b0 / b1)

    def holds(self, cond, at: sp.Rational) -> bool:
        if cond is sp.true:
            return True
        b1, b0, op = self.tests[cond]
        return op(b1 * at + b0)

    def branch(self, at: sp.Rational) -> sp.Expr:
        """The expression with each Piecewise replaced by its branch active at ``at``."""
        return self.e.replace(
            lambda t: isinstance(t, sp.Piecewise),
            lambda t: next(v for v, c in t.args if self.holds(c, at)),
        )

    def value(self, at: sp.Rational) -> sp.Expr:
        return self.branch(at).xreplace({self.x: at})

    def right_derivative(self, a: sp.Rational) -> sp.Expr:
        """D+ at ``a``: the branches active on ``(a, a + d)``, ``d`` below the distance to the
        next break point (so they are fixed there), then the one-sided limit of the derivative
        (its value at ``a`` when the branch is a polynomial)."""
        right = [b - a for b in self.breaks if b > a]
        branch = self.branch(a + (min(right) / 2 if right else sp.Integer(1)))
        d = sp.diff(branch, self.x)
        return d.subs(self.x, a) if d.is_polynomial(self.x) else sp.limit(d, self.x, a, "+")


def right_derivatives(expr: sp.Expr, x: sp.Symbol, points) -> list[sp.Expr]:
    """D+ of ``expr`` (Piecewise, Min, Max, Abs with linear conditions) at each of ``points``."""
    br = _Branches(expr, x)
    return [br.right_derivative(sp.nsimplify(a)) for a in points]


def bump_item1_claim(bump: BumpSaturation | None = None, upto: int = 12) -> Claim:
    """Item 1 against the counterexample :class:`BumpSaturation`, computed from its expression.

    D+sigma(n) and D+sigma(n + 1/2) for n = 2..``upto`` come from :func:`right_derivative` of
    ``bump.expr``; the expression is checked equal to ``bump.value`` on a grid (so it is the
    function whose GSF properties are checked), and monotonicity and the bound M on a grid of
    exact values. Refuted only if the computed D+ values keep returning to 1 and to 0.
    """
    b = bump or BumpSaturation()
    e = b.expr(upto + 1)
    br = _Branches(e, X)
    grid = [Fraction(k, 4) for k in range(0, 4 * upto + 4)]
    for v in grid:
        exact = b.value(v)
        if br.value(sp.Rational(v.numerator, v.denominator)) != sp.Rational(
            exact.numerator, exact.denominator
        ):
            return Claim("item1", ERROR, f"the bump's expression differs from its value at {v}")
    q = [b.value(Fraction(n, 4)) for n in range(0, 60)]
    monotone = all(u <= v for u, v in zip(q, q[1:], strict=False))
    ns = range(2, upto + 1)
    tops = [br.right_derivative(sp.Integer(n)) for n in ns]
    lows = [br.right_derivative(sp.Rational(2 * n + 1, 2)) for n in ns]
    if not (monotone and max(q) < b.M):
        return Claim("item1", NOT_REFUTED, "the item-1 candidate is not a GSF on the grid checked")
    if not (all(t == 1 for t in tops) and all(v == 0 for v in lows)):
        return Claim(
            "item1",
            NOT_REFUTED,
            f"candidate {b.name}: D+sigma(n) = {tops[:3]}..., D+sigma(n + 1/2) = {lows[:3]}... "
            f"(n = 2..{upto}, symbolic right derivatives) do not oscillate: no counterexample",
        )
    return Claim(
        "item1",
        REFUTED,
        f"counterexample sigma(s) = {b.name}: nondecreasing, Lipschitz 1, sigma(s) >= "
        "min(s,1)/2 > 0 for s > 0, |sigma| < 3/4 = M (disjoint bumps of total area 1/4), so a "
        f"GSF; yet D+sigma(n) = 1 for n = 2..{upto} and D+sigma(n + 1/2) = 0 (right derivatives "
        "of its sympy expression, exact), and so for every n >= 2: the limit in item 1 does not "
        "exist",
    )


#: Does Definition 1 imply the statement for every GSF? (hand proofs; see the module doc)
