"""Section 5.1's environment data, checked exactly with the paper's printed numbers.

The surface is the plane through (0.5, 0.35, -0.49) m whose normal is the third column of the
rotation in H_e (43), n = (0, -0.5, 0.866), normal stiffness 2000 N/m. The paper writes
K_e = diag{0, 1000, 1732.05} N/m and f_d = [0, -5, 8.66] N = 10 n.

Found: that K_e is not the stiffness of the plane (2000 n n^T, rank one, not diagonal) and is
not positive definite (Assumption 2); it is 2000 |n_j| written on a diagonal. f_d = 10 n points to
the free side of the surface (x(0) lies on the +n side), so as the f_e of (1) and (4) -- the force
the robot exerts on the environment -- it would pull; only -f_d pushes into the surface, i.e. f_d
is the force the surface exerts on the robot (a sensor's reading).
"""

from __future__ import annotations

import sympy as sp

from fpc_verify.kernel.status import PROVED, REFUTED
from fpc_verify.paper.proof import Outcome, Step

TITLE = "Section 5.1: the surface and the desired force"
ORDER = 6
CONCLUSION = ()

R = sp.Rational
HE = sp.Matrix(
    [[0, -1, 0], [R("0.866"), 0, R("-0.5")], [R("0.5"), 0, R("0.866")]]
)  # (43), rotation
N = HE[:, 2]
P = sp.Matrix([R("0.5"), R("0.35"), R("-0.49")])
KE_PRINTED = sp.diag(0, 1000, R("1732.05"))
K_PLANE = 2000 * N * N.T
F_D = sp.Matrix([0, -5, R("8.66")])
X0 = sp.Matrix([R("0.364"), R("0.627"), R("-0.215")])
XD = sp.Matrix([R("0.307"), R("0.658"), R("-0.335")])


def _eq(a, b, what: str) -> Outcome:
    d = a - b
    if d == sp.zeros(*d.shape) if isinstance(d, sp.MatrixBase) else d == 0:
        return Outcome(
            PROVED, f"{what}: equal exactly (printed decimals as rationals)", "exact arithmetic"
        )
    return Outcome(
        REFUTED,
        f"{what}: differ exactly, difference "
        f"{sp.sstr(d.tolist() if isinstance(d, sp.MatrixBase) else d)}",
        "exact arithmetic",
    )


def _sign(value, want: str, what: str) -> Outcome:
    ok = value > 0 if want == ">" else value < 0
    shown = f"{value}" if value.q == 1 else f"{value} = {float(value):.6g}"
    verdict = "" if ok else f", not {want} 0"
    return Outcome(
        PROVED if ok else REFUTED, f"{what} = {shown} (exact){verdict}", "exact arithmetic"
    )


def steps() -> list[Step]:
    return [
        Step(
            "S5.Ke",
            "(42),(43)",
            "identity",
            "K_e = diag{0, 1000, 1732.05} N/m is the stiffness matrix of the 2000 N/m plane with "
            "normal n of (43)",
            lambda: sp.Eq(
                sp.ImmutableMatrix(KE_PRINTED), sp.ImmutableMatrix(K_PLANE), evaluate=False
            ),
            lambda: _with(
                _eq(KE_PRINTED, K_PLANE, "diag{0, 1000, 1732.05} vs 2000 n n^T"),
                f"2000 n = {sp.sstr(list(2000 * N))}: the printed K_e is 2000 |n_j| on a diagonal",
            ),
            assumes=("n = third column of the rotation of H_e (43)",),
        ),
        Step(
            "S5.KeA2",
            "(42),(43)",
            "definiteness",
            "the printed K_e satisfies Assumption 2 (positive definite)",
            lambda: sp.Gt(sp.Symbol("e_1^T K_e e_1"), 0),
            lambda: _sign(
                (sp.Matrix([[1, 0, 0]]) * KE_PRINTED * sp.Matrix([1, 0, 0]))[0, 0],
                ">",
                "e_1^T K_e e_1",
            ),
            uses=(),
        ),
        Step(
            "S5.fd",
            "section 5.1",
            "identity",
            "f_d = [0, -5, 8.66] N is the normal force 10 n",
            lambda: sp.Eq(sp.ImmutableMatrix(F_D), sp.ImmutableMatrix(10 * N), evaluate=False),
            lambda: _eq(F_D, 10 * N, "f_d vs 10 n"),
        ),
        Step(
            "S5.x0",
            "section 5.1",
            "inequality",
            "x(0) lies on the free (+n) side of the surface",
            lambda: sp.Gt(sp.Symbol("n . (x(0) - p)"), 0),
            lambda: _sign((N.T * (X0 - P))[0, 0], ">", "n . (x(0) - p)"),
        ),
        Step(
            "S5.xd",
            "section 5.1",
            "inequality",
            "x_d lies behind the surface (the robot meets the surface first)",
            lambda: sp.Lt(sp.Symbol("n . (x_d - p)"), 0),
            lambda: _sign((N.T * (XD - P))[0, 0], "<", "n . (x_d - p)"),
        ),
        Step(
            "S5.fdsign",
            "(1),(4)",
            "inequality",
            "f_d, as the f_e of (1) and (4) (force on the environment), pushes into the surface: "
            "n . f_d < 0",
            lambda: sp.Lt(sp.Symbol("n . f_d"), 0),
            lambda: _sign((N.T * F_D)[0, 0], "<", "n . f_d"),
            uses=("S5.x0",),
        ),
        Step(
            "S5.fdsignc",
            "(1),(4)",
            "inequality",
            "-f_d pushes into the surface: f_d is the force the surface exerts on the robot "
            "(sensor convention)",
            lambda: sp.Lt(sp.Symbol("n . (-f_d)"), 0),
            lambda: _sign((N.T * -F_D)[0, 0], "<", "n . (-f_d)"),
            corrects="S5.fdsign",
            printed=False,
            uses=("S5.x0",),
        ),
    ]


def _with(out: Outcome, text: str) -> Outcome:
    return Outcome(out.status, f"{out.evidence}; {text}", out.method)
