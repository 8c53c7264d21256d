"""Speed of ``fpc-verify check-proofs`` for the bundled robots and scenarios (issue 15, point 3).

    python benchmarks/check_proofs.py [--detail] [--limit SECONDS] [--skip-naive]

By default: the whole command line for the bundled robots and scenarios (``--robot`` for
scara, anthropomorphic3, pelican; ``--scenario`` for scara_experiment,
anthropomorphic3_simulation, scara_spring: the set the issue measured), run cold in a fresh
process twice in the same run: with one process (``FPC_VERIFY_WORKERS=1``, the baseline) and
with two; prints both wall times, their ratio, the 15 s target, the machine's load average,
and the five slowest steps and robot checks of the ``--json`` output (``seconds`` per step).

``--detail`` adds the older breakdown:

1. every robot-specific check for the three bundled robots (all configurations), seconds each;
2. every robot-independent step of fpc_verify/proofs, seconds in total and the slowest ones;
3. the naive baseline: ``sympy.simplify(Hdot_x - C_x - C_x.T)`` on the same robots (the full
   quotients of fpc_verify.model.symbolic.TaskModel), in a subprocess stopped at ``--limit`` seconds
   (default 120), and the ratio against the exact numerator check ``P7.task``.

Nothing here is a test: the numbers depend on the machine. The ratio is what the script shows.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

ROBOTS = ["scara.toml", "anthropomorphic3.toml", "pelican.toml"]
SCENARIOS = ["scara_experiment.toml", "anthropomorphic3_simulation.toml", "scara_spring.toml"]

NAIVE = """
import sys, time, sympy as sp
from fpc_verify.model.robot import load_robot
from fpc_verify.model.symbolic import JointModel, TaskModel, time_derivative
r = load_robot(sys.argv[1]).substituted()
jm = JointModel(r); tm = TaskModel(jm)
t0 = time.perf_counter()
Hx, Cx = tm.H_x, tm.C_x
E = sp.simplify(time_derivative(Hx, r.q, r.qd) - Cx - Cx.T)
print("ZERO" if E == sp.zeros(*E.shape) else "NONZERO", time.perf_counter() - t0)
"""


def naive(robot: Path, limit: float) -> tuple[str, float]:
    t0 = time.perf_counter()
    try:
        p = subprocess.run(
            [sys.executable, "-c", NAIVE, str(robot)],
            capture_output=True,
            text=True,
            timeout=limit,
            cwd=ROOT,
        )
    except subprocess.TimeoutExpired:
        return "stopped", time.perf_counter() - t0
    if p.returncode != 0:
        return "failed: " + p.stderr.strip().splitlines()[-1], time.perf_counter() - t0
    verdict, secs = p.stdout.split()
    return verdict.lower(), float(secs)


def detail(args) -> None:

    from fpc_verify.model.robot import load_robot
    from fpc_verify.paper.proof import run_steps
    from fpc_verify.paper.robot_checks import check_robot

    print("1. robot-specific checks (all configurations)")
    p7 = {}
    for name in ROBOTS:
        t0 = time.perf_counter()
        robot = load_robot(ROOT / "robots" / name)
        checks = check_robot(robot)
        total = time.perf_counter() - t0
        print(f"  {name}: {total:.2f} s in total (load + model + checks)")
        for c in checks:
            print(f"    {c.id:<18} {c.status:<12} {c.seconds:7.3f} s")
            if c.id == "P7.task":
                p7[name] = c.seconds

    print("\n2. robot-independent steps")
    t0 = time.perf_counter()
    res, _ = run_steps(reuse=False)
    total = time.perf_counter() - t0
    print(f"  {len(res)} steps in {total:.2f} s; slowest:")
    for r in sorted(res, key=lambda r: -r.seconds)[:8]:
        print(f"    {r.id:<10} {r.seconds:6.2f} s  {r.status}")

    if not args.skip_naive:
        print(
            f"\n3. naive baseline sympy.simplify(Hdot_x - C_x - C_x.T), limit {args.limit:g} s "
            "per robot"
        )
        for name in ROBOTS:
            verdict, secs = naive(ROOT / "robots" / name, args.limit)
            ours = p7.get(name, float("nan"))
            note = (
                f"stopped at the {args.limit:g} s limit (ratio is a lower bound)"
                if verdict == "stopped"
                else verdict
            )
            print(
                f"  {name:<24} naive {secs:8.2f} s ({note}); exact numerator check {ours:.3f} s; "
                f"ratio {secs / ours:8.1f}x"
            )


def whole(workers: int) -> tuple[float, int, dict | None]:
    """Wall time, exit status and --json output of the whole command in a fresh process."""
    cmd = [sys.executable, "-m", "fpc_verify", "check-proofs", "--json"]
    for r in ROBOTS:
        cmd += ["--robot", f"robots/{r}"]
    for s in SCENARIOS:
        cmd += ["--scenario", f"robots/{s}"]
    env = {**os.environ, "FPC_VERIFY_WORKERS": str(workers), "PYTHONPATH": str(ROOT)}
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env=env)
    wall = time.perf_counter() - t0
    try:
        doc = json.loads(p.stdout)
    except ValueError:
        doc = None
    return wall, p.returncode, doc


def slowest(doc: dict, k: int = 5) -> list[tuple[float, str]]:
    rows = [(s["seconds"], f"step {s['id']} {s['equation']}") for s in doc["steps"]]
    for robot, checks in doc["robot_checks"].items():
        rows += [(c.get("seconds", 0.0), f"{c['id']} ({robot})") for c in checks]
    return sorted(rows, reverse=True)[:k]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--detail", action="store_true", help="also the per-part breakdown")
    ap.add_argument(
        "--limit", type=float, default=120.0, help="time limit of the naive baseline (s)"
    )
    ap.add_argument("--skip-naive", action="store_true")
    args = ap.parse_args()
    load = os.getloadavg()
    print(f"cpus: {os.cpu_count()}, load average: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print(f"fpc-verify check-proofs --robot {' --robot '.join(ROBOTS)}")
    print(f"  --scenario {' --scenario '.join(SCENARIOS)}   (cold: a fresh process each)")
    t1, rc1, doc1 = whole(1)
    t2, rc2, doc2 = whole(2)
    print(f"  1 process (baseline): {t1:6.1f} s wall, exit {rc1}")
    print(f"  2 processes:          {t2:6.1f} s wall, exit {rc2}; ratio {t1 / t2:.2f}x")
    met = "met" if min(t1, t2) < 15 else "NOT met"
    print(f"  target: under 15 s: {met} (best {min(t1, t2):.1f} s)")
    doc = doc2 or doc1
    if doc is not None:
        steps = sum(s["seconds"] for s in doc["steps"])
        print(f"  steps: {len(doc['steps'])}, {steps:.1f} s summed; five slowest (2 processes):")
        for secs, what in slowest(doc):
            print(f"    {secs:7.2f} s  {what}")
    if args.detail:
        print()
        detail(args)


if __name__ == "__main__":
    main()
