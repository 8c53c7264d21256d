"""The same bounds as the paper, used as single matrices: the largest admissible epsilon by SDP.

The paper bounds Vdot by three 2x2 blocks (36) and V from below by the 3x3 matrix (31). With
a = ||s_F + s_P||, t = ||theta||, v = ||xdot|| (all >= 0), the scalar bound the paper reaches
after (34)-(35) is exactly

    Vdot <= -eps a^2 + eps kappa a t + kappa t v - (f_m - eps beta_M) v^2 - kappa beta_d t^2
            + eps f_M a v  =  -w^T Q(eps) w,   w = (a, t, v),

    Q(eps) = [[eps,             -eps kappa/2,  -eps f_M/2     ],
              [-eps kappa/2,     kappa beta_d, -kappa/2       ],
              [-eps f_M/2,      -kappa/2,       f_m - eps beta_M]].

(36) is one way of splitting Q into three 2x2 PSD blocks (each diagonal entry halved); asking for
Q > 0 directly is weaker. For eps -> 0+ it needs only ``beta_d > kappa / (4 f_m)``, a quarter of
(25). Q is affine in eps, so {eps : Q(eps) > 0} is an interval (0, eps_Q); with the
equilibrium-centred V (see :mod:`fpc_verify.certify`) positivity needs the 2x2

    W1c(eps, alpha) = [[alpha / (beta_F + beta_P), -eps mu_M], [-eps mu_M, mu_m]] > 0,

and the paper's (31) the 3x3 W1; both give eps < sqrt(alpha) eps_1 with eps_1 of (19)/(67).

Search is untrusted, checking is small: cvxpy + Clarabel maximise eps (then choose alpha); the
result is then *verified* at a float eps_0 <= eps* by Sylvester's criterion in arb ball
arithmetic (every leading principal minor > 0), with the sound worst-case ends of the constants
(f_m, mu_m, beta_d lower; f_M, mu_M, beta_F, beta_P, beta_M upper). Each such end is itself a
valid bound, so the verified matrices bound the true Vdot and V. Q(eps_0) > 0 and Q(0) >= 0 give
Q(eps) > 0 on all of (0, eps_0] by convexity. A closed form of sup eps (smallest positive root of
det Q / eps) is enclosed in arb as a cross-check of the solver.
"""

from __future__ import annotations

import math

import numpy as np

from fpc_verify.kernel.single_matrix import (
    KEYS,
    Q_matrix,
    SdpResult,
    W1_matrix,
    W1c_matrix,
    _evidence,
    closed_forms,
    eps_1,
    eps_Q_closed,
    pd_proved,
    recheck,
    verify,
)
from fpc_verify.kernel.status import NOT_REFUTED, PROVED

__all__ = [
    "KEYS",
    "Q_matrix",
    "SdpResult",
    "W1_matrix",
    "W1c_matrix",
    "eps_1",
    "eps_Q_closed",
    "pd_proved",
    "solve",
    "split_blocks",
    "verify",
]


def split_blocks(eps, c: dict):
    """The three 2x2 matrices of (36) in the order (w_2, w_3, w_4)."""
    k, bd, fm, fM, bM = c["kappa"], c["beta_d"], c["f_m"], c["f_M"], c["beta_M"]
    return (
        [[eps, -eps * k], [-eps * k, k * bd]],
        [[k * bd, -k], [-k, fm - eps * bM]],
        [[eps, -eps * fM], [-eps * fM, fm - eps * bM]],
    )


def _float_consts(c: dict) -> dict:
    # worst-case ends as floats for the solver only (never used in a proof)
    return {k: float(v.mid()) for k, v in c.items()}


def _solve_eps(f: dict, scale: float) -> float | None:
    import cvxpy as cp  # here: the symbolic claims of this module are used without a solver

    e, a = cp.Variable(), cp.Variable()
    es = e * scale
    Q = Q_matrix(es, f)
    dq = [1 / math.sqrt(scale), 1 / math.sqrt(f["kappa"] * f["beta_d"]), 1 / math.sqrt(f["f_m"])]
    Qs = cp.bmat([[Q[i][j] * dq[i] * dq[j] for j in range(3)] for i in range(3)])
    W = W1c_matrix(es, a, f)
    dw = [math.sqrt(f["beta_F"] + f["beta_P"]), 1 / math.sqrt(f["mu_m"])]
    Ws = cp.bmat([[W[i][j] * dw[i] * dw[j] for j in range(2)] for i in range(2)])
    prob = cp.Problem(cp.Maximize(e), [Qs >> 0, Ws >> 0, a <= 1, a >= 0, e >= 0])
    try:
        prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return None
    if prob.status not in ("optimal", "optimal_inaccurate") or e.value is None:
        return None
    return float(e.value) * scale


def _best_alpha(f: dict, eps: float) -> float | None:
    """alpha balancing V's quadratic margin against the weight 1 - alpha of (28).

    Maximise tau with lambda_min(W1c(eps, alpha)) >= tau lambda_min(W1c(eps, 1)) (in the
    diagonally scaled coordinates) and 1 - alpha >= tau: alpha near 1 makes the quadratic part
    of (30) large, alpha near eps^2/eps_1^2 makes the (1 - alpha) P term (which gives radial
    unboundedness) large. Any alpha in (eps^2/eps_1^2, 1) is admissible; this is a choice.
    """
    d = [math.sqrt(f["beta_F"] + f["beta_P"]), 1 / math.sqrt(f["mu_m"])]

    def scaled(alpha):
        W = W1c_matrix(eps, alpha, f)
        return [[W[i][j] * d[i] * d[j] for j in range(2)] for i in range(2)]

    lam1 = float(np.linalg.eigvalsh(np.array(scaled(1.0), dtype=float))[0])
    if lam1 <= 0:
        return None
    import cvxpy as cp

    a, tau = cp.Variable(), cp.Variable()
    prob = cp.Problem(
        cp.Maximize(tau), [cp.bmat(scaled(a)) - tau * lam1 * np.eye(2) >> 0, 1 - a >= tau, a <= 1]
    )
    try:
        prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return None
    return None if a.value is None else float(a.value)


def solve(c: dict, c_attained: dict | None = None, given: dict | None = None) -> SdpResult:
    """Largest eps (and a good alpha) for which the single-matrix bounds are proved (timed)."""
    from fpc_verify.progress import stage

    with stage("sdp"):
        return _solve(c, c_attained, given)


def _solve(c: dict, c_attained: dict | None = None, given: dict | None = None) -> SdpResult:
    """Largest eps (and a good alpha) for which the single-matrix bounds are proved.

    ``c`` holds the sound worst-case ends (balls); ``c_attained`` the attained ends (sampled
    values, real witnesses), used only to say ``refuted`` when even those fail (25').
    ``given`` (a saved :meth:`SdpResult.to_dict`) replaces the search by a re-verification of
    its eps and alpha: no solver runs then.
    """
    if given is not None:
        return recheck(c, c_attained, given)
    forms = closed_forms(c, c_attained)
    if isinstance(forms, SdpResult):
        return forms
    sup, encQ = forms
    f = _float_consts(c)
    eps_star = _solve_eps(f, max(sup.upper, 1e-300))
    if eps_star is None or not eps_star > 0:
        eps_star = None
    candidate = eps_star if eps_star is not None else sup.lower
    for back in (1e-9, 1e-7, 1e-5, 1e-3, 1e-2, 0.1, 0.5, 0.9):
        eps0 = candidate * (1 - back)
        alpha = _best_alpha(f, eps0)
        if alpha is None or not 0 < alpha < 1:
            continue
        ok, ev = verify(eps0, alpha, c)
        if ok:
            return SdpResult(
                PROVED,
                eps0,
                alpha,
                eps_star,
                sup,
                encQ,
                _evidence(eps_star, "verified: " + ev, sup),
            )
    return SdpResult(
        NOT_REFUTED,
        None,
        None,
        eps_star,
        sup,
        encQ,
        _evidence(eps_star, "no candidate eps verified in ball arithmetic", sup),
    )


def algebra_claims() -> list:
    """Exact (sympy) checks of the algebra this module relies on, as :class:`Claim` objects.

    * ``sdp.Q``: the scalar bound after (34)-(35) equals -w^T Q(eps) w identically;
    * ``sdp.split``: (36)'s three halved blocks sum to the same polynomial (so (36) is one PSD
      splitting of Q, and Q > 0 is weaker than the three blocks > 0);
    * ``sdp.detQ``: det Q(eps) = eps (c0 + c1 eps + c2 eps^2) with the coefficients of
      :func:`eps_Q_closed`; ``sdp.small_eps``: the leading minors in the order (t, v, a) tend to
      (K, c0, 0+) so Q(eps) > 0 for small eps iff c0 = kappa beta_d f_m - kappa^2/4 > 0 (25');
    * ``sdp.W1``: det (31) = (65); ``sdp.W1c``: det of the centred 2x2 = alpha mu_m/(beta_F +
      beta_P) - eps^2 mu_M^2, so both give eps < sqrt(alpha) eps_1 (67);
    * ``sdp.blocks``: the three block determinants of (36) are > 0 iff eps < eps_2, eps_3, eps_4.
    """
    import sympy as sp

    from fpc_verify.kernel.status import PROVED, REFUTED, Claim

    e, a, t, v, al = sp.symbols("epsilon a t v alpha", positive=True)
    k, bd, fm, fM, bM, mm, mM, bF, bP = sp.symbols(
        "kappa beta_d f_m f_M beta_M mu_m mu_M beta_F beta_P", positive=True
    )
    c = {
        "kappa": k,
        "beta_d": bd,
        "f_m": fm,
        "f_M": fM,
        "beta_M": bM,
        "mu_m": mm,
        "mu_M": mM,
        "beta_F": bF,
        "beta_P": bP,
    }
    w = sp.Matrix([a, t, v])
    R = (
        -e * a**2
        + e * k * a * t
        + k * t * v
        - (fm - e * bM) * v**2
        - k * bd * t**2
        + e * fM * a * v
    )
    Q = sp.Matrix(Q_matrix(e, c))
    out = []

    def claim(cid, ok, what):
        out.append(
            Claim(
                cid,
                PROVED if ok else REFUTED,
                what + (" (sympy: expanded difference is 0)" if ok else " FAILS"),
            )
        )

    claim(
        "sdp.Q",
        sp.expand(R + (w.T * Q * w)[0]) == 0,
        "bound after (34)-(35) == -w^T Q(eps) w, w = (||s_F+s_P||, ||theta||, ||xdot||)",
    )
    B2, B3, B4 = (sp.Matrix(m) for m in split_blocks(e, c))
    w2, w3, w4 = sp.Matrix([a, t]), sp.Matrix([t, v]), sp.Matrix([a, v])
    split = -(w2.T * B2 * w2 + w3.T * B3 * w3 + w4.T * B4 * w4)[0] / 2
    claim("sdp.split", sp.expand(split - R) == 0, "(36): sum of the three halved blocks == bound")
    K = k * bd
    c0 = K * fm - k**2 / 4
    c1 = -(K * bM + k**2 * (fm + fM) / 4 + K * fM**2 / 4)
    c2 = k**2 * bM / 4
    claim(
        "sdp.detQ",
        sp.expand(Q.det() - e * (c0 + c1 * e + c2 * e**2)) == 0,
        "det Q(eps) == eps (c0 + c1 eps + c2 eps^2)",
    )
    P = Q.extract([1, 2, 0], [1, 2, 0])
    m1, m2 = P[0, 0], P[:2, :2].det()
    claim(
        "sdp.small_eps",
        sp.expand(m1 - K) == 0
        and sp.expand(m2.subs(e, 0) - c0) == 0
        and sp.expand(sp.cancel(P.det() / e).subs(e, 0) - c0) == 0,
        "minors in the order (theta, xdot, s): K, -> c0, det/eps -> c0 as eps -> 0+",
    )
    W1 = sp.Matrix(W1_matrix(e, al, c))
    claim(
        "sdp.W1",
        sp.simplify(W1.det() - (al**2 * mm / (bF * bP) - (1 / bF + 1 / bP) * al * mM**2 * e**2))
        == 0,
        "det (31) == (65)",
    )
    W1c = sp.Matrix(W1c_matrix(e, al, c))
    e1 = sp.sqrt(al * mm / (mM**2 * (bF + bP)))
    claim(
        "sdp.W1c",
        sp.simplify(W1c.det() - mM**2 * (e1**2 - e**2)) == 0,
        "det of the centred 2x2 == mu_M^2 (alpha eps_1^2 - eps^2): eps < sqrt(alpha) eps_1 (67)",
    )
    d2 = sp.factor(B2.det())
    d3 = sp.expand(B3.det())
    d4 = sp.factor(B4.det())
    ok = (
        sp.simplify(d2 - e * k * (bd - e * k)) == 0
        and sp.simplify(d3 - k * bd * bM * ((bd * fm - k) / (bd * bM) - e)) == 0
        and sp.simplify(d4 - e * (bM + fM**2) * (fm / (bM + fM**2) - e)) == 0
    )
    claim(
        "sdp.blocks",
        ok,
        "det of the (36) blocks: eps k (beta_d - eps k), "
        "k beta_d beta_M (eps_3 - eps), eps (beta_M + f_M^2)(eps_4 - eps): (20)-(22)",
    )
    return out
