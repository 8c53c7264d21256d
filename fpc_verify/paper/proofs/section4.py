"""Section 4, (38)-(41): bounded control actions with the bounded environment (5).

Setting: J (m x m symbols, m = n), u = J^T u_x (Assumption 4), g_x = J^-T g (section 2), the
saturations of :mod:`._setting`, and symbols T_i, B_gi, B_Ji (Assumption 1, Properties 2, 3).

Found: (39) adds the m-vector g_x to the scalar J_i^T u_FPD; read componentwise it is false.
The correct row is u_i = (J^T u_FPD)_i + g_i(q), since J^T g_x = g. With that, (41) => (40) =>
|u_i| < T_i is checked by exact certificates (triangle and Cauchy-Schwarz terms). The guarantee
holds under (5); Proposition 1 needs (4): both describe the loop only while s_e stays linear
(step P1.11e).
"""

from __future__ import annotations

import math
import random
from fractions import Fraction
from functools import cache

import sympy as sp

from fpc_verify.paper.proof import Outcome, Step
from fpc_verify.paper.proofs._checks import LOGIC, argument, certificate, identity, model, show

TITLE = "Section 4: bounded actions (38)-(41)"
ORDER = 5
CONCLUSION = ("S4.final",)
ENV5 = "Assumption 3: f_e = s_e(K_e (x - x_e)), |s_ej| <= M_ej (5)"


class _S4:
    """Explicit (m) or display (m = None) objects of section 4."""

    def __init__(self, m: int | None):
        self.explicit = m is not None
        if m is None:
            k = sp.Symbol("m", integer=True, positive=True)
            self.J = sp.MatrixSymbol("J", k, k)
            self.uF, self.g, self.gx = (sp.MatrixSymbol(n, k, 1) for n in ("u_FPD", "g", "g_x"))
            self.i = sp.Symbol("i")
            return
        c = model(m)
        self.c, self.m = c, m
        self.J = sp.Matrix(m, m, lambda i, j: sp.Symbol(f"j{i + 1}{j + 1}", real=True))
        self.g = sp.Matrix([sp.Symbol(f"g{i + 1}", real=True) for i in range(m)])
        self.gx = self.J.T.adjugate() * self.g / self.J.det()  # g_x = J^-T g
        self.uF = -c.sF - c.sP - c.sD + c.se  # (38)
        self.T = [sp.Symbol(f"T{i + 1}", positive=True) for i in range(m)]
        self.Bg = [sp.Symbol(f"B_g{i + 1}", positive=True) for i in range(m)]
        self.BJ = [sp.Symbol(f"B_J{i + 1}", positive=True) for i in range(m)]
        self.MF, self.MP, self.MD, self.Me = (
            [sp.Symbol(f"M_{t}{j + 1}", positive=True) for j in range(m)] for t in "FPDe"
        )
        self.UM = sp.sqrt(
            sum((self.MF[j] + self.MP[j] + self.MD[j] + self.Me[j]) ** 2 for j in range(m))
        )

    def row(self, i):
        """(J^T)_i as a column vector: the J_i^T of (39)-(41)."""
        return self.J[:, i]


@cache
def _ctx(m):
    return _S4(m)


def _ctx_of(c):
    return _ctx(c.m) if getattr(c, "explicit", False) else _S4(None)


def _sample(s: _S4, rng: random.Random) -> dict:
    """A valid point: J, g, bounded saturations (M = 1), B_g >= |g|, B_J >= ||J_i||, T by (41)."""
    v = s.c.sample(rng)
    q = lambda lo, hi: Fraction(rng.randint(lo * 8, hi * 8), 8)  # noqa: E731
    for e in s.J:
        v[e] = q(-2, 2)
    for e in s.g:
        v[e] = q(-3, 3)
    for j in range(s.m):
        for M in (s.MF, s.MP, s.MD, s.Me):
            v[M[j]] = Fraction(1)  # the witness saturations are bounded by 1
    UM2 = sum((v[s.MF[j]] + v[s.MP[j]] + v[s.MD[j]] + v[s.Me[j]]) ** 2 for j in range(s.m))
    UM_up = Fraction(math.isqrt(math.ceil(UM2 * 10**4)) + 1, 100)  # >= sqrt(UM2)
    for i in range(s.m):
        v[s.Bg[i]] = abs(v[s.g[i]]) + q(0, 1)
        v[s.BJ[i]] = (sum(v[e] ** 2 for e in s.row(i)) + 1) / 2  # >= ||J_i|| (AM-GM)
        v[s.T[i]] = v[s.Bg[i]] + v[s.BJ[i]] * UM_up + q(0, 2) + Fraction(1, 8)
    return v


def steps() -> list[Step]:
    n = lambda v: sp.sqrt(sum(e**2 for e in v))  # noqa: E731

    def f38(c):
        s = _ctx_of(c)
        if not s.explicit:
            return sp.MatrixSymbol("u_x", sp.Symbol("m"), 1), "==", s.uF + s.gx
        cc = s.c
        u_x = cc.u_x.xreplace({cc.f_e[j]: cc.se[j] for j in range(s.m)})  # (7) with (5)
        return u_x, "==", s.uF + cc.g_x

    def f39(c, fixed):
        s = _ctx_of(c)
        if not s.explicit:
            return (
                sp.Symbol("u_i"),
                "==",
                sp.Symbol("(J^T*u_FPD)_i + g_i" if fixed else "J_i^T*u_FPD + g_x"),
            )
        u = s.J.T * (s.uF + s.gx)  # u = J^T u_x
        rhs = s.J.T * s.uF + (s.g if fixed else s.gx)
        return u, "==", rhs

    def f40(c):
        s = _ctx_of(c)
        if not s.explicit:
            return sp.Symbol("|u_i|"), "<", sp.Symbol("T_i")
        a = (s.row(0).T * s.uF)[0, 0]
        return sp.Abs(a + s.g[0]), "<=", s.T[0]

    def t40(c):
        s = _ctx_of(c)
        a = (s.row(0).T * s.uF)[0, 0]
        return [
            (1, s.T[0] - s.Bg[0] - n(s.row(0)) * n(s.uF), "(40): ||J_i^T|| ||u_FPD|| < T_i - B_gi"),
            (1, s.Bg[0] - sp.Abs(s.g[0]), "Property 2: |g_i| <= B_gi"),
            (1, n(s.row(0)) * n(s.uF) - sp.Abs(a), "Cauchy-Schwarz"),
            (1, sp.Abs(a) + sp.Abs(s.g[0]) - sp.Abs(a + s.g[0]), "triangle inequality"),
        ]

    def f41(c):
        s = _ctx_of(c)
        if not s.explicit:
            return sp.Symbol("||J_i^T|| ||u_FPD||"), "<", sp.Symbol("T_i - B_gi")
        return n(s.row(0)) * n(s.uF), "<=", s.T[0] - s.Bg[0]

    def t41(c):
        s = _ctx_of(c)
        return [
            (s.BJ[0], (s.T[0] - s.Bg[0]) / s.BJ[0] - s.UM, "(41): U_M < u_M <= (T_i - B_gi)/B_Ji"),
            (s.BJ[0], s.UM - n(s.uF), "S4.comp: |u_FPD,j| <= M_Fj + M_Pj + M_Dj + M_ej"),
            (n(s.uF), s.BJ[0] - n(s.row(0)), "Property 3: ||J_i^T|| <= B_Ji"),
        ]

    def fcomp(c):
        s = _ctx_of(c)
        if not s.explicit:
            return sp.Symbol("|u_FPD,j|"), "<=", sp.Symbol("M_Fj + M_Pj + M_Dj + M_ej")
        return sp.Abs(s.uF[0]), "<=", s.MF[0] + s.MP[0] + s.MD[0] + s.Me[0]

    def tcomp(c):
        s, cc = _ctx_of(c), _ctx_of(c).c
        parts = (cc.sF[0], cc.sP[0], cc.sD[0], cc.se[0])
        Ms = (s.MF[0], s.MP[0], s.MD[0], s.Me[0])
        return [
            (1, M - sp.Abs(p), "Definition 1 (b): |sigma| <= M")
            for M, p in zip(Ms, parts, strict=True)
        ] + [(1, sum(sp.Abs(p) for p in parts) - sp.Abs(s.uF[0]), "triangle inequality")]

    smp = lambda c, rng: _sample(_ctx(c.m), rng)  # noqa: E731
    return [
        Step(
            "S4.38",
            "(38)",
            "identity",
            "u_x = u_FPD + g_x with the environment (5)",
            show(f38),
            lambda: identity(f38),
            assumes=(ENV5, "the measured f_e is the true f_e"),
        ),
        Step(
            "S4.39",
            "(39)",
            "identity",
            "u_i = J_i^T u_FPD + g_x as printed (read componentwise: + g_x,i)",
            show(lambda c: f39(c, False)),
            lambda: _typed(identity(lambda c: f39(c, False))),
            assumes=("det J != 0",),
            uses=("S4.38",),
        ),
        Step(
            "S4.39c",
            "(39)",
            "identity",
            "u_i = (J^T u_FPD)_i + g_i(q), since J^T g_x = g",
            show(lambda c: f39(c, True)),
            lambda: identity(lambda c: f39(c, True)),
            assumes=("det J != 0 (g_x = J^-T g)",),
            corrects="S4.39",
            printed=False,
            uses=("S4.38",),
        ),
        Step(
            "S4.comp",
            "(41)",
            "inequality",
            "|u_FPD,j| <= M_Fj + M_Pj + M_Dj + M_ej (bounded saturations)",
            show(fcomp),
            lambda: certificate(fcomp, tcomp, sampler=smp),
            assumes=(ENV5, "bounded GSFs (Definition 1 (b))"),
        ),
        Step(
            "S4.40",
            "(40)",
            "implication",
            "(40) ||J_i^T|| ||u_FPD|| < T_i - B_gi implies |u_i| < T_i",
            show(f40),
            lambda: certificate(f40, t40, sampler=smp),
            assumes=("Property 2 (B_gi)", "(40)"),
            uses=("S4.39c",),
        ),
        Step(
            "S4.41",
            "(41)",
            "implication",
            "(41) implies (40) for every i",
            show(f41),
            lambda: certificate(f41, t41, sampler=smp),
            assumes=("Property 3 (B_Ji)", "(41)"),
            uses=("S4.comp",),
        ),
        Step(
            "S4.final",
            "(41)",
            "implication",
            "(41) keeps every |u_i| < T_i: no actuator saturation (2), so tau = J^T u_x",
            lambda: sp.Implies(sp.Symbol("(41)"), sp.Symbol("|u_i| < T_i for all i")),
            argument(
                "(41) => (40) (S4.41) => |u_i| < T_i (S4.40, with S4.39c); valid for every q when "
                "the joints "
                "are revolute (Properties 2, 3 hold on R^n); it supplies Proposition 1's 'no input "
                "saturation' only while the environment is (4) too, i.e. s_e linear (P1.11e)"
            ),
            assumes=(ENV5, "Properties 2, 3", "T_i > B_gi (Assumption 1)"),
            uses=("S4.39c", "S4.40", "S4.41"),
            cites=LOGIC,
        ),
    ]


def _typed(out: Outcome) -> Outcome:
    if out.status != "refuted":
        return out
    return Outcome(
        out.status,
        "as printed, (39) adds the m-vector g_x to a scalar; componentwise: " + out.evidence,
        out.method,
    )
