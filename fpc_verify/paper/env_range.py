"""Rigorous ranges of the task position x(q) and of the environment force over a joint box.

Why the certificate needs them:

* the closed loop (14) of Proposition 1 assumes the controller's force term equals f_e; the
  controller applies ``s_e(f_e)`` (saturation E, bounds ``L_E``/``M_E``), so (14) holds only where
  ``|f_ej| <= L_Ej`` (condition ``A3`` of :mod:`fpc_verify.certify`);
* the equilibrium (17) must lie in the workspace; if x* is outside every enclosure of x(W), it is
  proved outside.

Enclosures use the mean-value form x(B) in x(c) + J(B)(B - c) intersected with the direct ball
evaluation, on a uniform grid of sub-boxes; each sub-box centre gives an attained value (a witness
that the supremum is at least that large).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import cached_property

from flint import arb, ctx

from fpc_verify.kernel.arb import PREC, ball, compile_arb, hi_float, interval, lo_float
from fpc_verify.model.robot import Robot


class BoxKinematics:
    """x(q) and J(q) of a robot in ball arithmetic (parameters substituted exactly)."""

    def __init__(self, robot: Robot):
        sub = robot.substituted()
        q = list(robot.q)
        self.n, self.m = robot.n, robot.m
        #: exact text of x(q): two kinematics with the same key enclose the same function
        self.key = (tuple(map(str, q)), tuple(str(e) for e in sub.x))
        J = sub.x.jacobian(q)
        with ctx.workprec(PREC):  # constants compiled at the certificate's fixed precision
            self._x = compile_arb(list(sub.x), q)
            self._J = compile_arb(list(J), q)

    def x(self, q: list[arb]) -> list[arb]:
        return self._x(*q)

    def J(self, q: list[arb]) -> list[list[arb]]:
        flat = self._J(*q)
        return [flat[i * self.n : (i + 1) * self.n] for i in range(self.m)]

    def x_box(self, lo: list[float], hi: list[float]) -> list[arb]:
        """An enclosure of x over the box [lo, hi] (mean-value form with the direct form)."""
        c = [0.5 * (a + b) for a, b in zip(lo, hi, strict=True)]
        B = [interval(a, b) for a, b in zip(lo, hi, strict=True)]
        xc = self.x([arb(v) for v in c])
        JB = self.J(B)
        direct = self.x(B)
        out = []
        for j in range(self.m):
            mv = sum((JB[j][i] * (B[i] - arb(c[i])) for i in range(self.n)), xc[j])
            lo_j = max(lo_float(mv), lo_float(direct[j]))
            hi_j = min(hi_float(mv), hi_float(direct[j]))
            out.append(interval(lo_j, hi_j))
        return out


@dataclass(frozen=True)
class ForceRange:
    """Per task coordinate j: ``sup_W |f_ej|`` enclosed in ``[attained, upper]``."""

    attained: tuple[float, ...]
    upper: tuple[float, ...]
    witness: tuple[tuple[float, ...], ...]
    boxes: int

    def to_dict(self) -> dict:
        return {
            "attained": list(self.attained),
            "upper": list(self.upper),
            "witness_q": [list(w) for w in self.witness],
            "boxes": self.boxes,
        }


_CELLS: dict[tuple, list] = {}


class WorkspaceImage:
    """Enclosures of x over a grid of sub-boxes of the workspace W (computed once)."""

    def __init__(self, robot: Robot, box: tuple[tuple[float, float], ...], budget: int = 4096):
        self.kin = BoxKinematics(robot)
        self.box = tuple(tuple(map(float, b)) for b in box)
        self.k = max(1, int(budget ** (1.0 / robot.n) + 1e-9))  # at most `budget` sub-boxes

    @cached_property
    def cells(self) -> list[tuple[list[float], list[arb], list[arb]]]:
        """``(centre q, x(centre) ball, x(sub-box) ball)`` for every sub-box.

        Shared by every image of the same x(q) (exact text), box and grid in this process.
        """
        key = (self.kin.key, self.box, self.k)
        if key not in _CELLS:
            if len(_CELLS) > 8:
                _CELLS.clear()
            with ctx.workprec(PREC):  # fixed precision: recheck reproduces the same end points
                _CELLS[key] = self._cells()
        return _CELLS[key]

    def _cells(self):
        k, out = self.k, []
        edges = [[lo + (hi - lo) * t / k for t in range(k + 1)] for lo, hi in self.box]
        for idx in itertools.product(range(k), repeat=len(self.box)):
            lo = [edges[i][t] for i, t in enumerate(idx)]
            hi = [edges[i][t + 1] for i, t in enumerate(idx)]
            c = [0.5 * (a + b) for a, b in zip(lo, hi, strict=True)]
            out.append((c, self.kin.x([arb(v) for v in c]), self.kin.x_box(lo, hi)))
        return out

    def force_range(self, force: callable) -> ForceRange:
        """``force(x_balls) -> [ball of |f_ej|]``: its supremum over W per coordinate."""
        m = self.kin.m
        att, up, wit = [0.0] * m, [0.0] * m, [tuple(self.cells[0][0])] * m
        for c, xc, xb in self.cells:
            with ctx.workprec(PREC):
                fc, fb = force(xc), force(xb)
            for j in range(m):
                if lo_float(fc[j]) > att[j]:
                    att[j], wit[j] = lo_float(fc[j]), tuple(c)
                up[j] = max(up[j], hi_float(fb[j]))
        return ForceRange(tuple(att), tuple(up), tuple(wit), len(self.cells))

    def may_contain(self, x: list[arb]) -> bool:
        """False only if x is proved outside x(W) (no sub-box enclosure meets it)."""
        return any(all(xb[j].overlaps(x[j]) for j in range(self.kin.m)) for _, _, xb in self.cells)


def force_law(env) -> callable:
    """``|f_ej|`` of the environment's own linear law, as a function of x balls.

    Spring (4): ``|k_ej (x_j - x_ej)|``. Plane: ``k depth |n_j|`` with depth = max(0, -n.(x - p))
    (the contact of :class:`fpc_verify.model.scenario.Environment`). Damping is ignored: it vanishes
    at rest and the static closed loop is what (14) and (17) describe.
    """
    with ctx.workprec(PREC):  # constants at the certificate's precision (reproducible)
        if env.kind != "spring":
            from fpc_verify.paper.plane import force_law as plane  # only a plane needs it

            return plane(env)
        ke = [ball(k) for k in env.K_e]
        xe = [ball(v) for v in env.x_e]
    return lambda x: [abs(k * (xj - e)) for k, xj, e in zip(ke, x, xe, strict=True)]
