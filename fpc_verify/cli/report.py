"""``fpc-verify report SCENARIO -o FILE``: certificate, proof check and simulation in one report.

The extension of FILE picks the view: ``.html`` (one self-contained page: inline CSS, SVG
plots, MathML), ``.tex`` (a LaTeX appendix) or ``.pdf`` (the same, through pdflatex).
Exit status: 0 when the report was written with every section, 1 when a section could not
be computed (the report says which and why), 2 for bad input (nothing is written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fpc_verify.errors import InputError
from fpc_verify.model.scenario import load_scenario
from fpc_verify.report import atomic_write, build_report, command_line, render, report_format

NAME = "report"
HELP = (
    "write an HTML, LaTeX or PDF report of a scenario: robot model, proof check, "
    "certificate and simulation (runs all three)"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML)")
    p.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="FILE",
        help="report file: .html, .tex or .pdf (the PDF needs pdflatex)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="K=V",
        help="override a scenario field before validation, e.g. gains.B=[0.1,0.1]",
    )
    p.add_argument("--workspace", help='joint box in degrees, e.g. "q1=20:70,q2=-80:-30"')
    p.add_argument(
        "--samples",
        type=int,
        default=None,
        metavar="N",
        help="samples for the certificate's sampled estimates (default: certify-gains' default)",
    )
    p.add_argument(
        "--no-simulation",
        action="store_true",
        help="leave the simulation out (faster; the report says it was skipped)",
    )
    p.add_argument(
        "--summary",
        action="store_true",
        help="short form: verdict, statements, conditions, one plot and the refuted steps only "
        "(at most 4 PDF pages)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress messages on stderr")
    p.add_argument(
        "--timings",
        action="store_true",
        help="print the wall seconds per stage (JSON, one line) on stderr at the end",
    )


def run(args: argparse.Namespace) -> int:
    import time

    from fpc_verify.cli import T0
    from fpc_verify.progress import recording

    with recording(T0) as timings:
        timings.add("imports", time.perf_counter() - T0)
        rc = _run(args)
    if getattr(args, "timings", False):
        import json

        sys.stderr.write("timings: " + json.dumps(timings.to_dict()) + "\n")
    return rc


def _run(args: argparse.Namespace) -> int:
    from fpc_verify.progress import stage

    fmt = report_format(args.output, "--output")  # before any work: bad name, no pdflatex
    if args.samples is not None and args.samples < 1:
        raise InputError(
            "command line", "--samples", f"must be a positive integer, got {args.samples}"
        )
    with stage("model"):
        scenario = load_scenario(args.scenario, args.set, args.workspace)

    def say(msg: str) -> None:
        sys.stderr.write(msg + "\n")

    data = build_report(
        scenario,
        simulation=False if args.no_simulation else None,
        output=args.output,
        argv=command_line(("fpc-verify", NAME), args),
        samples=args.samples,
        say=None if args.quiet else say,
        summary=args.summary,
    )
    if not args.quiet:
        say(f"rendering {fmt} ...")
    with stage("render"):
        atomic_write(Path(args.output), render(data, fmt))
    missing = [
        data[k]["error"]
        for k in ("certificate", "proofs", "simulation")
        if not data[k].get("available") and not data[k].get("skipped")
    ]
    print(f"report written to {args.output}: {data['summary']['headline']}")
    for m in missing:
        sys.stderr.write(f"warning: {m}\n")
    return 1 if missing else 0
