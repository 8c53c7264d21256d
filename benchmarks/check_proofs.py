"""Speed of ``fpc-verify check-proofs``, against a naive sympy baseline measured in the same run.

    python benchmarks/check_proofs.py [--limit SECONDS] [--skip-naive]

1. every robot-specific check for the three bundled robots (all configurations), seconds each;
2. every robot-independent step of fpc_verify/proofs, seconds in total and the slowest ones;
3. the naive baseline: ``sympy.simplify(Hdot_x - C_x - C_x.T)`` on the same robots (the full
   quotients of fpc_verify.model.symbolic.TaskModel), in a subprocess stopped at ``--limit`` seconds
   (default 120), and the ratio against the exact numerator check ``P7.task``;
4. the whole command line for all bundled robots and scenarios, against the 60 s target.

Nothing here is a test: the numbers depend on the machine. The ratio is what the script shows.
"""

from __future__ import annotations

import argparse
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--limit", type=float, default=120.0, help="time limit of the naive baseline (s)"
    )
    ap.add_argument("--skip-naive", action="store_true")
    args = ap.parse_args()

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

    print("\n4. the whole command line, all bundled robots and scenarios")
    cmd = [sys.executable, "-m", "fpc_verify", "check-proofs"]
    for r in ROBOTS:
        cmd += ["--robot", f"robots/{r}"]
    for s in SCENARIOS:
        cmd += ["--scenario", f"robots/{s}"]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    print(f"  {' '.join(cmd[3:])}")
    print(f"  exit {p.returncode}, {wall:.1f} s wall (target: under 60 s on 2 cores)")


if __name__ == "__main__":
    main()
