"""``fpc-verify check-saturation SPEC``: is a function a GSF, and which items of Definition 1 hold?

SPEC is a built-in with parameters, ``sigma_h:M=3.5`` (44) or ``sigma_s:L=2.25,M=2.5``
(45)-(46), or an expression in ``x`` (which may use ``M`` and ``L``) with ``--M`` and optionally
``--L``. For a built-in, ``--M``/``--L`` fill in a missing parameter; otherwise they are the bound
and the linear range to check. Exit 0 when the function is proved a GSF (an L-GSF when ``--L``
is given), 1 otherwise (refuted, or only sampled), 2 on bad input.
"""

from __future__ import annotations

import argparse
import re
import textwrap
from dataclasses import replace

from fpc_verify.cli._json import dumps
from fpc_verify.errors import InputError
from fpc_verify.limits import clip
from fpc_verify.model.saturation import GSF, exact_number, make_saturation
from fpc_verify.model.saturation_forms import from_expression
from fpc_verify.paper.saturation_check import SaturationReport, check_saturation

NAME = "check-saturation"
HELP = "check a saturation function against Definition 1, its items 1-7 and inequality (8)"
SOURCE = "command line"
_BUILTIN = re.compile(r"^\s*(sigma_h|sigma_s)\s*(?::(.*))?$")
_PARAMS = {"sigma_h": ("M",), "sigma_s": ("L", "M")}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "spec", metavar="SPEC", help="sigma_h:M=3.5, sigma_s:L=2.25,M=2.5, or an expression in x"
    )
    parser.add_argument("--M", dest="M", help="bound M of item (b) (required for an expression)")
    parser.add_argument("--L", dest="L", help="linear range L of item (c) to check")
    parser.add_argument(
        "--kd",
        default="1",
        help="gains k_Dj of s_D(K_D theta) for (8), comma separated (default 1)",
    )
    parser.add_argument(
        "--kappa", help="kappa of (8) to check (default: max k_Dj, the paper's choice)"
    )
    parser.add_argument("--json", action="store_true", help="print the verdicts as JSON")


def parse_spec(spec: str, M: str | None, L: str | None) -> GSF:
    """The function SPEC names; ``M``/``L`` (command-line text) as described in the module doc."""
    m = _BUILTIN.match(spec)
    named = re.match(r"^\s*([A-Za-z_]\w*)\s*:", spec)
    if m is None and named:
        raise InputError(
            SOURCE, "SPEC", f"unknown built-in {clip(named.group(1), 40)!r}; use sigma_h or sigma_s"
        )
    if m is None:
        if M is None:
            raise InputError(SOURCE, "--M", "an expression needs --M (its bound)")
        return from_expression(spec, M, L, source=SOURCE, field="SPEC")
    kind, text = m.group(1), (m.group(2) or "").strip()
    params: dict[str, object] = {}
    for part in filter(None, (p.strip() for p in text.split(","))):
        key, eq, value = part.partition("=")
        key = key.strip()
        if not eq or key not in _PARAMS[kind]:
            raise InputError(
                SOURCE, "SPEC", f"{kind} takes {', '.join(_PARAMS[kind])}=value, got {clip(part)!r}"
            )
        if key in params:
            raise InputError(SOURCE, "SPEC", f"parameter {key} given twice")
        params[key] = exact_number(value.strip(), SOURCE, f"SPEC.{key}")
    if "M" not in params and M is not None:
        params["M"] = exact_number(M, SOURCE, "--M")
    if kind == "sigma_s" and "L" not in params and L is not None:
        params["L"] = exact_number(L, SOURCE, "--L")
    for key in _PARAMS[kind]:
        if key not in params:
            raise InputError(
                SOURCE,
                "SPEC",
                f"{kind} needs {key} (e.g. {kind}:{'L=2.25,' if kind == 'sigma_s' else ''}M=2.5)",
            )
    gsf = make_saturation(kind, params["M"], params.get("L"), source=SOURCE, field="SPEC.")
    if M is not None:  # a bound to check that differs from the function's own parameter
        gsf = replace(gsf, M=exact_number(M, SOURCE, "--M"))
    return gsf


def _gains(text: str) -> list:
    parts = [p.strip() for p in text.split(",")]
    if not all(parts):
        raise InputError(SOURCE, "--kd", f"expected comma-separated gains, got {clip(text)!r}")
    return [exact_number(p, SOURCE, f"--kd[{i}]") for i, p in enumerate(parts)]


def run(args) -> int:
    gsf = parse_spec(args.spec, args.M, args.L)
    L = None if args.L is None else exact_number(args.L, SOURCE, "--L")
    gains = _gains(args.kd)
    if any(not g.is_positive for g in gains):
        raise InputError(SOURCE, "--kd", "gains must be > 0")
    kappa = None if args.kappa is None else exact_number(args.kappa, SOURCE, "--kappa")
    report = check_saturation(gsf, L=L, K_D=gains, kappa=kappa)
    code = report.exit_code(with_L=L is not None)
    if args.json:
        print(dumps(report.to_dict() | {"exit_code": code}, indent=2))
    else:
        print(render(report, with_L=L is not None))
    return code


def _word(status: str) -> str:
    words = {"proved": "proved", "refuted": "REFUTED", "not refuted": "not refuted (sampled)"}
    return words.get(status, status.upper() if status == "error" else status)


def _verdict(report: SaturationReport, with_L: bool) -> str:
    what = f"an L-GSF for L = {report.claimed_L}" if with_L else "a GSF"
    status = report.item("lgsf" if with_L else "gsf").status
    if status == "proved":
        return f"is {what} (proved; exit 0)"
    if status == "refuted":
        return f"is NOT {what} (refuted; exit 1)"
    return f"is not proved to be {what}: only sampled (exit 1)"


def render(report: SaturationReport, with_L: bool = False) -> str:
    """The human table: one row per statement, its evidence wrapped below it."""
    g = report.gsf
    gsf, lgsf, si = (report.item(k).status for k in ("gsf", "lgsf", "si"))
    head = [
        f"function: {g.name}   (M = {g.M}"
        + (f", L = {report.claimed_L})" if report.claimed_L is not None else ")"),
        f"  GSF: {_word(gsf)};  L-GSF: {_word(lgsf)};  strictly increasing: {_word(si)};  "
        f"sigma'_M = {g.sigma_prime_M if g.sigma_prime_M is not None else 'not established'};  "
        f"largest linear range L_max = {report.L_max if report.L_max is not None else 'unknown'}",
        f"  verdict: {_verdict(report, with_L)}",
        "",
        f"{'item':<19}{'this function':<24}{'Def.1 implies it':<18}statement",
    ]
    rows = []
    for it in report.items:
        imp = it.implied
        implied = "-" if imp is None else "NO (refuted)" if imp.refuted else f"yes ({imp.status})"
        status = _word(it.status) + ("" if it.applies is not False else ", vacuous")
        rows.append(f"{it.id:<19}{status:<24}{implied:<18}{it.statement}")
        rows.append(
            textwrap.fill(
                it.evidence, width=110, initial_indent="    why: ", subsequent_indent="         "
            )
        )
        if it.cites:  # a hand argument applied to this function's proved claims
            rows.append(f"    cites: {it.cites} (uses {', '.join(it.uses) or 'nothing'})")
        if it.implied is not None and not it.implied.proved:
            rows.append(
                textwrap.fill(
                    it.implied.evidence,
                    width=110,
                    initial_indent="    Def.1: ",
                    subsequent_indent="           ",
                )
            )
    cited = sorted({c.cites for it in report.items for c in (it, it.implied) if c and c.cites})
    count = {w: sum(it.status == w for it in report.items) for w in ("proved", "cited")}
    tail = ["", f"items of this function: {count['proved']} machine-proved, {count['cited']} cited"]
    tail += (
        ["cited theorems (by these items and by Def.1):", *(f"  - {c}" for c in cited)]
        if cited
        else []
    )
    return "\n".join(head + rows + tail)
