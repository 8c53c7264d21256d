"""The workspace side of the end-to-end repairs (:mod:`.repairs_e2e`): untrusted and fast.

* :class:`Storage`: V(0) and a threshold branch and bound for "l*(W) > V(0)?" with the
  ball-arithmetic pieces of :mod:`fpc_verify.paper.level_sets`;
* :func:`grow`: a larger W inside the nonsingular set: the face where the storage on the boundary
  falls below V(0) is pushed outward while the kernel's subdivision (``robot_checks.
  prove_nonzero``) still proves det J != 0 on the box;
* :func:`box_overrides`, :func:`workspace_option`: the box as ``--set`` / ``--workspace`` options.

Nothing here is a verdict: the repair is re-certified by :func:`fpc_verify.paper.end_to_end.
evaluate` on the scenario re-read with these options.
"""

from __future__ import annotations

import heapq
import math
import time

from flint import ctx

from fpc_verify.kernel.status import PROVED

PREC = 128
#: growth of W: step (deg for revolute joints, fraction of the width for prismatic ones)
STEP_DEG = 5.0
MAX_GROWTH = 40
#: the search asks for l*(W) > V(0) (1 + LEVEL_MARGIN) (the re-certification needs no margin)
LEVEL_MARGIN = 2e-2


class Storage:
    """U - U* of one candidate (read in ``frame``), its roots z* and the bound V0 >= V(0).

    :meth:`decide` answers "is l*(box) > V0?" by branch and bound over the faces with early
    stops both ways: every leaf's ball lower bound above V0 (yes), or an evaluated boundary point
    whose ball upper bound is below V0 (no, with the face and the point). Untrusted use only:
    the repair's verdict is :func:`fpc_verify.paper.end_to_end.evaluate`'s.
    """

    def __init__(self, sc, frame: str):
        from fpc_verify.kernel.arb import hi_float
        from fpc_verify.paper import level_sets as ls
        from fpc_verify.paper import level_sets_wall as lw

        with ctx.workprec(PREC):
            if frame == "wall":
                self.axes = lw.wall_axes(sc)
                self.z_box, self.z_pt = lw.wall_maps(sc.robot, sc.environment.normal)
            else:
                self.axes = ls.spring_axes(sc)
                self.z_box, self.z_pt = ls.world_maps(sc.robot)
            self.zs = [ax.root(-50.0, 50.0) for ax in self.axes]
            ok = all(z is not None for z in self.zs)
            self.V0 = (
                hi_float(ls.u_minus_ustar(self.axes, self.z_pt, self.zs, sc.q0)) if ok else None
            )

    def decide(
        self, box, budget: int = 3000, margin: float = 0.0
    ) -> tuple[bool | None, str, tuple[float, ...]]:
        """Is l*(box) > V0 (1 + margin)? True, False (with the face and point), or None."""
        from fpc_verify.kernel.arb import hi_float, lo_float
        from fpc_verify.paper.level_sets import _u_range, u_minus_ustar

        if self.V0 is None:
            return None, "", ()
        level = self.V0 * (1 + margin)
        n = len(box)
        heap, count = [], 0
        with ctx.workprec(PREC):
            for i in range(n):
                for side, v in (("lower", box[i][0]), ("upper", box[i][1])):
                    face = [tuple(b) for b in box]
                    face[i] = (v, v)
                    lb = lo_float(_u_range(self.axes, self.z_box, self.zs, face))
                    heapq.heappush(heap, (lb, count, face, f"q{i + 1} = {side} bound"))
                    count += 1
            while heap:
                lb, _, face, name = heapq.heappop(heap)
                if lb > level:
                    return True, "", ()
                mid = [0.5 * (a + b) for a, b in face]
                if hi_float(u_minus_ustar(self.axes, self.z_pt, self.zs, mid)) < level:
                    return False, name, tuple(mid)
                if count >= budget:
                    return None, name, tuple(mid)
                k = max(range(n), key=lambda j: face[j][1] - face[j][0])
                a, b = face[k]
                for part in ((a, 0.5 * (a + b)), (0.5 * (a + b), b)):
                    sub = list(face)
                    sub[k] = part
                    slb = lo_float(_u_range(self.axes, self.z_box, self.zs, sub))
                    heapq.heappush(heap, (slb, count, sub, name))
                    count += 1
        return True, "", ()


class Nonsingular:
    """det J != 0 on a box, proved by the kernel's subdivision (``robot_checks.prove_nonzero``)."""

    def __init__(self, robot):
        import sympy as sp

        from fpc_verify.model.symbolic import JointModel, TaskModel

        sub = robot.substituted()
        self.q = list(sub.q)
        self.det = sp.expand(TaskModel(JointModel(sub)).detJ)

    def __call__(self, box) -> bool:
        from fpc_verify.paper.robot_checks import prove_nonzero

        status, _, _ = prove_nonzero(self.det, self.q, list(box), budget=3000)
        return status == PROVED


def _step(robot, box, i: int) -> float:
    if robot.types[i] == "revolute":
        return math.radians(STEP_DEG)
    return 0.1 * (box[i][1] - box[i][0])


def _cap(robot, i: int) -> tuple[float, float]:
    return (-math.pi, math.pi) if robot.types[i] == "revolute" else (-math.inf, math.inf)


def grow(sc, frame: str, box, nonsingular, deadline: float):
    """Push the face where V(0) >= U - U* on the boundary outward (det J != 0 kept, proved by
    the kernel) until l*(W) > V(0); the box, or None (a face that cannot move, or out of time)."""
    return grow_decided(sc, frame, box, nonsingular, deadline)[0]


def grow_decided(sc, frame: str, box, nonsingular, deadline: float):
    """:func:`grow`'s answer and whether it was decided (False: stopped by the deadline)."""
    box = [tuple(b) for b in box]
    robot = sc.robot
    st = Storage(sc, frame)
    for _ in range(MAX_GROWTH):
        if time.monotonic() > deadline:
            return None, False
        ok, face, _ = st.decide(box, margin=LEVEL_MARGIN)
        if ok:
            return box, True
        if ok is None and not face:
            return None, True
        i = int(face.split()[0][1:]) - 1
        side = 0 if "lower" in face else 1
        lo_cap, hi_cap = _cap(robot, i)
        moved = False
        for frac in (1.0, 0.5, 0.25):
            d = frac * _step(robot, box, i)
            new = list(box)
            a, b = box[i]
            new[i] = (max(lo_cap, a - d), b) if side == 0 else (a, min(hi_cap, b + d))
            if new[i] == box[i]:
                break
            if nonsingular(new):
                box, moved = new, True
                break
        if not moved:
            return None, True
    return None, True


def box_overrides(sc, box) -> list[str]:
    """``--set workspace...`` options for ``box`` (degrees for revolute joints, metres else)."""
    names = [s.name for s in sc.robot.q]
    units = ["deg" if t == "revolute" else "m" for t in sc.robot.types]
    out = [
        f"workspace.unit={units[0]}"
        if len(set(units)) == 1
        else "workspace.unit=[" + ",".join(f'"{u}"' for u in units) + "]"
    ]
    for name, u, (a, b) in zip(names, units, box, strict=True):
        f = math.degrees if u == "deg" else (lambda v: v)
        out.append(f"workspace.{name}=[{f(a):.10g},{f(b):.10g}]")
    return out


def workspace_option(sc, box) -> str:
    """The same box as a ``--workspace`` string."""
    names = [s.name for s in sc.robot.q]
    parts = []
    for name, t, (a, b) in zip(names, sc.robot.types, box, strict=True):
        f = math.degrees if t == "revolute" else (lambda v: v)
        parts.append(f"{name}={f(a):.10g}:{f(b):.10g}")
    return ",".join(parts)
