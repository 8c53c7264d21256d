"""Definition 1 and (8) for a scenario's own saturations, by exact algebra on their expressions.

What a certificate needs from the saturation checker is small: for each term's saturation
(sigma_h (44) or sigma_s (45)-(46), with the scenario's exact M and L) whether it is a GSF
(nondecreasing, Lipschitz with the sigma'_M that beta_F (23) and beta_P (24) use, (a), (b)),
whether it is strictly increasing (SI-GSF, for s_F and s_P), and sup_{u != 0} sigma(u)/u for the
smallest kappa of (8). :func:`gsf_claims` decides these on the pieces of the function's own
``Piecewise`` (:func:`fpc_verify.model.saturation.sigma_expr`), nothing typed in:

* each piece is an analytic expression on an open interval; a sign on it is decided by sympy's
  assumption system after ``x = a + y`` or ``x = b - y`` (``y > 0``), with hyperbolic functions
  also rewritten as exponentials (:func:`sym_holds`); every breakpoint is checked exactly;
* continuity at the breakpoints plus a bound on the derivative of every piece gives monotonicity
  (``sigma' >= 0``), strict increase (``sigma' > 0``) and the Lipschitz bound ``sigma'_M``.

The full checker (:mod:`fpc_verify.paper.saturation_check`, any user expression, items 1-7)
gives the same verdicts on these functions (``tests/test_gsf_kernel.py``); recheck loads only
this module.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED, Claim, conjunction
from fpc_verify.model.saturation import X

_Y = sp.Symbol("y", positive=True)
_HYPERBOLIC = [sp.tanh, sp.sinh, sp.cosh, sp.sech]


def _forms(e: sp.Expr):
    yield e
    try:
        ex = e.rewrite(_HYPERBOLIC, sp.exp)
        if ex != e:
            yield ex
        if sp.count_ops(ex) < 150:
            together = sp.together(ex)
            yield sp.cancel(together)
            yield sp.factor(together)
    except Exception:  # a rewrite sympy cannot do is simply no argument
        return


def sym_holds(e: sp.Expr, strict: bool) -> bool:
    """sympy decides ``e > 0`` (strict) or ``e >= 0``, and ``e`` finite, for all values of its
    (real or positive) symbols.

    Forms tried, cheapest first: ``e``; hyperbolic functions rewritten as exponentials; that form
    over a common denominator, cancelled, and factored. Only hyperbolic functions are rewritten:
    sympy's general ``rewrite(exp)`` turns ``x**-2`` into ``exp(-2*log(x))``, false for ``x < 0``.
    """
    finite = sign = False
    for f in _forms(e):
        finite = finite or f.is_finite is True
        sign = sign or (f.is_positive if strict else f.is_nonnegative) is True
        if finite and sign:
            return True
    return False


def pieces(expr: sp.Expr) -> list[tuple[sp.Expr, sp.Expr, sp.Expr]]:
    """``(piece, lo, hi)`` left to right from a ``Piecewise`` whose conditions are ``x < c`` or
    ``x <= c`` in increasing ``c`` (the form of ``sigma_expr``); the breakpoint ``c`` belongs to
    the piece whose condition admits it. Raises ``ValueError`` for any other form."""
    if not isinstance(expr, sp.Piecewise):
        return [(expr, -sp.oo, sp.oo)]
    out, lo = [], -sp.oo
    for e, cond in expr.args:
        if cond is sp.true:
            return out + [(e, lo, sp.oo)]
        if not (isinstance(cond, sp.StrictLessThan | sp.LessThan) and cond.lhs == X):
            raise ValueError(f"condition {cond} is not x < c or x <= c")
        hi = cond.rhs
        if not (hi.is_number and (lo == -sp.oo or (hi - lo).is_positive)):
            raise ValueError(f"breakpoints {lo}, {hi} are not increasing numbers")
        out.append((e, lo, hi))
        lo = hi
    raise ValueError("the last condition of the Piecewise is not True")


def holds_on(e: sp.Expr, lo: sp.Expr, hi: sp.Expr, strict: bool) -> bool:
    """``e(x) >= 0`` (``> 0``) for every ``x`` in the open ``(lo, hi)``, decided symbolically."""
    if not e.has(X):
        return (e.is_positive if strict else e.is_nonnegative) is True
    subs = [X] if lo == -sp.oo and hi == sp.oo else []
    subs += [lo + _Y] if lo != -sp.oo else []
    subs += [hi - _Y] if hi != sp.oo else []
    return any(sym_holds(e.subs(X, s), strict) for s in subs)


def _split(ps):
    """The open intervals of the pieces cut at 0, with the sign of x on each."""
    for e, lo, hi in ps:
        if (lo < 0) is not sp.false and (hi > 0) is not sp.false:
            yield e, lo, sp.Integer(0), -1
            yield e, sp.Integer(0), hi, 1
        else:
            yield e, lo, hi, 1 if (lo >= 0) is sp.true else -1


def _at(expr: sp.Expr, q: sp.Expr) -> sp.Expr:
    return sp.simplify(expr.subs(X, q))


def _all(ps, make, strict=False) -> bool:
    return all(holds_on(make(e), lo, hi, strict) for e, lo, hi in ps)


@lru_cache(maxsize=64)
def gsf_claims(expr: sp.Expr, M: sp.Expr, sigma_prime_M: sp.Expr) -> dict[str, Claim]:
    """Claims ``gsf``, ``si`` and ``ratio`` (``sup sigma(u)/u = sigma'_M``, (8)) for ``expr``.

    ``sigma_prime_M`` is the bound of ``D+sigma`` (item 2) the certificate's beta_F, beta_P
    use; ``gsf`` is proved only with that bound.
    """
    try:
        ps = pieces(expr)
    except ValueError as exc:
        c = Claim("gsf", NOT_REFUTED, f"not a piecewise form this check reads: {exc}")
        return {"gsf": c, "si": Claim("si", NOT_REFUTED, c.evidence), "ratio": c}
    cuts = [hi for _, _, hi in ps[:-1]]
    jumps = [b for (e, _, b), (f, _, _) in zip(ps, ps[1:], strict=False) if _at(e - f, b) != 0]
    cont = f"pieces agree exactly at x = {', '.join(map(str, cuts))}" if cuts else "one piece"
    d = lambda e: sp.diff(e, X)  # noqa: E731
    parts = []
    mono = not jumps and _all(ps, d)
    ev = f"{cont}; sigma' >= 0 on every piece" if mono else "sigma' >= 0 not proved on a piece"
    parts.append(Claim("def1.nondecreasing", PROVED if mono else NOT_REFUTED, ev))
    lip = mono and _all(ps, lambda e: sigma_prime_M - d(e))
    ev = f"{cont}; 0 <= sigma' <= sigma'_M = {sigma_prime_M} on every piece"
    parts.append(Claim("def1.lipschitz", PROVED if lip else NOT_REFUTED, ev))
    sides = list(_split(ps))
    s0 = _at(expr, 0)
    a_ok = s0 == 0 and all(holds_on(s * e, lo, hi, True) for e, lo, hi, s in sides)
    a_ok = a_ok and all((b * _at(expr, b)).is_positive for b in cuts if b != 0)
    ev = f"sigma(0) = {s0}; sign(x) sigma(x) > 0 on every piece and at every breakpoint"
    parts.append(Claim("def1.a", PROVED if a_ok else NOT_REFUTED, ev))
    b_ok = _all(ps, lambda e: M - e) and _all(ps, lambda e: M + e)
    b_ok = b_ok and all((M - abs(_at(expr, b))).is_nonnegative for b in cuts)
    ev = f"M - sigma >= 0 and M + sigma >= 0 on every piece and breakpoint, M = {M}"
    parts.append(Claim("def1.b", PROVED if b_ok else NOT_REFUTED, ev))
    gsf = conjunction("gsf", parts, "sigma is a GSF")
    flat = next(((lo, hi) for e, lo, hi in ps if not e.has(X)), None)
    if flat is not None:
        a, b = flat
        x1 = a + 1 if b == sp.oo else (b - 1 if a == -sp.oo else (2 * a + b) / 3)
        x2 = x1 + 1 if b == sp.oo else (x1 - 1 if a == -sp.oo else (a + 2 * b) / 3)
        si = Claim("si", REFUTED, f"constant on ({a}, {b}): sigma({x1}) = sigma({x2}) = "
                   f"{_at(expr, x1)}")  # fmt: skip
    elif mono and _all(ps, d, strict=True):
        si = Claim("si", PROVED, f"{cont}; sigma' > 0 on every piece")
    else:
        si = Claim("si", NOT_REFUTED, "sigma' > 0 not proved on a piece")
    # sup_{u != 0} sigma(u)/u = sigma'_M: <= by sigma(0) = 0 and the Lipschitz bound (|sigma(u)
    # - sigma(0)| <= sigma'_M |u|); attained where sigma(u0) = sigma'_M u0 exactly
    u0 = next(
        (hi / 2 for e, lo, hi in ps if lo < 0 < hi and _at(e, hi / 2) == sigma_prime_M * hi / 2),
        None,
    )
    ev = (f"sigma(0) = 0 and the Lipschitz bound give sigma(u)/u <= sigma'_M = {sigma_prime_M}, "
          f"attained at u0 = {u0}")  # fmt: skip
    ratio = Claim("ratio", PROVED if lip and s0 == 0 and u0 is not None else NOT_REFUTED, ev)
    return {"gsf": gsf, "si": si, "ratio": ratio, "u0": u0}


def kappa_claim(gsfs, K_D, kappa: sp.Expr) -> tuple[Claim, sp.Expr | None]:
    """(8) for ``s_D(K_D theta)``, component j the GSF ``gsfs[j]``, and the smallest kappa.

    Componentwise (``theta = t e_j``) (8) reads ``sigma_j(k_j t)^2 <= kappa t sigma_j(k_j t) <=
    kappa^2 t^2``; with (a) both are ``|sigma_j(k_j t)| <= kappa |t|``, so (8) holds iff
    ``kappa >= max_j k_j sup_u sigma_j(u)/u``. Where that sup is proved to be sigma'_M and attained
    at ``u0``, a smaller kappa is refuted at ``theta = (u0 / k_j) e_j``.
    """
    ks = [sp.Rational(repr(float(k))) for k in K_D]
    cl = [gsf_claims(g.expr, g.M, g.sigma_prime_M) for g in gsfs]
    ok = all(c["ratio"].proved and c["gsf"].proved for c in cl)
    head = "(8) <=> |sigma_j(k_j t)| <= kappa |t| for all j, t (given (a))"
    if not ok:
        return Claim("eq8", NOT_REFUTED, f"{head}; sup sigma_j(u)/u not proved"), None
    kj = [k * g.sigma_prime_M for k, g in zip(ks, gsfs, strict=True)]
    kmin = max(kj)
    head += f"; {cl[0]['ratio'].evidence}; smallest kappa = max_j k_Dj sigma'_jM = {kmin}"
    if (kappa >= kmin) is sp.true:
        return Claim("eq8", PROVED, f"{head}; kappa = {kappa} >= {kmin}"), kmin
    j = kj.index(kmin)
    u = cl[j]["u0"]
    t = u / ks[j]
    su = gsfs[j].sigma_prime_M * u  # sigma_j(u0) exactly
    lhs, mid = su**2, kappa * t * su
    if (lhs > mid) is not sp.true:
        return Claim(
            "eq8", NOT_REFUTED, f"{head}; kappa = {kappa} neither proved nor refuted"
        ), kmin
    theta = ", ".join(str(t) if i == j else "0" for i in range(len(ks)))
    ev = f"{head}; kappa = {kappa}: theta = ({theta}) gives ||s_D||^2 = {lhs} > "
    return Claim("eq8", REFUTED, ev + f"kappa theta^T s_D = {mid}"), kmin
