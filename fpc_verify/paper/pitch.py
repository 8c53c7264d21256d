"""The ZYX representation singularity (pitch = +/-90 deg) on a workspace box, decided soundly.

With task angles (roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll), the analytical Jacobian
is unbounded where cos(pitch) = 0, i.e. where ``cos(pitch)^2 = 1 - R[2, 0]^2`` vanishes
(:func:`fpc_verify.model.chain.pitch_cosine_squared`). Like det J = 0 it must lie outside the
workspace. Three honest outcomes:

* ``proved``: cos(pitch)^2 has a positive lower bound on every box of a subdivision (ball
  arithmetic of the kernel, :func:`fpc_verify.paper.robot_checks.prove_positive`): pitch stays
  off +/-90 deg on the whole workspace;
* ``refuted``: a point of the box where cos(pitch)^2 = 0 *exactly* (exact algebra at a point
  whose coordinates are multiples of pi/12): the box contains the singularity;
* ``not refuted``: neither; the smallest value a search found is reported. The box is refused
  all the same, since cos(pitch) may vanish in it as far as anything is proved.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import sympy as sp

from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED
from fpc_verify.model.robot import Robot


def _search(expr, q, box, samples: int = 2048):
    """Untrusted: the sampled point of smallest cos(pitch)^2 (floats) and its value."""
    import numpy as np

    f = sp.lambdify([list(q)], expr, modules="numpy")
    lo, hi = np.array([b[0] for b in box]), np.array([b[1] for b in box])
    rng = np.random.default_rng(5)
    Q = np.vstack([lo + (hi - lo) * rng.random((samples, len(box))), (lo + hi) / 2])
    vals = np.array([float(f(p)) for p in Q])
    k = int(np.argmin(vals))
    return Q[k], float(vals[k])


def _exact_zero(expr, q, box, near) -> list[sp.Expr] | None:
    """A point of the box with coordinates k pi / 12 where ``expr`` is exactly 0, or None."""
    step = sp.pi / 12
    choices = []
    for (lo, hi), x in zip(box, near, strict=True):
        ks = {math.floor(x / (math.pi / 12)), math.ceil(x / (math.pi / 12))}
        pts = [k * step for k in sorted(ks) if lo <= k * math.pi / 12 <= hi]
        if not pts:
            return None
        choices.append(pts)
    for pt in _product(choices, limit=64):
        val = expr.xreplace(dict(zip(q, pt, strict=True)))
        if val.free_symbols:
            return None
        if sp.nsimplify(sp.expand_trig(val)) == 0 or sp.simplify(val) == 0:
            return list(pt)
    return None


def _product(choices, limit: int):
    import itertools

    for k, pt in enumerate(itertools.product(*choices)):
        if k >= limit:
            return
        yield pt


def prove_pitch_regular(robot: Robot, box: Sequence[tuple[float, float]], budget: int = 6000):
    """cos(pitch) != 0 on the box? ``(status, evidence)``: see the module docstring.

    ``box`` is in SI units (rad for revolute joints). A robot without a pitch task coordinate
    has no such singularity: ``(PROVED, "no pitch coordinate")``.
    """
    from fpc_verify.paper.robot_checks import prove_positive

    if robot.pitch_cos2 is None:
        return PROVED, "no pitch task coordinate"
    q = list(robot.q)
    expr = robot.pitch_cos2.xreplace(robot.values)
    # |R[2, 0]| < 1 is the same fact with a tighter enclosure than 1 - R[2, 0]^2 > 0 (no
    # squaring): R[2, 0] is minus the first argument of the pitch coordinate's atan2
    pitch = robot.x[list(robot.task_names).index("pitch")].xreplace(robot.values)
    if isinstance(pitch, sp.atan2):
        r20 = -pitch.args[0]
        exprs, what = [1 - r20, 1 + r20], "1 -/+ R[2, 0] > 0, i.e. cos(pitch)^2 > 0,"
    else:
        exprs, what = [expr], "cos(pitch)^2 > 0"
    status, evidence, low = prove_positive(exprs, q, list(box), budget=budget)
    if status == PROVED:
        bound = low.lower().str(4, radius=False) if low is not None else "0+"
        return PROVED, (
            f"proved nonzero: {what} with lower bound {bound} on the box ({evidence}, ball "
            "arithmetic): pitch stays off +/-90 deg"
        )
    near, value = _search(expr, q, box)
    zero = _exact_zero(expr, q, box, near)
    if zero is not None:
        where = ", ".join(f"{s} = {sp.sstr(v)}" for s, v in zip(q, zero, strict=True))
        return REFUTED, (
            f"contains the singularity: cos(pitch)^2 = 0 exactly at {where} (rad, exact "
            "algebra), where pitch = +/-90 deg"
        )
    where = ", ".join(f"{v:.6g}" for v in near)
    return NOT_REFUTED, (
        f"not proved: cos(pitch)^2 > 0 could not be proved on the box (smallest value found "
        f"{value:.3g} at q = [{where}] rad); the box may reach pitch = +/-90 deg"
    )


__all__ = ["prove_pitch_regular"]
