"""Speed of the compiled closed-loop simulator against the scipy baseline, in one run.

Prints ms per simulated 10 s of the SCARA experiment (robots/scara_experiment.toml, 2 ms
samples, 4 RK4 substeps, encoder quantisation and force noise) for

* baseline: ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-6, atol 1e-9) restarted at every
  sample with the torque held, numpy model from ``NumericModel`` (what a user would write);
* single: one run of the compiled kernel (after compilation);
* batch: ``--batch`` runs (default 4096) with distinct noise seeds in one call, one thread;
* hand-written C: ``benchmarks/scara_kernel.c``, the same loop written by hand in
  structure-of-arrays C, built here with ``cc -O3 -march=native -fno-trapping-math`` and
  called through ctypes on the same inputs (one thread); the two kernels' metrics and final
  states must agree to 1e-9 (relative) over the first 2 simulated seconds or the benchmark
  fails (over 10 s it prints how many runs still agree); skipped with a message where no
  compiler exists;
* threads: the batch with ``threads=2`` against ``threads=1``, wall time.

Usage: ``python benchmarks/simulate.py [--json] [--batch N] [--baseline-seconds S]``.
The baseline is timed on ``S`` simulated seconds (default 10) and scaled to 10 s. The machine's
load average is printed before and after: on a shared machine every ratio is noisy.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fpc_verify.model.scenario import load_scenario  # noqa: E402
from fpc_verify.sim import simulate as _sim  # noqa: E402
from fpc_verify.sim.codegen import kernel_path  # noqa: E402
from fpc_verify.sim.reference import reference_run  # noqa: E402
from fpc_verify.sim.simulate import simulate, simulate_batch  # noqa: E402

C_SOURCE = ROOT / "benchmarks" / "scara_kernel.c"
CHECK_SECONDS = 2.0  # simulated seconds over which numba and C must agree run for run

_FIRST_CALL = """
import time
t = time.perf_counter()
from fpc_verify.model.scenario import load_scenario
from fpc_verify.sim.simulate import simulate
simulate(load_scenario({path!r}), record=False)
print(time.perf_counter() - t)
"""


def _cold_then_warm() -> tuple[float, float]:
    """Seconds to the end of the first run in two fresh processes sharing a new cache dir."""
    path = str(ROOT / "robots" / "scara_experiment.toml")
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, FPC_VERIFY_CACHE_DIR=tmp)
        times = []
        for _ in range(2):
            out = subprocess.run(
                [sys.executable, "-c", _FIRST_CALL.format(path=path)],
                env=env,
                capture_output=True,
                text=True,
                check=True,
                cwd=ROOT,
            )
            times.append(float(out.stdout.split()[-1]))
    return times[0], times[1]


def build_c(directory: str) -> tuple[ctypes.CDLL | None, str]:
    """Compile the hand-written kernel; (library, compiler line) or (None, why not)."""
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        return None, "no C compiler found (set CC): C column skipped"
    lib = Path(directory) / "scara_kernel.so"
    # -fno-trapping-math: no FP traps are enabled anyway; without it GCC will not if-convert
    # (so not vectorise) a select whose arm holds a multiplication. Results are unchanged.
    flags = ["-O3", "-march=native", "-fno-trapping-math"]
    cmd = [cc, *flags, "-shared", "-fPIC", "-o", str(lib), str(C_SOURCE), "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        return None, f"C build failed ({' '.join(cmd)}): {res.stderr.strip()[:300]}"
    dll = ctypes.CDLL(str(lib))
    dll.scara_run.restype = ctypes.c_int
    return dll, " ".join([Path(cc).name, *flags])


def c_inputs(sc, B: int):
    """The batch of ``B`` seeds 0..B-1 in the kernels' layouts (what simulate_batch passes)."""
    m = sc.robot.m
    G = np.ascontiguousarray(np.repeat(_sim.gain_array(sc.gains)[None], B, 0))
    Q = np.ascontiguousarray(np.repeat(np.asarray(sc.q0, dtype=float)[None], B, 0))
    U = np.arange(B, dtype=np.uint64)
    E = np.ascontiguousarray(_sim._env_arrays(sc, m))
    TQ = np.ascontiguousarray(
        [[float(t) for t in sc.robot.T], [w[0] for w in sc.workspace], [w[1] for w in sc.workspace]]
    )
    S = _sim._scalars(sc, "estimator", _sim.SimOptions(), _sim._kinds(sc.gains))
    P = np.ascontiguousarray(_sim.parameter_values(sc.robot))
    return G, Q, U, E, TQ, S, P


def run_c(dll, sc, B: int):
    G, Q, U, E, TQ, S, P = c_inputs(sc, B)
    out, fin = np.zeros((B, 14)), np.zeros((B, 4 * sc.robot.n))
    ptr = lambda a: a.ctypes.data_as(ctypes.c_void_p)  # noqa: E731
    rc = dll.scara_run(B, *(ptr(a) for a in (G, Q, U, E, TQ, S, P, out, fin)))
    if rc != 0:
        raise RuntimeError(f"scara_run returned {rc} (B must be a multiple of its lanes)")
    return out, fin


def agreement(a: np.ndarray, b: np.ndarray) -> float:
    """Largest relative difference, |a - b| / max(1, |a|), over all entries."""
    return float(np.max(np.abs(a - b) / np.maximum(1.0, np.abs(a))))


def _best(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def single_stages(sc, repeats: int) -> dict[str, float]:
    """ms of one ``simulate(sc, record=False)`` split by stage, each stage timed inside the same
    repeat (min over repeats, per stage): the checks and argument arrays, the kernel call, the
    equilibrium (17) (or the wall frame's St_j(z*) = 0), the result object. Mirrors the body
    of :func:`fpc_verify.sim.simulate.simulate`."""
    from fpc_verify.sim.metrics import equilibrium

    n, m = sc.robot.n, sc.robot.m
    acc: dict[str, list[float]] = {}
    for _ in range(repeats):
        t0 = time.perf_counter()
        q0 = np.asarray(sc.q0, dtype=float)
        _sim._check(sc, "estimator", q0)
        mod = _sim.kernel(sc.robot)
        S = _sim._scalars(sc, "estimator", _sim.SimOptions(), _sim._kinds(sc.gains))
        TQ = np.array(
            [
                [float(t) for t in sc.robot.T],
                [w[0] for w in sc.workspace],
                [w[1] for w in sc.workspace],
            ]
        )
        P = _sim.parameter_values(sc.robot)[None]
        _sim._check_start(mod, sc, q0, P)
        seeds = np.array([sc.sensors.seed % 2**64], dtype=np.uint64)
        G = _sim.gain_array(sc.gains)[None]
        args = (G, q0[None], np.zeros((1, n)), np.zeros((1, m)), P, seeds)
        shared = (_sim._env_arrays(sc, m), TQ, S)
        t1 = time.perf_counter()
        out, fin, _ = _sim._run(mod, args, shared, 0, 1)
        t2 = time.perf_counter()
        eq = equilibrium(sc)
        t3 = time.perf_counter()
        _sim._result(sc, "estimator", out[0], fin[0], eq, None)
        t4 = time.perf_counter()
        for k, v in (("setup", t1 - t0), ("kernel", t2 - t1), ("equilibrium", t3 - t2)):
            acc.setdefault(k, []).append(v * 1e3)
        acc.setdefault("result", []).append((t4 - t3) * 1e3)
        acc.setdefault("total", []).append((t4 - t0) * 1e3)
    return {k: min(v) for k, v in acc.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--batch", type=int, default=4096)
    ap.add_argument("--baseline-seconds", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--batch-repeats", type=int, default=3)
    ap.add_argument("--duration", type=float, default=10.0, help="simulated seconds per run")
    ap.add_argument(
        "--cold",
        action="store_true",
        help="also time code generation + compilation in a fresh cache directory, "
        "then a second process reusing it",
    )
    args = ap.parse_args(argv)
    load0 = os.getloadavg()

    sc = load_scenario(
        ROOT / "robots" / "scara_experiment.toml", [f"simulation.duration={args.duration}"]
    )
    per10 = 10.0 / sc.duration
    warm = kernel_path(sc.robot).exists()
    t = time.perf_counter()
    simulate(sc, record=False)
    first = time.perf_counter() - t

    reference_run(sc, duration=0.02, method="RK45", rtol=1e-6, atol=1e-9)  # build NumericModel
    t = time.perf_counter()
    reference_run(sc, duration=args.baseline_seconds, method="RK45", rtol=1e-6, atol=1e-9)
    baseline_ms = (time.perf_counter() - t) * 1e3 * 10.0 / args.baseline_seconds

    times = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        simulate(sc, record=False)
        times.append(time.perf_counter() - t)
    single_ms = min(times) * 1e3 * per10
    stages = single_stages(sc, args.repeats)
    wall_sc = load_scenario(
        ROOT / "robots" / "scara_wall.toml", [f"simulation.duration={args.duration}"]
    )
    simulate(wall_sc, record=False)
    wall_stages = single_stages(wall_sc, args.repeats)

    B = args.batch
    seeds = list(range(B))
    simulate_batch(sc, seeds=seeds[:2])
    res = simulate_batch(sc, seeds=seeds)
    assert all(r.status == "ok" for r in res.results)
    batch_ms = _best(lambda: simulate_batch(sc, seeds=seeds), args.batch_repeats) / B * 1e3 * per10
    threads = min(2, _sim.max_threads())
    batch2_ms = (
        _best(lambda: simulate_batch(sc, seeds=seeds, threads=threads), args.batch_repeats)
        / B
        * 1e3
        * per10
    )

    c_ms = c_note = diff = same = None
    with tempfile.TemporaryDirectory() as tmp:
        dll, c_note = build_c(tmp)
        if dll is not None:
            # The two kernels must agree run for run on the first CHECK_SECONDS (the same loop,
            # the same strict arithmetic up to the C compiler's contractions); over longer runs
            # an ulp-level difference can be amplified (e.g. by an encoder count that rounds the
            # other way; not traced to one cause), so there only the runs that still agree are
            # counted. Seen on main too (4be605e): 10-s runs differ by up to 3e-2 for some seeds.
            short = load_scenario(
                ROOT / "robots" / "scara_experiment.toml",
                [f"simulation.duration={min(CHECK_SECONDS, args.duration)}"],
            )
            chk = simulate_batch(short, seeds=seeds)
            out_c, fin_c = run_c(dll, short, B)
            diff = max(agreement(chk.out, out_c), agreement(chk.final, fin_c))
            if not diff < 1e-9:
                print(f"error: C and numba kernels disagree: max relative difference {diff:.3g}")
                return 1
            out_c, fin_c = run_c(dll, sc, B)
            rel = np.maximum(
                np.max(np.abs(res.out - out_c) / np.maximum(1.0, np.abs(res.out)), axis=1),
                np.max(np.abs(res.final - fin_c) / np.maximum(1.0, np.abs(res.final)), axis=1),
            )
            same = int(np.sum(rel < 1e-9))
            c_ms = _best(lambda: run_c(dll, sc, B), args.batch_repeats) / B * 1e3 * per10
    load1 = os.getloadavg()

    if args.json:
        print(
            json.dumps(
                {
                    "baseline_ms": baseline_ms,
                    "single_ms": single_ms,
                    "single_stages_ms": stages,
                    "single_wall_frame_stages_ms": wall_stages,
                    "batch_ms": batch_ms,
                    "batch_size": B,
                    "batch_threads2_ms": batch2_ms,
                    "thread_scaling": batch_ms / batch2_ms,
                    "c_ms": c_ms,
                    "numba_over_c": None if c_ms is None else batch_ms / c_ms,
                    "c_agreement": diff,
                    "c_agreement_seconds": min(CHECK_SECONDS, args.duration),
                    "c_runs_agreeing_full_duration": same,
                    "load_average": [load0[0], load1[0]],
                }
            )
        )
        return 0
    print(
        f"SCARA experiment, 10 s simulated, T_s = {sc.sample_time * 1e3:g} ms, "
        f"{sc.substeps} RK4 substeps per sample"
    )
    how = "kernel module cached on disk" if warm else "cold cache: generation and compilation"
    print(f"first call in this process: {first:.2f} s ({how})")
    if args.cold:
        c1, c2 = _cold_then_warm()
        print(
            f"fresh cache directory: first process {c1:.2f} s (generate + compile), "
            f"second process {c2:.2f} s (loads the cache)"
        )
    print(
        f"machine load average (1 min): {load0[0]:.2f} before, {load1[0]:.2f} after, "
        f"on {os.cpu_count()} cores"
    )
    print(f"{'method':<60}{'ms per 10 s run':>16}{'speed-up':>12}")
    print(f"{'solve_ivp RK45 restarted at each sample':<60}{baseline_ms:>16.1f}{1:>12.0f}x")
    print(
        f"{'compiled kernel, one run (min of repeats)':<60}{single_ms:>16.2f}"
        f"{baseline_ms / single_ms:>12.0f}x"
    )
    print(
        f"{f'compiled kernel, batch of {B}, 1 thread':<60}{batch_ms:>16.3f}"
        f"{baseline_ms / batch_ms:>12.0f}x"
    )
    print(
        f"{f'compiled kernel, batch of {B}, {threads} threads':<60}{batch2_ms:>16.3f}"
        f"{baseline_ms / batch2_ms:>12.0f}x"
    )
    if c_ms is not None:
        print(
            f"{f'hand-written C ({c_note}), 1 thread':<60}{c_ms:>16.3f}{baseline_ms / c_ms:>12.0f}x"
        )
        print(
            f"numba batch / hand-written C, per run, 1 thread: {batch_ms / c_ms:.2f}x "
            f"(target <= 1.5x); metrics and final states agree to {diff:.1e} (relative) over "
            f"the first {min(CHECK_SECONDS, args.duration):g} s; over {sc.duration:g} s "
            f"{same} of {B} runs still agree to 1e-9"
        )
    else:
        print(f"hand-written C: {c_note}")
    print(
        f"threads={threads} / threads=1 speed-up of the batch: {batch_ms / batch2_ms:.2f}x "
        f"(target >= 1.8x on 2 idle cores)"
    )
    for name, st in (
        ("world frame, scara_experiment", stages),
        ("wall frame, scara_wall", wall_stages),
    ):
        print(
            f"one run ({name}), {sc.duration:g} s simulated, stages (min each): kernel "
            f"{st['kernel']:.2f} ms, equilibrium {st['equilibrium']:.2f} ms, checks and "
            f"arrays {st['setup']:.2f} ms, result {st['result']:.2f} ms; total {st['total']:.2f} ms"
        )
    print(
        f"single-run median {statistics.median(times) * 1e3 * per10:.2f} ms "
        f"(timings on a shared machine vary; the min is the least disturbed)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
