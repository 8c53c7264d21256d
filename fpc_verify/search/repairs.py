"""Smallest gain changes that certify, each re-certified with the full sound pipeline.

A proposal is built from the threshold a failing condition gives, rounded to 3 significant
digits on the safe side, then checked by :func:`fpc_verify.certify.certify` with the same
workspace constants (they depend on the robot and the box, not on the gains, so a repair costs
no new bound). Only proposals whose re-certification succeeds are returned.

Families (combined across the failing groups, so one proposal can fix (25) and (41) at once):

* (25) beta_d > kappa / f_m (paper) or (25') beta_d > kappa / (4 f_m) (single matrix):
  the largest b_j, the smallest change of k_Dj, or the smallest a_j;
* (41): a common scale c of (M_P, M_F, M_D, M_E), of (M_P, M_F, M_D) only, or of one term
  (L scaled with its M, keeping L/M);
* SAT.F / SAT.P refuted (sigma_h is not strictly increasing): sigma_s with L = 0.9 M, as (47)-(48);
* A3 (force beyond L_E on W): the smallest L_E that covers it (M_E above it).

Target: the overall verdict when Proposition 1 is applicable; otherwise (e.g. a plane contact,
Assumption 2) only section 4's (41) can be certified, and that is the target.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field, replace

from fpc_verify.certify import CERTIFIED, NOT_APPLICABLE, certify
from fpc_verify.errors import InputError

SAFETY = 1e-3  # relative step inside a threshold before rounding


def round_down(x: float, digits: int = 3) -> float:
    """x rounded down to ``digits`` significant digits (a float that prints as that decimal)."""
    if x <= 0:
        return 0.0
    e = math.floor(math.log10(x)) - digits + 1
    n = math.floor(x / 10**e)
    while float(f"{n}e{e}") > x:  # the division may round up
        n -= 1
    return float(f"{n}e{e}")


def round_up(x: float, digits: int = 3) -> float:
    """x rounded up to ``digits`` significant digits."""
    e = math.floor(math.log10(x)) - digits + 1
    n = math.ceil(x / 10**e)
    while float(f"{n}e{e}") < x:
        n += 1
    return float(f"{n}e{e}")


def _fmt(v: list[float]) -> str:
    return "[" + ",".join(f"{x:.6g}" for x in v) + "]"


@dataclass(frozen=True)
class Repair:
    """A proposed change, its ``--set`` overrides, and the re-certified verdicts."""

    title: str
    changes: dict[str, list[float] | dict]
    overrides: list[str]
    target: str
    verdict: str
    prop1: str
    sec4: str
    size: float
    #: end-to-end repairs (:mod:`.repairs_e2e`): the re-certification's evidence and numbers,
    #: and the changed box as a ``--workspace`` string (the overrides already set it)
    evidence: tuple[str, ...] = ()
    numbers: dict = field(default_factory=dict)
    workspace: str | None = None

    def to_dict(self) -> dict:
        d = dict(self.__dict__)
        d["evidence"] = list(self.evidence)
        return d


def _sound_fm(cert) -> float | None:
    b = cert.constants.get("f_m")
    return None if b is None else b.get("lower")


def _group_25(g, cert) -> list[tuple[str, dict]]:
    fm = _sound_fm(cert)
    if fm is None or fm <= 0:
        return []
    kappa = max(g.K_D)
    beta_d = min(a / b for a, b in zip(g.A, g.B, strict=True))
    out = []
    for factor, name in ((1.0, "(25)"), (4.0, "(25')")):
        b = [
            min(bj, round_down(factor * aj * fm / kappa * (1 - SAFETY)))
            for aj, bj in zip(g.A, g.B, strict=True)
        ]
        if all(x > 0 for x in b) and b != list(g.B):
            out.append((f"largest b_j with {name}", {"B": b}))
        kd = round_down(factor * beta_d * fm * (1 - SAFETY))
        if kd > 0 and kd < kappa:
            out.append((f"largest k_Dj with {name}", {"K_D": [min(k, kd) for k in g.K_D]}))
        a = [
            max(aj, round_up(bj * kappa / (factor * fm) * (1 + SAFETY)))
            for aj, bj in zip(g.A, g.B, strict=True)
        ]
        if a != list(g.A):
            out.append((f"smallest a_j with {name}", {"A": a}))
    return out


def _scaled(g, terms: str, c: float) -> dict:
    """M scaled by c (rounded down); L = M_new (L/M), keeping each saturation's shape."""
    ch = {}
    for t in terms:
        M = getattr(g, f"M_{t}")
        newM = [round_down(c * x, 4) for x in M]
        ch[f"M_{t}"] = newM
        L = getattr(g, f"L_{t}")
        if L is not None:
            ch[f"L_{t}"] = [
                float(f"{m_ * (l_ / x):.12g}") for m_, l_, x in zip(newM, L, M, strict=True)
            ]
    return ch


def _largest_scale(fixed: list[float], scaled: list[float], u_M: float) -> float | None:
    """Largest c in (0, 1) with sqrt(sum (c s_j + f_j)^2) < u_M, or None."""
    a = sum(s * s for s in scaled)
    b = 2 * sum(s * f for s, f in zip(scaled, fixed, strict=True))
    c0 = sum(f * f for f in fixed) - u_M * u_M
    if c0 >= 0 or a == 0:
        return None
    c = (-b + math.sqrt(b * b - 4 * a * c0)) / (2 * a)
    return c if 0 < c < 1 else None


def _group_41(g, cert) -> list[tuple[str, dict]]:
    u = (cert.quantities.get("u_M") or {}).get("lower")
    if u is None or u <= 0:
        return []
    m = len(g.M_P)
    out = []
    for terms, what in (
        ("PFDE", "common scale of M_P, M_F, M_D, M_E"),
        ("PFD", "common scale of M_P, M_F, M_D (M_E kept)"),
        ("P", "scale of M_P only"),
        ("F", "scale of M_F only"),
        ("D", "scale of M_D only"),
        ("E", "scale of M_E only"),
    ):
        scaled = [sum(getattr(g, f"M_{t}")[j] for t in terms) for j in range(m)]
        fixed = [sum(getattr(g, f"M_{t}")[j] for t in "PFDE" if t not in terms) for j in range(m)]
        c = _largest_scale(fixed, scaled, u)
        if c is not None:
            c = round_down(c * (1 - SAFETY))
            out.append((f"{what}: c = {c:g} for (41)", _scaled(g, terms, c)))
    return out


def _group_sat(g, cert) -> list[tuple[str, dict]]:
    ch = {}
    for t in "FP":
        c = cert.condition(f"SAT.{t}")
        if c is not None and c.status == "refuted" and g.saturation[t] == "sigma_h":
            ch[f"L_{t}"] = [round_down(0.9 * x, 4) for x in getattr(g, f"M_{t}")]
            ch.setdefault("saturation", dict(g.saturation))[t] = "sigma_s"
    return [("sigma_s (45)-(46) with L = 0.9 M for the SI-GSF terms", ch)] if ch else []


def _group_a3(g, cert) -> list[tuple[str, dict]]:
    fr = cert.force_range
    if fr is None:
        return []
    need = [round_up(u * (1 + SAFETY)) for u in fr["upper"]]
    L = list(g.L_E) if g.L_E is not None else list(g.M_E)
    if all(n <= x for n, x in zip(need, L, strict=True)):
        return []
    newL = [max(x, n) for x, n in zip(L, need, strict=True)]
    ch = {"M_E": [max(m_, round_up(x / 0.95)) for m_, x in zip(g.M_E, newL, strict=True)]}
    if g.L_E is not None:
        ch["L_E"] = newL
    return [("smallest L_E covering the force on W (A3)", ch)]


def _apply(gains, ch: dict):
    kw = {}
    for k, v in ch.items():
        kw[k] = dict(v) if k == "saturation" else tuple(v)
    return replace(gains, **kw)


def _size(gains, ch: dict) -> float:
    tot = 0.0
    for k, v in ch.items():
        if k == "saturation":
            tot += 0.5
            continue
        old = getattr(gains, k) or v
        tot += sum(abs(a - b) / max(abs(b), 1e-12) for a, b in zip(v, old, strict=True))
    return tot


def _overrides(ch: dict) -> list[str]:
    out = []
    for k, v in ch.items():
        if k == "saturation":
            body = ", ".join(f'{t} = "{s}"' for t, s in v.items())
            out.append(f"gains.saturation={{ {body} }}")
        else:
            out.append(f"gains.{k}={_fmt(v)}")
    return out


def propose(
    scenario,
    cert,
    bounds,
    image=None,
    force_range=None,
    limit: int = 8,
    end_to_end: bool = True,
    time_budget: float = 50.0,
    cache: bool = False,
) -> list[Repair]:
    """Proposals that certify: Proposition 1 and (41) ("overall"), or (41) alone when
    Proposition 1 is not applicable; then, for a plane or a spring, the end-to-end repairs of
    :func:`fpc_verify.search.repairs_e2e.propose_end_to_end` (target ``"end-to-end 1''"`` or
    ``"end-to-end 1'"``), each re-certified end-to-end, within ``time_budget`` seconds.
    ``cache``: the end-to-end repairs may take the constants on their boxes from the disk cache
    (re-checked by the kernel, :mod:`fpc_verify.cache`)."""
    if cert.verdict == CERTIFIED:
        return []
    out = _propose_prop1(scenario, cert, bounds, image, force_range, limit)
    if end_to_end:
        from fpc_verify.search.repairs_e2e import propose_end_to_end

        out += propose_end_to_end(scenario, cert, bounds, time_budget=time_budget, cache=cache)
    return out


def _propose_prop1(scenario, cert, bounds, image, force_range, limit: int) -> list[Repair]:
    g = scenario.gains
    target = "(41)" if cert.prop1 == NOT_APPLICABLE else "overall"
    groups = []
    failing = {c.id for c in cert.conditions if not c.holds}
    if target == "overall":
        if failing & {"(25)", "(18)"} and failing & {"(25')", "(18')"}:
            groups.append(_group_25(g, cert))
        if failing & {"SAT.F", "SAT.P"}:
            groups.append(_group_sat(g, cert))
        if "A3" in failing:
            groups.append(_group_a3(g, cert))
    if "(41)" in failing:
        groups.append(_group_41(g, cert))
    groups = [gr for gr in groups if gr]
    if not groups:
        return []
    out = []
    for combo in itertools.product(*groups):
        ch, titles = {}, []
        for title, part in combo:
            ch.update(part)
            titles.append(title)
        trial = replace(scenario, gains=_apply(g, ch))
        try:
            rc = certify(trial, bounds, image=image, force_range=force_range, sound=cert.sound)
        except (InputError, RuntimeError):  # e.g. rounding made L >= M: not a valid proposal
            continue
        ok = rc.verdict == CERTIFIED if target == "overall" else rc.sec4 == CERTIFIED
        if ok:
            out.append(
                Repair(
                    " + ".join(titles),
                    ch,
                    _overrides(ch),
                    target,
                    rc.verdict,
                    rc.prop1,
                    rc.sec4,
                    _size(g, ch),
                )
            )
    out.sort(key=lambda r: r.size)
    return out[:limit]
