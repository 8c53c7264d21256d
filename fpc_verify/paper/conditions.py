"""The conditions of the certificate, each with its two sides, margin and status.

Ids: ``W`` (det J bounded away from 0 on W, so (3) and g_x exist), ``A1`` (T_i > B_gi),
``A2`` (K_e diagonal positive definite), ``A3`` (|f_ej| <= L_Ej on W: the controller's s_e is
linear, so (14) is the closed loop), ``A4`` (no actuator saturation, f_x = u_x, from (41)),
``SAT.F``/``SAT.P`` (SI-GSF), ``SAT.D`` (GSF), ``(8)`` (kappa), ``(17)`` (equilibrium in W),
``(25)``, ``(18)`` (the paper's route), ``(25')``, ``(18')`` (single-matrix route of
:mod:`fpc_verify.search.single_matrix`), ``(41)``. See :mod:`fpc_verify.certify` for the status
rules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import sympy as sp
from flint import arb

from fpc_verify.kernel.arb import ball, hi_float, lo_float, mid_float
from fpc_verify.kernel.gsf import gsf_claims, kappa_claim
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED, Claim, conjunction
from fpc_verify.model.saturation import make_saturation


@dataclass(frozen=True)
class Condition:
    """One condition: its two sides, the margin (lhs - rhs, > 0 when it holds), its status.

    ``margin`` is the sound lower bound of the margin when the enclosure exists, else the value
    at the attained ends; ``margin_upper`` the value at the attained ends (an upper bound).
    ``result`` names what needs it: ``"prop1"``, ``"sec4"`` or ``"both"``.
    """

    id: str
    title: str
    lhs: float | None
    rhs: float | None
    margin: float | None
    margin_upper: float | None
    holds: bool
    status: str
    evidence: str
    result: str

    def to_dict(self) -> dict:
        return dict(self.__dict__)


#: The constants (18) and (18') rest on ((25) and (25') on f_m alone).
EPS_CONSTANTS = ("mu_m", "mu_M", "k_c34", "f_m", "f_M")


def _f(a: arb | None, side: str) -> float | None:
    if a is None:
        return None
    return lo_float(a) if side == "lo" else hi_float(a)


#: Titles of the "lhs > rhs" conditions built by :func:`make`.
TITLES = {
    "W": "|det J| >= detJ_min > 0 on W: (3) and g_x defined",
    "(25)": "(25): beta_d > kappa / f_m",
    "(25')": "(25'): beta_d > kappa / (4 f_m), single-matrix form of (36)",
    "(18)": "(18): eps_M = min(eps_1..eps_4) > 0 admits an eps",
    "(41)": "(41): sqrt(sum (M_F + M_P + M_D + M_E)^2) < u_M",
}


def make(cid, result, lhs, rhs, inputs_proved, evidence):
    """A "lhs > rhs" condition; ``lhs``, ``rhs`` are (enclosure or None, attained value) pairs."""
    (lhs_iv, lhs_att), (rhs_iv, rhs_att), title = lhs, rhs, TITLES.get(cid, "")
    m_iv = None if lhs_iv is None or rhs_iv is None else lhs_iv - rhs_iv
    m_att = None if lhs_att is None or rhs_att is None else lhs_att - rhs_att
    holds = bool(inputs_proved and m_iv is not None and m_iv > 0)
    if holds:
        status = PROVED
    elif m_att is not None and m_att <= 0:
        status = REFUTED
    else:
        status = NOT_REFUTED
    show_l = lhs_iv if lhs_iv is not None else lhs_att
    show_r = rhs_iv if rhs_iv is not None else rhs_att
    margin = _f(m_iv, "lo") if m_iv is not None else (None if m_att is None else mid_float(m_att))
    upper = None if m_att is None else hi_float(m_att)
    lhs, rhs = _f(show_l, "lo"), _f(show_r, "hi")
    return Condition(cid, title, lhs, rhs, margin, upper, holds, status, evidence, result)


def claim_condition(cid, title, result, claim: Claim, lhs=None, rhs=None):
    margin = None if lhs is None or rhs is None else lhs - rhs
    st = claim.status
    return Condition(cid, title, lhs, rhs, margin, margin, st == PROVED, st, claim.evidence, result)


def saturation_conditions(gains) -> list:
    """SAT.F, SAT.P: SI-GSF; SAT.D: GSF (Proposition 1's requirements on s_F, s_P, s_D (7)),
    from the kernel's verdicts (:mod:`fpc_verify.kernel.gsf`) on each saturation with the
    scenario's own M and L."""
    out = []
    for term, need_si in (("F", True), ("P", True), ("D", False)):
        kind = gains.saturation[term]
        M, L = getattr(gains, f"M_{term}"), getattr(gains, f"L_{term}")
        claims = []
        for j in range(len(M)):
            g = make_saturation(kind, M[j], None if L is None or kind == "sigma_h" else L[j])
            c = gsf_claims(g.expr, g.M, g.sigma_prime_M)
            parts = [c["gsf"]] + ([c["si"]] if need_si else [])
            c = conjunction(f"sigma_{term}{j + 1}", parts, "SI-GSF" if need_si else "GSF")
            ev = f"{term}{j + 1}: {g.name}: " + "; ".join(f"{p.id} {p.status}" for p in parts)
            claims.append(replace(c, evidence=ev))
        what = f"s_{term} is {'an SI-GSF' if need_si else 'a GSF'}"
        c = conjunction(f"SAT.{term}", claims, what)
        bad = [x for x in claims if x.status != PROVED]
        ev = "; ".join(x.evidence for x in (bad or claims[:1]))
        c = replace(c, evidence=f"{c.evidence} ({ev})")
        out.append(claim_condition(f"SAT.{term}", f"{what} (7)", "prop1", c))
    return out


def kappa_condition(gains, kappa: float) -> tuple:
    """(8) for kappa = max k_Dj (kernel check), and the smallest kappa: kappa (1 - 1e-6) is
    refuted."""
    L = gains.L_D if gains.saturation["D"] == "sigma_s" else None
    sats = [
        make_saturation(gains.saturation["D"], M, None if L is None else L[j])
        for j, M in enumerate(gains.M_D)
    ]
    q = lambda v: sp.Rational(repr(float(v)))  # noqa: E731
    c, kmin = kappa_claim(sats, gains.K_D, q(kappa))
    k_min_out = None
    if kmin is not None and c.status == PROVED:
        below, _ = kappa_claim(sats, gains.K_D, q(float(kmin) * (1 - 1e-6)))
        k_min_out = float(kmin) if below.status == REFUTED else None
    note = (
        f"; smallest kappa = {k_min_out:g}: kappa = {k_min_out * (1 - 1e-6):.9g} is refuted"
        if k_min_out is not None
        else ""
    )
    cond = claim_condition(
        "(8)",
        "(8) holds with kappa = max_j k_Dj",
        "prop1",
        Claim("(8)", c.status, c.evidence + note),
        kappa,
        float(kmin) if kmin is not None else max(gains.K_D),
    )
    return cond, k_min_out


def _a1(scenario, iv, att, proved):
    n = scenario.robot.n
    T = [ball(float(t)) for t in scenario.robot.T]
    rows = []
    for i in range(n):
        k = f"B_g{i + 1}"
        rows.append(
            make("A1", "both", (T[i], T[i]), (iv.get(k), att.get(k)), proved.get(k, False), "")
        )
    c = min(rows, key=lambda r: r.margin_upper or math.inf)  # the first of the tightest
    st = {r.status for r in rows}
    status = REFUTED if REFUTED in st else (PROVED if st == {PROVED} else NOT_REFUTED)
    detail = ", ".join(
        f"T_{k + 1} = {float(scenario.robot.T[k]):g} vs B_g{k + 1} <= {r.rhs:.6g}"
        for k, r in enumerate(rows)
    )
    title = "Assumption 1: T_i > B_gi"
    return replace(c, title=title, holds=status == PROVED, status=status, evidence=detail)


def _a2(env):
    title = "Assumption 2: K_e diagonal positive definite"
    if env.kind == "spring":
        k = min(env.K_e)
        ev = f"spring (4): K_e = diag{list(env.K_e)} N/m, all entries > 0"
        return Condition("A2", title, k, 0.0, k, k, True, PROVED, ev, "prop1")
    from fpc_verify.paper.plane import assumption_2  # only a plane needs it

    return assumption_2(env, title)


def _a3(scenario, fr):
    g, env = scenario.gains, scenario.environment
    lin = g.M_E if g.saturation["E"] == "sigma_h" else g.L_E
    thr = list(lin)
    if env.force_bound is not None:
        thr = [min(a, b) for a, b in zip(thr, env.force_bound, strict=True)]
    j = min(range(len(thr)), key=lambda i: thr[i] - fr.upper[i])  # the worst coordinate
    lin_j, sup_j = (ball(thr[j]), ball(thr[j])), (arb(fr.upper[j]), arb(fr.attained[j]))
    c = make("A3", "prop1", lin_j, sup_j, True, "")
    ev = (
        f"sup_W |f_e{j + 1}| in [{fr.attained[j]:.6g}, {fr.upper[j]:.6g}] N "
        f"({fr.boxes} sub-boxes, witness q = {[round(v, 6) for v in fr.witness[j]]} rad) vs "
        f"the linear range {thr[j]:g} N of s_e{'' if env.force_bound is None else ' / bound (5)'}"
        "; (14) assumes the controller's force term equals f_e"
    )
    return replace(c, title="|f_ej| <= L_Ej on W (s_e linear, so (14) holds)", evidence=ev)


def conditions_for(scenario, bounds, iv, att, proved, Q_iv, Q_att, kappa, sdp, eq, fr):
    """All conditions, the list of those not evaluated (and why), and the smallest kappa."""
    env, g = scenario.environment, scenario.gains
    conds, not_eval = [], []
    ok = lambda names: all(proved.get(k, False) for k in names)  # noqa: E731
    zero = (arb(0), arb(0))
    det = (iv.get("detJ_min"), att.get("detJ_min"))
    ev = "no singular configuration in the workspace"
    conds.append(make("W", "both", det, zero, proved.get("detJ_min", False), ev))
    conds.append(_a1(scenario, iv, att, proved))
    conds.append(_a2(env))
    conds.append(_a3(scenario, fr))
    conds += saturation_conditions(g)
    kc, kappa_min = kappa_condition(g, float(mid_float(kappa)))
    conds.append(kc)
    fm_i, fm_a = iv.get("f_m"), att.get("f_m")
    bd = Q_att["beta_d"]
    r25_i = None if fm_i is None else kappa / fm_i
    ev25 = (
        f"beta_d = min a_j/b_j = {mid_float(bd):.6g}, kappa / f_m with f_m in "
        f"[{_f(fm_i, 'lo')}, {mid_float(fm_a):.6g}]"
    )
    c25 = make("(25)", "prop1", (bd, bd), (r25_i, kappa / fm_a), ok(["f_m"]), ev25)
    if not c25.holds:  # the wording of a failure (lazily: a certificate that holds skips it)
        from fpc_verify.paper.statement_failed import hint_25

        c25 = hint_25(c25, g.A, mid_float(bd), mid_float(fm_a), mid_float(kappa))
    conds.append(c25)
    r25p = (None if fm_i is None else kappa / (4 * fm_i), kappa / (4 * fm_a))
    ev = "needed and sufficient for Q(eps) > 0 at small eps (certify_sdp)"
    conds.append(make("(25')", "prop1", (bd, bd), r25p, ok(["f_m"]), ev))
    if env.kind == "spring":
        eps = (Q_iv.get("eps_M"), Q_att.get("eps_M"))
        ev = f"eps_M in [{_f(eps[0], 'lo')}, {_f(eps[0], 'hi')}] (sign set by eps_3, i.e. by (25))"
        conds.append(make("(18)", "prop1", eps, zero, ok(EPS_CONSTANTS), ev))
        if sdp is not None:
            e, sup = sdp.eps, None if sdp.eps_sup is None else sdp.eps_sup.upper
            holds = sdp.status == PROVED and ok(EPS_CONSTANTS)
            title = "(18'): single-matrix bounds proved at some eps > 0"
            conds.append(
                Condition("(18')", title, e, 0.0, e, sup, holds, sdp.status, sdp.evidence, "prop1")
            )
        else:
            not_eval.append("(18'): the single-matrix SDP needs every sound constant")
        if eq is not None:
            title, mg = "(17): the equilibrium exists, is unique in x, and lies inside W", eq.margin
            holds = eq.status == PROVED
            conds.append(
                Condition("(17)", title, mg, 0.0, mg, mg, holds, eq.status, eq.evidence, "prop1")
            )
    else:
        from fpc_verify.paper.plane import NOT_EVALUATED

        not_eval += NOT_EVALUATED
    u_i, l_i = Q_iv.get("u_M"), Q_iv.get("lhs_41")
    ok41 = ok([f"B_{t}{i + 1}" for t in "gJ" for i in range(scenario.robot.n)])
    ev41 = (
        f"u_M = min_i (T_i - B_gi)/B_Ji in [{_f(u_i, 'lo')}, {_f(u_i, 'hi')}], "
        f"sqrt(sum_j (M_Fj + M_Pj + M_Dj + M_Ej)^2) = {mid_float(Q_att['lhs_41']):.6g}; "
        "M_E bounds the controller's force term s_e (Assumption 3 in the paper's reading)"
    )
    c41 = make("(41)", "sec4", (u_i, Q_att.get("u_M")), (l_i, Q_att["lhs_41"]), ok41, ev41)
    if not c41.holds and Q_att.get("u_M") is not None:
        from fpc_verify.paper.statement_failed import hint_41

        c41 = hint_41(c41, mid_float(Q_att["u_M"]), mid_float(Q_att["lhs_41"]))
    conds.append(c41)
    a4 = replace(
        c41,
        id="A4",
        title="Assumption 4 as (14) uses it: no actuator saturation, f_x = u_x",
        status=PROVED if c41.holds else NOT_REFUTED,
        evidence="follows from (41) (with W, A1)"
        if c41.holds
        else "(41) does not hold, so nothing proves the torques stay unsaturated "
        "(they may or may not saturate: (41) is only sufficient, Remark 2)",
        result="prop1",
    )
    conds.append(a4)
    return conds, not_eval, kappa_min
