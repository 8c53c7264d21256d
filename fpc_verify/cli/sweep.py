"""``fpc-verify sweep SCENARIO --grid FIELD=SPEC ...``: a gain map, every point certified soundly.

Exit status: 0 when every point has its row (whatever the verdicts), 1 when some point's check
failed (status ``error``), 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import math

from fpc_verify.errors import InputError

NAME = "sweep"
HELP = (
    "certify every point of a grid or random design of scenario fields (a gain map), on Dask; "
    "writes a table (.parquet/.csv) and a heat map"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML)")
    p.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="FIELD=SPEC",
        help="a swept field (any --set field, or one entry: gains.M_E[1]); SPEC lo:hi:n, "
        "lo:hi:n:log or a TOML list; repeat for more fields (the grid is their product)",
    )
    p.add_argument(
        "--random", type=int, metavar="N", help="N random points in the --grid ranges instead"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of --random (default 0)")
    p.add_argument(
        "--set", action="append", default=[], metavar="K=V", help="override for every point"
    )
    p.add_argument(
        "--samples", type=int, default=20000, help="samples for the sampled estimates (20000)"
    )
    p.add_argument("--sampled-only", action="store_true", help="no sound bounds (never certifies)")
    p.add_argument("--out", metavar="TABLE", help="the table, .parquet or .csv (streamed)")
    p.add_argument("--resume", action="store_true", help="skip the points already in --out")
    p.add_argument("--plot", metavar="MAP", help="heat map, .png, .svg or .html")
    p.add_argument(
        "--plot-fields",
        metavar="FX,FY",
        help="the two fields of the map (default: the first two --grid fields)",
    )
    p.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", help="run on this Dask scheduler's workers"
    )
    p.add_argument(
        "--workers", type=int, help="local cluster size (default: the cores; 0: here, no Dask)"
    )
    p.add_argument(
        "--falsify",
        type=int,
        default=0,
        metavar="K",
        help="K falsification runs per point that is not certified",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object (no progress bar)")


def _plot_fields(args, fields: list[str]) -> tuple[str, str]:
    if args.plot_fields:
        parts = [s.strip() for s in args.plot_fields.split(",")]
        if len(parts) != 2:
            raise InputError("command line", "--plot-fields", "expected two fields FX,FY")
        for f in parts:
            if f not in fields:
                raise InputError("command line", "--plot-fields", f"{f} is not a --grid field")
        return parts[0], parts[1]
    if len(fields) < 2:
        raise InputError("command line", "--plot", "needs two --grid fields")
    return fields[0], fields[1]


def _jsonable(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if hasattr(v, "item"):
        return _jsonable(v.item())
    return v


def run(args: argparse.Namespace) -> int:
    from fpc_verify.progress import Progress
    from fpc_verify.scale.grid import parse_axis
    from fpc_verify.scale.plot import check_plot, write_map
    from fpc_verify.scale.sweep import sweep
    from fpc_verify.scale.table import check_out

    axes = [parse_axis(g) for g in args.grid]
    fields = [a.field for a in axes]
    plot = check_plot(args.plot)
    pf = _plot_fields(args, fields) if plot else None
    check_out(args.out)
    with Progress("sweep", enabled=False if args.json else None) as bar:
        df = sweep(
            args.scenario,
            axes,
            random=args.random,
            seed=args.seed,
            set=args.set,
            samples=args.samples,
            sound=not args.sampled_only,
            out=args.out,
            resume=args.resume,
            scheduler=args.scheduler,
            workers=args.workers,
            falsify=args.falsify,
            on_row=lambda row, done, total: bar(done, total, f"sweep {done}/{total}"),
        )
    if plot:
        write_map(df, plot, *pf, title=str(args.scenario))
    counts = df["verdict"].value_counts().to_dict() if len(df) else {}
    errors = int((df["status"] == "error").sum()) if len(df) else 0
    if args.json:
        obj = {
            "scenario": args.scenario,
            "fields": fields,
            "points": len(df),
            "verdicts": {k: int(v) for k, v in counts.items()},
            "errors": errors,
            "out": args.out,
            "plot": args.plot,
            "rows": [{k: _jsonable(v) for k, v in r.items()} for r in df.to_dict("records")],
        }
        print(json.dumps(obj, allow_nan=False))
    else:
        print(f"{args.scenario}: {len(df)} points over {', '.join(fields)}")
        for k in ("certified", "not certified", "not applicable", "error"):
            if counts.get(k):
                print(f"  {k:<15} {counts[k]}")
        if "falsified" in df:
            ref = df["falsified"].astype(str).str.startswith("refuted").sum()
            print(f"  refuted (by simulation) among the uncertified: {int(ref)}")
        if errors:
            for r in df[df["status"] == "error"].head(5).itertuples():
                print(f"  error at point {r.point}: {r.error}")
        if args.out:
            print(f"table written to {args.out}")
        if plot:
            print(f"map written to {args.plot}")
    return 1 if errors else 0
