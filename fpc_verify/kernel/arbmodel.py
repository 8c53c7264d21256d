"""The robot's model in ball arithmetic: J, dJ/dq, H, dH/dq, g, F and the task-space C_x.

Only the small joint-space pieces are compiled from sympy (:func:`~.arb.compile_arb`, once
per robot); the task-space C_x of (3) is assembled numerically from them, so it inherits the
enclosure property and never needs the large symbolic C_x:

    qdot = J^-1 xdot,   C(q, qdot) from the Christoffel symbols of H,   Jdot = sum_k dJ/dq_k qdot_k,
    C_x(q, xdot) = J^-T [C(q, qdot) - H J^-1 Jdot(q, qdot)] J^-1          (section 2, after (3))

with J^-1 = adj J / det J. Every function takes a list of per-joint values (arb balls or Taylor
models) and returns lists: enclosures of the exact functions.
"""

from __future__ import annotations

from functools import reduce

import sympy as sp

from fpc_verify.kernel import linalg as la
from fpc_verify.kernel.arb import compile_arb
from fpc_verify.model.joint import JointModel
from fpc_verify.model.robot import Robot


class ArbModel:
    """Compiled arb/jet evaluators of one robot (parameters substituted exactly)."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.n = robot.n
        self.joint = JointModel(robot.substituted())
        self.q = list(robot.q)
        self._fns: dict = {}

    def _fn(self, key: str):
        """The compiled evaluator of ``key`` (J, H, g, F, or dJ, dH: each dM/dq_k flattened row
        by row, k = 1..n), built on first use."""
        f = self._fns.get(key)
        if f is None:
            M = getattr(self.joint, key.removeprefix("d"))
            exprs = [e for qk in self.q for e in M.diff(qk)] if key[0] == "d" else list(M)
            f = self._fns[key] = compile_arb([sp.sympify(e) for e in exprs], self.q, taylor=True)
        return f

    def _square(self, flat):
        n = self.n
        return [flat[i * n : (i + 1) * n] for i in range(n)]

    def _stack(self, flat):
        n = self.n
        return [self._square(flat[k * n * n : (k + 1) * n * n]) for k in range(n)]

    def J(self, q):
        """Analytical Jacobian J(q) = dx/dq (square, m = n)."""
        return self._square(self._fn("J")(*q))

    def dJ(self, q):
        """[dJ/dq_k for k = 1..n]."""
        return self._stack(self._fn("dJ")(*q))

    def H(self, q):
        return self._square(self._fn("H")(*q))

    def dH(self, q):
        """[dH/dq_k for k = 1..n]."""
        return self._stack(self._fn("dH")(*q))

    def g(self, q):
        return self._fn("g")(*q)

    def F(self, q):
        return self._square(self._fn("F")(*q))

    def detJ(self, q):
        return la.det(self.J(q))

    def C_x_tensor(self, q):
        """[T_k = C_x(q, e_k)], so that C_x(q, v) = sum_k v_k T_k (C_x is linear in v).

        With Gamma_l the Christoffel matrices (C(q, qd) = sum_l Gamma_l qd_l) and qd = J^-1 v:
        T_k = sum_l N_l (J^-1)_lk,  N_l = J^-T (Gamma_l - H J^-1 dJ/dq_l) J^-1.
        """
        n = self.n
        J = self.J(q)
        Jinv = la.scale(la.adjugate(J), 1 / la.det(J))
        JinvT = la.transpose(Jinv)
        dH = self.dH(q)
        H = self.H(q)
        dJ = self.dJ(q)
        HJinv = la.matmul(H, Jinv)
        N = []
        for l in range(n):
            G = [
                [(dH[l][i][j] + dH[j][i][l] - dH[i][j][l]) * 0.5 for j in range(n)]
                for i in range(n)
            ]
            M = la.sub(G, la.matmul(HJinv, dJ[l]))
            N.append(la.matmul(JinvT, la.matmul(M, Jinv)))
        return [reduce(la.add, (la.scale(N[l], Jinv[l][k]) for l in range(n))) for k in range(n)]


_MODELS: dict[int, tuple[Robot, ArbModel]] = {}


def arb_model(robot: Robot) -> ArbModel:
    """The :class:`ArbModel` of ``robot``, built once per robot object."""
    hit = _MODELS.get(id(robot))
    if hit is None or hit[0] is not robot:
        if len(_MODELS) > 8:
            _MODELS.clear()
        hit = _MODELS[id(robot)] = (robot, ArbModel(robot))
    return hit[1]
