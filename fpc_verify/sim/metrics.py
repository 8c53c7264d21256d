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

from dataclasses import dataclass

import numpy as np

from fpc_verify.model.plane import wall_rotation
from fpc_verify.model.saturation_forms import numpy_sigma, sigma_inverse  # noqa: F401 (re-export)
from fpc_verify.model.scenario import Scenario
from fpc_verify.paper.equilibrium import numeric

numpy_sigma("sigma_h"), numpy_sigma("sigma_s")  # generate both once, at import

_G_ROWS = ("K_P", "K_F", "K_D", "A", "B", "M_P", "L_P", "M_F", "L_F", "M_D", "L_D", "M_E", "L_E")


def sigma(kind: str, z, L: float, M: float):
    """sigma_h (44) or sigma_s (45)-(46), vectorised (a float in, a float out).

    Generated from the one definition, :func:`fpc_verify.model.saturation.sigma_expr`.
    """
    out = numpy_sigma(kind)(np.asarray(z, dtype=float), np.asarray(L, float), np.asarray(M, float))
    return float(out) if isinstance(z, float | int) else np.asarray(out, dtype=float)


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
    """The equilibrium (17) with f_e = f_e(x*) of the environment, for gains ``G`` (a gain array
    row set) or the scenario's: a numeric view of :func:`fpc_verify.paper.equilibrium.numeric`,
    the one solver of (17) (the certificate proves its spring root in ball arithmetic).

    With ``frame = "wall"`` the loop's equilibrium is that of (7) in z = R x, per wall-frame
    axis St_j(z_j*) = 0 (:func:`fpc_verify.sim.lyapunov.wall_equilibrium`), which differs from
    the world-frame (17) with the same numbers.
    """
    g = _gains(sc, G)
    kind = sc.gains.saturation
    if sc.frame == "wall":
        return _wall_equilibrium(sc, g)
    sol = numeric(sc, {k: g[k] for k in ("K_P", "K_F", "M_P", "L_P", "M_F", "L_F")})
    if sol is None:
        return Equilibrium(
            False,
            None,
            None,
            False,
            None,
            "no equilibrium found: |s_F(K_F f_bar)| reaches M_P (in floating point), so "
            "s_P cannot balance it",
        )
    fe = np.asarray(sol.f_e)
    lin = kind["E"] == "sigma_h" and np.all(np.abs(fe) <= g["M_E"])
    lin = lin or (kind["E"] == "sigma_s" and np.all(np.abs(fe) <= g["L_E"]))
    return Equilibrium(True, sol.x, sol.f_e, sol.in_contact, bool(lin), sol.note)


def _wall_equilibrium(sc: Scenario, g: dict[str, np.ndarray]) -> Equilibrium:
    from fpc_verify.sim.lyapunov import wall_equilibrium

    sol = wall_equilibrium(sc, g)
    if sol is None:
        return Equilibrium(
            False,
            None,
            None,
            False,
            None,
            "no wall-frame equilibrium: some St_j of Proposition 1'' has no root "
            "(|s_F(K_F f_bar)| reaches M_P on a wall-frame axis)",
        )
    x, fe, contact, note, _ = sol
    fz = np.asarray(wall_rotation(sc)) @ np.asarray(fe)
    kind = sc.gains.saturation["E"]
    lin = bool(np.all(np.abs(fz) <= (g["M_E"] if kind == "sigma_h" else g["L_E"])))
    return Equilibrium(True, x, fe, contact, lin, note)
