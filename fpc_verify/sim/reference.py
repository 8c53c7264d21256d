"""A plain scipy reference of the sampled-data loop: ``solve_ivp`` restarted at every sample.

This is the simulator a user would write first, and it is written independently of the
compiled kernel (numpy model from :class:`~fpc_verify.model.symbolic.NumericModel`, saturations from
:mod:`fpc_verify.sim.metrics`), so it serves twice: as the accuracy reference of the tests (DOP853
at tight tolerances) and as the speed baseline of ``benchmarks/simulate.py``. Same controller
and plant as :mod:`fpc_verify.sim.simulate` (see its docstring for every modelling choice).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

from fpc_verify.model.plane import wall_rotation
from fpc_verify.model.scenario import Scenario
from fpc_verify.model.symbolic import NumericModel
from fpc_verify.sim.metrics import sigma

_models: dict[tuple, NumericModel] = {}


def numeric_model(sc: Scenario) -> NumericModel:
    key = (sc.robot.source, tuple((p.symbol.name, p.value) for p in sc.robot.parameters))
    if key not in _models:
        _models[key] = NumericModel(sc.robot, task=False)
    return _models[key]


def env_force(sc: Scenario, x: np.ndarray, xdot: np.ndarray) -> tuple[np.ndarray, bool]:
    """f_e of (1) from the plane or the spring (4), bounded by (5); and whether in contact."""
    env = sc.environment
    m = len(x)
    bound = np.full(m, np.inf) if env.force_bound is None else np.asarray(env.force_bound)
    if env.kind == "spring":
        return np.clip(np.asarray(env.K_e) * (x - np.asarray(env.x_e)), -bound, bound), True
    n = np.asarray(env.normal)
    pen = -float(n @ (x - np.asarray(env.point)))
    if pen <= 0:
        return np.zeros(m), False
    lam = max(env.stiffness * pen - env.damping * float(n @ xdot), 0.0)
    for j in range(m):
        if n[j] != 0:
            lam = min(lam, bound[j] / abs(n[j]))
    return -lam * n, True


def reference_run(
    sc: Scenario,
    controller: str = "estimator",
    duration: float | None = None,
    method: str = "DOP853",
    rtol: float = 1e-12,
    atol: float = 1e-12,
    sensing: bool = True,
    qdot0: np.ndarray | None = None,
    theta0: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """Simulate with ``solve_ivp`` over each sample interval, torques held.

    ``sensing=False`` drops quantisation and noise; ``qdot0`` (rad/s) and ``theta0`` (the
    estimate (10) at t = 0, in the controller's frame) default to 0. With ``frame = "wall"``
    the controller (7), (9)-(10) acts on z = R x and R f, and u_x = R^T u_z + g_x. Returns
    arrays ``t, q, qd, tau, energy`` at the samples and ``q_final``, ``energy_final``.
    """
    num = numeric_model(sc)
    n = sc.robot.n
    g = sc.gains
    Ts = sc.sample_time
    K = int(round((sc.duration if duration is None else duration) / Ts))
    T = np.array([float(t) for t in sc.robot.T])
    F = num.F(np.zeros(n))
    # the controller's frame: z = R x (wall) or x itself (world; no product with the identity)
    wall = sc.frame == "wall"
    R = np.asarray(wall_rotation(sc), dtype=float)
    x_d, f_d = np.asarray(sc.targets.x_d), np.asarray(sc.targets.f_d_eq1)
    if wall:
        x_d, f_d = R @ x_d, R @ f_d  # z_d = R x_d, f_dz = R f_d
    kinds = g.saturation
    L = {t: np.asarray(getattr(g, f"L_{t}") or getattr(g, f"M_{t}")) for t in "PFDE"}
    Mv = {t: np.asarray(getattr(g, f"M_{t}")) for t in "PFDE"}
    K_P, K_F, K_D, A, B = (np.asarray(v) for v in (g.K_P, g.K_F, g.K_D, g.A, g.B))
    counts = sc.sensors.encoder_counts
    delta = 2 * math.pi / counts if (counts and sensing) else 0.0
    rng = np.random.default_rng(sc.sensors.seed)
    pn = sc.sensors.position_noise if sensing else 0.0
    fn = sc.sensors.force_noise if sensing else 0.0

    def s(t, z):
        return sigma(kinds[t], z, L[t], Mv[t])

    def rhs(_t, y, tau):
        q, qd = y[:n], y[n : 2 * n]
        J = num.J(q)
        fe, _ = env_force(sc, num.x(q), J @ qd)
        qdd = np.linalg.solve(num.H(q), tau - num.C(q, qd) @ qd - F @ qd - num.g(q) - J.T @ fe)
        return np.concatenate([qd, qdd, [qd @ tau]])

    qd0 = np.zeros(n) if qdot0 is None else np.asarray(qdot0, dtype=float)
    th0 = np.zeros(len(x_d)) if theta0 is None else np.asarray(theta0, dtype=float)
    y = np.concatenate([np.asarray(sc.q0, dtype=float), qd0, [0.0]])
    out = {k: [] for k in ("t", "q", "qd", "tau", "energy")}
    thc = xprev = None
    decay = np.exp(-A * Ts)
    for k in range(K):
        q, qd = y[:n], y[n : 2 * n]
        qm = q if delta == 0 else delta * np.floor(q / delta + 0.5)
        if pn > 0:
            qm = qm + pn * rng.standard_normal(n)
        fe, _ = env_force(sc, num.x(q), num.J(q) @ qd)
        fm = fe + (fn * rng.standard_normal(len(fe)) if fn > 0 else 0.0)
        xm, Jm = num.x(qm), num.J(qm)
        if wall:
            xm, fm = R @ xm, R @ fm
        xb = xm - x_d
        if k == 0:
            thc, xprev = th0 - B * xb, xm
        vel = thc + B * xb if controller == "estimator" else (xm - xprev) / Ts
        ux = -s("F", K_F * (fm - f_d)) - s("P", K_P * xb) - s("D", K_D * vel)
        if wall:  # u_x = R^T u_z + g_x
            ux = R.T @ (ux + s("E", fm)) + np.linalg.solve(Jm.T, num.g(qm))
        else:
            ux = ux + np.linalg.solve(Jm.T, num.g(qm)) + s("E", fm)
        tau = T * np.clip(Jm.T @ ux / T, -1, 1)
        thc = decay * thc - (1 - decay) * B * xb
        xprev = xm
        for key, val in (
            ("t", k * Ts),
            ("q", q.copy()),
            ("qd", qd.copy()),
            ("tau", tau),
            ("energy", y[2 * n]),
        ):
            out[key].append(val)
        sol = solve_ivp(
            rhs, (k * Ts, (k + 1) * Ts), y, method=method, rtol=rtol, atol=atol, args=(tau,)
        )
        y = sol.y[:, -1]
    res = {k: np.array(v) for k, v in out.items()}
    res["q_final"] = y[:n].copy()
    res["energy_final"] = float(y[2 * n])
    return res
