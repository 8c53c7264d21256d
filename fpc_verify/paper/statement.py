"""Plain-language statement of exactly what a certificate certifies (which result, where, under
which assumptions). Data, not formatting: a list of sentences the views print."""

from __future__ import annotations

import math


def _deg(v: float) -> str:
    return f"{math.degrees(v):.4g}"


def workspace_text(cert) -> str:
    pairs = zip(cert.joints, cert.workspace, strict=True)
    return ", ".join(f"{j} in [{_deg(a)}, {_deg(b)}] deg" for j, (a, b) in pairs)


def statement(cert, scenario) -> list[str]:
    """What is (and is not) certified, citing equation numbers."""
    by = {c.id: c for c in cert.conditions}
    ws = workspace_text(cert)
    env = scenario.environment
    if env.kind == "spring":
        envtxt = f"the spring (4) with K_e = diag{list(env.K_e)} N/m, x_e = {list(env.x_e)} m"
    else:  # only a plane needs its wording
        from fpc_verify.paper.plane import SEC4_TEXT, environment_text

        envtxt = environment_text(env)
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
    else:  # the wording of a failure (lazily: a certified recheck does not need it)
        from fpc_verify.paper.statement_failed import prop1_failed

        out.append(prop1_failed(cert, by, ws, envtxt, env))
    s = cert.sec4
    if s == "certified":
        out.append(
            "Section 4, (41): CERTIFIED on W: |u_i| = |J_i^T u_FPD + g_i| < T_i for every "
            "joint, so the actuators never saturate (2), whatever the state, as long as q "
            "is in W (force term bounded by M_E)."
        )
    else:
        from fpc_verify.paper.statement_failed import sec4_failed

        out.append(sec4_failed(by, s))
    out.append(
        "Assumed, not checked: the robot file's model is exact; control in continuous time "
        "(no sampling, quantisation or noise); trajectories stay in W (this is a regional "
        "certificate, not an estimate of the region of attraction)."
    )
    if env.kind == "plane" and s == "certified":
        out.append(SEC4_TEXT)
    return out
