"""Proposition 1, part 1: the closed loop (11)-(14), the equilibrium (15)-(17), V (27)-(32).

Setting: :mod:`._setting` (m = 2, 3 componentwise; f_bar an independent state as in the paper).
What the checks find:

* (14) drops the input saturation of Assumption 4 that Proposition 1 invokes: it needs
  |u_xj| <= F_j along the motion (section 4 / (41) is about the joint torques under (5));
* (11) needs the spring (4); with the bounded environment (5) of section 4, fdot = s_e' K_e xdot;
* f_bar - K_e x_bar is constant along (11)-(12), so (11)-(14) has a whole manifold of equilibria
  (s_F(K_F f_bar) = -s_P(K_P x_bar)): none is isolated, none asymptotically stable. With (4), f_bar
  = K_e x_bar + c_0 and the equilibrium is unique;
* V (27) is centred at f_bar = x_bar = 0, not at the equilibrium (17): V(equilibrium) > 0. The
  corrected V_c = V(x_bar, K_e x_bar + c_0, xdot, theta) - P(x_bar*) vanishes there, has gradient
  s_F + s_P in x_bar, and is bounded below by a 2x2 form in (||s_F + s_P||, ||xdot||).
"""

from __future__ import annotations

from fractions import Fraction

import sympy as sp

from fpc_verify.kernel.identities import arb_compile, arb_precision, fmt_ball, to_arb
from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.paper.proof import Outcome, Step
from fpc_verify.paper.proofs._checks import (
    IVT,
    LOWER_BOUND,
    LYAPUNOV,
    argument,
    both,
    certificate,
    explain,
    identity,
    model,
    positive,
    show,
    show_all,
)
from fpc_verify.paper.proofs._setting import HALF, Model, saturation_classes

TITLE = "Proposition 1: closed loop, equilibrium, V"
ORDER = 2
CONCLUSION = ("P1.final",)

NONSING = "det J(q) != 0 along the motion (task-space model (3))"
NO_SAT = "no input saturation: f_x = u_x, i.e. |u_xj| <= F_j (Assumption 4 inactive)"
SPRING = "environment (4): f_e = K_e (x - x_e) along the motion (contact kept)"
KE = "K_e diagonal positive definite (Assumption 2)"
GSF_FP = "sigma_Fj, sigma_Pj SI-GSFs (Definition 1), slopes D+sigma <= sigma'_M"
POS = "gains, eps, alpha, mu_m, mu_M > 0, 0 < alpha < 1"


def sat_cls():
    """sat(.) of (2), (6) as a function class (sigma_h with M = 1)."""
    return saturation_classes("sat", "sigma_h")[0]


# -- the closed loop ------------------------------------------------------------------------------


def f11(c):
    if not c.explicit:
        return c.fbd, "==", c.Ke * c.xd
    fb = c.Ke * (c.x - c.x_e) - c.f_d  # (4) in fbar = f_e - f_d
    return c.ddt("fbar", fb, {c.x[j]: c.xd[j] for j in range(c.m)}), "==", c.Ke * c.xd


def f11e(c):
    if not c.explicit:
        return sp.MatrixSymbol("d/dt[s_e(K_e*(x - x_e)) - f_d]", c.m, 1), "==", c.Ke * c.xd
    fb = c.se - c.f_d  # (5)
    return c.ddt("fbar", fb, {c.x[j]: c.xd[j] for j in range(c.m)}), "==", c.Ke * c.xd


def f12(c):
    if not c.explicit:
        return c.xbd, "==", c.xd
    return c.ddt("xbar", c.x - c.x_d, {c.x[j]: c.xd[j] for j in range(c.m)}), "==", c.xd


def f13(c):
    if not c.explicit:
        return c.thd, "==", -c.A * c.th + c.B * c.xd
    th = c.thc + c.B * c.xb  # (10)
    rates = {c.thc[j]: (-c.A * (c.thc + c.B * c.xb))[j] for j in range(c.m)}  # (9)
    rates |= {c.xb[j]: c.xd[j] for j in range(c.m)}
    return c.ddt("theta", th, rates), "==", -c.A * th + c.B * c.xd


def _model3(c, f_x):
    return f_x - c.f_e - c.Cx * c.xd - c.Fx * c.xd - c.g_x  # H_x xddot by (3)


def f14(c):
    rhs = -c.sF - c.sP - c.sD - c.Cx * c.xd - c.Fx * c.xd
    if not c.explicit:
        return c.Hx * c.xdd, "==", rhs
    sat = sat_cls()
    Fj = [sp.Symbol(f"calF{j + 1}", positive=True) for j in range(c.m)]
    f_x = sp.Matrix([Fj[j] * sat(c.u_x[j] / Fj[j]) for j in range(c.m)])  # (6)
    return _model3(c, f_x), "==", rhs


def f14c(c):
    rhs = -c.sF - c.sP - c.sD - c.Cx * c.xd - c.Fx * c.xd
    if not c.explicit:
        return c.Hx * c.xdd, "==", rhs
    return _model3(c, c.u_x), "==", rhs


def f1516(c):
    if not c.explicit:
        return (
            sp.BlockMatrix([[-c.A * c.th], [-c.sF - c.sP - c.sD]]),
            "==",
            sp.ZeroMatrix(2 * c.m, 1),
        )
    zero = {v: 0 for v in (*c.xd, *c.xdd)}
    th_rate = (-c.A * c.th + c.B * c.xd).xreplace(zero)  # (13) at rest
    acc = f14c(c)[2].xreplace(zero)  # (14) at rest: H_x * 0 = ...
    return sp.Matrix([*th_rate, *acc]), "==", sp.Matrix([*(-c.A * c.th), *(-c.sF - c.sP - c.sD)])


def f17(c):
    if not c.explicit:
        return sp.MatrixSymbol("(16) at theta = 0", c.m, 1), "==", -(c.sF + c.sP)
    at0 = {v: 0 for v in c.th}
    rhs16 = (-c.sF - c.sP - c.sD).xreplace(at0)
    zero_sat = {c.sat["D"][j][0](0): 0 for j in range(c.m)}  # sigma(0) = 0 (Definition 1)
    return rhs16.xreplace(zero_sat), "==", -(c.sF + c.sP)


def f17inv(c):
    if not c.explicit:
        return sp.MatrixSymbol("d/dt(fbar - K_e*xbar)", c.m, 1), "==", sp.ZeroMatrix(c.m, 1)
    return c.ddt("", c.fb - c.Ke * c.xb), "==", sp.zeros(c.m, 1)


def _equilibria_family() -> Outcome:
    """(11)-(14) vanish on a segment of states: its equilibria are not isolated."""
    c = model(2)
    pts = []
    with arb_precision(128):
        for d in (sp.Rational(1, 2), sp.Rational(1, 4)):
            vals = {s: 1 for s in (*c.kF, *c.kP, *c.kD, *c.a, *c.b, *c.ke)}
            vals |= {c.fb[j]: d for j in range(2)} | {c.xb[j]: -d for j in range(2)}
            vals |= {v: 0 for v in (*c.th, *c.xd)}
            rhs = [*(c.Ke * c.xd), *c.xd, *(-c.A * c.th + c.B * c.xd), *f14c(c)[2]]
            syms = sorted(vals, key=sp.default_sort_key)
            extra = sorted(
                set().union(*(e.free_symbols for e in rhs)) - set(syms), key=sp.default_sort_key
            )
            balls = [to_arb(vals[s]) for s in syms] + [to_arb(1) for _ in extra]
            values = [arb_compile(e, syms + extra)(*balls) for e in rhs]
            if not all(v.is_zero() for v in values):
                return Outcome("not refuted", "family check failed", "exact evaluation")
            pts.append(f"(fbar, xbar) = ({d}, {-d})")
    return Outcome(
        REFUTED,
        "with K_F = K_P = K_e = I and sigma_s(L = 9/10, M = 1): the right sides of (11)-(14) "
        f"vanish exactly at {pts[0]} and at {pts[1]} (theta = xdot = 0), indeed on the whole "
        "segment "
        "(d, -d), |d| <= 9/10; equilibria of (11)-(14) are not isolated, so none is asymptotically "
        "stable in the state (fbar, xbar, theta, xdot)",
        "exact evaluation (ball arithmetic, radius 0)",
    )


# -- V (27)-(32) -----------------------------------------------------------------------------------


def V27(c):
    sc = c.sc
    return (
        HALF * sc(c.xd.T * c.Hx * c.xd)
        + c.IF
        + c.eps * sc(c.xd.T * c.Hx * c.sF)
        + c.kappa / 2 * sc(c.th.T * c.Binv * c.th)
        + c.IP
        + c.eps * sc(c.xd.T * c.Hx * c.sP)
    )


def f27(c):
    return sp.Symbol("V"), "==", V27(c)


def f28(c):
    sc, a = c.sc, c.alpha
    rhs = (
        HALF * sc(c.xd.T * c.Hx * c.xd)
        + a * (c.IF + c.IP)
        + c.eps * sc(c.xd.T * c.Hx * c.sF)
        + c.eps * sc(c.xd.T * c.Hx * c.sP)
        + c.kappa / 2 * sc(c.th.T * c.Binv * c.th)
        + (1 - a) * (c.IF + c.IP)
    )
    return V27(c), "==", rhs


def rhs29(c):
    n, a, e = c.norm, c.alpha, c.eps
    return (
        c.mu_m / 2 * n(c.xd) ** 2
        + a / (2 * c.beta_F) * n(c.sF) ** 2
        + a / (2 * c.beta_P) * n(c.sP) ** 2
        - e * c.mu_M * n(c.sF) * n(c.xd)
        - e * c.mu_M * n(c.sP) * n(c.xd)
        + (1 - a) * (c.IF + c.IP)
        + c.kappa / 2 * c.sc(c.th.T * c.Binv * c.th)
    )


def f29(c):
    return V27(c), ">=", rhs29(c)


def t29(c):
    n, sc = c.norm, c.sc
    return [
        (HALF, sc(c.xd.T * c.Hx * c.xd) - c.mu_m * n(c.xd) ** 2, "Property 4: H_x >= mu_m I"),
        (
            c.alpha,
            c.IF - n(c.sF) ** 2 / (2 * c.beta_F),
            "Definition 1 item 3 with (23): int_0^fbar_j sigma_Fj(k_Fj r) dr / k_ej >= sigma_Fj^2 "
            "/ (2 beta_F)",
        ),
        (c.alpha, c.IP - n(c.sP) ** 2 / (2 * c.beta_P), "Definition 1 item 3 with (24)"),
        (
            c.eps,
            sc(c.xd.T * c.Hx * c.sF) + c.mu_M * n(c.sF) * n(c.xd),
            "Cauchy-Schwarz, ||H_x|| <= mu_M",
        ),
        (
            c.eps,
            sc(c.xd.T * c.Hx * c.sP) + c.mu_M * n(c.sP) * n(c.xd),
            "Cauchy-Schwarz, ||H_x|| <= mu_M",
        ),
    ]


def W1(c, w):
    from fpc_verify.paper.proofs.appendix_b import _A

    return HALF * (w.T * _A(c) * w)[0, 0] if c.explicit else sp.Symbol("W_1(fbar, xbar, xdot)")


def f3031(c):
    n = c.norm
    w1 = sp.Matrix([n(c.sF), n(c.xd), n(c.sP)]) if c.explicit else None
    return (
        rhs29(c),
        "==",
        (1 - c.alpha) * (c.IF + c.IP) + W1(c, w1) + c.kappa / 2 * c.sc(c.th.T * c.Binv * c.th),
    )


def _V_at_equilibrium() -> Outcome:
    """V (27) at the equilibrium of a concrete m-dimensional example, exactly."""
    outs = []
    for m in (2, 3):
        c = model(m)
        vals = {s: 1 for s in (*c.kF, *c.kP, *c.kD, *c.a, *c.b, *c.ke)}
        vals |= {c.eps: sp.Rational(1, 4), c.kappa: 1}
        half = sp.Rational(1, 2)
        eq = {**{c.fb[j]: half for j in range(m)}, **{c.xb[j]: -half for j in range(m)}}
        eq |= {v: 0 for v in (*c.th, *c.xd)}
        V = V27(c)
        syms = sorted(set(V.free_symbols), key=sp.default_sort_key)
        allv = vals | eq
        with arb_precision(128):
            f = arb_compile(V, syms)
            ball = f(*(to_arb(allv.get(s, 1)) for s in syms))
            # the equilibrium condition s_F(K_F fbar*) + s_P(K_P xbar*) = 0 holds exactly there
            s_sum = arb_compile(sum(c.sF + c.sP), syms)(*(to_arb(allv.get(s, 1)) for s in syms))
        if not (s_sum.is_zero() and ball > 0):
            return Outcome(
                "not refuted", f"example evaluation inconclusive: V = {fmt_ball(ball)}", "exact"
            )
        outs.append(f"m = {m}: V = {fmt_ball(ball)} = {sp.Rational(m, 4)}")
    return Outcome(
        REFUTED,
        "with K_F = K_P = K_e = I, c_0 = K_e(x_d - x_e) - f_d = (1, ..., 1), sigma_s(9/10, 1): "
        "the equilibrium (17) is fbar* = 1/2, xbar* = -1/2 (s_F + s_P = 0 exactly) and there "
        + "; ".join(outs)
        + " > 0 = V(0): V is centred at fbar = xbar = 0, a point the motion "
        "cannot reach (fbar - K_e xbar = c_0 is invariant, P1.17c)",
        "exact evaluation",
    )


def Vc(c):
    """Corrected V: on the manifold fbar = K_e xbar + c_0, minus P(xbar*)."""
    if not c.explicit:
        return c.Vc
    return c.on_manifold(V27(c)) - c.Pstar


def f27c(c):
    if not c.explicit:
        return (
            sp.Symbol("V_c(xbar, xdot, theta)"),
            "==",
            sp.Symbol("V(xbar, K_e*xbar + c_0, xdot, theta) - P(xbar*)"),
        )
    at_eq = {**dict(zip(c.xb, c.xbs, strict=True)), **{v: 0 for v in (*c.xd, *c.th)}}
    grad = sp.Matrix([sp.diff(c.P, c.xb[j]) for j in range(c.m)])
    s = c.on_manifold(c.sF + c.sP)
    return sp.Matrix([Vc(c).xreplace(at_eq), *(grad - s)]), "==", sp.zeros(c.m + 1, 1)


def f27cdot(c):
    """dV_c/dt along the loop equals dV/dt of (27) on the manifold (the same (33))."""
    if not c.explicit:
        return sp.Symbol("dV_c/dt"), "==", sp.Symbol("dV/dt on fbar = K_e xbar + c_0")
    return c.ddt("Vc", Vc(c)), "==", c.on_manifold(c.ddt("V", V27(c)))


def rhs29c(c):
    n = c.norm
    s = c.on_manifold(c.s) if c.explicit else c.s
    P = c.P - c.Pstar
    W = HALF * (
        c.alpha / (c.beta_F + c.beta_P) * n(s) ** 2
        - 2 * c.eps * c.mu_M * n(s) * n(c.xd)
        + c.mu_m * n(c.xd) ** 2
    )
    return (1 - c.alpha) * P + W + c.kappa / 2 * c.sc(c.th.T * c.Binv * c.th)


def f29c(c):
    return Vc(c), ">=", rhs29c(c)


def t29c(c):
    n, sc = c.norm, c.sc
    s = c.on_manifold(c.s)
    return [
        (HALF, sc(c.xd.T * c.Hx * c.xd) - c.mu_m * n(c.xd) ** 2, "Property 4"),
        (
            c.alpha,
            c.P - c.Pstar - n(s) ** 2 / (2 * (c.beta_F + c.beta_P)),
            "Lemma: P - P* >= ||grad P||^2 / (2 (beta_F + beta_P)) (Definition 1 item 3 for "
            "psi_j(u) = "
            "dP/dxbar_j(xbar*_j + u), slope <= sigma'_F k_F k_e + sigma'_P k_P <= beta_F + beta_P)",
        ),
        (c.eps, sc(c.xd.T * c.Hx * s) + c.mu_M * n(s) * n(c.xd), "Cauchy-Schwarz, ||H_x|| <= mu_M"),
    ]


def sample_on_manifold(c: Model, rng):
    """A valid point with a known equilibrium: xbar* in the linear ranges, c_0 to match."""
    v = c.sample(rng)
    for j in range(c.m):
        kP, kF, ke = v[c.kP[j]], v[c.kF[j]], v[c.ke[j]]
        x = Fraction(rng.randint(-10, 10), 10) * Fraction(9, 10) / kP  # |k_P x| <= L = 9/10
        v[c.xbs[j]] = x
        fstar = -kP * x / kF
        v[c.c0[j]] = fstar - ke * x
    return v


def steps() -> list[Step]:
    S = Step
    return [
        S(
            "P1.11",
            "(11)",
            "identity",
            "fbar' = K_e xdot from the spring (4)",
            show(f11),
            lambda: identity(f11),
            assumes=(SPRING, "K_e, x_e, f_d constant"),
        ),
        S(
            "P1.11e",
            "(11),(5)",
            "identity",
            "(11) also holds for the bounded environment (5) of section 4",
            show(f11e),
            explain(
                lambda: identity(f11e),
                "with (5), d/dt fbar = s_e'(K_e(x - x_e)) K_e xdot, not K_e xdot, once s_e leaves "
                "its "
                "linear range",
            ),
            assumes=("environment (5)",),
            printed=False,
        ),
        S(
            "P1.12",
            "(12)",
            "identity",
            "xbar' = xdot",
            show(f12),
            lambda: identity(f12),
            assumes=("x_d constant",),
        ),
        S(
            "P1.13",
            "(13)",
            "identity",
            "theta' = -A theta + B xdot from (9)-(10)",
            show(f13),
            lambda: identity(f13),
        ),
        S(
            "P1.14",
            "(14)",
            "identity",
            "closed loop from (3) and (7) with the input f_x of Assumption 4 (6) that Proposition "
            "1 invokes",
            show(f14),
            explain(
                lambda: identity(f14),
                "with Assumption 4 the input is f_x = F sat(u_x / F) (6), not u_x, as soon as some "
                "|u_xj| > F_j (calF below)",
            ),
            assumes=("Assumption 4: f_xj = F_j sat(u_xj / F_j)", NONSING),
        ),
        S(
            "P1.14c",
            "(14)",
            "identity",
            "closed loop (14) when the input does not saturate (f_x = u_x)",
            show(f14c),
            lambda: identity(f14c),
            assumes=(NO_SAT, NONSING, "the measured f_e is the true f_e"),
            corrects="P1.14",
            printed=False,
        ),
        S(
            "P1.1516",
            "(15),(16)",
            "identity",
            "stationary conditions from (13), (14) at xdot = xddot = 0",
            show(f1516),
            lambda: identity(f1516),
            uses=("P1.13", "P1.14"),
        ),
        S(
            "P1.17",
            "(17)",
            "implication",
            "theta_E = 0 and s_F(K_F fbar*) = -s_P(K_P xbar*); fbar*_j = "
            "sigma_Fj^-1(-sigma_Pj(k_Pj xbar*_j))/k_Fj",
            show(f17),
            lambda: _cited_on(
                identity(f17),
                "A > 0 diagonal gives theta = 0; sigma_D(0) = 0; the inverse "
                "exists because sigma_Fj is continuous, strictly increasing and "
                "|sigma_Pj(k_Pj xbar*_j)| < M_Fj (range of sigma_Fj)",
            ),
            assumes=("A positive definite", GSF_FP, "|sigma_Pj(k_Pj xbar*_j)| < M_Fj"),
            uses=("P1.1516",),
            cites=IVT,
        ),
        S(
            "P1.17u",
            "(17)",
            "implication",
            "(17) is an isolated equilibrium vector of (11)-(14)",
            lambda: sp.Symbol(
                "{(fbar, xbar, 0, 0): s_F(K_F fbar) = -s_P(K_P xbar)} = {(fbar*, xbar*, 0, 0)}"
            ),
            _equilibria_family,
            uses=("P1.17",),
        ),
        S(
            "P1.17m",
            "(17)",
            "inequality",
            "phi_j(xbar_j) = sigma_Fj(k_Fj(k_ej xbar_j + c_0j)) + sigma_Pj(k_Pj xbar_j) is "
            "strictly increasing: d phi_j / d xbar_j is a positive combination of sigma_Fj', "
            "sigma_Pj' at increasing affine arguments",
            lambda: sp.Tuple(
                *(
                    sp.Eq(sp.Symbol(f"dphi_{j + 1}/dxbar_{j + 1}"), e)
                    for j, e in enumerate(_phi_slopes(model(2)))
                )
            ),
            _check_phi_increasing,
            assumes=(KE, GSF_FP, "sigma_Fj, sigma_Pj strictly increasing (SI-GSF)"),
            printed=False,
        ),
        S(
            "P1.17c",
            "(17)",
            "implication",
            "with (4), fbar = K_e xbar + c_0 is invariant and the equilibrium xbar* is unique: "
            "phi_j(xbar_j) = sigma_Fj(k_Fj(k_ej xbar_j + c_0j)) + sigma_Pj(k_Pj xbar_j) is "
            "strictly increasing "
            "from -(M_Fj + M_Pj) to M_Fj + M_Pj",
            show(f17inv),
            _check_unique_equilibrium,
            assumes=(SPRING, KE, GSF_FP),
            corrects="P1.17u",
            printed=False,
            uses=("P1.11", "P1.12", "P1.17", "P1.17m"),
            cites=IVT,
        ),
        S(
            "P1.27",
            "(27)",
            "definition",
            "the Lyapunov candidate V",
            show(f27),
            lambda: Outcome(PROVED, "definition", "definition"),
        ),
        S(
            "P1.27e",
            "(27),(17)",
            "definiteness",
            "V (27) vanishes at the equilibrium (17) and is positive definite about it",
            lambda: sp.Eq(sp.Symbol("V(xbar*, fbar*, 0, 0)"), 0),
            _V_at_equilibrium,
            uses=("P1.27",),
        ),
        S(
            "P1.27c",
            "(27)",
            "definition",
            "corrected V_c = V(xbar, K_e xbar + c_0, xdot, theta) - P(xbar*), P = int s_F^T "
            "K_e^-1 + int s_P^T: "
            "V_c(equilibrium) = 0 and grad_xbar P = s_F + s_P (exact), dV_c/dt = dV/dt (exact)",
            show_all(f27c, f27cdot),
            lambda: both(identity(f27c), identity(f27cdot)),
            assumes=(SPRING, KE),
            corrects="P1.27e",
            printed=False,
            uses=("P1.17c",),
        ),
        S(
            "P1.28",
            "(28)",
            "identity",
            "V rewritten with 0 < alpha < 1",
            show(f28),
            lambda: identity(f28),
            uses=("P1.27",),
        ),
        S(
            "P1.29",
            "(29)",
            "inequality",
            "lower bound of V by Property 4 and Definition 1 item 3",
            show(f29),
            lambda: certificate(f29, t29),
            assumes=(POS, "Property 4", GSF_FP, KE, "(23), (24)"),
            uses=("P1.28",),
        ),
        S(
            "P1.3031",
            "(30),(31)",
            "identity",
            "(29) regrouped with W_1 = w_1^T A w_1 / 2",
            show(f3031),
            lambda: identity(f3031),
            uses=("P1.29", "B.62"),
        ),
        S(
            "P1.Vpd",
            "(32)",
            "definiteness",
            "V is positive definite and radially unbounded (about fbar = xbar = 0, xdot = theta = "
            "0)",
            lambda: sp.Symbol("V(fbar, xbar, xdot, theta) > 0 for (fbar, xbar, xdot, theta) != 0"),
            argument(
                "V >= (1 - alpha)[int s_F + int s_P] + W_1 + kappa/2 theta^T B^-1 theta (P1.29, "
                "P1.3031) "
                "with W_1 > 0 (B.W1) and Definition 1 items 4, 5; true, but about fbar = xbar = 0, "
                "which is not the equilibrium (P1.27e)"
            ),
            assumes=(POS, GSF_FP),
            cites=LOWER_BOUND,
            uses=("P1.29", "P1.3031", "B.W1"),
        ),
        S(
            "P1.29c",
            "(29)-(31)",
            "inequality",
            "V_c >= (1 - alpha)(P - P*) + W_1c + kappa/2 theta^T B^-1 theta, W_1c = the 2x2 form "
            "in "
            "(||s_F + s_P||, ||xdot||) with entries alpha/(beta_F + beta_P), -eps mu_M, mu_m",
            show(f29c),
            lambda: certificate(f29c, t29c, sampler=sample_on_manifold),
            assumes=(POS, "Property 4", GSF_FP, KE, SPRING, "(23), (24)"),
            printed=False,
            uses=("P1.27c",),
        ),
        S(
            "P1.Vcpd",
            "(32)",
            "definiteness",
            "V_c is positive definite about the equilibrium (xbar*, 0, 0) when eps < eps_1 of (67)",
            lambda: sp.Symbol(
                "V_c(xbar, xdot, theta) > 0 = V_c(xbar*, 0, 0) for (xbar, xdot, theta) != (xbar*, "
                "0, 0)"
            ),
            argument(
                "V_c >= (1 - alpha)(P - P*) + W_1c + kappa/2 theta^T B^-1 theta (P1.29c) with "
                "W_1c > 0 (B.W1c); "
                "P - P* > 0 for xbar != xbar* (P convex, unique minimiser, P1.17c)"
            ),
            assumes=(POS, GSF_FP, KE),
            printed=False,
            uses=("P1.29c", "B.W1c", "P1.17c"),
            cites=LOWER_BOUND,
        ),
        S(
            "P1.final",
            "Prop. 1",
            "implication",
            "the equilibrium vector (fbar*, xbar*, 0, 0) of (11)-(14) is asymptotically stable",
            lambda: sp.Symbol("(fbar*, xbar*, 0, 0) asymptotically stable for (11)-(14)"),
            _equilibria_family,
            uses=("P1.17u", "P1.27e", "P1.Vpd", "P1.37", "P1.18"),
        ),
        S(
            "P1.finalc",
            "Prop. 1",
            "implication",
            "the equilibrium (xbar*, 0, 0) of the loop in (xbar, xdot, theta) with fbar = K_e "
            "xbar + c_0 is "
            "asymptotically stable; locally: on sublevel sets of V_c inside the region where the "
            "constants hold",
            lambda: sp.Symbol("(xbar*, 0, 0) asymptotically stable"),
            argument(
                "Lyapunov's direct method (Khalil, Thm 4.1): V_c positive definite about the "
                "equilibrium "
                "(P1.Vcpd), dV_c/dt = dV/dt (P1.27c) <= -(positive definite form in ||s_F + "
                "s_P||, ||theta||, "
                "||xdot||) under (18) (P1.36, P1.18), and s_F + s_P = grad P vanishes only at "
                "xbar* (P1.17c): "
                "dV_c/dt is negative definite"
            ),
            assumes=(
                SPRING,
                KE,
                NO_SAT,
                NONSING,
                GSF_FP,
                "Properties 4, 5' (matrix norm), 6, 7 on the region",
                "(18) with (32), (25)",
                "trajectories stay in the region (sublevel set of V_c)",
            ),
            corrects="P1.final",
            printed=False,
            cites=LYAPUNOV,
            uses=(
                "P1.11",
                "P1.12",
                "P1.13",
                "P1.14c",
                "P1.17c",
                "P1.27c",
                "P1.29c",
                "P1.Vcpd",
                "P1.33c",
                "P1.34c",
                "P1.35",
                "P1.36",
                "P1.18",
                "P1.37c",
                "A.P7",
                "B.W1c",
                "E.20",
                "E.21",
                "E.22",
                "E.25",
            ),
        ),
    ]


def _cited_on(out: Outcome, text: str) -> Outcome:
    """A machine-checked part (``out``) completed by a cited theorem (the step's ``cites``)."""
    if out.status != PROVED:
        return out
    return Outcome(CITED, f"{out.evidence}; {text}", out.method + " + cited theorem")


def _phi_slopes(c) -> list[sp.Expr]:
    """d phi_j / d xbar_j of (17) on the manifold fbar = K_e xbar + c_0, by sympy's chain rule."""
    out = []
    for j in range(c.m):
        phi = c.on_manifold(c.sF[j]) + c.sP[j]
        out.append(sp.diff(phi, c.xb[j]))
    return out


def _check_phi_increasing() -> Outcome:
    """Each slope term must be (structurally positive coefficient) * sigma'(argument)."""
    for m in (2, 3):
        c = model(m)
        derivs = {cls[1] for t in ("F", "P") for cls in c.sat[t]}
        for j, slope in enumerate(_phi_slopes(c)):
            terms = sp.Add.make_args(sp.expand(slope))
            kinds = []
            for t in terms:
                ds = [f for f in sp.Mul.make_args(t) if type(f) in derivs]
                coef = sp.Mul(*(f for f in sp.Mul.make_args(t) if type(f) not in derivs))
                if len(ds) != 1 or not positive(coef):
                    return Outcome(
                        NOT_REFUTED,
                        f"m = {m}: term {sp.sstr(t)} of d phi_{j + 1}/d xbar_{j + 1} is not a "
                        "positive multiple of one sigma'",
                        "symbolic derivative (failed)",
                    )
                kinds.append(type(ds[0]).__name__)
            if sorted(kinds) != sorted({*kinds}) or len(kinds) != 2:
                return Outcome(
                    NOT_REFUTED,
                    f"m = {m}: d phi_{j + 1}/d xbar_{j + 1} = {sp.sstr(slope)} is not k_F k_e "
                    "sigma_F' + k_P sigma_P'",
                    "symbolic derivative (failed)",
                )
    return Outcome(
        PROVED,
        "sympy chain rule: d phi_j/d xbar_j = k_Fj k_ej sigma_Fj'(.) + k_Pj sigma_Pj'(.) with "
        "coefficients structurally > 0 (m = 2, 3): phi_j is a sum of strictly increasing "
        "sigma's composed with increasing affine maps, so strictly increasing",
        "symbolic derivative + sign of coefficients",
    )


def _check_unique_equilibrium() -> Outcome:
    inv = identity(f17inv)
    if inv.status != PROVED:
        return inv
    return Outcome(
        CITED,
        "fbar - K_e xbar constant along (11)-(12) (exact: "
        f"{inv.evidence}); phi_j continuous and strictly increasing (P1.17m) with limits "
        "-(M_Fj + M_Pj) < 0 < M_Fj + M_Pj: exactly one root",
        "exact identity + cited theorem",
    )
