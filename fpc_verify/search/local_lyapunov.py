"""Untrusted proposers for :mod:`fpc_verify.paper.local_stability`.

* :func:`propose_lyapunov`: an SDP (cvxpy + clarabel) for P > 0 with M^T P + P M < 0 at the
  midpoint Jacobian, rounded to rationals. The kernel-side check decides.
* :func:`search_unstable`: a scan over wall orientations and anisotropic K_F for a world-frame
  SCARA scenario whose midpoint Jacobian has an eigenvalue with positive real part; the verdict
  on what it finds is again :func:`fpc_verify.paper.local_stability.local_verdict`.
"""

from __future__ import annotations

import dataclasses
import math
from fractions import Fraction

import numpy as np


def propose_lyapunov(M_mid: list[list[float]], margin: float = 1e-3) -> list[list[Fraction]] | None:
    """A rational symmetric P with P >= I and M^T P + P M <= -margin I at the midpoint, or None."""
    import cvxpy as cp

    M = np.asarray(M_mid, dtype=float)
    if not np.all(np.isfinite(M)) or np.linalg.eigvals(M).real.max() >= 0:
        return None
    n = M.shape[0]
    scale = max(1.0, float(np.abs(M).max()))
    Ms = M / scale  # conditioning: the same P works for M and M / scale
    P = cp.Variable((n, n), symmetric=True)
    cons = [P >> np.eye(n), Ms.T @ P + P @ Ms << -margin * np.eye(n)]
    prob = cp.Problem(cp.Minimize(cp.trace(P)), cons)
    try:
        prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return None
    if P.value is None:
        return None
    V = 0.5 * (P.value + P.value.T)
    return [
        [Fraction(float(V[i, j])).limit_denominator(10**12) for j in range(n)] for i in range(n)
    ]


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
