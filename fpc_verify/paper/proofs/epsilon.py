"""The bounds eps_2, eps_3, eps_4 of (20)-(22) and (25): the three 2x2 forms of (36) are positive
definite exactly when eps is below them.

Each is checked as an exact factorisation of the form's determinant, e.g.
det [[eps, -eps kappa], [-eps kappa, kappa beta_d]] = eps kappa^2 (eps_2 - eps), with the (1,1)
entry positive; eps_1 of (19) is treated in :mod:`.appendix_b`. (18) then combines them with (36).
"""

from __future__ import annotations

import sympy as sp

from fpc_verify.paper.proof import Outcome, Step
from fpc_verify.paper.proofs._checks import identity
from fpc_verify.paper.proofs._setting import Common

TITLE = "eps bounds (18)-(22), (25)"
ORDER = 4
CONCLUSION = ("E.20", "E.21", "E.22", "E.25")
POS = ("eps, kappa, beta_d, f_m, f_M, k_c, B_FP, mu_M, beta_F, beta_P > 0",)


def Q2(c):
    return sp.Matrix([[c.eps, -c.eps * c.kappa], [-c.eps * c.kappa, c.kappa * c.beta_d]])


def Q3(c):
    return sp.Matrix([[c.kappa * c.beta_d, -c.kappa], [-c.kappa, c.f_m - c.eps * c.beta_M]])


def Q4(c):
    return sp.Matrix([[c.eps, -c.eps * c.f_M], [-c.eps * c.f_M, c.f_m - c.eps * c.beta_M]])


def eps2(c):
    return c.beta_d / c.kappa  # (20)


def eps3(c):
    return (c.beta_d * c.f_m - c.kappa) / (c.beta_d * c.beta_M)  # (21)


def eps4(c):
    return c.f_m / (c.beta_M + c.f_M**2)  # (22)


def _step(i, eq, text, Q, bound, factor, why, uses=()):
    c0 = Common()

    def cert(c):
        return c.det(Q(c)), "==", factor(c) * (bound(c) - c.eps)

    def check():
        out = identity(cert, scalar=True)
        if out.status != "proved":
            return out
        return Outcome(
            "proved",
            f"exact certificate det = {sp.sstr(factor(c0))} * ({sp.sstr(bound(c0))} - eps); {why}",
            "exact certificate + sign of factors",
        )

    def claim():
        return sp.Equivalent(sp.Symbol(f"{sp.sstr(Q(c0).tolist())} > 0"), sp.Lt(c0.eps, bound(c0)))

    return Step(i, eq, "definiteness", text, claim, check, assumes=POS, uses=uses)


def steps() -> list[Step]:
    c0 = Common()

    def f25(c):
        return eps3(c), "==", c.f_m * (c.beta_d - c.kappa / c.f_m) / (c.beta_d * c.beta_M)

    def check25():
        out = identity(f25, scalar=True)
        if out.status != "proved":
            return out
        return Outcome(
            "proved",
            "exact: eps_3 = f_m (beta_d - kappa/f_m) / (beta_d beta_M), so eps_3 > 0 iff "
            "beta_d > kappa/f_m (25)",
            "exact certificate + sign of factors",
        )

    return [
        _step(
            "E.20",
            "(20)",
            "the form of w_2 in (36) is positive definite iff eps < eps_2 = beta_d/kappa",
            Q2,
            eps2,
            lambda c: c.eps * c.kappa**2,
            "(1,1) entry eps > 0",
        ),
        _step(
            "E.21",
            "(21)",
            "the form of w_3 in (36) is positive definite iff eps < eps_3",
            Q3,
            eps3,
            lambda c: c.kappa * c.beta_d * c.beta_M,
            "(1,1) entry kappa beta_d > 0",
        ),
        _step(
            "E.22",
            "(22)",
            "the form of w_4 in (36) is positive definite iff eps < eps_4",
            Q4,
            eps4,
            lambda c: c.eps * (c.beta_M + c.f_M**2),
            "(1,1) entry eps > 0; then also f_m - eps beta_M > 0",
        ),
        Step(
            "E.25",
            "(25)",
            "implication",
            "eps_3 > 0 (so (18) can hold) iff beta_d > kappa/f_m",
            lambda: sp.Equivalent(sp.Gt(eps3(c0), 0), sp.Gt(c0.beta_d, c0.kappa / c0.f_m)),
            check25,
            assumes=POS,
        ),
    ]
