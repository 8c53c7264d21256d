"""``fpc-verify falsify SCENARIO``: search the batch simulator for a run that breaks what a
certificate promises (saturation, V (27) increase, leaving W, divergence).

Exit status: 0 not refuted, 1 refuted (by simulation), 2 bad input. Never ``proved``.
"""

from __future__ import annotations

import argparse
import json

from fpc_verify.errors import InputError

NAME = "falsify"
HELP = (
    "search simulations (sampling, then CMA-ES) for a run that saturates an actuator, makes V "
    "(27) increase, leaves the workspace or diverges; refuted (by simulation) or not refuted"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML)")
    p.add_argument("--runs", type=int, default=4096, help="at most N simulations (4096)")
    p.add_argument("--budget", type=float, default=60.0, help="at most SECONDS (60)")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="WHAT",
        help="initial (default: q in W, at rest and moving, theta(0)), parameters=P%% "
        "(robot parameters within +-P%%), noise (sensor noise seeds); repeat or comma-separate",
    )
    p.add_argument(
        "--lyapunov",
        choices=("paper", "none"),
        default="paper",
        help="paper: V (27) centred at the equilibrium (17) as corrected (default); none",
    )
    p.add_argument("--eps", type=float, default=1e-9, help="epsilon of (27) (default 1e-9)")
    p.add_argument(
        "--checks",
        default="saturation,lyapunov,workspace,convergence",
        help="comma-separated subset of saturation,lyapunov,workspace,convergence",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the search (default 0)")
    p.add_argument("--set", action="append", default=[], metavar="K=V", help="scenario override")
    p.add_argument("--out", metavar="CX.json", help="save a counterexample (for simulate --replay)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask scheduler")
    p.add_argument(
        "--workers", type=int, help="local cluster size (default: the cores; 0: in this process)"
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from fpc_verify.progress import Progress
    from fpc_verify.scale.falsify import KINDS, falsify

    checks = tuple(c.strip() for c in args.checks.split(",") if c.strip())
    bad = [c for c in checks if c not in KINDS]
    if bad or not checks:
        raise InputError("command line", "--checks", f"unknown check(s) {bad}; use {KINDS}")
    if args.out is not None:
        out = Path(args.out)
        if (
            out.suffix.lower() != ".json"
            or not (out.parent if str(out.parent) else Path(".")).is_dir()
        ):
            raise InputError(
                "command line",
                "--out",
                f"expected a .json file in an existing directory: {args.out!r}",
            )
    if args.workers is not None and args.workers < 0:
        raise InputError("command line", "--workers", "must be >= 0")
    in_process = args.workers == 0 and args.scheduler is None
    with Progress("falsify", enabled=False if args.json else None) as bar:
        res = falsify(
            args.scenario,
            runs=args.runs,
            budget=args.budget,
            vary=args.vary,
            checks=checks,
            lyapunov=args.lyapunov,
            eps=args.eps,
            seed=args.seed,
            set=args.set,
            client=False if in_process else None,
            scheduler=args.scheduler,
            workers=None if in_process else args.workers,
            progress=lambda done, total: bar(done, total, f"falsify {done}/{total}"),
        )
    cx = res.counterexample
    if cx is not None and args.out:
        cx.save(args.out)
    if args.json:
        print(json.dumps(res.to_dict(), allow_nan=False, default=float))
    else:
        print(f"{args.scenario}: {res.line}")
        print(f"  checks: {', '.join(res.checks)}; {res.runs} runs in {res.elapsed:.1f} s")
        for note in res.notes:
            print(f"  note: {note}")
        if cx is not None and args.out:
            print(
                f"counterexample saved to {args.out} (replay: fpc-verify simulate "
                f"{args.scenario} --replay {args.out})"
            )
        if cx is None:
            print("  (simulation found nothing; this is not a proof: see certify-gains)")
    return 1 if cx is not None else 0
