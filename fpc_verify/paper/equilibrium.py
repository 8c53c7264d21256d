"""The closed-loop equilibrium (17) for the spring (4), located rigorously in task and joint space.

With (4), f_bar = K_e (x - x_e) - f_d is a function of x, so (16)-(17) is, per task coordinate,

    phi_j(xi) = sigma_Fj(k_Fj (k_ej (xi - x_ej) - f_dj)) + sigma_Pj(k_Pj (xi - x_dj)) = 0.

phi_j is continuous, nondecreasing, and tends to -+(M_Fj + M_Pj): a root always exists, and it is
unique when sigma_Fj or sigma_Pj is strictly increasing. The paper's formula
f_bar* = sigma_F^-1(-sigma_P(k_P x_bar*))/k_F needs -sigma_P(.) inside the range of sigma_F; at the
root that holds automatically (the two terms cancel). The inverse can fail to exist only if
f_bar were independent of x_bar (no contact: f_e = 0), where sigma_Pj must reach
|sigma_Fj(k_Fj f_dj)| < M_Pj.

The root is enclosed by a float bisection checked in ball arithmetic (a sign change of phi_j);
then q* with x(q*) = x* is found by Newton and proved unique in a small box Q by the Krawczyk
test ``K(Q) = q~ - Y (x(q~) - X*) + (I - Y J(Q)) (Q - q~)`` inside the interior of Q, for every
x* in the enclosure X*. Finally Q must lie inside the workspace W.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp
from flint import arb

from fpc_verify.kernel.arb import ball, gsf_arb, interval
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED
from fpc_verify.model.saturation import make_saturation
from fpc_verify.paper.env_range import BoxKinematics, WorkspaceImage


@dataclass(frozen=True)
class Equilibrium:
    """Result of locating (17): status, x* and q* enclosures, evidence."""

    status: str
    x_lower: tuple[float, ...] | None
    x_upper: tuple[float, ...] | None
    q_lower: tuple[float, ...] | None
    q_upper: tuple[float, ...] | None
    q_star: tuple[float, ...] | None
    unique_x: bool
    margin: float  # rad: distance from Q to the boundary of W (negative: outside)
    radius: float | None  # half-width of the Krawczyk box around q~
    evidence: str

    @classmethod
    def unproved(cls, status, xl, xu, unique, radius, evidence, q_star=None) -> Equilibrium:
        """A result with no proved enclosure of q* (so no margin to the workspace boundary)."""
        q_star = None if q_star is None else tuple(q_star)
        return cls(status, xl, xu, None, None, q_star, unique, -math.inf, radius, evidence)

    def to_dict(self) -> dict:
        out = {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}
        out["margin"] = None if math.isinf(self.margin) else self.margin  # JSON has no inf
        return out


def _terms(gains, j: int):
    sF = make_saturation(
        gains.saturation["F"], gains.M_F[j], None if gains.L_F is None else gains.L_F[j]
    )
    sP = make_saturation(
        gains.saturation["P"], gains.M_P[j], None if gains.L_P is None else gains.L_P[j]
    )
    return sF, sP


def phi_functions(scenario, j: int):
    """(float phi_j, ball phi_j, strictly increasing?) for task coordinate j."""
    g, env, tg = scenario.gains, scenario.environment, scenario.targets
    sF, sP = _terms(g, j)
    kF, kP, ke = g.K_F[j], g.K_P[j], env.K_e[j]
    xe, xd, fd = env.x_e[j], tg.x_d[j], tg.f_d_eq1[j]

    def f(xi: float) -> float:
        return float(sF(kF * (ke * (xi - xe) - fd)) + sP(kP * (xi - xd)))

    aF, aP = gsf_arb(sF), gsf_arb(sP)
    bkF, bkP, bke, bxe, bxd, bfd = (ball(v) for v in (kF, kP, ke, xe, xd, fd))

    def fb(xi: arb) -> arb:
        return aF(bkF * (bke * (xi - bxe) - bfd)) + aP(bkP * (xi - bxd))

    strict = bool(sF.is_strictly_increasing) or bool(sP.is_strictly_increasing)
    return f, fb, strict


def task_bracket(scenario) -> tuple[list[float], list[float]]:
    """Float brackets [a_j, b_j] of each root of phi_j (search only; :func:`verify` proves them)."""
    env, tg = scenario.environment, scenario.targets
    lo_out, hi_out = [], []
    for j in range(scenario.m):
        f, fb, _ = phi_functions(scenario, j)
        span = 1.0 + abs(tg.x_d[j]) + abs(env.x_e[j])
        lo, hi = -span, span
        while f(lo) >= 0:
            lo *= 2
        while f(hi) <= 0:
            hi *= 2
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if f(mid) < 0:
                lo = mid
            else:
                hi = mid
        delta = 1e-12 * (1.0 + abs(lo))
        a, b = lo - delta, hi + delta
        while not (fb(arb(a)) < 0 and fb(arb(b)) > 0) and delta < 1.0:
            delta *= 10
            a, b = lo - delta, hi + delta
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


def krawczyk(kin: BoxKinematics, X: list[arb], q_t: list[float], r: float) -> bool:
    """True if every x* in X has exactly one q in the box q_t +- r with x(q) = x*."""
    n = kin.n
    Q = [interval(v - r, v + r) for v in q_t]
    qt = [arb(v) for v in q_t]
    Jt = np.array([[float(e.mid()) for e in row] for row in kin.J(qt)])
    try:
        Y = np.linalg.inv(Jt)
    except np.linalg.LinAlgError:
        return False
    Ya = [[arb(float(Y[i, k])) for k in range(n)] for i in range(n)]
    fx = [a - b for a, b in zip(kin.x(qt), X, strict=True)]
    JQ = kin.J(Q)
    for i in range(n):
        k_i = qt[i] - sum((Ya[i][k] * fx[k] for k in range(n)), arb(0))
        for l in range(n):
            m_il = (arb(1) if i == l else arb(0)) - sum(
                (Ya[i][k] * JQ[k][l] for k in range(n)), arb(0)
            )
            k_i = k_i + m_il * (Q[l] - qt[l])
        if not Q[i].contains_interior(k_i):
            return False
    return True


def _fmt(v) -> str:
    return "[" + ", ".join(f"{x:.9g}" for x in v) + "]"


def verify(
    scenario,
    kin: BoxKinematics,
    a: list[float],
    b: list[float],
    q_star: list[float] | None,
    radius: float | None,
) -> Equilibrium:
    """Check a proposed equilibrium: sign changes of phi_j in ball arithmetic, then Krawczyk.

    Pure verification (no search): the same function re-checks a saved certificate.
    """
    W = scenario.workspace
    signs, unique = [], True
    for j in range(scenario.m):
        _, fb, strict = phi_functions(scenario, j)
        signs.append(fb(arb(a[j])) < 0 and fb(arb(b[j])) > 0)
        unique = unique and strict
    xl, xu = tuple(float(v) for v in a), tuple(float(v) for v in b)
    where = f"x* in {_fmt(xl)}..{_fmt(xu)} (phi_j changes sign, ball arithmetic)"
    if not all(signs):
        return Equilibrium.unproved(
            NOT_REFUTED,
            xl,
            xu,
            unique,
            radius,
            f"no certified sign change of phi_j (17) in {_fmt(xl)}..{_fmt(xu)}",
        )
    if q_star is None or radius is None:
        return Equilibrium.unproved(
            NOT_REFUTED, xl, xu, unique, radius, where + "; no q* in W found"
        )
    X = [interval(lo, hi) for lo, hi in zip(a, b, strict=True)]
    if not krawczyk(kin, X, list(q_star), radius):
        return Equilibrium.unproved(
            NOT_REFUTED,
            xl,
            xu,
            unique,
            radius,
            where + f"; Krawczyk test failed at q~ = {_fmt(q_star)}",
            q_star=q_star,
        )
    ql = tuple(v - radius for v in q_star)
    qu = tuple(v + radius for v in q_star)
    margin = min(
        min(l_ - w[0] for l_, w in zip(ql, W, strict=True)),
        min(w[1] - u for u, w in zip(qu, W, strict=True)),
    )
    status = PROVED if margin > 0 else NOT_REFUTED
    ev = (
        where
        + f"; Krawczyk: exactly one q* in q~ +- {radius:g} rad, q~ = {_fmt(q_star)}, "
        + ("inside" if margin > 0 else "not inside")
        + f" W (margin {margin:.3g} rad)"
        + (
            ""
            if unique
            else "; x* not proved unique (neither sigma_F nor sigma_P strictly increasing)"
        )
    )
    return Equilibrium(status, xl, xu, ql, qu, tuple(q_star), unique, margin, radius, ev)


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
            return _outside_workspace(a, b)
        return verify(scenario, kin, a, b, None, None)
    res = None
    for r in (1e-9, 1e-8, 1e-7, 1e-6, 1e-5):
        res = verify(scenario, kin, a, b, found, r)
        if res.q_lower is not None:
            return res
    return res


def _outside_workspace(a, b) -> Equilibrium:
    """The refutation when the box holding x* misses every enclosure of x(W)."""
    return Equilibrium.unproved(
        REFUTED,
        tuple(a),
        tuple(b),
        True,
        None,
        f"x* in {_fmt(a)}..{_fmt(b)} lies outside every enclosure "
        "of x(W): the equilibrium (17) is not in the workspace",
    )


def recheck(scenario, image: WorkspaceImage, stored: dict) -> Equilibrium:
    """Re-verify a saved :class:`Equilibrium` (its ``to_dict()``) without any search."""
    a, b = list(stored["x_lower"]), list(stored["x_upper"])
    if stored.get("q_star") is None and stored.get("status") == REFUTED:
        X = [interval(u, v) for u, v in zip(a, b, strict=True)]
        if not image.may_contain(X):
            return _outside_workspace(a, b)
    return verify(scenario, image.kin, a, b, stored.get("q_star"), stored.get("radius"))
