"""Time for the workspace constants of each bundled scenario: sampled only (baseline) vs sound.

Usage: ``python benchmarks/bounds.py [--samples N] [--only NAME ...] [--exact-velocity]``

For every scenario file in ``robots/`` (a file with a ``[scenario]`` table) it runs, in this
process, :func:`fpc_verify.search.workspace_constants` first with ``sound=False`` (sampling
and local refinement only: the baseline), then with sound bounds, and prints both times, their
ratio, and per constant the sampled value, the sound bound, their relative gap, the number of
leaves / boxes of the subdivision and the method; then the time to re-check every witness.
``--exact-velocity`` also times the exact face-based proofs of k_c and k_c34 (minutes on the
3-DOF arm). Issue 5's targets: sound certification of the SCARA scenario under 20 s, of the
3-DOF one under 3 minutes on 2 cores (the constants are most of that time), and every SCARA
sound bound within 1 % of its sampled extreme.

Nothing here is a test: the numbers depend on the machine; the ratios are what it shows.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fpc_verify.kernel.witness import recheck_bound  # noqa: E402
from fpc_verify.model.scenario import load_scenario  # noqa: E402
from fpc_verify.search import workspace_constants  # noqa: E402
from fpc_verify.search.constants import models  # noqa: E402


def scenarios(only: list[str]) -> list[Path]:
    out = []
    for p in sorted((ROOT / "robots").glob("*.toml")):
        with open(p, "rb") as fh:
            if "scenario" not in tomllib.load(fh):
                continue
        if not only or any(o in p.name for o in only):
            out.append(p)
    return out


def leaves(b) -> str:
    w = b.witness
    if w.get("kind") == "sos":
        return f"SOS {len(w['gram0'])}x{len(w['gram0'])}"
    if w.get("kind") == "exact-zero":
        return "exact"
    if not w:
        return "-"
    return f"{w.get('leaves')}/{w.get('boxes')}"


def run(path: Path, samples: int, exact_velocity: bool) -> None:
    sc = load_scenario(path)
    t0 = time.perf_counter()
    models(sc.robot)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    workspace_constants(sc.robot, sc.workspace, samples=samples, sound=False)
    t_sampled = time.perf_counter() - t0
    t0 = time.perf_counter()
    B = workspace_constants(sc.robot, sc.workspace, samples=samples, sound=True)
    t_sound = time.perf_counter() - t0
    t0 = time.perf_counter()
    bad = [
        k
        for k, b in B.items()
        if not recheck_bound(sc.robot, json.loads(json.dumps(b.to_dict())), sc.workspace)[0]
    ]
    t_recheck = time.perf_counter() - t0
    print(f"\n== {path.name}  (n = {sc.robot.n}, {samples} samples per constant)")
    print(
        f"model build {t_build:.2f} s | sampled only {t_sampled:.2f} s (baseline) | "
        f"sound {t_sound:.2f} s = {t_sound / t_sampled:.1f}x baseline | "
        f"re-check {t_recheck:.2f} s{'' if not bad else ' FAILED: ' + ', '.join(bad)}"
    )
    print(
        f"{'constant':9s} {'sampled':>12s} {'sound':>12s} {'gap':>8s} {'leaves/boxes':>13s}  method"
    )
    for name, b in B.items():
        gap = "" if not b.value or not b.sampled else f"{abs(b.value / b.sampled - 1):.2%}"
        sound = "-" if b.value is None else f"{b.value:.7g}"
        print(
            f"{name:9s} {b.sampled:12.7g} {sound:>12s} {gap:>8s} {leaves(b):>13s}  {b.method[:70]}"
        )
    if exact_velocity:
        t0 = time.perf_counter()
        E = workspace_constants(
            sc.robot, sc.workspace, samples=samples, exact_velocity=True, sos=False
        )
        t_exact = time.perf_counter() - t0
        for name in ("k_c", "k_c34"):
            b = E[name]
            print(
                f"exact {name}: {b.value} ({leaves(b)}), whole call {t_exact:.1f} s = "
                f"{t_exact / t_sound:.1f}x the default sound run"
            )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--only", nargs="*", default=[])
    ap.add_argument("--exact-velocity", action="store_true")
    args = ap.parse_args(argv)
    for p in scenarios(args.only):
        run(p, args.samples, args.exact_velocity)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
