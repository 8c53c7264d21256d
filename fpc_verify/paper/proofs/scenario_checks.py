"""The proof's assumptions tested against one scenario: environment, sign convention, equilibrium.

Each :class:`~fpc_verify.paper.proof.AssumptionCheck` names the assumption (and the steps that
need it),
says whether it holds for the scenario, and why. ``required`` marks what the corrected conclusion
(P1.finalc, S4.final) needs; the rest is information (e.g. the paper's V (27) is centred at the
equilibrium only if f_bar* = x_bar* = 0).


For a spring (4) the equilibrium (17) is located rigorously by
:func:`fpc_verify.paper.equilibrium.locate`
(ball arithmetic, Krawczyk); for the unilateral plane it is a numeric root (floats: evidence, not
proof), and the text says so.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from fpc_verify.model.saturation import make_saturation
from fpc_verify.paper.proof import AssumptionCheck


def _sat(g, term: str, j: int):
    L = getattr(g, f"L_{term}")
    return _saturation(g.saturation[term], getattr(g, f"M_{term}")[j], None if L is None else L[j])


@lru_cache(maxsize=256)
def _saturation(kind: str, M, L):
    """One function object per shape: its compiled numpy form is built once, not per call."""
    return make_saturation(kind, M, L)


def _fmt(v) -> str:
    v = np.asarray(v, dtype=float)
    scale = float(np.max(np.abs(v))) if v.size else 0.0
    clean = np.where(np.abs(v) <= 1e-12 * max(scale, 1.0), 0.0, v)  # float noise of eigvalsh, -0.0
    if clean.ndim == 2:
        return "[" + ", ".join(_fmt(row) for row in clean) + "]"
    return "[" + ", ".join(f"{x:.5g}" for x in clean) + "]"


def _force(sc, x: np.ndarray) -> np.ndarray:
    """f_e(x) in the convention of (1): the force the robot exerts on the environment."""
    env = sc.environment
    if env.kind == "spring":
        return np.array(env.K_e) * (x - np.array(env.x_e))
    n, p = np.array(env.normal), np.array(env.point)
    gap = float(n @ (x - p))  # > 0: free space (n points to free space)
    return env.stiffness * min(0.0, gap) * n  # pushing into the wall: along -n


def _phi(sc, x: np.ndarray) -> np.ndarray:
    g, tg = sc.gains, sc.targets
    fb = _force(sc, x) - np.array(tg.f_d_eq1)
    xb = x - np.array(tg.x_d)
    return np.array(
        [
            float(_sat(g, "F", j)(g.K_F[j] * fb[j]) + _sat(g, "P", j)(g.K_P[j] * xb[j]))
            for j in range(sc.m)
        ]
    )


def _root(sc) -> tuple[np.ndarray | None, float]:
    from scipy.optimize import root

    tg, env = sc.targets, sc.environment
    starts = [np.array(tg.x_d)]
    if env.kind == "plane":
        starts.append(np.array(env.point))
    best = (None, math.inf)
    for s in starts:
        r = root(lambda x: _phi(sc, x), s, method="hybr", tol=1e-14)
        res = float(np.max(np.abs(_phi(sc, r.x))))
        if res < best[1]:
            best = (r.x, res)
    return best


def _ik(sc, xs: np.ndarray):
    """q in the workspace with x(q) = x* (numeric least squares; None if none found)."""
    import sympy as sp
    from scipy.optimize import least_squares

    sub = sc.robot.substituted()
    fx = sp.lambdify(list(sc.robot.q), list(sub.x), "numpy")
    lo, hi = np.array([w[0] for w in sc.workspace]), np.array([w[1] for w in sc.workspace])
    for s in (np.array(sc.q0), (lo + hi) / 2):
        s = np.clip(s, lo, hi)
        r = least_squares(
            lambda q: np.array(fx(*q), dtype=float) - xs,
            s,
            bounds=(lo, hi),
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
        )
        if np.max(np.abs(r.fun)) < 1e-9:
            return r.x
    return None


def check_scenario(sc) -> list[AssumptionCheck]:
    """Every assumption check of the proofs for one scenario."""
    name, env, g, tg = sc.source, sc.environment, sc.gains, sc.targets
    out: list[AssumptionCheck] = []

    def add(assumption, holds, evidence, required=True):
        out.append(AssumptionCheck(assumption, name, holds, evidence, required))

    K = np.array(env.stiffness_matrix())
    if env.kind == "plane":
        # k n n^T exactly: rank one, so positive definite only when m = 1; diagonal only when n
        # has a single nonzero component (decided on the structure, not on float eigenvalues)
        pd = sc.m == 1
        diag = sum(1 for v in env.normal if v != 0) <= 1
        k, n = env.stiffness, _fmt(env.normal)
        why = f"k n n^T with k = {k:g} N/m, n = {n}: rank one (eigenvalues 0 and k)"
    else:
        pd, diag = all(k > 0 for k in env.K_e), True
        why = f"diag{_fmt(env.K_e)} N/m"
    add(
        "Assumption 2: K_e diagonal positive definite (P1.11, P1.17c, P1.27c, P1.34c)",
        diag and pd,
        f"{env.kind}: K_e = {_fmt(K)} N/m = {why}"
        + ("" if pd else "; not positive definite")
        + ("" if diag else "; not diagonal"),
    )

    f_d = np.array(tg.f_d_eq1)
    if env.kind == "plane":
        n = np.array(env.normal)
        push = float(n @ f_d)
        tang = float(np.linalg.norm(f_d - push * n))
        printed = np.array(tg.f_d)
        ok = push < 0 and tang <= 1e-9 * max(1.0, np.linalg.norm(f_d))
        note = ""
        if tg.force_convention == "sensor":
            note = (
                f"; the file's f_d = {_fmt(printed)} is the sensor reading (force on the robot), "
                "so the f_e "
                "of (1), (4), (7) is -f_d; read directly as the f_e of (1) it would pull away "
                "from the wall "
                f"(n . f_d = {float(n @ printed):+.4g} N > 0), which a unilateral contact cannot do"
            )
        add(
            "f_d consistent with the sign convention of (1), (4): f_d pushes into the environment "
            "along n",
            bool(ok),
            f"f_d (as f_e of (1)) = {_fmt(f_d)} N, n = {_fmt(n)}: n . f_d = {push:+.4g} N, "
            "tangential "
            f"part {tang:.3g} N{note}",
        )
        x0 = _x_of(sc, np.array(sc.q0))
        gap0 = float(n @ (x0 - np.array(env.point)))
        add(
            "(4) holds at the initial state (the robot starts in contact)",
            gap0 < 0,
            f"x(q0) = {_fmt(x0)} m is {abs(gap0):.4g} m {'inside' if gap0 < 0 else 'outside'} the "
            "wall: "
            + (
                "in free motion f_e = 0, not K_e (x - x_e); (11)-(14) describe the loop only "
                "after contact"
                if gap0 >= 0
                else "in contact"
            ),
            required=False,
        )
    else:
        add(
            "f_d consistent with the sign convention of (1), (4)",
            True,
            f"spring: f_d (as f_e of (1)) = {_fmt(f_d)} N is reached at x = x_e + K_e^-1 f_d",
        )

    kinds = {t: g.saturation[t] for t in "FP"}
    si = {t: kinds[t] == "sigma_s" for t in "FP"}
    add(
        "sigma_F, sigma_P strictly increasing (SI-GSF: (17) inverse, P1.17c uniqueness)",
        si["F"] or si["P"],
        f"F uses {kinds['F']}, P uses {kinds['P']}; sigma_s (45)-(46) is strictly increasing, "
        "sigma_h (44) "
        "is not"
        + ("" if all(si.values()) else "; the paper asks both to be SI-GSFs, uniqueness needs one"),
    )

    kD = max(g.K_D)
    add(
        "(8) with kappa = max_j sigma'_DjM k_Dj (P1.8, P1.35)",
        True,
        f"sigma_D = {g.saturation['D']} has D+sigma <= 1, so (8) holds with kappa = max k_D = "
        f"{kD:g}",
    )

    out.extend(_equilibrium_checks(sc))
    return out


def _x_of(sc, q: np.ndarray) -> np.ndarray:
    import sympy as sp

    sub = sc.robot.substituted()
    return np.array(sp.lambdify(list(sc.robot.q), list(sub.x), "numpy")(*q), dtype=float)


def _equilibrium_checks(sc) -> list[AssumptionCheck]:
    name, env, g, tg = sc.source, sc.environment, sc.gains, sc.targets
    out = []
    add = lambda a, h, e, r=True: out.append(AssumptionCheck(a, name, h, e, r))  # noqa: E731
    rigorous = None
    if env.kind == "spring":
        try:
            from fpc_verify.paper.equilibrium import locate

            rigorous = locate(sc)
        except Exception as exc:  # noqa: BLE001 - another module's failure must not hide these checks
            rigorous = exc
    xs, res = _root(sc)
    if xs is None or res > 1e-8:
        add(
            "the equilibrium (17) exists (P1.17c)",
            None,
            f"no root of s_F + s_P = 0 found (residual {res:.2g})",
        )
        return out
    f_e = _force(sc, xs)
    fb, xb = f_e - np.array(tg.f_d_eq1), xs - np.array(tg.x_d)
    how = "numeric root (floats: evidence, not proof)"
    if rigorous is not None and not isinstance(rigorous, Exception):
        how = f"fpc_verify.paper.equilibrium, {rigorous.status}: {rigorous.evidence[:160]}"
    if env.kind == "plane":
        depth = -float(np.array(env.normal) @ (xs - np.array(env.point)))
        add(
            "the equilibrium (17) is in contact, so (4) holds near it (P1.11, P1.finalc)",
            depth > 0,
            f"x* = {_fmt(xs)} m, penetration {depth:.4g} m ({how})",
        )
    else:
        add("the equilibrium (17) exists (P1.17c)", True, f"x* = {_fmt(xs)} m ({how})")
    add(
        "V (27) is centred at the equilibrium: fbar* = 0 and xbar* = 0 (P1.27e)",
        bool(np.allclose(fb, 0, atol=1e-9) and np.allclose(xb, 0, atol=1e-9)),
        f"fbar* = {_fmt(fb)} N, xbar* = {_fmt(xb)} m: the loop settles at a compromise between "
        "force and "
        "position; the corrected V_c (P1.27c) is centred there",
        False,
    )
    LE, ME = g.L_E, g.M_E
    lin = LE if LE is not None else ME
    ok = bool(np.all(np.abs(f_e) <= np.array(lin)))
    add(
        "s_e linear at the equilibrium, |f_e*_j| <= L_Ej: (4) and (5) agree there (P1.11e, "
        "S4.final)",
        ok,
        f"f_e* = {_fmt(f_e)} N, L_E = {_fmt(lin)} N",
    )
    if rigorous is not None and not isinstance(rigorous, Exception):
        inside = rigorous.status == "proved"
        add(
            "the equilibrium configuration lies in the workspace (constants hold there)",
            inside,
            rigorous.evidence[:240],
        )
    else:
        q = _ik(sc, xs)
        add(
            "the equilibrium configuration lies in the workspace (constants hold there)",
            q is not None,
            (
                f"q* = {_fmt(np.degrees(q))} deg inside the box (numeric inverse kinematics)"
                if q is not None
                else "no q in the workspace box with x(q) = x* (numeric inverse kinematics)"
            ),
        )
    return out
