"""Bounds on all of R^n (Property 2 as the paper states it) from one full-period box.

A bound of g_i proved on a box covering a full period of every joint holds on all of R^n when
g_i is exactly 2 pi-periodic in every joint. Only the API's global bounds
(:func:`fpc_verify.search.constants.global_gravity_bounds`) carry such a witness; a certificate's
bounds are on its workspace, so a recheck loads this module only to reject a witness marked
``global``.
"""

from __future__ import annotations

import sympy as sp

from fpc_verify.kernel.arbmodel import arb_model
from fpc_verify.model.robot import Robot

#: A box covering one full period of every revolute joint (wider than [-pi, pi] in floats).
PERIOD_BOX = 3.2


def periodic_in(robot: Robot, expr) -> list[bool]:
    """Per joint: is ``expr`` (exactly) 2 pi-periodic in q_i? (sympy peels 2 pi off sin/cos.)"""
    e = sp.sympify(expr)
    out = []
    for qi in robot.q:
        d = sp.expand(sp.expand_trig(e.subs(qi, qi + 2 * sp.pi) - e))
        out.append(d == 0)
    return out


def check_global(robot: Robot, name: str, w: dict, box, msg: str) -> tuple[bool, str]:
    """A proved witness marked ``global``: valid only for B_g, without a workspace, on a
    full-period box, with g_i 2 pi-periodic in every joint."""
    am = arb_model(robot)
    i = int(name[3:]) - 1 if name.startswith("B_g") else 0
    wide = all(
        float(lo) <= -PERIOD_BOX and float(hi) >= PERIOD_BOX
        for lo, hi in w.get("box", [[-PERIOD_BOX, PERIOD_BOX]] * robot.n)
    )
    if box is not None or not (
        name.startswith("B_g") and wide and all(periodic_in(robot, am.joint.g[i]))
    ):
        return False, f"{name}: global bound needs g 2 pi-periodic and a full-period box"
    return True, msg + "; g is 2 pi-periodic in every joint, so the bound holds on all of R^n"
