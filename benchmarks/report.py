"""Time of ``fpc-verify report`` (issue 15, point 4): target under 20 s for the SCARA.

    python benchmarks/report.py [--scenario robots/scara_experiment.toml] [--pdf]

Each run is a fresh process with its own constants cache directory (so "cold" is cold):

1. baseline: one process (``FPC_VERIFY_WORKERS=1``), cold cache;
2. two processes, cold cache; the ratio against 1;
3. two processes, warm cache (the constants of run 2 re-checked, not recomputed);
4. ``--summary`` (two processes, warm cache), and with ``--pdf`` its page count (pdfinfo).

Prints wall and CPU times, ratios against the baseline, each run's stages (the command's own
``--timings``), the target (with what bounds it when not met), and the machine's load average.
Nothing here is a test: the numbers depend on the machine.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))
TARGET = 20.0


#: per run label: (cpu seconds, the command's own timings) of the last run
DETAIL: dict[str, tuple[float, dict | None]] = {}


def run(scenario: str, out: Path, workers: int, cache: Path, *extra: str) -> tuple[float, int]:
    import json
    import resource

    env = {
        **os.environ,
        "FPC_VERIFY_WORKERS": str(workers),
        "FPC_VERIFY_CACHE": str(cache),
        "PYTHONPATH": str(ROOT),
    }
    cmd = [sys.executable, "-m", "fpc_verify", "report", scenario, "-o", str(out), "--quiet"]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(
        [*cmd, "--timings", *extra], cwd=ROOT, env=env, capture_output=True, text=True
    )
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode not in (0, 1):
        sys.stderr.write(p.stderr)
    timings = None
    for line in p.stderr.splitlines():
        if line.startswith("timings: "):
            timings = json.loads(line.removeprefix("timings: "))
    cpu = r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime
    DETAIL[out.name] = (cpu, timings)
    return wall, p.returncode


def detail(name: str) -> str:
    from _timing import stages_text

    cpu, timings = DETAIL.get(name, (0.0, None))
    return f"    cpu {cpu:.1f} s\n" + "\n".join(stages_text(timings))


def pages(pdf: Path) -> str:
    if shutil.which("pdfinfo") is None:
        return "pdfinfo not installed"
    out = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True).stdout
    m = re.search(r"^Pages:\s+(\d+)", out, re.M)
    return f"{m.group(1)} pages" if m else "page count unknown"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="robots/scara_experiment.toml")
    ap.add_argument("--pdf", action="store_true", help="also the --summary PDF (pdflatex)")
    args = ap.parse_args()
    load = os.getloadavg()
    print(f"cpus: {os.cpu_count()}, load average: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    print(f"fpc-verify report {args.scenario} -o r.html")
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        base, rc = run(args.scenario, t / "r1.html", 1, t / "c1")
        print(f"  1 process, cold cache (baseline): {base:6.1f} s (exit {rc})")
        print(detail("r1.html"))
        two, rc = run(args.scenario, t / "r2.html", 2, t / "c2")
        print(f"  2 processes, cold cache:          {two:6.1f} s (exit {rc}); {base / two:.2f}x")
        print(detail("r2.html"))
        warm, rc = run(args.scenario, t / "r3.html", 2, t / "c2")
        print(f"  2 processes, warm cache:          {warm:6.1f} s (exit {rc}); {base / warm:.2f}x")
        print(detail("r3.html"))
        short, rc = run(args.scenario, t / "s.html", 2, t / "c2", "--summary")
        ratio = base / short
        print(f"  --summary, warm cache:            {short:6.1f} s (exit {rc}); {ratio:.2f}x")
        print(detail("s.html"))
        from _timing import target_line

        best = min(base, two)
        which = "r1.html" if best == base else "r2.html"
        print(target_line("cold", best, TARGET, DETAIL[which][1]))
        if args.pdf:
            if shutil.which("pdflatex") is None:
                print("  --summary PDF: skipped (pdflatex not installed)")
            else:
                secs, rc = run(args.scenario, t / "s.pdf", 2, t / "c2", "--summary")
                print(f"  --summary PDF:                    {secs:6.1f} s; {pages(t / 's.pdf')}")


if __name__ == "__main__":
    main()
