"""World-frame gains on a plane: why 1'/1'' do not cover them (the curl of S), and the local entry.

Imported by :func:`fpc_verify.paper.statements.evaluate_statements` only for such scenarios.
"""

from __future__ import annotations

from fpc_verify.errors import InputError
from fpc_verify.kernel.status import CITED, ERROR, NOT_REFUTED
from fpc_verify.paper.statements import CERTIFIED, NOT_CERTIFIED, NOT_COVERED, TITLES, entry


def world_entries(scenario, cert, given: dict | None = None) -> list[dict]:
    """The ``1''`` entry (not covered, with the curl of S) and, when available, ``local``."""
    out = [not_covered_entry(scenario)]
    loc = local_entry(scenario, cert, given)
    return out + ([] if loc is None else [loc])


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
