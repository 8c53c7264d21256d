"""Time to certify each bundled scenario: sampled estimates only (baseline) vs sound bounds.

Usage: ``python benchmarks/certify.py [--samples N] [--only NAME ...] [--no-repairs]``

For every scenario file in ``robots/`` (a file with a ``[scenario]`` table) it runs, in this
process, the same pipeline as ``certify-gains``: workspace constants, certificate, repairs.
First with ``sound=False`` (sampling only: the baseline), then with sound bounds, and prints
both times and their ratio. Targets of issue 5: sound certification of the SCARA scenario in
under 20 s, of the 3-DOF one in under 3 minutes, on a 2-core machine.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fpc_verify.certify import CERTIFIED, certify  # noqa: E402
from fpc_verify.model.scenario import load_scenario  # noqa: E402
from fpc_verify.paper.conditions import _shape_report  # noqa: E402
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
    _shape_report.cache_clear()  # each run pays its own saturation checks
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--only", nargs="*", default=[])
    ap.add_argument("--no-repairs", action="store_true")
    args = ap.parse_args(argv)
    print(f"cpus: {os.cpu_count()}, samples: {args.samples}")
    print(
        f"{'scenario':<36}{'sampled [s]':>12}{'sound [s]':>11}{'bounds [s]':>11}{'ratio':>8}"
        f"{'target':>9}  verdict"
    )
    worst = 0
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
