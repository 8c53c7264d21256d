"""The dV'/dt identity of Proposition 1' in joint space, for one robot, without J^-1.

In joint space the storage of Proposition 1' reads

    V'(q, qdot, theta) = 1/2 qdot^T H(q) qdot + U(x(q)) + W(theta),
    U(x) = sum_j [ int_0^{fbar_j} sigma_Fj(k_Fj r) dr / k_ej + int_0^{xbar_j} sigma_Pj(k_Pj r) dr ],

with xbar = x(q) - x_d and fbar = K_e xbar + c_0 (the spring (4) on its invariant manifold), and
W as in :mod:`fpc_verify.paper.proofs.proposition1_prime`. The loop is (1) with the unsaturated
controller tau = J^T u_x of (7), gravity compensated in joint space (J^T g_x = g) and the
measured force cancelling J^T f_e, and the filter (13) with xdot = J qdot:

    H qddot = -J^T (S + s_D) - C qdot - F qdot,    dtheta/dt = -A theta + B J qdot.

The claim dV'/dt = -qdot^T F qdot - s_D^T B^-1 A theta is checked exactly for the robot's own H, x
and Christoffel C, with the saturations as opaque functions (so it holds for every choice of
GSFs) and gains, stiffness and targets as free symbols. Nothing is inverted: dV'/dt is linear in
qddot, its qddot-coefficient is checked to be H qdot exactly, and (H qdot)^T qddot is replaced by
qdot^T (H qddot), which the loop gives (H symmetric is a separate robot check).
"""

from __future__ import annotations

import sympy as sp

from fpc_verify.kernel.identities import check_identity
from fpc_verify.kernel.status import PROVED
from fpc_verify.model.robot import Robot
from fpc_verify.model.symbolic import JointModel
from fpc_verify.paper.proofs._setting import saturation_classes
from fpc_verify.paper.wall import rotation, st_primitive, wall_angles

HALF = sp.Rational(1, 2)


def _syms(prefix: str, m: int, **assumptions) -> list[sp.Symbol]:
    return [sp.Symbol(f"{prefix}{j + 1}", **assumptions) for j in range(m)]


def joint_vdot_identity(robot: Robot, C: sp.Matrix | None = None) -> tuple[str, str]:
    """Check dV'/dt = -qdot^T F qdot - s_D^T B^-1 A theta for ``robot`` (Proposition 1').

    Parameters
    ----------
    robot
        The robot; its H, x and F are used as derived from its file.
    C
        The Coriolis matrix of (1); default the Christoffel C of H (what fpc-verify always
        uses). Another C (a file's typed copy, say) is checked as given.

    Returns
    -------
    (status, evidence)
        ``proved`` when both exact reductions (the qddot-coefficient and the rate itself) reach
        0; otherwise the status and evidence of :func:`fpc_verify.kernel.identities.check_identity`
        (``refuted`` only with a witness point).
    """
    jm = JointModel(robot)
    q, qd = list(jm.q), list(jm.qd)
    n, m = len(q), len(jm.x)
    pos = {"positive": True}
    kF, kP, kD = _syms("k_F", m, **pos), _syms("k_P", m, **pos), _syms("k_D", m, **pos)
    a, b, ke = _syms("a", m, **pos), _syms("b", m, **pos), _syms("k_e", m, **pos)
    x_d, c0 = _syms("xd_", m, real=True), _syms("c0_", m, real=True)
    th = _syms("theta", m, real=True)
    qdd = _syms("qdd", n, real=True)
    sat = {
        t: [saturation_classes(f"sigma_{t}{j + 1}", kind) for j in range(m)]
        for t, kind in (("F", "sigma_s"), ("P", "sigma_s"), ("D", "sigma_h"))
    }
    xb = [jm.x[j] - x_d[j] for j in range(m)]
    fb = [ke[j] * xb[j] + c0[j] for j in range(m)]
    S = sp.Matrix([sat["F"][j][0](kF[j] * fb[j]) + sat["P"][j][0](kP[j] * xb[j]) for j in range(m)])
    sD = sp.Matrix([sat["D"][j][0](kD[j] * th[j]) for j in range(m)])
    U = sum(sat["F"][j][2](kF[j], fb[j]) / ke[j] + sat["P"][j][2](kP[j], xb[j]) for j in range(m))
    W = sum(sat["D"][j][2](kD[j], th[j]) / b[j] for j in range(m))
    qdv = sp.Matrix(qd)
    H, J, F = jm.H, jm.J, jm.F
    C = jm.C if C is None else C
    V = HALF * (qdv.T * H * qdv)[0, 0] + U + W
    thd = [-a[j] * th[j] + b[j] * (J * qdv)[j] for j in range(m)]
    Hqdd = -J.T * (S + sD) - C * qdv - F * qdv  # (1) with tau = J^T u_x of (7)
    target = -(qdv.T * F * qdv)[0, 0] - sum(sD[j] * a[j] / b[j] * th[j] for j in range(m))
    status, evidence = _rate_along_loop(V, H, q, qd, qdd, th, thd, Hqdd, target)
    if status != PROVED:
        return status, evidence
    return (
        PROVED,
        "dV'/dt = -qdot^T F qdot - s_D^T B^-1 A theta in joint space, for every positive gain, "
        f"stiffness, target and GSF: {evidence}",
    )


def _rate_along_loop(V, H, q, qd, qdd, th, thd, Hqdd, target) -> tuple[str, str]:
    """Decide dV/dt == target along H qddot = Hqdd, dtheta/dt = thd, exactly and without H^-1.

    dV/dt is linear in qddot; its qddot-coefficient is checked to be H qdot, so the qddot part
    is qdot^T (H qddot) = qdot^T Hqdd.
    """
    qdv = sp.Matrix(qd)
    rates = [*zip(q, qd, strict=True), *zip(qd, qdd, strict=True), *zip(th, thd, strict=True)]
    vdot = sum((sp.diff(V, s) * r for s, r in rates), sp.Integer(0))
    coeff = sp.Matrix([sp.diff(vdot, v) for v in qdd])
    r1 = check_identity(coeff - H * qdv, name="d(dV/dt)/dqddot - H qdot")
    if r1.status != PROVED:
        return r1.status, f"qddot-coefficient of dV/dt is not H qdot: {r1.evidence}"
    loop = vdot.xreplace({v: 0 for v in qdd}) + (qdv.T * Hqdd)[0, 0]
    r2 = check_identity(loop - target, name="dV/dt - claimed rate")
    if r2.status != PROVED:
        return r2.status, f"dV/dt identity fails: {r2.evidence}"
    return PROVED, r2.evidence


def wall_vdot_identity(robot: Robot) -> tuple[str, str]:
    """Proposition 1'': dV_c/dt = -qdot^T F qdot - sum_j (a_j/b_j) sigma_Dj theta_j, exactly.

    The wall frame z = R(phi) x(q) has symbolic angles (one for m = 2, three for m = 3); St_j and
    its primitive U_j are opaque (:func:`fpc_verify.paper.wall.st_primitive`), so the identity
    covers free motion, impact, contact and separation alike (they differ only inside St).
    The loop: H qddot = -J^T R^T (St(z) + s_D) - C qdot - F qdot (controller (7) in the wall
    frame, gravity compensated, measured force term inside St), filter (13) on z. The force
    term psi enters St only, so the identity holds for psi = identity and psi = s_E alike.
    """
    jm = JointModel(robot)
    q, qd = list(jm.q), list(jm.qd)
    n, m = len(q), len(jm.x)
    R = rotation(wall_angles(m))
    pos = {"positive": True}
    kD, a, b = _syms("k_D", m, **pos), _syms("a", m, **pos), _syms("b", m, **pos)
    th = _syms("theta", m, real=True)
    qdd = _syms("qdd", n, real=True)
    sat_D = [saturation_classes(f"sigma_D{j + 1}", "sigma_h") for j in range(m)]
    sD = sp.Matrix([sat_D[j][0](kD[j] * th[j]) for j in range(m)])
    z = R * jm.x
    fns = [st_primitive(j + 1) for j in range(m)]
    St = sp.Matrix([fns[j][0](z[j]) for j in range(m)])
    U = sum(fns[j][1](z[j]) for j in range(m))
    W = sum(sat_D[j][2](kD[j], th[j]) / b[j] for j in range(m))
    qdv = sp.Matrix(qd)
    H, J, F, C = jm.H, jm.J, jm.F, jm.C
    V = HALF * (qdv.T * H * qdv)[0, 0] + U + W
    zdot = R * J * qdv
    thd = [-a[j] * th[j] + b[j] * zdot[j] for j in range(m)]
    Hqdd = -J.T * R.T * (St + sD) - C * qdv - F * qdv
    target = -(qdv.T * F * qdv)[0, 0] - sum(sD[j] * a[j] / b[j] * th[j] for j in range(m))
    status, evidence = _rate_along_loop(V, H, q, qd, qdd, th, thd, Hqdd, target)
    if status != PROVED:
        return status, evidence
    return (
        PROVED,
        "dV_c/dt = -qdot^T F qdot - s_D^T B^-1 A theta in joint space at a symbolic wall "
        f"orientation ({', '.join(map(str, wall_angles(m)))}), for every St: {evidence}",
    )
