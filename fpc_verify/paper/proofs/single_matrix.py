"""Proposition 1, less conservative: the bounds of (34)-(36) and (31) as single matrices.

The paper splits the scalar decrease bound into three halved 2x2 blocks (36); this module proves
that the same bound equals -w^T Q(eps) w for one 3x3 matrix Q, so that Q(eps) > 0 (checked by
SDP + ball arithmetic in :mod:`fpc_verify.search.single_matrix`) already implies Vdot <= 0, and
that for
small eps it needs only beta_d > kappa / (4 f_m) (25') instead of (25). Every step is exact
sympy algebra over positive symbols.
"""

from __future__ import annotations

import sympy as sp

from fpc_verify.kernel.status import PROVED
from fpc_verify.paper.proof import Outcome, Step
from fpc_verify.search.single_matrix import Q_matrix, algebra_claims

TITLE = "Proposition 1 with single-matrix bounds (certify_sdp)"
ORDER = 60
CONCLUSION = ("SM.vdot",)

_S = sp.symbols("epsilon a t v kappa beta_d f_m f_M beta_M", positive=True)


def _claims():
    if not hasattr(_claims, "cache"):
        _claims.cache = {c.id: c for c in algebra_claims()}
    return _claims.cache


def _outcome(cid: str) -> Outcome:
    c = _claims()[cid]
    return Outcome(c.status, c.evidence, "sympy")


def _Q():
    e, _, _, _, k, bd, fm, fM, bM = _S
    return sp.Matrix(Q_matrix(e, {"kappa": k, "beta_d": bd, "f_m": fm, "f_M": fM, "beta_M": bM}))


def _bound():
    e, a, t, v, k, bd, fm, fM, bM = _S
    return (
        -e * a**2
        + e * k * a * t
        + k * t * v
        - (fm - e * bM) * v**2
        - k * bd * t**2
        + e * fM * a * v
    )


def _vdot_check() -> Outcome:
    # Q > 0 gives -w^T Q w <= -lambda_min ||w||^2: the implication rests on SM.Q (an identity)
    st = _claims()["sdp.Q"].status
    if st != PROVED:
        return Outcome(st, "SM.Q is not proved", "implication")
    return Outcome(
        PROVED,
        "bound == -w^T Q w (SM.Q); Q > 0 => -w^T Q w <= -lambda_min(Q) ||w||^2 "
        "< 0 for w != 0, so Vdot < 0 unless s_F + s_P = theta = xdot = 0 (the "
        "equilibrium (17)): no LaSalle argument needed",
        "implication",
    )


def _small_eps_check() -> Outcome:
    c = _claims()["sdp.small_eps"]
    return Outcome(
        c.status, c.evidence + "; (25) beta_d f_m > kappa implies (25'), not conversely", "sympy"
    )


def steps() -> list[Step]:
    e, a, t, v, k, bd, fm, fM, bM = _S
    w = sp.Matrix([a, t, v])
    return [
        Step(
            "SM.Q",
            "(34)-(35)",
            "identity",
            "the bound after (34)-(35) equals -w^T Q(eps) w, w = (||s||, ||theta||, ||xdot||)",
            lambda: sp.Eq(_bound(), -(w.T * _Q() * w)[0]),
            lambda: _outcome("sdp.Q"),
            assumes=("bounds of (34)-(35) with k_c34, f_m, f_M, mu_M, beta_F, beta_P, kappa",),
            uses=("P1.34c", "P1.35"),
            printed=False,
        ),
        Step(
            "SM.split",
            "(36)",
            "identity",
            "(36)'s three halved blocks sum to the same bound: (36) is one PSD splitting of Q",
            lambda: sp.Symbol("split(36) == -w^T Q w"),
            lambda: _outcome("sdp.split"),
            uses=("SM.Q",),
            printed=False,
        ),
        Step(
            "SM.blocks",
            "(20)-(22)",
            "definiteness",
            "each block of (36) is PD iff eps < eps_2, eps_3, eps_4 (given (25))",
            lambda: sp.Symbol("det blocks(36)"),
            lambda: _outcome("sdp.blocks"),
            printed=False,
        ),
        Step(
            "SM.detQ",
            "",
            "identity",
            "det Q(eps) = eps (c0 + c1 eps + c2 eps^2)",
            lambda: sp.Eq(_Q().det(), sp.Symbol("eps*p(eps)")),
            lambda: _outcome("sdp.detQ"),
            printed=False,
        ),
        Step(
            "SM.small_eps",
            "(25')",
            "implication",
            "Q(eps) > 0 for small eps > 0 iff kappa beta_d f_m > kappa^2/4: beta_d > kappa/(4 f_m)",
            lambda: sp.Gt(bd, k / (4 * fm)),
            _small_eps_check,
            uses=("SM.detQ",),
            printed=False,
        ),
        Step(
            "SM.W1",
            "(65)",
            "identity",
            "det of (31) equals (65)",
            lambda: sp.Symbol("det(31) == (65)"),
            lambda: _outcome("sdp.W1"),
            printed=False,
        ),
        Step(
            "SM.W1c",
            "(67)",
            "definiteness",
            "positivity of the equilibrium-centred V: 2x2 PD iff eps < sqrt(alpha) eps_1 (67)",
            lambda: sp.Symbol("det W1c"),
            lambda: _outcome("sdp.W1c"),
            printed=False,
        ),
        Step(
            "SM.vdot",
            "(36)",
            "implication",
            "Q(eps) > 0 (positivity matrix PD) implies Vdot <= 0, with equality only at (17)",
            lambda: sp.Implies(sp.Symbol("Q(eps) > 0"), sp.Symbol("Vdot <= 0")),
            _vdot_check,
            uses=("SM.Q", "SM.W1c", "P1.27c", "P1.Vcpd"),
            printed=False,
        ),
    ]
