"""Appendix B, (62)-(69): positive definiteness of W_1 in (31), and eps_1 of (19) against (67).

Every "iff" of the appendix is checked as an exact factorisation: e.g. (63) = mu_M^2 (eps_0 - eps)
(eps_0 + eps) with eps_0 = sqrt(alpha mu_m / (mu_M^2 beta_F)), so with all constants positive the
sign of (63) is the sign of eps_0 - eps. Sylvester's criterion is replaced by an exact LDL^T
factorisation of A (congruence preserves definiteness, and the pivots are ratios of the minors).

Found: the symbol eps_1 means two different things, sqrt(mu_m / (mu_M^2 (beta_F + beta_P))) in
(19) and sqrt(alpha mu_m / (mu_M^2 (beta_F + beta_P))) in (67). They differ unless alpha = 1;
(19) together with (32) is equivalent to (67), which is what the proof needs.
"""

from __future__ import annotations

import sympy as sp

from fpc_verify.kernel.status import NOT_REFUTED
from fpc_verify.paper.proof import Outcome, Step
from fpc_verify.paper.proofs._checks import LOGIC, SYLVESTER, argument, explain, identity, positive
from fpc_verify.paper.proofs._setting import Common

TITLE = "Appendix B: W_1 positive definite"
ORDER = 3
CONCLUSION = ("B.W1", "B.W1c")
POS = ("alpha, beta_F, beta_P, mu_m, mu_M, eps > 0",)


def _A(c: Common) -> sp.Matrix:
    e = c.eps * c.mu_M
    return sp.Matrix(
        [[c.alpha / c.beta_F, -e, 0], [-e, c.mu_m, -e], [0, -e, c.alpha / c.beta_P]]
    )  # (62)


def _eps0(c):
    return sp.sqrt(c.alpha * c.mu_m / (c.mu_M**2 * c.beta_F))  # (64)


def _eps1_67(c):
    return sp.sqrt(c.alpha * c.mu_m / (c.mu_M**2 * (c.beta_F + c.beta_P)))  # (67)


def _eps1_19(c):
    return sp.sqrt(c.mu_m / (c.mu_M**2 * (c.beta_F + c.beta_P)))  # (19)


def _d2(c):
    return c.det(_A(c)[:2, :2])


def _lr(f):
    lhs, _, rhs = f(Common())
    return lhs, rhs


def steps() -> list[Step]:
    def f63(c):
        return _d2(c), "==", c.alpha * c.mu_m / c.beta_F - c.mu_M**2 * c.eps**2

    def f64cert(c):
        e0 = _eps0(c)
        return _d2(c), "==", c.mu_M**2 * (e0 - c.eps) * (e0 + c.eps)

    def f65a(c):
        A = _A(c)
        cof = A[0, 0] * c.det(A[1:, 1:]) + c.eps * c.mu_M * c.det(
            sp.Matrix([[A[1, 0], A[1, 2]], [A[2, 0], A[2, 2]]])
        )
        return c.det(A), "==", cof

    def f65b(c):
        a, bF, bP, mm, mM, e = c.alpha, c.beta_F, c.beta_P, c.mu_m, c.mu_M, c.eps
        return (
            c.det(_A(c)),
            "==",
            a**2 * mm / (bF * bP) - a * mM**2 * e**2 / bF - a * mM**2 * e**2 / bP,
        )

    def f65c(c):
        a, bF, bP, mm, mM, e = c.alpha, c.beta_F, c.beta_P, c.mu_m, c.mu_M, c.eps
        return c.det(_A(c)), "==", a**2 * mm / (bF * bP) - (1 / bF + 1 / bP) * a * mM**2 * e**2

    def g66(c):  # (66) as lhs - rhs
        return (
            c.alpha * c.mu_m / (c.beta_F * c.beta_P)
            - (1 / c.beta_F + 1 / c.beta_P) * c.mu_M**2 * c.eps**2
        )

    def f66cert(c):
        return c.det(_A(c)), "==", c.alpha * g66(c)

    def f67cert(c):
        e1 = _eps1_67(c)
        return (
            g66(c),
            "==",
            (c.beta_F + c.beta_P) * c.mu_M**2 / (c.beta_F * c.beta_P) * (e1 - c.eps) * (e1 + c.eps),
        )

    def f6764(c):
        return (
            _eps0(c) ** 2 - _eps1_67(c) ** 2,
            "==",
            c.alpha * c.mu_m * c.beta_P / (c.mu_M**2 * c.beta_F * (c.beta_F + c.beta_P)),
        )

    def fldl(c):
        A = _A(c)
        d1, d2, d3 = A[0, 0], c.det(A[:2, :2]), c.det(A)
        L = sp.Matrix([[1, 0, 0], [A[1, 0] / d1, 1, 0], [0, A[2, 1] * d1 / d2, 1]])
        return A, "==", L * sp.diag(d1, d2 / d1, d3 / d2) * L.T

    def f68cert(c):
        e1 = _eps1_67(c)
        return (
            c.alpha - (c.beta_F + c.beta_P) * c.mu_M**2 * c.eps**2 / c.mu_m,
            "==",
            (c.beta_F + c.beta_P) * c.mu_M**2 / c.mu_m * (e1**2 - c.eps**2),
        )

    def f69(c):
        return (
            c.eps**2 / _eps1_67(c) ** 2,
            "==",
            (c.beta_F + c.beta_P) * c.mu_M**2 * c.eps**2 / (c.alpha * c.mu_m),
        )

    def f19(c):
        return _eps1_19(c), "==", _eps1_67(c)

    def f32cert(c):  # alpha - eps^2/eps1(19)^2 = (eps1(67)^2 - eps^2) / eps1(19)^2
        return (
            c.alpha - c.eps**2 / _eps1_19(c) ** 2,
            "==",
            (_eps1_67(c) ** 2 - c.eps**2) / _eps1_19(c) ** 2,
        )

    def W1c(c):
        return sp.Matrix(
            [[c.alpha / (c.beta_F + c.beta_P), -c.eps * c.mu_M], [-c.eps * c.mu_M, c.mu_m]]
        )

    def fW1c(c):
        e1 = _eps1_67(c)
        return c.det(W1c(c)), "==", c.mu_M**2 * (e1 - c.eps) * (e1 + c.eps)

    def disp(f):
        return lambda: (lambda lhs, op, rhs: sp.Eq(lhs, rhs, evaluate=False))(*f(Common()))

    def cert_step(i, eq, text, claim_fn, cert, why, uses=(), assumes=POS, key=None, also=(), **kw):
        """An "iff" or ">" by an exact factorisation ``lhs == rhs``: ``rhs / key`` (all factors
        but the one whose sign decides, or all of ``rhs`` when ``key`` is None) and each
        expression of ``also`` are checked structurally > 0 from the positivity of the symbols."""

        def check(cert=cert, why=why, key=key, also=also):
            out = identity(cert, scalar=True)
            if out.status != "proved":
                return out
            c = Common()
            _, _, rhs = cert(c)
            rest = rhs if key is None else rhs / key(c)
            bad = [e for e in (rest, *(a(c) for a in also)) if not positive(sp.sympify(e))]
            if bad:
                return Outcome(
                    NOT_REFUTED,
                    f"exact identity holds, but factor {sp.sstr(bad[0])} not provably > 0",
                    "exact certificate (failed)",
                )
            return Outcome(
                "proved",
                f"exact certificate: {why} ({sp.sstr(rest)} > 0 checked structurally)",
                "exact certificate + sign of factors",
            )

        return Step(i, eq, "implication", text, claim_fn, check, assumes=assumes, uses=uses, **kw)

    c0 = Common()
    return [
        Step(
            "B.62",
            "(62)",
            "definition",
            "the matrix A of W_1 (31)",
            lambda: sp.Eq(sp.MatrixSymbol("A", 3, 3), sp.ImmutableMatrix(_A(c0)), evaluate=False),
            lambda: identity(lambda c: (_A(c), "==", _A(c).T), scalar=True),
            assumes=POS,
        ),
        Step(
            "B.syl",
            "(62)",
            "definiteness",
            "Sylvester: A > 0 iff its leading minors d1, d2, d3 > 0 (exact LDL^T with pivots d1, "
            "d2/d1, d3/d2)",
            disp(fldl),
            lambda: _note(
                identity(fldl, scalar=True),
                "A = L diag(d1, d2/d1, d3/d2) L^T exactly; congruence keeps definiteness",
            ),
            assumes=POS,
            uses=("B.62",),
        ),
        Step(
            "B.63",
            "(63)",
            "identity",
            "the second leading minor",
            disp(f63),
            lambda: identity(f63, scalar=True),
            assumes=POS,
            uses=("B.62",),
        ),
        cert_step(
            "B.64",
            "(64)",
            "(63) > 0 iff eps < eps_0",
            lambda: sp.Equivalent(sp.Gt(_d2(c0), 0), sp.Lt(c0.eps, _eps0(c0))),
            f64cert,
            "d2 = mu_M^2 (eps_0 - eps)(eps_0 + eps), other factors > 0",
            key=lambda c: _eps0(c) - c.eps,
            uses=("B.63",),
        ),
        Step(
            "B.65",
            "(65)",
            "identity",
            "det A by cofactors, then collected (three lines)",
            lambda: sp.Tuple(*(sp.Eq(*_lr(f), evaluate=False) for f in (f65a, f65b, f65c))),
            lambda: _all((f65a, f65b, f65c)),
            assumes=POS,
            uses=("B.62",),
        ),
        cert_step(
            "B.66",
            "(66)",
            "det A > 0 iff (66)",
            lambda: sp.Equivalent(sp.Gt(sp.Symbol("det(A)"), 0), sp.Gt(g66(c0), 0)),
            f66cert,
            "det A = alpha * ((66) lhs - rhs), alpha > 0",
            key=g66,
            uses=("B.65",),
        ),
        cert_step(
            "B.67",
            "(67)",
            "(66) iff eps < eps_1 = sqrt(alpha mu_m / (mu_M^2 (beta_F + beta_P)))",
            lambda: sp.Equivalent(sp.Gt(g66(c0), 0), sp.Lt(c0.eps, _eps1_67(c0))),
            f67cert,
            "(66) lhs - rhs = (beta_F + beta_P) mu_M^2 / (beta_F beta_P) (eps_1 - eps)"
            "(eps_1 + eps)",
            key=lambda c: _eps1_67(c) - c.eps,
            uses=("B.66",),
        ),
        cert_step(
            "B.67<64",
            "(64),(67)",
            "eps_1 < eps_0, so (67) implies (64)",
            lambda: sp.Lt(_eps1_67(c0), _eps0(c0)),
            f6764,
            "eps_0^2 - eps_1^2 = alpha mu_m beta_P / (mu_M^2 beta_F (beta_F + beta_P)) > 0",
        ),
        Step(
            "B.A",
            "(67)",
            "definiteness",
            "(67) implies A > 0",
            lambda: sp.Implies(sp.Lt(c0.eps, _eps1_67(c0)), sp.Symbol("A > 0")),
            argument(
                "d1 = alpha/beta_F > 0; (67) => (64) (B.67<64) => d2 > 0 (B.64); (67) => det A > 0 "
                "(B.66, B.67); Sylvester (B.syl)"
            ),
            assumes=POS,
            cites=SYLVESTER,
            uses=("B.syl", "B.64", "B.66", "B.67", "B.67<64"),
        ),
        cert_step(
            "B.68",
            "(68)",
            "(67) iff alpha > (beta_F + beta_P) mu_M^2 eps^2 / mu_m",
            lambda: sp.Equivalent(
                sp.Lt(c0.eps, _eps1_67(c0)),
                sp.Gt(c0.alpha, (c0.beta_F + c0.beta_P) * c0.mu_M**2 * c0.eps**2 / c0.mu_m),
            ),
            f68cert,
            "alpha - (68) rhs = (beta_F + beta_P) mu_M^2 / mu_m (eps_1^2 - eps^2)",
            key=lambda c: _eps1_67(c) ** 2 - c.eps**2,
            uses=("B.67",),
        ),
        Step(
            "B.69",
            "(69)",
            "identity",
            "eps^2/eps_1^2 with eps_1 of (67)",
            disp(f69),
            lambda: identity(f69, scalar=True),
            assumes=POS,
            uses=("B.67",),
        ),
        Step(
            "B.eps1",
            "(19),(67)",
            "definition",
            "eps_1 of (19) is the eps_1 of (67)",
            disp(f19),
            explain(
                lambda: identity(f19, scalar=True),
                "one name for two numbers: (67)'s eps_1 is sqrt(alpha) times (19)'s",
            ),
            assumes=POS,
        ),
        cert_step(
            "B.eps1c",
            "(19),(32),(67)",
            "(19)'s eps_1 with (32) eps^2/eps_1^2 < alpha is equivalent to (67) (eps < eps_1 of "
            "(67))",
            lambda: sp.Equivalent(
                sp.Lt(c0.eps**2 / _eps1_19(c0) ** 2, c0.alpha), sp.Lt(c0.eps, _eps1_67(c0))
            ),
            f32cert,
            "alpha - eps^2/eps1_(19)^2 = (eps1_(67)^2 - eps^2) / eps1_(19)^2",
            key=lambda c: _eps1_67(c) ** 2 - c.eps**2,
            corrects="B.eps1",
            printed=False,
        ),
        Step(
            "B.W1",
            "(31),(32)",
            "definiteness",
            "with eps < eps_1 of (19) and alpha as in (32), W_1 is positive definite",
            lambda: sp.Implies(
                sp.And(
                    sp.Lt(c0.eps, _eps1_19(c0)),
                    sp.Lt(c0.eps**2 / _eps1_19(c0) ** 2, c0.alpha),
                    sp.Lt(c0.alpha, 1),
                ),
                sp.Symbol("W_1 > 0"),
            ),
            argument(
                "(32) with (19) gives (67) (B.eps1c); (67) gives A > 0 (B.A); W_1 = w1^T A w1 / 2"
            ),
            assumes=POS,
            cites=LOGIC,
            uses=("B.eps1c", "B.A"),
        ),
        cert_step(
            "B.W1c",
            "(31)",
            "the 2x2 form of the corrected bound (P1.31c) is positive definite iff eps < eps_1 of "
            "(67)",
            lambda: sp.Equivalent(
                sp.Symbol("[[alpha/(beta_F+beta_P), -eps mu_M], [-eps mu_M, mu_m]] > 0"),
                sp.Lt(c0.eps, _eps1_67(c0)),
            ),
            fW1c,
            "det = mu_M^2 (eps_1 - eps)(eps_1 + eps), a11 = alpha/(beta_F + beta_P) > 0",
            key=lambda c: _eps1_67(c) - c.eps,
            also=(lambda c: W1c(c)[0, 0],),
            printed=False,
        ),
    ]


def _note(out: Outcome, text: str) -> Outcome:
    return Outcome(
        out.status,
        f"{text}; {out.evidence}" if out.status == "proved" else out.evidence,
        out.method,
    )


def _all(fs):
    from fpc_verify.paper.proofs._checks import both

    return both(*(identity(f, scalar=True) for f in fs))
