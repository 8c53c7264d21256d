"""The defining properties of Definition 1 for one candidate function, proved or refuted.

:func:`analyse` establishes, for a :class:`~fpc_verify.model.saturation.GSF`: continuity at the
breakpoints, *nondecreasing*, *Lipschitz* (with the bound ``sigma'_M`` of ``D+sigma``, item 2),
item (a) ``x sigma(x) > 0``, item (b) ``|sigma| <= M``, item (c) (the largest linear range
``L_max``) and *strictly increasing*. Proofs come from :mod:`fpc_verify.kernel.enclosure1d`
on the analytic pieces; refutations are exact or ball-arithmetic evaluations at printed rational
points; when neither is found the verdict is ``not refuted`` with the number of samples.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import sympy as sp

from fpc_verify.kernel.enclosure1d import (
    NotEnclosable,
    at_point,
    compile_arb,
    max_enclosure,
    prove_ge,
)
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED, Claim
from fpc_verify.model.saturation import GSF, X
from fpc_verify.model.saturation_forms import Piece, UnsupportedStructure


def ball(q: sp.Expr):
    """A ball containing the exact constant ``q``."""
    return compile_arb(sp.sympify(q), X)(None)


def rat(v: float) -> sp.Rational:
    """A short exact rational near a float sample (6 significant digits)."""
    return sp.Rational(format(float(v), ".6g"))


@lru_cache(maxsize=512)
def _limit(e: sp.Expr, where, direction: str = "+") -> sp.Expr | None:
    try:
        return sp.limit(e, X, where, direction)
    except Exception:  # sympy gave up: no limit known
        return None


@dataclass
class Facts:
    """What is established about one function; every property is a :class:`Claim`."""

    gsf: GSF
    pieces: list[Piece] | None
    xs: np.ndarray
    claims: dict[str, Claim] = field(default_factory=dict)
    sigma_prime_M: sp.Expr | None = None  # proved bound of D+sigma (sup if exact)
    sigma_prime_exact: bool = False
    L_max: sp.Expr | None = None  # largest linear range, 0 if none; None if unknown
    flat: list[tuple[sp.Expr, sp.Expr]] = field(default_factory=list)
    limits: dict[str, sp.Expr | None] = field(default_factory=dict)
    slope_unbounded: bool = False  # Lipschitz refuted because D+sigma is unbounded
    _y: np.ndarray | None = field(default=None, repr=False)  # float samples: search only

    def __post_init__(self):
        self._f = compile_arb(self.gsf.expr, X)

    def val(self, q: sp.Expr):
        """Ball enclosure of sigma at the exact point ``q`` (``None`` if not finite)."""
        try:
            v = self._f(ball(q))
        except (NotEnclosable, ZeroDivisionError, ValueError, TypeError):
            return None
        return v if v.is_finite() else None

    def __getitem__(self, key: str) -> Claim:
        return self.claims[key]

    def ok(self, *keys: str) -> bool:
        return all(self.claims[k].status == PROVED for k in keys)

    def sampled(self, cid: str, what: str, extra: str = "") -> Claim:
        return Claim(cid, NOT_REFUTED, f"no proof found; {what} at {len(self.xs)} samples{extra}")


def _grid(gsf: GSF, pieces: list[Piece] | None) -> np.ndarray:
    ends = [abs(float(p.lo)) for p in (pieces or [])[1:]]
    w = max([10.0, 4 * float(gsf.M)] + [4 * e for e in ends])
    tail = np.geomspace(1e-6, 1e6, 150)
    rng = np.random.default_rng(0)
    xs = np.concatenate([np.linspace(-w, w, 801), tail, -tail, rng.normal(0.0, w, 100)])
    return np.unique(np.concatenate([xs, np.array(ends + [-e for e in ends])]))


def analyse(gsf: GSF) -> Facts:
    """Prove or refute each defining property of Definition 1 for ``gsf``."""
    try:
        pieces = gsf.pieces
    except UnsupportedStructure:
        pieces = None
    facts = Facts(gsf, pieces, _grid(gsf, pieces))
    with np.errstate(all="ignore"):
        facts._y = np.asarray(gsf(facts.xs), dtype=float)
    _defined(facts)
    _monotone_and_lipschitz(facts)
    _bound(facts)
    _item_a(facts)
    _item_c(facts)
    _strict(facts)
    return facts


def _defined(f: Facts) -> None:
    """sigma must be a real function on R: a sample where it is not, checked exactly, refutes."""
    bad = np.flatnonzero(~np.isfinite(f._y))
    for i in bad[:5]:
        q = rat(f.xs[i])
        v = f.gsf.sympy(q)
        if not (v.is_real and v.is_finite):
            f.claims["defined"] = Claim(
                "defined", REFUTED, f"sigma({q}) = {v} is not a real number"
            )
            return
    # a sampled statement, so never "proved": only its refutation is used
    f.claims["defined"] = Claim("defined", NOT_REFUTED, "finite real value at every sample")


def _joins(f: Facts) -> tuple[bool | None, str]:
    """Do neighbouring pieces (and isolated point values) agree at every breakpoint?"""
    points = f.gsf.structure[1]
    for p, q in zip(f.pieces, f.pieces[1:], strict=False):
        b = p.hi
        left, right = p.expr.subs(X, b), q.expr.subs(X, b)
        for other, name in [(right, "right piece")] + [
            (v, "point value") for t, v in points if t == b
        ]:
            d = sp.simplify(left - other)
            if d == 0:
                continue
            enc = at_point(d, 0) if d.is_number else None
            if enc is not None and not enc.contains(0):
                return False, f"jump at x = {b}: left limit {left}, {name} {other}"
            return None, f"could not decide continuity at x = {b}"
    bs = ", ".join(str(p.hi) for p in f.pieces[:-1]) or "none"
    return True, f"pieces agree exactly at the breakpoints ({bs})"


def _find_decrease(f: Facts) -> str | None:
    """A printed pair x1 < x2 with sigma(x1) > sigma(x2), checked by ball arithmetic."""
    ys = f._y
    drops = np.flatnonzero(np.diff(ys) < -1e-12 * (1 + np.abs(ys[:-1])))
    for i in sorted(drops, key=lambda j: abs(f.xs[j]))[:20]:
        q1, q2 = rat(f.xs[i]), rat(f.xs[i + 1])
        v1, v2 = f.val(q1), f.val(q2)
        if q1 < q2 and v1 is not None and v2 is not None and v1 > v2:
            return f"x1 = {q1} < x2 = {q2} but sigma(x1) in {v1} > sigma(x2) in {v2}"
    return None


def _candidates(f: Facts) -> list[sp.Expr]:
    """Exact D+sigma values at natural points: piece ends, 0, and the limits at +-oo."""
    out = []
    for p in f.pieces:
        d = sp.diff(p.expr, X)
        pts = [t for t in (p.lo, p.hi) if t.is_finite]
        pts += [sp.Integer(0)] if (p.lo < 0) and (p.hi > 0) else []
        out += [d.subs(X, t) for t in pts]
    out += [f.limits.get("d+"), f.limits.get("d-")]
    return [v for v in out if v is not None and v.is_real and v.is_finite]


def _prove_all(f: Facts, make, strict: bool = False) -> tuple[bool, list[str]]:
    why = []
    for p in f.pieces:
        try:
            r = prove_ge(make(p), p.lo, p.hi, strict=strict, scale=f.gsf.M)
        except (ValueError, TypeError):  # sympy gave up (e.g. AccumulationBounds): no proof here
            r = None
        if r is None:
            return False, why
        why.append(f"({p.lo}, {p.hi}): {r}")
    return True, why


def _monotone_and_lipschitz(f: Facts) -> None:
    """Nondecreasing and Lipschitz; the Lipschitz bound found is sigma'_M of item 2."""
    sampled = f.sampled
    if f.claims["defined"].refuted:
        ev = f.claims["defined"].evidence
        for k in ("nondecreasing", "lipschitz"):
            f.claims[k] = Claim(f"def1.{k}", REFUTED, ev)
        return
    dec = _find_decrease(f)
    mono = Claim("def1.nondecreasing", REFUTED, dec) if dec else None
    if f.pieces is None:
        f.claims["nondecreasing"] = mono or sampled("def1.nondecreasing", "nondecreasing")
        f.claims["lipschitz"] = sampled("def1.lipschitz", "difference quotients bounded")
        return
    last, first = f.pieces[-1].expr, f.pieces[0].expr
    f.limits = {"+": _limit(last, sp.oo), "-": _limit(first, -sp.oo)}
    f.limits |= {"d+": _limit(sp.diff(last, X), sp.oo), "d-": _limit(sp.diff(first, X), -sp.oo)}
    joined, join_why = _joins(f)
    if joined is False:
        f.claims["lipschitz"] = Claim("def1.lipschitz", REFUTED, f"not continuous: {join_why}")
    if mono is None:
        ok, why = _prove_all(f, lambda p: sp.diff(p.expr, X))
        if ok and joined:
            ev = f"{join_why}; D+sigma >= 0 on every piece: " + "; ".join(why)
            mono = Claim("def1.nondecreasing", PROVED, ev)
    f.claims["nondecreasing"] = mono or sampled("def1.nondecreasing", "nondecreasing")
    if "lipschitz" not in f.claims:
        f.claims["lipschitz"] = _lipschitz(f, joined, join_why)


def _lipschitz(f: Facts, joined: bool | None, join_why: str) -> Claim:
    mono = f.claims["nondecreasing"].proved
    cands = _candidates(f)
    tries: list[tuple[sp.Expr, bool]] = []
    if cands:
        tries.append((sp.Max(*[abs(c) for c in cands]), True))
    w = max(abs(float(t)) for p in f.pieces for t in (p.lo, p.hi, sp.Integer(1)) if t.is_finite)
    w = 4 * max(w, float(f.gsf.M), 1.0)
    tops = []
    for p in f.pieces:
        lo, hi = max(p.lo, -sp.Integer(int(w))), min(p.hi, sp.Integer(int(w)))
        mx = max_enclosure(sp.diff(p.expr, X) ** 2, lo, hi) if lo < hi else None
        tops.append(None if mx is None else mx[1])
    if tops and None not in tops:
        try:
            top = float(max(tops)) ** 0.5
        except OverflowError:  # |sigma'|^2 beyond floating point on [-w, w]: no bound to prove
            return Claim(
                "def1.lipschitz",
                NOT_REFUTED,
                f"|D+sigma|^2 exceeds floating point on [-{w:g}, {w:g}]: no Lipschitz bound proved",
            )
        tries.append((sp.Rational(format(top * 1.001 + 1e-9, ".4g")), False))
    for bound, exact in tries:
        ok, why = _prove_all(f, lambda p, b=bound: b - sp.diff(p.expr, X))
        if ok and not mono:
            ok, more = _prove_all(f, lambda p, b=bound: b + sp.diff(p.expr, X))
            why += more
        if ok and joined:
            f.sigma_prime_M, f.sigma_prime_exact = bound, exact
            kind = "sup |D+sigma| =" if exact else "|D+sigma| <="
            ev = f"{join_why}; |D+sigma| <= {bound} on every piece: " + "; ".join(why)
            return Claim("def1.lipschitz", PROVED, f"{kind} {bound}; {ev}")
    for p, q in zip([None] + f.pieces, f.pieces + [None], strict=False):
        at = p.hi if p is not None else None
        if at is None or not at.is_finite:
            continue
        for piece, side in ((p, "-"), (q, "+")):
            lim = _limit(sp.diff(piece.expr, X), at, side)
            if lim is not None and lim.is_infinite:
                f.slope_unbounded = True
                return Claim(
                    "def1.lipschitz",
                    REFUTED,
                    f"D+sigma is unbounded: limit of sigma' as x -> {at}{side} is {lim} (sympy)"
                    + _quotients(f, at, 1 if side == "+" else -1),
                )
    for key in ("d+", "d-"):
        lim = f.limits.get(key)
        if lim is not None and lim.is_infinite:
            f.slope_unbounded = True
            where = "+oo" if key == "d+" else "-oo"
            return Claim("def1.lipschitz", REFUTED, f"sigma' -> {lim} as x -> {where} (sympy)")
    return f.sampled("def1.lipschitz", "difference quotients bounded")


def _quotients(f: Facts, at: sp.Expr, side: int) -> str:
    v0, out = f.val(at), []
    for k in (2, 4, 6):
        h = sp.Rational(side, 10**k)
        v1 = f.val(at + h)
        if v0 is not None and v1 is not None:
            out.append(f"h={h}: (sigma(x+h)-sigma(x))/h in {(v1 - v0) / float(h)}")
    return ("; " + "; ".join(out)) if out else ""


def _bound(f: Facts) -> None:
    M = f.gsf.M
    big = np.flatnonzero(np.abs(f._y) > float(M) * (1 + 1e-12))
    for i in sorted(big, key=lambda j: abs(f.xs[j]))[:20]:
        q = rat(f.xs[i])
        v = f.val(q)
        if v is not None and (v > ball(M) or v < -ball(M)):
            f.claims["b"] = Claim("def1.b", REFUTED, f"|sigma({q})| = |{v}| > M = {M}")
            return
    if f.pieces is not None and not f.claims["defined"].refuted:
        up, why_up = _prove_all(f, lambda p: M - p.expr)
        dn, why_dn = _prove_all(f, lambda p: M + p.expr) if up else (False, [])
        at_ends = all(
            (M - abs(f.gsf.sympy(p.hi))).is_nonnegative is True for p in f.pieces[:-1]
        )  # sigma at the breakpoints themselves (a point value there need not be a limit)
        if up and dn and at_ends:
            lims = f"; inf sigma = {f.limits.get('-')}, sup sigma = {f.limits.get('+')} (limits)"
            mono = f.claims["nondecreasing"].proved
            ev = f"M - sigma >= 0: {'; '.join(why_up)}; M + sigma >= 0: {'; '.join(why_dn)}"
            f.claims["b"] = Claim("def1.b", PROVED, ev + (lims if mono else ""))
            return
    f.claims["b"] = f.sampled("def1.b", "|sigma| <= M")


def _item_a(f: Facts) -> None:
    """(a) x sigma(x) > 0 for x != 0: sigma(0) = 0 exactly and D+sigma > 0 just right and left of
    0 (so sigma grows away from 0), then monotonicity carries the sign to all of R."""
    s0 = f.gsf.sympy(sp.Integer(0))
    if s0.is_number and s0.is_real and s0 != 0:
        for k in range(1, 40):
            q = -sp.sign(s0) * sp.Rational(1, 2**k)
            v = f.val(q)
            if v is not None and (v * ball(q)) < 0:
                ev = f"sigma(0) = {s0} != 0; at x = {q}: x*sigma(x) in {v * ball(q)} < 0"
                f.claims["a"] = Claim("def1.a", REFUTED, ev)
                return
    prod = f.xs * f._y
    for i in sorted(np.flatnonzero((prod <= 0) & (f.xs != 0)), key=lambda j: abs(f.xs[j]))[:20]:
        q = rat(f.xs[i])
        exact = sp.simplify(f.gsf.sympy(q))
        if q != 0 and exact.is_number and (q * exact).is_nonpositive:
            f.claims["a"] = Claim("def1.a", REFUTED, f"x = {q}: x*sigma(x) = {q * exact} <= 0")
            return
    if s0 == 0 and f.pieces is not None and f.ok("nondecreasing"):
        right = next(p for p in f.pieces if p.lo <= 0 < p.hi)
        left = next(p for p in f.pieces if p.lo < 0 <= p.hi)
        for k in (0, 4, 8, 12):
            dr = min(right.hi, sp.Integer(1)) / 2**k
            dl = min(-left.lo, sp.Integer(1)) / 2**k
            wr = prove_ge(sp.diff(right.expr, X), 0, dr, strict=True)
            wl = prove_ge(sp.diff(left.expr, X), -dl, 0, strict=True) if wr else None
            if wr and wl:
                ev = (
                    f"sigma(0) = 0; D+sigma > 0 on (0, {dr}) [{wr}] and on ({-dl}, 0) [{wl}], "
                    "so sigma > 0 on (0, oo) and < 0 on (-oo, 0) by monotonicity"
                )
                f.claims["a"] = Claim("def1.a", PROVED, ev)
                return
    f.claims["a"] = f.sampled("def1.a", "x*sigma(x) > 0")


def _item_c(f: Facts) -> None:
    """Largest L with sigma(x) = x on |x| <= L, and the verdict for the declared L."""
    L = f.gsf.L
    ident = [_is_identity(f, p) for p in f.pieces] if f.pieces is not None else []
    lmax, why = None, ""
    if f.pieces is not None:
        runs: list[tuple[sp.Expr, sp.Expr]] = []
        for p, is_id in zip(f.pieces, ident, strict=False):
            if is_id and runs and runs[-1][1] == p.lo:
                runs[-1] = (runs[-1][0], p.hi)
            elif is_id:
                runs.append((p.lo, p.hi))
        off = [t for t, v in f.gsf.structure[1] if sp.simplify(v - t) != 0]
        around = [r for r in runs if r[0] < 0 < r[1] and not any(r[0] < t < r[1] for t in off)]
        if around:
            lo, hi = max(around, key=lambda r: r[1] - r[0])
            lmax, why = sp.Min(-lo, hi), f"sigma(x) = x exactly (sympy) on [{lo}, {hi}]"
        else:
            lmax, why = _no_linear_range(f)
    f.L_max = lmax
    note = f"; largest linear range L_max = {lmax} ({why})" if lmax is not None else ""
    if L is None:
        if lmax is not None and lmax > 0:
            f.claims["c"] = Claim(
                "def1.c", PROVED, f"holds for every 0 < L <= {sp.Min(lmax, f.gsf.M)}{note}"
            )
        elif lmax == 0:
            f.claims["c"] = Claim("def1.c", REFUTED, f"no L > 0 works{note}")
        else:
            f.claims["c"] = f.sampled("def1.c", "sigma(x) = x near 0")
        return
    if (L - f.gsf.M).is_positive:
        f.claims["c"] = Claim(
            "def1.c", REFUTED, f"L = {L} > M = {f.gsf.M}, but (c) needs 0 < L <= M{note}"
        )
        return
    for q in (L, -L, L / 2, -L / 2, L / 16, -L / 16, L / 1024):
        v = f.val(q)
        if v is not None and not (v - ball(q)).contains(0):
            f.claims["c"] = Claim("def1.c", REFUTED, f"sigma({q}) in {v} != {q}{note}")
            return
    if lmax is not None and (L <= lmax) is sp.true:
        f.claims["c"] = Claim("def1.c", PROVED, f"L = {L} <= L_max{note}")
    else:
        f.claims["c"] = f.sampled("def1.c", f"sigma(x) = x on |x| <= {L}", note)


def _is_identity(f: Facts, p: Piece) -> bool:
    """Is the piece exactly ``x``? A ball value at an inner point settles most "no" cases fast;
    "yes" needs sympy's ``simplify`` to return 0."""
    if p.expr == X:
        return True
    if not p.expr.has(X):
        return False
    if p.lo.is_finite and p.hi.is_finite:
        q = (p.lo + p.hi) / 2
    else:
        q = p.lo + 1 if p.lo.is_finite else (p.hi - 1 if p.hi.is_finite else sp.Rational(1, 3))
    v = at_point(p.expr - X, rat(float(q)) if not q.is_Rational else q)
    if v is not None and not v.contains(0):
        return False
    return sp.simplify(p.expr - X) == 0


def _no_linear_range(f: Facts) -> tuple[sp.Expr | None, str]:
    """Taylor: if some derivative of sigma(x) - x at 0+ is a nonzero number, sigma(x) != x for
    all small x > 0, so no L > 0 works. Needs the right piece to be analytic at 0."""
    right = next(p for p in f.pieces if p.lo <= 0 < p.hi)
    h = right.expr - X
    for n in range(0, 7):
        c = sp.simplify(sp.diff(h, X, n).subs(X, 0))
        if not (c.is_number and c.is_finite):
            return None, "could not expand at 0"
        if c.is_zero is False:
            return sp.Integer(0), f"d^{n}/dx^{n} (sigma(x) - x) at 0+ is {c} != 0 (Taylor)"
    return None, "Taylor coefficients at 0 vanish up to order 6"


def _strict(f: Facts) -> None:
    """Strictly increasing: nondecreasing with D+sigma > 0 on every piece (finitely many
    breakpoints); refuted by a constant piece or by a decrease."""
    if f.pieces is not None:
        f.flat = [(p.lo, p.hi) for p in f.pieces if not p.expr.has(X)]
    if f.claims["nondecreasing"].refuted:
        f.claims["si"] = Claim("si", REFUTED, f.claims["nondecreasing"].evidence)
        return
    if f.flat:
        a, b = f.flat[0]
        x1 = (2 * a + b) / 3 if a.is_finite and b.is_finite else (a + 1 if a.is_finite else b - 2)
        x2 = (a + 2 * b) / 3 if a.is_finite and b.is_finite else x1 + 1
        ev = f"constant on ({a}, {b}): sigma({x1}) = sigma({x2}) = {f.gsf.sympy(x1)}"
        f.claims["si"] = Claim("si", REFUTED, ev)
        return
    if f.pieces is not None and f.ok("nondecreasing"):
        ok, why = _prove_all(f, lambda p: sp.diff(p.expr, X), strict=True)
        if ok:
            ev = "nondecreasing and D+sigma > 0 on every piece: " + "; ".join(why)
            f.claims["si"] = Claim("si", PROVED, ev)
            return
    f.claims["si"] = f.sampled("si", "strictly increasing")
