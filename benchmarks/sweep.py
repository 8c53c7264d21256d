"""Throughput of the Dask layer: certificates per second and simulations per second, on a local
cluster of 1 and of 2 worker processes, and the ratio (scaling measured, not claimed).

Usage: ``python benchmarks/sweep.py [--points N] [--chunks K] [--samples S] [--workers 1,2]``

* certificates: N gain sets of ``robots/scara_spring.toml`` (a K_D x M_E grid) certified with the
  sound pipeline, one Dask task per point, the workspace constants computed once and shared;
* simulations: K chunks of 256 falsification runs of the same scenario, one Dask task per
  chunk (each run: one 3-s run of the batch simulator at T_s and one 20-sample run at T_s/20
  with V (27) recorded, as ``fpc-verify falsify`` evaluates it).

Each cluster is warmed up first (imports, compiled kernels, workspace image: built once per
worker), so the times are steady-state throughput. The machine's load average is printed: on a
shared machine the ratio says little; re-run on an idle one.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
os.environ["PYTHONPATH"] = str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")

import numpy as np  # noqa: E402

from fpc_verify.model.scenario import load_scenario  # noqa: E402
from fpc_verify.scale.cluster import dask_client, share  # noqa: E402
from fpc_verify.scale.falsify import KINDS, Vary, evaluate, make_box  # noqa: E402
from fpc_verify.scale.grid import overrides  # noqa: E402
from fpc_verify.scale.runs import RunSettings  # noqa: E402
from fpc_verify.scale.sweep import certify_task, constants_task  # noqa: E402

SCENARIO = ROOT / "robots" / "scara_spring.toml"


def _points(n: int) -> list:
    k = max(2, math.ceil(n**0.5))
    kd = np.geomspace(0.5, 40, k)
    me = np.linspace(11.2, 13, k)
    pts = [{"gains.K_D": float(a), "gains.M_E": float(b)} for a in kd for b in me][:n]
    import dataclasses

    return [
        dataclasses.replace(load_scenario(SCENARIO, overrides(str(SCENARIO), p)), robot=None)
        for p in pts
    ]


def _warm(client, warm: list[str], fn, args_list) -> None:
    """One task pinned on each worker: imports, compiled kernel, workspace image built."""
    futs = [
        client.submit(fn, *args, pure=False, workers=[w], allow_other_workers=False)
        for w, args in zip(warm, args_list, strict=False)
    ]
    client.gather(futs)


def certificates(client, n: int, samples: int, warm: list[str]) -> tuple[float, int]:
    sc = load_scenario(SCENARIO)
    robot = share(client, sc.robot)
    bounds = client.submit(constants_task, robot, sc.workspace, samples, True).result()
    bounds_f = client.scatter(bounds, broadcast=True)
    scs = _points(n + len(warm))
    _warm(client, warm, certify_task, [(robot, bounds_f, s, samples, True) for s in scs])
    t0 = time.perf_counter()
    futs = [
        client.submit(certify_task, robot, bounds_f, s, samples, True, pure=False)
        for s in scs[len(warm) :]
    ]
    rows = client.gather(futs)
    dt = time.perf_counter() - t0
    assert all(r["status"] == "ok" for r in rows), [r for r in rows if r["status"] != "ok"][:1]
    return dt, len(rows)


def simulations(client, chunks: int, warm: list[str]) -> tuple[float, int]:
    import dataclasses

    sc = load_scenario(SCENARIO)
    robot = share(client, sc.robot)
    slim = dataclasses.replace(sc, robot=None)
    box = make_box(sc, Vary())
    rng = np.random.default_rng(0)
    st = RunSettings.of(sc, 1e-9)
    ctx = {"checks": [k for k in KINDS if k != "workspace"], "span": box.span, "x_star": None}
    parts = [
        box.runs(rng.random((256, box.dim)), np.zeros(256, dtype=int))
        for _ in range(chunks + len(warm))
    ]
    _warm(client, warm, evaluate, [(robot, slim, p, st, ctx) for p in parts])
    t0 = time.perf_counter()
    futs = [
        client.submit(evaluate, robot, slim, p, st, ctx, pure=False) for p in parts[len(warm) :]
    ]
    client.gather(futs)
    return time.perf_counter() - t0, 256 * chunks


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--chunks", type=int, default=8)
    ap.add_argument("--samples", type=int, default=2000)
    ap.add_argument("--workers", default="1,2")
    a = ap.parse_args()
    sizes = [int(w) for w in a.workers.split(",")]
    print(
        f"load average: {', '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)"
    )
    res = {}
    for w in sizes:
        with dask_client(workers=w) as client:
            client.wait_for_workers(w)
            addrs = list(client.scheduler_info()["workers"])  # warm up every worker once
            tc, nc = certificates(client, a.points, a.samples, warm=addrs)
            ts, ns = simulations(client, a.chunks, warm=addrs)
        res[w] = (nc / tc, ns / ts)
        print(
            f"{w} worker(s): {nc / tc:8.2f} certificates/s ({nc} in {tc:.1f} s)   "
            f"{ns / ts:9.0f} simulations/s ({ns} in {ts:.1f} s)"
        )
    if len(sizes) > 1:
        b, t = sizes[0], sizes[-1]
        print(
            f"ratio {t} vs {b} worker(s): certificates {res[t][0] / res[b][0]:.2f}x, "
            f"simulations {res[t][1] / res[b][1]:.2f}x"
        )
    print(f"load average after: {', '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
