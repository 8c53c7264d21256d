"""The closed-loop equilibrium (17) for the spring (4), located rigorously in task and joint space.

With (4), f_bar = K_e (x - x_e) - f_d is a function of x, so (16)-(17) is, per task coordinate,

    phi_j(xi) = sigma_Fj(k_Fj (k_ej (xi - x_ej) - f_dj)) + sigma_Pj(k_Pj (xi - x_dj)) = 0.

phi_j is continuous, nondecreasing, and tends to -+(M_Fj + M_Pj): a root always exists, and it is
unique when sigma_Fj or sigma_Pj is strictly increasing. The paper's formula
f_bar* = sigma_F^-1(-sigma_P(k_P x_bar*))/k_F needs -sigma_P(.) inside the range of sigma_F; at the
root that holds automatically (the two terms cancel). The inverse can fail to exist only if
f_bar were independent of x_bar (no contact: f_e = 0), where sigma_Pj must reach
|sigma_Fj(k_Fj f_dj)| < M_Pj.

Search here, proof in the kernel: :func:`numeric` is the one solver of (17) (floats; also the
simulator's view, :func:`fpc_verify.sim.metrics.equilibrium`); :func:`locate` brackets its root,
finds q* by Newton, and hands both to :func:`fpc_verify.kernel.krawczyk.verify` (a sign change
of phi_j in ball arithmetic, then the Krawczyk test in a small box Q, then Q inside W).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp
from flint import arb

from fpc_verify.kernel.arb import interval
from fpc_verify.kernel.krawczyk import (  # noqa: F401 (re-exported: the verified result)
    Equilibrium,
    ball_phi,
    krawczyk,
    outside_workspace,
    recheck,
    saturation_pair,
    verify,
)
from fpc_verify.paper.env_range import BoxKinematics, WorkspaceImage


def phi_functions(scenario, j: int):
    """(float phi_j, ball phi_j, strictly increasing?) for task coordinate j."""
    g, env, tg = scenario.gains, scenario.environment, scenario.targets
    sF, sP = saturation_pair(g, j)
    kF, kP, ke = g.K_F[j], g.K_P[j], env.K_e[j]
    xe, xd, fd = env.x_e[j], tg.x_d[j], tg.f_d_eq1[j]

    def f(xi: float) -> float:
        return float(sF(kF * (ke * (xi - xe) - fd)) + sP(kP * (xi - xd)))

    fb, strict = ball_phi(scenario, j)
    return f, fb, strict


@dataclass(frozen=True)
class NumericEquilibrium:
    """The float solution of (17): x*, the environment force there, contact or not, a note."""

    x: tuple[float, ...]
    f_e: tuple[float, ...]
    in_contact: bool
    note: str


def _gain_rows(scenario, gains: dict | None) -> dict[str, list[float]]:
    g = scenario.gains
    if gains is not None:
        return {k: [float(v) for v in vals] for k, vals in gains.items()}
    out = {}
    for t in "PFE":
        M = [float(v) for v in getattr(g, f"M_{t}")]
        L = getattr(g, f"L_{t}")
        out[f"M_{t}"], out[f"L_{t}"] = M, M if L is None else [float(v) for v in L]
    out["K_P"], out["K_F"] = [float(v) for v in g.K_P], [float(v) for v in g.K_F]
    return out


def _bisect(f, lo: float, hi: float) -> float:
    """A root of a nondecreasing ``f`` with f(lo) < 0 <= f(hi), to the last float bits."""
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


def numeric(scenario, gains: dict | None = None) -> NumericEquilibrium | None:
    """THE solver of (17), s_F(K_F f_bar*) = -s_P(K_P x_bar*), with f_e = f_e(x*) (floats).

    ``gains`` (rows ``K_P, K_F, M_P, L_P, M_F, L_F``, e.g. one gain set of a batch) replaces the
    scenario's. Spring (4)/(5): m scalar nondecreasing equations phi_j(x_j) = 0, each bracketed
    and bisected. Plane: f_e = -k d n with depth d = -n.(x - p) >= 0; x*(d) follows
    componentwise, and d solves the increasing d + n.(x*(d) - p) = 0. ``None`` when s_P cannot
    balance s_F (|s_F| reaches M_P). :func:`locate` proves the spring's root in ball arithmetic.
    """
    from fpc_verify.model.saturation_forms import scalar_sigma, sigma_inverse

    g = _gain_rows(scenario, gains)
    kind = scenario.gains.saturation
    sat = {t: scalar_sigma(kind[t]) for t in "PF"}  # floats in a loop: numpy's call costs 40 us
    f_d, x_d = list(scenario.targets.f_d_eq1), list(scenario.targets.x_d)
    env, m = scenario.environment, len(x_d)
    bound = [math.inf] * m if env.force_bound is None else list(env.force_bound)

    def sF(j, z):
        return float(sat["F"](g["K_F"][j] * z, g["L_F"][j], g["M_F"][j]))

    def sP(j, z):
        return float(sat["P"](g["K_P"][j] * z, g["L_P"][j], g["M_P"][j]))

    if env.kind == "spring":
        x, fe = [], []
        for j in range(m):

            def phi(xj, j=j):
                f = min(max(env.K_e[j] * (xj - env.x_e[j]), -bound[j]), bound[j])
                return sF(j, f - f_d[j]) + sP(j, xj - x_d[j])

            w = 1.0 + abs(x_d[j]) + abs(env.x_e[j])
            while (phi(x_d[j] - w) >= 0 or phi(x_d[j] + w) <= 0) and w < 1e6:
                w *= 2
            if phi(x_d[j] - w) >= 0 or phi(x_d[j] + w) <= 0:
                return None
            x.append(_bisect(phi, x_d[j] - w, x_d[j] + w))
            fe.append(min(max(env.K_e[j] * (x[j] - env.x_e[j]), -bound[j]), bound[j]))
        return NumericEquilibrium(
            tuple(x), tuple(fe), True, "spring (4): equilibrium (17) solved componentwise"
        )
    n, p, k = list(env.normal), list(env.point), env.stiffness

    def x_of(fe):
        out = []
        for j in range(m):
            y = -sF(j, fe[j] - f_d[j])
            z = sigma_inverse(kind["P"], y, g["L_P"][j], g["M_P"][j])
            out.append(x_d[j] + z / g["K_P"][j] if z is not None else math.copysign(math.inf, y))
        return out

    def force(d):
        lam = min([k * d] + [bound[j] / abs(n[j]) for j in range(m) if n[j] != 0])
        return [-lam * v for v in n]

    def gap(d):  # d + n.(x*(d) - p): increasing in d (nan if x* is infinite both ways)
        x = x_of(force(d))
        return d + sum(n[j] * (x[j] - p[j]) for j in range(m) if n[j] != 0)

    x0 = x_of([0.0] * m)
    outside = sum(n[j] * (x0[j] - p[j]) for j in range(m))
    if all(map(math.isfinite, x0)) and outside >= 0:
        note = "free-space equilibrium: (17) with f_e = 0 lies outside the plane"
        return NumericEquilibrium(tuple(x0), (0.0,) * m, False, note)
    lo, hi = 0.0, 1e-6
    while not gap(hi) > 0:
        if math.isnan(gap(hi)) or hi > 1e3:
            return None
        lo, hi = hi, 2 * hi
    for _ in range(200):  # bisection: gap may be infinite at the ends of the bracket
        mid = 0.5 * (lo + hi)
        v = gap(mid)
        if math.isnan(v):
            return None
        lo, hi = (mid, hi) if v < 0 else (lo, mid)
        if hi - lo <= 1e-15 * max(hi, 1e-300):
            break
    d = 0.5 * (lo + hi)
    fe = force(d)
    x = x_of(fe)
    if not all(map(math.isfinite, x)):
        return None
    note = f"in contact: depth {d:.6g} m, normal force {k * d:.6g} N"
    return NumericEquilibrium(tuple(x), tuple(fe), True, note)


def task_bracket(scenario) -> tuple[list[float], list[float]]:
    """Brackets [a_j, b_j] of each root of phi_j around :func:`numeric`'s x* (checked in balls)."""
    sol = numeric(scenario)
    lo_out, hi_out = [], []
    for j in range(scenario.m):
        _, fb, _ = phi_functions(scenario, j)
        xj = sol.x[j] if sol is not None else 0.0
        delta = 1e-12 * (1.0 + abs(xj))
        a, b = xj - delta, xj + delta
        while not (fb(arb(a)) < 0 and fb(arb(b)) > 0) and delta < 1.0:
            delta *= 10
            a, b = xj - delta, xj + delta
        lo_out.append(a)
        hi_out.append(b)
    return lo_out, hi_out


class _FloatKinematics:
    """x(q), J(q) in floats: only to find a Newton start, never part of a proof."""

    def __init__(self, robot):
        sub = robot.substituted()
        q = list(robot.q)
        self._x = sp.lambdify(q, list(sub.x), "numpy")
        self._J = sp.lambdify(q, sub.x.jacobian(q).tolist(), "numpy")

    def x(self, q):
        return np.array(self._x(*q), dtype=float)

    def J(self, q):
        return np.array(self._J(*q), dtype=float)


def _newton(kin_num, x_star: np.ndarray, q0: np.ndarray) -> np.ndarray | None:
    q = q0.copy()
    for _ in range(60):
        r = kin_num.x(q) - x_star
        if np.linalg.norm(r) < 1e-15:
            break
        try:
            q = q - np.linalg.solve(kin_num.J(q), r)
        except np.linalg.LinAlgError:
            return None
    return q if np.linalg.norm(kin_num.x(q) - x_star) < 1e-11 else None


def locate(scenario, image: WorkspaceImage | None = None) -> Equilibrium:
    """Find (search) and prove (verify) the equilibrium (17) and its place in W."""
    W = scenario.workspace
    a, b = task_bracket(scenario)
    xs = np.array([0.5 * (u + v) for u, v in zip(a, b, strict=True)])
    kin = image.kin if image is not None else BoxKinematics(scenario.robot)
    num = _FloatKinematics(scenario.robot)
    lo, hi = np.array([w[0] for w in W]), np.array([w[1] for w in W])
    rng = np.random.default_rng(0)
    starts = [0.5 * (lo + hi), np.array(scenario.q0)]
    starts += [lo + (hi - lo) * rng.random(len(W)) for _ in range(20)]
    found = None
    for s in starts:
        q = _newton(num, xs, s)
        if q is not None and np.all(q > lo) and np.all(q < hi):
            found = [float(v) for v in q]
            break
    if found is None:
        X = [interval(u, v) for u, v in zip(a, b, strict=True)]
        if image is not None and not image.may_contain(X):
            return outside_workspace(a, b)
        return verify(scenario, kin, a, b, None, None)
    res = None
    for r in (1e-9, 1e-8, 1e-7, 1e-6, 1e-5):
        res = verify(scenario, kin, a, b, found, r)
        if res.q_lower is not None:
            return res
    return res
