"""Performance indices of a run (Table 2 of the paper, and more) and the equilibrium (17).

The compiled kernel accumulates the same indices while it runs (so batches need no trajectory
storage); the functions here compute them from a recorded :class:`~fpc_verify.sim.simulate.
Trajectory` with numpy, and the tests hold the two to each other.

Norms are the paper's (section 5.2): ``||e||_L2 = sqrt(1/(t - t0) int_t0^t e^T e dz)``, a
time-averaged norm, evaluated on the sample grid (left Riemann sum, each sample standing for
its sample period). The force norm runs from the contact onset to the end ("the contact
period" of section 5.2); ``l2_force_error_in_contact`` only over samples in contact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from fpc_verify.model.scenario import Scenario

_G_ROWS = ("K_P", "K_F", "K_D", "A", "B", "M_P", "L_P", "M_F", "L_F", "M_D", "L_D", "M_E", "L_E")


def sigma(kind: str, z, L: float, M: float):
    """sigma_h (44) or sigma_s (45)-(46), vectorised (a float in, a float out)."""
    if isinstance(z, float | int):
        if kind == "sigma_h":
            return min(max(float(z), -M), M)
        if abs(z) <= L:
            return float(z)
        s = math.copysign(1.0, z)
        return s * L + (M - L) * math.tanh((z - s * L) / (M - L))
    z = np.asarray(z, dtype=float)
    if kind == "sigma_h":
        return np.clip(z, -M, M)
    s = np.sign(z)
    w = M - L
    return np.where(np.abs(z) <= L, z, s * L + w * np.tanh((z - s * L) / w))


def sigma_inverse(kind: str, y: float, L: float, M: float) -> float | None:
    """The z with sigma(z) = y, or None if y is outside the open range (-M, M)."""
    if not abs(y) < M:
        return None
    if kind == "sigma_h" or abs(y) <= L:
        return float(y)
    s = math.copysign(1.0, y)
    return s * L + (M - L) * math.atanh((y - s * L) / (M - L))


def l2_norm(e: np.ndarray, mask: np.ndarray | None = None) -> float | None:
    """Time-averaged L2 norm (section 5.2) of samples ``e`` (K, m) over ``mask``."""
    e = np.asarray(e, dtype=float)
    if mask is not None:
        e = e[mask]
    if len(e) == 0:
        return None
    return float(np.sqrt(np.mean(np.sum(e * e, axis=1))))


def supplied_energy(q: np.ndarray, q_final: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """E(t_k) = sum_{i<k} tau_i^T (q_{i+1} - q_i): exact int qdot^T tau for held torques."""
    qs = np.vstack([q, q_final[None]])
    return np.concatenate([[0.0], np.cumsum(np.sum(tau * np.diff(qs, axis=0), axis=1))])


def contact_onset(t: np.ndarray, contact: np.ndarray) -> float | None:
    idx = np.flatnonzero(contact)
    return float(t[idx[0]]) if len(idx) else None


def max_torque_ratio(tau: np.ndarray, T) -> float:
    """max_k,i |tau_i| / T_i."""
    return float(np.max(np.abs(tau) / np.asarray(T, dtype=float)))


def lyapunov_increase_fraction(V: np.ndarray, contact: np.ndarray) -> tuple[float | None, int]:
    """Fraction of consecutive in-contact sample pairs where V (27) increased, and their count."""
    both = contact[1:] & contact[:-1]
    pairs = int(both.sum())
    if pairs == 0:
        return None, 0
    return float(np.sum((V[1:] > V[:-1]) & both) / pairs), pairs


def trajectory_metrics(traj, sc: Scenario) -> dict[str, float | None]:
    """The Table 2 indices of a recorded trajectory, computed with numpy."""
    x_d = np.asarray(sc.targets.x_d)
    f_d = np.asarray(sc.targets.f_d_eq1)
    onset = np.cumsum(traj.contact) > 0
    E = supplied_energy(traj.q, traj.q_final, traj.tau)
    frac, pairs = lyapunov_increase_fraction(traj.V, traj.contact)
    return {
        "l2_position_error": l2_norm(traj.x - x_d),
        "l2_force_error": l2_norm(traj.f_e - f_d, onset),
        "l2_force_error_in_contact": l2_norm(traj.f_e - f_d, traj.contact),
        "max_energy": float(np.max(np.abs(E))),
        "contact_time": contact_onset(traj.t, traj.contact),
        "max_torque_ratio": max_torque_ratio(traj.tau, [float(t) for t in sc.robot.T]),
        "lyapunov_increase_fraction": frac,
        "lyapunov_pairs": pairs,
    }


@dataclass(frozen=True)
class Equilibrium:
    """The equilibrium (17) of the loop with the scenario's environment.

    ``exists`` is False when s_P cannot balance s_F (|s_F| reaches M_P). ``s_E_linear`` tells
    whether the measured-force term s_E(f_e) of the implemented controller is in its linear
    range there; only then is (17) also the equilibrium of the implemented loop.
    """

    exists: bool
    x: tuple[float, ...] | None
    f_e: tuple[float, ...] | None
    in_contact: bool
    s_E_linear: bool | None
    note: str

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def _gains(sc: Scenario, G: np.ndarray | None) -> dict[str, np.ndarray]:
    if G is None:
        from fpc_verify.sim.simulate import gain_array  # local: simulate imports this module

        G = gain_array(sc.gains)
    return dict(zip(_G_ROWS, np.asarray(G, dtype=float), strict=True))


def equilibrium(sc: Scenario, G: np.ndarray | None = None) -> Equilibrium:
    """Solve (17), s_F(K_F f_bar*) = -s_P(K_P x_bar*), with f_e = f_e(x*) of the environment.

    Plane: f_e = -k d n with depth d = -n.(x - p) >= 0; x*(d) follows componentwise from
    (17) and d solves d + n.(x*(d) - p) = 0, strictly increasing in d (unique root).
    Spring (4)/(5): (17) splits into m scalar increasing equations.
    """
    g = _gains(sc, G)
    kind = sc.gains.saturation
    f_d = np.asarray(sc.targets.f_d_eq1, dtype=float)
    x_d = np.asarray(sc.targets.x_d, dtype=float)
    env = sc.environment
    m = len(x_d)
    bound = np.full(m, np.inf) if env.force_bound is None else np.asarray(env.force_bound)

    g = {k: [float(v) for v in vals] for k, vals in g.items()}  # scalar math: fast bisection

    def sF(j, z):
        return sigma(kind["F"], g["K_F"][j] * float(z), g["L_F"][j], g["M_F"][j])

    def x_of(fe: np.ndarray) -> np.ndarray:
        """x* componentwise from (17); +-inf where s_P cannot balance s_F (|s_F| >= M_P)."""
        out = np.empty(m)
        for j in range(m):
            y = -sF(j, fe[j] - f_d[j])
            z = sigma_inverse(kind["P"], y, g["L_P"][j], g["M_P"][j])
            out[j] = x_d[j] + z / g["K_P"][j] if z is not None else math.copysign(np.inf, y)
        return out

    def done(x, fe, contact, note):
        lin = kind["E"] == "sigma_h" and np.all(np.abs(fe) <= g["M_E"])
        lin = lin or (kind["E"] == "sigma_s" and np.all(np.abs(fe) <= g["L_E"]))
        return Equilibrium(
            True, tuple(map(float, x)), tuple(map(float, fe)), contact, bool(lin), note
        )

    none = Equilibrium(
        False,
        None,
        None,
        False,
        None,
        "no equilibrium found: |s_F(K_F f_bar)| reaches M_P (in floating point), so "
        "s_P cannot balance it",
    )
    if env.kind == "spring":
        Ke, xe = np.asarray(env.K_e), np.asarray(env.x_e)
        x = np.empty(m)
        for j in range(m):

            def phi(xj, j=j):
                fe = min(max(Ke[j] * (xj - xe[j]), -bound[j]), bound[j])
                return sF(j, fe - f_d[j]) + sigma(
                    kind["P"], g["K_P"][j] * float(xj - x_d[j]), g["L_P"][j], g["M_P"][j]
                )

            lo, hi, w = x_d[j] - 1.0, x_d[j] + 1.0, 1.0
            while (phi(lo) > 0 or phi(hi) < 0) and w < 1e6:
                w *= 2
                lo, hi = x_d[j] - w, x_d[j] + w
            if phi(lo) * phi(hi) > 0:
                return none
            x[j] = brentq(phi, lo, hi, xtol=1e-14, rtol=1e-15)
        fe = np.clip(Ke * (x - xe), -bound, bound)
        return done(x, fe, True, "spring (4): equilibrium (17) solved componentwise")
    n, p, k = np.asarray(env.normal), np.asarray(env.point), env.stiffness

    def force(d):
        lam = k * d
        for j in range(m):
            if n[j] != 0:
                lam = min(lam, bound[j] / abs(n[j]))
        return -lam * n

    x0 = x_of(np.zeros(m))
    if np.all(np.isfinite(x0)) and float(n @ (x0 - p)) >= 0:
        return done(
            x0,
            np.zeros(m),
            False,
            "free-space equilibrium: (17) with f_e = 0 lies outside the plane",
        )

    def gap(d):
        # d + n.(x*(d) - p): each term n_j x*_j(d) is nondecreasing in d, so gap is increasing
        x = x_of(force(d))
        terms = [n[j] * (x[j] - p[j]) for j in range(m) if n[j] != 0]
        return d + sum(terms)  # nan if one term is +inf and another -inf

    lo, hi = 0.0, 1e-6
    while not gap(hi) > 0:
        if math.isnan(gap(hi)) or hi > 1e3:
            return none
        lo, hi = hi, 2 * hi
    for _ in range(200):  # bisection: gap may be infinite at the ends of the bracket
        mid = 0.5 * (lo + hi)
        v = gap(mid)
        if math.isnan(v):
            return none
        lo, hi = (mid, hi) if v < 0 else (lo, mid)
        if hi - lo <= 1e-15 * max(hi, 1e-300):
            break
    d = 0.5 * (lo + hi)
    fe = force(d)
    x = x_of(fe)
    if not np.all(np.isfinite(x)):
        return none
    return done(x, fe, True, f"in contact: depth {d:.6g} m, normal force {k * d:.6g} N")
