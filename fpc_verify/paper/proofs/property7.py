"""Property 7 and Appendix A, (53)-(61): Hdot_x = C_x + C_x^T, xdot^T(Hdot_x - 2C_x)xdot = 0.

Setting: J (m x m, entries j_ab) with time derivative Jd (jd_ab), joint inertia H symmetric with
derivative Hd, and C = Hd/2 + S with S skew: every C with Hdot = C + C^T has this form, so an
identity proved for all S is proved for every such C. J^-1 is adj(J)/det(J): every step assumes
det J != 0 (the paper: "valid when the robot is away from singular configurations").

Added steps: (i) the paper takes Hdot = C + C^T from [41] for the C of (1); that holds for the
Christoffel C only (checked here for m = n = 2, 3 from symbolic partial derivatives of H), not for
every C with the same C(q, qdot) qdot -- the robot checks test each robot file's C; (ii) the
symmetry C_x(q, v) w = C_x(q, w) v that the bound (34) needs (see proposition1).
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from fpc_verify.paper.proof import Step
from fpc_verify.paper.proofs._checks import identity, show, show_all

TITLE = "Property 7 / Appendix A"
ORDER = 1
CONCLUSION = ("A.P7",)
NONSINGULAR = "det J(q) != 0 (away from singular configurations)"
CHRISTOFFEL = "Hdot = C + C^T (C from the Christoffel symbols of H)"


class _A:
    """Explicit (m) or display (m = None) matrices of Appendix A."""

    def __init__(self, m: int | None):
        self.explicit = m is not None
        if m is None:
            k = sp.Symbol("m", integer=True, positive=True)
            M = lambda n: sp.MatrixSymbol(n, k, k)  # noqa: E731
            self.J, self.Jd, self.H, self.Hd, self.C = M("J"), M("Jdot"), M("H"), M("Hdot"), M("C")
            self.Jinv = self.J.I
            self.dJinv, self.dJinvT = M("d(J^-1)/dt"), M("d(J^-T)/dt")
            self.Hx, self.Hxd = M("H_x"), M("Hdot_x")
            self.v = sp.MatrixSymbol("xdot", k, 1)
            self.Cx = M("C_x")
            self.Cgen = M("C")
            return
        sym = lambda n, i, j: sp.Symbol(f"{n}{i + 1}{j + 1}", real=True)  # noqa: E731
        self.J = sp.Matrix(m, m, lambda i, j: sym("j", i, j))
        self.Jd = sp.Matrix(m, m, lambda i, j: sym("jd", i, j))
        self.H = sp.Matrix(m, m, lambda i, j: sym("H", min(i, j), max(i, j)))
        self.Hd = sp.Matrix(m, m, lambda i, j: sym("Hd", min(i, j), max(i, j)))
        S = sp.Matrix(
            m,
            m,
            lambda i, j: 0 if i == j else (1 if i < j else -1) * sym("S", min(i, j), max(i, j)),
        )
        self.C = self.Hd / 2 + S
        self.Cgen = sp.Matrix(m, m, lambda i, j: sym("c", i, j))  # an arbitrary C
        det = self.J.det()
        adj = self.J.adjugate()
        rates = {self.J[i, j]: self.Jd[i, j] for i in range(m) for j in range(m)}
        rates |= {self.H[i, j]: self.Hd[i, j] for i in range(m) for j in range(i, m)}
        self.rates = rates
        # derivatives of the polynomial blocks (adj J, det J), then quotient rule: H_x' is computed
        # from adj, det and H, independently of the matrix product rule (53) asserts
        adjd, detd = self.ddt(adj), self.ddt(sp.Matrix([det]))[0]
        self.Jinv = adj / det
        self.dJinv = adjd / det - adj * detd / det**2
        self.dJinvT = self.dJinv.T
        self.Hx = self.Jinv.T * self.H * self.Jinv
        N = adj.T * self.H * adj
        self.Hxd = (
            adjd.T * self.H * adj + adj.T * self.Hd * adj + adj.T * self.H * adjd
        ) / det**2 - 2 * N * detd / det**3
        self.Cx = (self.Jinv.T * self.C - self.Hx * self.Jd) * self.Jinv  # (3)
        self.v = sp.Matrix([sp.Symbol(f"v{i + 1}", real=True) for i in range(m)])

    def ddt(self, M):
        return M.applyfunc(
            lambda e: sum((sp.diff(e, s) * r for s, r in self.rates.items()), sp.Integer(0))
        )

    def Cx_of(self, C):
        return (self.Jinv.T * C - self.Hx * self.Jd) * self.Jinv


@cache
def _ctx(m):
    return _A(m)


def _rel(f):
    """Turn ``f(a) -> (lhs, op, rhs)`` into a formula usable by identity() (wants a Model-like)."""
    return lambda c: f(_ctx(c.m) if hasattr(c, "kF") else _A(None))


def _f53(a):
    return (
        a.Hxd,
        "==",
        a.dJinvT * a.H * a.Jinv + a.Jinv.T * a.Hd * a.Jinv + a.Jinv.T * a.H * a.dJinv,
    )


def _f54(a):
    return (
        a.J * a.dJinv + a.Jd * a.Jinv,
        "==",
        sp.ZeroMatrix(*a.J.shape) if not a.explicit else sp.zeros(*a.J.shape),
    )


def _f55(a):
    return a.dJinv, "==", -a.Jinv * a.Jd * a.Jinv


def _f56(a):
    return a.dJinvT, "==", -a.Jinv.T * a.Jd.T * a.Jinv.T


def _f57(a):
    return a.Hxd, "==", -a.Jinv.T * a.Jd.T * a.Hx + a.Jinv.T * a.Hd * a.Jinv - a.Hx * a.Jd * a.Jinv


def _f58a(a):
    return (
        a.Cx + a.Cx.T,
        "==",
        a.Jinv.T * a.C * a.Jinv
        - a.Hx * a.Jd * a.Jinv
        + a.Jinv.T * a.C.T * a.Jinv
        - a.Jinv.T * a.Jd.T * a.Hx.T,
    )


def _f58b(a):
    return (
        a.Cx + a.Cx.T,
        "==",
        a.Jinv.T * a.Hd * a.Jinv - a.Hx * a.Jd * a.Jinv - a.Jinv.T * a.Jd.T * a.Hx,
    )


def _f58h(a):
    return a.Hd, "==", a.Cgen + a.Cgen.T


def _fP7a(a):
    return a.Hxd, "==", a.Cx + a.Cx.T


def _f59(a):
    return (
        a.Cx.T - a.Cx,
        "==",
        a.Jinv.T * a.C.T * a.Jinv
        - a.Jinv.T * a.Jd.T * a.Hx.T
        - a.Jinv.T * a.C * a.Jinv
        + a.Hx * a.Jd * a.Jinv,
    )


def _f60(a):
    return (
        -(a.Cx.T - a.Cx).T,
        "==",
        -a.Jinv.T * a.C * a.Jinv
        + a.Hx * a.Jd * a.Jinv
        + a.Jinv.T * a.C.T * a.Jinv
        - a.Jinv.T * a.Jd.T * a.Hx.T,
    )


def _f5960(a):
    return a.Cx.T - a.Cx, "==", -(a.Cx.T - a.Cx).T


def _q(a, M):
    return (a.v.T * M * a.v)[0, 0] if a.explicit else sp.Symbol(f"({sp.sstr(a.v.T * M * a.v)})")


def _f61_1(a):
    return _q(a, a.Hxd - 2 * a.Cx), "==", _q(a, a.Cx + a.Cx.T - 2 * a.Cx)


def _f61_3(a):
    return _q(a, a.Cx.T - a.Cx), "==", -_q(a, (a.Cx.T - a.Cx).T)


def _f61_4(a):
    return -_q(a, (a.Cx.T - a.Cx).T), "==", sp.Integer(0)


def _fP7b(a):
    return _q(a, a.Hxd - 2 * a.Cx), "==", sp.Integer(0)


# -- Christoffel C (joint space), from symbolic partial derivatives of H --------------------------


@cache
def _christoffel(n: int):
    qd = sp.Matrix([sp.Symbol(f"qd{i + 1}", real=True) for i in range(n)])
    dH = [
        sp.Matrix(
            n,
            n,
            lambda i, j, k=k: sp.Symbol(f"dH{k + 1}_{min(i, j) + 1}{max(i, j) + 1}", real=True),
        )
        for k in range(n)
    ]  # dH[k] = dH/dq_k, symmetric
    C = sp.Matrix(
        n,
        n,
        lambda i, j: sum((dH[k][i, j] + dH[j][i, k] - dH[i][j, k]) * qd[k] for k in range(n)) / 2,
    )
    Hd = sum((dH[k] * qd[k] for k in range(n)), sp.zeros(n, n))
    return qd, dH, C, Hd


def _fchr(c):
    if not hasattr(c, "kF"):
        return (
            sp.MatrixSymbol("Hdot", *(sp.Symbol("n"),) * 2),
            "==",
            sp.MatrixSymbol("C_chr", *(sp.Symbol("n"),) * 2)
            + sp.MatrixSymbol("C_chr", *(sp.Symbol("n"),) * 2).T,
        )
    _, _, C, Hd = _christoffel(c.m)
    return Hd, "==", C + C.T


def _fsym(c):
    """C_x(q, v) w = C_x(q, w) v for the Christoffel C and J = dx/dq (symmetric Hessians of x)."""
    if not hasattr(c, "kF"):
        return sp.Symbol("C_x(q, v)*w"), "==", sp.Symbol("C_x(q, w)*v")
    n = c.m
    a = _ctx(n)
    _, dH, _, _ = _christoffel(n)
    # dJ[k][i, l] = d J_il / d q_k = d^2 x_i / dq_k dq_l: symmetric in (k, l)
    dJ = [
        sp.Matrix(
            n, n, lambda i, l, k=k: sp.Symbol(f"x{i + 1}_{min(k, l) + 1}{max(k, l) + 1}", real=True)
        )
        for k in range(n)
    ]
    H = a.H  # the same symbols as the dH entries refer to (values at the same q)

    def Cq(qdot):
        return sp.Matrix(
            n,
            n,
            lambda i, j: (
                sum((dH[k][i, j] + dH[j][i, k] - dH[i][j, k]) * qdot[k] for k in range(n)) / 2
            ),
        )

    def Cx(vel):
        qdot = a.Jinv * vel
        Jd = sum((dJ[k] * qdot[k] for k in range(n)), sp.zeros(n, n))
        Hx = a.Jinv.T * H * a.Jinv
        return (a.Jinv.T * Cq(qdot) - Hx * Jd) * a.Jinv

    v = sp.Matrix([sp.Symbol(f"v{i + 1}", real=True) for i in range(n)])
    w = sp.Matrix([sp.Symbol(f"w{i + 1}", real=True) for i in range(n)])
    return Cx(v) * w, "==", Cx(w) * v


def steps() -> list[Step]:
    def S(i, eq, kind, text, f, **kw):
        return Step(i, eq, kind, text, show(_rel(f)), lambda f=f: identity(_rel(f)), **kw)

    ns = (NONSINGULAR,)
    return [
        S(
            "A.53",
            "(53)",
            "identity",
            "product rule for Hdot_x = d/dt(J^-T H J^-1)",
            _f53,
            assumes=ns,
        ),
        S("A.54", "(54)", "identity", "d/dt(J J^-1) = 0 expanded", _f54, assumes=ns),
        S(
            "A.55",
            "(55)",
            "identity",
            "d/dt J^-1 = -J^-1 Jdot J^-1",
            _f55,
            assumes=ns,
            uses=("A.54",),
        ),
        S(
            "A.56",
            "(56)",
            "identity",
            "d/dt J^-T = -J^-T d/dt(J^T) J^-T",
            _f56,
            assumes=ns,
            uses=("A.55",),
        ),
        S(
            "A.57",
            "(57)",
            "identity",
            "(55), (56) substituted into (53)",
            _f57,
            assumes=ns,
            uses=("A.53", "A.55", "A.56"),
        ),
        S(
            "A.58a",
            "(58)",
            "identity",
            "C_x + C_x^T expanded from the definition of C_x in (3)",
            _f58a,
            assumes=ns,
        ),
        Step(
            "A.58h",
            "(58)",
            "identity",
            "Hdot = C + C^T for the C of (1), taken from [41, ch. 4] (printed for any C)",
            show(_rel(_f58h)),
            _explain58h,
            assumes=ns,
        ),
        Step(
            "A.58hc",
            "(58)",
            "identity",
            "Hdot = C + C^T for the C built from the Christoffel symbols of H (n = 2, 3)",
            show(_fchr),
            lambda: identity(_fchr),
            assumes=("C_ij = sum_k (dH_ij/dq_k + dH_ik/dq_j - dH_jk/dq_i) qdot_k / 2",),
            corrects="A.58h",
            printed=False,
        ),
        S(
            "A.58b",
            "(58)",
            "identity",
            "second line of (58), using Hdot = C + C^T and H_x = H_x^T",
            _f58b,
            assumes=(*ns, CHRISTOFFEL),
            uses=("A.58a", "A.58h"),
        ),
        S(
            "A.P7a",
            "(57),(58)",
            "identity",
            "comparing (57) and (58): Hdot_x = C_x + C_x^T",
            _fP7a,
            assumes=(*ns, CHRISTOFFEL),
            uses=("A.57", "A.58b"),
        ),
        S("A.59", "(59)", "identity", "C_x^T - C_x expanded", _f59, assumes=ns),
        S("A.60", "(60)", "identity", "-[C_x^T - C_x]^T expanded", _f60, assumes=ns),
        S(
            "A.5960",
            "(59),(60)",
            "identity",
            "C_x^T - C_x is skew-symmetric (true for any matrix)",
            _f5960,
            uses=("A.59", "A.60"),
        ),
        Step(
            "A.61",
            "(61)",
            "identity",
            "the chain xdot^T[Hdot_x - 2C_x]xdot = ... = 0, line by line",
            show_all(_rel(_f61_1), _rel(_f61_3), _rel(_f61_4)),
            lambda: _chain((_f61_1, _f61_3, _f61_4)),
            assumes=(*ns, CHRISTOFFEL),
            uses=("A.P7a", "A.5960"),
        ),
        Step(
            "A.P7",
            "Property 7",
            "identity",
            "Property 7: Hdot_x = C_x + C_x^T and xdot^T[Hdot_x - 2C_x]xdot = 0 for every xdot",
            show_all(_rel(_fP7a), _rel(_fP7b)),
            lambda: _chain((_fP7a, _fP7b)),
            assumes=(*ns, CHRISTOFFEL),
            uses=("A.P7a", "A.61", "A.58hc"),
        ),
        Step(
            "A.sym",
            "",
            "identity",
            "C_x(q, v) w = C_x(q, w) v: the task-space C_x of (3) is symmetric in its two vector "
            "slots "
            "(needed by the bound (34))",
            show(_fsym),
            lambda: identity(_fsym),
            assumes=(
                *ns,
                "C from the Christoffel symbols of H",
                "J = dx/dq (d^2 x/dq_k dq_l symmetric)",
            ),
            printed=False,
        ),
    ]


def _explain58h():
    from fpc_verify.paper.proofs._checks import explain

    return explain(
        lambda: identity(_rel(_f58h)),
        "[41, ch. 4] proves it for the Christoffel C only; another C "
        "(the same C(q, qdot) qdot is possible) need not satisfy it -- the robot checks test each "
        "file's C",
    )()


def _chain(fs) -> object:
    from fpc_verify.paper.proofs._checks import both

    return both(*(identity(_rel(f)) for f in fs))
