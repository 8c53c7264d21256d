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
    """Joint-space model (1) of a :class:`~fpc_verify.model.robot.Robot`, all symbolic."""

    robot: Robot

    @property
    def q(self):
        return self.robot.q

    @property
    def qd(self):
        return self.robot.qd

    @property
    def H(self) -> sp.Matrix:
        return self.robot.H

    @property
    def F(self) -> sp.Matrix:
        return self.robot.F

    @property
    def g(self) -> sp.Matrix:
        return self.robot.g

    @property
    def x(self) -> sp.Matrix:
        return self.robot.x

    @cached_property
    def C(self) -> sp.Matrix:
        """C(q, qdot) by Christoffel symbols of H (never the file's copy)."""
        from fpc_verify.model.symbolic import christoffel_C

        return christoffel_C(self.H, self.q, self.qd)

    @cached_property
    def J(self) -> sp.Matrix:
        """Analytical Jacobian J = dx/dq (m x n)."""
        return self.x.jacobian(self.q)

    @cached_property
    def Jdot(self) -> sp.Matrix:
        from fpc_verify.model.symbolic import time_derivative

        return time_derivative(self.J, self.q, self.qd)

    @cached_property
    def Hdot(self) -> sp.Matrix:
        from fpc_verify.model.symbolic import time_derivative

        return time_derivative(self.H, self.q, self.qd)
