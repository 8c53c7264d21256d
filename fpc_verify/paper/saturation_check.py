"""Checker for Definition 1 of the paper, its items 1-7, and inequality (8).

For one candidate function, :func:`check_saturation` gives a verdict per statement
(:data:`~fpc_verify.kernel.status.PROVED` when computed: exact algebra, sympy, or ball
arithmetic; :data:`~fpc_verify.kernel.status.CITED` when the verdict is one of the hand arguments
below applied to the function's own proved claims, named in ``cites`` and ``uses``;
:data:`~fpc_verify.kernel.status.REFUTED` with the counterexample; or
:data:`~fpc_verify.kernel.status.NOT_REFUTED` with the sample count) and, separately, whether
Definition 1 *implies* the statement for every GSF (:data:`DEFINITION`, robot- and
function-independent): item 1 is refuted by the counterexample computed here; items 2-7 and (8)
are hand proofs written out in the evidence, so they are ``cited`` (``cites``: the standard
results they apply; ``uses``: the clauses of Definition 1 they rest on, which are the hypotheses
of "every GSF"), not ``proved``. A certificate does not use this module: it checks its own
saturations with :mod:`fpc_verify.kernel.gsf`.

How the items are read (decided here; the paper leaves it open):

* Each item is checked as printed, for the given function, with only its explicit premise
  (item 6: strictly increasing; item 7: identity on ``[-L, L]``); the paper's blanket "any GSF
  satisfies" is not a premise, so a non-GSF such as ``x`` still gets verdicts that say which items
  fail for it. A conditional item whose premise is false is ``proved`` (vacuously) with
  ``applies = False``, and the evidence says whether its conclusion holds anyway.
* Items 3-5 for one ``k > 0`` are the same statement for ``k = 1`` at ``s = k*x`` (substitute
  ``u = k r``; item 3 multiplied by ``k``), so they hold for every ``k > 0`` or for none. The
  paper's "there is a constant k > 0" is weaker than what the proof of Proposition 1 uses
  (``k = k_Fj``, ``k_Pj``): every ``k > 0``, which is what is checked.
* Item 1 does NOT follow from Definition 1 (counterexample :class:`BumpSaturation`); items 2-7
  do. Item 6a is a restatement of "strictly increasing", true for every function. Item 6b's
  bound ``M + |sigma(a)|`` is right and cannot be improved in general. Item 7 holds for every
  ``v`` with ``|v| < L``, continuous or not, and fails in general for ``|v| <= L``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import sympy as sp

from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED, Claim, conjunction
from fpc_verify.model.saturation import GSF, X
from fpc_verify.paper.saturation_definition import DEFINITION
from fpc_verify.paper.saturation_facts import Facts, analyse, ball, rat
from fpc_verify.paper.saturation_kappa import kappa_claim

STATEMENTS: dict[str, str] = {
    "def1.nondecreasing": "sigma is nondecreasing",
    "def1.lipschitz": "sigma is Lipschitz continuous",
    "def1.a": "(a) x*sigma(x) > 0 for all x != 0",
    "def1.b": "(b) |sigma(x)| <= M for all x",
    "def1.c": "(c) sigma(x) = x for |x| <= L, some 0 < L <= M",
    "gsf": "sigma is a GSF (Definition 1: nondecreasing, Lipschitz, (a), (b))",
    "lgsf": "sigma is an L-GSF for (L, M) (GSF and (c))",
    "si": "sigma is strictly increasing",
    "item1": "lim_{|x|->oo} D+sigma(x) = 0",
    "item2": "exists sigma'_M in (0,oo): 0 <= D+sigma(x) <= sigma'_M for all x",
    "item3": "sigma(kx)^2/(2k sigma'_M) <= int_0^x sigma(kr)dr <= k sigma'_M x^2/2, all x (k>0)",
    "item4": "int_0^x sigma(kr)dr > 0 for all x != 0 (k>0)",
    "item5": "int_0^x sigma(kr)dr -> oo as |x| -> oo (k>0)",
    "item6.a": "if sigma is SI: x[sigma(x+eta) - sigma(eta)] > 0 for x != 0, all eta",
    "item6.b": "if sigma is SI: sigma(x+a) - sigma(a) is an SI-GSF bounded by M + |sigma(a)|",
    "item7": "if sigma is an L-GSF: x[sigma(x+v(eta)) - sigma(v(eta))] > 0 when |v(eta)| < L",
    "eq8": "(8) ||s_D(K_D t)||^2 <= kappa t^T s_D(K_D t) <= kappa^2 ||t||^2 for all t",
}


@dataclass(frozen=True)
class ItemResult:
    """The verdict on one statement for one function.

    ``applies`` is the status of a conditional item's premise (``None``: unconditional or
    unknown). ``implied`` says whether Definition 1 implies the statement for every GSF.
    """

    id: str
    status: str
    evidence: str
    applies: bool | None = None
    implied: Claim | None = None
    cites: str = ""
    uses: tuple[str, ...] = ()

    @property
    def statement(self) -> str:
        return STATEMENTS[self.id]

    def claim(self) -> Claim:
        return Claim(self.id, self.status, self.evidence, self.cites, self.uses)

    def to_dict(self) -> dict:
        out = {"id": self.id, "status": self.status, "evidence": self.evidence}
        out["statement"] = self.statement
        if self.cites:
            out |= {"cites": self.cites, "uses": list(self.uses)}
        if self.applies is not None:
            out["applies"] = self.applies
        if self.implied is not None:
            out["implied_by_definition"] = {
                "status": self.implied.status,
                "evidence": self.implied.evidence,
            } | (
                {"cites": self.implied.cites, "uses": list(self.implied.uses)}
                if self.implied.cites
                else {}
            )
        return out


Verdict = ItemResult


@dataclass(frozen=True)
class SaturationReport:
    """All verdicts for one function; ``gsf`` carries the established sigma'_M and strictness."""

    gsf: GSF
    items: list[ItemResult]
    L_max: sp.Expr | None = None
    claimed_L: sp.Expr | None = None
    facts: Facts | None = field(default=None, repr=False, compare=False)

    def item(self, cid: str) -> ItemResult:
        return next(i for i in self.items if i.id == cid)

    def exit_code(self, with_L: bool) -> int:
        """0 when the function is proved a GSF (an L-GSF if ``with_L``), else 1."""
        return 0 if self.item("lgsf" if with_L else "gsf").status == PROVED else 1

    def to_dict(self) -> dict:
        sm = self.gsf.sigma_prime_M
        return {
            "function": self.gsf.name,
            "M": str(self.gsf.M),
            "L": None if self.claimed_L is None else str(self.claimed_L),
            "sigma_prime_M": None if sm is None else str(sm),
            "strictly_increasing": self.gsf.is_strictly_increasing,
            "L_max": None if self.L_max is None else str(self.L_max),
            "items": [i.to_dict() for i in self.items],
        }


def _from(cid: str, c: Claim, **kw) -> ItemResult:
    return ItemResult(
        cid, c.status, c.evidence, implied=DEFINITION.get(cid), cites=c.cites, uses=c.uses, **kw
    )


def _cited(cid: str, evidence: str, uses: tuple[str, ...]) -> Claim:
    """``cid`` for this function by Definition 1's hand argument (:data:`DEFINITION`) applied to
    the function's own claims ``uses`` (each proved here): ``cited``, never ``proved``."""
    return Claim(cid, CITED, evidence, DEFINITION[cid].cites, uses)


def _theorem(f: Facts, cid: str, keys: tuple[str, ...], extra: str = "") -> ItemResult | None:
    if not f.ok(*keys):
        return None
    ev = f"follows from {', '.join(keys)} (proved above) by the argument of Definition 1: "
    return _from(cid, _cited(cid, ev + DEFINITION[cid].evidence + extra, _ids(keys)))


def _ids(keys) -> tuple[str, ...]:
    return tuple(k if k == "si" else f"def1.{k}" for k in keys)


def _integral(f: Facts, s: sp.Rational, n: int = 48):
    """Ball enclosure of int_0^s sigma: n boxes, each width times the enclosure of sigma."""
    from fpc_verify.kernel.enclosure1d import box, to_fmpq

    lo, hi = (sp.Integer(0), s) if s > 0 else (s, sp.Integer(0))
    total = ball(0)
    for i in range(n):
        a, b = lo + (hi - lo) * i / n, lo + (hi - lo) * (i + 1) / n
        v = f._f(box(to_fmpq(a), to_fmpq(b)))
        if not v.is_finite():
            return None
        total += v * ball(b - a)
    return total if s > 0 else -total


def _ss(f: Facts) -> list[sp.Rational]:
    """Points x for the integral items: short dyadic ones first (readable counterexamples)."""
    nice = [sp.Rational(sgn * 2**e, 4) for e in range(0, 13) for sgn in (1, -1)]
    xs = sorted({float(v) for v in f.xs[:: max(1, len(f.xs) // 80)]}, key=abs)
    return nice + [rat(v) for v in xs if v != 0 and abs(v) < 1e4]


def _item1(f: Facts) -> ItemResult:
    lims = [f.limits.get("d+"), f.limits.get("d-")]
    if f.pieces is not None and all(v == 0 for v in lims):
        return _from("item1", Claim("item1", PROVED, "sympy: D+sigma -> 0 at +oo and at -oo"))
    for v, where in zip(lims, ("+oo", "-oo"), strict=False):
        if v is not None and v != 0 and (v.is_number or isinstance(v, sp.AccumBounds)):
            what = "does not exist" if isinstance(v, sp.AccumBounds) else f"is {v}"
            ev = f"limit of D+sigma at {where} {what} (sympy: {v})"
            return _from("item1", Claim("item1", REFUTED, ev))
    return _from("item1", f.sampled("item1", "D+sigma small at the largest |x|"))


def _item2(f: Facts) -> ItemResult:
    sm = f.sigma_prime_M
    if f.ok("nondecreasing", "lipschitz") and sm is not None:
        kind = "sup D+sigma =" if f.sigma_prime_exact else "D+sigma <="
        pick = f"sigma'_M = {sm}" if sm > 0 else "so any sigma'_M > 0 works, e.g. 1"
        ev = f"0 <= D+sigma (nondecreasing), {kind} {sm} (def1.lipschitz): {pick}"
        return _from("item2", Claim("item2", PROVED, ev))
    lip = f["lipschitz"]
    if lip.refuted and f.slope_unbounded:
        return _from("item2", Claim("item2", REFUTED, f"no finite sigma'_M: {lip.evidence}"))
    neg = _negative_slope(f)
    if neg:
        return _from("item2", Claim("item2", REFUTED, neg))
    if f["nondecreasing"].refuted and f.ok("lipschitz"):
        ev = (
            "D+sigma < 0 somewhere (a continuous function with D+sigma >= 0 is nondecreasing): "
            + f["nondecreasing"].evidence
        )
        return _from("item2", Claim("item2", REFUTED, ev))
    return _from("item2", f.sampled("item2", "0 <= D+sigma bounded"))


def _negative_slope(f: Facts) -> str | None:
    """A sample inside a piece where the piece's derivative (= D+sigma there) is certainly < 0."""
    if f.pieces is None:
        return None
    from fpc_verify.kernel.enclosure1d import at_point

    with np.errstate(all="ignore"):
        ds = np.asarray(f.gsf.dplus(f.xs), dtype=float)
    for i in sorted(np.flatnonzero(ds < 0), key=lambda j: abs(f.xs[j]))[:20]:
        q = rat(f.xs[i])
        p = next((p for p in f.pieces if p.lo < q < p.hi), None)
        v = at_point(sp.diff(p.expr, X), q) if p is not None else None
        if v is not None and v < 0:
            return f"D+sigma({q}) = sigma'({q}) in {v} < 0 (inside the piece ({p.lo}, {p.hi}))"
    return None


def _sampled_integral(f: Facts, cid: str, bad, what: str) -> ItemResult:
    """Search k = 1 (enough, see module doc) and s from the samples for a rigorous violation."""
    ss = _ss(f)
    for s in ss:
        i = _integral(f, s)
        v = f.val(s)
        if i is not None and v is not None:
            msg = bad(s, v, i)
            if msg:
                return _from(cid, Claim(cid, REFUTED, f"k = 1, x = {s}: {msg}"))
    ev = f"no proof found; {what} at {len(ss)} points x (k = 1, which decides every k > 0)"
    return _from(cid, Claim(cid, NOT_REFUTED, ev))


def _item3(f: Facts) -> ItemResult:
    done = _theorem(
        f, "item3", ("nondecreasing", "lipschitz", "a"), f"; here sigma'_M = {f.sigma_prime_M}"
    )
    if done:
        return done
    sm = f.sigma_prime_M
    if sm is None:
        ev = "not checked: item 3 uses the sigma'_M of item 2, and none is established"
        return _from("item3", Claim("item3", NOT_REFUTED, ev))
    B = ball(sm)

    def bad(s, v, i):
        lo, up = v * v / (2 * B), B * ball(s) ** 2 / 2
        if lo > i:
            return f"sigma(x)^2/(2 sigma'_M) in {lo} > integral in {i}"
        if i > up:
            return f"integral in {i} > sigma'_M x^2/2 in {up}"
        return None

    return _sampled_integral(f, "item3", bad, "both bounds hold")


def _item4(f: Facts) -> ItemResult:
    done = _theorem(f, "item4", ("lipschitz", "a")) or _theorem(f, "item4", ("nondecreasing", "a"))
    if done:
        return done
    bad = lambda s, v, i: f"integral in {i} <= 0" if i <= 0 else None  # noqa: E731
    return _sampled_integral(f, "item4", bad, "integral > 0")


def _item5(f: Facts) -> ItemResult:
    done = _theorem(f, "item5", ("nondecreasing", "a"))
    if done:
        return done
    up, dn = f.limits.get("+"), f.limits.get("-")
    if up is not None and dn is not None and up.is_extended_real and dn.is_extended_real:
        if up.is_extended_positive and dn.is_extended_negative:
            ev = f"sympy: sigma -> {up} at +oo and {dn} at -oo, so the integral diverges to +oo"
            return _from("item5", Claim("item5", PROVED, ev))
        if up.is_extended_negative or dn.is_extended_positive:
            ev = f"sympy: sigma -> {up} at +oo, {dn} at -oo: the integral tends to -oo on one side"
            return _from("item5", Claim("item5", REFUTED, ev))
    if f.pieces is not None and len(f.pieces) == 1 and sp.count_ops(f.pieces[0].expr) < 40:
        s = sp.Symbol("s", real=True)
        try:  # an antiderivative that stays bounded (e.g. 1 - cos s) refutes item 5
            F = sp.integrate(f.pieces[0].expr, (X, 0, s))
            lims = [(where, sp.limit(F, s, where)) for where in (sp.oo, -sp.oo)]
        except Exception:  # sympy could not integrate or take the limit: no argument
            lims = []
        for where, lim in lims:
            if isinstance(lim, sp.AccumBounds) or (lim.is_number and lim.is_finite):
                ev = f"int_0^s sigma = {F} has limit {lim} as s -> {where} (sympy): not oo"
                return _from("item5", Claim("item5", REFUTED, ev))
    return _from("item5", f.sampled("item5", "integral growing"))


def _item6(f: Facts) -> list[ItemResult]:
    si = f["si"]
    applies = None if si.status == NOT_REFUTED else si.proved
    note = {
        PROVED: "here sigma is strictly increasing",
        REFUTED: "here sigma is NOT strictly increasing: the premise fails, and the conclusion",
    }.get(si.status, "strict increase is only sampled")
    a = _cited(
        "item6.a",
        f"6a restates strict increase, so it holds for every sigma; {note}: {si.evidence}",
        (),
    )
    out = [_from("item6.a", a, applies=applies)]
    lims = f"; here sup sigma = {f.limits.get('+')}, inf sigma = {f.limits.get('-')} (sympy)"
    if si.refuted:
        ev = (
            f"vacuously: sigma is not strictly increasing ({si.evidence}); the conclusion fails "
            "too, since sigma_bar(x) - sigma_bar(y) = sigma(x+a) - sigma(y+a)"
        )
        b = Claim("item6.b", PROVED, ev)
    elif f.ok("lipschitz", "b"):
        ev = "follows from lipschitz, b (proved) and the premise SI: "
        ev += DEFINITION["item6.b"].evidence
        ev += lims if f.ok("nondecreasing") else ""
        b = _cited("item6.b", ev, _ids(("lipschitz", "b")))
    elif si.proved and f["b"].refuted:
        b = _bar_bound(f) or f.sampled("item6.b", "sigma_bar bounded")
    elif si.proved and f["lipschitz"].refuted:
        b = Claim(
            "item6.b",
            REFUTED,
            f"sigma_bar is not Lipschitz since sigma is not: {f['lipschitz'].evidence}",
        )
    else:
        b = f.sampled("item6.b", "sigma_bar bounded by M + |sigma(a)|")
    out.append(_from("item6.b", b, applies=applies))
    return out


def _bar_bound(f: Facts) -> Claim | None:
    """A printed (a, x) with |sigma(x+a) - sigma(a)| > M + |sigma(a)|."""
    a = sp.Integer(0)
    sa = f.val(a)
    for q in sorted((rat(v) for v in f.xs), key=abs):
        v = f.val(q + a)
        if sa is not None and v is not None and abs(v - sa) > ball(f.gsf.M) + abs(sa):
            bound = ball(f.gsf.M) + abs(sa)
            ev = f"a = 0, x = {q}: |sigma(x+a) - sigma(a)| in {abs(v - sa)} > M + |sigma(a)|"
            ev += f" in {bound}"
            return Claim("item6.b", REFUTED, ev)
    return None


def _item7(f: Facts, L: sp.Expr | None) -> ItemResult:
    c = f["c"]
    use_L = L if L is not None else (f.L_max if f.L_max is not None and f.L_max > 0 else None)
    fails = ""
    for a, b in f.flat:
        if a.is_finite:
            step = (b - a) if b.is_finite else 1
            fails = (
                f"; fails for v = {a} (constant): x = {step} gives sigma({a}+x) - sigma({a}) = 0"
            )
            break
    if c.proved and use_L is not None and f.ok("nondecreasing"):
        more = "; in fact for every v, as sigma is strictly increasing" if f["si"].proved else ""
        ev = f"holds for every v with |v(eta)| < L = {sp.Min(use_L, f.gsf.M)} "
        ev += f"((c) and nondecreasing proved){more}{fails}"
        return _from("item7", _cited("item7", ev, _ids(("c", "nondecreasing"))), applies=True)
    if c.refuted:
        more = (
            "; its conclusion holds for every v anyway (strictly increasing)"
            if f["si"].proved
            else ""
        )
        ev = f"vacuously: sigma is not an L-GSF ({c.evidence}){more}"
        return _from("item7", Claim("item7", PROVED, ev), applies=False)
    return _from("item7", f.sampled("item7", "conclusion"))


def check_saturation(
    gsf: GSF,
    *,
    L: object | None = None,
    K_D: list | tuple = (1,),
    kappa: object | None = None,
) -> SaturationReport:
    """Check Definition 1, items 1-7 and (8) for ``gsf``.

    Parameters
    ----------
    gsf
        The candidate function.
    L
        Linear range to check for (c) (defaults to ``gsf.L``; ``None``: the largest one found).
    K_D, kappa
        Gains of ``s_D(K_D theta)`` (every component is ``gsf``) and the kappa of (8) to check
        (default the paper's choice ``max_j k_Dj``, section 5).
    """
    claimed = gsf.L if L is None else sp.Rational(str(L)) if not isinstance(L, sp.Basic) else L
    if claimed is not gsf.L:
        gsf = replace(gsf, L=claimed)
    f = analyse(gsf)
    items = [_from(f"def1.{k}", f[k]) for k in ("nondecreasing", "lipschitz", "a", "b", "c")]
    gsf_c = conjunction(
        "gsf", [f[k] for k in ("nondecreasing", "lipschitz", "a", "b")], "sigma is a GSF"
    )
    items.append(_from("gsf", gsf_c))
    items.append(_from("lgsf", conjunction("lgsf", [gsf_c, f["c"]], "sigma is an L-GSF")))
    items.append(_from("si", f["si"]))
    items += [_item1(f), _item2(f), _item3(f), _item4(f), _item5(f)]
    items += _item6(f)
    items.append(_item7(f, claimed))
    items.append(_from("eq8", kappa_claim(f, K_D, kappa)))
    established = replace(
        gsf,
        sigma_prime_M=f.sigma_prime_M if f.ok("lipschitz") else gsf.sigma_prime_M,
        is_strictly_increasing={PROVED: True, REFUTED: False}.get(
            f["si"].status, gsf.is_strictly_increasing
        ),
    )
    return SaturationReport(established, items, f.L_max, claimed, f)
