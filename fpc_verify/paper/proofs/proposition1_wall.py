"""Proposition 1'' (one frictionless plane, unilateral contact, controller in the wall frame).

A plane's stiffness k n n^T is rank one, so Assumption 2 fails and Proposition 1 does not apply to
the paper's own experiments. The claim checked here (from ``shared/theory/contact-theorems.md``, not
taken on trust) runs the controller (7), (9)-(10) in the wall frame z = R x, where each axis sees
one scalar field St_j (:mod:`fpc_verify.paper.wall`). The steps:

* St_n, the normal axis with g(r) = -k max(0, p - r), is continuous at the contact point r = p
  and its slope on each side is an exact sum of nonnegative terms plus k_P sigma_P' > 0, for the
  force term psi = identity and psi = s_E (nondecreasing and 1-Lipschitz); the tangential St_t has
  slope k_P sigma_P'. So every St_j is strictly increasing; one root follows by the intermediate
  value theorem under the root conditions named in the step;
* with U_j a primitive of St_j and W(theta) the filter storage of Proposition 1', the rate of
  V_c = 1/2 xdot^T H_x xdot + sum_j U_j(z_j) + W(theta) along the wall-frame loop is exactly
  -xdot^T F_x xdot - s_D^T B^-1 A theta at a symbolic wall orientation (m = 2, 3), for every St;
* that rate is <= -f_m ||xdot||^2 (Property 6, Definition 1 (a)).

The joint-space form per robot, without J^-1, is
:func:`fpc_verify.paper.joint_lyapunov.wall_vdot_identity` (robot check ``P1w.joint``).
"""

from __future__ import annotations

import sympy as sp

from fpc_verify.kernel.identities import check_identity
from fpc_verify.kernel.status import PROVED
from fpc_verify.paper.proof import Outcome, Step
from fpc_verify.paper.proofs._checks import IVT, argument, certificate, identity, show
from fpc_verify.paper.proofs._setting import HALF, saturation_classes
from fpc_verify.paper.proofs.proposition1_prime import LASALLE, W, decrease, fneg, tneg
from fpc_verify.paper.wall import rotation, st_primitive, wall_angles

TITLE = "Proposition 1'': a frictionless plane, unilateral contact, wall-frame controller"
ORDER = 2.8
CONCLUSION = ("P1w.final",)

WALL = "environment: one frictionless plane, f_e = -k max(0, p - n^T x) n, k > 0 (unilateral)"
FRAME = "controller (7), (9)-(10) in the wall frame z = R x, gains positive diagonal there"
NO_SAT = "no input saturation (prove it with (41) and psi = s_E)"
PSI = "psi = identity, or psi = s_E nondecreasing and 1-Lipschitz (saturation checker)"
GSF = "sigma_Fj, sigma_Pj SI-GSFs, sigma_Dj GSFs (Definition 1)"
FTC = "fundamental theorem of calculus (Rudin, Principles of Mathematical Analysis, Thm 6.21)"


# -- the normal axis: St_n(r) on both sides of the contact point r = p ----------------------------


class _Axis:
    """One wall-frame axis: symbols and opaque saturations with derivative classes."""

    def __init__(self):
        self.r, self.p, self.z_d, self.f_d = sp.symbols("r p z_d f_d", real=True)
        self.k, self.kF, self.kP = sp.symbols("k k_F k_P", positive=True)
        self.sF, self.dsF, _ = saturation_classes("sigma_F", "sigma_s")
        self.sP, self.dsP, _ = saturation_classes("sigma_P", "sigma_s")
        self.psi, self.dpsi, _ = saturation_classes("psi", "sigma_s")

    def st(self, g, psi_identity: bool):
        force = 0 if psi_identity else g - self.psi(g)  # g - psi(g) = 0 for psi = identity
        return self.sF(self.kF * (g - self.f_d)) + self.sP(self.kP * (self.r - self.z_d)) + force

    def inside(self, psi_identity):  # r < p: g = -k (p - r)
        return self.st(self.k * (self.r - self.p), psi_identity)

    def outside(self, psi_identity):  # r >= p: free motion, g = 0
        return self.st(sp.Integer(0), psi_identity).xreplace({self.psi(0): 0})


_AXIS: list[_Axis] = []


def axis() -> _Axis:
    if not _AXIS:
        _AXIS.append(_Axis())
    return _AXIS[0]


def _continuity() -> Outcome:
    a, outs = axis(), []
    for psi_id in (True, False):
        d = (a.inside(psi_id) - a.outside(psi_id)).xreplace({a.r: a.p}).xreplace({a.psi(0): 0})
        res = check_identity(d, name="St_n(p-) - St_n(p+)")
        if res.status != PROVED:
            return Outcome(res.status, res.evidence, "exact identity check")
        outs.append("psi = identity" if psi_id else "psi = s_E")
    return Outcome(
        PROVED,
        f"St_n(p-) = St_n(p+) for {' and '.join(outs)} (psi(0) = 0): reduced to 0 exactly",
        "exact identity check",
    )


def _slopes() -> Outcome:
    """dSt_n/dr on each side = k_P sigma_P' + (named nonnegative terms), exactly."""
    a = axis()
    g_in = a.k * (a.r - a.p)
    sP_slope = a.kP * a.dsP(a.kP * (a.r - a.z_d))
    f_slope = a.k * a.kF * a.dsF(a.kF * (g_in - a.f_d))
    cases = {
        "inside, psi = identity": (a.inside(True), sP_slope + f_slope),
        "inside, psi = s_E": (a.inside(False), sP_slope + f_slope + a.k * (1 - a.dpsi(g_in))),
        "outside": (a.outside(False), sP_slope),
    }
    for name, (st, claimed) in cases.items():
        res = check_identity(sp.diff(st, a.r) - claimed, name=f"dSt_n/dr - terms ({name})")
        if res.status != PROVED:
            return Outcome(res.status, f"{name}: {res.evidence}", "exact identity check")
    return Outcome(
        PROVED,
        "dSt_n/dr = k_P sigma_P' + k k_F sigma_F' [+ k (1 - psi')] inside the wall and "
        "k_P sigma_P' outside, exactly; each extra term >= 0 (sigma_F nondecreasing, psi' <= 1), "
        "k_P sigma_P' > 0 a.e. (sigma_P strictly increasing)",
        "exact identity check + sign of named terms",
    )


# -- the energy identity in task space at a symbolic wall orientation ----------------------------


def fVc(c):
    return wall_rate(c)


def wall_rate(c, controller_in_wall_frame: bool = True, filter_in_wall_frame: bool = True):
    """(dV_c/dt, "==", claimed rate) for the loop; the flags build the world-frame variants
    (controller or filter in world axes) that the identity must reject."""
    if not c.explicit:
        return (
            sp.Symbol("dV_c/dt along the wall-frame loop"),
            "==",
            sp.Symbol("-xdot^T F_x xdot - s_D(K_D theta)^T B^-1 A theta"),
        )
    m = c.m
    R = rotation(wall_angles(m))
    z = R * c.x
    fns = [st_primitive(j + 1) for j in range(m)]
    St = sp.Matrix([fns[j][0](z[j]) for j in range(m)])
    U = sum(fns[j][1](z[j]) for j in range(m))
    Vc = HALF * c.sc(c.xd.T * c.Hx * c.xd) + U + W(c)
    Rf = R if filter_in_wall_frame else sp.eye(m)
    Rc = R if controller_in_wall_frame else sp.eye(m)
    thd = -c.A * c.th + c.B * (Rf * c.xd)  # the filter (13) runs on z
    acc = c.inv(c.Hx) * (-Rc.T * (St + c.sD) - c.Cx * c.xd - c.Fx * c.xd)
    rates = {**dict(zip(c.x, c.xd, strict=True)), **dict(zip(c.th, thd, strict=True))}
    rates.update(dict(zip(c.xd, acc, strict=True)))
    for i in range(m):
        for j in range(i, m):
            rates[c.Hx[i, j]] = c.Hxd[i, j]
    return c.ddt("V_c", Vc, rates), "==", decrease(c)


def _equal_rates() -> Outcome:
    """The wall-frame identity, checked for m = 2 and m = 3 (one and three wall angles)."""
    return identity(fVc)


def steps() -> list[Step]:
    S = Step
    return [
        S(
            "P1w.cont",
            "",
            "identity",
            "St_n is continuous at the contact point r = p (free motion meets contact)",
            lambda: sp.Eq(sp.Symbol("St_n(p-)"), sp.Symbol("St_n(p+)")),
            _continuity,
            assumes=(WALL, PSI),
            printed=False,
        ),
        S(
            "P1w.mono",
            "",
            "inequality",
            "St_n and St_t are strictly increasing: their slopes are k_P sigma_P' plus "
            "nonnegative terms, inside and outside the wall, for psi = identity and psi = s_E",
            lambda: sp.Symbol("dSt_j/dr >= k_Pj sigma_Pj'(k_Pj (r - z_dj)) > 0"),
            _slopes,
            assumes=(WALL, PSI, GSF),
            printed=False,
            uses=("P1w.cont",),
        ),
        S(
            "P1w.root",
            "(17)",
            "implication",
            "each St_j has exactly one root z_j*: the wall-frame equilibrium is unique",
            lambda: sp.Symbol("St_j(z_j*) = 0 for exactly one z_j*"),
            argument(
                "intermediate value theorem: St_j continuous (P1w.cont) and strictly increasing "
                "(P1w.mono), St_j(+inf) = sigma_Fj(-k_Fj f_dj) + M_Pj > 0 and St_j(-inf) < 0 "
                "under |sigma_Ft(k_Ft f_dt)| < M_Pt and, on the normal axis, f_dn pushing into "
                "the wall or |sigma_Fn(k_Fn f_dn)| < M_Pn"
            ),
            assumes=(WALL, PSI, GSF, "the root conditions named in the evidence"),
            printed=False,
            uses=("P1w.cont", "P1w.mono"),
            cites=IVT,
        ),
        S(
            "P1w.U",
            "",
            "definition",
            "U(z) = sum_j int_{z_j*}^{z_j} St_j is C^1 with grad U = St and U > U* off z*",
            lambda: sp.Symbol("U(z) = sum_j int_{z_j*}^{z_j} St_j(r) dr"),
            argument(
                "fundamental theorem of calculus (St_j continuous, P1w.cont); positivity: the "
                "integrand has the sign of r - z_j* (P1w.mono, P1w.root)"
            ),
            assumes=(WALL, PSI),
            printed=False,
            uses=("P1w.cont", "P1w.mono", "P1w.root"),
            cites=FTC,
        ),
        S(
            "P1w.Vc",
            "(33)",
            "identity",
            "dV_c/dt = -xdot^T F_x xdot - s_D^T B^-1 A theta along the wall-frame loop, exactly, "
            "at a symbolic wall orientation, in free motion, impact, contact and separation alike",
            show(fVc),
            _equal_rates,
            assumes=(FRAME, NO_SAT, "Property 7: Hdot_x = C_x + C_x^T"),
            printed=False,
            uses=("P1w.U", "P1p.W", "A.P7"),
        ),
        S(
            "P1w.neg",
            "(34)",
            "inequality",
            "dV_c/dt <= -f_m ||xdot||^2 <= 0 (Property 6, Definition 1 (a))",
            show(fneg),
            lambda: certificate(fneg, tneg),
            assumes=("Property 6: F_x >= f_m I", GSF),
            printed=False,
            uses=("P1w.Vc",),
        ),
        S(
            "P1w.final",
            "Prop. 1''",
            "implication",
            "with the wall-frame controller, the equilibrium (z*, 0, 0) is asymptotically stable "
            "from every start whose V_c lies below l*(Q) on a box Q with J nonsingular",
            lambda: sp.Symbol("(q*, 0, 0) attracts {V_c < l*(Q)} within Q"),
            argument(
                "LaSalle's invariance principle (Khalil, Thm 4.4) on the sublevel set "
                "{V_c < l*(Q)}, which cannot reach the boundary of Q because V_c is "
                "non-increasing (P1w.neg) and U(R K(q)) - U* >= l*(Q) there; on {dV_c/dt = 0}, "
                "xdot = theta = 0 and the loop forces St(z) = 0, i.e. z = z* (P1w.root)"
            ),
            assumes=(
                WALL,
                FRAME,
                NO_SAT,
                PSI,
                GSF,
                "J nonsingular on Q and q* the only preimage of z* in Q",
                "V_c(0) < l*(Q) (checked per scenario)",
                "continuous-time control, exact force measurement, exact model",
            ),
            printed=False,
            uses=("P1w.root", "P1w.U", "P1w.Vc", "P1w.neg"),
            cites=LASALLE,
        ),
    ]
