"""Ball arithmetic and Taylor models of fpc_verify.search: enclosures must contain the truth."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
import sympy as sp
from flint import arb
from hypothesis import given, settings
from hypothesis import strategies as st

from fpc_verify.kernel.arb import compile_arb, hi_float, lo_float
from fpc_verify.kernel.arb import rational_ball as exact_arb
from fpc_verify.kernel.interval import check_tree, leaves_of
from fpc_verify.kernel.split import lower_bound
from fpc_verify.kernel.taylor import TM, Box, promote, restrict
from fpc_verify.search.bisection import prove_positive

x, y, z = sp.symbols("x y z", real=True)


def arb_lambdify(args, exprs):
    """The Taylor-model form of the one compiler, as the kernel's models use it."""
    return compile_arb(list(exprs), list(args), taylor=True)


EXPRS = [
    sp.sin(x) * sp.cos(y) - x * y**2 / (1 + x**2) + sp.sqrt(2 + sp.sin(x * y)),
    (sp.cos(x + y) ** 3 - sp.Rational(7, 20) * sp.sin(2 * x)) / (3 + sp.cos(y)),
    sp.exp(sp.sin(x) - y / 3) * sp.atan(x * y) + sp.tan(x / 4) - sp.tanh(y),
    (x - y) ** 4 - (x + y) ** 4 + 8 * x * y * (x**2 + y**2),  # == 0: cancellation
    sp.pi * x - sp.E * y + sp.Rational(1, 3),
]


def _mp(expr, point):
    f = sp.lambdify((x, y), expr, modules="mpmath")
    with mpmath.workdps(40):
        return f(*[mpmath.mpf(p) for p in point])


def test_lambdify_constants_are_exact_balls():
    f = arb_lambdify([x], [x + sp.Rational(7, 20), sp.pi * x])
    a, b = f(arb(0))
    assert a.contains(exact_arb(sp.Rational(7, 20)))
    assert not a.contains(arb(0.35 + 1e-15))  # a float reading of 7/20 would sit elsewhere
    assert arb.pi().overlaps(f(arb(1))[1]) and b.is_zero()


def test_lambdify_refuses_non_smooth():
    with pytest.raises(ValueError, match="unsupported"):
        arb_lambdify([x], [sp.Abs(x)])


def test_safe_float_conversion():
    for v in (arb(1) / 3, arb.pi(), -arb(2).sqrt(), arb(0.1) * 3):
        lo, hi = lo_float(v), hi_float(v)
        assert arb(lo) <= v.lower() and arb(hi) >= v.upper()
        assert lo <= float(v.mid()) <= hi


@settings(max_examples=60, deadline=None)
@given(
    k=st.integers(0, len(EXPRS) - 1),
    cx=st.floats(-1.5, 1.5),
    cy=st.floats(-1.5, 1.5),
    rx=st.floats(1e-4, 0.4),
    ry=st.floats(1e-4, 0.4),
    degree=st.sampled_from([2, 3]),
)
def test_taylor_model_encloses(k, cx, cy, rx, ry, degree):
    """At random points of the box the exact value lies between lower() and the range."""
    expr = EXPRS[k]
    f = arb_lambdify([x, y], [expr])
    ctx = Box([arb(rx), arb(ry)], degree)
    tm = f(TM.variable(cx, 0, ctx), TM.variable(cy, 1, ctx))[0]
    lo = tm.lower() if isinstance(tm, TM) else tm
    rng = tm.range() if isinstance(tm, TM) else tm
    gen = np.random.default_rng(k)
    ab = [*gen.uniform(-1, 1, (25, 2)), *[(sx, sy) for sx in (-1, 1) for sy in (-1, 1)]]
    # the points in exact (40-digit) arithmetic: cx + rx in floats can round to a point just
    # outside the box, where the enclosure owes nothing (hypothesis found one, 3e-21 outside)
    with mpmath.workdps(40):
        mp = mpmath.mpf
        pts = [(mp(cx) + mp(a) * mp(rx), mp(cy) + mp(b) * mp(ry)) for a, b in ab]
    for p in pts:
        val = _mp(expr, p)
        assert mpmath.mpf(lo_float(lo)) <= val + mpmath.mpf(10) ** -30
        assert rng.lower() <= arb(float(val)) + 1e-12 and arb(float(val)) - 1e-12 <= rng.upper()


def test_cancellation_reaches_only_the_remainder():
    """(x-y)^4 - (x+y)^4 + 8xy(x^2+y^2) is 0: the model must be tiny, naive intervals are not."""
    f = arb_lambdify([x, y], [EXPRS[3]])
    naive = f(arb(0.5, 0.1), arb(0.3, 0.1))[0]
    widths = []
    for degree in (2, 4):
        ctx = Box([arb(0.1), arb(0.1)], degree)
        tm = f(TM.variable(0.5, 0, ctx), TM.variable(0.3, 1, ctx))[0]
        widths.append(float(tm.range().rad()))
    assert widths[0] < 0.1 * float(naive.rad())
    assert widths[1] < 1e-12  # a quartic is its own degree-4 model: exact cancellation


def test_promote_and_restrict_keep_the_function():
    f = arb_lambdify([x, y], [sp.sin(x) * sp.cos(y) + x**2])
    full = Box([arb(0.05), arb(0.1), arb(0.3)], 2)
    zf = [TM.variable(c, i, full) for i, c in enumerate((0.4, -0.2, 0.0))]
    zq = restrict(zf, 2, 3)
    g = promote(f(*zq)[0], zf[0])
    direct = f(*zf[:2])[0]
    assert g.range().overlaps(direct.range())
    assert abs(float(g.c0.mid()) - float(direct.c0.mid())) < 1e-14


def test_prover_tree_covers_and_rechecks():
    f = arb_lambdify([x, y], [2 + sp.sin(3 * x) * sp.cos(2 * y) - x * y / 10])
    phi = lambda zz: f(*zz)[0]  # noqa: E731
    box = [(-1.0, 1.0), (-0.5, 2.0)]
    pr = prove_positive(phi, box)
    assert pr.proved and pr.leaves >= 1
    leaves = leaves_of(pr.tree, box)
    area = sum((b[0][1] - b[0][0]) * (b[1][1] - b[1][0]) for b in leaves)
    assert math.isclose(area, 2.0 * 2.5, rel_tol=1e-12)
    assert check_tree(phi, box, pr.tree)[0]
    assert not check_tree(phi, box, pr.tree + "L")[0]  # trailing token
    assert not check_tree(phi, box, "L" if pr.tree != "L" else "0LL")[0] or pr.tree == "L"


def test_prover_finds_counterexample():
    f = arb_lambdify([x], [sp.cos(x) - sp.Rational(1, 2)])
    pr = prove_positive(lambda zz: f(*zz)[0], [(0.0, 2.0)])
    assert not pr.proved and pr.counterexample is not None
    assert math.cos(pr.counterexample[0]) < 0.5


def test_lower_bound_is_below_the_minimum():
    f = arb_lambdify([x, y], [EXPRS[0]])
    box = [(0.2, 0.9), (-1.1, -0.3)]
    v = lower_bound(lambda zz: f(*zz)[0], box)
    g = sp.lambdify((x, y), EXPRS[0], "numpy")
    X, Y = np.meshgrid(np.linspace(*box[0], 60), np.linspace(*box[1], 60))
    assert v.lower <= np.min(g(X, Y))


def test_arb_rounds_outward():
    """The ball arithmetic the bounds rest on: results contain the exact (50-digit) values."""
    third = arb(1) / 3
    assert (third * 3).contains(arb(1)) and not third.is_exact()
    with mpmath.workdps(50):
        for x in (1e10, 0.7, -123.456):
            ref = mpmath.sin(mpmath.mpf(x))
            ball = arb(x).sin()
            mid, rad = mpmath.mpf(ball.mid().str(40, radius=False)), mpmath.mpf(float(ball.rad()))
            assert abs(ref - mid) <= rad + mpmath.mpf(10) ** -40
    e = exact_arb(sp.Rational(1, 10))
    assert (e * 10).contains(arb(1)) and not e.is_exact()  # 1/10 is not a binary number
