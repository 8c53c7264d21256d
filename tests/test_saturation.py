"""The saturation type, the built-ins (44)-(46), and property tests of Definition 1's items.

The property tests do not trust the paper: each item is evaluated on independent
re-implementations of (44)-(46) (exact fractions for sigma_h, 60-digit mpmath for sigma_s) and
compared with what the item claims; the closed-form integrals used for items 3-5 are checked
against sympy's integral of the package's own expression.
"""

from __future__ import annotations

from fractions import Fraction

import mpmath as mp
import numpy as np
import pytest
import sympy as sp
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from fpc_verify.errors import InputError
from fpc_verify.model.saturation import X, make_saturation, sigma_h, sigma_s
from fpc_verify.model.saturation_forms import BumpSaturation, from_expression
from fpc_verify.paper.saturation_bump import right_derivatives

SETTINGS = settings(max_examples=40, deadline=None)


@pytest.fixture(autouse=True)
def _sixty_digits():
    # mpmath's precision is global state: other modules (sympy's evalf among them) may leave it
    # lower, so each test sets its own instead of relying on an import-time assignment.
    with mp.workdps(60):
        yield


# --- independent re-implementations -------------------------------------------------------


def sat_h(s: Fraction, M: Fraction) -> Fraction:
    """(44) in exact arithmetic: M sat(s/M)."""
    return max(-M, min(M, s))


def F_h(s: Fraction, M: Fraction) -> Fraction:
    """int_0^s sigma_h: s^2/2 inside, then slope M."""
    a = abs(s)
    return a * a / 2 if a <= M else M * a - M * M / 2


def mpq(v) -> mp.mpf:
    """An mpf of an int, float or Fraction (mpmath does not take Fraction itself)."""
    if isinstance(v, mp.mpf):
        return v
    v = Fraction(v)
    return mp.mpf(v.numerator) / v.denominator


def sat_s(s, L, M):
    """(45)-(46) in mpmath."""
    s, L, M = mpq(s), mpq(L), mpq(M)
    if abs(s) <= L:
        return s
    sg = mp.sign(s)
    return sg * L + (M - L) * mp.tanh((s - sg * L) / (M - L))


def F_s(s, L, M):
    """int_0^s sigma_s: s^2/2 inside, then L^2/2 + L(|s|-L) + (M-L)^2 log cosh((|s|-L)/(M-L))."""
    a, L, M = abs(mpq(s)), mpq(L), mpq(M)
    if a <= L:
        return a * a / 2
    w = M - L
    return L * L / 2 + L * (a - L) + w * w * mp.log(mp.cosh((a - L) / w))


def dplus_s(s, L, M):
    s, L, M = mpq(s), mpq(L), mpq(M)
    if abs(s) <= L:
        return mp.mpf(1)
    return mp.sech((abs(s) - L) / (M - L)) ** 2


fr = st.fractions(min_value=-50, max_value=50, max_denominator=1000)
pos = st.fractions(min_value=Fraction(1, 20), max_value=40, max_denominator=100)
ks = st.fractions(min_value=Fraction(1, 100), max_value=100, max_denominator=100)


@st.composite
def LM(draw):
    M = draw(pos)
    t = draw(
        st.fractions(min_value=Fraction(1, 100), max_value=Fraction(99, 100), max_denominator=100)
    )
    return M * t, M


# --- the type --------------------------------------------------------------------------------


def test_builtins_carry_exact_parameters():
    h = make_saturation("sigma_h", 3.5, None)
    assert h.M == sp.Rational(7, 2) and h.L == h.M and h.sigma_prime_M == 1
    assert h.is_strictly_increasing is False and h.kind == "sigma_h"
    s = make_saturation("sigma_s", "2.5", "2.25")
    assert (s.M, s.L) == (sp.Rational(5, 2), sp.Rational(9, 4))
    assert s.sigma_prime_M == 1 and s.is_strictly_increasing is True
    assert [p.hi for p in s.pieces[:-1]] == [-sp.Rational(9, 4), sp.Rational(9, 4)]


@pytest.mark.parametrize(
    "kind, M, L",
    [("sigma_q", 1, None), ("sigma_h", 0, None), ("sigma_h", 2, 3), ("sigma_s", 2, None)]
    + [("sigma_s", 2, 2), ("sigma_s", 2, 3), ("sigma_s", -1, 0.5), ("sigma_h", "x", None)],
)
def test_bad_parameters_raise_input_error(kind, M, L):
    with pytest.raises(InputError):
        make_saturation(kind, M, L)


def test_expression_uses_declared_parameters_only():
    g = from_expression("M*tanh(x/M)", 2.5)
    assert sp.simplify(g.expr - sp.Rational(5, 2) * sp.tanh(2 * X / 5)) == 0
    assert g.sigma_prime_M is None and g.is_strictly_increasing is None
    assert from_expression("L*x/(L+abs(x))", 2, 1).L == 1
    for bad in ("L*x", "x + y", "__import__('os')", "exp(", "1/0", "foo(x)", "x; 1"):
        with pytest.raises(InputError):
            from_expression(bad, 2)


def test_numpy_values_match_independent_formulas():
    xs = np.linspace(-9, 9, 181)
    h, s = sigma_h(3), sigma_s(2, 3)
    assert np.allclose(h(xs), np.clip(xs, -3, 3), atol=0)
    ref = [float(sat_s(v, 2, 3)) for v in xs]
    assert np.allclose(s(xs), ref, rtol=1e-14, atol=1e-14)
    assert np.allclose(s.dplus(xs), [float(dplus_s(v, 2, 3)) for v in xs], rtol=1e-12)
    # D+sigma_h is the right derivative: 1 at -M, 0 at +M
    assert h.dplus(np.array([-3.0, 3.0])).tolist() == [1.0, 0.0]


def test_closed_form_integrals_agree_with_sympy():
    t = sp.Symbol("t", real=True)
    for g, F in [(sigma_h(3), lambda v: F_h(Fraction(v), Fraction(3))), (sigma_s(2, 3), None)]:
        Fs = sp.integrate(g.expr, (X, 0, t))
        for v in (-7, -2.5, -1, 0.5, 2.5, 8):
            exact = float(Fs.subs(t, sp.Rational(str(v))))
            ref = float(F(v)) if F else float(F_s(v, 2, 3))
            assert exact == pytest.approx(ref, rel=1e-12, abs=1e-12)


def test_bump_counterexample_is_exact():
    b = BumpSaturation()
    for n in range(2, 9):
        h = Fraction(1, 2 ** (n + 3))
        # right difference quotient at n: 1 - h 2^n -> 1
        assert (b.value(n + h) - b.value(n)) / h == 1 - h * 2**n
        # D+ computed from the bump's own sympy expression (no typed derivative)
        d = right_derivatives(b.expr(n), X, [n, Fraction(2 * n + 1, 2)])
        assert d == [1, 0]
    grid = [Fraction(k, 8) for k in range(-80, 81)]
    vals = [b.value(v) for v in grid]
    assert all(u <= v for u, v in zip(vals, vals[1:], strict=False))
    assert all(b.value(-v) == -b.value(v) for v in grid) and max(vals) < Fraction(3, 4)
    assert Fraction(3, 4) - Fraction(1, 2**20) < b.value(10**3) < Fraction(3, 4)
    # the closed form for complete bumps agrees with summing them one by one
    for v in (Fraction(9, 4), Fraction(5, 1), Fraction(33, 8), Fraction(79, 16)):
        direct = min(v, 1) / 2 + sum(b._B(n, v) for n in range(2, int(v) + 2))
        assert b.value(v) == direct


# --- Definition 1 and items 1-7 for sigma_h (exact) -----------------------------------------


@SETTINGS
@given(M=pos, a=fr, b=fr)
def test_sigma_h_definition(M, a, b):
    x1, x2 = min(a, b), max(a, b)
    assert sat_h(x1, M) <= sat_h(x2, M)  # nondecreasing
    assert abs(sat_h(x2, M) - sat_h(x1, M)) <= (x2 - x1)  # Lipschitz 1 = sigma'_M
    assert abs(sat_h(a, M)) <= M  # (b)
    if a != 0:
        assert a * sat_h(a, M) > 0  # (a)
    if abs(a) <= M:
        assert sat_h(a, M) == a  # (c) with L = M
    g = sigma_h(M)
    assert g(float(a)) == pytest.approx(float(sat_h(a, M)), abs=1e-12)


@SETTINGS
@given(M=pos, k=ks, x=fr)
def test_sigma_h_items_1_to_5(M, k, x):
    g = sigma_h(M)
    far = float(M) + 1 + abs(float(x))
    assert g.dplus(far) == 0 and g.dplus(-far) == 0  # item 1 (D+ vanishes beyond M)
    assert 0 <= g.dplus(float(x)) <= 1  # item 2, sigma'_M = 1
    integral = F_h(k * x, M) / k  # int_0^x sigma(kr) dr
    s = sat_h(k * x, M)
    assert s * s / (2 * k) <= integral <= k * x * x / 2  # item 3 (sigma'_M = 1), exact
    if x != 0:
        assert integral > 0  # item 4
    if abs(x) >= 2 / k:  # item 5 via the proof's bound sigma(1)(|x| - 1/k)
        assert integral >= sat_h(Fraction(1), M) * (abs(x) - 1 / k)


@SETTINGS
@given(M=pos, x=fr, eta=fr, frac=st.fractions(min_value=-1, max_value=1, max_denominator=997))
def test_sigma_h_items_6_7(M, x, eta, frac):
    assume(x != 0)
    # item 7: any v with |v| < L = M, here v = frac*M*(1-1/997) (a value of a function v(eta))
    v = frac * M * Fraction(996, 997)
    assert x * (sat_h(x + v, M) - sat_h(v, M)) > 0
    # item 6 does not apply: sigma_h is not strictly increasing, and 6a's conclusion fails
    assert sat_h(M + abs(x), M) - sat_h(M, M) == 0
    # item 7 is sharp: |v| <= L (v = M) is not enough
    assert abs(x) * (sat_h(M + abs(x), M) - sat_h(M, M)) == 0
    # item 6b's bound holds even without strict increase
    assert abs(sat_h(x + eta, M) - sat_h(eta, M)) <= M + abs(sat_h(eta, M))


# --- items for sigma_s (60-digit mpmath) -------------------------------------------------------


@SETTINGS
@given(lm=LM(), a=fr, b=fr)
def test_sigma_s_definition(lm, a, b):
    L, M = lm
    x1, x2 = min(a, b), max(a, b)
    y1, y2 = sat_s(x1, L, M), sat_s(x2, L, M)
    assert y1 <= y2 and y2 - y1 <= mpq(x2 - x1) * (1 + mp.mpf(10) ** -50)
    # tanh(big) rounds to 1 at 60 digits, and L + (M - L) then misses M by an ulp
    assert abs(sat_s(a, L, M)) <= mpq(M) * (1 + mp.mpf(10) ** -50)
    if a != 0:
        assert mpq(a) * sat_s(a, L, M) > 0
    if abs(a) <= L:
        assert sat_s(a, L, M) == mpq(a)


@SETTINGS
@given(lm=LM(), k=ks, x=fr)
def test_sigma_s_items_1_to_5(lm, k, x):
    L, M = lm
    w = M - L
    far = L + 40 * w + abs(x)
    k, x = mpq(k), mpq(x)
    assert dplus_s(far, L, M) < 5 * mp.exp(-80)  # item 1: D+ -> 0 (bound 4 exp(-2(|s|-L)/w))
    assert 0 <= dplus_s(x, L, M) <= 1  # item 2
    integral = F_s(k * x, L, M) / k
    s = sat_s(k * x, L, M)
    tol = mp.mpf(10) ** -40
    assert s * s / (2 * k) <= integral * (1 + tol) + tol  # item 3, lower
    assert integral <= k * x * x / 2 * (1 + tol) + tol  # item 3, upper
    if x != 0:
        assert integral > 0  # item 4
    if abs(x) >= 2 / k:
        assert integral >= sat_s(1, L, M) * (abs(mpq(x)) - 1 / mpq(k)) * (1 - tol)  # item 5


@SETTINGS
@given(lm=LM(), x=fr, a=fr, frac=st.fractions(min_value=-1, max_value=1, max_denominator=997))
def test_sigma_s_items_6_7(lm, x, a, frac):
    L, M = lm
    assume(abs(x) >= Fraction(1, 1000))
    a = max(-(L + 20 * (M - L)), min(L + 20 * (M - L), a))  # keep differences above 60 digits
    bar = sat_s(x + a, L, M) - sat_s(a, L, M)  # sigma_bar of item 6b
    assert mpq(x) * bar > 0  # item 6a, and (a) for sigma_bar
    assert abs(bar) <= (mpq(M) + abs(sat_s(a, L, M))) * (1 + mp.mpf(10) ** -55)  # 6b's bound
    v = frac * L * Fraction(996, 997)  # item 7
    assert mpq(x) * (sat_s(x + v, L, M) - sat_s(v, L, M)) > 0


def test_item_6b_bound_is_sharp_for_sigma_s():
    """sup |sigma_bar| = M + |sigma(a)|: approached as x -> -oo for a > 0."""
    L, M, a = 2, 3, 5
    bound = M + abs(sat_s(a, L, M))
    far = sat_s(-(10**3), L, M) - sat_s(a, L, M)
    assert bound - mp.mpf(10) ** -40 < abs(far) <= bound


# --- inequality (8) for s_D = sigma_h(K_D theta), kappa = max k_Dj ---------------------------


@SETTINGS
@given(
    data=st.lists(st.tuples(ks, pos, fr), min_size=1, max_size=4),
)
def test_inequality_8_with_kappa_max_kD(data):
    K = [k for k, _, _ in data]
    Ms = [M for _, M, _ in data]
    theta = [t for _, _, t in data]
    kappa = max(K)
    s = [sat_h(k * t, M) for k, M, t in zip(K, Ms, theta, strict=True)]
    norm_s = sum(v * v for v in s)
    mid = kappa * sum(t * v for t, v in zip(theta, s, strict=True))
    assert norm_s <= mid <= kappa**2 * sum(t * t for t in theta)
    # and kappa = max k_Dj is the smallest: a slightly smaller kappa fails at theta = e_j M_j/(2k_j)
    j = K.index(kappa)
    t = Ms[j] / (2 * K[j])
    small = kappa * Fraction(999, 1000)
    sj = sat_h(K[j] * t, Ms[j])
    assert sj * sj > small * t * sj


def test_every_form_of_the_builtins_comes_from_one_definition():
    """The GSF (sympy), numpy, scalar-source and arb forms all evaluate sigma_expr."""
    import math

    from flint import arb

    from fpc_verify.kernel.arb import gsf_arb
    from fpc_verify.model.saturation import L_SYM, M_SYM, X, make_saturation, sigma_expr
    from fpc_verify.model.saturation_forms import numpy_sigma, scalar_source

    for kind, L, M in (("sigma_h", None, 2), ("sigma_s", sp.Rational(9, 10), 1)):
        gsf = make_saturation(kind, M, L)
        Lv = sp.Integer(M) if L is None else L
        assert gsf.expr == sigma_expr(kind).subs({L_SYM: Lv, M_SYM: M})
        ns = {"math": math}
        exec(scalar_source(kind, "f"), ns)  # noqa: S102 - generated from sympy, not user text
        fa = gsf_arb(gsf)
        for z in (-3.0, -0.95, -0.5, 0.0, 0.7, 0.9, 1.5, 2.5):
            want = float(gsf.expr.subs(X, sp.Rational(z)).evalf(30))
            assert float(numpy_sigma(kind)(z, float(Lv), float(M))) == pytest.approx(
                want, abs=1e-12
            )
            assert ns["f"](z, float(Lv), float(M)) == pytest.approx(want, abs=1e-12)
            ball = fa(arb(z))
            assert abs(float(ball.mid()) - want) < 1e-12 and float(ball.rad()) < 1e-12
