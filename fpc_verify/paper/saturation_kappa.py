"""Inequality (8) for ``s_D(K_D theta)`` and the smallest kappa.

Componentwise (take ``theta = t e_j``, and sum for the converse), (8) says for every ``j, t``::

    sigma_j(k_j t)^2 <= kappa t sigma_j(k_j t) <= kappa^2 t^2.

When ``t sigma_j(k_j t) >= 0`` (item (a)) both inequalities are the same one,
``|sigma_j(k_j t)| <= kappa |t|``; if ``t sigma_j(k_j t) < 0`` for some ``t``, or
``sigma_j(0) != 0``, the left one fails for every kappa. So (8) holds exactly when
``kappa >= kappa_min = max_j k_j sup_{u != 0} sigma_j(u)/u``. For sigma_h (44) and sigma_s
(45)-(46) that supremum is 1 (``|sigma(u)| <= |u|``, equality on the linear range), so
``kappa_min = max_j k_Dj``: the paper's choice in section 5 is the smallest one that works.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED, Claim
from fpc_verify.model.saturation import GSF, X, exact_number, make_saturation
from fpc_verify.paper.saturation_facts import ball, rat


def _exact_list(values: Sequence, name: str, source: str) -> list[sp.Expr]:
    return [exact_number(v, source, f"{name}[{i}]") for i, v in enumerate(values)]


def _verdict(gains, ratio_hi, ratio_exact, witnesses, kappa, why: str, sign_ok: bool) -> Claim:
    """``witnesses[j] = (u, sigma_j(u))`` exact or ball; ``ratio_hi[j]`` a proved sup bound."""
    m = len(gains)
    known = all(r is not None for r in ratio_hi) and sign_ok
    kmin = sp.Max(*[k * r for k, r in zip(gains, ratio_hi, strict=False)]) if known else None
    head = f"(8) <=> |sigma_j(k_j t)| <= kappa |t| for all j, t; {why}"
    if kmin is not None:
        word = "smallest kappa" if all(ratio_exact) else "kappa sufficient (bound)"
        head += f"; {word} = max_j k_Dj * sup sigma_j(u)/u = {kmin}"
    if kmin is not None and (kappa >= kmin) is sp.true:
        return Claim("eq8", PROVED, f"{head}; kappa = {kappa} >= {kmin}")
    for j, (k, (u, su)) in enumerate(zip(gains, witnesses, strict=False)):
        if u is None:
            continue
        t = u / k  # theta = t e_j: ||s_D||^2 = sigma_j(u)^2, kappa theta^T s_D = kappa t sigma_j(u)
        if isinstance(su, sp.Basic):  # exact
            lhs, mid = su**2, kappa * t * su
            bad = (lhs > mid) is sp.true
        else:  # ball enclosures: certainly greater
            lhs, mid = su * su, ball(kappa) * ball(t) * su
            bad = lhs > mid
        if bad:
            theta = ", ".join(str(t) if i == j else "0" for i in range(m))
            ev = f"{head}; kappa = {kappa}: theta = ({theta}) gives ||s_D||^2 = {lhs}"
            ev += f" > kappa theta^T s_D = {mid}"
            return Claim("eq8", REFUTED, ev)
    return Claim("eq8", NOT_REFUTED, f"{head}; kappa = {kappa} neither proved nor refuted")


def check_kappa(
    kind_list: Sequence[str],
    K_D: Sequence,
    M_D: Sequence,
    kappa: object,
    L_D: Sequence | None = None,
    *,
    source: str = "saturation",
) -> Claim:
    """Verdict on (8) for ``s_D(K_D theta)`` with ``sigma_Dj = kind_list[j]`` bounded by ``M_D[j]``.

    ``kind_list`` entries are ``"sigma_h"`` or ``"sigma_s"`` (then ``L_D[j]`` is needed). The
    evidence states the smallest kappa, ``max_j k_Dj`` (exact).
    """
    m = len(kind_list)
    if len(K_D) != m or len(M_D) != m or (L_D is not None and len(L_D) != m):
        raise InputError(source, "K_D", f"need {m} gains, bounds (and L) for {m} saturations")
    gains = _exact_list(K_D, "K_D", source)
    if any(not k.is_positive for k in gains):
        raise InputError(source, "K_D", "gains must be > 0")
    kap = exact_number(kappa, source, "kappa")
    sats = [
        make_saturation(kind, M, None if L_D is None else L_D[j], source=source, field=f"s_D[{j}].")
        for j, (kind, M) in enumerate(zip(kind_list, M_D, strict=False))
    ]
    # |sigma(u)| <= |u| with equality on the linear range |u| <= L (both built-ins are odd)
    wit = [(s.L / 2, s.L / 2) for s in sats]
    why = "sigma_h, sigma_s: |sigma(u)| <= |u|, equality for |u| <= L, u sigma(u) >= 0"
    return _verdict(gains, [sp.Integer(1)] * m, [True] * m, wit, kap, why, True)


def kappa_claim(facts, K_D: Sequence, kappa: object | None) -> Claim:
    """(8) for ``s_D`` whose every component is the analysed function (``facts.gsf``)."""
    gains = _exact_list(K_D, "K_D", "command line")
    if any(not k.is_positive for k in gains):
        raise InputError("command line", "--kd", "gains must be > 0")
    kap = sp.Max(*gains) if kappa is None else exact_number(kappa, "command line", "--kappa")
    f, g = facts, facts.gsf
    s0 = g.sympy(sp.Integer(0))
    if s0.is_number and s0 != 0:
        ev = f"sigma(0) = {s0} != 0: at theta = 0, ||s_D(0)||^2 = {len(gains) * s0**2} > 0"
        ev += " = kappa theta^T s_D"
        return Claim("eq8", REFUTED, ev)
    if f["a"].refuted:
        return Claim(
            "eq8",
            REFUTED,
            f"t sigma(k t) < 0 somewhere, so the left inequality fails: {f['a'].evidence}",
        )
    hi, exact, why = None, False, "sup sigma(u)/u not established"
    if f.ok("lipschitz", "a") and f.sigma_prime_M is not None:
        hi, why = (
            f.sigma_prime_M,
            f"sigma(0) = 0, (a), Lipschitz give sigma(u)/u <= sigma'_M = {f.sigma_prime_M}",
        )
        exact = f.sigma_prime_exact and _ratio_reaches(g, hi)
    best, best_u = None, None
    for q in sorted({rat(v) for v in f.xs if 0 < abs(v) < 1e4}, key=abs)[:200]:
        v = f.val(q)
        if v is not None and (best is None or (v / ball(q)).lower() > best.lower()):
            best, best_u = v / ball(q), (q, v)
    m = len(gains)
    return _verdict(
        gains, [hi] * m, [exact] * m, [best_u or (None, None)] * m, kap, why, hi is not None
    )


def _ratio_reaches(g: GSF, hi: sp.Expr) -> bool:
    """Does sigma(u)/u reach (or tend to, as u -> 0) the bound ``hi``? Then sup = hi exactly."""
    for k in range(1, 6):
        u = sp.Rational(1, 2**k)
        if sp.simplify(g.sympy(u) / u - hi) == 0:
            return True
    try:
        pcs = g.pieces
        right = next(p for p in pcs if p.lo <= 0 < p.hi)
        return sp.simplify(sp.limit(right.expr / X, X, 0, "+") - hi) == 0
    except Exception:  # no limit known: not exact
        return False
