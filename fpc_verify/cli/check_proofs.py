"""``fpc-verify check-proofs``: the paper's proofs as machine-checked steps, plus robot checks.

Every step of :mod:`fpc_verify.paper.proofs` is checked (exact identities, exact certificates,
adversarial search); ``--robot`` adds the robot-specific checks of a robot file (on all
configurations), ``--scenario`` those of its robot on its workspace and the proof's assumptions
tested against the scenario.

Exit status: 0 when every step the final conclusions use is proved or cited (after corrections),
no check failed to run (``error``, the failing step is named), and, for the given robots and
scenarios, every required robot check is proved and every required assumption holds; 1
otherwise; 2 on bad input. ``--markdown DIR`` also writes the proof documents
(:mod:`fpc_verify.paper.proof_docs`) into DIR.
"""

from __future__ import annotations

import argparse
import shutil

from fpc_verify.cli import _json
from fpc_verify.cli._text import cut, line, shorten_paths, wrap
from fpc_verify.kernel.status import CITED, ERROR, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.paper.proof import ProofReport

NAME = "check-proofs"
HELP = (
    "check the paper's proofs step by step (exact algebra), and the identities they need for a "
    "robot"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--robot",
        action="append",
        default=[],
        metavar="ROBOT",
        help="robot file: check H, C, Property 7 and det J on all configurations (repeatable)",
    )
    p.add_argument(
        "--scenario",
        action="append",
        default=[],
        metavar="SCENARIO",
        help="scenario file: its robot on its workspace, and the proof's assumptions (repeatable)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object instead of tables")
    p.add_argument(
        "--markdown",
        metavar="DIR",
        help="also write one proof document per statement (Markdown) into DIR, e.g. proofs/",
    )


def run(args: argparse.Namespace) -> int:
    import time

    import fpc_verify
    from fpc_verify.cli import T0
    from fpc_verify.progress import Timings

    timings = Timings(T0)
    timings.add("imports", time.perf_counter() - T0)
    with timings.stage("model"):
        robots = [fpc_verify.load_robot(r) for r in args.robot]
        scenarios = [fpc_verify.load_scenario(s) for s in args.scenario]
    with timings.stage("checks"):
        report = fpc_verify.check_proofs(robots=robots, scenarios=scenarios)
    with timings.stage("output"):
        if args.markdown:
            from fpc_verify.paper.proof_docs import write_documents

            write_documents(report, args.markdown)
        d = report.to_dict() if args.json else None
    if args.json:  # wall seconds per stage and per part (issue 15), beside the report
        timings.notes.update({f"part {k}": v for k, v in report.job_seconds.items()})
        d["timings"] = timings.to_dict()
        print(_json.dumps(d, indent=1))
    else:
        print(render(report))
    return report.exit_code()


LEGEND = (
    "  status: proved = machine-checked (exact algebra or rigorous enclosure); cited = a named "
    "theorem applied to steps that are proved or cited; refuted = counterexample shown; not "
    "refuted = sampling found nothing; error = the check failed. Evidence is cut to one line "
    "here; --json has all of it"
)


def render(report: ProofReport, width: int | None = None) -> str:
    """The human view: a table of steps, robot checks, assumption checks and a summary.

    Ids, statuses and numbers are never cut; only evidence in words is (see
    :mod:`fpc_verify.cli._text`).
    """
    width = width or max(100, shutil.get_terminal_size((140, 20)).columns)
    lines = [
        "Steps of the paper's proofs (robot-independent; task dimension m = 2 and m = 3, "
        "componentwise)",
        *wrap(LEGEND.strip(), width, indent=2),
        "",
    ]
    idw = max([10, *(len(s.id) + 1 for s in report.steps)])
    eqw = max([14, *(len(s.equation) for s in report.steps)])
    lines.append(f"  {'ID':<{idw}} {'EQUATION':<{eqw}} {'KIND':<13} {'STATUS':<12} EVIDENCE")
    module = None
    for s in report.steps:
        if s.module != module:
            module = s.module
            lines.append(f"  -- {module}")
        tag = "" if s.printed else "+"
        ev = (f"[corrects {s.corrects}] " if s.corrects else "") + s.evidence
        if s.cites:
            ev = f"[cites {s.cites}; uses {', '.join(s.uses)}] {ev}"
        fixed = f"  {s.id + tag:<{idw}} {s.equation:<{eqw}} {s.kind:<13} {s.status:<12} "
        lines.append(line(fixed, ev, width))
    lines.append("  (+ = added or corrected step, not printed in the paper)")
    for robot, checks in report.robot_checks.items():
        lines += ["", shorten_paths(f"Robot checks: {robot}")]
        cw = max([18, *(len(c.id) for c in checks)])
        for c in checks:
            req = "" if c.required else " (info)"
            fixed = f"  {c.id:<{cw}} {c.status:<12} "
            lines.append(line(fixed, f"{c.statement}{req}: {c.evidence}", width))
    by_sc: dict[str, list] = {}
    for a in report.assumption_checks:
        by_sc.setdefault(a.scenario, []).append(a)
    for sc, checks in by_sc.items():
        lines += ["", shorten_paths(f"Assumption checks: {sc}")]
        for a in checks:
            holds = {True: "holds", False: "FAILS", None: "undecided"}[a.holds]
            req = "" if a.required else " (info)"
            lines.append(line(f"  {holds:<9} ", f"{a.assumption}{req}: {a.evidence}", width))
    lines += ["", *summary(report, width)]
    return "\n".join(lines)


def tally_text(t: dict) -> str:
    """``"63 steps: 54 machine-proved, 9 cited"`` (and how many are neither)."""
    out = f"{t['steps']} steps: {t['proved']} machine-proved, {t['cited']} cited"
    return out + (f", {t['other']} neither" if t["other"] else "")


def summary(report: ProofReport, width: int = 140) -> list[str]:
    st = report.by_id()
    corr = report.corrected_steps()
    out = ["Summary"]
    refuted = [s for s in report.steps if s.status == REFUTED and s.printed]
    count = {k: sum(s.status == k for s in report.steps) for k in (PROVED, CITED, REFUTED)}
    count[NOT_REFUTED] = sum(s.status == NOT_REFUTED for s in report.steps)
    count[ERROR] = sum(s.status == ERROR for s in report.steps)
    out.append(
        f"  {len(report.steps)} steps: {count[PROVED]} proved, {count[CITED]} cited, "
        f"{count[REFUTED]} refuted, {count[NOT_REFUTED]} not refuted, {count[ERROR]} error; "
        f"{len(refuted)} printed steps of the paper are refuted:"
    )
    for s in refuted:
        fix = corr.get(s.id)
        fixed = (
            f"    {s.id} {s.equation} -> corrected by {fix} ({st[fix].status}): "
            if fix
            else f"    {s.id} {s.equation} (no correction; not used downstream): "
        )
        out.append(line(fixed, s.statement, width))
        out += wrap(f"why: {s.evidence}", width, indent=6, lines=4)
    for s in report.errors():
        out.append(line(f"  {s.id} {s.equation} error: ", s.evidence, width))
    bad = [a for a in report.assumption_checks if a.holds is not True]
    if bad:
        out.append(f"  assumptions that do not hold for the given scenarios ({len(bad)}):")
        for a in bad:
            kind = "required" if a.required else "info"
            holds = "fails" if a.holds is False else "undecided"
            out.append(line(f"    [{kind}] {holds} ", f"{a.scenario}: {a.assumption}", width))
    unproved = [(r, c) for r, cs in report.robot_checks.items() for c in cs if c.status != PROVED]
    if unproved:
        out.append(f"  robot checks that are not proved ({len(unproved)}):")
    for robot, c in unproved:
        kind = "required" if c.required else "info"
        out.append(line(f"    [{kind}] {c.id} {c.status}: ", f"robot {robot}: {c.evidence}", width))
    out.append("  conclusions (after corrections):")
    for c in report.conclusions:
        used = report.resolve(c)
        name = f"{c} -> {used}" if used != c else c
        out.append(f"    {name}: {tally_text(report.tally([c]))}")
    t = report.tally()
    out.append(f"  all conclusions together: {tally_text(t)}")
    if t["cites"]:
        out.append("  cited theorems:")
        for ct in t["cites"]:
            out += wrap(f"{', '.join(ct['steps'])}: {ct['theorem']}", width, indent=4)
    fails = report.failures()
    if fails:
        out.append(f"  NOT established ({len(fails)} reasons):")
        out += [line("    ", cut(f, 400), 10**6) for f in fails[:25]]
        if len(fails) > 25:
            out.append(f"    ... and {len(fails) - 25} more")
    else:
        out.append(
            "  established: every step the corrected conclusions use is proved or cited"
            + (
                ", and every required robot check and assumption holds"
                if report.robot_checks
                else ""
            )
        )
    out.append(f"  ({report.seconds:.1f} s)")
    return out
