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
    import resource

    env = {**os.environ, "FPC_VERIFY_WORKERS": str(workers), "PYTHONPATH": str(ROOT)}
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env=env)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    CPU[workers] = r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime
    try:
        doc = json.loads(p.stdout)
    except ValueError:
        doc = None
    return wall, p.returncode, doc


#: CPU seconds (user + sys, children included) of the last run with that many processes
CPU: dict[int, float] = {}


def slowest(doc: dict, k: int = 5) -> list[tuple[float, str]]:
    rows = [(s["seconds"], f"step {s['id']} {s['equation']}") for s in doc["steps"]]
    for robot, checks in doc["robot_checks"].items():
        rows += [(c.get("seconds", 0.0), f"{c['id']} ({robot})") for c in checks]
    return sorted(rows, reverse=True)[:k]


def parts_text(doc: dict) -> list[str]:
    """The stages, the parts' seconds (each in its process) and the 2-process lower bound."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from _timing import stages_text

    t = doc.get("timings") or {}
    out = stages_text({**t, "notes": {}})
    parts = {}
    for k, v in (t.get("notes") or {}).items():
        name = k.removeprefix("part ")
        kind, _, i = name.partition(" ")
        if kind == "robot" and i.isdigit():
            name = f"robot {ROBOTS[int(i)]}"
        elif kind == "scenario" and i.isdigit():
            name = f"scenario {SCENARIOS[int(i)]}"
        parts[name.removeprefix("fpc_verify.paper.proofs.")] = v
    if parts:
        rows = sorted(parts.items(), key=lambda kv: -kv[1])
        out.append(
            "    parts (s in their process, largest first): "
            + ", ".join(f"{k} {v:.2f}" for k, v in rows)
        )
        total, big = sum(parts.values()), rows[0][1]
        out.append(
            f"    parts: {total:.1f} s in all; on 2 processes at least max(largest "
            f"{big:.1f} s, half {total / 2:.1f} s) = {max(big, total / 2):.1f} s beside the "
            f"imports and the model"
        )
    return out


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
    print(f"  1 process (baseline): {t1:6.1f} s wall, {CPU[1]:6.1f} s cpu, exit {rc1}")
    print(
        f"  2 processes:          {t2:6.1f} s wall, {CPU[2]:6.1f} s cpu, exit {rc2}; "
        f"ratio {t1 / t2:.2f}x"
    )
    doc = doc2 or doc1
    best = min(t1, t2)
    if best < 15:
        print(f"  target: under 15 s: met (best {best:.1f} s)")
    else:
        sys.path.insert(0, str(ROOT / "benchmarks"))
        from _timing import bounded_by

        why = bounded_by((doc or {}).get("timings"), 15.0, best)
        print(f"  target: under 15 s: NOT met (best {best:.1f} s; bounded by: {why})")
    if doc is not None:
        print("  2 processes:")
        print("\n".join(parts_text(doc)))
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
