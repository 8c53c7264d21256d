"""The end-to-end claim of Propositions 1' and 1'' from a scenario's own start, checked.

"From q(0) at rest the robot stays in the box Q, no actuator saturates, and q(t) converges to
q*" follows (LaSalle, on the sublevel set {V < l*(Q)}) from these computed facts:

1. (41) holds with the frame's M's against a sound u_M over Q (the caller passes u_M's lower
   bound from the certificate's constants). The M-sum is a 2-norm: with the controller in the
   wall frame the M's bound |u_zj| per wall-frame axis, and ||u_x||_2 = ||R^T u_z||_2 =
   ||u_z||_2 (R orthogonal), which is what u_M = min_i (T_i - B_gi) / B_Ji bounds through
   |J_i^T u_x| <= ||J_i||_2 ||u_x||_2;
2. det J != 0 on Q (subdivision in ball arithmetic, or the certificate's proved detJ_min);
3. the equilibrium z* of each axis is enclosed (certified sign change of St_j), and q* with
   x(q*) = R^T z* is the only preimage in a small box inside Q (Krawczyk);
4. V(0) <= V0_hi at the start (ball arithmetic) and l*(Q) >= l_lo (branch and bound over the
   faces of Q), with V0_hi < l_lo.

Every search has a re-verifiable witness: q* is proposed by Newton and *checked* by Krawczyk on
the box stored in ``witness`` (``evaluate(..., witness=...)`` re-checks that box and searches
nothing); the level's branch and bound is deterministic. The obstructions (below) are search
output: they never decide a status, so a recheck may leave them out.

When 4 fails the result says so with both numbers, where on the boundary l* is attained, and the
other critical points of U(z(q)) in Q whose storage lies below V(0) (:mod:`fpc_verify.search.
obstructions`), each a concrete reason the argument cannot conclude.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from flint import arb, ctx

from fpc_verify.kernel.arb import ball, hi_float, lo_float
from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.paper import level_sets as ls

PREC = 128
LASALLE = "LaSalle's invariance principle (Khalil, Nonlinear Systems, 3rd ed., Thm 4.4)"


@dataclass(frozen=True)
class EndToEnd:
    """The regional statement's checks and every number they rest on (outward-rounded floats)."""

    statement_id: str  # "1'" (spring) or "1''" (wall frame)
    status: str
    evidence: tuple[str, ...]
    V0_upper: float | None = None
    level: dict | None = None
    q_star: tuple[tuple[float, float], ...] | None = None
    x_star: tuple[tuple[float, float], ...] | None = None
    lhs_41: float | None = None  # upper end of sqrt(sum_j (M_Fj + M_Pj + M_Dj + M_Ej)^2)
    u_M_lower: float | None = None
    witness: dict | None = None  # {"q_center": [...], "q_radius": r}: the Krawczyk box of q*
    obstructions: tuple[dict, ...] = ()
    checks: dict = field(default_factory=dict)


def check_41(gains, m: int, u_M) -> tuple[str, str, float, float | None]:
    """(41) in ball arithmetic: sqrt(sum_j (M_Fj + M_Pj + M_Dj + M_Ej)^2) < u_M.

    ``u_M`` is a sound lower bound of u_M (float), or ``(lower, upper)`` with ``upper`` a value
    u_M cannot exceed (the attained end), or None (no sound bound: not decided).
    Returns (status, evidence, lhs upper end, u_M lower).
    """
    lo, hi = (u_M, None) if not isinstance(u_M, tuple | list) else tuple(u_M)
    lhs = sum(
        ((ball(gains.M_F[j]) + ball(gains.M_P[j]) + ball(gains.M_D[j]) + ball(gains.M_E[j])) ** 2
         for j in range(m)),
        arb(0),
    ).sqrt()  # fmt: skip
    lhs_hi = hi_float(lhs)
    if lo is not None and lhs < arb(lo):
        return PROVED, f"(41): {lhs_hi:.6g} N < {lo:.6g} N <= u_M (sound)", lhs_hi, lo
    if lo is None:
        return NOT_REFUTED, "(41): no sound lower bound of u_M (B_g, B_J not proved)", lhs_hi, lo
    if hi is not None and lhs > arb(hi):
        return REFUTED, f"(41): {lo_float(lhs):.6g} N > u_M (u_M <= {hi:.6g} N)", lhs_hi, lo
    return NOT_REFUTED, f"(41): {lhs_hi:.6g} N, not below u_M >= {lo:.6g} N", lhs_hi, lo


def _q_star_given(sc, x_star, witness):
    """Re-check a stored Krawczyk box of q* (no search)."""
    from fpc_verify.kernel.krawczyk import krawczyk
    from fpc_verify.paper.env_range import BoxKinematics

    try:
        q_t = [float(v) for v in witness["q_center"]]
        rad = float(witness["q_radius"])
    except (KeyError, TypeError, ValueError):
        return None
    if len(q_t) != sc.robot.n or not rad > 0:
        return None
    return (q_t, rad) if krawczyk(BoxKinematics(sc.robot), x_star, q_t, rad) else None


def evaluate(
    sc, frame: str, u_M_lower, det_J: tuple[str, str], witness: dict | None = None, search=None
) -> EndToEnd:
    """Check the regional statement of Proposition 1' (``frame="spring"``) or 1''
    (``frame="wall"``, gains read per wall-frame axis) for scenario ``sc``.

    Parameters
    ----------
    u_M_lower
        A sound lower bound of u_M (41), ``(lower, upper)``, or None (then (41) is undecided).
    det_J
        ``(status, evidence)`` of "det J != 0 on W": the certificate's proved detJ_min, or
        :func:`fpc_verify.paper.end_to_end_search.det_nonzero` (subdivision).
    witness
        A stored ``{"q_center", "q_radius"}``: q* is only re-checked by Krawczyk there.
    search
        None: nothing is searched (recheck). Else a
        :class:`fpc_verify.paper.end_to_end_search.Search` (certify): q* by Newton in place of
        ``witness``, and the obstructions. :func:`fpc_verify.paper.end_to_end_search.evaluate`
        is the searching call.
    """
    sid = "1''" if frame == "wall" else "1'"
    W = list(sc.workspace)
    ev, checks = [], {}
    with ctx.workprec(PREC):
        if frame == "wall":
            from fpc_verify.paper import level_sets_wall as lw

            axes = lw.wall_axes(sc)
            z_box, z_pt = lw.wall_maps(sc.robot, sc.environment.normal)
            R = lw.wall_frame(sc.environment.normal)
        else:
            axes = ls.spring_axes(sc)
            z_box, z_pt = ls.world_maps(sc.robot)
            R = [[arb(1) if i == j else arb(0) for j in range(sc.m)] for i in range(sc.m)]
        st41, ev41, lhs_41, u_lo = check_41(sc.gains, sc.m, u_M_lower)
        checks["(41)"] = st41
        ev.append(ev41)
        st, why = det_J
        checks["det J != 0 on W"] = st
        ev.append(f"det J on W: {st}: {why}")
        zs = [ax.root(-50.0, 50.0) for ax in axes]
        if any(z is None for z in zs):
            checks["z*"] = NOT_REFUTED
            return EndToEnd(
                sid, NOT_REFUTED, (*ev, "no certified root of St_j"),
                lhs_41=lhs_41, u_M_lower=u_lo, checks=checks,
            )  # fmt: skip
        checks["z*"] = PROVED
        x_star = [sum((R[k][i] * zs[k] for k in range(sc.m)), arb(0)) for i in range(sc.m)]
        found = search.q_star(sc, x_star) if search else _q_star_given(sc, x_star, witness)
        inside = False
        if found is not None:
            q_t, rad = found
            inside = all(lo < v - rad and v + rad < hi for v, (lo, hi) in zip(q_t, W, strict=True))
        checks["q* in W, unique in its box (Krawczyk)"] = PROVED if inside else NOT_REFUTED
        q_star = None if found is None else tuple((v - rad, v + rad) for v in found[0])
        wit = None if found is None else {"q_center": list(found[0]), "q_radius": found[1]}
        ev.append(
            "q*: Krawczyk box inside W" if inside else "q*: not enclosed inside W by Krawczyk"
        )
        # At rest the simulator starts the filter at theta_c(0) = -B xbar(0), so theta(0) = 0
        # by (10) and W(theta(0)) = 0: V(0) = U(z(q0)) - U*.
        V0 = hi_float(ls.u_minus_ustar(axes, z_pt, zs, sc.q0))
        level = ls.level_lower_bound(axes, z_box, z_pt, zs, W)
        below = V0 < level["lower"]
        checks["V(0) < l*(W)"] = PROVED if below else NOT_REFUTED
        ev.append(
            f"V(0) <= {V0:.6g} {'<' if below else '>='} l*(W) >= {level['lower']:.6g} "
            f"(l* <= {level['upper']:.6g}, attained near q = "
            f"({', '.join(f'{np.rad2deg(v):.4g}' for v in level['where_rad'])}) deg on "
            f"{level['face']})"
        )
        obstructions = ()  # untrusted search output: printed as reasons, never a verdict
        if not below and search:
            obstructions = search.obstructions(sc, axes, R, z_pt, zs, W, q_star, V0)
    good = all(checks[k] == PROVED for k in checks)
    # A failed sufficient condition is no counterexample: the statement is then not proved.
    status = CITED if good else NOT_REFUTED
    return EndToEnd(
        sid,
        status,
        tuple(ev),
        V0_upper=V0,
        level=level,
        q_star=q_star,
        x_star=tuple((lo_float(x), hi_float(x)) for x in x_star),
        lhs_41=lhs_41,
        u_M_lower=u_lo,
        witness=wit,
        obstructions=obstructions,
        checks=checks,
    )
