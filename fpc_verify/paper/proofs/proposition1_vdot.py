"""Proposition 1, part 2: dV/dt (33), the bound (34), (35), (8), the forms (36), the set (37).

What the checks find:

* (33) as printed has the typo s_P(K_P fbar) for s_P(K_P xbar) in its first two lines, and the
  wrong sign of the C_x term in its last: with Hdot_x = C_x + C_x^T the terms
  eps s^T(-C_x xdot) + eps xdot^T Hdot_x s add up to +eps xdot^T C_x s;
* (34) bounds |xdot^T C_x(xdot) s| by k_c ||xdot||^2 ||s||; from Properties 4-7 as stated this
  does not follow (a counterexample model is built and checked in ball arithmetic below). It does
  follow from the matrix-norm form ||C_x(q, v)|| <= k_c ||v|| (Property 5'), which for the
  Christoffel-type C_x (C_x(q, v) w = C_x(q, w) v, step A.sym and the robot checks) holds with the
  same k_c as Property 5 (lemma L.5);
* (35)'s last line repeats the previous one; (37) claims {dV/dt = 0} = {theta = xdot = 0}, but at
  theta = xdot = 0, dV/dt = -eps ||s_F + s_P||^2: the set is {theta = xdot = 0, s_F + s_P = 0}.
"""

from __future__ import annotations

import math
from functools import cache

import flint
import numpy as np
import sympy as sp

from fpc_verify.kernel.identities import arb_compile, arb_precision, fmt_ball, to_arb
from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.paper.proof import Outcome, Step
from fpc_verify.paper.proofs._checks import (
    LOGIC,
    RAYLEIGH,
    SPECTRAL,
    argument,
    both,
    certificate,
    explain,
    identity,
    model,
    search,
    show,
    show_all,
)
from fpc_verify.paper.proofs._setting import HALF, Display
from fpc_verify.paper.proofs.epsilon import Q2, Q3, Q4
from fpc_verify.paper.proofs.proposition1 import V27

TITLE = "Proposition 1: dV/dt, (33)-(37)"
ORDER = 2.5
CONCLUSION = ("P1.18",)

P7 = "Property 7: Hdot_x = C_x + C_x^T"
P46 = "Properties 4, 6: mu_m I <= H_x <= mu_M I, f_m I <= F_x <= f_M I"
P5 = "Property 5 as printed: ||C_x(q, xdot) xdot|| <= k_c ||xdot||^2"
P5M = (
    "Property 5': ||C_x(q, v)|| <= k_c ||v|| (matrix norm; = Property 5 when C_x(q, v)w = "
    "C_x(q, w)v)"
)
KAP = "(8): kappa >= max_j sigma'_DjM k_Dj"
POS = "gains, eps, kappa > 0"
LOOP = "closed loop (11)-(14) (P1.14c: no input saturation)"


# -- formulas ------------------------------------------------------------------------------------


def line1(c, sPt):
    sc, e = c.sc, c.eps
    return (
        HALF * sc(c.xd.T * c.Hxd * c.xd)
        + sc(c.xd.T * c.Hx * c.xdd)
        + sc(c.sF.T * c.Keinv * c.fbd)
        + e * sc(c.sF.T * c.Hx * c.xdd)
        + e * sc(c.xd.T * c.Hxd * c.sF)
        + e * sc(c.xd.T * c.Hx * c.dsF * c.KF * c.fbd)
        + c.kappa * sc(c.th.T * c.Binv * c.thd)
        + sc(sPt.T * c.xd)
        + e * sc(c.sP.T * c.Hx * c.xdd)
        + e * sc(c.xd.T * c.Hxd * c.sP)
        + e * sc(c.xd.T * c.Hx * c.dsP * c.KP * c.xbd)
    )


def line2(c, sPt):
    sc, e = c.sc, c.eps
    acc = -c.sF - c.sP - c.sD - c.Cx * c.xd - c.Fx * c.xd
    return (
        HALF * sc(c.xd.T * c.Hxd * c.xd)
        + sc(c.xd.T * acc)
        + sc(c.sF.T * c.xd)
        + e * sc(c.sF.T * acc)
        + e * sc(c.xd.T * c.Hxd * c.sF)
        + e * sc(c.xd.T * c.Hx * c.dsF * c.KF * c.Ke * c.xd)
        + c.kappa * sc(c.th.T * c.Binv * (-c.A * c.th + c.B * c.xd))
        + sc(sPt.T * c.xd)
        + e * sc(c.sP.T * acc)
        + e * sc(c.xd.T * c.Hxd * c.sP)
        + e * sc(c.xd.T * c.Hx * c.dsP * c.KP * c.xd)
    )


def final33(c, sign):
    sc, e, s = c.sc, c.eps, c.sF + c.sP
    return (
        sc(c.xd.T * (c.kappa * c.th - c.sD))
        - sc(c.xd.T * c.Fx * c.xd)
        - e * sc(c.sF.T * c.sF)
        - 2 * e * sc(c.sF.T * c.sP)
        - e * sc(c.sD.T * s)
        + sign * e * sc(c.xd.T * c.Cx * s)
        - e * sc(c.xd.T * c.Fx * s)
        + e * sc(c.xd.T * c.Hx * c.dsF * c.KF * c.Ke * c.xd)
        - c.kappa * sc(c.th.T * c.Binv * c.A * c.th)
        - e * sc(c.sP.T * c.sP)
        + e * sc(c.xd.T * c.Hx * c.dsP * c.KP * c.xd)
    )


@cache
def _vdot(m: int, closed: bool):
    c = model(m)
    d = c.ddt("V", V27(c))
    if closed:
        acc = c.xdd_closed_loop()
        d = d.xreplace({c.xdd[j]: acc[j] for j in range(m)})
    return d


def vdot(c, closed):
    return _vdot(c.m, closed) if c.explicit else sp.Symbol("dV/dt")


def rhs34(c):
    n, e, s = c.norm, c.eps, c.sF + c.sP
    return (
        n(c.xd) * n(c.kappa * c.th - c.sD)
        - c.f_m * n(c.xd) ** 2
        - e * n(s) ** 2
        + e * n(c.sD) * n(s)
        + e * c.k_c * c.B_FP * n(c.xd) ** 2
        + e * c.f_M * n(c.xd) * n(s)
        + e * c.mu_M * c.beta_F * n(c.xd) ** 2
        - c.kappa * c.beta_d * n(c.th) ** 2
        + e * c.mu_M * c.beta_P * n(c.xd) ** 2
    )


def t34(c):
    n, sc, e, s = c.norm, c.sc, c.eps, c.sF + c.sP
    w = c.kappa * c.th - c.sD
    return [
        (1, n(c.xd) * n(w) - sc(c.xd.T * w), "Cauchy-Schwarz"),
        (1, sc(c.xd.T * c.Fx * c.xd) - c.f_m * n(c.xd) ** 2, "Property 6"),
        (e, n(c.sD) * n(s) + sc(c.sD.T * s), "Cauchy-Schwarz"),
        (
            e,
            c.k_c * c.B_FP * n(c.xd) ** 2 - sc(c.xd.T * c.Cx * s),
            "Property 5' and ||s_F + s_P|| <= B_FP (bounded saturations)",
        ),
        (e, c.f_M * n(c.xd) * n(s) + sc(c.xd.T * c.Fx * s), "Cauchy-Schwarz, ||F_x|| <= f_M"),
        (
            e,
            c.mu_M * c.beta_F * n(c.xd) ** 2 - sc(c.xd.T * c.Hx * c.dsF * c.KF * c.Ke * c.xd),
            "||H_x|| <= mu_M, 0 <= sigma'_Fj k_Fj k_ej <= beta_F (23), K_e diagonal",
        ),
        (
            c.kappa,
            sc(c.th.T * c.Binv * c.A * c.th) - c.beta_d * n(c.th) ** 2,
            "B^-1 A >= beta_d I (25)",
        ),
        (
            e,
            c.mu_M * c.beta_P * n(c.xd) ** 2 - sc(c.xd.T * c.Hx * c.dsP * c.KP * c.xd),
            "||H_x|| <= mu_M, 0 <= sigma'_Pj k_Pj <= beta_P (24)",
        ),
    ]


def rhs36(c):
    n, s = c.norm, c.sF + c.sP
    w2, w3, w4 = (
        sp.Matrix([a, b]) for a, b in ((n(s), n(c.th)), (n(c.th), n(c.xd)), (n(s), n(c.xd)))
    )
    return -HALF * (
        (w2.T * Q2(c) * w2)[0, 0] + (w3.T * Q3(c) * w3)[0, 0] + (w4.T * Q4(c) * w4)[0, 0]
    )


def t36(c):
    n, s = c.norm, c.sF + c.sP
    return t34(c) + [
        (n(c.xd), c.kappa * n(c.th) - n(c.kappa * c.th - c.sD), "(35)"),
        (c.eps * n(s), c.kappa * n(c.th) - n(c.sD), "(8): ||s_D|| <= kappa ||theta||"),
    ]


# -- (35) and (8) --------------------------------------------------------------------------------


def _w(c):
    return c.kappa * c.th - c.sD


def f35(k):
    def rel(c):
        n, sc, w = c.norm, c.sc, _w(c)
        K2t, sD2 = c.kappa**2 * n(c.th) ** 2, n(c.sD) ** 2
        a = K2t - 2 * c.kappa * sc(c.th.T * c.sD) + sD2
        return [
            (n(w) ** 2, "==", sc(w.T * w)),
            (sc(w.T * w), "==", a),
            (a, "<=", K2t - 2 * sD2 + sD2),
            (K2t - 2 * sD2 + sD2, "==", K2t - sD2),
            (K2t - sD2, "<=", K2t - sD2),
            (n(w), "<=", c.kappa * n(c.th)),
        ][k]

    return rel


def t35_3(c):
    return [(2, c.kappa * c.sc(c.th.T * c.sD) - c.norm(c.sD) ** 2, "(8), first inequality")]


def t35_6(c):
    n = c.norm
    den = c.kappa * n(c.th) + n(_w(c))
    return [
        (2 / den, c.kappa * c.sc(c.th.T * c.sD) - n(c.sD) ** 2, "(8), first inequality"),
        (1 / den, n(c.sD) ** 2, "a square"),
    ]


def f8a(c):
    return c.norm(c.sD) ** 2, "<=", c.kappa * c.sc(c.th.T * c.sD)


def f8b(c):
    return c.kappa * c.sc(c.th.T * c.sD), "<=", c.kappa**2 * c.norm(c.th) ** 2


def t8a(c):
    return [
        (
            1,
            c.sD[j] * (c.kappa * c.th[j] - c.sD[j]),
            "sigma_Dj(k_Dj theta_j) and kappa theta_j - sigma_Dj have the sign of theta_j "
            "(Definition 1 (a), "
            "|sigma_Dj(k_Dj theta_j)| <= sigma'_DjM k_Dj |theta_j| <= kappa |theta_j|)",
        )
        for j in range(c.m)
    ]


def t8b(c):
    return [
        (c.kappa, c.th[j] * (c.kappa * c.th[j] - c.sD[j]), "the same sign argument")
        for j in range(c.m)
    ]


# -- the counterexample to (34) as derived from Properties 4-7 -----------------------------------


def _cx_batch(p, V):
    """C(v) for unit vectors V (N, 2): the Christoffel C of H(x) = I + x1 D1 + x2 D2 plus n(v) R."""
    D = [np.array([[p[0], p[1]], [p[1], p[2]]]), np.array([[p[3], p[4]], [p[4], p[5]]])]
    G = np.array(
        [
            [[0.5 * (D[k][i, j] + D[j][i, k] - D[i][j, k]) for k in range(2)] for j in range(2)]
            for i in range(2)
        ]
    )
    R = np.array([[0.0, 1.0], [-1.0, 0.0]])
    return np.einsum("ijk,nk->nij", G, V) + (V @ p[6:8])[:, None, None] * R


def _search_model(seed: int = 0, tries: int = 300):
    """Search (floats, untrusted) for D1, D2, n with max (C^T v).d much larger than max ||C v||."""
    rng = np.random.default_rng(seed)
    T = np.linspace(0, 2 * np.pi, 721)[:-1]
    V = np.stack([np.cos(T), np.sin(T)], 1)
    ds = np.array([[1, 1], [1, -1], [-1, 1], [-1, -1]]) / math.sqrt(2)
    best = (0.0, None, None)
    for _ in range(tries):
        p = np.round(rng.normal(size=8) * 4) / 4
        C = _cx_batch(p, V)
        K = np.linalg.norm(np.einsum("nij,nj->ni", C, V), axis=1).max()
        al = np.einsum("nji,nj->ni", C, V) @ ds.T  # (C^T v) . d
        n, k = np.unravel_index(al.argmax(), al.shape)
        if K > 0 and al[n, k] / K > best[0]:
            best = (al[n, k] / K, p, (T[n], ds[k]))
    return best


def counterexample_34_model() -> dict | None:
    """The model refuting (34)-from-Properties-4-7: found by float search, checked exactly/in balls.

    Returns the data (D1, D2, the skew coefficients n, the state velocity v, the rigorous k_c,
    every symbol value of :class:`Model` (2)) and the ball of RHS(34) - dV/dt, or None.
    """
    ratio, p, (t, d) = _search_model()
    if p is None or ratio < 1.2:
        return None
    P = [sp.Rational(str(x)) for x in p]
    D = [sp.Matrix([[P[0], P[1]], [P[1], P[2]]]), sp.Matrix([[P[3], P[4]], [P[4], P[5]]])]
    tt = sp.Rational(round(math.tan(t / 2) * 64), 64)  # v on the unit circle, rational
    v = sp.Matrix([(1 - tt**2) / (1 + tt**2), 2 * tt / (1 + tt**2)])
    R = sp.Matrix([[0, 1], [-1, 0]])

    def Cfun(w):
        C = sp.Matrix(
            2,
            2,
            lambda i, j: sum(
                HALF * (D[k][i, j] + D[j][i, k] - D[i][j, k]) * w[k] for k in range(2)
            ),
        )
        return C + (P[6] * w[0] + P[7] * w[1]) * R

    # rigorous k_c of Property 5: sup over t of ||C(v(t)) v(t)||, by ball arithmetic on 720 arcs
    th = sp.Symbol("t", real=True)
    vt = sp.Matrix([sp.cos(th), sp.sin(th)])
    f = arb_compile(sum(e**2 for e in Cfun(vt) * vt), [th])
    with arb_precision(96):
        N, up = 720, flint.arb(0)
        two_pi = 2 * flint.arb.pi()
        for k in range(N):
            up = up.max(f((two_pi * k / N).union(two_pi * (k + 1) / N)).upper())
    # round the square root of the rigorous upper bound up, with a 1e-6 margin over float rounding
    kc = sp.Rational(math.ceil(float(up.upper().str(15, radius=False)) ** 0.5 * 10**6) + 1, 10**6)
    c = model(2)
    delta, fr, eps, r = (sp.Rational(1, 10**4),) * 2 + (sp.Rational(1, 2), sp.Rational(1, 10**3))
    normD = sum(abs(e) for M in D for e in M)
    sgn = [int(np.sign(d[0])), int(np.sign(d[1]))]
    Hd = D[0] * v[0] + D[1] * v[1]
    Sx = Cfun(v) - Hd / 2
    if Sx + Sx.T != sp.zeros(2, 2):  # Property 7 for the model: the part beyond Hdot/2 is skew
        return None
    vals = {s: 1 for s in (*c.kD, *c.a, *c.b, *c.ke)} | {s: delta for s in (*c.kF, *c.kP)}
    vals |= {c.fb[j]: 60 * sgn[j] / delta for j in range(2)}
    vals |= {c.xb[j]: 60 * sgn[j] / delta for j in range(2)}
    vals |= {c.th[j]: 0 for j in range(2)} | {c.xd[j]: v[j] for j in range(2)}
    vals |= {c.Hx[0, 0]: 1, c.Hx[0, 1]: 0, c.Hx[1, 1]: 1, c.Sx[0, 1]: Sx[0, 1]}
    vals |= {c.Hxd[0, 0]: Hd[0, 0], c.Hxd[0, 1]: Hd[0, 1], c.Hxd[1, 1]: Hd[1, 1]}
    vals |= {c.Fx[0, 0]: fr, c.Fx[0, 1]: 0, c.Fx[1, 1]: fr}
    # constants valid on the region |x| <= r around x = 0: H = I + x1 D1 + x2 D2 there
    vals |= {c.mu_m: 1 - r * normD, c.mu_M: 1 + r * normD, c.f_m: fr, c.f_M: fr, c.k_c: kc}
    vals |= {c.eps: eps, c.beta_F: delta, c.beta_P: delta, c.beta_d: 1, c.kappa: 1}
    vals[c.B_FP] = 2 * sp.sqrt(2)
    gap = rhs34(c) - final33(c, +1)  # (33c) is the correct dV/dt for any C_x with Property 7
    syms = sorted(gap.free_symbols, key=sp.default_sort_key)
    with arb_precision(128):
        ball = arb_compile(gap, syms)(*(to_arb(vals[s]) for s in syms))
    return {"D": D, "n": (P[6], P[7]), "v": v, "k_c": kc, "values": vals, "gap": ball, "C": Cfun(v)}


def _counterexample_34() -> Outcome:
    ce = counterexample_34_model()
    if ce is None:
        return Outcome(
            NOT_REFUTED, "no counterexample model found by the search", "adversarial search"
        )
    D, (n1, n2), v, kc, ball = ce["D"], ce["n"], ce["v"], ce["k_c"], ce["gap"]
    if not ball < 0:
        return Outcome(
            NOT_REFUTED, f"candidate model gave gap {fmt_ball(ball)}", "adversarial search"
        )
    return Outcome(
        REFUTED,
        f"m = 2 model H_x(x) = I + x1 D1 + x2 D2 (D1 = {D[0].tolist()}, D2 = {D[1].tolist()}) near "
        f"x = 0, C_x(v) = Christoffel + ({n1} v1 + {n2} v2) [[0, 1], [-1, 0]]: Hdot_x = C_x + "
        "C_x^T "
        f"(Property 7) and ||C_x(v) v|| <= k_c ||v||^2 with k_c = {kc} (ball arithmetic over all "
        f"directions); at xdot = ({v[0]}, {v[1]}), theta = 0, saturated s_F, s_P, tiny gains and "
        f"friction: RHS(34) - dV/dt = {fmt_ball(ball, 6)} < 0",
        "counterexample model, ball arithmetic",
    )


def _f37(c):
    if not c.explicit:
        return sp.Symbol("dV/dt at theta = xdot = 0"), "==", -c.eps * c.norm(c.s) ** 2
    at = {v: 0 for v in (*c.th, *c.xd)}
    zero = {c.sat["D"][j][0](0): 0 for j in range(c.m)}
    return final33(c, 1).xreplace(at).xreplace(zero), "==", -c.eps * c.norm(c.sF + c.sP) ** 2


#: The witness against (37): a point with theta = xdot = 0 (so inside the printed set) at which
#: dV/dt is evaluated; K_F = K_P = I, eps = 1/4, the other constants 1 (H_x = I, F_x = I).
WITNESS37 = {"fbar": (HALF, HALF), "xbar": (HALF, HALF), "eps": sp.Rational(1, 4)}


def dvdt_at(c, fbar, xbar, eps) -> flint.arb:
    """dV/dt of (27) along (11)-(14) (the product rule, not the printed (33)) at theta = xdot = 0,
    evaluated rigorously in ball arithmetic at the given fbar, xbar and eps."""
    d = vdot(c, True)
    vals = {s: 0 for s in (*c.th, *c.xd)}
    vals |= {c.fb[j]: sp.nsimplify(fbar[j]) for j in range(c.m)}
    vals |= {c.xb[j]: sp.nsimplify(xbar[j]) for j in range(c.m)}
    vals[c.eps] = sp.nsimplify(eps)
    d = d.xreplace(vals)
    rest = {s: 0 for s in d.free_symbols if str(s).startswith(("hd", "sx"))}
    rest |= {c.Hx[i, j]: int(i == j) for i in range(c.m) for j in range(c.m)}
    rest |= {c.Fx[i, j]: int(i == j) for i in range(c.m) for j in range(c.m)}
    d = d.xreplace(rest)
    syms = sorted(d.free_symbols, key=sp.default_sort_key)
    with arb_precision(96):
        return arb_compile(d, syms)(*(to_arb(sp.Integer(1)) for _ in syms))


def _check37(witness: dict | None = None) -> Outcome:
    """(37) claims dV/dt = 0 exactly on {theta = xdot = 0}: refuted only if dV/dt, evaluated at
    a point of that set, is provably nonzero."""
    w = WITNESS37 if witness is None else witness
    out = identity(_f37)
    if out.status != PROVED:
        return out
    ball = dvdt_at(model(2), w["fbar"], w["xbar"], w["eps"])
    at = f"fbar = ({', '.join(map(str, w['fbar']))}), xbar = ({', '.join(map(str, w['xbar']))})"
    if ball.contains(0):
        return Outcome(
            NOT_REFUTED,
            f"at theta = xdot = 0, {at}, eps = {w['eps']}: dV/dt = {fmt_ball(ball)} is not "
            "provably nonzero; no counterexample to (37) at this point",
            "exact identity + ball evaluation of dV/dt",
        )
    return Outcome(
        REFUTED,
        "at theta = xdot = 0, dV/dt = -eps ||s_F + s_P||^2 exactly (m = 2, 3); with K_F = K_P = I, "
        f"{at}, eps = {w['eps']}, dV/dt of (27) along (11)-(14) is {fmt_ball(ball)} != 0 "
        "(ball arithmetic), so {dV/dt = 0} is not {theta = xdot = 0}",
        "exact identity + ball evaluation of dV/dt",
    )


def _check18() -> Outcome:
    """Cited (Rayleigh bound on the forms of (36)), corroborated by an adversarial search."""
    base = argument(
        "under (18) each 2x2 form of (36) is positive definite (E.20, E.21, E.22; eps_3 > 0 by "
        "(25), "
        "E.25), so the right side of (36) is a negative definite form in (||s_F + s_P||, "
        "||theta||, "
        "||xdot||) and dV/dt <= 0 with equality only where all three vanish"
    )()
    corr = search(lambda c: (final33(c, 1), "<=", sp.Integer(0)), samples=150, eps_below_epsM=True)
    if corr.status == REFUTED:
        return corr
    return Outcome(
        CITED,
        f"{base.evidence}; corroborated: {corr.evidence} (points with eps < eps_M)",
        base.method,
    )


def steps() -> list[Step]:
    S, d = Step, Display()
    ass33 = (P7, LOOP, "K_e diagonal", POS)
    return [
        S(
            "P1.33a",
            "(33)",
            "identity",
            "dV/dt by the product rule, first line of (33) as printed",
            show(lambda c: (vdot(c, False), "==", line1(c, c.sPf))),
            explain(
                lambda: identity(lambda c: (vdot(c, False), "==", line1(c, c.sPf))),
                "the term s_P^T(K_P fbar) xdot should be s_P^T(K_P xbar) xdot (d/dt of int "
                "s_P(K_P r))",
            ),
            assumes=ass33,
            uses=("P1.27",),
        ),
        S(
            "P1.33ac",
            "(33)",
            "identity",
            "first line of (33) with s_P(K_P xbar) for the printed s_P(K_P fbar)",
            show(lambda c: (vdot(c, False), "==", line1(c, c.sP))),
            lambda: identity(lambda c: (vdot(c, False), "==", line1(c, c.sP))),
            assumes=ass33,
            corrects="P1.33a",
            printed=False,
            uses=("P1.27",),
        ),
        S(
            "P1.33b",
            "(33)",
            "identity",
            "second line of (33) as printed: (11)-(14) substituted",
            show(lambda c: (vdot(c, True), "==", line2(c, c.sPf))),
            explain(
                lambda: identity(lambda c: (vdot(c, True), "==", line2(c, c.sPf))),
                "the same typo s_P(K_P fbar) for s_P(K_P xbar)",
            ),
            assumes=ass33,
            uses=("P1.33a",),
        ),
        S(
            "P1.33bc",
            "(33)",
            "identity",
            "second line of (33) with s_P(K_P xbar)",
            show(lambda c: (vdot(c, True), "==", line2(c, c.sP))),
            lambda: identity(lambda c: (vdot(c, True), "==", line2(c, c.sP))),
            assumes=ass33,
            corrects="P1.33b",
            printed=False,
            uses=("P1.33ac", "P1.11", "P1.12", "P1.13", "P1.14c"),
        ),
        S(
            "P1.33",
            "(33)",
            "identity",
            "final form of (33) as printed (- eps xdot^T C_x [s_F + s_P])",
            show(lambda c: (vdot(c, True), "==", final33(c, -1))),
            explain(
                lambda: identity(lambda c: (vdot(c, True), "==", final33(c, -1))),
                "eps s^T(-C_x xdot) + eps xdot^T Hdot_x s = +eps xdot^T C_x s by Property 7: the "
                "C_x "
                "term has the wrong sign",
            ),
            assumes=ass33,
            uses=("P1.33b",),
        ),
        S(
            "P1.33c",
            "(33)",
            "identity",
            "final form of (33) with + eps xdot^T C_x [s_F + s_P]",
            show(lambda c: (vdot(c, True), "==", final33(c, 1))),
            lambda: identity(lambda c: (vdot(c, True), "==", final33(c, 1))),
            assumes=ass33,
            corrects="P1.33",
            printed=False,
            uses=("P1.33bc", "A.P7"),
        ),
        S(
            "P1.34",
            "(34)",
            "inequality",
            "bound (34) 'in accordance with Properties 4-6' (k_c of Property 5)",
            show(lambda c: (final33(c, 1) if c.explicit else sp.Symbol("dV/dt"), "<=", rhs34(c))),
            _counterexample_34,
            assumes=(P46, P5, P7),
            uses=("P1.33c",),
        ),
        S(
            "L.5",
            "Property 5",
            "lemma",
            "if u^T C_x(q, v) w is symmetric in (v, w) then sup_|v|=1 ||C_x(q, v)|| = sup_|v|=1 "
            "||C_x(q, v) v||",
            lambda: sp.Implies(
                sp.Symbol("C_x(q,v)w = C_x(q,w)v"),
                sp.Symbol("Property 5 <=> Property 5' (same k_c)"),
            ),
            argument(
                "for fixed u the bilinear form b_u(v, w) = u^T C_x(q, v) w is symmetric, so by "
                "the spectral "
                "theorem sup_{|v|=|w|=1} b_u = sup_{|v|=1} b_u(v, v); taking sup over |u| = 1 "
                "gives "
                "sup ||C_x(q, v)|| = sup ||C_x(q, v) v||"
            ),
            printed=False,
            uses=("A.sym",),
            cites=SPECTRAL,
        ),
        S(
            "P1.34c",
            "(34)",
            "inequality",
            "bound (34) with Property 5' (matrix-norm form)",
            show(lambda c: (final33(c, 1) if c.explicit else sp.Symbol("dV/dt"), "<=", rhs34(c))),
            lambda: certificate(lambda c: (final33(c, 1), "<=", rhs34(c)), t34),
            assumes=(P46, P5M, "(23)-(25)", "bounded saturations, B_FP", POS),
            corrects="P1.34",
            printed=False,
            uses=("P1.33c", "L.5"),
        ),
        S(
            "P1.8",
            "(8)",
            "inequality",
            "||s_D||^2 <= kappa theta^T s_D <= kappa^2 ||theta||^2",
            show_all(f8a, f8b),
            lambda: both(certificate(f8a, t8a), certificate(f8b, t8b)),
            assumes=(KAP, POS),
        ),
        S(
            "P1.35",
            "(35)",
            "inequality",
            "||kappa theta - s_D|| <= kappa ||theta|| by the chain (35) (its last line repeats "
            "the one before)",
            show_all(*(f35(k) for k in range(6))),
            lambda: both(
                identity(lambda c: f35(0)(c)),
                identity(lambda c: f35(1)(c)),
                certificate(lambda c: f35(2)(c), t35_3),
                identity(lambda c: f35(3)(c)),
                certificate(lambda c: f35(4)(c), lambda c: []),
                certificate(lambda c: f35(5)(c), t35_6),
            ),
            assumes=(KAP, POS),
            uses=("P1.8",),
        ),
        S(
            "P1.36",
            "(36)",
            "inequality",
            "dV/dt <= -w2^T Q2 w2/2 - w3^T Q3 w3/2 - w4^T Q4 w4/2",
            show(lambda c: (final33(c, 1) if c.explicit else sp.Symbol("dV/dt"), "<=", rhs36(c))),
            lambda: certificate(lambda c: (final33(c, 1), "<=", rhs36(c)), t36),
            assumes=(P46, P5M, "(23)-(26)", KAP, POS),
            uses=("P1.34c", "P1.35", "P1.8"),
        ),
        S(
            "P1.18",
            "(18)",
            "implication",
            "eps < eps_M (18) implies dV/dt <= 0, = 0 only at s = theta = xdot = 0",
            lambda: sp.Implies(sp.Lt(d.eps, sp.Symbol("eps_M")), sp.Le(sp.Symbol("dV/dt"), 0)),
            _check18,
            assumes=("(18) with (32)", "(25)"),
            uses=("P1.36", "E.20", "E.21", "E.22", "E.25"),
            cites=RAYLEIGH,
        ),
        S(
            "P1.37",
            "(37)",
            "identity",
            "Omega = {dV/dt = 0} = {theta = xdot = 0, fbar, xbar arbitrary}",
            show(_f37),
            _check37,
            uses=("P1.33",),
        ),
        S(
            "P1.37c",
            "(37)",
            "implication",
            "under (18), {dV/dt = 0} = {theta = xdot = 0, s_F(K_F fbar) + s_P(K_P xbar) = 0}: the "
            "equilibria",
            lambda: sp.Symbol("{dV/dt = 0} = {theta = xdot = 0, s_F + s_P = 0}"),
            argument(
                "dV/dt <= negative definite form in (||s_F + s_P||, ||theta||, ||xdot||) (P1.36, "
                "P1.18), and at "
                "theta = xdot = 0, s_F + s_P = 0 the right side of (33c) is 0; no invariance "
                "argument needed"
            ),
            corrects="P1.37",
            printed=False,
            uses=("P1.18", "P1.36"),
            cites=LOGIC,
        ),
    ]
