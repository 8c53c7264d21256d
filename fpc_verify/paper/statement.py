"""Plain-language statement of exactly what a certificate certifies (which result, where, under
which assumptions). Data, not formatting: a list of sentences the views print."""

from __future__ import annotations

import math


def _deg(b: tuple[float, float]) -> str:
    return f"[{math.degrees(b[0]):.4g}, {math.degrees(b[1]):.4g}] deg"


def workspace_text(cert) -> str:
    return ", ".join(f"{j} in {_deg(b)}" for j, b in zip(cert.joints, cert.workspace, strict=True))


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


def statement(cert, scenario) -> list[str]:
    """What is (and is not) certified, citing equation numbers."""
    by = {c.id: c for c in cert.conditions}
    ws = workspace_text(cert)
    env = scenario.environment
    envtxt = (
        f"the spring (4) with K_e = diag{list(env.K_e)} N/m, x_e = {list(env.x_e)} m"
        if env.kind == "spring"
        else f"a plane contact (normal {[round(v, 4) for v in env.normal]}, stiffness "
        f"{env.stiffness:g} N/m)"
    )
    out = []
    route = None
    if by.get("(25)") and by["(25)"].holds and by.get("(18)") and by["(18)"].holds:
        route = "the paper's conditions (18) and (25)"
    elif by.get("(25')") and by["(25')"].holds and by.get("(18')") and by["(18')"].holds:
        route = (
            "the single-matrix form of the bounds (34)-(36) ((25') and an eps proved by "
            "SDP + ball arithmetic), although (25) itself fails"
        )
    p = cert.prop1
    if p == "certified":
        out.append(
            f"Proposition 1 is CERTIFIED via {route}: on the workspace W = {{{ws}}}, "
            f"with {envtxt}, "
            "Vdot <= -w^T Q w < 0 away from the equilibrium (17) at every state with q in W, for "
            "the corrected V (centred at (17), k_c34 in (26)); the equilibrium "
            f"(inside W) is asymptotically stable for trajectories that remain in W."
        )
    elif p == "not applicable":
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
        out.append(
            f"Proposition 1 does NOT cover these gains: it is not applicable to this "
            f"scenario ({envtxt}): " + "; ".join(why) + "." + extra
        )
    else:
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
        out.append(
            f"Proposition 1 is NOT CERTIFIED on W = {{{ws}}}: not proved: "
            + ", ".join(failing)
            + "."
            + (" " + "; ".join(detail) + "." if detail else "")
        )
    s = cert.sec4
    if s == "certified":
        out.append(
            "Section 4, (41): CERTIFIED on W: |u_i| = |J_i^T u_FPD + g_i| < T_i for every "
            "joint, so the actuators never saturate (2), whatever the state, as long as q "
            "is in W (force term bounded by M_E)."
        )
    else:
        c41 = by.get("(41)")
        num = ""
        if c41 is not None and c41.lhs is not None and c41.rhs is not None:
            num = (
                f" (LHS of (41) = {c41.rhs:.4g} N {'>=' if c41.status == 'refuted' else 'vs'}"
                f" u_M = {c41.lhs:.4g} N)"
            )
        out.append(
            f"Section 4, (41): {s.upper()} on W: the sufficient torque bound (41) is "
            f"not proved{num}, so unsaturated torques are not guaranteed by it."
        )
    out.append(
        "Assumed, not checked: the robot file's model is exact; control in continuous time "
        "(no sampling, quantisation or noise); trajectories stay in W (this is a regional "
        "certificate, not an estimate of the region of attraction)."
    )
    if env.kind == "plane" and s == "certified":
        out.append(
            "(41) holds for the plane independently of Proposition 1: the torque bound "
            "does not need Assumption 2."
        )
    return out
