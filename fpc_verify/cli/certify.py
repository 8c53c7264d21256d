"""``certify-gains SCENARIO`` (= ``fpc-verify certify``): do Proposition 1 and (41) cover the gains,
or, end to end from the scenario's start, Proposition 1' (spring) or 1'' (wall-frame plane)?

Exit status: 0 certified (by Proposition 1 with (41), or by 1'/1''), 1 not certified or not
applicable, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import math

from fpc_verify.certificate_file import document, jsonable, save
from fpc_verify.certify import CERTIFIED
from fpc_verify.cli._text import shorten_paths
from fpc_verify.errors import InputError
from fpc_verify.report import command_line, report_path, write_report

NAME = "certify"
HELP = (
    "certify a gain set: Proposition 1 (stability) and (41) (no torque saturation) on the "
    "scenario's workspace, with sound bounds; and end to end from q(0) by Proposition 1' "
    "(spring) or 1'' (plane, wall-frame controller)"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of tables")
    p.add_argument("--workspace", help='joint box in degrees, e.g. "q1=20:70,q2=-80:-30"')
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="K=V",
        help="override a scenario field before validation, e.g. gains.B=[0.1,0.1]",
    )
    p.add_argument(
        "--samples",
        type=int,
        default=20000,
        help="samples for the sampled estimates (default 20000)",
    )
    p.add_argument(
        "--out",
        metavar="CERT.json",
        help="save the certificate with every bound's witness (see `fpc-verify recheck`)",
    )
    p.add_argument(
        "--sampled-only",
        action="store_true",
        help="sampled estimates only, no sound bounds (fast; never certifies)",
    )
    p.add_argument("--no-repairs", action="store_true", help="do not search for repairs")
    p.add_argument(
        "--no-cache",
        action="store_true",
        help="recompute the workspace constants instead of reusing re-checked cached ones "
        "(cache: $FPC_VERIFY_CACHE or ~/.cache/fpc-verify)",
    )
    p.add_argument(
        "--report",
        type=report_path,
        metavar="FILE",
        help="also write a report (.html, .tex or .pdf): certificate, proof check, simulation",
    )


def compute(args: argparse.Namespace):
    """Scenario, certificate (with repairs) for the parsed command line."""
    if args.samples < 1:
        raise InputError(
            "command line", "--samples", f"must be a positive integer, got {args.samples}"
        )
    import fpc_verify
    from fpc_verify.progress import stage

    with stage("model"):
        scenario = fpc_verify.load_scenario(args.scenario, args.set, args.workspace)
    cert = fpc_verify.certify(
        scenario,
        args.samples,
        progress=True,
        sound=not args.sampled_only,
        repairs=not args.no_repairs,
        cache=not getattr(args, "no_cache", False),
    )
    return scenario, cert


def run(args: argparse.Namespace) -> int:
    import time

    from fpc_verify.cli import T0
    from fpc_verify.progress import recording, stage

    with recording(T0) as timings:
        timings.add("imports", time.perf_counter() - T0)  # interpreter start not included
        scenario, cert = compute(args)
        with stage("output"):
            rc = _output(args, scenario, cert)
    return rc


def _output(args: argparse.Namespace, scenario, cert) -> int:
    if args.report:
        write_report(
            args.report, scenario, certificate=cert, argv=command_line("certify-gains", args)
        )
    if args.out:
        try:
            save(document(cert, scenario, args.set, args.workspace), args.out)
        except OSError as exc:
            raise InputError(
                "command line", "--out", f"cannot write {args.out}: {exc.strerror}"
            ) from None
    if args.json:
        from fpc_verify.progress import ACTIVE

        d = jsonable(cert.to_dict())
        json.dumps(d, indent=1, allow_nan=False)  # the cost of the output, in its stage
        if ACTIVE is not None:  # wall seconds per stage (issue 15), beside the certificate
            d["timings"] = ACTIVE.to_dict()
        print(json.dumps(d, indent=1, allow_nan=False))
    else:
        print(render(cert, repairs_searched=not args.no_repairs))
        if args.out:
            print(
                f"\ncertificate saved to {args.out} (check it with: fpc-verify recheck {args.out})"
            )
    return 0 if cert.verdict == CERTIFIED else 1


# ----------------------------------------------------------------------------- text view


def _g(x, width: int = 12) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return f"{'-':>{width}}"
    return f"{x:>{width}.6g}"


def _enc(e: dict | None, sampled: float | None = None) -> str:
    if not e:
        if sampled is not None:
            return f"~{sampled:.6g} (sampled estimate, not a bound)"
        return "not evaluated"
    lo, hi = f"{e['lower']:.6g}", f"{e['upper']:.6g}"
    return lo if lo == hi else f"[{lo}, {hi}]"


def render(cert, repairs_searched: bool = True) -> str:
    """The human report: constants, derived quantities, eps side by side, conditions, verdict."""
    d = cert.to_dict()
    L = []
    ws = ", ".join(
        f"{j} in [{math.degrees(b[0]):.4g}, {math.degrees(b[1]):.4g}] deg"
        for j, b in d["workspace"].items()
    )
    L += [
        f"{d['scenario']}  ({d['source']})",
        f"workspace W: {ws}; environment: {d['environment']}",
        "",
    ]
    L.append("Workspace constants (Properties 2-6, det J) on W:")
    L.append(f"  {'name':<9}{'sampled':>12}{'sound lower':>14}{'sound upper':>14}  status")
    for name, b in d["constants"].items():
        L.append(
            f"  {name:<9}{_g(b.get('sampled'))}  {_g(b.get('lower'))}  {_g(b.get('upper'))}"
            f"  {b.get('status')} ({'lower' if b.get('side') == 'lower' else 'upper'} bound "
            "matters)"
        )
    q = d["quantities"]
    L += ["", "Derived quantities (ball arithmetic, sound enclosure):"]
    for k, label in (
        ("beta_F", "beta_F (23)"),
        ("beta_P", "beta_P (24)"),
        ("beta_d", "beta_d (25)"),
        ("kappa", "kappa (8)"),
        ("B_FP", "B_FP (26)"),
        ("beta_M", "beta_M (26)*"),
        ("u_M", "u_M (41)"),
        ("lhs_41", "LHS of (41)"),
    ):
        L.append(f"  {label:<14}{_enc(q.get(k), d['attained'].get(k))}")
    if d.get("kappa_min") is not None:
        L.append(f"  {'kappa_min':<14}{d['kappa_min']:.6g}  (smallest kappa with (8))")
    e = d["eps"]
    sdp = d.get("sdp") or {}
    L += [
        "",
        f"  {'epsilon':<10}{'paper (18)-(22), split blocks (36)':<38}single matrix Q(eps) (SDP)",
    ]
    for k in ("eps_1", "eps_2", "eps_3", "eps_4"):
        L.append(f"  {k:<10}{_enc(e.get(k), d['attained'].get(k))}")
    right = sdp.get("status", "not evaluated") if sdp else "not evaluated"
    if e.get("eps_M_sdp"):
        es = e["eps_M_sdp"]
        right = f"eps_M_sdp = {es['value']:.6g} (alpha = {es['alpha']:.4g})"
        if e.get("eps_M") and e["eps_M"]["lower"] > 0:
            right += f", {es['value'] / e['eps_M']['lower']:.3g} x the paper's"
    L.append(f"  {'eps_M':<10}{_enc(e.get('eps_M'), d['attained'].get('eps_M')):<38}{right}")
    if sdp.get("eps_sup"):
        L.append(f"  {'':<48}sup eps (closed form) = {_enc(sdp['eps_sup'])}")
    L += ["", "Conditions (margin = lhs - rhs, > 0 when it holds; sound lower bound):"]
    L.append(
        f"  {'id':<7}{'lhs':>12}{'rhs':>12}{'margin':>12}  {'holds':<6}{'status':<12}condition"
    )
    for c in d["conditions"]:
        L.append(
            f"  {c['id']:<7}{_g(c['lhs'])}{_g(c['rhs'])}{_g(c['margin'])}  "
            f"{'yes' if c['holds'] else 'no':<6}{c['status']:<12}{c['title']}"
        )
    for ne in d["not_evaluated"]:
        L.append(f"  not evaluated: {ne}")
    by_e2e = [
        s
        for s in d.get("statements") or []
        if s["id"] in ("1'", "1''") and s["verdict"] == CERTIFIED
    ]
    L += [
        "",
        f"VERDICT: {d['verdict'].upper()}  (Proposition 1: {d['proposition_1']}; "
        f"section 4 / (41): {d['section_4']}"
        + "".join(f"; Proposition {s['id']} end to end: {s['verdict']}" for s in by_e2e)
        + ")",
    ]
    if d["reasons"]:
        L.append("Why:")
        L += [f"  - {r}" for r in d["reasons"]]
    L.append("What is certified:")
    L += [f"  {s}" for s in d["statement"]]
    L += render_statements(d.get("statements"))
    L.append("Corrections to the paper used (* above):")
    L += [f"  - {c}" for c in d["corrections"]]
    if d["verdict"] != CERTIFIED and repairs_searched:
        if d["repairs"]:
            L.append(
                "Repairs (each re-certified before it is printed: Proposition 1's with the same "
                "sound bounds, end-to-end ones with bounds proved again on their box; apply "
                "with the options shown):"
            )
            if d["proposition_1"] == "not applicable":
                L.append(
                    "  (Proposition 1 stays not applicable: no gain change fixes Assumption 2)"
                )
            for r in d["repairs"]:
                target = {"overall": "Proposition 1 and (41)", "(41)": "(41)"}.get(
                    r["target"], r["target"]
                )
                L.append(f"  - {r['title']}  -> certifies {target}")
                L.append("      " + " ".join(f"--set '{o}'" for o in r["overrides"]))
                for e in (r.get("evidence") or [])[:3]:
                    L.append(f"      {e}")
        else:
            L.append(
                "Repairs: none found that certify (gain changes cannot fix "
                + (
                    "Assumption 2"
                    if d["proposition_1"] == "not applicable"
                    else "the failing conditions"
                )
                + ")."
            )
    return shorten_paths("\n".join(L))  # --json keeps the full paths


def _num(v) -> str:
    if isinstance(v, list):
        return f"[{v[0]:.6g}, {v[1]:.6g}]"
    return "-" if v is None else f"{v:.6g}"


def render_statements(statements) -> list[str]:
    """The statements side by side (issue 11): verdict and status first, then each one's text,
    key numbers, reasons, evidence and assumptions (Proposition 1's are printed above)."""
    if not statements:
        return []
    L = ["Statements (the paper's Proposition 1 beside the repaired ones; issue 11):"]
    for s in statements:
        L.append(f"  {s['id']:<6}{s['verdict'].upper():<15}({s['status']})  {s['title']}")
    for s in statements:
        if s["id"] == "1":
            continue
        L.append(f"  {s['id']}: {s['statement']}")
        if s["numbers"]:
            L.append("    numbers: " + "; ".join(f"{k} {_num(v)}" for k, v in s["numbers"].items()))
        for label, key in (
            ("why", "reasons"),
            ("evidence", "evidence"),
            ("assumed", "assumptions"),
        ):
            L += [f"    {label}: {t}" for t in s[key]]
    return L
