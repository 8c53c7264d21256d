"""The falsifier's checks: what a run must not do if a certificate's promises hold.

Four properties are checked on every run (each names what it contradicts):

``saturation``
    The demand u reaches an actuator's limit, max_k,i |u_i| / T_i > 1: (2) clips it, the loop
    is no longer (14) (Assumption 4, supplied by (41)).
``lyapunov``
    V of (27), centred at the equilibrium (17) as corrected (V_c = V - P(xbar*): the same
    increments, see ``fpc_verify.certify``), increases between two samples by more than its
    integration error. Measured on short runs with exact measurements and a fine sample time
    (``T_s / 20``), where the sampled-data loop approximates (11)-(14); the integration error is
    estimated by halving the step (the increase must exceed 10 x the change and persist).
    epsilon of (27) is ``eps`` (default 1e-9: any eps in (0, eps_M) is the certificate's).
``workspace``
    A run starting at rest with P(x0) - P* below half the smallest value of P - P* on the
    boundary of W (sampled, less a Lipschitz slack) leaves W: a certified loop keeps such a
    start in the sublevel set {V_c <= V_c(0)}, inside W (P = int s_F^T K_e^-1 + int s_P^T).
``convergence``
    A run that diverges (non-finite state, or a joint speed past the simulator's limit), or
    completes inside W and ends farther from the equilibrium (17) than both its start and half
    the span of x(W): no convergence within the run. (A slow, lightly damped decay or a small
    sampled-data limit cycle is not flagged: Proposition 1 is about (11)-(14), not about the
    sampled loop, and promises no rate.)
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from fpc_verify.errors import InputError
from fpc_verify.scale.runs import Runs, RunSettings, full_batch, record_batch

KINDS = ("saturation", "lyapunov", "workspace", "convergence")
CHUNK = 256
DIVERGED = 1e9  # the convergence score of a run that diverged
LYAP_DIVISOR, LYAP_SAMPLES = 20, 20


@dataclass(frozen=True)
class Vary:
    """What the search varies: initial states, robot parameters (+-fraction), noise seeds."""

    initial: bool = True
    parameters: float = 0.0
    noise: bool = False

    @classmethod
    def parse(cls, items: list[str]) -> Vary:
        if not items:
            return cls()
        ini, par, noise = False, 0.0, False
        for it in items:
            for part in it.split(","):
                part = part.strip()
                key, _, val = part.partition("=")
                if key == "initial" and not val:
                    ini = True
                elif key == "noise" and not val:
                    noise = True
                elif key == "parameters":
                    txt = val.strip() or "5%"
                    try:
                        par = float(txt[:-1]) / 100 if txt.endswith("%") else float(txt)
                    except ValueError:
                        par = -1.0
                    if not 0 < par < 1:
                        raise InputError(
                            "command line", "--vary", f"parameters=P% needs 0 < P < 100: {part!r}"
                        )
                else:
                    raise InputError(
                        "command line",
                        "--vary",
                        f"expected initial, parameters=P% or noise, got {part!r}",
                    )
        return cls(ini, par, noise)


# ----------------------------------------------------------------------------- the search box


@dataclass(frozen=True)
class Box:
    """Maps z in [0, 1]^D to runs: q in W, qdot, theta(0), parameters; seeds apart."""

    sc: object
    vary: Vary
    qdot_max: np.ndarray
    theta_max: float
    p0: np.ndarray
    span: float = 0.0

    @property
    def dim(self) -> int:
        n, m = self.sc.robot.n, self.sc.robot.m
        d = 2 * n + m if self.vary.initial else 0
        return d + (len(self.p0) if self.vary.parameters else 0)

    def runs(self, Z: np.ndarray, seeds: np.ndarray, rest: np.ndarray | None = None) -> Runs:
        sc, n, m = self.sc, self.sc.robot.n, self.sc.robot.m
        B = len(Z)
        Z = np.clip(Z, 0.0, 1.0)
        W = np.array(sc.workspace)
        if self.vary.initial:
            # strictly inside W: a start on the boundary is outside after rounding
            lo, hi = W[:, 0], W[:, 1]
            pad = 1e-9 * (hi - lo)
            q0 = lo + pad + (hi - lo - 2 * pad) * Z[:, :n]
            qd = self.qdot_max * (2 * Z[:, n : 2 * n] - 1)
            th = self.theta_max * (2 * Z[:, 2 * n : 2 * n + m] - 1)
            if rest is not None:
                qd[rest], th[rest] = 0.0, 0.0
            k = 2 * n + m
        else:
            q0 = np.broadcast_to(np.asarray(sc.q0), (B, n))
            qd, th, k = np.zeros((B, n)), np.zeros((B, m)), 0
        if self.vary.parameters:
            P = self.p0 * (1 + self.vary.parameters * (2 * Z[:, k : k + len(self.p0)] - 1))
        else:
            P = np.broadcast_to(self.p0, (B, len(self.p0)))
        return Runs(np.array(q0), np.array(qd), np.array(th), np.array(P), np.asarray(seeds))


def kinematics(sc, Q: np.ndarray):
    """x(q) (B, m) and J(q) (B, m, n) of the rows of Q (the compiled sympy model, file values)."""
    from fpc_verify.search.constants import models

    nm, _ = models(sc.robot)
    Q = np.atleast_2d(np.asarray(Q, dtype=float))
    X = np.asarray(nm.x(Q), dtype=float).reshape(len(Q), -1)
    J = np.asarray(nm.J(Q), dtype=float).reshape(len(Q), sc.robot.m, sc.robot.n)
    return X, J


def make_box(sc, vary: Vary, speed_time: float = 0.5) -> Box:
    """Velocities up to the size of W (joint range, task range) covered in ``speed_time`` s."""
    from fpc_verify.sim.simulate import parameter_values

    W = np.array(sc.workspace)
    grid = np.stack(np.meshgrid(*[np.linspace(lo, hi, 9) for lo, hi in W]), -1)
    X, _ = kinematics(sc, grid.reshape(-1, sc.robot.n))
    span = float(np.max(X.max(0) - X.min(0)))
    return Box(
        sc,
        vary,
        (W[:, 1] - W[:, 0]) / speed_time,
        span / speed_time,
        parameter_values(sc.robot),
        span,
    )


# ----------------------------------------------------------------------------- evaluation


def lyap_settings(sc, eps: float) -> RunSettings:
    ts = sc.sample_time / LYAP_DIVISOR
    return RunSettings(ts, ts * LYAP_SAMPLES, sc.substeps, None, 0.0, 0.0, eps)


def _lyap_scores(sc, runs: Runs, st: RunSettings):
    """Largest increase of V between samples, per run, its rate (W), V(0), x(0)."""
    _, _, V, x0, done = record_batch(sc, runs, st)
    inc = np.full(len(runs), -np.inf)
    for b in range(len(runs)):
        v = V[b, : max(int(done[b]), 1)]
        if len(v) > 1 and np.isfinite(v).all():
            inc[b] = float(np.max(np.diff(v)))
    return inc, V[:, 0].copy(), x0


def evaluate(robot, scenario, runs: Runs, settings: RunSettings, ctx: dict) -> dict:
    """Scores (> 0: violated) of every check for B runs, with what each needs to be judged."""
    sc = dataclasses.replace(scenario, robot=robot) if robot is not None else scenario
    res = full_batch(sc, runs, settings)
    out = res.out
    B = len(runs)
    scores = {k: np.full(B, -np.inf) for k in KINDS}
    checks = ctx["checks"]
    if "saturation" in checks:
        scores["saturation"] = out[:, 8] - 1.0
    lst = lyap_settings(sc, settings.eps)
    inc, V0, x0 = _lyap_scores(sc, runs, lst)
    if "lyapunov" in checks:
        tol = 1e-9 * (1.0 + np.abs(V0))
        scores["lyapunov"] = (inc - tol) / lst.sample_time  # a rate, W
    status = np.array([r.status for r in res.results])
    rest = (np.abs(runs.qdot0).max(1) == 0) & (np.abs(runs.theta0).max(1) == 0)
    if "workspace" in checks and ctx.get("level") is not None:
        left = (status == "left workspace") & rest
        scores["workspace"] = np.where(left, ctx["level"] - V0, -np.inf)
    if "convergence" in checks and ctx.get("x_star") is not None:
        e0 = np.linalg.norm(x0 - np.asarray(ctx["x_star"]), axis=1)
        ef = np.array(
            [
                np.nan if r.final_position_error is None else r.final_position_error
                for r in res.results
            ]
        )
        far = np.maximum(e0, 0.5 * ctx["span"])
        conv = np.where(status == "ok", ef - far, -np.inf)
        conv = np.where((status == "nan") | (status == "diverged"), DIVERGED, conv)
        scores["convergence"] = conv
    return {
        "scores": {k: v.tolist() for k, v in scores.items()},
        "status": status.tolist(),
        "max_demand": out[:, 8].tolist(),
        "V0": V0.tolist(),
    }


# ----------------------------------------------------------------------------- judging


def workspace_level(sc) -> tuple[float | None, str]:
    """Level below which a start at rest must stay in W if certified: half of min_{dW} (P - P*),
    as P values (uncentred), sampled on the faces and inside with a Lipschitz slack."""
    if sc.environment.kind != "spring":
        return None, "workspace check needs the spring (4): P of (27) uses K_e^-1"
    n = sc.robot.n
    W = np.array(sc.workspace)
    kf = max(3, int(round(2048 ** (1.0 / max(n - 1, 1)))))
    ki = max(3, int(round(4096 ** (1.0 / n))))
    faces, hf = [], 0.0
    for i in range(n):
        others = [np.linspace(lo, hi, kf) for j, (lo, hi) in enumerate(W) if j != i]
        mesh = (
            np.stack(np.meshgrid(*others, indexing="ij"), -1).reshape(-1, n - 1)
            if n > 1
            else np.zeros((1, 0))
        )
        d = [(hi - lo) / (kf - 1) for j, (lo, hi) in enumerate(W) if j != i]
        hf = max(hf, 0.5 * math.sqrt(sum(x * x for x in d)))
        for side in (0, 1):
            faces.append(np.insert(mesh, i, W[i, side], axis=1))
    F = np.concatenate(faces)
    inner = np.stack(
        np.meshgrid(*[np.linspace(lo, hi, ki) for lo, hi in W], indexing="ij"), -1
    ).reshape(-1, n)
    hi_ = 0.5 * math.sqrt(sum(((hi - lo) / (ki - 1)) ** 2 for lo, hi in W))
    st = RunSettings(sc.sample_time, sc.sample_time, sc.substeps, None, 0.0, 0.0, 1e-9)
    pts = np.concatenate([F, inner])
    z = np.zeros((len(pts), n))
    runs = Runs(
        pts,
        z,
        np.zeros((len(pts), sc.robot.m)),
        np.broadcast_to(make_box(sc, Vary()).p0, (len(pts), len(make_box(sc, Vary()).p0))).copy(),
        np.zeros(len(pts), dtype=np.int64),
    )
    try:
        _, _, V, _, _ = record_batch(sc, runs, st)
    except InputError as exc:  # e.g. a singular point on the boundary
        return None, f"workspace check skipped: {exc.problem}"
    P = V[:, 0]
    _, J = kinematics(sc, pts)
    g = sc.gains
    grad = math.sqrt(sum((a + b) ** 2 for a, b in zip(g.M_F, g.M_P, strict=True)))  # |s_F + s_P|
    Jmax = 1.25 * float(np.max(np.linalg.norm(J, axis=(1, 2))))  # sampled, with 25% slack
    L = grad * Jmax
    Bs, Ps = float(P[: len(F)].min()), float(P[len(F) :].min())
    level = 0.5 * (Bs - L * hf) + 0.5 * (Ps - L * hi_)
    return level, (
        f"starts at rest with P(x0) < {level:.6g} (half of min P - P* on dW: boundary min "
        f"{Bs:.6g}, interior min {Ps:.6g}, slack {L:.3g} x grid step)"
    )


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x:.6g}" for x in v) + ")"


def describe(sc, kind: str, run: dict, value: float, extra: str = "") -> str:
    q = np.degrees(run["q0"])
    X, J = kinematics(sc, np.array([run["q0"]]))
    xd = J[0] @ np.array(run["qdot0"])
    state = (
        f"q(0) = {_fmt(q)} deg, qdot(0) = {_fmt(run['qdot0'])} rad/s (xdot = {_fmt(xd)} m/s), "
        f"theta(0) = {_fmt(run['theta0'])} m/s, seed {run['seed']}"
    )
    what = {
        "saturation": f"max |u_i| / T_i = {value + 1:.6g} > 1 (torque at its limit, (2))",
        "lyapunov": f"V (27) increases at {value:+.4g} W {extra}",
        "workspace": f"q leaves the workspace box {extra}",
        "convergence": (
            "diverges (non-finite state or runaway joint speed)"
            if value >= DIVERGED
            else f"ends {value:.3g} m beyond max(start distance, half the span of x(W)) from "
            "the equilibrium (17)"
        ),
    }[kind]
    return f"{what}; {state}"


def confirm(sc, kind: str, one: Runs, settings: RunSettings, ctx: dict):
    """Re-run one run alone (B = 1); return (value, outputs, extra) or None if not violated."""
    ev = evaluate(None, sc, one, settings, ctx)
    value = ev["scores"][kind][0]
    res = full_batch(sc, one, settings)
    outputs = {
        "out_hex": [float(v).hex() for v in res.out[0]],
        "final_hex": [float(v).hex() for v in res.final[0]],
        "status": res.results[0].status,
    }
    extra = ""
    if kind == "lyapunov":
        st1 = lyap_settings(sc, settings.eps)
        st2 = dataclasses.replace(st1, sample_time=st1.sample_time / 2)
        i1, v0, _ = _lyap_scores(sc, one, st1)
        i2, _, _ = _lyap_scores(sc, one, st2)
        r1, r2 = i1[0] / st1.sample_time, i2[0] / st2.sample_time
        err = abs(r1 - r2)
        tol = 1e-9 * (1 + abs(v0[0])) / st2.sample_time
        if not (r1 > 0 and r2 > 0 and min(r1, r2) > 10 * err + tol):
            return None
        _, _, V, _, _ = record_batch(sc, one, st1)
        outputs["V_hex"] = [float(v).hex() for v in V[0]]
        extra = (
            f"(largest increase between samples at T_s/{LYAP_DIVISOR}: {r1:+.4g} W, at "
            f"T_s/{2 * LYAP_DIVISOR}: {r2:+.4g} W; integration error estimate {err:.2g} W)"
        )
    elif kind == "workspace":
        extra = f"from a start at rest with P(x0) = {ev['V0'][0]:.6g}; {ctx['level_note']}"
    if not value > 0:
        return None
    return value, outputs, extra
