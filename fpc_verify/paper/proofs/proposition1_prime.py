"""Proposition 1' (spring (4), K_e diagonal positive definite): stability without condition (25).

The claim to check comes from ``shared/theory/contact-theorems.md``; nothing here takes it on
trust. The paper's V (27) stores the filter state as (kappa/2) theta^T B^-1 theta, and its
derivative (33) then keeps the indefinite cross term xdot^T (kappa theta - s_D): (25) is what the
paper pays to dominate it. The repair replaces that storage by the filter's own

    W(theta) = sum_j (1/b_j) int_0^{theta_j} sigma_Dj(k_Dj r) dr,

whose rate along (13) is s_D^T xdot - s_D^T B^-1 A theta. With eps = 0 and on the manifold
fbar = K_e xbar + c_0 (P1.17c),

    V' = 1/2 xdot^T H_x xdot + P(xbar) - P(xbar*) + W(theta),

and the controller's -xdot^T s_D cancels +s_D^T xdot exactly. The steps below check, exactly and
for a generic task dimension (m = 2 and m = 3 componentwise), that dV'/dt = -xdot^T F_x xdot -
s_D^T B^-1 A theta along (11)-(14) with every C_x satisfying Property 7; that this is <= -f_m
||xdot||^2 by Property 6 and Definition 1 (a); that V' vanishes at the equilibrium with
grad P = s_F + s_P; and that on {dV'/dt = 0} the loop forces s_F + s_P = 0. LaSalle's invariance
principle and positivity of the primitives are applied as named arguments over those steps.

The joint-space form of the same identity, per robot and without J^-1, is
:func:`fpc_verify.paper.joint_lyapunov.joint_vdot_identity`.
"""

from __future__ import annotations

import sympy as sp

from fpc_verify.kernel.status import PROVED
from fpc_verify.paper.proof import Outcome, Step
from fpc_verify.paper.proofs._checks import (
    CONVEX_MIN,
    argument,
    both,
    certificate,
    identity,
    show,
    show_all,
)
from fpc_verify.paper.proofs._setting import HALF

TITLE = "Proposition 1': the spring (4) without condition (25)"
ORDER = 2.7
CONCLUSION = ("P1p.final",)

SPRING = "environment (4): f_e = K_e (x - x_e) along the motion (contact kept)"
KE = "K_e diagonal positive definite (Assumption 2)"
NO_SAT = "no input saturation: f_x = u_x (prove it with (41))"
GSF_FP = "sigma_Fj, sigma_Pj SI-GSFs (Definition 1)"
GSF_D = "sigma_Dj GSFs (Definition 1); no (8), no (25)"
POS = "K_F, K_P, K_D, A, B positive definite diagonal"
P7 = "Property 7: Hdot_x = C_x + C_x^T"
P6 = "Property 6: F_x >= f_m I"
LASALLE = "LaSalle's invariance principle (Khalil, Nonlinear Systems, 3rd ed., Thm 4.4)"


# -- formulas ------------------------------------------------------------------------------------


def W(c):
    """W(theta) = sum_j int_0^{theta_j} sigma_Dj(k_Dj r) dr / b_j: the filter's storage."""
    if not c.explicit:
        return sp.Symbol("W(theta)")
    return sum(c.sat["D"][j][2](c.kD[j], c.th[j]) / c.b[j] for j in range(c.m))


def Vp(c):
    """V' = 1/2 xdot^T H_x xdot + P(xbar) - P(xbar*) + W(theta), on fbar = K_e xbar + c_0."""
    if not c.explicit:
        return sp.Symbol("V'(xbar, xdot, theta)")
    return HALF * c.sc(c.xd.T * c.Hx * c.xd) + c.P - c.Pstar + W(c)


def decrease(c):
    """-xdot^T F_x xdot - s_D^T B^-1 A theta: the exact dV'/dt."""
    return -c.sc(c.xd.T * c.Fx * c.xd) - c.sc(c.sD.T * c.Binv * c.A * c.th)


def fW(c):
    lhs = c.ddt("W", W(c))
    return lhs, "==", c.sc(c.sD.T * c.xd) - c.sc(c.sD.T * c.Binv * c.A * c.th)


def fV(c):
    """V'(xbar*, 0, 0) = 0 and grad_xbar P = s_F + s_P on the manifold."""
    if not c.explicit:
        return (
            sp.Tuple(sp.Symbol("V'(xbar*, 0, 0)"), sp.Symbol("grad P(xbar)")),
            "==",
            sp.Tuple(0, sp.Symbol("s_F(K_F(K_e xbar + c_0)) + s_P(K_P xbar)")),
        )
    at_eq = {**dict(zip(c.xb, c.xbs, strict=True)), **{v: 0 for v in (*c.xd, *c.th)}}
    zero_sat = {c.sat["D"][j][2](c.kD[j], 0): 0 for j in range(c.m)}
    grad = sp.Matrix([sp.diff(c.P, c.xb[j]) for j in range(c.m)])
    s = c.on_manifold(c.sF + c.sP)
    at = Vp(c).xreplace(at_eq).xreplace(zero_sat)
    return sp.Matrix([at, *(grad - s)]), "==", sp.zeros(c.m + 1, 1)


def fVdot(c):
    """dV'/dt along (11)-(14), on the manifold, equals -xdot^T F_x xdot - s_D^T B^-1 A theta."""
    if not c.explicit:
        return (
            sp.Symbol("dV'/dt along (11)-(14)"),
            "==",
            sp.Symbol("-xdot^T F_x xdot - s_D(K_D theta)^T B^-1 A theta"),
        )
    d = c.ddt("V'", Vp(c))
    acc = c.on_manifold(c.xdd_closed_loop())
    d = d.xreplace({c.xdd[j]: acc[j] for j in range(c.m)})
    return c.on_manifold(d), "==", decrease(c)


def fneg(c):
    """-xdot^T F_x xdot - s_D^T B^-1 A theta <= -f_m ||xdot||^2."""
    if not c.explicit:
        return (
            sp.Symbol("-xdot^T F_x xdot - s_D(K_D theta)^T B^-1 A theta"),
            "<=",
            sp.Symbol("-f_m ||xdot||^2"),
        )
    return decrease(c), "<=", -c.f_m * c.norm(c.xd) ** 2


def tneg(c):
    terms = [(1, c.sc(c.xd.T * c.Fx * c.xd) - c.f_m * c.norm(c.xd) ** 2, P6)]
    for j in range(c.m):
        terms.append(
            (
                c.a[j] / c.b[j],
                c.th[j] * c.sD[j],
                "Definition 1 (a): theta_j sigma_Dj(k_Dj theta_j) >= 0",
            )
        )
    return terms


def fset(c):
    """On xdot = theta = 0: H_x xddot = -(s_F + s_P), and dtheta/dt = 0 (s_D(0) = 0)."""
    if not c.explicit:
        return (
            sp.Symbol("H_x xddot, theta_dot at xdot = theta = 0"),
            "==",
            sp.Symbol("-(s_F + s_P), 0"),
        )
    rest = {**{v: 0 for v in (*c.xd, *c.th)}}
    zero_sd = {c.sat["D"][j][0](0): 0 for j in range(c.m)}  # sigma(0) = 0 by Definition 1 (a)
    acc = c.on_manifold(c.xdd_closed_loop()).xreplace(rest).xreplace(zero_sd)
    thd = (-c.A * c.th + c.B * c.xd).xreplace(rest)
    lhs = sp.Matrix([*(c.Hx * acc), *thd])
    rhs = sp.Matrix([*(-c.on_manifold(c.sF + c.sP)), *([0] * c.m)])
    return lhs, "==", rhs


def _definition() -> Outcome:
    return Outcome(PROVED, "definition", "definition")


def steps() -> list[Step]:
    S = Step
    return [
        S(
            "P1p.W",
            "",
            "identity",
            "the filter storage W(theta) = sum_j int_0^theta_j sigma_Dj(k_Dj r) dr / b_j has "
            "dW/dt = s_D^T xdot - s_D^T B^-1 A theta along (13)",
            show(fW),
            lambda: identity(fW),
            assumes=(POS,),
            printed=False,
            uses=("P1.13",),
        ),
        S(
            "P1p.V",
            "",
            "definition",
            "V' = 1/2 xdot^T H_x xdot + P(xbar) - P(xbar*) + W(theta) on fbar = K_e xbar + c_0 "
            "(eps = 0; no kappa)",
            lambda: sp.Eq(sp.Symbol("V'"), sp.Symbol("1/2 xdot^T H_x xdot + P - P* + W(theta)")),
            _definition,
            printed=False,
        ),
        S(
            "P1p.eq",
            "(17)",
            "identity",
            "V' vanishes at the equilibrium (xbar*, 0, 0) and grad_xbar P = s_F + s_P on the "
            "manifold (so xbar* is where S = s_F + s_P = 0, P1.17c)",
            show(fV),
            lambda: identity(fV),
            assumes=(SPRING, KE, "int_0^0 = 0"),
            printed=False,
            uses=("P1p.V", "P1.17c"),
        ),
        S(
            "P1p.33",
            "(33)",
            "identity",
            "dV'/dt along (11)-(14) = -xdot^T F_x xdot - s_D^T B^-1 A theta exactly: the term "
            "xdot^T (kappa theta - s_D) of (33) never appears",
            show(fVdot),
            lambda: identity(fVdot),
            assumes=(SPRING, KE, NO_SAT, P7),
            printed=False,
            uses=("P1p.V", "P1p.W", "P1p.eq", "P1.11", "P1.12", "P1.13", "P1.14c", "A.P7"),
        ),
        S(
            "P1p.neg",
            "(34)",
            "inequality",
            "dV'/dt <= -f_m ||xdot||^2 <= 0 (Property 6, Definition 1 (a)): no bound on kappa, "
            "beta_d, eps",
            show(fneg),
            lambda: certificate(fneg, tneg),
            assumes=(P6, GSF_D, POS),
            printed=False,
            uses=("P1p.33",),
        ),
        S(
            "P1p.pos",
            "(32)",
            "definiteness",
            "V' is positive definite about (xbar*, 0, 0) on the manifold",
            lambda: sp.Symbol("V'(xbar, xdot, theta) > 0 for (xbar, xdot, theta) != (xbar*, 0, 0)"),
            argument(
                "1/2 xdot^T H_x xdot >= mu_m/2 ||xdot||^2 (Property 4); P - P* = sum_j "
                "int_{xbar*_j}^{xbar_j} phi_j with phi_j strictly increasing and "
                "phi_j(xbar*_j) = 0 "
                "(P1.17c, P1p.eq), so > 0 off xbar*; W(theta) > 0 for theta != 0 (Definition 1 "
                "item 4 for sigma_Dj)"
            ),
            assumes=("Property 4", GSF_FP, GSF_D, POS),
            printed=False,
            uses=("P1p.eq", "P1.17c"),
            cites=CONVEX_MIN,
        ),
        S(
            "P1p.37",
            "(37)",
            "identity",
            "on {dV'/dt = 0} = {xdot = 0, theta = 0} the loop gives H_x xddot = -(s_F + s_P) and "
            "dtheta/dt = 0: staying there forces s_F + s_P = 0, i.e. xbar = xbar*",
            show_all(fset),
            lambda: both(identity(fset)),
            assumes=(SPRING, KE, "sigma_Dj(0) = 0 (Definition 1 (a) and continuity)", P6),
            printed=False,
            uses=("P1p.neg", "P1.17c"),
        ),
        S(
            "P1p.final",
            "Prop. 1'",
            "implication",
            "for any positive definite diagonal K_F, K_P, K_D, A, B (no (18), no (25)) the "
            "equilibrium (xbar*, 0, 0) on fbar = K_e xbar + c_0 is asymptotically stable; "
            "regionally: on every sublevel set of V' inside the region where the model holds",
            lambda: sp.Symbol("(xbar*, 0, 0) asymptotically stable for any positive gains"),
            argument(
                "LaSalle's invariance principle (Khalil, Thm 4.4) on a compact sublevel set of V' "
                "(P1p.pos), with dV'/dt <= 0 (P1p.neg) and the largest invariant set in "
                "{dV'/dt = 0} the equilibrium alone (P1p.37, P1.17c); Lyapunov stability from "
                "P1p.pos and P1p.neg (Khalil, Thm 4.1)"
            ),
            assumes=(
                SPRING,
                KE,
                NO_SAT,
                "det J(q) != 0 along the motion (task-space model (3))",
                "trajectories stay in the region (a sublevel set of V')",
            ),
            printed=False,
            uses=("P1p.pos", "P1p.neg", "P1p.37", "P1p.33", "P1.17c"),
            cites=LASALLE,
        ),
    ]
