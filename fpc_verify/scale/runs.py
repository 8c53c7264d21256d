"""Batches of simulator runs for the falsifier: the search box, and runs with recorded V (27).

A run is fixed by its initial joint position and velocity, the estimator state theta(0) of
(10), the robot parameters (:func:`fpc_verify.sim.simulate.parameter_names` order) and the
noise seed, on a scenario whose sample time / duration / sensors the falsifier may change
(:class:`RunSettings`). The same inputs give the same outputs bit for bit, in any batch
position and for any thread count (the simulator's guarantee), which is what ``--replay`` uses.

:func:`record_batch` is :func:`fpc_verify.sim.simulate.simulate_batch` with the per-sample
recording that :func:`fpc_verify.sim.simulate.simulate` has (``simulate_batch`` does not record):
it calls the same compiled kernel with the same arguments, plus a recording buffer, so its
accumulated outputs equal ``simulate_batch``'s bit for bit (tested in tests/test_falsify.py).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from fpc_verify.model.scenario import Scenario, Sensors
from fpc_verify.sim import simulate as S


@dataclass(frozen=True)
class RunSettings:
    """What the falsifier changes in the scenario for a run (saved with a counterexample)."""

    sample_time: float
    duration: float
    substeps: int
    encoder_counts: float | None
    position_noise: float
    force_noise: float
    eps: float
    stop_outside_workspace: bool = True

    @classmethod
    def of(cls, sc: Scenario, eps: float) -> RunSettings:
        s = sc.sensors
        return cls(
            sc.sample_time,
            sc.duration,
            sc.substeps,
            s.encoder_counts,
            s.position_noise,
            s.force_noise,
            eps,
        )

    def apply(self, sc: Scenario) -> Scenario:
        sensors = Sensors(
            self.encoder_counts, self.position_noise, self.force_noise, sc.sensors.seed
        )
        return dataclasses.replace(
            sc,
            sample_time=self.sample_time,
            duration=self.duration,
            substeps=self.substeps,
            sensors=sensors,
        )

    def options(self) -> S.SimOptions:
        return S.SimOptions(eps=self.eps, stop_outside_workspace=self.stop_outside_workspace)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass
class Runs:
    """B runs as arrays (rad, rad/s, m/s, SI parameters, integer seeds)."""

    q0: np.ndarray
    qdot0: np.ndarray
    theta0: np.ndarray
    params: np.ndarray
    seeds: np.ndarray

    def __len__(self) -> int:
        return len(self.q0)

    def take(self, i: int) -> Runs:
        return Runs(*(np.array(a[i : i + 1]) for a in dataclasses.astuple(self)))

    def to_dict(self, i: int = 0) -> dict:
        """Run ``i`` exactly: every float also as ``float.hex``."""
        out = {}
        for name in ("q0", "qdot0", "theta0", "params"):
            row = getattr(self, name)[i]
            out[name] = [float(v) for v in row]
            out[name + "_hex"] = [float(v).hex() for v in row]
        out["seed"] = int(self.seeds[i])
        return out

    @classmethod
    def from_dict(cls, d: dict) -> Runs:
        arr = lambda k: np.array([[float.fromhex(v) for v in d[k + "_hex"]]])  # noqa: E731
        return cls(
            arr("q0"), arr("qdot0"), arr("theta0"), arr("params"), np.array([int(d["seed"])])
        )

    @classmethod
    def concat(cls, parts: list[Runs]) -> Runs:
        return cls(*(np.concatenate(x) for x in zip(*map(dataclasses.astuple, parts), strict=True)))


def full_batch(sc: Scenario, runs: Runs, settings: RunSettings) -> S.BatchResult:
    """The runs with :func:`simulate_batch` (metrics, no recording)."""
    sc2 = settings.apply(sc)
    return S.simulate_batch(
        sc2,
        q0=runs.q0,
        seeds=[int(s) for s in runs.seeds],
        qdot0=runs.qdot0,
        theta0=runs.theta0,
        params=runs.params if sc.robot.parameters else None,
        options=settings.options(),
    )


def record_batch(sc: Scenario, runs: Runs, settings: RunSettings):
    """The runs with every sample recorded: ``(out (B, O_LEN), fin, V (B, K), x0 (B, m),
    done (B,))``; V is the simulator's monitor of (27) at each sample."""
    sc = settings.apply(sc)
    opts = settings.options()
    n, m = sc.robot.n, sc.robot.m
    B = len(runs)
    kinds = S._kinds(sc.gains)
    G = np.array(np.broadcast_to(S.gain_array(sc.gains)[None], (B, 13, m)), order="C")
    Q = np.ascontiguousarray(runs.q0, dtype=float)
    QD = np.ascontiguousarray(runs.qdot0, dtype=float)
    TH = np.ascontiguousarray(runs.theta0, dtype=float)
    P0 = S.parameter_values(sc.robot)
    P = np.ascontiguousarray(
        runs.params if sc.robot.parameters else np.broadcast_to(P0, (B, len(P0))), dtype=float
    )
    U = np.array([int(s) % 2**64 for s in runs.seeds], dtype=np.uint64)
    S._check(sc, "estimator", Q)
    mod = S.kernel(sc.robot)
    S._check_start(mod, sc, Q, P)
    Sc = S._scalars(sc, "estimator", opts, kinds)
    TQ = np.array(
        [[float(t) for t in sc.robot.T], [w[0] for w in sc.workspace], [w[1] for w in sc.workspace]]
    )
    K = int(Sc[2])
    shared = (S._env_arrays(sc, m), TQ, Sc)
    if hasattr(S, "_run"):  # the simulator's own single kernel call (lane kernel)
        out, fin, rec = S._run(mod, (G, Q, QD, TH, P, U), shared, K, 1)
    else:
        out = np.zeros((B, mod.O_LEN))
        fin = np.zeros((B, 2 * n + 2 * m))
        rec = np.zeros((B, K, mod.R_LEN))
        S._threads(mod.run_batch, 1)(G, Q, QD, TH, P, U, *shared, out, fin, rec)
    done = out[:, 12].astype(int)
    return out, fin, rec[:, :, mod.R_V], rec[:, 0, mod.R_X : mod.R_X + m].copy(), done
