"""The statement's sentences for a Proposition 1 or (41) that is not certified.

Imported by :func:`fpc_verify.paper.statement.statement` only for such a certificate, and by
:func:`fpc_verify.paper.conditions.conditions_for` for the hints of a failed (25) or (41).
"""

from __future__ import annotations

from dataclasses import replace


def _numbers(c) -> str:
    if c.lhs is None or c.rhs is None:
        return c.status
    rel = ">" if c.holds else ("<=" if c.status == "refuted" else "vs")
    return f"{c.lhs:.4g} {rel} {c.rhs:.4g}"


K25P = "(25')"
TEXT = {
    "(25)": "(25) beta_d > kappa/f_m",
    "(25')": "(25') beta_d > kappa/(4 f_m)",
    "A3": "A3 sup|f_e| <= L_E",
    "(17)": "(17) equilibrium inside W",
}


def prop1_failed(cert, by: dict, ws: str, envtxt: str, env) -> str:
    """Why Proposition 1 does not cover (``not applicable``) or certify these gains."""
    if cert.prop1 == "not applicable":
        why = []
        if "A2" in by and by["A2"].status == "refuted":
            why.append(
                "Assumption 2 fails (it needs the spring (4) with K_e diagonal positive "
                "definite; "
                + (
                    "a plane's stiffness k n n^T is rank one)"
                    if env.kind == "plane"
                    else "K_e is not)"
                )
            )
        if "A1" in by and by["A1"].status == "refuted":
            why.append("Assumption 1 fails (T_i <= B_gi)")
        extra = ""
        c25 = by.get("(25)")
        if c25 is not None and not c25.holds:
            extra = (
                f" Even with a spring (4), these gains would not pass (25): beta_d = "
                f"{c25.lhs:.4g} vs kappa/f_m = {c25.rhs:.4g}"
                + (
                    f" (nor (25'): kappa/(4 f_m) = {by[K25P].rhs:.4g})"
                    if "(25')" in by and not by["(25')"].holds
                    else ""
                )
                + "."
            )
        return (
            f"Proposition 1 does NOT cover these gains: it is not applicable to this "
            f"scenario ({envtxt}): " + "; ".join(why) + "." + extra
        )
    failing = [
        c.id
        for c in cert.conditions
        if c.result in ("prop1", "both")
        and not c.holds
        and c.id not in ("(25)", "(18)", "(25')", "(18')")
    ]
    if not any(by.get(k) and by[k].holds for k in ("(18)", "(18')")):
        failing.append("(25)/(18) and (25')/(18')")
    detail = [
        f"{TEXT.get(k, k)}: {_numbers(by[k])}"
        for k in ("(25)", "(25')", "(17)", "A3")
        if k in by and not by[k].holds
    ]
    return (
        f"Proposition 1 is NOT CERTIFIED on W = {{{ws}}}: not proved: "
        + ", ".join(failing)
        + "."
        + (" " + "; ".join(detail) + "." if detail else "")
    )


def sec4_failed(by: dict, s: str) -> str:
    """(41) not proved: the sentence, with both sides when they are known."""
    c41 = by.get("(41)")
    num = ""
    if c41 is not None and c41.lhs is not None and c41.rhs is not None:
        num = (
            f" (LHS of (41) = {c41.rhs:.4g} N {'>=' if c41.status == 'refuted' else 'vs'}"
            f" u_M = {c41.lhs:.4g} N)"
        )
    return (
        f"Section 4, (41): {s.upper()} on W: the sufficient torque bound (41) is "
        f"not proved{num}, so unsaturated torques are not guaranteed by it."
    )


def hint_25(c25, A, beta_d: float, f_m: float, kappa: float):
    """(25) that fails, with the b_j or k_Dj that would make it hold (attained ends)."""
    hint_b = [a * f_m / kappa for a in A]
    ev = (
        f"; it would hold with b_j < a_j f_m / kappa ~ "
        f"{[round(h, 4) for h in hint_b]} or k_Dj < beta_d f_m ~ "
        f"{beta_d * f_m:.4g}"
    )
    return replace(c25, evidence=c25.evidence + ev)


def hint_41(c41, u_M: float, lhs: float):
    """(41) that fails, with the factor every M would need (attained ends)."""
    ev = f"; it would hold with every M scaled by c < u_M / lhs ~ {u_M / lhs:.4g}"
    return replace(c41, evidence=c41.evidence + ev)
