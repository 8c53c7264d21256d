"""Cost in the number of joints n: model, Property 7, sound mu_m / mu_M, one simulation.

For each bundled robot (robots/scara.toml, robots/pelican.toml, robots/anthropomorphic3.toml)
and two serial arms written here in the DH form (the Puma 560's first four links, and the whole
6-joint Puma 560 with Corke's standard-DH data), it times four stages, each in its own
subprocess with a wall-clock budget and an address-space limit (RLIMIT_AS, 8 GiB):

* ``model``: load the file and derive the joint-space model (1): H, g, the Christoffel C, Hdot;
* ``property7``: the exact identity check Hdot = C + C^T (Property 7's premise, Appendix A),
  with symbolic parameters (``fpc_verify.kernel.identities.check_identity``);
* ``mu``: sound mu_m / mu_M of Property 4 on a +/-5 deg box around a non-singular
  configuration (``fpc_verify.search.constants.workspace_constants``: sampling plus arb Taylor
  models; it also bounds the other constants of Properties 2-6, which is what a certificate
  needs). Needs the task-space model (3), i.e. m = n;
* ``simulation``: one 1-s run of the closed loop; the time is the warm run (kernel compiled),
  the notes give the first call too, which generates and compiles the kernel when the cache is
  cold (``--cold-simulation``: always, in a fresh cache directory). Needs m = n.

The DH form gives position-only task coordinates today, so the 4- and 6-joint arms have m = 3:
their ``mu`` and ``simulation`` stages are not applicable, and the table says so.

The table (n, each stage's time and peak RSS, the growth factor per added joint against the
previous smaller n) is printed and written to ``docs/scaling.md``. A stage that does not finish
within its budget, or fails, is shown as such, never dropped.

Usage: ``python benchmarks/scaling.py [--budget-scale F] [--robots NAME,...] [--out FILE]``.
Not part of the test suite (it takes minutes; a smoke test runs it with a tiny budget).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

STAGES = ("model", "property7", "mu", "simulation")
BUDGETS = {"model": 600.0, "property7": 600.0, "mu": 300.0, "simulation": 600.0}
MEMORY_LIMIT = 8 * 2**30

# Puma 560, standard DH (Corke, Robotics Toolbox "mdl_puma560"): a, d, alpha, mass, centre of
# mass (link frame), principal inertias (about the centre of mass); torque limits from the same
# source's motor data, rounded; viscous friction: a round stand-in (link side).
PUMA = [
    (0.0, 0.0, "pi/2", 1.0, (0, 0, 0), (0.175, 0.35, 0.175), 97),
    (0.4318, 0.0, "0", 17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539), 186),
    (0.0203, 0.15005, "-pi/2", 4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.086, 0.02), 89),
    (0.0, 0.4318, "pi/2", 0.82, (0, 0.019, 0), (1.8e-3, 1.3e-3, 1.8e-3), 24),
    (0.0, 0.0, "-pi/2", 0.34, (0, 0, 0), (0.3e-3, 0.4e-3, 0.3e-3), 20),
    (0.0, 0.0, "0", 0.09, (0, 0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3), 21),
]
# Corke's link 1 has mass 0 (its mass is folded into the base); the DH form needs m > 0, so
# 1 kg at the joint axis stands in (it adds nothing to H: the centre of mass is on the axis),
# with Ixx = Izz = 0.35 / 2 (the source gives Iyy = 0.35 only) so that the tensor is physical.
# Link 3's Izz is raised from the source's 0.0125 to 0.02, as in robots/puma560_3.toml: the
# source tensor violates the triangle inequality (0.066 + 0.0125 < 0.086) and is refused.


def dh_arm(n: int) -> str:
    """A robot file (DH form) with the first ``n`` links of the Puma 560."""
    names = [f"q{i + 1}" for i in range(n)]
    lines = [
        "[robot]",
        f'name = "Puma 560, first {n} links (standard DH, Corke)"'
        if n < 6
        else 'name = "Puma 560 (standard DH, Corke)"',
        'form = "dh"',
        "",
        "[joints]",
        f"names = {json.dumps(names)}",
        "",
        "[dh]",
        'angle_unit = "rad"',
        'length_unit = "m"',
        'gravity = { values = [0, 0, -9.81], unit = "m/s^2" }',
        # 6 joints: the square 6-D task of position and ZYX orientation (issue 15, point 5)
        'task = ["x", "y", "z", "roll", "pitch", "yaw"]' if n == 6 else 'task = ["x", "y", "z"]',
        f"friction = {json.dumps(['0.1'] * n)}",
        f'torque_limits = {{ values = {[PUMA[i][6] for i in range(n)]}, unit = "N*m" }}',
    ]
    for i in range(n):
        a, d, alpha, mass, com, inertia, _ = PUMA[i]
        Ixx, Iyy, Izz = inertia
        lines += [
            "",
            "[[dh.links]]",
            f"a = {a}",
            f'alpha = "{alpha}"',
            f"d = {d}",
            "theta_offset = 0",
            f"mass = {mass}",
            f"com = {list(com)}",
            f"inertia = [[{Ixx}, 0, 0], [0, {Iyy}, 0], [0, 0, {Izz}]]",
        ]
    return "\n".join(lines) + "\n"


def cases(tmp: Path) -> list[dict]:
    """The robots of the table: file, centre of the +/-5 deg box (deg), scenario (or None)."""
    out = [
        dict(
            name="scara",
            file=str(ROOT / "robots" / "scara.toml"),
            center=[45, -58],
            scenario=str(ROOT / "robots" / "scara_experiment.toml"),
        ),
        dict(name="pelican", file=str(ROOT / "robots" / "pelican.toml"), center=[30, 60]),
        dict(
            name="anthropomorphic3",
            file=str(ROOT / "robots" / "anthropomorphic3.toml"),
            center=[-10, 110, -75],
            scenario=str(ROOT / "robots" / "anthropomorphic3_simulation.toml"),
        ),
    ]
    for n, center in ((4, [0, 45, -90, 0]), (6, [0, 45, -90, 0, 45, 0])):
        path = tmp / f"puma560_{n}.toml"
        path.write_text(dh_arm(n))
        out.append(dict(name=f"puma560 ({n} links)", file=str(path), center=center))
    return out


# ---------------------------------------------------------------- one stage (child process)


def _spring_scenario(robot, center_deg, tmp: Path) -> Path:
    """A 1-s spring-contact scenario for a robot without one (gains of the SCARA table scaled
    to unit size; x_d and the spring a few cm from x(q0))."""
    import numpy as np

    from fpc_verify.model.symbolic import NumericModel

    q0 = np.radians(center_deg)
    x0 = NumericModel(robot, task=False).x(q0)
    m = robot.m
    vec = lambda v: "[" + ", ".join(f"{float(a):.6g}" for a in v) + "]"  # noqa: E731
    ones = lambda c: vec([c] * m)  # noqa: E731
    # +/-20 deg, or +/-5 deg (the mu box) with a pitch coordinate: on a 6-D box of +/-20 deg
    # cos(pitch) != 0 is not proved within the loader's budget, and the loader refuses the box
    half = 5 if "pitch" in robot.task_names else 20
    ws = "\n".join(
        f"{nm} = [{c - half}, {c + half}]"
        for nm, c in zip((str(s) for s in robot.q), center_deg, strict=True)
    )
    text = f"""[scenario]
name = "scaling benchmark"
robot = "{robot.source}"

[gains]
K_P = {ones(8)}
K_F = {ones(4)}
K_D = {ones(70)}
A = {ones(160)}
B = {ones(160)}
M_P = {ones(2.5)}
M_F = {ones(2.5)}
M_D = {ones(3.5)}
M_E = {ones(10)}
L_P = {ones(2.25)}
L_F = {ones(2.25)}
L_E = {ones(9)}
saturation = {{ P = "sigma_s", F = "sigma_s", D = "sigma_h", E = "sigma_s" }}

[environment]
type = "spring"
K_e = {ones(300)}
x_e = {vec(x0 + 0.01)}

[targets]
x_d = {vec(x0 + 0.02)}
f_d = {ones(1)}
force_convention = "eq1"

[initial]
q = {vec(center_deg)}
unit = "deg"

[workspace]
unit = "deg"
{ws}

[simulation]
sample_time = 0.002
duration = 1.0
substeps = 4
unit = "s"
"""
    path = tmp / "scenario.toml"
    path.write_text(text)
    return path


def run_stage(stage: str, case: dict) -> dict:
    """Do one stage (after its prerequisites, untimed) and return what the table shows."""
    from fpc_verify.model.robot import load_robot
    from fpc_verify.model.symbolic import JointModel

    t0 = time.perf_counter()
    robot = load_robot(case["file"])
    jm = JointModel(robot)
    Hdot, C = jm.Hdot, jm.C
    if stage == "model":
        return {"seconds": time.perf_counter() - t0, "detail": f"n = {robot.n}, m = {robot.m}"}
    if stage == "property7":
        from fpc_verify.kernel.identities import check_identity

        t = time.perf_counter()
        r = check_identity(Hdot - C - C.T, name="Hdot - C - C^T", extra=list(robot.qd))
        return {"seconds": time.perf_counter() - t, "detail": r.status}
    if robot.m != robot.n:
        return {"na": f"needs m = n (m = {robot.m}, position-only DH task)"}
    if stage == "mu":
        from fpc_verify.search.constants import workspace_constants

        box = [(math.radians(c - 5), math.radians(c + 5)) for c in case["center"]]
        t = time.perf_counter()
        out = workspace_constants(
            robot, box, samples=2000, sound=True, sos=False, time_budget=case["budget"]
        )
        lo, hi = out["mu_m"], out["mu_M"]
        return {
            "seconds": time.perf_counter() - t,
            "detail": f"mu_m >= {lo.lower:.4g} ({lo.status}), mu_M <= {hi.upper:.4g} ({hi.status})"
            if lo.lower is not None and hi.upper is not None
            else f"mu_m {lo.status}, mu_M {hi.status}",
        }
    if stage == "simulation":
        with tempfile.TemporaryDirectory() as tmp:
            if case.get("cold"):
                os.environ["FPC_VERIFY_CACHE_DIR"] = str(Path(tmp) / "cache")
            from fpc_verify.model.scenario import load_scenario
            from fpc_verify.sim.codegen import kernel_path
            from fpc_verify.sim.simulate import simulate

            path = case.get("scenario") or _spring_scenario(robot, case["center"], Path(tmp))
            sc = load_scenario(path, ["simulation.duration=1"])
            cached = kernel_path(sc.robot).exists()
            t = time.perf_counter()
            res = simulate(sc, record=False)
            first = time.perf_counter() - t
            t = time.perf_counter()
            simulate(sc, record=False)
            warm = time.perf_counter() - t
            how = (
                "kernel module found in the cache; numba compiles it if its own cache is missing"
                if cached
                else "cold: code generation + compilation"
            )
            return {
                "seconds": warm,
                "detail": f"warm run {warm * 1e3:.1f} ms; first call {first:.1f} s ({how}); "
                f"status {res.status}",
            }
    raise ValueError(stage)


# ---------------------------------------------------------------- the driver


def _limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


def measure(stage: str, case: dict, budget: float) -> dict:
    """Run one stage in a subprocess: its result, or why there is none; with its peak RSS."""
    arg = json.dumps(dict(case, budget=budget))
    cmd = [sys.executable, __file__, "--child", stage, arg]
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=_limit_memory, env=env
    )
    deadline = t0 + budget
    timed_out = False
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if time.perf_counter() > deadline:
            proc.send_signal(signal.SIGKILL)
            timed_out = True
            pid, status, usage = os.wait4(proc.pid, 0)
            break
        time.sleep(0.05)
    proc.returncode = os.waitstatus_to_exitcode(status)
    out = proc.stdout.read().decode()
    err = proc.stderr.read().decode()
    rss = usage.ru_maxrss / 1024  # KiB -> MiB (Linux)
    wall = time.perf_counter() - t0
    if timed_out:
        return {"timeout": budget, "rss_mb": rss, "wall": wall}
    if proc.returncode != 0:
        last = (err.strip().splitlines() or ["no output"])[-1]
        if "MemoryError" in err:
            last = f"memory limit {MEMORY_LIMIT // 2**30} GiB reached"
        return {"error": last[:120], "rss_mb": rss, "wall": wall}
    res = json.loads(out.strip().splitlines()[-1])
    res.update(rss_mb=rss, wall=wall)
    return res


def _cell(r: dict | None) -> str:
    if r is None:
        return "not run"
    if "na" in r:
        return "n/a"
    if "timeout" in r:
        return f"> {r['timeout']:g} s (budget)"
    if "error" in r:
        return "error"
    t = r["seconds"]
    return f"{t:.2f} s" if t >= 1 else f"{t * 1e3:.1f} ms"


def table(rows: list[dict]) -> list[str]:
    head = "| robot | n | m | " + " | ".join(
        f"{s} time | {s} growth/joint | {s} peak RSS" for s in STAGES
    )
    lines = [head + " |", "|" + "---|" * (3 + 3 * len(STAGES))]
    for i, row in enumerate(rows):
        cells = [row["name"], str(row["n"]), str(row["m"])]
        prev = next((p for p in reversed(rows[:i]) if p["n"] < row["n"]), None)
        for s in STAGES:
            r = row["stages"].get(s)
            cells.append(_cell(r))
            growth = "—"
            if prev and r and "seconds" in r and "seconds" in prev["stages"].get(s, {}):
                a, b = prev["stages"][s]["seconds"], r["seconds"]
                if a > 0:
                    growth = f"{(b / a) ** (1 / (row['n'] - prev['n'])):.2f}x"
            cells.append(growth)
            cells.append(f"{r['rss_mb']:.0f} MiB" if r and "rss_mb" in r else "—")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def notes(rows: list[dict]) -> list[str]:
    out = []
    for row in rows:
        for s in STAGES:
            r = row["stages"].get(s)
            if r is None:
                out.append(f"- {row['name']}, {s}: not run (an earlier stage did not complete)")
            elif "na" in r:
                out.append(f"- {row['name']}, {s}: not applicable: {r['na']}")
            elif "timeout" in r:
                out.append(f"- {row['name']}, {s}: did not complete within {r['timeout']:g} s")
            elif "error" in r:
                out.append(f"- {row['name']}, {s}: failed: {r['error']}")
            elif r.get("detail"):
                out.append(f"- {row['name']}, {s}: {r['detail']}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget-scale", type=float, default=1.0, help="multiply every budget")
    ap.add_argument("--robots", default="", help="comma-separated names (default: all)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "scaling.md"), help="'-': no file")
    ap.add_argument(
        "--cold-simulation",
        action="store_true",
        help="simulate in a fresh kernel cache (time code generation and compilation too)",
    )
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        stage, case = args.child[0], json.loads(args.child[1])
        print(json.dumps(run_stage(stage, case)))
        return 0
    load0 = os.getloadavg()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        todo = cases(Path(tmp))
        if args.robots:
            want = set(args.robots.split(","))
            todo = [c for c in todo if c["name"] in want or c["name"].split()[0] in want]
        for case in todo:
            row = {"name": case["name"], "n": len(case["center"]), "m": "?", "stages": {}}
            ok = True
            for s in STAGES:
                if not ok:
                    row["stages"][s] = None
                    continue
                if s in ("mu", "simulation") and row["m"] != str(row["n"]):
                    # known from the model stage: no need to derive the model again
                    row["stages"][s] = {"na": f"needs m = n (m = {row['m']}, position-only task)"}
                    print(f"{case['name']:<22} {s:<11} n/a", flush=True)
                    continue
                r = measure(
                    s, dict(case, cold=args.cold_simulation), BUDGETS[s] * args.budget_scale
                )
                row["stages"][s] = r
                if s == "model":
                    ok = "seconds" in r
                    if ok:
                        row["m"] = r["detail"].split("m = ")[1]
                print(
                    f"{case['name']:<22} {s:<11} {_cell(r):<22} {r.get('rss_mb', 0):>7.0f} MiB",
                    flush=True,
                )
            rows.append(row)
    load1 = os.getloadavg()
    budgets = ", ".join(f"{s} {BUDGETS[s] * args.budget_scale:g} s" for s in STAGES)
    text = [
        "# Cost in the number of joints n",
        "",
        "Written by `python benchmarks/scaling.py` (each stage in its own process, wall-clock "
        f"budget per stage: {budgets}; address space limited to {MEMORY_LIMIT // 2**30} GiB). "
        "Growth per added joint: (t_n / t_n') ^ (1 / (n - n')) against the previous robot "
        "with fewer joints. Peak RSS: the stage's whole process (Python, sympy, numba).",
        "",
        f"Machine: {os.cpu_count()} cores, load average {load0[0]:.2f} before, "
        f"{load1[0]:.2f} after (a shared machine slows every stage).",
        "",
        *table(rows),
        "",
        "Stages: `model` = load + H, g, Christoffel C, Hdot; `property7` = exact check of "
        "Hdot = C + C^T with symbolic parameters; `mu` = sound mu_m / mu_M (and the other "
        "constants of Properties 2-6) on a +/-5 deg box; `simulation` = one 1-s closed-loop run "
        "with the kernel compiled (the first call, with code generation and compilation when the "
        "cache was cold, is in the notes).",
        "",
        "The 4- and 6-joint arms are the Puma 560 (first 4 links; all 6) from Corke's standard-DH "
        "data (link 3's Izz repaired to 0.02, see robots/puma560_3.toml). The 4-joint arm has "
        "position-only task coordinates (m = 3), so the task-space stages (mu, simulation) do not "
        "apply to it; the 6-joint arm has the square 6-D task (x, y, z, roll, pitch, yaw), ZYX "
        "angles. The joint-space model is derived in exact Fourier form "
        "(fpc_verify/model/fourier.py: products of sines and cosines linearised as they are "
        "formed), which is what makes the 6-joint model and its identity check complete.",
        "",
        "Notes:",
        "",
        *notes(rows),
        "",
    ]
    print("\n".join(text))
    if args.out != "-":
        Path(args.out).write_text("\n".join(text))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
