"""Float view of the certificate's Lyapunov function along a simulated run (Propositions 1', 1'').

:mod:`fpc_verify.paper.level_sets` owns the functions in ball arithmetic; this module evaluates
the *same* closed forms in floats (numpy, vectorised over samples), so that ``simulate`` can
plot the V the certificate is about and the level l* it compares V(0) with:

    V = 1/2 qdot^T H(q) qdot + sum_j (Phi_j(z_j) - Phi_j(z_j*)) + W(theta),
    St_j(r) = sigma_Fj(k_Fj (g_j(r) - f_dj)) + sigma_Pj(k_Pj (r - z_dj)) + g_j(r) - psi_j(g_j(r)),
    Phi_j(r) = int_{c_j}^r St_j,   W(theta) = sum_j int_0^{theta_j} sigma_Dj(k_Dj s) ds / b_j,

z = x for a spring (Proposition 1', world frame) and z = R x for a plane with the controller in
the wall frame (Proposition 1''), psi = s_E (the simulator's controller term). The test
``tests/test_wall_frame_sim.py`` holds these floats to level_sets' balls at random points.

Nothing here is a proof: V(t) of a *sampled* loop (zero-order hold at T_s, RK4 substeps,
encoder quantisation, force noise) may increase between samples; the continuous-time loop's
dV/dt <= 0 is what the certificate proves.

The same St_j gives the wall-frame equilibrium of the implemented loop (:func:`wall_equilibrium`):
z_j* with St_j(z_j*) = 0 per wall-frame axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from fpc_verify.model.plane import wall_rotation
from fpc_verify.model.saturation_forms import numpy_sigma, scalar_sigma


def sat_value(kind: str, y, L: float, M: float):
    """sigma(y) (44)-(46), or y for ``kind == "identity"`` (floats, vectorised)."""
    if kind == "identity":
        return np.asarray(y, dtype=float)
    if np.ndim(y) == 0:  # a root search calls this on floats: no numpy call overhead
        return scalar_sigma(kind)(float(y), float(L), float(M))
    y = np.asarray(y, dtype=float)
    return np.asarray(numpy_sigma(kind)(y, np.asarray(L, float), np.asarray(M, float)), float)


def sat_primitive(kind: str, y, L: float, M: float):
    """int_0^y sigma(r) dr in closed form (level_sets.Sat.primitive in floats)."""
    y = np.asarray(y, dtype=float)
    if kind == "identity":
        return 0.5 * y * y
    a = np.abs(y)
    if kind == "sigma_h":
        return np.where(a <= M, 0.5 * a * a, M * a - 0.5 * M * M)
    w = M - L
    r = np.maximum(a - L, 0.0) / w
    logcosh = r + np.log1p(np.exp(-2.0 * r)) - math.log(2.0)  # log cosh r, no overflow
    return np.where(a <= L, 0.5 * a * a, 0.5 * L * L + L * (a - L) + w * w * logcosh)


@dataclass(frozen=True)
class Sat:
    kind: str  # "sigma_h", "sigma_s" or "identity"
    L: float = 0.0
    M: float = 0.0

    def value(self, y):
        return sat_value(self.kind, y, self.L, self.M)

    def primitive(self, y):
        return sat_primitive(self.kind, y, self.L, self.M)

    def scalar(self, y: float) -> float:
        return y if self.kind == "identity" else scalar_sigma(self.kind)(y, self.L, self.M)


def saturation(kind: str, L, M) -> Sat:
    M = float(M)
    return Sat(kind, M if (kind == "sigma_h" or L is None) else float(L), M)


@dataclass(frozen=True)
class Axis:
    """St_j and Phi_j of one axis (level_sets.Axis in floats): ``env`` "spring", "wall", "free"."""

    env: str
    k: float
    c: float
    kF: float
    fd: float
    kP: float
    zd: float
    sF: Sat
    sP: Sat
    psi: Sat
    cap: float = math.inf  # |g| <= cap on a wall (the bound (5)); only the equilibrium uses it

    def g(self, r):
        r = np.asarray(r, dtype=float)
        if self.env == "spring":
            return self.k * (r - self.c)
        if self.env == "wall":
            return np.maximum(self.k * np.minimum(r - self.c, 0.0), -self.cap)
        return 0.0 * r

    def st(self, r):
        g = self.g(r)
        return (
            self.sF.value(self.kF * (g - self.fd))
            + self.sP.value(self.kP * (np.asarray(r, float) - self.zd))
            + (g - self.psi.value(g))
        )

    def st_float(self, r: float) -> float:
        """St(r) for one float (the root search's inner loop: no numpy)."""
        if self.env == "spring":
            g = self.k * (r - self.c)
        elif self.env == "wall":
            g = max(self.k * min(r - self.c, 0.0), -self.cap)
        else:
            g = 0.0
        return (
            self.sF.scalar(self.kF * (g - self.fd))
            + self.sP.scalar(self.kP * (r - self.zd))
            + (g - self.psi.scalar(g))
        )

    def _contact(self, y):
        force = self.sF.primitive(self.kF * (y - self.fd)) - self.sF.primitive(-self.kF * self.fd)
        return force / (self.k * self.kF) + (0.5 * y * y - self.psi.primitive(y)) / self.k

    def phi(self, r):
        """int_c^r St (c: the axis' reference point), closed form."""
        r = np.asarray(r, dtype=float)
        kP, zd, c = self.kP, self.zd, self.c
        pos = (self.sP.primitive(kP * (r - zd)) - self.sP.primitive(kP * (c - zd))) / kP
        free = self.sF.value(-self.kF * self.fd) * (r - c)
        if self.env == "free":
            return free + pos
        if self.env == "spring":
            return pos + self._contact(self.k * (r - c))
        return pos + np.where(r <= c, self._contact(self.k * np.minimum(r - c, 0.0)), free)

    def root(self, lo: float = -50.0, hi: float = 50.0) -> float | None:
        """z* with St(z*) = 0 (St increasing), by bisection to the last bits; None if St has
        no sign change on [lo, hi] (e.g. s_P cannot balance s_F on a free axis)."""
        st = self.st_float
        if not (st(lo) < 0 < st(hi)):
            return None
        a, b = lo, hi
        for _ in range(200):
            mid = 0.5 * (a + b)
            if mid in (a, b):
                break
            if st(mid) < 0:
                a = mid
            else:
                b = mid
        return 0.5 * (a + b)


def statement(sc) -> str | None:
    """Which end-to-end statement V belongs to: "1'" (spring), "1''" (plane, wall frame), or
    None (world-frame gains on a plane: not covered, no V of this family exists)."""
    if sc.environment.kind == "spring":
        return "1'"
    return "1''" if sc.frame == "wall" else None


def axes(sc, G: dict | None = None) -> list[Axis]:
    """The axes of :func:`statement`'s V, psi = s_E; ``G`` (gain rows by name) replaces the
    scenario's gains (level_sets.spring_axes / wall_axes in floats)."""
    g = sc.gains
    rows = {k: [float(v) for v in getattr(g, k)] for k in ("K_P", "K_F", "M_P", "M_F", "M_E")}
    for t in "PFE":
        L = getattr(g, f"L_{t}")
        rows[f"L_{t}"] = rows[f"M_{t}"] if L is None else [float(v) for v in L]
    if G is not None:
        rows |= {k: [float(v) for v in G[k]] for k in rows}
    sat, env, tg = g.saturation, sc.environment, sc.targets
    sid = statement(sc)
    if sid is None:
        raise ValueError("world-frame gains on a plane: no V of Propositions 1'/1'' applies")

    def sats(j):
        return (
            saturation(sat["F"], rows["L_F"][j], rows["M_F"][j]),
            saturation(sat["P"], rows["L_P"][j], rows["M_P"][j]),
            saturation(sat["E"], rows["L_E"][j], rows["M_E"][j]),
        )

    out = []
    if sid == "1'":
        for j in range(sc.m):
            sF, sP, sE = sats(j)
            k, c = float(env.K_e[j]), float(env.x_e[j])
            fd, xd = float(tg.f_d_eq1[j]), float(tg.x_d[j])
            out.append(Axis("spring", k, c, rows["K_F"][j], fd, rows["K_P"][j], xd, sF, sP, sE))
        return out
    R = np.asarray(wall_rotation(sc), dtype=float)
    zd, fd = R @ np.asarray(tg.x_d, float), R @ np.asarray(tg.f_d_eq1, float)
    p = R @ np.asarray(env.point, float)
    for j, kind in enumerate(("free", "wall")):
        sF, sP, sE = sats(j)
        c = p[j] if kind == "wall" else zd[j]
        kj, kP = rows["K_F"][j], rows["K_P"][j]
        out.append(Axis(kind, float(env.stiffness), c, kj, fd[j], kP, zd[j], sF, sP, sE))
    return out


def frame_map(sc) -> np.ndarray:
    """R with z = R x: the identity for a spring, the wall frame's rows (t, n) for a plane."""
    return np.asarray(wall_rotation(sc), dtype=float)


def storage(ax: list[Axis], z: np.ndarray, z_star) -> np.ndarray:
    """U(z) - U* = sum_j Phi_j(z_j) - Phi_j(z_j*) for z of shape (..., m)."""
    z = np.asarray(z, dtype=float)
    return sum(a.phi(z[..., j]) - a.phi(z_star[j]) for j, a in enumerate(ax))


def filter_storage(sc, theta: np.ndarray) -> np.ndarray:
    """W(theta) = sum_j int_0^theta_j sigma_Dj(k_Dj r) dr / b_j, theta (..., m) in the
    controller's frame."""
    g = sc.gains
    theta = np.asarray(theta, dtype=float)
    total = np.zeros(theta.shape[:-1])
    for j in range(theta.shape[-1]):
        s = saturation(g.saturation["D"], None if g.L_D is None else g.L_D[j], g.M_D[j])
        kD, b = float(g.K_D[j]), float(g.B[j])
        total = total + s.primitive(kD * theta[..., j]) / (kD * b)
    return total


@dataclass(frozen=True)
class LyapunovTrace:
    """V(t_k) of the certificate along a run and the level l* it is compared with."""

    statement_id: str
    t: np.ndarray
    V: np.ndarray
    kinetic: np.ndarray
    U: np.ndarray
    W: np.ndarray
    z_star: tuple[float, ...]
    level_lower: float | None = None  # l*(Q) from below (level_sets.level_lower_bound)
    level_upper: float | None = None

    @property
    def max_increase(self) -> float:
        """The largest V(t_{k+1}) - V(t_k) (0 if V never increased)."""
        d = np.diff(self.V)
        return float(max(d.max(), 0.0)) if len(d) else 0.0

    @property
    def max_rise(self) -> float:
        """The largest V(t) - V(0) (0 if V stayed at or below V(0))."""
        return float(max((self.V - self.V[0]).max(), 0.0))

    def to_dict(self) -> dict:
        return {
            "statement_id": self.statement_id,
            "V0": float(self.V[0]),
            "V_final": float(self.V[-1]),
            "V_max": float(self.V.max()),
            "max_increase_between_samples": self.max_increase,
            "max_rise_above_V0": self.max_rise,
            "increasing_pairs": int(np.sum(np.diff(self.V) > 0)),
            "pairs": int(len(self.V) - 1),
            "level_lower": self.level_lower,
            "level_upper": self.level_upper,
            "below_level": None
            if self.level_lower is None
            else bool(float(self.V.max()) < self.level_lower),
            "z_star": list(self.z_star),
        }


def trace(sc, traj, level: bool = True) -> LyapunovTrace | None:
    """V(t_k) at the samples of a recorded trajectory (true q, qdot; theta as the controller
    used it, in its frame), and with ``level`` the bounds of l*(W) of level_sets; None when
    :func:`statement` is None or an axis has no root."""
    sid = statement(sc)
    if sid is None:
        return None
    ax = axes(sc)
    zs = [a.root() for a in ax]
    if any(z is None for z in zs):
        return None
    from fpc_verify.sim.reference import numeric_model

    num = numeric_model(sc)
    q, qd = np.asarray(traj.q, float), np.asarray(traj.qd, float)
    H = num.H(q)
    kin = 0.5 * np.einsum("ki,kij,kj->k", qd, H, qd)
    z = np.asarray(traj.x, float) @ frame_map(sc).T
    U = storage(ax, z, zs)
    W = filter_storage(sc, traj.velocity)
    lo = hi = None
    if level:
        lo, hi = level_bounds(sc)
    return LyapunovTrace(sid, np.asarray(traj.t), kin + U + W, kin, U, W, tuple(zs), lo, hi)


def level_bounds(sc) -> tuple[float | None, float | None]:
    """(lower, upper) of l*(W) = min over the boundary of W of U(z(q)) - U*, from
    :func:`fpc_verify.paper.level_sets.level_lower_bound` (the lower one rigorous)."""
    from flint import ctx

    from fpc_verify.paper import level_sets as ls
    from fpc_verify.paper import level_sets_wall as lw

    with ctx.workprec(128):
        if statement(sc) == "1''":
            a = lw.wall_axes(sc)
            z_box, z_pt = lw.wall_maps(sc.robot, sc.environment.normal)
        else:
            a = ls.spring_axes(sc)
            z_box, z_pt = ls.world_maps(sc.robot)
        zs = [x.root(-50.0, 50.0) for x in a]
        if any(z is None for z in zs):
            return None, None
        lev = ls.level_lower_bound(a, z_box, z_pt, zs, list(sc.workspace))
    return float(lev["lower"]), float(lev["upper"])


def wall_equilibrium(sc, G: dict | None = None):
    """(x*, f_e*, in contact, note, z*) of the wall-frame loop: St_j(z_j*) = 0 on each
    wall-frame axis (s_E included, so this is the implemented loop's equilibrium),
    x* = R^T z*, f_e* = R^T g(z*) = g_n(z_n*) n. None when an axis has no root. The force
    bound (5), if the file sets one, caps the normal force as the simulator does (Phi, and so
    V, ignore it: Proposition 1'' has no bound)."""
    ax = axes(sc, G)
    env = sc.environment
    if env.force_bound is not None:
        cap = min(b / abs(a) for b, a in zip(env.force_bound, env.normal, strict=True) if a)
        ax[1] = replace(ax[1], cap=float(cap))
    zs = [a.root() for a in ax]
    if any(z is None for z in zs):
        return None
    gn = float(ax[1].g(zs[1]))
    R = frame_map(sc)
    x = R.T @ np.asarray(zs)
    fe = R.T @ np.array([0.0, gn])
    depth = max(ax[1].c - zs[1], 0.0)
    state = f"in contact: depth {depth:.6g} m, normal force {-gn:.6g} N" if gn < 0 else "free"
    note = f"wall frame (Proposition 1''): St_j(z_j*) = 0 per axis (t, n), s_E included: {state}"
    return tuple(map(float, x)), tuple(map(float, fe)), gn < 0, note, tuple(zs)
