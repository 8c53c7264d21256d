"""Symbolic joint- and task-space models of a robot, with numeric evaluators at the edge.

:class:`JointModel` holds eq. (1): H(q), C(q, qdot) from the Christoffel symbols of H, F, g(q),
the direct kinematics x(q), J = dx/dq and Jdot. :class:`TaskModel` holds eq. (3):

    H_x = J^-T H J^-1,   C_x = (J^-T C - H_x Jdot) J^-1,   F_x = J^-T F J^-1,   g_x = J^-T g,

written with the adjugate and determinant of J (J^-1 = adj J / det J) so that each is a
polynomial-in-trig numerator over a power of det J, exact and compact; valid where det J != 0.

Numbers enter only in :func:`compile_matrix` / :class:`NumericModel`, which lambdify each model
once into numpy functions vectorised over a batch of configurations.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy as sp
from sympy.polys.polyerrors import BasePolynomialError

from fpc_verify.errors import InputError
from fpc_verify.model.joint import JointModel  # noqa: F401 (re-exported: the model (1))
from fpc_verify.model.robot import Robot


def christoffel_C(H: sp.Matrix, q: Sequence[sp.Symbol], qd: Sequence[sp.Symbol]) -> sp.Matrix:
    """Coriolis/centripetal matrix from the Christoffel symbols of the first kind of H.

    C_ij = sum_k c_ijk qd_k with c_ijk = (dH_ij/dq_k + dH_ik/dq_j - dH_jk/dq_i) / 2. This is the
    choice for which Hdot - 2C is skew-symmetric (the joint-space fact Appendix A relies on).
    """
    n = len(q)
    fast = _christoffel_fourier(H, q, qd)
    if fast is not None:
        return fast
    dH = [H.diff(qk) for qk in q]
    C = sp.zeros(n, n)
    for i in range(n):
        for j in range(n):
            C[i, j] = sp.expand(
                sum((dH[k][i, j] + dH[j][i, k] - dH[i][j, k]) * qd[k] for k in range(n)) / 2
            )
    return C


def _christoffel_fourier(H: sp.Matrix, q, qd) -> sp.Matrix | None:
    """The same C with H in exact Fourier form (:mod:`fpc_verify.model.fourier`): each c_ijk is
    a short sum of waves, and C_ij = sum_k c_ijk qd_k. None unless H is already written in that
    form (as the DH and URDF models are), so that C and H = C + C^T - Hdot keep one form."""
    from fpc_verify.model.fourier import Basis, TrigMatrix

    n = len(q)
    try:
        basis = Basis.for_expressions(list(H), angles=q)
        if basis.domain.is_EX:
            return None
        Ht = TrigMatrix.convert(basis, H)
        if any(sp.expand(Ht[i, j].as_expr() - H[i, j]) != 0 for i in range(n) for j in range(n)):
            return None
    except (ValueError, TypeError, ArithmeticError, NotImplementedError, BasePolynomialError):
        return None
    dH = [[[Ht[i, j].diff(qk) for j in range(n)] for i in range(n)] for qk in q]
    half = basis.domain.convert(sp.Rational(1, 2))
    C = sp.zeros(n, n)
    for i in range(n):
        for j in range(n):
            terms = []
            for k in range(n):
                c = (dH[k][i][j] + dH[j][i][k] - dH[i][j][k]).scale(half)
                if c.terms:
                    terms.append(c.as_expr() * qd[k])
            C[i, j] = sp.Add(*terms)
    return C


def time_derivative(M: sp.Matrix, q, qd) -> sp.Matrix:
    """d/dt M(q) = sum_k dM/dq_k qd_k."""
    return sum((M.diff(qk) * qdk for qk, qdk in zip(q, qd, strict=True)), sp.zeros(*M.shape))


@dataclass(frozen=True)
class TaskModel:
    """Task-space model (3) of a non-redundant robot (m = n), valid where det J != 0.

    The ``*_num`` attributes are numerators over ``detJ**k``: ``H_x = H_x_num / detJ**2``,
    ``C_x = C_x_num / detJ**3``, ``F_x = F_x_num / detJ**2``, ``g_x = g_x_num / detJ``.
    """

    joint: JointModel

    def __post_init__(self):
        r = self.joint.robot
        if r.m != r.n:
            raise InputError(
                r.source,
                "kinematics.x",
                f"task dimension m = {r.m} differs from n = {r.n} joints: the task-space "
                "model (3) needs a square J (redundant robots are not supported)",
            )

    @cached_property
    def _fourier(self):
        """detJ, adj J, H_x_num, F_x_num, g_x_num and C_x_num in exact Fourier form
        (:mod:`fpc_verify.model.fourier`), or None when x(q) is not a trigonometric polynomial
        (ZYX angles are atan2 of one) or a coefficient has no exact domain.

        Linearised as they are formed, the products stay short sums of sin/cos of integer
        combinations of q, where expanding them in sympy takes minutes already for n = 3.
        """
        from fpc_verify.model.fourier import Basis, TrigMatrix, determinant_and_adjugate

        jm = self.joint
        mats = [jm.J, jm.H, jm.F, jm.g, jm.C, jm.Jdot]
        try:
            basis = Basis.for_expressions((e for M in mats for e in M), angles=jm.q)
            J, H, F, g, C, Jd = (TrigMatrix.convert(basis, M) for M in mats)
        except (ValueError, TypeError, ArithmeticError, NotImplementedError, BasePolynomialError):
            return None  # not a trigonometric polynomial: the sympy route below
        if basis.domain.is_EX:
            return None
        det, adj = determinant_and_adjugate(J)
        adjT = adj.T()
        Hx = adjT * H * adj
        Hx_expr = Hx.as_matrix()
        # C_x's numerator stays a product of short factors: expanded it is ~1e6 characters
        Cx = det.as_expr() * (adjT * C * adj).as_matrix() - Hx_expr * (Jd * adj).as_matrix()
        return {
            "detJ": det.as_expr(),
            "adjJ": adj.as_matrix(),
            "H_x_num": Hx_expr,
            "F_x_num": (adjT * F * adj).as_matrix(),
            "g_x_num": (adjT * g).as_matrix(),
            "C_x_num": Cx,
        }

    @cached_property
    def detJ(self) -> sp.Expr:
        if self._fourier is not None:
            return self._fourier["detJ"]
        return sp.expand(self.joint.J.det(method="berkowitz"))

    @cached_property
    def adjJ(self) -> sp.Matrix:
        if self._fourier is not None:
            return self._fourier["adjJ"]
        return self.joint.J.adjugate().applyfunc(sp.expand)

    @cached_property
    def H_x_num(self) -> sp.Matrix:
        if self._fourier is not None:
            return self._fourier["H_x_num"]
        a = self.adjJ
        return (a.T * self.joint.H * a).applyfunc(sp.expand)

    @cached_property
    def F_x_num(self) -> sp.Matrix:
        if self._fourier is not None:
            return self._fourier["F_x_num"]
        a = self.adjJ
        return (a.T * self.joint.F * a).applyfunc(sp.expand)

    @cached_property
    def g_x_num(self) -> sp.Matrix:
        if self._fourier is not None:
            return self._fourier["g_x_num"]
        return (self.adjJ.T * self.joint.g).applyfunc(sp.expand)

    @cached_property
    def C_x_num(self) -> sp.Matrix:
        # (J^-T C - H_x Jdot) J^-1 = [det * adj^T C adj - (adj^T H adj) Jdot adj] / det^3
        if self._fourier is not None:
            return self._fourier["C_x_num"]
        # Kept as a product, not expanded: expanded, the 3-DOF arm's C_x has ~1e5 operations.
        a, jm = self.adjJ, self.joint
        return self.detJ * (a.T * jm.C * a) - self.H_x_num * (jm.Jdot * a)

    @property
    def H_x(self) -> sp.Matrix:
        return self.H_x_num / self.detJ**2

    @property
    def C_x(self) -> sp.Matrix:
        return self.C_x_num / self.detJ**3

    @property
    def F_x(self) -> sp.Matrix:
        return self.F_x_num / self.detJ**2

    @property
    def g_x(self) -> sp.Matrix:
        return self.g_x_num / self.detJ


def compile_matrix(M: sp.Matrix, args: Sequence[sp.Symbol]) -> Callable[..., np.ndarray]:
    """Lambdify a matrix once into ``f(*arrays) -> ndarray of shape (*batch, rows, cols)``.

    Constant entries are broadcast, so the result always has the batch shape of the inputs.
    """
    rows, cols = M.shape
    f = sp.lambdify(list(args), list(M), modules="numpy", cse=True)

    def evaluate(*arrays):
        arrays = [np.asarray(a, dtype=float) for a in arrays]
        shape = np.broadcast_shapes(*(a.shape for a in arrays)) if arrays else ()
        out = np.empty((*shape, rows * cols))
        for k, v in enumerate(f(*arrays)):
            out[..., k] = v
        return out.reshape(*shape, rows, cols)

    return evaluate


class NumericModel:
    """Numeric evaluators of a robot's joint and task models, compiled once.

    Every method takes ``q`` of shape ``(..., n)`` (and ``qd`` alike) in radians and returns
    arrays with the same leading batch shape.

    Examples
    --------
    >>> from fpc_verify.model.robot import load_robot
    >>> num = NumericModel(load_robot("robots/scara.toml"))
    >>> num.x([np.pi / 4, -58 * np.pi / 180]).round(4).tolist()
    [0.486, -0.1341]
    """

    def __init__(self, robot: Robot, task: bool = True):
        self.robot = robot
        # Numbers first, then the model: substituting into the finished C_x is far slower.
        self.joint = JointModel(robot.substituted())
        q, qd = list(robot.q), list(robot.qd)
        jm = self.joint
        self._H = compile_matrix(jm.H, q)
        self._C = compile_matrix(jm.C, q + qd)
        self._g = compile_matrix(jm.g, q)
        self._F = compile_matrix(jm.F, q)
        self._x = compile_matrix(jm.x, q)
        self._J = compile_matrix(jm.J, q)
        self._Jdot = compile_matrix(jm.Jdot, q + qd)
        self.task = TaskModel(jm) if task else None
        # x(q) not a trigonometric polynomial (ZYX angles: atan2): the symbolic (3) of a 6-joint
        # arm is out of reach, so the task-space model is evaluated from J, H, C, g numerically
        self._numeric_task = self.task is not None and self.task._fourier is None
        if self.task is not None and not self._numeric_task:
            tm = self.task
            self._det = compile_matrix(sp.Matrix([tm.detJ]), q)
            self._Hx = compile_matrix(tm.H_x_num, q)
            self._Cx = compile_matrix(tm.C_x_num, q + qd)
            self._Fx = compile_matrix(tm.F_x_num, q)
            self._gx = compile_matrix(tm.g_x_num, q)

    def _split(self, q):
        q = np.asarray(q, dtype=float)
        return [q[..., i] for i in range(q.shape[-1])]

    def H(self, q):
        return self._H(*self._split(q))

    def C(self, q, qd):
        return self._C(*self._split(q), *self._split(qd))

    def g(self, q):
        return self._g(*self._split(q))[..., 0]

    def F(self, q=None):
        q = np.zeros(self.robot.n) if q is None else q
        return self._F(*self._split(q))

    def x(self, q):
        return self._x(*self._split(q))[..., 0]

    def J(self, q):
        return self._J(*self._split(q))

    def Jdot(self, q, qd):
        return self._Jdot(*self._split(q), *self._split(qd))

    def _Jinv(self, q):
        return np.linalg.inv(self.J(q))

    def detJ(self, q):
        if self._numeric_task:
            return np.linalg.det(self.J(q))
        return self._det(*self._split(q))[..., 0, 0]

    def H_x(self, q):
        if self._numeric_task:
            Ji = self._Jinv(q)
            return np.swapaxes(Ji, -1, -2) @ self.H(q) @ Ji
        return self._Hx(*self._split(q)) / self.detJ(q)[..., None, None] ** 2

    def C_x(self, q, qd):
        if self._numeric_task:
            Ji = self._Jinv(q)
            inner = self.C(q, qd) - self.H(q) @ Ji @ self.Jdot(q, qd)
            return np.swapaxes(Ji, -1, -2) @ inner @ Ji
        return self._Cx(*self._split(q), *self._split(qd)) / self.detJ(q)[..., None, None] ** 3

    def F_x(self, q):
        if self._numeric_task:
            Ji = self._Jinv(q)
            return np.swapaxes(Ji, -1, -2) @ self.F(q) @ Ji
        return self._Fx(*self._split(q)) / self.detJ(q)[..., None, None] ** 2

    def g_x(self, q):
        if self._numeric_task:
            Ji = self._Jinv(q)
            return np.einsum("...ji,...j->...i", Ji, self.g(q))
        return self._gx(*self._split(q))[..., 0] / self.detJ(q)[..., None]
