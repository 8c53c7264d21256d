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

from fpc_verify.errors import InputError
from fpc_verify.kernel.status import CITED, ERROR, NOT_REFUTED, PROVED
from fpc_verify.paper.statement import _deg, workspace_text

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
    other = {t: g.saturation[t] for t in "FPE" if g.saturation[t] not in ("sigma_s", "sigma_h")}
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
    from fpc_verify.paper.end_to_end import LASALLE, evaluate

    sid = "1'" if scenario.environment.kind == "spring" else "1''"
    frame = "spring" if sid == "1'" else "wall"
    pre = hypotheses(scenario, cert)
    if any("closed form" in p for p in pre):
        return entry(sid, NOT_CERTIFIED, NOT_REFUTED, TITLES[sid], pre, [], ASSUMPTIONS[sid])
    w = cert.condition("W")
    det_J = (w.status, w.evidence) if w is not None else (NOT_REFUTED, "W not evaluated")
    if given is None:  # certify: the searches (Newton for q*, obstructions)
        from fpc_verify.paper.end_to_end_search import Search

        r = evaluate(scenario, frame, sound_u_M(cert), det_J, search=Search())
    else:  # recheck: the stored witness re-verified, nothing searched
        r = evaluate(scenario, frame, sound_u_M(cert), det_J, given.get("witness"))
    ok = r.status == CITED and not pre
    numbers = {"V0_upper": r.V0_upper, "lhs_41": r.lhs_41, "u_M_lower": r.u_M_lower}
    if r.level:
        numbers["l_star"] = [r.level["lower"], r.level["upper"]]
    for name, vals in (("x_star", r.x_star), ("q_star", r.q_star)):
        for j, v in enumerate(vals or ()):
            numbers[f"{name}{j + 1}"] = list(v)
    ws = workspace_text(cert)
    if ok:
        x = ", ".join(f"{0.5 * (a + b):.6g}" for a, b in r.x_star)
        qs = ", ".join(_deg(0.5 * (a + b)) for a, b in r.q_star)
        text = (
            f"Proposition {sid}: from q(0) at rest: stays in W = {{{ws}}}, no actuator saturates, "
            f"converges to x* = ({x}) m (q* = ({qs}) deg is a preimage of x* in W, unique in its "
            "Krawczyk box)"
        )
        verdict, status, reasons = CERTIFIED, CITED, []
        evidence = [*r.evidence, f"cited: {LASALLE}"]
    else:  # the wording of a failure (lazily: only a statement that fails needs it)
        from fpc_verify.paper.statements_reasons import failed

        text, verdict, status, reasons, evidence = failed(sid, r, pre)
    ent = entry(sid, verdict, status, text, reasons, evidence, ASSUMPTIONS[sid], numbers)
    ent["checks"] = dict(r.checks)
    ent["level"] = r.level
    ent["witness"] = r.witness
    ent["obstructions"] = list(r.obstructions)
    return ent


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
    else:  # world-frame gains on a plane (lazily: only such certificates need it)
        from fpc_verify.paper.statements_world import world_entries

        out += world_entries(scenario, cert, gv("local"))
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


def comparable(statements: list, skip_local: bool = False) -> list:
    """The statements without search output (obstructions); with ``skip_local``, without the
    ``local`` entry (when recheck cannot re-verify it: it is left out, and recheck says so).
    A stored list has passed the schema: entries are objects with an ``id`` and string
    ``reasons``."""
    return [
        {k: v for k, v in s.items() if k != "obstructions"}
        | {"reasons": [r for r in s["reasons"] if not r.startswith(SEARCH_PREFIX)]}
        for s in statements
        if not (skip_local and s["id"] == "local")
    ]
