"""The statements a certificate makes, side by side: the paper's Proposition 1, 1', 1'', local.

One entry per statement, in this order (the ``statements`` interface of the certificate):

* ``"1"``: the paper's Proposition 1, exactly as :func:`fpc_verify.certify.verdicts` decided it
  (its verdict ``cert.prop1`` and the certificate's reasons, unchanged);
* ``"1'"`` (spring (4) scenarios) and ``"1''"`` (plane scenarios with ``frame = "wall"``): the
  end-to-end claim of the repaired statements from the scenario's own start,
  :func:`fpc_verify.paper.end_to_end.evaluate`, with (41) against the certificate's *sound*
  lower bound of u_M, det J != 0 from its proved detJ_min, and the hypotheses of the statement
  (gains positive, s_F, s_P SI-GSFs and s_D a GSF as the certificate's SAT.* conditions prove
  them, saturations of the closed-form storage, an undamped environment);
* plane scenarios with ``frame = "world"``: ``"1''"`` is ``not covered``, with the computed curl
  of the stiffness field S at the contact equilibrium as the reason (S is then no gradient, so
  no storage U of 1'/1'' exists), followed by the ``"local"`` entry of
  :func:`fpc_verify.paper.local_stability.local_statement`.

Statuses (the five words) refer to the entry's ``statement``: ``cited`` when the statement is
certified (LaSalle on proved hypotheses), ``not refuted`` when a sufficient condition fails (no
counterexample to the claim itself), ``error`` when the evaluation failed. The overall verdict
(:func:`attach_statements`) is ``certified`` when Proposition 1 certifies (as before) or when
an end-to-end statement does.

Given mode (``recheck``): the searches are replaced by re-verification of the stored witnesses
(q*'s Krawczyk box); the level's branch and bound is deterministic and recomputed. Obstructions
are search output: they never decide a verdict, are not searched for again, and
:func:`comparable` leaves them out of the comparison.
"""

from __future__ import annotations

import math

from fpc_verify.errors import InputError
from fpc_verify.kernel.status import CITED, ERROR, NOT_REFUTED, PROVED

CERTIFIED, NOT_CERTIFIED = "certified", "not certified"
NOT_APPLICABLE, NOT_COVERED = "not applicable", "not covered"
END_TO_END = ("1'", "1''")
#: reasons that come from a search (obstructions): printed, never compared by recheck
SEARCH_PREFIX = "obstruction"
TITLES = {
    "1": "Proposition 1 (the paper): asymptotic stability of the equilibrium (17)",
    "1'": "Proposition 1' (spring, no (25)): end-to-end from q(0)",
    "1''": "Proposition 1'' (plane, wall-frame controller): end-to-end from q(0)",
    "local": "World-frame gains on a plane: local stability of the contact equilibrium",
}
ASSUMPTIONS = {
    "1'": [
        "continuous-time control (the sampled loop is not covered)",
        "exact force measurement",
        "the spring (4) acts permanently (bilateral contact), undamped",
        "exact model (the robot file's parameters)",
    ],
    "1''": [
        "continuous-time control (the sampled loop is not covered)",
        "exact force measurement",
        "frictionless, undamped wall",
        "exact model (the robot file's parameters)",
    ],
}


def entry(sid, verdict, status, statement, reasons=(), evidence=(), assumptions=(), numbers=None):
    """One ``statements`` entry (the interface of the certificate)."""
    return {
        "id": sid,
        "title": TITLES[sid],
        "verdict": verdict,
        "status": status,
        "statement": statement,
        "reasons": list(reasons),
        "evidence": list(evidence),
        "assumptions": list(assumptions),
        "numbers": dict(numbers or {}),
    }


def _pair(e: dict | None):
    return None if not e else [e["lower"], e["upper"]]


def _deg(v: float) -> str:
    return f"{math.degrees(v):.4g}"


# ------------------------------------------------------------------------- Proposition 1


def paper_entry(cert) -> dict:
    """Proposition 1 as the certificate decided it (verdict and reasons unchanged)."""
    q = cert.quantities
    numbers = {k: _pair(q.get(k)) for k in ("eps_M", "u_M", "lhs_41") if q.get(k)}
    status = CITED if cert.prop1 == CERTIFIED else NOT_REFUTED
    text = cert.statement[0] if cert.statement else f"Proposition 1: {cert.prop1}"
    assumed = [t for t in cert.statement[1:] if t.startswith("Assumed")]
    evidence = [t for t in cert.statement[1:] if t not in assumed]
    return entry("1", cert.prop1, status, text, cert.reasons, evidence, assumed, numbers)


# ------------------------------------------------------------------------- 1' and 1''


def sound_u_M(cert):
    """(lower, upper) of u_M (41) when every B_gi, B_Ji is proved, else None."""
    u = cert.quantities.get("u_M")
    names = [k for k in cert.constants if k.startswith(("B_g", "B_J"))]
    if not cert.sound or u is None or not names:
        return None
    if any(cert.constants[k].get("status") != PROVED for k in names):
        return None
    return (u["lower"], u["upper"])


def hypotheses(scenario, cert) -> list[str]:
    """What the repaired statements assume of the scenario, each failure as a reason."""
    g, env = scenario.gains, scenario.environment
    out = []
    for name in ("K_P", "K_F", "K_D", "A", "B", "M_P", "M_F", "M_D", "M_E"):
        bad = [v for v in getattr(g, name) if not v > 0]
        if bad:
            out.append(f"{name} has a non-positive entry {bad[0]!r} (the gains must be positive)")
    for cid in ("SAT.F", "SAT.P", "SAT.D"):
        c = cert.condition(cid)
        if c is None or c.status != PROVED:
            out.append(f"{cid} missing" if c is None else f"{cid} {c.status}: {c.evidence}")
    a3 = cert.condition("A3")
    if env.kind == "spring" and (a3 is None or a3.status != PROVED):
        # the steps of 1' (P1p.*) hold along (14), i.e. with s_E(f_e) = f_e on W; only the
        # steps of 1'' cover psi = s_E beyond its linear zone
        out.append(
            "A3 " + ("missing" if a3 is None else f"{a3.status}: {a3.evidence}")
            + " (Proposition 1' is proved along (14), which needs s_E(f_e) = f_e on W)"
        )  # fmt: skip
    kinds = {t: g.saturation[t] for t in ("F", "P", "E")}
    other = {t: k for t, k in kinds.items() if k not in ("sigma_s", "sigma_h")}
    if other:
        out.append(
            f"the storage U is built in closed form for sigma_s and sigma_h only, not {other}"
        )
    if env.damping:
        out.append(f"the environment has damping {env.damping:g} N s/m; the statement assumes none")
    if not cert.sound:
        out.append("constants only sampled (--sampled-only): nothing can be certified")
    return out


def end_to_end_entry(scenario, cert, given: dict | None = None) -> dict:
    """The end-to-end statement 1' (spring) or 1'' (wall frame), evaluated or re-verified."""
    from fpc_verify.paper.end_to_end import evaluate

    sid = "1'" if scenario.environment.kind == "spring" else "1''"
    frame = "spring" if sid == "1'" else "wall"
    pre = hypotheses(scenario, cert)
    if any("closed form" in p for p in pre):
        return entry(sid, NOT_CERTIFIED, NOT_REFUTED, TITLES[sid], pre, [], ASSUMPTIONS[sid])
    w = cert.condition("W")
    det_J = (w.status, w.evidence) if w is not None else (NOT_REFUTED, "W not evaluated")
    if given is None:
        r = evaluate(scenario, frame, sound_u_M(cert), det_J=det_J)
    else:
        wit = given.get("witness") if isinstance(given, dict) else None
        r = evaluate(scenario, frame, sound_u_M(cert), det_J=det_J, witness=wit, search=False)
    ok = r.status == CITED and not pre
    numbers = {"V0_upper": r.V0_upper, "lhs_41": r.lhs_41, "u_M_lower": r.u_M_lower}
    if r.level:
        numbers["l_star"] = [r.level["lower"], r.level["upper"]]
    for name, vals in (("x_star", r.x_star), ("q_star", r.q_star)):
        for j, v in enumerate(vals or ()):
            numbers[f"{name}{j + 1}"] = list(v)
    ws = ", ".join(
        f"{s.name} in [{_deg(a)}, {_deg(b)}] deg"
        for s, (a, b) in zip(scenario.robot.q, scenario.workspace, strict=True)
    )
    if ok:
        x = ", ".join(f"{0.5 * (a + b):.6g}" for a, b in r.x_star)
        qs = ", ".join(_deg(0.5 * (a + b)) for a, b in r.q_star)
        text = (
            f"Proposition {sid}: from q(0) at rest: stays in W = {{{ws}}}, no actuator saturates, "
            f"converges to x* = ({x}) m (q* = ({qs}) deg is a preimage of x* in W, unique in its "
            "Krawczyk box)"
        )
        reasons = []
    else:
        text = f"Proposition {sid} does NOT certify these gains end to end from q(0)"
        level_fails = r.checks.get("V(0) < l*(W)", PROVED) != PROVED and r.level is not None
        reasons = pre + [e for k, e in _failed(r) if not (level_fails and k.startswith("V(0)"))]
        if level_fails:
            reasons += _level_reasons(r)
    ent = entry(
        sid,
        CERTIFIED if ok else NOT_CERTIFIED,
        CITED if ok else NOT_REFUTED,
        text,
        reasons,
        [*r.evidence, f"cited: {r.cites}"] if ok else list(r.evidence),
        ASSUMPTIONS[sid],
        numbers,
    )
    ent["checks"] = dict(r.checks)
    ent["level"] = r.level
    ent["witness"] = r.witness
    ent["obstructions"] = list(r.obstructions)
    return ent


_CHECK_OF = {"(41)": "(41)", "det J": "det J != 0 on W", "q*": "q* in W", "V(0)": "V(0) < l*(W)"}


def _failed(r) -> list[tuple[str, str]]:
    """(check, evidence) of every check that is not proved."""
    out = []
    for k, st in r.checks.items():
        if st == PROVED:
            continue
        ev = next((e for e in r.evidence if any(e.startswith(p) for p in _prefixes(k))), k)
        out.append((k, f"{k} {st}: {ev}"))
    return out


def _prefixes(check: str) -> tuple[str, ...]:
    return tuple(p for p, c in _CHECK_OF.items() if check.startswith(c)) or (check,)


def _level_reasons(r) -> list[str]:
    """Why the level-set argument fails: where l* is attained, and the obstructions found."""
    lv = r.level
    where = ", ".join(_deg(v) for v in lv["where_rad"])
    out = [
        f"the sublevel set {{V < V(0)}} reaches the boundary of W: V(0) <= {r.V0_upper:.6g} but "
        f"l*(W) <= {lv['upper']:.6g} (>= {lv['lower']:.6g}), attained near q = ({where}) deg on "
        f"the face {lv['face']}"
    ]
    obs = r.obstructions
    out.append(
        f"{SEARCH_PREFIX} search (untrusted, critical points of U(z(q)) in W other than q*): "
        + (
            f"{len(obs)} found with storage below V(0)"
            if obs
            else "none found below V(0): the box W, not another equilibrium, limits the argument"
        )
    )
    for o in obs:
        q = ", ".join(_deg(v) for v in o["q_rad"])
        s = o["storage"]
        out.append(
            f"{SEARCH_PREFIX}: {o['kind']} equilibrium at q = ({q}) deg, det J = {o['det_J']:.3g}, "
            f"U - U* in [{s['lower']:.6g}, {s['upper']:.6g}] < V(0): it lies in the sublevel "
            "set, so no level below V(0) isolates q*"
        )
    return out


# ------------------------------------------------------------------------- world frame on a plane


def curl_at_equilibrium(scenario):
    """The asymmetric part of DS at the linear-zone contact equilibrium of the world-frame loop.

    S(x) = s_F(K_F (K_e (x - p) - f_d)) + s_P(K_P (x - x_d)) in contact (K_e = k n n^T); at a
    point where every argument is inside its linear zone DS = K_F K_e + K_P, whose asymmetric
    part is DS_ij - DS_ji = k n_i n_j (k_Fi - k_Fj). Returns (curl enclosure dict {(i, j): arb},
    x*, the conditions that fail (contact, linear zones)).
    """
    from flint import arb, arb_mat

    from fpc_verify.kernel.arb import ball

    g, env, m = scenario.gains, scenario.environment, scenario.m
    n = [ball(v) for v in env.normal]
    p = [ball(v) for v in env.point]
    k = ball(env.stiffness)
    kF, kP = [ball(v) for v in g.K_F], [ball(v) for v in g.K_P]
    fd = [ball(v) for v in scenario.targets.f_d_eq1]
    xd = [ball(v) for v in scenario.targets.x_d]
    Ke = [[k * n[i] * n[j] for j in range(m)] for i in range(m)]
    A = arb_mat([[kF[i] * Ke[i][j] + (kP[i] if i == j else 0) for j in range(m)] for i in range(m)])
    Kp = [sum((Ke[i][j] * p[j] for j in range(m)), arb(0)) for i in range(m)]
    rhs = arb_mat([[kF[i] * (Kp[i] + fd[i]) + kP[i] * xd[i]] for i in range(m)])
    X = A.solve(rhs)
    x = [X[i, 0] for i in range(m)]
    f = [sum((Ke[i][j] * (x[j] - p[j]) for j in range(m)), arb(0)) for i in range(m)]
    fails = []
    if not -sum(((x[j] - p[j]) * n[j] for j in range(m)), arb(0)) > 0:
        fails.append("the linear-zone equilibrium is not certainly in contact")
    sat = g.saturation
    for j in range(m):
        for name, arg, L, M in (
            ("F", kF[j] * (f[j] - fd[j]), g.L_F[j], g.M_F[j]),
            ("P", kP[j] * (x[j] - xd[j]), g.L_P[j], g.M_P[j]),
        ):
            zone = ball(L if sat[name] == "sigma_s" else M)
            if not abs(arg) < zone:
                fails.append(f"s_{name}{j + 1} is not certainly in its linear zone at x*")
    # DS_ji - DS_ij for i < j; for m = 2 the curl dS_2/dx_1 - dS_1/dx_2
    curl = {(i, j): k * n[i] * n[j] * (kF[j] - kF[i]) for i in range(m) for j in range(i + 1, m)}
    return curl, x, fails


def not_covered_entry(scenario) -> dict:
    """World-frame gains on a plane: 1'/1'' do not cover them; the curl of S says why."""
    from fpc_verify.kernel.arb import hi_float, lo_float

    curl, x, fails = curl_at_equilibrium(scenario)
    numbers, texts, nonzero = {}, [], False
    for (i, j), c in curl.items():
        lo, hi = lo_float(c), hi_float(c)
        a, b = j + 1, i + 1
        name = "curl_S" if scenario.m == 2 else f"asym_DS_{a}{b}"
        numbers[name] = [lo, hi]
        nonzero = nonzero or c > 0 or c < 0
        what = "curl S = dS_2/dx_1 - dS_1/dx_2" if scenario.m == 2 else f"DS_{a}{b} - DS_{b}{a}"
        texts.append(f"{what} = k n_{b} n_{a} (k_F{a} - k_F{b}) in [{lo:.6g}, {hi:.6g}] N/m")
    xs = ", ".join(f"{0.5 * (lo_float(v) + hi_float(v)):.6g}" for v in x)
    where = f"at the contact equilibrium x* = ({xs}) m (ball arithmetic)"
    if fails:
        where += " of the linear zones; " + "; ".join(fails) + ", so the value there is not claimed"
    reasons = [
        "the controller runs in world axes (controller.frame = \"world\"); Propositions 1' and 1'' "
        "need a gradient stiffness field: the wall frame, or a spring"
    ]
    if nonzero and not fails:
        reasons.append(
            "the stiffness field S is not a gradient: " + "; ".join(texts) + f" {where} is "
            "nonzero (proved), so no storage U of Propositions 1'/1'' exists for these gains"
        )
    else:
        reasons.append(
            "curl of S: " + "; ".join(texts) + f" {where}"
            + ("" if nonzero else " (zero: K_F is isotropic; the same gains in the wall frame, "
               "--set controller.frame=\"wall\", may be covered by 1'')")
        )  # fmt: skip
    return entry(
        "1''",
        NOT_COVERED,
        NOT_REFUTED,
        "Propositions 1' and 1'' do not cover world-frame gains on a plane",
        reasons,
        numbers=numbers,
    )


def local_entry(scenario, cert, given: dict | None = None) -> dict | None:
    """The ``local`` helper's entry; never a fake result: ``error`` when it is not available.

    In given mode (recheck) nothing is searched: the stored entry's witnesses (x*, the q* box,
    the Jacobian enclosure, P or the unstable eigenvalue) are re-verified by
    :func:`fpc_verify.paper.local_stability.recheck_local`; the stored entry is kept only if they
    hold and its verdict is the one its status allows (``certified`` only with ``cited``).
    """
    try:
        from fpc_verify.paper.local_stability import local_statement, recheck_local
    except ImportError as exc:
        if given is not None:
            return None
        return entry("local", NOT_CERTIFIED, ERROR, TITLES["local"], [f"not available: {exc}"])
    try:
        if given is not None:
            if not given:
                return None
            ok, why = recheck_local(scenario, given)
            if not ok:
                return entry("local", NOT_CERTIFIED, NOT_REFUTED, TITLES["local"], [why])
            if given.get("verdict") == CERTIFIED and given.get("status") != CITED:
                return {**given, "verdict": NOT_CERTIFIED}
            return given
        return local_statement(scenario, cert)
    except InputError:
        raise
    except Exception as exc:  # the check itself failed: reported as such, never as a result
        msg = f"{type(exc).__name__}: {exc}"[:300]
        return entry("local", NOT_CERTIFIED, ERROR, TITLES["local"], [f"local_statement: {msg}"])


# ------------------------------------------------------------------------- all of them


def evaluate_statements(scenario, cert, given: list | None = None) -> list[dict]:
    """Every statement for ``scenario`` beside the certificate ``cert`` (see the module doc).

    ``given``: a saved certificate's ``statements`` (recheck): witnesses re-verified, nothing
    searched. Entries that cannot be recomputed without a search are then left out.
    """
    stored = {s.get("id"): s for s in (given or []) if isinstance(s, dict)}
    gv = (lambda sid: stored.get(sid, {})) if given is not None else (lambda sid: None)  # noqa: E731
    out = [paper_entry(cert)]
    env = scenario.environment
    if env.kind == "spring" or getattr(scenario, "frame", "world") == "wall":
        sid = "1'" if env.kind == "spring" else "1''"
        try:
            out.append(end_to_end_entry(scenario, cert, gv(sid)))
        except InputError:
            raise
        except Exception as exc:  # the check failed: an error, never a verdict
            msg = f"{type(exc).__name__}: {exc}"[:300]
            out.append(entry(sid, NOT_CERTIFIED, ERROR, TITLES[sid], [f"evaluation failed: {msg}"]))
    else:
        out.append(not_covered_entry(scenario))
        loc = local_entry(scenario, cert, gv("local"))
        if loc is not None:
            out.append(loc)
    return out


def overall_verdict(cert, statements: list[dict]) -> str:
    """Proposition 1's overall verdict (as before), or ``certified`` by an end-to-end statement."""
    if cert.verdict == CERTIFIED:
        return CERTIFIED
    if cert.sound and any(s["id"] in END_TO_END and s["verdict"] == CERTIFIED for s in statements):
        return CERTIFIED
    return cert.verdict


def attach_statements(cert, scenario, given: list | None = None) -> list[str]:
    """Set ``cert.statements`` and the overall verdict; returns notes for recheck's report."""
    cert.statements = evaluate_statements(scenario, cert, given)
    cert.verdict = overall_verdict(cert, cert.statements)
    notes = []
    if given is not None:
        notes.append(
            "statements recomputed in given mode (q* by Krawczyk on the stored box, l*(W) by "
            "the deterministic branch and bound); obstructions are search output, not compared"
        )
        ids = {s.get("id") for s in cert.statements}
        if any(isinstance(s, dict) and s.get("id") not in ids for s in given):
            notes.append("statements[local]: not re-verified here (needs its own witness check)")
    return notes


def comparable(statements, skip_local: bool = False) -> list | None:
    """The statements without search output (obstructions); with ``skip_local``, without the
    ``local`` entry (when recheck cannot re-verify it: it is left out, and recheck says so)."""
    if not isinstance(statements, list):
        return statements
    out = []
    for s in statements:
        if not isinstance(s, dict):
            out.append(s)
            continue
        if skip_local and s.get("id") == "local":
            continue
        c = {k: v for k, v in s.items() if k != "obstructions"}
        if isinstance(c.get("reasons"), list):
            c["reasons"] = [
                r for r in c["reasons"] if not (isinstance(r, str) and r.startswith(SEARCH_PREFIX))
            ]
        out.append(c)
    return out
