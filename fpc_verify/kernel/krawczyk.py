"""The equilibrium (17) for the spring (4), verified in ball arithmetic: the trusted half.

Per task coordinate, phi_j(xi) = sigma_Fj(k_Fj (k_ej (xi - x_ej) - f_dj)) + sigma_Pj(k_Pj (xi -
x_dj)) is continuous and nondecreasing; a sign change of phi_j between two floats, checked in
ball arithmetic, encloses its root x*_j (unique when sigma_Fj or sigma_Pj is strictly
increasing). Then q* with x(q*) = x* is proved unique in a small box Q by the Krawczyk test

    K(Q) = q~ - Y (x(q~) - X*) + (I - Y J(Q)) (Q - q~)  inside the interior of Q

(Y any approximate inverse of J(q~); the test is sound for every Y), for every x* in the
enclosure X*; finally Q must lie inside the workspace W. The search that proposes the floats,
q~ and the radius is :func:`fpc_verify.paper.equilibrium.locate`; nothing here searches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flint import arb, arb_mat

from fpc_verify.kernel.arb import ball, gsf_arb, interval
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED
from fpc_verify.model.saturation import term_saturations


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


def saturation_pair(gains, j: int):
    """(sigma_Fj, sigma_Pj) of a gain set, from the saturations' one definition."""
    return term_saturations(gains, "F")[j], term_saturations(gains, "P")[j]


def ball_phi(scenario, j: int):
    """(phi_j over balls, strictly increasing?) for task coordinate j, from the saturations'
    one definition (:func:`fpc_verify.kernel.arb.gsf_arb`)."""
    g, env, tg = scenario.gains, scenario.environment, scenario.targets
    sF, sP = saturation_pair(g, j)
    aF, aP = gsf_arb(sF), gsf_arb(sP)
    bkF, bkP, bke, bxe, bxd, bfd = (
        ball(v) for v in (g.K_F[j], g.K_P[j], env.K_e[j], env.x_e[j], tg.x_d[j], tg.f_d_eq1[j])
    )

    def fb(xi: arb) -> arb:
        return aF(bkF * (bke * (xi - bxe) - bfd)) + aP(bkP * (xi - bxd))

    strict = bool(sF.is_strictly_increasing) or bool(sP.is_strictly_increasing)
    return fb, strict


def krawczyk(kin, X: list[arb], q_t: list[float], r: float) -> bool:
    """True if every x* in X has exactly one q in the box q_t +- r with x(q) = x*."""
    n = kin.n
    Q = [interval(v - r, v + r) for v in q_t]
    qt = [arb(v) for v in q_t]
    try:  # Y: the exact inverse of the midpoint of J(q~), rounded to exact balls
        Y = arb_mat(kin.J(qt)).mid().inv().mid()
    except ZeroDivisionError:  # singular (or not certifiably invertible)
        return False
    fx = arb_mat([[a - b] for a, b in zip(kin.x(qt), X, strict=True)])
    eye = arb_mat(n, n, [int(i == j) for i in range(n) for j in range(n)])
    dQ = arb_mat([[a - b] for a, b in zip(Q, qt, strict=True)])
    K = arb_mat([[v] for v in qt]) - Y * fx + (eye - Y * arb_mat(kin.J(Q))) * dQ
    return all(Q[i].contains_interior(K[i, 0]) for i in range(n))


def _fmt(v) -> str:
    return "[" + ", ".join(f"{x:.9g}" for x in v) + "]"


def verify(
    scenario,
    kin,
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
        fb, strict = ball_phi(scenario, j)
        signs.append(fb(arb(a[j])) < 0 and fb(arb(b[j])) > 0)
        unique = unique and strict
    xl, xu = tuple(float(v) for v in a), tuple(float(v) for v in b)
    where = f"x* in {_fmt(xl)}..{_fmt(xu)} (phi_j changes sign, ball arithmetic)"
    if not all(signs):
        ev = f"no certified sign change of phi_j (17) in {_fmt(xl)}..{_fmt(xu)}"
        return Equilibrium.unproved(NOT_REFUTED, xl, xu, unique, radius, ev)
    if q_star is None or radius is None:
        ev = where + "; no q* in W found"
        return Equilibrium.unproved(NOT_REFUTED, xl, xu, unique, radius, ev)
    X = [interval(lo, hi) for lo, hi in zip(a, b, strict=True)]
    if not krawczyk(kin, X, list(q_star), radius):
        ev = where + f"; Krawczyk test failed at q~ = {_fmt(q_star)}"
        return Equilibrium.unproved(NOT_REFUTED, xl, xu, unique, radius, ev, q_star=q_star)
    ql = tuple(v - radius for v in q_star)
    qu = tuple(v + radius for v in q_star)
    margin = min(min(l_ - w[0], w[1] - u) for l_, u, w in zip(ql, qu, W, strict=True))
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


def outside_workspace(a, b) -> Equilibrium:
    """The refutation when the box holding x* misses every enclosure of x(W)."""
    ev = (
        f"x* in {_fmt(a)}..{_fmt(b)} lies outside every enclosure "
        "of x(W): the equilibrium (17) is not in the workspace"
    )
    return Equilibrium.unproved(REFUTED, tuple(a), tuple(b), True, None, ev)


def recheck(scenario, image, stored: dict) -> Equilibrium:
    """Re-verify a saved :class:`Equilibrium` (its ``to_dict()``) without any search."""
    a, b = list(stored["x_lower"]), list(stored["x_upper"])
    if stored.get("q_star") is None and stored.get("status") == REFUTED:
        X = [interval(u, v) for u, v in zip(a, b, strict=True)]
        if not image.may_contain(X):
            return outside_workspace(a, b)
    return verify(scenario, image.kin, a, b, stored.get("q_star"), stored.get("radius"))
