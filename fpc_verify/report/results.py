"""Views of the certificate (issue 5) and of the proof check (issue 4) for a report.

Each takes the result object or its ``to_dict()`` (the public contracts), or an
:class:`Unavailable` when the result could not be computed, and returns plain data.
"""

from __future__ import annotations

import math
import re
import shlex
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED

VERDICT_CLASS = {"certified": "ok", "not certified": "bad", "not applicable": "bad"}
ROBOT_CHECK_SHOWN = ("id", "robot", "statement", "status", "evidence", "required", "seconds")
CONSTANT_INFO = {
    "detJ_min": ("min |det J| on W", "(3) exists"),
    "mu_m": ("lambda_min(H_x)", "Property 4"),
    "mu_M": ("lambda_max(H_x)", "Property 4"),
    "k_c": ("||C_x(q,v) v|| / ||v||^2", "Property 5"),
    "k_c34": ("||C_x(q,v)||_2 / ||v||", "used in (34), corrected (26)"),
    "f_m": ("lambda_min(F_x)", "Property 6"),
    "f_M": ("lambda_max(F_x)", "Property 6"),
}
EPS_INFO = {
    "eps_1": "(19)",
    "eps_2": "(20)",
    "eps_3": "(21)",
    "eps_4": "(22)",
    "eps_M": "(18) = min",
    "eps_M_sdp": "single matrix (SDP, verified)",
}
QUANTITY_INFO = {
    "beta_F": "(23)",
    "beta_P": "(24)",
    "beta_d": "(25)",
    "kappa": "(8)",
    "B_FP": "(26)",
    "beta_M": "(26), with k_c34",
    "u_M": "(41)",
    "lhs_41": "left side of (41)",
}


@dataclass(frozen=True)
class Unavailable:
    """A result that could not be produced: why, and how to get it."""

    what: str
    reason: str

    def to_dict(self) -> dict:
        return {"available": False, "error": f"{self.what} unavailable: {self.reason}"}


def as_dict(result: Any) -> Any:
    return result.to_dict() if hasattr(result, "to_dict") else result


def compact(v: Any, limit: int = 240) -> str:
    """A short one-line text of a witness (dict / list / number) for a table cell."""
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, dict):
        text = "; ".join(f"{k}: {compact(x, 80)}" for k, x in v.items())
    elif isinstance(v, list | tuple):
        if len(v) > 6 and all(isinstance(x, int | float) for x in v):
            text = "[" + ", ".join(compact(x) for x in v[:6]) + f", ... ({len(v)} values)]"
        else:
            text = "[" + ", ".join(compact(x, 60) for x in v) + "]"
    else:
        text = str(v)
    return text if len(text) <= limit else text[: limit - 3] + "..."


# ----------------------------------------------------------------------------- proofs


def _count(items: Sequence[dict], key: str = "status") -> dict[str, int]:
    out = {PROVED: 0, "cited": 0, REFUTED: 0, NOT_REFUTED: 0, "error": 0}
    for it in items:
        s = it.get(key)
        out[s] = out.get(s, 0) + 1
    return out


def proofs_view(proofs: Any) -> dict:
    """Every step (refuted ones with the step that corrects them), assumption and robot checks."""
    d = as_dict(proofs)
    if d is None or d.get("available") is False:
        return {"available": False, "error": (d or {}).get("error", "not run")}
    steps = [dict(s) for s in d.get("steps", [])]
    by_corrected = {s["corrects"]: s for s in steps if s.get("corrects")}
    for s in steps:
        s["assumptions"] = list(s.get("assumptions") or [])
        fix = by_corrected.get(s["id"])
        s["corrected_by"] = (
            None
            if fix is None
            else {
                "id": fix["id"],
                "equation": fix.get("equation", ""),
                "claim": fix.get("claim", ""),
                "status": fix.get("status"),
            }
        )
    checks = [dict(a) for a in d.get("assumption_checks", [])]
    for a in checks:
        a["verdict"] = {True: "holds", False: "fails", None: "undecided"}[a.get("holds")]
    robot = []
    groups = d.get("robot_checks") or {}
    if isinstance(groups, list):  # a flat list: the checks say where themselves
        groups = {"": groups}
    for where, items in groups.items():
        for c in items:
            c = dict(c)
            more = {
                k: v for k, v in c.items() if k not in ROBOT_CHECK_SHOWN and v not in ("", None)
            }
            robot.append(
                {
                    "where": where or c.get("robot", ""),
                    "id": c.get("id", ""),
                    "statement": c.get("statement", ""),
                    "status": c.get("status", ""),
                    "evidence": c.get("evidence", ""),
                    "required": c.get("required", True),
                    "more": compact(more) if more else "",
                }
            )
    refuted = [s for s in steps if s["status"] == REFUTED]
    return {
        "available": True,
        "steps": steps,
        "counts": _count(steps),
        "refuted": [
            {
                "id": s["id"],
                "equation": s.get("equation", ""),
                "corrected_by": s["corrected_by"],
                "evidence": compact(s.get("evidence", ""), 180),  # the full text: steps table
            }
            for s in refuted
        ],
        "uncorrected": [s["id"] for s in refuted if s["corrected_by"] is None],
        "assumption_checks": checks,
        "assumption_counts": {
            k: sum(1 for a in checks if a["verdict"] == k) for k in ("holds", "fails", "undecided")
        },
        "robot_checks": robot,
        "conclusions": [
            {"id": k, **v} for k, v in (d.get("conclusions") or {}).items()
        ],  # per conclusion: steps used, machine-proved, cited (issue 10.1)
        "cited_theorems": list((d.get("tally") or {}).get("cites") or []),
    }


# ----------------------------------------------------------------------------- certificate


def _sound_end(c: dict) -> float | None:
    side = c.get("side")
    if side == "lower":
        return c.get("lower")
    if side == "upper":
        return c.get("upper")
    return None


def certificate_view(cert: Any) -> dict:
    d = as_dict(cert)
    if d is None or d.get("available") is False:
        return {"available": False, "error": (d or {}).get("error", "not run")}
    consts = []
    for name, c in (d.get("constants") or {}).items():
        what, where = CONSTANT_INFO.get(name, _bound_info(name))
        consts.append(
            {
                "name": name,
                "what": what,
                "where": where,
                "side": c.get("side"),
                "sampled": c.get("sampled"),
                "lower": c.get("lower"),
                "upper": c.get("upper"),
                # a bound is sound only when proved; otherwise it is not shown as one
                "sound": _sound_end(c) if c.get("status") == PROVED else None,
                "relation": {"lower": ">=", "upper": "<="}.get(c.get("side"), ""),
                "status": c.get("status"),
                "method": c.get("method") or "",
                "worst_q_deg": _degrees(c.get("worst_q")),
                # the full witness (boxes, trees) is for `fpc-verify recheck`, not for reading
                "witness": compact(c.get("witness"), 160) if not c.get("method") else "",
            }
        )
    attained = d.get("attained") or {}
    eps_d = d.get("eps") or {}
    eps = []
    for k, v in eps_d.items():
        v = v or {}
        eps.append(
            {
                "name": k,
                "where": EPS_INFO.get(k, ""),
                "lower": v.get("lower"),
                "upper": v.get("upper"),
                "attained": attained.get(k),
                "alpha": v.get("alpha"),
            }
        )
    quantities = [
        {
            "name": k,
            "where": QUANTITY_INFO.get(k, ""),
            "lower": (v or {}).get("lower"),
            "upper": (v or {}).get("upper"),
            "attained": attained.get(k),
        }
        for k, v in (d.get("quantities") or {}).items()
        if k not in eps_d  # the eps rows come once, from "eps"
    ]
    conds = [{**c, "margin_upper": c.get("margin_upper")} for c in d.get("conditions", [])]
    verdict = d.get("verdict", "")
    return {
        "available": True,
        "verdict": verdict,
        "verdict_class": VERDICT_CLASS.get(verdict, "warn"),
        "proposition_1": d.get("proposition_1"),
        "section_4": d.get("section_4"),
        "sound": d.get("sound", True),
        "reasons": list(d.get("reasons", [])),
        "statement": list(d.get("statement", [])),
        "workspace": [
            {"joint": j, "lo_deg": math.degrees(b[0]), "hi_deg": math.degrees(b[1])}
            for j, b in (d.get("workspace") or {}).items()
        ],
        "environment": d.get("environment"),
        "constants": consts,
        "quantities": quantities,
        "eps": eps,
        "kappa_min": d.get("kappa_min"),
        "conditions": conds,
        "not_evaluated": list(d.get("not_evaluated", [])),
        "corrections": list(d.get("corrections", [])),
        "repairs": [
            {
                "title": r.get("title", ""),
                "overrides": list(r.get("overrides", [])),
                "target": r.get("target", ""),
                "verdict": r.get("verdict", ""),
                "proposition_1": r.get("prop1"),
                "section_4": r.get("sec4"),
                "command": shlex.join(
                    ["certify-gains", str(d.get("source", "SCENARIO"))]
                    + [w for o in r.get("overrides", []) for w in ("--set", o)]
                ),
            }
            for r in d.get("repairs", [])
        ],
        "statements": statements_view(d.get("statements")),
        "equilibrium": _equilibrium_text(d.get("equilibrium")),
        "sdp": None
        if not d.get("sdp")
        else {"status": d["sdp"].get("status"), "evidence": d["sdp"].get("evidence", "")},
    }


#: The statements a certificate may hold, in the order a report shows them.
STATEMENT_ORDER = ("1", "1'", "1''", "local")


def _number_text(v) -> str | None:
    """A key number: a float, or an enclosure [lo, hi]; None for anything else."""
    from fpc_verify.report.templating import num

    if isinstance(v, bool):
        return None
    if isinstance(v, int | float):
        return num(float(v))
    if (
        isinstance(v, list | tuple)
        and len(v) == 2
        and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v)
    ):
        lo, hi = num(float(v[0])), num(float(v[1]))
        return lo if lo == hi else f"[{lo}, {hi}]"
    return None


def _texts(v: Any) -> list[str]:
    return [x for x in v if isinstance(x, str)] if isinstance(v, list) else []


_ENTRY = re.compile(r"^(\w+)\[(\d+),(\d+)\]$")


def _collapse_matrices(shown: list[tuple[str, str | None]]) -> list[tuple[str, str | None]]:
    """Matrix entries (``M[1,2]``, ``P[3,3]``: the local statement's Jacobian and Lyapunov
    matrix) as one row per matrix: they are evidence kept in the certificate, not key numbers
    (36 + 21 rows made the local entry fill two pages of a summary)."""
    out: list[tuple[str, str | None]] = []
    sizes: dict[str, list[int]] = {}
    for k, v in shown:
        m = _ENTRY.match(k)
        if m is None:
            out.append((k, v))
            continue
        if m.group(1) not in sizes:
            sizes[m.group(1)] = [0, 0]
            out.append((m.group(1), None))  # placeholder, filled below
        size = sizes[m.group(1)]
        size[0], size[1] = max(size[0], int(m.group(2))), max(size[1], int(m.group(3)))
    return [
        (k, f"{sizes[k][0]} x {sizes[k][1]} matrix (entries in the certificate)")
        if v is None and k in sizes
        else (k, v)
        for k, v in out
    ]


def statements_view(statements: Any) -> list[dict]:
    """The certificate's ``statements`` (Proposition 1, 1', 1'', the local verdict) as table
    rows: id, title, verdict, status, the statement, key numbers and reasons.

    Entries come from the certificate file, so each field is read defensively: a missing or
    malformed one is shown as absent, never invented.
    """
    if not isinstance(statements, list):
        return []
    rows = []
    for st in statements:
        if not isinstance(st, dict):
            continue
        numbers = st.get("numbers") if isinstance(st.get("numbers"), dict) else {}
        shown = _collapse_matrices([(str(k), _number_text(v)) for k, v in numbers.items()])
        verdict = str(st.get("verdict", ""))
        rows.append(
            {
                "id": str(st.get("id", "")),
                "title": str(st.get("title", "")),
                "verdict": verdict,
                "verdict_class": VERDICT_CLASS.get(verdict, "warn"),
                "status": str(st.get("status", "")),
                "statement": str(st.get("statement", "")),
                "numbers": [{"name": k, "value": v} for k, v in shown if v is not None],
                "reasons": _texts(st.get("reasons")),
                "assumptions": _texts(st.get("assumptions")),
            }
        )
    rank = {k: i for i, k in enumerate(STATEMENT_ORDER)}
    return sorted(rows, key=lambda r: rank.get(r["id"], len(rank)))


def _degrees(q) -> list[float] | None:
    if not isinstance(q, list | tuple) or not all(isinstance(v, int | float) for v in q):
        return None
    return [round(math.degrees(v), 4) for v in q]


def _bound_info(name: str) -> tuple[str, str]:
    if name.startswith("B_g"):
        return f"max |g_{name[3:]}(q)|", "Property 2"
    if name.startswith("B_J"):
        return f"max ||J_{name[3:]}^T(q)||", "Property 3"
    return name, ""


def _equilibrium_text(eq: dict | None) -> str | None:
    if not eq:
        return None
    return f"{eq.get('status', '')}: {eq.get('evidence', '')}"
