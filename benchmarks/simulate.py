"""Speed of the compiled closed-loop simulator against the scipy baseline, in one run.

Prints ms per simulated 10 s of the SCARA experiment (robots/scara_experiment.toml, 2 ms
samples, 4 RK4 substeps, encoder quantisation and force noise) for

* baseline: ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-6, atol 1e-9) restarted at every
  sample with the torque held, numpy model from ``NumericModel`` (what a user would write);
* single: one run of the compiled kernel (after compilation);
* batch: ``--batch`` runs (default 4096) with distinct noise seeds in one parallel call.

Usage: ``python benchmarks/simulate.py [--json] [--batch N] [--baseline-seconds S]``.
The baseline is timed on ``S`` simulated seconds (default 10) and scaled to 10 s.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fpc_verify.model.scenario import load_scenario  # noqa: E402
from fpc_verify.sim.codegen import kernel_path  # noqa: E402
from fpc_verify.sim.reference import reference_run  # noqa: E402
from fpc_verify.sim.simulate import simulate, simulate_batch  # noqa: E402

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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--batch", type=int, default=4096)
    ap.add_argument("--baseline-seconds", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument(
        "--cold",
        action="store_true",
        help="also time code generation + compilation in a fresh cache directory, "
        "then a second process reusing it",
    )
    args = ap.parse_args(argv)

    sc = load_scenario(ROOT / "robots" / "scara_experiment.toml", ["simulation.duration=10"])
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

    seeds = list(range(args.batch))
    simulate_batch(sc, seeds=seeds[:2])
    t = time.perf_counter()
    res = simulate_batch(sc, seeds=seeds)
    batch_ms = (time.perf_counter() - t) * 1e3 / args.batch * per10
    assert all(r.status == "ok" for r in res.results)

    if args.json:
        print(
            json.dumps(
                {
                    "baseline_ms": baseline_ms,
                    "single_ms": single_ms,
                    "batch_ms": batch_ms,
                    "batch_size": args.batch,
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
    print(f"machine load average (1 min): {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"{'method':<44}{'ms per 10 s run':>16}{'speed-up':>12}")
    print(f"{'solve_ivp RK45 restarted at each sample':<44}{baseline_ms:>16.1f}{1:>12.0f}x")
    print(
        f"{'compiled kernel, one run (min of repeats)':<44}{single_ms:>16.2f}"
        f"{baseline_ms / single_ms:>12.0f}x"
    )
    print(
        f"{f'compiled kernel, batch of {args.batch}':<44}{batch_ms:>16.3f}"
        f"{baseline_ms / batch_ms:>12.0f}x"
    )
    print(
        f"single-run median {statistics.median(times) * 1e3 * per10:.2f} ms "
        f"(timings on a shared machine vary; the min is the least disturbed)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
