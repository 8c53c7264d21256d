"""``fpc-verify recheck CERT.json``: re-verify a saved certificate (no solver, no sampling).

Exit status: 0 every check passed, 1 something does not hold (each failure names its field),
2 bad input (unreadable or malformed file, missing referenced file).
"""

from __future__ import annotations

import argparse
import json
import sys

from fpc_verify.recheck import recheck

NAME = "recheck"
HELP = "re-verify a certificate saved by certify-gains --out, with exact/ball arithmetic only"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("certificate", help="certificate file written by certify-gains --out")
    p.add_argument("--json", action="store_true", help="print the report as JSON")


def run(args: argparse.Namespace) -> int:
    report = recheck(args.certificate)
    if args.json:
        print(json.dumps(report.to_dict(), indent=1, allow_nan=False))  # no NaN, ever
    else:
        for c in report.checks:
            print(f"ok: {c}")
        for f in report.failures:
            print(f"FAILED: {f}")
        print(f"recheck {'passed' if report.ok else 'FAILED'}: {args.certificate}")
    if not report.ok:
        sys.stderr.write(
            f"recheck failed: {len(report.failures)} problem(s) in {args.certificate}\n"
        )
    return 0 if report.ok else 1
