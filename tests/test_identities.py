"""The exact identity checker: known identities, known non-identities, witnesses checked apart."""

from __future__ import annotations

import mpmath
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from fpc_verify.kernel.identities import TrigRing, arb_compile, check_identity, to_arb
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED

q1, q2, q3, x, y = sp.symbols("q1 q2 q3 x y", real=True)
p = sp.Symbol("p", positive=True)

IDENTITIES = [
    sp.sin(q1) ** 2 + sp.cos(q1) ** 2 - 1,
    sp.sin(q1 + q2) - sp.sin(q1) * sp.cos(q2) - sp.cos(q1) * sp.sin(q2),
    sp.cos(q1 - q2) - sp.cos(q1) * sp.cos(q2) - sp.sin(q1) * sp.sin(q2),
    sp.cos(2 * q1) - 1 + 2 * sp.sin(q1) ** 2,
    sp.sin(3 * q1) - 3 * sp.sin(q1) + 4 * sp.sin(q1) ** 3,
    sp.tan(q1) * sp.cos(q1) - sp.sin(q1),
    sp.sin(q1 + sp.pi / 3) - sp.sin(q1) / 2 - sp.sqrt(3) * sp.cos(q1) / 2,
    sp.sin(q1 + sp.pi / 5) ** 2 + sp.cos(q1 + sp.pi / 5) ** 2 - 1,
    sp.sqrt(x**2 + y**2) ** 2 - x**2 - y**2,
    (sp.sin(q1) + 1) / sp.cos(q1) - (sp.sin(q1) + 1) * sp.cos(q1) / (1 - sp.sin(q1) ** 2),
    sp.sin(q1 + q2 + q3) ** 2 + sp.cos(q1 + q2 + q3) ** 2 - 1,
    p * sp.sin(2 * q2) - 2 * p * sp.sin(q2) * sp.cos(q2),
]

NON_IDENTITIES = [
    sp.sin(q1 + q2) - sp.sin(q1) * sp.cos(q2) + sp.cos(q1) * sp.sin(q2),
    sp.cos(q1) ** 2 - sp.Rational(1, 2),
    sp.sin(2 * q1) - sp.sin(q1) * sp.cos(q1),
    x * sp.sin(q1) - x,
    sp.sqrt(x**2 + 1) - x - 1,
    sp.sin(q1 + sp.pi / 2) - sp.sin(q1),
]


@pytest.mark.parametrize("expr", IDENTITIES, ids=lambda e: sp.sstr(e)[:40])
def test_known_identities_are_proved(expr):
    r = check_identity(expr)
    assert r.status == PROVED, r.evidence


def _mp_eval(expr, witness):
    subs = {}
    for s in expr.free_symbols:
        text = witness[str(s)]
        if text.startswith("2*atan("):
            t = sp.Rational(text[len("2*atan(") : -1])
            subs[s] = 2 * mpmath.atan(mpmath.mpf(t.p) / t.q)
        else:
            r = sp.Rational(text)
            subs[s] = mpmath.mpf(r.p) / r.q
    f = sp.lambdify(list(subs), expr, "mpmath")
    return f(*subs.values())


@pytest.mark.parametrize("expr", NON_IDENTITIES, ids=lambda e: sp.sstr(e)[:40])
def test_non_identities_are_refuted_at_a_point_where_they_are_nonzero(expr):
    r = check_identity(expr)
    assert r.status == REFUTED, r.evidence
    with mpmath.workdps(40):
        val = _mp_eval(expr, r.witness)
        assert abs(val) > 1e-20
        if r.value.endswith("(exact)"):
            exact = sp.Rational(r.value.split()[0])
            assert abs(val - mpmath.mpf(exact.p) / exact.q) < 1e-30
        else:
            assert abs(val - mpmath.mpf(r.value.split()[0])) < 1e-6 * (1 + abs(val))


def test_matrix_entry_is_named():
    M = sp.Matrix([[sp.sin(2 * q1) - 2 * sp.sin(q1) * sp.cos(q1), 0], [0, sp.cos(q1) * x - x]])
    r = check_identity(M)
    assert r.status == REFUTED and r.entry == (1, 1)


def test_floats_are_read_as_rationals_and_said_so():
    r = check_identity(
        sp.Float("0.1") * sp.sin(q1) ** 2 + sp.Rational(1, 10) * sp.cos(q1) ** 2 - sp.Float("0.1")
    )
    assert r.status == PROVED
    assert any("1/10" in n for n in r.notes)


def test_hidden_relations_between_opaque_atoms_are_not_refuted():
    # true identities the ring cannot see: a sound checker must not call them refuted
    for e in (sp.Abs(x) ** 2 - x**2, sp.log(p * x**2 + 1) - sp.log(p * x**2 + 1)):
        assert check_identity(e).status in (PROVED, NOT_REFUTED)
    r = check_identity(sp.log(p * (x**2 + 1)) - sp.log(p) - sp.log(x**2 + 1))
    assert r.status == NOT_REFUTED


def test_ring_reduction_is_a_normal_form():
    ring = TrigRing([sp.sin(q1) ** 4], extra=[])
    f = ring.frac(sp.sin(q1) ** 4 - (1 - sp.cos(q1) ** 2) ** 2)
    assert ring.reduce(f.num).is_zero()
    g = ring.frac(sp.sin(q1) ** 3)
    assert max(ring.reduce(g.num).degrees()[:1]) <= 1  # s-degree at most 1 after reduction


def test_ball_evaluation_encloses_the_value():
    f = arb_compile(sp.sin(x) + sp.sqrt(x) * sp.exp(-x), [x])
    ball = f(to_arb(sp.Rational(1, 3)))
    with mpmath.workdps(30):
        third = mpmath.mpf(1) / 3
        true = mpmath.sin(third) + mpmath.sqrt(third) * mpmath.exp(-third)
    assert abs(float(ball.mid()) - float(true)) < 1e-12
    assert float(ball.rad()) < 1e-12


_terms = st.lists(
    st.tuples(st.integers(-3, 3), st.integers(-2, 2), st.integers(-2, 2), st.booleans()),
    min_size=1,
    max_size=4,
)


@settings(max_examples=25, deadline=None)
@given(_terms, st.integers(1, 5))
def test_random_trig_polynomials_against_sympy_expand_trig(terms, k):
    """Any trig polynomial equals sympy's own expansion of it (an independent rewriting)."""
    e = sum(
        c * (sp.sin(a * q1 + b * q2) if s else sp.cos(a * q1 + b * q2)) ** 2 for c, a, b, s in terms
    )
    other = sp.expand(sp.expand_trig(e))
    assert check_identity(e - other).status == PROVED
    r = check_identity(e - other + sp.Rational(1, k) * sp.sin(q1) * sp.cos(q2))
    assert r.status == REFUTED
