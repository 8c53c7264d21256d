"""Why an end-to-end statement (1', 1'') does not certify: the reasons its entry lists.

Imported by :func:`fpc_verify.paper.statements.end_to_end_entry` only when the statement fails,
so a recheck of a certified statement does not load it.
"""

from __future__ import annotations

from fpc_verify.kernel.status import NOT_REFUTED, PROVED
from fpc_verify.paper.statements import NOT_CERTIFIED, SEARCH_PREFIX, _deg


def failed(sid: str, r, pre: list[str]) -> tuple:
    """(text, verdict, status, reasons, evidence) of an end-to-end entry that does not certify."""
    text = f"Proposition {sid} does NOT certify these gains end to end from q(0)"
    return text, NOT_CERTIFIED, NOT_REFUTED, pre + failure_reasons(r), list(r.evidence)


def failure_reasons(r) -> list[str]:
    """The reasons of a failed :class:`fpc_verify.paper.end_to_end.EndToEnd` result ``r``."""
    level_fails = r.checks.get("V(0) < l*(W)", PROVED) != PROVED and r.level is not None
    reasons = [e for k, e in _failed(r) if not (level_fails and k.startswith("V(0)"))]
    if level_fails:
        reasons += _level_reasons(r)
    return reasons


_CHECK_OF = {"(41)": "(41)", "det J": "det J != 0 on W", "q*": "q* in W", "V(0)": "V(0) < l*(W)"}


def _failed(r) -> list[tuple[str, str]]:
    """(check, evidence) of every check that is not proved."""
    out = []
    for k, st in r.checks.items():
        if st == PROVED:
            continue
        ev = next((e for e in r.evidence if any(e.startswith(p) for p in _prefixes(k))), k)
        out.append((k, f"{k} {st}: {ev}"))
    return out


def _prefixes(check: str) -> tuple[str, ...]:
    return tuple(p for p, c in _CHECK_OF.items() if check.startswith(c)) or (check,)


def _level_reasons(r) -> list[str]:
    """Why the level-set argument fails: where l* is attained, and the obstructions found."""
    lv = r.level
    where = ", ".join(_deg(v) for v in lv["where_rad"])
    out = [
        f"the sublevel set {{V < V(0)}} reaches the boundary of W: V(0) <= {r.V0_upper:.6g} but "
        f"l*(W) <= {lv['upper']:.6g} (>= {lv['lower']:.6g}), attained near q = ({where}) deg on "
        f"the face {lv['face']}"
    ]
    obs = r.obstructions
    out.append(
        f"{SEARCH_PREFIX} search (untrusted, critical points of U(z(q)) in W other than q*): "
        + (
            f"{len(obs)} found with storage below V(0)"
            if obs
            else "none found below V(0): the box W, not another equilibrium, limits the argument"
        )
    )
    for o in obs:
        q = ", ".join(_deg(v) for v in o["q_rad"])
        s = o["storage"]
        out.append(
            f"{SEARCH_PREFIX}: {o['kind']} equilibrium at q = ({q}) deg, det J = {o['det_J']:.3g}, "
            f"U - U* in [{s['lower']:.6g}, {s['upper']:.6g}] < V(0): it lies in the sublevel "
            "set, so no level below V(0) isolates q*"
        )
    return out
