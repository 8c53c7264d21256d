"""``fpc-verify check-proofs``: the paper's proofs as machine-checked steps, plus robot checks.

Every step of :mod:`fpc_verify.paper.proofs` is checked (exact identities, exact certificates,
adversarial search); ``--robot`` adds the robot-specific checks of a robot file (on all
configurations), ``--scenario`` those of its robot on its workspace and the proof's assumptions
tested against the scenario.

Exit status: 0 when every step the final conclusions use is proved (after corrections) and, for the
given robots and scenarios, every required robot check is proved and every required assumption
holds; 1 otherwise; 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import shutil

from fpc_verify.kernel.status import PROVED, REFUTED
from fpc_verify.model.robot import load_robot
from fpc_verify.model.scenario import load_scenario
from fpc_verify.paper.proof import ProofReport, check_all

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


def run(args: argparse.Namespace) -> int:
    robots = [load_robot(r) for r in args.robot]
    scenarios = [load_scenario(s) for s in args.scenario]
    report = check_all(robots, scenarios)
    if args.json:
        print(json.dumps(report.to_dict(), indent=1))
    else:
        print(render(report))
    return report.exit_code()


def _cut(text: str, width: int) -> str:
    text = " ".join(text.split())
    return text if len(text) <= width else text[: max(0, width - 3)] + "..."


def _wrap(text: str, width: int, indent: int, lines: int) -> list[str]:
    """Up to ``lines`` lines of ``text`` wrapped at ``width``, indented."""
    import textwrap

    parts = textwrap.wrap(" ".join(text.split()), width=width - indent)
    if len(parts) > lines:
        parts = parts[:lines]
        parts[-1] = parts[-1][: max(0, width - indent - 3)] + "..."
    return [" " * indent + p for p in parts]


def render(report: ProofReport, width: int | None = None) -> str:
    """The human view: a table of steps, robot checks, assumption checks and a summary."""
    width = width or max(100, shutil.get_terminal_size((140, 20)).columns)
    lines = [
        "Steps of the paper's proofs (robot-independent; task dimension m = 2 and m = 3, "
        "componentwise)",
        "  status: proved = exact algebra or a cited theorem applied to proved steps; refuted = "
        "counterexample shown; not refuted = sampling found nothing. Evidence is cut to one line "
        "here; --json has all of it",
        "",
    ]
    head = f"  {'ID':<10} {'EQUATION':<14} {'KIND':<13} {'STATUS':<12} EVIDENCE"
    lines.append(head)
    module = None
    for s in report.steps:
        if s.module != module:
            module = s.module
            lines.append(f"  -- {module}")
        tag = "" if s.printed else "+"
        ev = (f"[corrects {s.corrects}] " if s.corrects else "") + s.evidence
        fixed = f"  {s.id + tag:<10} {s.equation:<14} {s.kind:<13} {s.status:<12} "
        lines.append(fixed + _cut(ev, width - len(fixed)))
    lines.append("  (+ = added or corrected step, not printed in the paper)")
    for robot, checks in report.robot_checks.items():
        lines += ["", f"Robot checks: {robot}"]
        for c in checks:
            req = "" if c.required else " (info)"
            fixed = f"  {c.id:<18} {c.status:<12} "
            lines.append(fixed + _cut(f"{c.statement}{req}: {c.evidence}", width - len(fixed)))
    by_sc: dict[str, list] = {}
    for a in report.assumption_checks:
        by_sc.setdefault(a.scenario, []).append(a)
    for sc, checks in by_sc.items():
        lines += ["", f"Assumption checks: {sc}"]
        for a in checks:
            holds = {True: "holds", False: "FAILS", None: "undecided"}[a.holds]
            req = "" if a.required else " (info)"
            fixed = f"  {holds:<9} "
            lines.append(fixed + _cut(f"{a.assumption}{req}: {a.evidence}", width - len(fixed)))
    lines += ["", *summary(report, width)]
    return "\n".join(lines)


def summary(report: ProofReport, width: int = 140) -> list[str]:
    st = report.by_id()
    corr = report.corrected_steps()
    out = ["Summary"]
    refuted = [s for s in report.steps if s.status == REFUTED and s.printed]
    out.append(
        f"  {len(report.steps)} steps: {sum(s.status == PROVED for s in report.steps)} proved, "
        f"{sum(s.status == REFUTED for s in report.steps)} refuted, "
        f"{sum(s.status not in (PROVED, REFUTED) for s in report.steps)} not refuted; "
        f"{len(refuted)} printed steps of the paper are refuted:"
    )
    for s in refuted:
        fix = corr.get(s.id)
        fixed = (
            f" -> corrected by {fix} ({st[fix].status})"
            if fix
            else " (no correction; not used downstream)"
        )
        out += _wrap(f"{s.id} {s.equation}: {s.statement}{fixed}", width, indent=4, lines=2)
        out += _wrap(f"why: {s.evidence}", width, indent=6, lines=4)
    bad = [a for a in report.assumption_checks if a.holds is not True]
    if bad:
        out.append(f"  assumptions that do not hold for the given scenarios ({len(bad)}):")
        for a in bad:
            kind = "required" if a.required else "info"
            out.append("    " + _cut(f"[{kind}] {a.scenario}: {a.assumption}", width - 4))
    unproved = [(r, c) for r, cs in report.robot_checks.items() for c in cs if c.status != PROVED]
    if unproved:
        out.append(f"  robot checks that are not proved ({len(unproved)}):")
    for robot, checks in report.robot_checks.items():
        for c in checks:
            if c.status != PROVED:
                kind = "required" if c.required else "info"
                out.append(
                    "    "
                    + _cut(f"[{kind}] robot {robot}: {c.id} {c.status}: {c.evidence}", width - 4)
                )
    conc = ", ".join(
        f"{c} -> {report.resolve(c)}" if report.resolve(c) != c else c for c in report.conclusions
    )
    fails = report.failures()
    out.append(
        f"  conclusions (after corrections): {conc}; {len(report.required_steps())} steps used"
    )
    if fails:
        out.append(f"  NOT established ({len(fails)} reasons):")
        out += ["    " + _cut(f, width - 4) for f in fails[:25]]
        if len(fails) > 25:
            out.append(f"    ... and {len(fails) - 25} more")
    else:
        out.append(
            "  established: every step the corrected conclusions use is proved"
            + (
                ", and every required robot check and assumption holds"
                if report.robot_checks
                else ""
            )
        )
    out.append(f"  ({report.seconds:.1f} s)")
    return out
