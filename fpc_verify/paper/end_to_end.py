"""The end-to-end claim of Propositions 1' and 1'' from a scenario's own start, checked.

"From q(0) at rest the robot stays in the box Q, no actuator saturates, and q(t) converges to
q*" follows (LaSalle, on the sublevel set {V < l*(Q)}) from these computed facts:

1. (41) holds with the frame's M's against a sound u_M over Q (the caller passes u_M's lower
   bound from the certificate's constants);
2. det J != 0 on Q (subdivision in ball arithmetic);
3. the equilibrium z* of each axis is enclosed (certified sign change of St_j), and q* with
   x(q*) = R^T z* is the only preimage in a small box inside Q (Krawczyk);
4. V(0) <= V0_hi at the start (ball arithmetic) and l*(Q) >= l_lo (branch and bound over the
   faces of Q), with V0_hi < l_lo.

When 4 fails the result says so with both numbers, where on the boundary l* is attained, and the
other critical points of U(z(q)) in Q whose storage lies below V(0) (:mod:`fpc_verify.search.
obstructions`), each a concrete reason the argument cannot conclude.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy as sp
from flint import arb, ctx

from fpc_verify.kernel.arb import hi_float, lo_float
from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.paper import level_sets as ls

PREC = 128
LASALLE = "LaSalle's invariance principle (Khalil, Nonlinear Systems, 3rd ed., Thm 4.4)"
ASSUMED = (
    "continuous-time control (the sampled loop is not covered)",
    "exact force measurement",
    "frictionless, undamped contact",
    "exact model (the robot file's parameters)",
)


@dataclass(frozen=True)
class EndToEnd:
    """The regional statement and every number it rests on (outward-rounded floats)."""

    statement_id: str  # "1'" (spring) or "1''" (wall frame)
    status: str
    statement: str
    evidence: tuple[str, ...]
    V0_upper: float | None = None
    level: dict | None = None
    q_star: tuple[tuple[float, float], ...] | None = None
    z_star: tuple[tuple[float, float], ...] | None = None
    obstructions: tuple[dict, ...] = ()
    assumptions: tuple[str, ...] = ASSUMED
    cites: str = LASALLE
    checks: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {
            "statement_id": self.statement_id,
            "status": self.status,
            "statement": self.statement,
            "evidence": list(self.evidence),
            "V0_upper": self.V0_upper,
            "level": self.level,
            "q_star": None if self.q_star is None else [list(v) for v in self.q_star],
            "z_star": None if self.z_star is None else [list(v) for v in self.z_star],
            "obstructions": list(self.obstructions),
            "assumptions": list(self.assumptions),
            "cites": self.cites,
            "checks": dict(self.checks),
        }


def _enc(a: arb) -> tuple[float, float]:
    return (float(lo_float(a)), float(hi_float(a)))


def _det_nonzero(robot, box) -> tuple[str, str]:
    from fpc_verify.model.symbolic import JointModel, TaskModel
    from fpc_verify.paper.robot_checks import prove_nonzero

    sub = robot.substituted()
    tm = TaskModel(JointModel(sub))
    status, evidence, _ = prove_nonzero(sp.expand(tm.detJ), list(sub.q), box)
    return status, evidence


def _q_star(sc, x_star, q_guess):
    from fpc_verify.paper.local_stability import locate_q_star

    return locate_q_star(sc, x_star, q_guess)


def evaluate(sc, frame: str, u_M_lower: float, q_guess=None, obstruction_starts: int = 7):
    """Check the regional statement of Proposition 1' (``frame="spring"``) or 1''
    (``frame="wall"``, gains read per wall-frame axis) for scenario ``sc``."""
    sid = "1''" if frame == "wall" else "1'"
    W = list(sc.workspace)
    statement = (
        f"Proposition {sid}: from q(0) at rest the robot stays in W, no actuator saturates, and "
        "it converges to the equilibrium q*"
    )
    ev, checks = [], {}
    with ctx.workprec(PREC):
        if frame == "wall":
            axes = ls.wall_axes(sc)
            z_box, z_pt = ls.wall_maps(sc.robot, sc.environment.normal)
            R = ls.wall_frame(sc.environment.normal)
        else:
            axes = ls.spring_axes(sc)
            z_box, z_pt = ls.world_maps(sc.robot)
            R = [[arb(1) if i == j else arb(0) for j in range(sc.m)] for i in range(sc.m)]
        g = sc.gains
        total = float(
            np.sqrt(sum((g.M_F[j] + g.M_P[j] + g.M_D[j] + g.M_E[j]) ** 2 for j in range(sc.m)))
        )
        ok41 = total < u_M_lower
        checks["(41)"] = PROVED if ok41 else REFUTED
        ev.append(
            f"(41): {total:.6g} N {'<' if ok41 else '>='} {u_M_lower:.6g} N <= u_M"
            if ok41
            else f"(41): {total:.6g} N >= {u_M_lower:.6g} N (the lower bound of u_M given)"
        )
        st, why = _det_nonzero(sc.robot, W)
        checks["det J != 0 on W"] = st
        ev.append(f"det J on W: {st}: {why}")
        zs = [ax.root(-50.0, 50.0) for ax in axes]
        if any(z is None for z in zs):
            checks["z*"] = NOT_REFUTED
            return EndToEnd(sid, NOT_REFUTED, statement, (*ev, "no certified root of St_j"))
        checks["z*"] = PROVED
        x_star = [sum((R[k][i] * zs[k] for k in range(sc.m)), arb(0)) for i in range(sc.m)]
        centre = [0.5 * (lo + hi) for lo, hi in W]
        guesses = [q_guess] if q_guess is not None else [sc.q0, centre]
        found, guess = None, guesses[0]
        for guess in guesses:
            found = _q_star(sc, x_star, guess)
            if found is not None:
                break
        inside = False
        if found is not None:
            q_t, rad = found
            inside = all(lo < v - rad and v + rad < hi for v, (lo, hi) in zip(q_t, W, strict=True))
        checks["q* unique in W (Krawczyk)"] = PROVED if inside else NOT_REFUTED
        q_star = None if found is None else tuple((v - rad, v + rad) for v in found[0])
        ev.append(
            "q*: Krawczyk box inside W" if inside else "q*: not enclosed inside W by Krawczyk"
        )
        # At rest the simulator starts the filter at theta_c(0) = -B xbar(0), so theta(0) = 0
        # by (10) and W(theta(0)) = 0.
        V0 = ls.storage_upper_bound(axes, z_pt, zs, sc.q0, arb(0))
        level = ls.level_lower_bound(axes, z_box, z_pt, zs, W)
        below = V0 < level.lower
        checks["V(0) < l*(W)"] = PROVED if below else NOT_REFUTED
        ev.append(
            f"V(0) <= {V0:.6g} {'<' if below else '>='} l*(W) >= {level.lower:.6g} "
            f"(l* <= {level.upper:.6g}, attained near q = "
            f"({', '.join(f'{np.rad2deg(v):.4g}' for v in level.where)}) deg on {level.face})"
        )
        obstructions = ()
        if not below:
            from fpc_verify.paper.equilibrium import _FloatKinematics
            from fpc_verify.search.obstructions import critical_points

            Rf = [[float(v.mid()) for v in row] for row in R]
            qs = [0.5 * (a + b_) for a, b_ in q_star] if q_star else list(guess)
            obs = critical_points(
                axes, Rf, _FloatKinematics(sc.robot), z_pt, zs, W, qs,
                starts=obstruction_starts, below=V0,
            )  # fmt: skip
            obstructions = tuple(o.to_dict() for o in obs)
            ev.append(f"{len(obs)} other critical point(s) of U(z(q)) in W with storage below V(0)")
    good = all(checks[k] == PROVED for k in checks)
    # A failed sufficient condition is no counterexample: the statement is then not proved.
    status = CITED if good else NOT_REFUTED
    return EndToEnd(
        sid,
        status,
        statement,
        tuple(ev),
        V0_upper=V0,
        level=level.to_dict(),
        q_star=q_star,
        z_star=tuple(_enc(z) for z in zs),
        obstructions=obstructions,
        checks=checks,
    )
