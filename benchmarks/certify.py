"""Time of ``certify-gains`` (issue 15, point 2), each ratio against a baseline run beside it.

Usage: ``python benchmarks/certify.py [--samples N] [--only NAME ...] [--no-repairs] [--all]
[--no-profile] [--top N]``

Default: the command line itself, in fresh processes, on the SCARA experiment and the 3-DOF
section 5 scenario (targets: 3 s and 10 s cold, 1 s for the SCARA with a warm cache):

* baseline: one process (``FPC_VERIFY_WORKERS=1``), cold constants cache (``--no-cache``);
* two processes, cold cache (an empty ``FPC_VERIFY_CACHE``); ratio against the baseline;
* two processes, warm cache (the constants of the previous run, re-checked by the kernel).

Each run prints its wall and CPU seconds (CPU: user + sys, children included: compare these on
a shared machine), its stage breakdown from ``--json``'s ``timings`` key, and each target as
"met" or "NOT met (bounded by: <stages>)"; then the top cProfile entries of a warm run.

``--all`` adds the older in-process table for every scenario file in ``robots/``: sampled
estimates only (baseline) vs sound bounds. Prints the machine's load average.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from fpc_verify.certify import CERTIFIED, certify  # noqa: E402
from fpc_verify.kernel.gsf import gsf_claims  # noqa: E402
from fpc_verify.model.scenario import load_scenario  # noqa: E402
from fpc_verify.paper.env_range import WorkspaceImage, force_law  # noqa: E402
from fpc_verify.search import workspace_constants  # noqa: E402
from fpc_verify.search.repairs import propose  # noqa: E402

TARGETS = {
    "scara_experiment.toml": 20.0,
    "scara_spring.toml": 20.0,
    "anthropomorphic3_simulation.toml": 180.0,
}


def scenarios(only: list[str]) -> list[Path]:
    out = []
    for p in sorted((ROOT / "robots").glob("*.toml")):
        with p.open("rb") as fh:
            if "scenario" in tomllib.load(fh) and (not only or any(o in p.name for o in only)):
                out.append(p)
    return out


def run(path: Path, sound: bool, samples: int, repairs: bool) -> tuple[float, dict]:
    gsf_claims.cache_clear()  # each run pays its own saturation checks
    t0 = time.perf_counter()
    sc = load_scenario(path)
    bounds = workspace_constants(sc.robot, sc.workspace, samples=samples, sound=sound)
    t_bounds = time.perf_counter() - t0
    image = WorkspaceImage(sc.robot, sc.workspace)
    fr = image.force_range(force_law(sc.environment))
    cert = certify(sc, bounds, image=image, force_range=fr, sound=sound)
    n_rep = 0
    if repairs and cert.verdict != CERTIFIED:
        n_rep = len(propose(sc, cert, bounds, image, fr))
    total = time.perf_counter() - t0
    return total, {"bounds": t_bounds, "verdict": cert.verdict, "repairs": n_rep}


CLI_TARGETS = {
    "scara_experiment.toml": (3.0, 1.0),
    "anthropomorphic3_simulation.toml": (10.0, None),
}


def command_line(args) -> int:
    """The command in fresh processes; per scenario the three runs, each run's stages (from
    ``--json``'s ``timings``), the target lines and (unless ``--no-profile``) the top
    cProfile entries of the warm run."""
    from _timing import env_for, load_line, profile, run, stages_text, target_line

    print(load_line())
    print("certify-gains SCENARIO --json, fresh processes (cold = empty constants cache)")
    extra = ["--json"] + ([] if not args.no_repairs else ["--no-repairs"])
    if args.samples != 20000:
        extra += ["--samples", str(args.samples)]
    worst = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, (t_cold, t_warm) in CLI_TARGETS.items():
            if args.only and not any(o in name for o in args.only):
                continue
            cache = Path(tmp) / name
            cmd = ["certify", f"robots/{name}", *extra]
            runs = {
                "1 process, cold (--no-cache; baseline)": run(
                    [*cmd, "--no-cache"], env_for(1, cache)
                ),
                "2 processes, cold": run(cmd, env_for(2, cache)),
                "2 processes, warm": run(cmd, env_for(2, cache)),
            }
            base = next(iter(runs.values()))
            print(f"\n{name}")
            docs = {}
            for label, r in runs.items():
                try:
                    docs[label] = json.loads(r.stdout)
                except ValueError:
                    docs[label] = {}
                d = docs[label]
                print(
                    f"  {label:<40} {r.wall:6.2f} s wall, {r.cpu:6.2f} s cpu, "
                    f"{base.wall / r.wall:5.2f}x the baseline; exit {r.rc} ({d.get('verdict')})"
                )
                print("\n".join(stages_text(d.get("timings"))))
            labels = list(runs)
            cold = min(runs[labels[0]], runs[labels[1]], key=lambda r: r.wall)
            cold_doc = docs[labels[0] if cold is runs[labels[0]] else labels[1]]
            lines = [target_line("cold", cold.wall, t_cold, cold_doc.get("timings"))]
            ok = cold.wall < t_cold
            if t_warm is not None:
                warm = runs[labels[2]]
                lines.append(target_line("warm", warm.wall, t_warm, docs[labels[2]].get("timings")))
                ok = ok and warm.wall < t_warm
            worst |= not ok
            print("\n".join(lines))
            if not args.no_profile:
                print("\n".join(profile(cmd, env_for(2, cache), top=args.top)))
    print("\n" + load_line())
    return int(worst)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--only", nargs="*", default=[])
    ap.add_argument("--no-repairs", action="store_true")
    ap.add_argument("--all", action="store_true", help="also the in-process table (all files)")
    ap.add_argument("--no-profile", action="store_true", help="skip the profiled (warm) run")
    ap.add_argument("--top", type=int, default=12, help="cProfile entries shown (default 12)")
    args = ap.parse_args(argv)
    worst = command_line(args)
    if not args.all:
        return worst
    print(f"\nin process, cpus: {os.cpu_count()}, samples: {args.samples}")
    print(
        f"{'scenario':<36}{'sampled [s]':>12}{'sound [s]':>11}{'bounds [s]':>11}{'ratio':>8}"
        f"{'target':>9}  verdict"
    )
    for p in scenarios(args.only):
        t_base, _ = run(p, False, args.samples, not args.no_repairs)
        t_sound, info = run(p, True, args.samples, not args.no_repairs)
        target = TARGETS.get(p.name)
        ok = "" if target is None else ("ok" if t_sound < target else "MISSED")
        if ok == "MISSED":
            worst = 1
        print(
            f"{p.name:<36}{t_base:>12.2f}{t_sound:>11.2f}{info['bounds']:>11.2f}"
            f"{t_sound / t_base:>8.1f}{'' if target is None else f'{target:>7.0f}s':>9} {ok:<6}"
            f" {info['verdict']} ({info['repairs']} repairs)"
        )
    return worst


if __name__ == "__main__":
    sys.exit(main())
