"""The kernel's compact Definition 1 / (8) check (what certify and recheck load) agrees with the
full saturation checker on the built-ins, and changes its verdict when the function changes."""

from __future__ import annotations

import pytest
import sympy as sp

from fpc_verify.kernel.gsf import gsf_claims, kappa_claim, pieces
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED
from fpc_verify.model.saturation import X, make_saturation, sigma_expr
from fpc_verify.paper.saturation_check import check_saturation

R = sp.Rational


@pytest.mark.parametrize(
    "kind, M, L",
    [("sigma_h", 1, None), ("sigma_h", R(7, 2), None), ("sigma_s", 1, R(9, 10)),
     ("sigma_s", R(5, 2), R(9, 4)), ("sigma_s", 8, R(36, 5))],
)  # fmt: skip
def test_agrees_with_the_full_checker(kind, M, L):
    g = make_saturation(kind, M, L)
    c = gsf_claims(g.expr, g.M, g.sigma_prime_M)
    full = check_saturation(g)
    assert c["gsf"].status == full.item("gsf").status == PROVED
    assert c["si"].status == full.item("si").status
    assert c["si"].status == (PROVED if kind == "sigma_s" else REFUTED)
    assert full.gsf.sigma_prime_M == g.sigma_prime_M == 1  # the bound beta_F, beta_P use
    assert c["ratio"].status == PROVED


def _claims(expr, M=1, smax=1):
    return gsf_claims(sp.sympify(expr), sp.sympify(M), sp.sympify(smax))


def test_verdicts_follow_the_expression():
    base = sigma_expr("sigma_h", X, 1, 1)
    assert _claims(base)["gsf"].status == PROVED
    # a jump at x = 1: not continuous, so neither monotone nor Lipschitz is proved
    jump = sp.Piecewise((-1, X < -1), (X, X <= 1), (R(1, 2), True))
    assert _claims(jump)["gsf"].status == NOT_REFUTED
    # the declared sigma'_M too small for the slope
    assert _claims(base, smax=R(1, 2))["gsf"].status == NOT_REFUTED
    # bound M too small
    assert _claims(base, M=R(1, 2))["gsf"].status == NOT_REFUTED
    # sigma(0) != 0 fails (a)
    shifted = sp.Piecewise((-1, X < -1), (X / 2 + R(1, 2), X <= 1), (1, True))
    assert _claims(shifted)["gsf"].status != PROVED
    # a decreasing piece
    down = sp.Piecewise((-1, X < -1), (X, X <= 1), (2 - X, X <= R(3, 2)), (R(1, 2), True))
    assert _claims(down)["gsf"].status != PROVED
    # strict increase: sigma_s yes; a flat piece refutes it with a printed pair
    s = sigma_expr("sigma_s", X, R(9, 10), 1)
    assert _claims(s)["si"].status == PROVED
    si = _claims(base)["si"]
    assert si.status == REFUTED and "constant on" in si.evidence


def test_pieces_read_the_piecewise_and_refuse_other_forms():
    ps = pieces(sigma_expr("sigma_h", X, 2, 2))
    assert [(lo, hi) for _, lo, hi in ps] == [(-sp.oo, -2), (-2, 2), (2, sp.oo)]
    with pytest.raises(ValueError):
        pieces(sp.Piecewise((X, X > 1), (0, True)))
    c = _claims(sp.Piecewise((X, X > 1), (0, True)))
    assert c["gsf"].status == NOT_REFUTED


def test_kappa_smallest_and_below():
    sats = [make_saturation("sigma_h", R(1, 2)), make_saturation("sigma_s", 1, R(9, 10))]
    ok, kmin = kappa_claim(sats, [1.0, 2.0], R(2))
    assert ok.status == PROVED and kmin == 2
    bad, _ = kappa_claim(sats, [1.0, 2.0], R(199, 100))
    assert bad.status == REFUTED and "theta = (0, " in bad.evidence
    # an unproved sigma'_M leaves (8) open instead of proved
    g = make_saturation("sigma_h", 1)
    from dataclasses import replace

    low = replace(g, sigma_prime_M=R(1, 2))
    c, k = kappa_claim([low], [1.0], R(1))
    assert c.status == NOT_REFUTED and k is None
