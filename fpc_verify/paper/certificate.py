"""Proposition 1 and section 4 of the paper for one scenario, evaluated soundly: the Certificate.

What both ``certify-gains`` (:mod:`fpc_verify.certify`, which adds the search for the workspace
constants, the corrections' proof steps and the repairs) and ``recheck`` run. Every derived
quantity is computed in arb ball arithmetic from the sound workspace constants (each enclosed
between its sound end and its attained, sampled end) and from the gains (each a ball holding
both the decimal written and its float):

    beta_F (23) = max_j sigma'_FjM k_Fj k_ej      beta_P (24) = max_j sigma'_PjM k_Pj
    beta_d (25) = min_j a_j / b_j                  B_FP = ||M_F|| + ||M_P||
    beta_M (26) = k_c34 B_FP + mu_M (beta_F + beta_P)        [corrected: k_c34, not k_c]
    eps_1..eps_4 (19)-(22), eps_M (18) = min       u_M (41) = min_i (T_i - B_gi) / B_Ji

A condition *holds* only when it holds on the whole enclosure (status ``proved``); it is
``refuted`` when it fails even at the attained ends (each margin is monotone in each constant,
and an attained value is a true bound of the extremum: a sampled min of f is >= inf f); else it
is ``not refuted`` (the bounds are too loose to decide). The corrections and decisions behind
these formulas are listed in :mod:`fpc_verify.certify`.
"""

from __future__ import annotations

from copy import copy
from dataclasses import dataclass, field, fields
from functools import reduce
from types import SimpleNamespace

from flint import arb, ctx

from fpc_verify.kernel import single_matrix as sdp_check
from fpc_verify.kernel.arb import (
    PREC,
    Enclosure,
    ball,
    hi_float,
    interval,
    lo_float,
    mid_float,
    rational_ball,
)
from fpc_verify.kernel.krawczyk import recheck as recheck_equilibrium
from fpc_verify.kernel.status import NOT_REFUTED, PROVED
from fpc_verify.model.saturation import term_saturations as saturations
from fpc_verify.paper.conditions import Condition, conditions_for
from fpc_verify.paper.env_range import WorkspaceImage, force_law
from fpc_verify.paper.statement import statement

CERTIFIED, NOT_CERTIFIED, NOT_APPLICABLE = "certified", "not certified", "not applicable"
EPS_KEYS = ("eps_1", "eps_2", "eps_3", "eps_4", "eps_M")
QUANTITY_KEYS = (
    "beta_F",
    "beta_P",
    "beta_d",
    "kappa",
    "B_FP",
    "beta_M",
    *EPS_KEYS,
    "u_M",
    "lhs_41",
)


#: Keys of :meth:`Certificate.to_dict` that differ from the field names (the file format's).
_KEY = {"prop1": "proposition_1", "sec4": "section_4", "robot_source": "robot"}


@dataclass
class Certificate:
    """Everything the verdict rests on. Views (text, JSON) are built from :meth:`to_dict`,
    whose keys follow the fields' order (the saved file's order)."""

    verdict: str
    prop1: str
    sec4: str
    reasons: list[str]
    statement: list[str]
    scenario: str
    source: str
    robot_source: str
    workspace: list[tuple[float, float]]
    joints: list[str]
    environment: str
    sound: bool
    constants: dict[str, dict]
    quantities: dict[str, dict | None]
    attained: dict[str, float | None]
    kappa_min: float | None
    sdp: dict | None
    equilibrium: dict | None
    force_range: dict | None
    conditions: list[Condition]
    not_evaluated: list[str]
    corrections: list[str]
    repairs: list[dict] = field(default_factory=list)
    #: issue 11: Proposition 1, 1', 1'', local side by side (fpc_verify.paper.statements);
    #: None when not evaluated (certify() alone: then the verdict is Proposition 1's)
    statements: list[dict] | None = None

    def condition(self, cid: str) -> Condition | None:
        return next((c for c in self.conditions if c.id == cid), None)

    def to_dict(self) -> dict:
        d = {_KEY.get(f.name, f.name): copy(getattr(self, f.name)) for f in fields(self)}
        d["workspace"] = dict(zip(d.pop("joints"), map(list, self.workspace), strict=True))
        keep = ("sampled", "lower", "upper", "status", "witness")
        d["constants"] = {
            k: {**{f: v.get(f) for f in keep}, **v} for k, v in d["constants"].items()
        }
        d["conditions"] = [c.to_dict() for c in self.conditions]
        q, sdp = self.quantities, self.sdp or {}
        eps = {k: q.get(k) for k in EPS_KEYS}
        eps["eps_M_sdp"] = (
            None
            if sdp.get("eps_M_sdp") is None
            else {
                "value": sdp["eps_M_sdp"],
                "lower": sdp["eps_M_sdp"],
                "upper": (sdp.get("eps_sup") or {}).get("upper"),
                "alpha": sdp.get("alpha"),
            }
        )
        views = {"eps": eps, "u_M": q.get("u_M"), "lhs_41": q.get("lhs_41")}
        items, at = list(d.items()), list(d).index("sdp")  # the views precede the searches
        return dict([*items[:at], *views.items(), *items[at:]])


# ----------------------------------------------------------------------------- constants


def constant_balls(bounds: dict) -> tuple[dict[str, arb | None], dict[str, arb], dict[str, bool]]:
    """Per constant: the enclosure [sound end, attained end] (None if no sound end), the attained
    end as a point, and whether the sound end is proved.

    ``bounds`` maps names to :class:`fpc_verify.search.Bound` objects or their ``to_dict()``.
    """
    iv, att, proved = {}, {}, {}
    for name, b in bounds.items():
        d = b if isinstance(b, dict) else b.to_dict()
        side, sampled = d["side"], d["sampled"]
        if side == "lower":
            sound, other = d.get("lower"), d.get("upper")
        else:
            sound, other = d.get("upper"), d.get("lower")
        a = other if other is not None else sampled
        att[name] = arb(a)
        proved[name] = d.get("status") == PROVED and sound is not None
        iv[name] = interval(min(sound, a), max(sound, a)) if sound is not None else None
    return iv, att, proved


def gain_balls(scenario) -> SimpleNamespace:
    """The gains (and T, K_e) as balls; sigma'_M of each term exact."""
    g, env = scenario.gains, scenario.environment
    names = ("K_P", "K_F", "K_D", "A", "B", "M_P", "M_F", "M_D", "M_E")
    G = SimpleNamespace(m=scenario.m, n=scenario.robot.n)
    for k in names:
        setattr(G, k, [ball(x) for x in getattr(g, k)])
    G.T = [rational_ball(t) for t in scenario.robot.T]
    G.k_e = [ball(x) for x in env.K_e] if env.kind == "spring" else None
    G.sp_F, G.sp_P = ([rational_ball(f.sigma_prime_M) for f in saturations(g, t)] for t in "FP")
    return G


def derived(C: dict, G: SimpleNamespace, kappa: arb) -> dict[str, arb | None]:
    """(23)-(26), (18)-(22), (41) from constants ``C`` (balls; None if unknown) and gains ``G``."""
    m, n = G.m, G.n
    out: dict[str, arb | None] = {k: None for k in QUANTITY_KEYS}
    out["kappa"] = kappa
    out["beta_P"] = reduce(arb.max, [G.sp_P[j] * G.K_P[j] for j in range(m)])
    out["beta_d"] = reduce(arb.min, [G.A[j] / G.B[j] for j in range(m)])
    out["B_FP"] = (
        sum((x * x for x in G.M_F), arb(0)).sqrt() + sum((x * x for x in G.M_P), arb(0)).sqrt()
    )
    out["lhs_41"] = sum(
        ((G.M_F[j] + G.M_P[j] + G.M_D[j] + G.M_E[j]) ** 2 for j in range(m)), arb(0)
    ).sqrt()
    Bg = [C.get(f"B_g{i + 1}") for i in range(n)]
    BJ = [C.get(f"B_J{i + 1}") for i in range(n)]
    if all(x is not None for x in Bg + BJ):
        terms = [(G.T[i] - Bg[i]) / BJ[i] for i in range(n) if not BJ[i] <= 0]
        out["u_M"] = reduce(arb.min, terms) if terms else None
    bd, fm = out["beta_d"], C.get("f_m")
    out["eps_2"] = bd / kappa
    if G.k_e is None:
        return out
    out["beta_F"] = reduce(arb.max, [G.sp_F[j] * G.K_F[j] * G.k_e[j] for j in range(m)])
    bF, bP = out["beta_F"], out["beta_P"]
    mu_m, mu_M, kc34, fM = C.get("mu_m"), C.get("mu_M"), C.get("k_c34"), C.get("f_M")
    if None in (mu_m, mu_M, kc34, fM, fm):
        return out
    bM = kc34 * out["B_FP"] + mu_M * (bF + bP)
    out["beta_M"] = bM
    out["eps_1"] = (mu_m / (mu_M * mu_M * (bF + bP))).sqrt()
    out["eps_3"] = (bd * fm - kappa) / (bd * bM)
    out["eps_4"] = fm / (bM + fM * fM)
    out["eps_M"] = reduce(arb.min, [out[k] for k in ("eps_1", "eps_2", "eps_3", "eps_4")])
    return out


def sdp_constants(Q: dict, C_sound: dict) -> dict | None:
    """The worst-case ends (points) the single-matrix bounds need, or None if one is unknown."""
    need = {k: Q[k] for k in ("kappa", "beta_d", "beta_F", "beta_P", "beta_M")}
    need |= {k: C_sound.get(k) for k in ("f_m", "f_M", "mu_m", "mu_M")}
    if any(v is None for v in need.values()):
        return None
    lower = ("beta_d", "f_m", "mu_m")
    return {
        k: arb(lo_float(v)) if k in lower else (v if k == "kappa" else arb(hi_float(v)))
        for k, v in need.items()
    }


def kappa_of(gains) -> arb:
    """kappa = max_j k_Dj (sufficient for (8) with sigma_h s_D), as a ball."""
    return ball(max(gains.K_D))


def certify(
    scenario,
    bounds: dict,
    *,
    image: WorkspaceImage | None = None,
    force_range=None,
    sound: bool = True,
    given: dict | None = None,
) -> Certificate:
    """Evaluate every condition of Proposition 1 and (41) for ``scenario`` on its workspace.

    Parameters
    ----------
    scenario
        A :class:`fpc_verify.model.scenario.Scenario`.
    bounds
        ``workspace_constants(robot, scenario.workspace, ...)``: they do not depend on the gains,
        so repairs reuse them.
    image, force_range
        The workspace image (x over sub-boxes) and the environment's force range on it, reused
        across repairs (they depend on the robot, the box and the environment, not the gains).
    sound
        False when the constants are only sampled (then nothing is certified).
    given
        A saved certificate's ``{"sdp": ..., "equilibrium": ...}``: the searches (SDP solver,
        Newton) are replaced by re-verification of their results (used by ``recheck``).
    """
    with ctx.workprec(PREC):
        iv, att, proved = constant_balls(bounds)
        G = gain_balls(scenario)
        kappa = kappa_of(scenario.gains)
        Q_iv = derived(iv, G, kappa)  # a quantity is None when a constant it needs is unsound
        Q_att = derived(att, G, kappa)
        env = scenario.environment
        if image is None:
            image = WorkspaceImage(scenario.robot, scenario.workspace)
        if force_range is None:
            force_range = image.force_range(force_law(env))
        eq = sdp = None
        if env.kind == "spring":  # given: re-verified; nothing is searched for in given mode
            if given is None:
                from fpc_verify.paper.equilibrium import locate  # the search for (17)

                eq = locate(scenario, image)
            elif given.get("equilibrium") is not None:
                eq = recheck_equilibrium(scenario, image, given["equilibrium"])
            cs, ca = sdp_constants(Q_iv, iv), sdp_constants(Q_att, att)
            if cs is not None and given is None:
                from fpc_verify.search.single_matrix import solve  # the SDP search

                sdp = solve(cs, ca)
            elif cs is not None:
                sdp = sdp_check.recheck(cs, ca, given.get("sdp") or {})
        conds, not_eval, kappa_min = conditions_for(
            scenario, bounds, iv, att, proved, Q_iv, Q_att, kappa, sdp, eq, force_range
        )
    prop1, sec4, verdict, reasons = verdicts(conds, env.kind, sound)
    cert = Certificate(
        scenario=scenario.name,
        source=scenario.source,
        robot_source=scenario.robot.source,
        workspace=[tuple(b) for b in scenario.workspace],
        joints=[s.name for s in scenario.robot.q],
        environment=env.kind,
        sound=sound,
        constants={k: (b if isinstance(b, dict) else b.to_dict()) for k, b in bounds.items()},
        quantities={k: None if v is None else Enclosure.of(v).to_dict() for k, v in Q_iv.items()},
        attained={k: (None if Q_att[k] is None else mid_float(Q_att[k])) for k in QUANTITY_KEYS},
        kappa_min=kappa_min,
        sdp=None if sdp is None else sdp.to_dict(),
        equilibrium=None if eq is None else eq.to_dict(),
        force_range=force_range.to_dict(),
        conditions=conds,
        not_evaluated=not_eval,
        prop1=prop1,
        sec4=sec4,
        verdict=verdict,
        reasons=reasons,
        statement=[],
        corrections=[],  # set by apply_corrections from this run's proof steps
    )
    cert.statement = statement(cert, scenario)
    return cert


PROP1_NEEDS = ("W", "A1", "A2", "A3", "A4", "SAT.F", "SAT.P", "SAT.D", "(8)", "(17)")
APPLICABILITY = ("A1", "A2")


def verdicts(conds: list[Condition], env_kind: str, sound: bool) -> tuple[str, str, str, list[str]]:
    """Proposition 1's verdict, (41)'s verdict, the overall verdict, and the reasons."""
    by = {c.id: c for c in conds}
    reasons = []
    proved = lambda cid: cid in by and by[cid].status == PROVED  # noqa: E731
    na = [cid for cid in APPLICABILITY if cid in by and by[cid].status not in (PROVED, NOT_REFUTED)]
    paper_route = proved("(25)") and proved("(18)")
    sdp_route = proved("(25')") and proved("(18')")
    if na:
        prop1 = NOT_APPLICABLE
        reasons += [f"{cid} fails: {by[cid].evidence}" for cid in na]
    else:
        missing = [cid for cid in PROP1_NEEDS if not proved(cid)]
        if not (paper_route or sdp_route):  # the reasons: whichever of (25), (25') fails
            missing += [k for k in ("(25)", "(25')") if not proved(k)] or ["(18) and (18')"]
        prop1 = CERTIFIED if not missing else NOT_CERTIFIED
        reasons += [f"{cid} {by[cid].status}: {by[cid].evidence}" for cid in missing if cid in by]
    sec4_ok = all(proved(c) for c in ("W", "A1", "(41)"))
    sec4 = CERTIFIED if sec4_ok else (NOT_APPLICABLE if "A1" in na else NOT_CERTIFIED)
    if not sec4_ok and "(41)" in by and not proved("(41)"):
        reasons.append(f"(41) {by['(41)'].status}: {by['(41)'].evidence}")
    if not sound:
        reasons.append("constants only sampled (--sampled-only): nothing can be certified")
    verdict = NOT_APPLICABLE if prop1 == NOT_APPLICABLE else prop1
    if verdict == CERTIFIED and sec4 != CERTIFIED:
        verdict = NOT_CERTIFIED
    return prop1, sec4, verdict, list(dict.fromkeys(reasons))  # in order, without duplicates
