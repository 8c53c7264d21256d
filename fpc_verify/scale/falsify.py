"""Falsification: search the batch simulator for a run that breaks what a certificate promises.

The checks (saturation, V (27) increase, leaving W, divergence) and what each contradicts are
in :mod:`fpc_verify.scale.checks`. The search samples the box (initial q in W, at rest and with
velocities, theta(0), robot parameters within ``parameters=P%``, noise seeds), then runs
CMA-ES (the ``cma`` package) on each property's violation measure. Runs go in chunks of >= 256
per simulator call, on Dask. A found violation is ``refuted (by simulation)`` with the run's
exact inputs (saved for ``fpc-verify simulate --replay``); nothing found is ``not refuted (N
runs, budget)``, never ``proved``.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fpc_verify.errors import InputError
from fpc_verify.scale.checks import (
    CHUNK,
    KINDS,
    Vary,
    _lyap_scores,
    confirm,
    describe,
    evaluate,
    kinematics,
    lyap_settings,
    make_box,
    workspace_level,
)
from fpc_verify.scale.runs import Runs, RunSettings

__all__ = [
    "KINDS",
    "NOT_REFUTED",
    "REFUTED",
    "Counterexample",
    "FalsifyResult",
    "Vary",
    "_lyap_scores",
    "evaluate",
    "falsify",
    "falsify_task",
    "kinematics",
    "lyap_settings",
    "make_box",
]

REFUTED, NOT_REFUTED = "refuted (by simulation)", "not refuted"
FORMAT = "fpc-verify counterexample 1"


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
            for r, Z, ev in zip(parts, Zs, evs, strict=False):  # chunks past the deadline: none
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
