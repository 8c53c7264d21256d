"""Falsification: search the batch simulator for a run that breaks what a certificate promises.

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

The search samples the box (initial q in W, at rest and with velocities, theta(0), robot
parameters within ``parameters=P%``, noise seeds), then runs CMA-ES (the ``cma`` package) on
each property's violation measure. Runs go in chunks of >= 256 per simulator call, on Dask.
A found violation is ``refuted (by simulation)`` with the run's exact inputs (saved for
``fpc-verify simulate --replay``); nothing found is ``not refuted (N runs, budget)``, never
``proved``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fpc_verify.errors import InputError
from fpc_verify.scale.runs import Runs, RunSettings, full_batch, record_batch

KINDS = ("saturation", "lyapunov", "workspace", "convergence")
REFUTED, NOT_REFUTED = "refuted (by simulation)", "not refuted"
CHUNK = 256
DIVERGED = 1e9  # the convergence score of a run that diverged
LYAP_DIVISOR, LYAP_SAMPLES = 20, 20
FORMAT = "fpc-verify counterexample 1"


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


@dataclass
class Counterexample:
    """A run that violates ``kind``; ``run`` and ``settings`` reproduce it bit for bit."""

    kind: str
    detail: str
    value: float
    scenario: str
    overrides: list[str]
    settings: dict
    run: dict
    outputs: dict
    certificate_verdict: str | None = None

    def to_dict(self) -> dict:
        return {"format": FORMAT, **dataclasses.asdict(self)}

    @classmethod
    def from_dict(cls, d: dict, source: str = "counterexample") -> Counterexample:
        if d.get("format") != FORMAT:
            raise InputError(source, "format", f"expected {FORMAT!r}")
        try:
            return cls(**{k: d[k] for k in cls.__dataclass_fields__})
        except KeyError as exc:
            raise InputError(source, str(exc.args[0]), "missing") from None

    def save(self, path: str | Path) -> None:
        from fpc_verify.scale.table import atomic_write

        atomic_write(Path(path), (json.dumps(self.to_dict(), indent=1) + "\n").encode())


@dataclass
class FalsifyResult:
    """``status`` is ``refuted (by simulation)`` (with the counterexample) or ``not refuted``."""

    status: str
    runs: int
    budget: float
    elapsed: float
    checks: list[str]
    counterexample: Counterexample | None = None
    best: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    @property
    def line(self) -> str:
        if self.counterexample is not None:
            return f"{REFUTED}: {self.counterexample.kind}: {self.counterexample.detail}"
        return f"{NOT_REFUTED} ({self.runs} runs, budget {self.budget:g} s)"

    def to_dict(self) -> dict:
        return {
            "status": self.status,
            "line": self.line,
            "runs": self.runs,
            "budget": self.budget,
            "elapsed": self.elapsed,
            "checks": list(self.checks),
            "best": dict(self.best),
            "notes": list(self.notes),
            "counterexample": None
            if self.counterexample is None
            else self.counterexample.to_dict(),
        }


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
    """x(q) and J(q) of the rows of Q with the simulator's compiled kinematics."""
    from fpc_verify.sim import simulate as S

    mod = S.kernel(sc.robot)
    w = np.zeros(mod.W_LEN)
    mod.robot_consts(np.ascontiguousarray(S.parameter_values(sc.robot)), w)
    X, J = np.zeros((len(Q), mod.M)), np.zeros((len(Q), mod.M, mod.N))
    for i, q in enumerate(Q):
        mod.robot_kin(w, np.ascontiguousarray(q, dtype=float), X[i], J[i])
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


def falsify_task(robot, scenario, runs: int, budget: float, row: dict) -> dict:
    """``sweep --falsify K``: K runs on one point, in this worker; the row gains two columns."""
    try:
        r = falsify(
            dataclasses.replace(scenario, robot=robot), runs=runs, budget=budget, client=False
        )
        cx = r.counterexample
        row = {
            **row,
            "falsified": r.line if cx is None else REFUTED,
            "violation": None if cx is None else f"{cx.kind}: {cx.detail}",
        }
    except Exception as exc:  # noqa: BLE001 - the certificate row stays; the search failed
        row = {**row, "falsified": "error", "violation": f"{exc.__class__.__name__}: {exc}"}
    return row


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


# ----------------------------------------------------------------------------- the driver


def falsify(
    scenario,
    *,
    runs: int = 4096,
    budget: float = 60.0,
    vary: Vary | list[str] | None = None,
    checks: tuple[str, ...] = KINDS,
    lyapunov: str = "paper",
    eps: float = 1e-9,
    seed: int = 0,
    set: list[str] = (),
    client=None,
    scheduler: str | None = None,
    workers: int | None = None,
    progress=None,
) -> FalsifyResult:
    """Search for a violation; return ``refuted (by simulation)`` with a counterexample, or
    ``not refuted`` (never ``proved``).

    Parameters
    ----------
    scenario
        A scenario file or a loaded :class:`~fpc_verify.model.scenario.Scenario`.
    runs, budget
        At most ``runs`` simulations (rounded up to whole chunks) and ``budget`` seconds of
        search (checked between chunks; cluster startup not counted).
    vary
        ``["initial"]`` (default), ``"parameters=5%"``, ``"noise"`` (combinations allowed).
    checks, lyapunov, eps
        The properties (:data:`KINDS`); ``lyapunov="none"`` drops V; eps of (27).
    client, scheduler, workers
        A ``distributed.Client``, or ``False`` to run in this process; else a new client on
        ``scheduler`` or a local cluster of ``workers``.
    """
    from fpc_verify.model.scenario import Scenario, load_scenario
    from fpc_verify.sim.metrics import equilibrium

    t0 = time.monotonic()
    overrides = list(set)
    if isinstance(scenario, Scenario):
        sc, path = scenario, scenario.source
    else:
        path = str(scenario)
        sc = load_scenario(path, overrides)
    if not isinstance(vary, Vary):
        vary = Vary.parse([vary] if isinstance(vary, str) else list(vary or []))
    if runs < 1:
        raise InputError("command line", "--runs", f"must be a positive integer, got {runs}")
    if not budget > 0:
        raise InputError("command line", "--budget", f"must be positive, got {budget}")
    if lyapunov not in ("paper", "none"):
        raise InputError("command line", "--lyapunov", f"expected paper or none, got {lyapunov!r}")
    if not 0 < eps < 1:
        raise InputError("command line", "--eps", f"must be in (0, 1), got {eps}")
    checks = [k for k in checks if k != "lyapunov" or lyapunov == "paper"]
    notes = []
    if sc.environment.kind != "spring" and "lyapunov" in checks:
        checks.remove("lyapunov")
        notes.append("lyapunov: V (27) needs the spring (4) (K_e^-1); not checked")
    settings = RunSettings.of(sc, eps)
    box = make_box(sc, vary)
    ctx: dict = {"checks": checks}
    if "workspace" in checks:
        ctx["level"], ctx["level_note"] = workspace_level(sc)
        if ctx["level"] is None:
            notes.append(ctx["level_note"])
    eq = equilibrium(sc)
    ctx["span"] = box.span
    ctx["x_star"] = list(eq.x) if eq is not None and eq.exists else None
    rng = np.random.default_rng(seed)

    def seeds(B):
        if vary.noise:
            return rng.integers(0, 2**62, B)
        return np.full(B, sc.sensors.seed, dtype=np.int64)

    with _engine(client, scheduler, workers, sc) as run_chunks:
        deadline = time.monotonic() + budget  # the budget is the search's, not the startup's
        best: dict[str, tuple] = {}
        done = 0

        def absorb(parts: list[Runs], Zs: list[np.ndarray], evs: list[dict]):
            nonlocal done
            for r, Z, ev in zip(parts, Zs, evs, strict=True):
                done += len(r)
                for k in checks:
                    s = np.asarray(ev["scores"][k], dtype=float)
                    i = int(np.argmax(s))
                    if np.isfinite(s[i]) and (k not in best or s[i] > best[k][0]):
                        best[k] = (float(s[i]), r.take(i), Z[i])
            if progress is not None:
                progress(min(done, runs), runs)

        def found():
            return [k for k in checks if k in best and best[k][0] > 0]

        # 1. sampling: half the runs, half of them at rest
        D = box.dim
        n_sample = max(1, runs // 2) if D else runs
        parts, Zs = [], []
        for a in range(0, n_sample, CHUNK):
            B = min(CHUNK, n_sample - a)
            Z = rng.random((B, D))
            rest = np.arange(B) % 2 == 0
            parts.append(box.runs(Z, seeds(B), rest if vary.initial else None))
            Zs.append(Z)
        absorb(parts, Zs, run_chunks(parts, settings, ctx, deadline))
        # 2. CMA-ES on each continuous violation measure, from the best sample
        if D and done < runs and time.monotonic() < deadline:
            _cma(
                box,
                best,
                checks,
                found,
                absorb,
                run_chunks,
                settings,
                ctx,
                seeds,
                rng,
                runs - done,
                deadline,
                seed,
            )
        # 3. confirm the strongest violation alone (B = 1): the saved run
        for kind in sorted(found(), key=lambda k: -best[k][0]):
            one = best[kind][1]
            got = confirm(sc, kind, one, settings, ctx)
            if got is None:
                continue
            value, outputs, extra = got
            run = one.to_dict()
            cx = Counterexample(
                kind=kind,
                detail=describe(sc, kind, run, value, extra),
                value=value,
                scenario=path,
                overrides=overrides,
                settings=settings.to_dict(),
                run=run,
                outputs=outputs,
            )
            return FalsifyResult(
                REFUTED,
                done,
                budget,
                time.monotonic() - t0,
                checks,
                cx,
                {k: v[0] for k, v in best.items()},
                notes,
            )
    return FalsifyResult(
        NOT_REFUTED,
        done,
        budget,
        time.monotonic() - t0,
        checks,
        None,
        {k: v[0] for k, v in best.items()},
        notes,
    )


CMA_KINDS = ("saturation", "lyapunov", "convergence")


def _cma(
    box, best, checks, found, absorb, run_chunks, settings, ctx, seeds, rng, left, deadline, seed
):
    import cma

    kinds = [k for k in CMA_KINDS if k in checks and k in best]
    if found():  # maximise the violation already found, briefly
        kinds = [max(found(), key=lambda k: best[k][0])]
        kinds = [k for k in kinds if k in CMA_KINDS]
    if not kinds:
        return
    pop = max(16, -(-CHUNK // len(kinds)))
    es = {}
    for k in kinds:
        es[k] = cma.CMAEvolutionStrategy(
            np.clip(best[k][2], 0.01, 0.99),
            0.2,
            {"bounds": [0, 1], "popsize": pop, "seed": seed + 1 + KINDS.index(k), "verbose": -9},
        )
    gens = 0
    while left > 0 and time.monotonic() < deadline and es:
        asks = {k: np.array(e.ask()) for k, e in es.items()}
        Zall = np.concatenate(list(asks.values()))
        allruns = box.runs(Zall, seeds(len(Zall)))  # one generation of every kind: one chunk
        evs = run_chunks([allruns], settings, ctx, deadline)
        if not evs:
            break
        absorb([allruns], [Zall], evs)
        a = 0
        for k, Z in asks.items():
            sc_k = np.asarray(evs[0]["scores"][k][a : a + len(Z)], dtype=float)
            a += len(Z)
            f = -np.nan_to_num(sc_k, neginf=-1e30)
            es[k].tell(list(Z), np.nan_to_num(f, posinf=1e30).tolist())
        parts = [allruns]
        left -= sum(len(p) for p in parts)
        gens += 1
        es = {k: e for k, e in es.items() if not e.stop()}
        if found() and gens >= 5:
            break


class _engine:
    """``run_chunks(parts, settings, ctx, deadline) -> evaluations`` in this process or on Dask
    (one task per chunk; the robot shipped once per worker; chunks past the deadline dropped)."""

    def __init__(self, client, scheduler, workers, sc):
        self.client, self.args, self.sc, self.cm = client, (scheduler, workers), sc, None

    def __enter__(self):
        sc = self.sc
        if self.client is False:

            def local(parts, settings, ctx, deadline):
                out = []
                for p in parts:
                    if time.monotonic() > deadline and out:
                        break
                    out.append(evaluate(None, sc, p, settings, ctx))
                return out

            return local
        from fpc_verify.scale.cluster import RETRIES, dask_client, share

        client = self.client
        if client is None:
            self.cm = dask_client(*self.args)
            client = self.cm.__enter__()
        robot_f = share(client, sc.robot)
        slim = dataclasses.replace(sc, robot=None)

        def remote(parts, settings, ctx, deadline):
            futs = [
                client.submit(
                    evaluate, robot_f, slim, p, settings, ctx, retries=RETRIES, pure=False
                )
                for p in parts
            ]
            out = []
            for f in futs:
                left = deadline - time.monotonic()
                if left <= 0 and out:
                    break
                try:
                    out.append(f.result(timeout=max(left, 0) + 600))
                except TimeoutError:
                    break
            for f in futs[len(out) :]:
                f.cancel()
            return out

        return remote

    def __exit__(self, *exc):
        if self.cm is not None:
            return self.cm.__exit__(*exc)
        return False
