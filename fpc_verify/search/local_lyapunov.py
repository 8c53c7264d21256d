"""Untrusted proposers for :mod:`fpc_verify.paper.local_stability`.

* :func:`propose_lyapunov`: an SDP (cvxpy + clarabel) for P > 0 with M^T P + P M < 0 at the
  midpoint Jacobian, as exact floats. The kernel-side check decides (for every matrix in the
  enclosure, not only the midpoint).
* :func:`search_unstable`: a scan over wall orientations and anisotropic K_F for a world-frame
  SCARA scenario whose midpoint Jacobian has an eigenvalue with positive real part; the verdict
  on what it finds is again :func:`fpc_verify.paper.local_stability.local_verdict`.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np


def _sdp(Ms: np.ndarray, margin: float) -> np.ndarray | None:
    """P >= I with Ms^T P + P Ms <= -margin I, minimal trace (cvxpy + clarabel), or None."""
    import cvxpy as cp

    n = Ms.shape[0]
    P = cp.Variable((n, n), symmetric=True)
    cons = [P >> np.eye(n), Ms.T @ P + P @ Ms << -margin * np.eye(n)]
    try:
        cp.Problem(cp.Minimize(cp.trace(P)), cons).solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return None
    return None if P.value is None else np.asarray(P.value)


def propose_lyapunov(M_mid: list[list[float]], margin: float = 1e-3) -> list[list[float]] | None:
    """A symmetric float P with P > 0 and M^T P + P M < 0 at the midpoint, or None.

    The state (q, qdot, theta) mixes scales, so M is first balanced by a diagonal similarity
    T (powers of 2, exact) and divided by its largest entry; the SDP margin is capped at half the
    balanced matrix' decay rate (a lightly damped mode cannot meet a fixed margin). If the SDP
    fails, the Lyapunov equation M'^T P' + P' M' = -I proposes P'. Then P = T^-T P' T^-1.
    Floats are exact binary rationals: the kernel checks this very P (and a saved certificate
    stores it losslessly as JSON numbers)."""
    from fpc_verify import cache

    key = cache.proposal_key("lyapunov", [[float(x) for x in row] for row in M_mid], margin)
    hit = cache.read_proposal("lyapunov", key)  # untrusted: the kernel checks P as ever
    if isinstance(hit, dict) and "P" in hit and _plausible(hit["P"], M_mid):
        return hit["P"]
    P = _propose(M_mid, margin)
    cache.write_proposal("lyapunov", key, {"P": P})
    return P


def _plausible(P, M_mid) -> bool:
    """A cached P worth handing to the kernel: None (no P exists at this M), or a finite
    symmetric n x n P that passes the float test at the midpoint. Anything else (a corrupt or
    stale entry) is a miss: proposed again and overwritten, so it cannot cost the verdict."""
    if P is None:
        return True
    n = len(M_mid)
    try:
        A = np.array(P, dtype=float)
    except (TypeError, ValueError):
        return False
    if A.shape != (n, n) or not np.all(np.isfinite(A)) or not np.array_equal(A, A.T):
        return False
    M = np.asarray(M_mid, dtype=float)
    return bool(np.linalg.eigvalsh(A).min() > 0 and np.linalg.eigvalsh(M.T @ A + A @ M).max() < 0)


def _propose(M_mid, margin: float) -> list[list[float]] | None:
    from scipy.linalg import matrix_balance, solve_continuous_lyapunov

    M = np.asarray(M_mid, dtype=float)
    if not np.all(np.isfinite(M)) or np.linalg.eigvals(M).real.max() >= 0:
        return None
    Mb, T = matrix_balance(M, permute=False)
    scale = max(1.0, float(np.abs(Mb).max()))
    Ms = Mb / scale  # conditioning: the same P works for Mb and Mb / scale
    decay = -float(np.linalg.eigvals(Ms).real.max())
    Pb = _sdp(Ms, min(margin, 0.5 * decay))
    if Pb is None or not np.all(np.isfinite(Pb)):
        Pb = solve_continuous_lyapunov(Ms.T, -np.eye(len(Ms)))
    if not np.all(np.isfinite(Pb)):
        return None
    Ti = np.diag(1.0 / np.diag(T))  # T is diagonal with powers of 2: exact
    V = Ti.T @ (0.5 * (Pb + Pb.T)) @ Ti
    V = 0.5 * (V + V.T)  # exactly symmetric: float addition commutes
    return [[float(V[i, j]) for j in range(len(V))] for i in range(len(V))]


def plane_variant(sc, angle: float, K_F: tuple[float, ...]):
    """The scenario with its wall normal turned to ``angle`` (rad) about the contact point and
    the force gains K_F; the rest as given."""
    n = (math.cos(angle), math.sin(angle))
    env = dataclasses.replace(sc.environment, normal=n)
    gains = dataclasses.replace(sc.gains, K_F=tuple(float(v) for v in K_F))
    return dataclasses.replace(sc, environment=env, gains=gains)


def search_unstable(sc, q0, angles, K_F_grid):
    """First (angle, K_F, scenario) whose linear-zone contact equilibrium has a midpoint
    Jacobian eigenvalue with positive real part, or None. Untrusted: a proposal to check."""
    from flint import arb, ctx

    from fpc_verify.paper.local_stability import (
        PREC,
        contact_equilibrium,
        jacobian_enclosure,
        locate_q_star,
    )

    for angle in angles:
        for kf in K_F_grid:
            var = plane_variant(sc, angle, kf)
            with ctx.workprec(PREC):
                x, _, fails = contact_equilibrium(var)
                if fails:
                    continue
                found = locate_q_star(var, x, q0)
                if found is None:
                    continue
                q_t, rad = found
                M = jacobian_enclosure(var, [arb(v, rad) for v in q_t])
            Mm = np.array(
                [[float(M[i, j].mid()) for j in range(M.ncols())] for i in range(M.nrows())]
            )
            if np.linalg.eigvals(Mm).real.max() > 0:
                return angle, kf, var
    return None


def diverging_run(sc, q_star, offset: float = 1e-3, duration: float = 4.0) -> dict:
    """Simulate from ``offset`` metres off the equilibrium (noise and quantisation off).

    The start moves x along the wall's tangent (the contact stays active); the result is the
    concrete run the simulator prints: max |x - x*| against the offset.
    """
    from fpc_verify.model.symbolic import NumericModel
    from fpc_verify.sim.simulate import simulate

    nm = NumericModel(sc.robot, task=False)
    q_star = np.asarray(q_star, dtype=float)
    x_star = nm.x(q_star).ravel()
    n = np.asarray(sc.environment.normal, dtype=float)
    t = np.array([-n[1], n[0]]) if len(n) == 2 else np.cross(n, [0.0, 0.0, 1.0])
    t = offset * t / np.linalg.norm(t)
    J = nm.J(q_star).reshape(len(x_star), -1)
    q0 = q_star + np.linalg.solve(J, t)
    quiet = dataclasses.replace(
        sc.sensors, encoder_counts=None, position_noise=0.0, force_noise=0.0
    )
    run = dataclasses.replace(sc, q0=tuple(map(float, q0)), sensors=quiet, duration=duration)
    res = simulate(run)
    dev = np.linalg.norm(res.trajectory.x - x_star, axis=1)
    tail = dev[int(0.9 * len(dev)) :]
    return {
        "q0_rad": [float(v) for v in q0],
        "offset_m": offset,
        "max_deviation_m": float(dev.max()),
        "growth": float(dev.max() / offset),
        "t_max_s": float(res.trajectory.t[int(dev.argmax())]),
        "final_deviation_m": float(tail.max()),  # the largest over the last 10 % of the run
        "duration_s": float(duration),
        "stopped": res.status if hasattr(res, "status") else "",
    }


def world_frame_verdict(sc, q0, offsets=(1e-3, 1e-5, 1e-7)):
    """:func:`~fpc_verify.paper.local_stability.local_verdict` with the SDP proposer, and for an
    unstable equilibrium the simulated runs as witnesses (1 mm first, then closer starts: far
    from q* the saturations may bound the motion in a limit cycle that still never converges)."""
    from fpc_verify.kernel.status import REFUTED
    from fpc_verify.paper.local_stability import local_verdict

    v = local_verdict(sc, q0, propose_lyapunov)
    if v.status != REFUTED or v.q_star is None:
        return v
    q_star = [0.5 * (a + b) for a, b in v.q_star]
    runs = [diverging_run(sc, q_star, offset=o) for o in offsets]
    best = max(runs, key=lambda r: r["growth"])
    text = (
        f"; simulated: from {best['offset_m']:g} m off x*, |x - x*| reaches "
        f"{best['max_deviation_m']:.3g} m ({best['growth']:.3g}x) by t = {best['t_max_s']:g} s"
    )
    return dataclasses.replace(v, evidence=v.evidence + text, witness={"runs": runs})
