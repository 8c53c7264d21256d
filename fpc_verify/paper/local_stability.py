"""World-frame gains on a plane: what can still be said, locally, about the contact equilibrium.

With the paper's controller (7) in world axes and a plane K_e = k n n^T, neither Proposition 1'
nor 1'' applies: the static field N(x) = -s_F(K_F fbar(x)) - s_P(K_P xbar(x)) is not a gradient
when its Jacobian DN = -K_F K_e - K_P (linear zones) is not symmetric, i.e. its curl
DN_12 - DN_21 = k n_1 n_2 (k_F2 - k_F1) is nonzero. What remains checkable is the equilibrium in
contact and the linearised loop there:

1. x* solves (K_F K_e + K_P) x* = K_F (K_e p + f_d) + K_P x_d, valid while every saturation is in
   its linear zone and the contact is active, both checked in ball arithmetic;
2. q* with x(q*) = x* is enclosed by the Krawczyk test inside the workspace;
3. the Jacobian of the loop (1), (7), (13) at (q*, 0, 0) in joint space is derived symbolically
   (sympy, no hand-typed blocks) and enclosed over the Krawczyk box (ball arithmetic);
4. a quadratic Lyapunov function P proposed by an SDP (:mod:`fpc_verify.search.local_lyapunov`)
   is checked here: P > 0 and -(M^T P + P M) > 0 for every M in the enclosure, by Cholesky in
   ball arithmetic. Then Lyapunov's indirect method gives local exponential stability (cited);
5. otherwise, a right-half-plane root of the characteristic polynomial certified by a Routh
   table in ball arithmetic (for every M in the enclosure) refutes local stability; the caller
   adds a diverging simulated run from 1 mm off the equilibrium as the concrete witness.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import sympy as sp
from flint import arb, arb_mat, ctx, fmpq

from fpc_verify.kernel.arb import ball, compile_arb, hi_float, lo_float
from fpc_verify.kernel.status import CITED, NOT_REFUTED, REFUTED
from fpc_verify.paper.env_range import BoxKinematics
from fpc_verify.paper.equilibrium import krawczyk

PREC = 192
THEOREM = "Lyapunov's indirect method (Khalil, Nonlinear Systems, Thm 4.7)"


@dataclass(frozen=True)
class LocalStability:
    """The local verdict for world-frame gains on a plane (all numbers outward-rounded)."""

    status: str
    statement: str
    evidence: str
    curl: tuple[float, float] | None = None
    x_star: tuple[tuple[float, float], ...] | None = None
    q_star: tuple[tuple[float, float], ...] | None = None
    eigenvalues: tuple[str, ...] = ()
    cites: str | None = None
    uses: tuple[str, ...] = ()
    witness: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = {
            "status": self.status,
            "statement": self.statement,
            "evidence": self.evidence,
            "curl": None if self.curl is None else list(self.curl),
            "x_star": None if self.x_star is None else [list(v) for v in self.x_star],
            "q_star": None if self.q_star is None else [list(v) for v in self.q_star],
            "eigenvalues": list(self.eigenvalues),
            "witness": self.witness,
        }
        if self.cites:
            out["cites"], out["uses"] = self.cites, list(self.uses)
        return out


def _enc(a: arb) -> tuple[float, float]:
    return (float(lo_float(a)), float(hi_float(a)))


def _diag(v) -> list[list[arb]]:
    n = len(v)
    return [[ball(v[i]) if i == j else arb(0) for j in range(n)] for i in range(n)]


def _mat(rows) -> arb_mat:
    return arb_mat([[x for x in r] for r in rows])


def _L(L, j):
    return None if L is None else L[j]  # a sigma_h term has no L


def _linear_zone(kind: str, L, M) -> arb:
    return ball(L if kind == "sigma_s" else M)


def contact_equilibrium(sc) -> tuple[list[arb], list[arb], list[str]]:
    """x*, f* (balls) of the linear-zone contact equilibrium, and the conditions that fail.

    An empty list of failures means: in contact strictly, every saturation strictly inside its
    linear zone, so the loop is the linear one in a neighbourhood of (x*, 0, 0).
    """
    g, env, m = sc.gains, sc.environment, sc.m
    n = [ball(v) for v in env.normal]
    p = [ball(v) for v in env.point]
    k = ball(env.stiffness)
    Ke = _mat([[k * n[i] * n[j] for j in range(m)] for i in range(m)])
    KF, KP = _mat(_diag(g.K_F)), _mat(_diag(g.K_P))
    f_d = arb_mat([[ball(v)] for v in sc.targets.f_d_eq1])
    x_d = arb_mat([[ball(v)] for v in sc.targets.x_d])
    P = arb_mat([[v] for v in p])
    rhs = KF * (Ke * P + f_d) + KP * x_d
    X = (KF * Ke + KP).solve(rhs)
    x = [X[j, 0] for j in range(m)]
    f = [(Ke * (X - P))[j, 0] for j in range(m)]
    fails = []
    depth = -sum(((x[j] - p[j]) * n[j] for j in range(m)), arb(0))
    if not depth > 0:
        fails.append(f"contact not certainly active (depth {depth.str(5)} m)")
    sat = g.saturation
    for j in range(m):
        checks = (
            ("F", ball(g.K_F[j]) * (f[j] - ball(sc.targets.f_d_eq1[j])), _L(g.L_F, j), g.M_F[j]),
            ("P", ball(g.K_P[j]) * (x[j] - ball(sc.targets.x_d[j])), _L(g.L_P, j), g.M_P[j]),
            ("E", f[j], _L(g.L_E, j), g.M_E[j]),
        )
        for name, arg, L, M in checks:
            if not abs(arg) < _linear_zone(sat[name], L, M):
                fails.append(f"s_{name}{j + 1} not certainly in its linear zone")
    return x, f, fails


def curl_at_equilibrium(sc) -> arb:
    """DN_12 - DN_21 with DN = -K_F K_e - K_P (planar tasks; linear zones)."""
    g, env = sc.gains, sc.environment
    n = [ball(v) for v in env.normal]
    k = ball(env.stiffness)
    return k * n[0] * n[1] * (ball(g.K_F[1]) - ball(g.K_F[0]))


def linearised_loop(sc):
    """Symbols and the symbolic Jacobian blocks of the joint-space loop at an equilibrium.

    r(q, qd, theta) = J^T (-K_F (K_e (x - p) - f_d) - K_P (x - x_d) - K_D theta) - C qd - F qd is
    H qddot of (1) with (7) in the linear zones (gravity compensated, measured force = f_e);
    dtheta/dt = -A theta + B J qd. At an equilibrium r = 0, so d(H^-1 r) = H^-1 dr.
    """
    robot = sc.robot.substituted()
    from fpc_verify.model.symbolic import JointModel

    jm = JointModel(robot)
    q, qd = list(jm.q), list(jm.qd)
    m = len(jm.x)
    th = [sp.Symbol(f"theta{j + 1}", real=True) for j in range(m)]
    gains = {
        k: [sp.Symbol(f"{k}{j + 1}", real=True) for j in range(m)]
        for k in ("kF", "kP", "kD", "a", "b", "n", "p", "fd", "xd")
    }
    kst = sp.Symbol("k_wall", real=True)
    G = gains
    nv = sp.Matrix(G["n"])
    Ke = kst * nv * nv.T
    x = jm.x
    fe = Ke * (x - sp.Matrix(G["p"]))
    u = (
        -sp.diag(*G["kF"]) * (fe - sp.Matrix(G["fd"]))
        - sp.diag(*G["kP"]) * (x - sp.Matrix(G["xd"]))
        - sp.diag(*G["kD"]) * sp.Matrix(th)
    )
    qdv = sp.Matrix(qd)
    r = jm.J.T * u - jm.C * qdv - jm.F * qdv
    blocks = {
        "r_q": r.jacobian(q).xreplace({v: 0 for v in (*qd, *th)}),
        "r_qd": r.jacobian(qd).xreplace({v: 0 for v in (*qd, *th)}),
        "r_th": r.jacobian(th),
        "H": jm.H,
        "J": jm.J,
    }
    params = [*q, kst, *(s for k in G for s in G[k])]
    return blocks, params, G, kst


def jacobian_enclosure(sc, Q: list[arb]) -> arb_mat:
    """The (2n + m) x (2n + m) Jacobian of the loop at (q*, 0, 0), enclosed for q* in Q."""
    blocks, params, G, kst = linearised_loop(sc)
    g, env, m, n = sc.gains, sc.environment, sc.m, sc.robot.n
    values = {
        "kF": g.K_F,
        "kP": g.K_P,
        "kD": g.K_D,
        "a": g.A,
        "b": g.B,
        "n": env.normal,
        "p": env.point,
        "fd": sc.targets.f_d_eq1,
        "xd": sc.targets.x_d,
    }
    args = [*Q, ball(env.stiffness), *(ball(v) for k in G for v in values[k])]
    names = ("r_q", "r_qd", "r_th", "H", "J")
    flat = [e for nm in names for e in blocks[nm]]
    vals = compile_arb(flat, params)(*args)
    out, i = {}, 0
    for nm in names:
        rows, cols = blocks[nm].shape
        out[nm] = arb_mat([[vals[i + r * cols + c] for c in range(cols)] for r in range(rows)])
        i += rows * cols
    Hinv = out["H"].inv()
    dim = 2 * n + m
    M = arb_mat(dim, dim)
    A_q, A_qd, A_th = Hinv * out["r_q"], Hinv * out["r_qd"], Hinv * out["r_th"]
    BJ = arb_mat(_diag(g.B)) * out["J"]
    for i in range(n):
        M[i, n + i] = arb(1)
        for j in range(n):
            M[n + i, j] = A_q[i, j]
            M[n + i, n + j] = A_qd[i, j]
        for j in range(m):
            M[n + i, 2 * n + j] = A_th[i, j]
    for i in range(m):
        for j in range(n):
            M[2 * n + i, n + j] = BJ[i, j]
        M[2 * n + i, 2 * n + i] = -ball(g.A[i])
    return M


def positive_definite(S: arb_mat) -> bool:
    """Sylvester's criterion in ball arithmetic (:func:`fpc_verify.kernel.single_matrix.pd_proved`):
    every symmetric matrix in the balls of ``S`` is then positive definite."""
    from fpc_verify.kernel.single_matrix import pd_proved

    n = S.nrows()
    return pd_proved([[S[i, j] for j in range(n)] for i in range(n)])


def lyapunov_holds(M: arb_mat, P_rational: list[list[Fraction]]) -> bool:
    """P > 0 and -(M^T P + P M) > 0 for every M in the enclosure (P exact rational, symmetric)."""
    n = len(P_rational)
    if any(P_rational[i][j] != P_rational[j][i] for i in range(n) for j in range(n)):
        return False
    P = arb_mat([[arb(fmpq(v.numerator, v.denominator)) for v in row] for row in P_rational])
    return positive_definite(P) and positive_definite(-(M.transpose() * P + P * M))


def right_half_plane_roots(M: arb_mat) -> int | None:
    """Sign changes of the Routh table's first column of det(sI - M), in ball arithmetic.

    Returns the number of roots with positive real part, valid for every matrix in the
    enclosure, or None when a sign is not certain (a zero or an undecided entry).
    """
    c = M.charpoly().coeffs()[::-1]  # leading coefficient first
    rows = [c[0::2], c[1::2]]
    width = len(rows[0])
    rows[1] = rows[1] + [arb(0)] * (width - len(rows[1]))
    for _ in range(len(c) - 2):
        a, b = rows[-2], rows[-1]
        if not (b[0] > 0 or b[0] < 0):
            return None
        nxt = [(b[0] * a[i + 1] - a[0] * b[i + 1]) / b[0] for i in range(width - 1)] + [arb(0)]
        rows.append(nxt)
    first = [r[0] for r in rows if len(r)]
    signs = []
    for v in first:
        if v > 0:
            signs.append(1)
        elif v < 0:
            signs.append(-1)
        else:
            return None
    return sum(1 for s, t in zip(signs, signs[1:], strict=False) if s != t)


def locate_q_star(sc, x: list[arb], q0) -> tuple[list[float], float] | None:
    """Newton (floats, untrusted) then Krawczyk (ball arithmetic) for x(q*) = x* near q0."""
    import numpy as np

    from fpc_verify.paper.equilibrium import _FloatKinematics, _newton

    x_mid = np.array([float(v.mid()) for v in x])
    q = _newton(_FloatKinematics(sc.robot), x_mid, np.asarray(q0, dtype=float))
    if q is None:
        return None
    kin = BoxKinematics(sc.robot)
    for r in (1e-9, 1e-7, 1e-5):
        if krawczyk(kin, x, list(q), r):
            return list(q), r
    return None


def eigen_text(M: arb_mat) -> tuple[str, ...]:
    """Eigenvalues of the midpoint matrix, enclosed by arb (display; the verdict is Routh's)."""
    from flint import acb_mat

    try:
        ev = acb_mat(M.mid()).eig(algorithm="rump")
    except ValueError:
        return ()
    out = []
    for e in ev:
        re, im = float(e.real.mid()), float(e.imag.mid())
        out.append(f"{re:.6g}" if im == 0 else f"{re:.6g} {'+' if im > 0 else '-'} {abs(im):.6g}i")
    return tuple(out)


def local_verdict(sc, q0, propose_P) -> LocalStability:
    """Local stability of the contact equilibrium for world-frame gains on a plane.

    Parameters
    ----------
    sc
        A scenario with ``environment.kind == "plane"`` and a planar or spatial task.
    q0
        A joint configuration near the equilibrium (radians) to start Newton from.
    propose_P
        ``M_mid (numpy) -> list[list[Fraction]] | None``: the untrusted proposer of a Lyapunov
        matrix (:func:`fpc_verify.search.local_lyapunov.propose_lyapunov`).
    """
    statement = "the contact equilibrium of the world-frame loop is locally exponentially stable"
    with ctx.workprec(PREC):
        curl = curl_at_equilibrium(sc) if sc.m == 2 else None
        x, f, fails = contact_equilibrium(sc)
        base = dict(curl=None if curl is None else _enc(curl), x_star=tuple(map(_enc, x)))
        if fails:
            return LocalStability(NOT_REFUTED, statement, "; ".join(fails), **base)
        found = locate_q_star(sc, x, q0)
        if found is None:
            return LocalStability(NOT_REFUTED, statement, "q* not enclosed by Krawczyk", **base)
        q_t, rad = found
        Q = [arb(v, rad) for v in q_t]
        W = sc.workspace
        if not all(lo < v - rad and v + rad < hi for v, (lo, hi) in zip(q_t, W, strict=True)):
            return LocalStability(
                NOT_REFUTED, statement, "the equilibrium q* is not inside the workspace", **base
            )
        M = jacobian_enclosure(sc, Q)
        base["q_star"] = tuple((float(v) - rad, float(v) + rad) for v in q_t)
        eig = eigen_text(M)
        P = propose_P([[float(M[i, j].mid()) for j in range(M.ncols())] for i in range(M.nrows())])
        if P is not None and lyapunov_holds(M, P):
            return LocalStability(
                CITED,
                statement,
                "x* in contact, all saturations in their linear zones (ball arithmetic); q* "
                f"unique in a {rad:g} rad box (Krawczyk); a rational P > 0 with "
                "-(M^T P + P M) > 0 for every Jacobian M in the enclosure (Cholesky in ball "
                "arithmetic)",
                eigenvalues=eig,
                cites=THEOREM,
                uses=("equilibrium (ball arithmetic)", "Krawczyk", "Lyapunov matrix inequality"),
                **base,
            )
        rhp = right_half_plane_roots(M)
        if rhp:
            return LocalStability(
                REFUTED,
                statement,
                f"{rhp} eigenvalue(s) of the loop's Jacobian have positive real part for every "
                "matrix in the enclosure (Routh table of det(sI - M) in ball arithmetic): the "
                f"equilibrium is unstable ({THEOREM}, instability part)",
                eigenvalues=eig,
                cites=THEOREM,
                **base,
            )
        return LocalStability(
            NOT_REFUTED,
            statement,
            "no Lyapunov matrix certified and no right-half-plane root certified",
            eigenvalues=eig,
            **base,
        )
