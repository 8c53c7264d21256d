"""``fpc-verify simulate SCENARIO``: certify first, then simulate the sampled-data closed loop.

Exit status: 0 for a completed run, 1 when the gain set is refused (not certified, no
``--force``) or the run stopped early (NaN, left the workspace, singularity), 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from fpc_verify.errors import InputError
from fpc_verify.limits import clip
from fpc_verify.model.scenario import load_scenario
from fpc_verify.model.scenario_input import check_count
from fpc_verify.sim.simulate import (
    CONTROLLERS,
    SimOptions,
    SimulationResult,
    Trajectory,
    check_scenario,
    simulate,
)

NAME = "simulate"
HELP = (
    "simulate the closed loop (1), (2), (7), (9)-(10) of a scenario after certifying its "
    "gain set (uncertified sets need --force)"
)
JSON_KEYS = (
    "l2_position_error",
    "l2_force_error",
    "max_energy",
    "contact_time",
    "max_torque_ratio",
    "saturated",
    "lyapunov_increase_fraction",
    "status",
    "certified",
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML)")
    p.add_argument(
        "--controller",
        choices=CONTROLLERS,
        default="estimator",
        help="velocity from the estimator (9)-(10) (default) or the backward "
        "difference of section 5",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="simulate even if the gain set is not certified (output marked so)",
    )
    p.add_argument(
        "--no-certify",
        action="store_true",
        help="with --force: skip the certification step (marked 'not checked')",
    )
    p.add_argument(
        "--certify-samples",
        type=int,
        default=None,
        metavar="N",
        help="samples passed to the certification step",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a scenario value, e.g. --set gains.K_P=[10,10]",
    )
    p.add_argument(
        "--eps",
        type=float,
        default=SimOptions.eps,
        help="epsilon of (27) for the Lyapunov monitor (default %(default)g)",
    )
    p.add_argument(
        "--ignore-workspace",
        action="store_true",
        help="do not stop when q leaves the scenario's workspace box",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--out", metavar="TRAJ", help="write the sampled trajectory (.npz or .csv)")
    p.add_argument("--plot", metavar="PNG", help="plot errors, velocities and torques (.png)")
    p.add_argument(
        "--replay",
        metavar="CX.json",
        help="re-run a counterexample saved by `fpc-verify falsify --out` and check that it "
        "reproduces bit for bit (exit 1 if not)",
    )


def certification(scenario, samples: int | None) -> dict:
    """Run certify-gains' check; ``verdict`` is the certificate's or 'certification unavailable'."""
    try:
        from fpc_verify.certify import certify_scenario
    except ImportError as exc:  # absent or broken in this build: say so, never guess a verdict
        return {
            "verdict": "certification unavailable",
            "certified": False,
            "reasons": [f"fpc_verify.certify cannot be imported: {exc}"],
        }
    cert = certify_scenario(scenario, samples=samples, progress=False)
    return {
        "verdict": cert.verdict,
        "certified": cert.verdict == "certified",
        "reasons": list(cert.reasons),
    }


def _check_path(path: str | None, flag: str, suffixes: tuple[str, ...]) -> Path | None:
    if path is None:
        return None
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise InputError(
            "command line", flag, f"expected a {' or '.join(suffixes)} file, got {clip(path)!r}"
        )
    if not p.parent.is_dir():
        raise InputError("command line", flag, f"directory {clip(str(p.parent))!r} does not exist")
    return p


def _atomic(path: Path, write) -> None:
    """Write through a temporary file beside ``path``: no partial file on failure."""
    fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", suffix=path.suffix)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def save_trajectory(traj: Trajectory, path: Path) -> None:
    cols = traj.columns()
    if path.suffix.lower() == ".npz":

        def write(tmp):
            with open(tmp, "wb") as fh:
                np.savez(fh, **cols)
    else:

        def write(tmp):
            np.savetxt(
                tmp,
                np.column_stack(list(cols.values())),
                delimiter=",",
                header=",".join(cols),
                comments="",
                fmt="%.10g",
            )

    _atomic(path, write)


def discretisation(sc) -> str:
    """Why V can increase along a simulated run: the sampled loop's discretisation, named."""
    counts = sc.sensors.encoder_counts
    enc = "none" if counts is None else f"{counts:g} counts/rev"
    return (
        f"sample time T_s = {sc.sample_time * 1e3:g} ms (zero-order hold of tau), "
        f"{sc.substeps} RK4 substeps per sample, encoder quantisation {enc}, "
        f"position noise {sc.sensors.position_noise:g} rad, force noise "
        f"{sc.sensors.force_noise:g} N"
    )


def lyapunov(sc, res: SimulationResult) -> tuple[object | None, dict]:
    """The certificate's V along the run (Proposition 1' or 1''), or why there is none."""
    from fpc_verify.sim import lyapunov as ly

    sid = ly.statement(sc)
    if sid is None:
        why = (
            "world-frame gains on a plane: not covered by Propositions 1'/1'' "
            "(no V of their family exists)"
        )
        return None, {"statement_id": None, "note": why}
    if res.controller != "estimator":
        why = f"V of Proposition {sid} is about the loop with the estimator (9)-(10)"
        return None, {"statement_id": sid, "note": why}
    tr = ly.trace(sc, res.trajectory) if res.trajectory is not None else None
    if tr is None:
        return None, {"statement_id": sid, "note": "St_j has no root: V is undefined"}
    d = tr.to_dict()
    d["note"] = (
        f"V of Proposition {sid} is non-increasing only for the continuous-time loop; any "
        f"increase here comes from the sampled loop's discretisation: {discretisation(sc)}"
    )
    if sc.environment.force_bound is not None:
        d["note"] += "; the environment's force bound (5) is simulated but is not part of V"
    return tr, d


def plot_trajectory(
    res: SimulationResult, sc, path: Path, certified_label: str, trace=None
) -> None:
    """Position error, force error, velocities (estimate vs backward difference) and torques
    with their limits, like the paper's figures 3-6 and 9-12; with ``trace`` (a
    :class:`fpc_verify.sim.lyapunov.LyapunovTrace`) also V(t) and the level l*."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tr = res.trajectory
    x_d, f_d = np.asarray(sc.targets.x_d), np.asarray(sc.targets.f_d_eq1)
    rows = 5 if trace is not None else 4
    fig, ax = plt.subplots(rows, 1, figsize=(8, 2.75 * rows), sharex=True)
    ax[0].plot(tr.t, tr.x - x_d)
    ax[0].set_ylabel("x - x_d [m]")
    ax[1].plot(tr.t, tr.f_e - f_d)
    ax[1].set_ylabel("f_e - f_d [N] (eq. 1)")
    # the controller's velocities are in its frame: wall-frame axes t, n or world axes 1, 2, ...
    axis = ["t", "n"] if sc.frame == "wall" else [str(j + 1) for j in range(tr.velocity.shape[1])]
    for j in range(tr.velocity.shape[1]):
        ax[2].plot(tr.t, tr.v_bd[:, j], lw=0.6, alpha=0.6, label=f"backward difference {axis[j]}")
        lab = "theta (9)-(10)" if res.controller == "estimator" else "backward diff. (used)"
        ax[2].plot(tr.t, tr.velocity[:, j], lw=1.2, label=f"{lab} {axis[j]}")
    ax[2].set_ylabel("velocity [m/s]" + (" (wall frame)" if sc.frame == "wall" else ""))
    ax[2].legend(fontsize=7, ncol=2)
    T = [float(t) for t in sc.robot.T]
    for i in range(tr.tau.shape[1]):
        line = ax[3].plot(tr.t, tr.tau[:, i], label=f"tau{i + 1}")[0]
        for s in (1, -1):
            ax[3].axhline(s * T[i], color=line.get_color(), ls="--", lw=0.8)
    ax[3].set_ylabel("torque [N m]")
    ax[3].legend(fontsize=7)
    if trace is not None:
        ax[4].plot(trace.t, trace.V, label=f"V (Proposition {trace.statement_id})")
        if trace.level_lower is not None:
            ax[4].axhline(
                trace.level_lower, color="gray", ls="--", lw=0.9, label="l* (lower bound)"
            )
        ax[4].set_ylabel("V [J]")
        ax[4].legend(fontsize=7, title=f"max increase between samples {trace.max_increase:.3g}")
        ax[4].legend_.get_title().set_fontsize(7)
    ax[-1].set_xlabel("t [s]")
    if res.contact_time is not None:
        for a in ax:
            a.axvline(res.contact_time, color="gray", ls=":", lw=0.8)
    fig.suptitle(
        f"{sc.name}\n{res.controller}; {certified_label}; status: {res.status}", fontsize=9
    )
    fig.tight_layout()
    _atomic(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)


def _fmt(v, unit=""):
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return f"{v:.6g}{unit}" if isinstance(v, float) and math.isfinite(v) else str(v)


def run(args: argparse.Namespace) -> int:
    if args.replay:
        from fpc_verify.scale.cli import replay_main

        return replay_main(args)
    out_path = _check_path(args.out, "--out", (".npz", ".csv"))
    plot_path = _check_path(args.plot, "--plot", (".png",))
    if args.no_certify and not args.force:
        raise InputError("command line", "--no-certify", "needs --force")
    if not (math.isfinite(args.eps) and args.eps > 0):
        raise InputError(
            "command line", "--eps", f"must be a positive finite number, got {args.eps}"
        )
    if args.certify_samples is not None:
        check_count(args.certify_samples, "command line", "--certify-samples", "max_samples")
    sc = load_scenario(args.scenario, args.set)
    check_scenario(sc, args.controller)
    if args.no_certify:
        cert = {"verdict": "not checked", "certified": False, "reasons": ["--no-certify"]}
    else:
        cert = certification(sc, args.certify_samples)
    if not args.json:
        print(f"certification: {cert['verdict']}")
        for r in cert["reasons"]:
            print(f"  - {r}")
    if not cert["certified"] and not args.force:
        import sys

        sys.stderr.write(
            f"refused: gain set {cert['verdict']}; certify it first, or pass "
            "--force to simulate it anyway (the output is then marked "
            "uncertified)\n"
        )
        return 1
    opts = SimOptions(eps=args.eps, stop_outside_workspace=not args.ignore_workspace)
    from fpc_verify.sim.lyapunov import statement

    record = bool(out_path or plot_path) or statement(sc) is not None  # V needs the samples
    res = simulate(sc, args.controller, record=record, options=opts)
    trace, lyap = lyapunov(sc, res)
    label = "certified" if cert["certified"] else f"UNCERTIFIED ({cert['verdict']})"
    if out_path:
        save_trajectory(res.trajectory, out_path)
    if plot_path:
        plot_trajectory(res, sc, plot_path, label, trace)
    d = res.to_dict()
    d["frame"] = sc.frame
    d["lyapunov"] = lyap
    if args.json:
        obj = {k: d[k] for k in JSON_KEYS if k in d}
        obj["certified"] = cert["certified"]
        obj["certification"] = cert
        obj |= {k: v for k, v in d.items() if k not in obj}
        print(json.dumps(_finite(obj), allow_nan=False))
    else:
        print(f"scenario: {sc.name} ({sc.source})")
        print(f"controller: {res.controller} ({sc.frame} frame); gain set: {label}")
        for note in res.notes:
            print(f"note: {note}")
        print(f"status: {res.status} ({res.status_detail}) at t = {res.t_end:g} s")
        eq = "(17)" if sc.frame == "world" else "(St_j(z*) = 0)"
        rows = [
            ("L2 norm of position error (whole run)", _fmt(res.l2_position_error, " m")),
            ("L2 norm of force error (from contact onset)", _fmt(res.l2_force_error, " N")),
            ("L-inf norm of supplied energy E(t)", _fmt(res.max_energy, " J")),
            ("contact onset", _fmt(res.contact_time, " s")),
            ("max |tau_i| / T_i", _fmt(res.max_torque_ratio)),
            ("max |u_i| / T_i (demand before (2))", _fmt(res.max_demand_ratio)),
            ("actuator saturated", _fmt(res.saturated)),
            (
                "V (27) increased, fraction of in-contact steps",
                _fmt(res.lyapunov_increase_fraction),
            ),
            (f"final position error vs equilibrium {eq}", _fmt(res.final_position_error, " m")),
            (f"final force error vs equilibrium {eq}", _fmt(res.final_force_error, " N")),
        ]
        for k, v in rows:
            print(f"  {k:<50} {v}")
        if res.equilibrium is not None:
            print(f"  equilibrium {eq}: {res.equilibrium.note}")
        _print_lyapunov(trace, lyap)
        if out_path:
            print(f"trajectory written to {out_path}")
        if plot_path:
            print(f"plot written to {plot_path}")
    return 0 if res.status == "ok" else 1


def _print_lyapunov(trace, lyap: dict) -> None:
    if trace is None:
        print(f"  certificate's V: {lyap['note']}")
        return
    sid = trace.statement_id
    lo = lyap["level_lower"]
    rows = [
        (f"V of Proposition {sid}: V(0), max V(t), V(end)", None),
        ("", f"{lyap['V0']:.6g} J, {lyap['V_max']:.6g} J, {lyap['V_final']:.6g} J"),
        ("level l*(W) (rigorous lower bound)", _fmt(lo, " J")),
        ("V(t) stayed below l*", _fmt(lyap["below_level"])),
        ("max increase of V between samples", _fmt(lyap["max_increase_between_samples"], " J")),
        ("max V(t) - V(0)", _fmt(lyap["max_rise_above_V0"], " J")),
    ]
    print(f"  {rows[0][0]:<50} {rows[1][1]}")
    for k, v in rows[2:]:
        print(f"  {k:<50} {v}")
    print(f"  note: {lyap['note']}")


def _finite(o):
    """JSON view: non-finite floats (a run that blew up) become null."""
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [_finite(v) for v in o]
    if isinstance(o, np.generic):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o
