"""The contact equilibrium of the world-frame loop on a plane and its Jacobian, enclosed.

Used by :mod:`fpc_verify.paper.local_stability` (the local statement for world-frame gains):

* :func:`contact_equilibrium`: x* of (K_F K_e + K_P) x = K_F (K_e p + f_d) + K_P x_d in ball
  arithmetic, with the conditions under which it is the loop's equilibrium (contact strictly
  active, every saturation strictly in its linear zone): ``proved`` when none fails;
* :func:`locate_q_star`: Newton (floats, untrusted) then the Krawczyk test (ball arithmetic,
  ``proved``: exactly one q in the box with x(q) = x*);
* :func:`linearised_loop`, :func:`jacobian_enclosure`: the Jacobian of (1), (7), (13) at
  (q*, 0, 0) derived by sympy (exact algebra) and enclosed over the Krawczyk box (``proved``);
* :func:`curl_at_equilibrium`: the curl of S at x* (why Propositions 1', 1'' do not cover it).
"""

from __future__ import annotations

import sympy as sp
from flint import arb, arb_mat

from fpc_verify.kernel.arb import ball, compile_arb, hi_float, lo_float
from fpc_verify.paper.env_range import BoxKinematics
from fpc_verify.paper.equilibrium import krawczyk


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
    """curl S = dS_2/dx_1 - dS_1/dx_2 = k n_1 n_2 (k_F2 - k_F1), DS = K_F K_e + K_P (planar
    tasks; linear zones)."""
    g, env = sc.gains, sc.environment
    n = [ball(v) for v in env.normal]
    k = ball(env.stiffness)
    return k * n[0] * n[1] * (ball(g.K_F[1]) - ball(g.K_F[0]))


def stiffness_asymmetry(sc) -> arb:
    """max_{i<j} |DS_ij - DS_ji|, DS = K_F K_e + K_P (any m; linear zones): S is a gradient near
    x* only if this is 0; for m = 2 it is |curl S|."""
    g, env, m = sc.gains, sc.environment, sc.m
    n = [ball(v) for v in env.normal]
    k = ball(env.stiffness)
    out = arb(0)
    for i in range(m):
        for j in range(i + 1, m):
            d = k * n[i] * n[j] * (ball(g.K_F[i]) - ball(g.K_F[j]))
            out = out.max(abs(d))
    return out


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


def tight_q_star(sc, x: list[arb], q_t: list[float], steps: int = 6):
    """A q* box far tighter than floats allow, for a narrow Jacobian enclosure (a stiff contact
    and a lightly damped mode need one): Newton in ball arithmetic from the float q_t (untrusted:
    only the midpoints are kept), then Krawczyk at the smallest radius that holds. x* itself is a
    ball (the file's decimals and their binary floats both lie in it, ~1e-13 wide), so the box
    cannot shrink below that. Returns the centre (exact arb midpoints) and the radius, or None."""
    kin = BoxKinematics(sc.robot)
    q = [arb(v) for v in q_t]
    for _ in range(steps):
        fx = arb_mat([[a - b] for a, b in zip(kin.x(q), x, strict=True)])
        try:
            dq = arb_mat(kin.J(q)).solve(fx)
        except (ZeroDivisionError, ValueError):
            return None
        q = [arb((q[i] - dq[i, 0]).mid()) for i in range(len(q))]
    for r in (1e-12, 3e-12, 1e-11, 3e-11):
        if krawczyk(kin, x, q, r):
            return q, r
    return None
