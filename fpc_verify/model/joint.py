"""The joint-space model (1) of a robot, symbolic: H(q), F, g(q), x(q), J = dx/dq.

What the trusted re-checks of a certificate rest on. C(q, qdot) (Christoffel symbols), Jdot,
Hdot, the task-space model (3) and the numeric evaluators live in
:mod:`fpc_verify.model.symbolic`, imported only when one of them is asked for.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import sympy as sp

from fpc_verify.model.robot import Robot


@dataclass(frozen=True)
class JointModel:
    """Joint-space model (1) of a :class:`~fpc_verify.model.robot.Robot`, all symbolic.

    ``q``, ``qd``, ``H``, ``F``, ``g`` and ``x`` are the robot's; ``C``, ``J``, ``Jdot`` and
    ``Hdot`` are derived from them.
    """

    robot: Robot

    @cached_property
    def C(self) -> sp.Matrix:
        """C(q, qdot) by Christoffel symbols of H (never the file's copy)."""
        from fpc_verify.model.symbolic import christoffel_C

        return christoffel_C(self.H, self.q, self.qd)

    @cached_property
    def J(self) -> sp.Matrix:
        """Analytical Jacobian J = dx/dq (m x n)."""
        return self.x.jacobian(self.q)

    def __getattr__(self, name: str):
        # q, qd, H, F, g, x are the robot's; Jdot = dJ/dt and Hdot = dH/dt are computed (once)
        # on first use, by model/symbolic.py (a recheck never asks for them)
        if name in ("q", "qd", "H", "F", "g", "x"):
            return getattr(self.robot, name)
        if name not in ("Jdot", "Hdot"):
            raise AttributeError(f"'JointModel' object has no attribute {name!r}")
        from fpc_verify.model.symbolic import time_derivative

        self.__dict__[name] = time_derivative(getattr(self, name[0]), self.q, self.qd)
        return self.__dict__[name]
