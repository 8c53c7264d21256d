"""The checker: verdicts for the built-ins, classification of non-examples, printed
counterexamples that are re-verified here independently, and the Definition-level findings."""

from __future__ import annotations

import re
from functools import cache

import mpmath as mp
import pytest
import sympy as sp
from flint import arb

from fpc_verify.errors import InputError
from fpc_verify.kernel.enclosure1d import at_point, prove_ge
from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED, STATUSES, Claim
from fpc_verify.model.saturation import X, sigma_h, sigma_s
from fpc_verify.model.saturation_forms import from_expression
from fpc_verify.paper.saturation_check import DEFINITION, STATEMENTS, check_saturation
from fpc_verify.paper.saturation_kappa import check_kappa

ALL_IDS = list(STATEMENTS)


@cache
def report(name: str, L=None, kd=(1,), kappa=None):
    makers = {
        "h": lambda: sigma_h("3.5"),
        "s": lambda: sigma_s("2.25", "2.5"),
        "tanh": lambda: from_expression("M*tanh(x/M)", "2.5"),
        "sin": lambda: from_expression("sin(x)", 1),
        "x": lambda: from_expression("x", "2.5"),
        "offset": lambda: from_expression("max(-1, min(1, x + 0.5))", 1),
        "sqrt": lambda: from_expression("sign(x)*min(sqrt(abs(x)), 1)", 1),
    }
    return check_saturation(makers[name](), L=L, K_D=list(kd), kappa=kappa)


def status(r, cid):
    return r.item(cid).status


#: Items whose verdict, when it holds, is Definition 1's hand argument applied (cited).
ARGUED = {"item3", "item4", "item5", "item6.a", "item6.b", "item7"}


def established(r, cid) -> bool:
    """proved, or cited with its theorem named and every claim it uses proved for r."""
    it = r.item(cid)
    if it.status == CITED:
        assert it.cites and cid in ARGUED, (cid, it.evidence)
        return all(r.item(u).status == PROVED for u in it.uses)
    return it.status == PROVED


def test_every_item_reported_with_one_of_three_words():
    r = report("s")
    assert [i.id for i in r.items] == ALL_IDS
    for it in r.items:
        d = it.to_dict()
        assert d["status"] in STATUSES and d["evidence"] and d["id"] == it.id
    with pytest.raises(ValueError):
        Claim("x", "probably", "")


def test_sigma_s_everything_proved():
    r = report("s")
    assert all(established(r, i.id) for i in r.items), [(i.id, i.status) for i in r.items]
    assert {i.id for i in r.items if i.status == CITED} == ARGUED  # hand arguments: not proved
    assert r.gsf.sigma_prime_M == 1 and r.gsf.is_strictly_increasing is True
    assert r.L_max == sp.Rational(9, 4) and r.exit_code(False) == 0 == r.exit_code(True)
    assert r.item("item6.a").applies is True and r.item("item7").applies is True
    assert "every v" in r.item("item7").evidence
    assert "ball arithmetic" not in r.item("def1.nondecreasing").evidence  # symbolic here


def test_sigma_h_verdicts():
    r = report("h")
    want_refuted = {"si"}
    for it in r.items:
        if it.id in want_refuted:
            assert it.status == REFUTED, (it.id, it.evidence)
        else:
            assert established(r, it.id), (it.id, it.status, it.evidence)
    assert r.gsf.sigma_prime_M == 1 and r.gsf.is_strictly_increasing is False
    assert r.L_max == sp.Rational(7, 2)
    # item 6 does not apply; item 7 holds for |v| < M and the printed failure at v = M is real
    assert r.item("item6.a").applies is False and r.item("item6.b").applies is False
    ev = r.item("item7").evidence
    assert "|v(eta)| < L = 7/2" in ev and "fails for v = 7/2" in ev
    g = sigma_h("3.5")
    assert g(3.5 + 1) - g(3.5) == 0
    # the constant pair printed for "not strictly increasing" is a real counterexample
    x1, x2 = map(
        sp.Rational, re.search(r"sigma\((\S+)\) = sigma\((\S+)\)", r.item("si").evidence).groups()
    )
    assert x1 < x2 and g.sympy(x1) == g.sympy(x2)


def test_tanh_is_a_strictly_increasing_gsf_but_no_lgsf():
    r = report("tanh")
    for cid in ("gsf", "si", "item1", "item2", "item3", "item4", "item5", "item6.b", "eq8"):
        assert established(r, cid), (cid, r.item(cid).evidence)
    assert status(r, "def1.c") == REFUTED and r.L_max == 0
    assert "Taylor" in r.item("def1.c").evidence
    assert r.item("item7").applies is False and r.exit_code(False) == 0
    # with a declared L the counterexample point is printed, and it is right
    r1 = report("tanh", L=sp.Integer(1))
    assert status(r1, "def1.c") == REFUTED and r1.exit_code(True) == 1
    assert "sigma(1)" in r1.item("def1.c").evidence
    assert 2.5 * mp.tanh(1 / 2.5) != 1


def test_sin_is_not_monotone_and_the_pair_is_real():
    r = report("sin")
    assert status(r, "def1.nondecreasing") == REFUTED and status(r, "gsf") == REFUTED
    x1, x2 = map(
        sp.Rational,
        re.search(r"x1 = (\S+) < x2 = (\S+) ", r.item("def1.nondecreasing").evidence).groups(),
    )
    with mp.workdps(30):
        assert x1 < x2 and mp.sin(mp.mpf(x1.p) / x1.q) > mp.sin(mp.mpf(x2.p) / x2.q)
    assert status(r, "item1") == REFUTED and status(r, "item5") == REFUTED
    assert status(r, "def1.lipschitz") == NOT_REFUTED  # no proof engine for it: said honestly
    assert r.exit_code(False) == 1


def test_identity_is_unbounded():
    r = report("x")
    assert status(r, "def1.b") == REFUTED and status(r, "gsf") == REFUTED
    q = sp.Rational(re.search(r"sigma\((\S+)\)\|", r.item("def1.b").evidence).group(1))
    assert abs(q) > sp.Rational(5, 2)
    assert status(r, "item1") == REFUTED  # D+sigma = 1 does not tend to 0
    assert status(r, "item6.b") == REFUTED and r.item("item6.b").applies is True
    assert status(r, "item3") == CITED and established(r, "item3")  # holds without boundedness


def test_hard_saturation_not_vanishing_at_zero():
    r = report("offset")
    assert status(r, "def1.a") == REFUTED and status(r, "gsf") == REFUTED
    assert "sigma(0) = 1/2" in r.item("def1.a").evidence
    assert status(r, "def1.nondecreasing") == PROVED and status(r, "def1.lipschitz") == PROVED
    assert status(r, "item4") == REFUTED and status(r, "eq8") == REFUTED


def test_bounded_monotone_not_lipschitz_at_zero():
    r = report("sqrt")
    assert status(r, "def1.nondecreasing") == PROVED and status(r, "def1.b") == PROVED
    assert status(r, "def1.lipschitz") == REFUTED and status(r, "gsf") == REFUTED
    assert "0-" in r.item("def1.lipschitz").evidence or "0+" in r.item("def1.lipschitz").evidence
    assert status(r, "item2") == REFUTED and r.gsf.sigma_prime_M is None


@pytest.mark.parametrize(
    "text, M, L, cid, want",
    [
        ("atan(x)", 1, None, "def1.b", REFUTED),  # sup = pi/2 > 1
        ("atan(x)", 2, None, "gsf", PROVED),
        ("x/(1+abs(x))", 1, "0.5", "def1.c", REFUTED),
        ("min(max(x, -1), 1)", 1, "1", "lgsf", PROVED),
        ("min(max(x, -1), 1)", 1, "1.5", "def1.c", REFUTED),  # L > M
        ("2*min(max(x, -1), 1)", 2, None, "eq8", REFUTED),  # slope 2 at 0: kappa = 1 too small
        ("sqrt(x)", 1, None, "gsf", REFUTED),  # not real for x < 0
    ],
)
def test_more_functions(text, M, L, cid, want):
    r = check_saturation(from_expression(text, M, L))
    assert status(r, cid) == want, r.item(cid).evidence


def test_definition_level_findings():
    assert DEFINITION["item1"].status == REFUTED and "bump" in DEFINITION["item1"].evidence
    for cid in ("item2", "item3", "item4", "item5", "item6.a", "item6.b", "item7", "eq8"):
        c = DEFINITION[cid]  # hand proofs: cited, with the theorem and the clauses they use
        assert c.status == CITED and c.cites and c.to_dict()["cites"] == c.cites, cid
        assert all(u in STATEMENTS for u in c.uses), (cid, c.uses)
    assert report("s").item("item1").implied.status == REFUTED


def test_check_kappa_for_the_paper_gains():
    ok = check_kappa(["sigma_h"] * 3, [100, 100, 100], [3, 5, 30], 100)
    assert ok.status == PROVED and "smallest kappa" in ok.evidence and "= 100" in ok.evidence
    bad = check_kappa(["sigma_h", "sigma_s"], [100, 120], [3, 5], 119, [None, 4])
    assert bad.status == REFUTED
    # the printed theta really violates the left inequality of (8)
    t = sp.Rational(re.search(r"theta = \(0, (\S+)\)", bad.evidence).group(1))
    s = sigma_s(4, 5).sympy(120 * t)
    assert s**2 > 119 * t * s
    with pytest.raises(InputError):
        check_kappa(["sigma_h"], [1, 2], [1], 1)
    with pytest.raises(InputError):
        check_kappa(["sigma_s"], [1], [2], 1)


def test_eq8_with_gains_in_the_checker():
    r = report("h", kd=(100, 50), kappa=sp.Integer(99))
    assert status(r, "eq8") == REFUTED and "smallest kappa" in r.item("eq8").evidence
    assert status(report("h", kd=(100, 50)), "eq8") == PROVED  # default kappa = max k_Dj


def test_enclosures_contain_true_values_and_refuse_false_claims():
    e = sp.tanh(X / 3) * sp.atan(X) + sp.sqrt(1 + X**2) - sp.Abs(X - 1) + sp.Min(X, 2)
    for q in (sp.Rational(-7, 3), sp.Rational(1, 7), sp.Integer(5)):
        v = at_point(e, q)
        ref = arb(str(sp.N(e.subs(X, q), 40))) + arb(0, 1e-35)  # within 1e-35 of the truth
        assert v.overlaps(ref) and v.rad() < 1e-10
        assert not v.overlaps(ref + 1e-9)  # and the enclosure is tight enough to tell
    assert prove_ge(1 - sp.tanh(X) ** 2, -sp.oo, sp.oo) is not None
    assert prove_ge(sp.Rational(5, 2) - X, -sp.oo, sp.Rational(5, 2)) is not None
    assert prove_ge(sp.Rational(5, 2) - X, -sp.oo, 3) is None  # false near x = 3
    assert prove_ge(sp.cos(X), -1, 1, strict=True) is not None
    assert prove_ge(sp.cos(X), -2, 2, strict=True) is None  # false near +-2
    assert prove_ge(1 / X**2, -1, 1) is None  # infinite at 0: no proof


def test_item1_refutation_is_computed_from_the_bump_itself():
    """Issue 10.2: D+sigma comes from the bump's expression, so removing the bumps (from the
    pieces both value() and expr() are built from) makes the refutation go away; a value() that
    no longer matches the expression is an error, not a refutation."""
    from fractions import Fraction

    from fpc_verify.model.saturation_forms import BumpSaturation
    from fpc_verify.paper.saturation_bump import bump_item1_claim

    assert bump_item1_claim().status == REFUTED

    class NoBumps(BumpSaturation):
        @staticmethod
        def _pieces(n):
            return [(None, lambda s: 0 * s)]

        def value(self, s):
            s = Fraction(s)
            t = min(abs(s), Fraction(1)) / 2
            return t if s >= 0 else -t

    flat = bump_item1_claim(NoBumps())
    assert flat.status == NOT_REFUTED and "do not oscillate" in flat.evidence

    class ValueWithoutBumps(BumpSaturation):
        value = NoBumps.value

    assert bump_item1_claim(ValueWithoutBumps()).status not in (REFUTED, PROVED)


def test_right_derivatives_of_piecewise_expressions():
    from fpc_verify.model.saturation import X
    from fpc_verify.paper.saturation_bump import right_derivatives

    e = sp.Min(X, 1) / 2 + sp.Abs(X - 3) + sp.Piecewise((X**2, X <= 2), (4 * X - 4, True))
    assert right_derivatives(e, X, [0, 1, 2, 3]) == [
        sp.Rational(1, 2) - 1 + 0,
        0 - 1 + 2,
        0 - 1 + 4,
        0 + 1 + 4,
    ]
    with pytest.raises(ValueError):
        right_derivatives(sp.Piecewise((X, X**2 <= 1), (1, True)), X, [0])
