"""Shared helpers of the command-line benchmarks (issue 15): a command's wall and CPU seconds,
its stage breakdown (the tool's own ``timings``), the top cProfile entries, and the target line.

A target that is not met is printed with what bounds it: the largest stages of the run, in
the tool's own record, that would have to go for the time to fit the target.
"""

from __future__ import annotations

import os
import pstats
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclass
class Run:
    wall: float
    cpu: float  # user + sys of the process and every child it waited for
    rc: int
    stdout: str
    stderr: str


def load_line() -> str:
    load = os.getloadavg()
    return f"cpus: {os.cpu_count()}, load average: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}"


def env_for(workers: int, cache: Path | None = None) -> dict:
    env = {**os.environ, "FPC_VERIFY_WORKERS": str(workers), "PYTHONPATH": str(ROOT)}
    if cache is not None:
        env["FPC_VERIFY_CACHE"] = str(cache)
    return env


def run(args: list[str], env: dict) -> Run:
    """``python -m fpc_verify ARGS`` in a fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(
        [sys.executable, "-m", "fpc_verify", *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return Run(wall, cpu, p.returncode, p.stdout, p.stderr)


def stages_text(timings: dict | None, indent: str = "    ") -> list[str]:
    """The stage breakdown of a ``timings`` record (``{"stages": {...}, "wall", "cpu"}``)."""
    if not timings:
        return [f"{indent}(no timings in the output)"]
    st = timings.get("stages", {})
    parts = [f"{k} {v:.2f}" for k, v in sorted(st.items(), key=lambda kv: -kv[1])]
    out = [f"{indent}stages (wall s, largest first): " + ", ".join(parts)]
    rest = timings.get("wall", 0.0) - sum(st.values())
    line = f"{indent}in the tool: wall {timings.get('wall', 0.0):.2f} s (unstaged {rest:.2f} s)"
    line += f", cpu {timings.get('cpu', 0.0):.2f} s incl. children"
    out.append(line)
    for k, v in (timings.get("notes") or {}).items():
        out.append(f"{indent}{k}: {v:.2f} s")
    return out


def bounded_by(timings: dict | None, target: float, wall: float) -> str:
    """The largest stages that, removed, would bring ``wall`` under ``target``."""
    if not timings:
        return "unknown (no timings)"
    st = sorted(timings.get("stages", {}).items(), key=lambda kv: -kv[1])
    taken, left = [], wall
    for name, secs in st:
        if left < target:
            break
        taken.append(f"{name} {secs:.2f} s")
        left -= secs
    notes = timings.get("notes") or {}
    forked = [f"{k} {v:.2f} s" for k, v in notes.items() if v >= target]
    if forked:
        taken.append("beside them, on the other core: " + ", ".join(forked))
    return "; ".join(taken) if taken else "process start and exit"


def target_line(label: str, seconds: float, target: float, timings: dict | None) -> str:
    if seconds < target:
        return f"  target {label} {target:g} s: met ({seconds:.2f} s)"
    why = bounded_by(timings, target, seconds)
    return f"  target {label} {target:g} s: NOT met ({seconds:.2f} s; bounded by: {why})"


def profile(args: list[str], env: dict, top: int = 12) -> list[str]:
    """The top package functions by cumulative time of ``python -m fpc_verify ARGS`` under
    cProfile (this process only: forked children show up as waits)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "prof"
        cmd = [sys.executable, "-m", "cProfile", "-o", str(out), "-m", "fpc_verify", *args]
        subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
        if not out.exists():
            return ["    (no profile written)"]
        stats = pstats.Stats(str(out))
    rows, own = [], []
    total = max((v[3] for v in stats.stats.values()), default=0.0)
    skip = ("/cli/", "/_callable.py", "/_api.py", "/__main__.py", "runpy")
    for (fn, line, name), (_cc, nc, tt, ct, _callers) in stats.stats.items():
        short = fn.split("site-packages/", 1)[-1].split("fpc_verify/", 1)[-1]
        own.append((tt, ct, nc, f"{short}:{line}({name})"))
        if "fpc_verify" not in fn or any(s in fn for s in skip) or ct >= 0.97 * total:
            continue
        rows.append((ct, tt, nc, f"{short}:{line}({name})"))
    rows.sort(reverse=True)
    own.sort(reverse=True)
    lines = [f"    top {top} package functions by cumulative time (profiled run {total:.1f} s):"]
    lines.append(f"    {'cum s':>7} {'own s':>7} {'calls':>7}  function")
    for ct, tt, nc, where in rows[:top]:
        lines.append(f"    {ct:7.2f} {tt:7.2f} {nc:7d}  {where}")
    lines.append(f"    top {top // 2} functions by own time (any library):")
    for tt, ct, nc, where in own[: top // 2]:
        lines.append(f"    {ct:7.2f} {tt:7.2f} {nc:7d}  {where}")
    return lines
