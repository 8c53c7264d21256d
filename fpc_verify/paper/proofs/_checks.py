"""How abstract steps are checked: exact identities, exact certificates, adversarial search.

A step formula is a function ``rel(c) -> (lhs, op, rhs)`` of a context ``c`` (see
:mod:`._setting`); the same function prints the claim (``Display``) and checks it (``Model`` for
m = 2 and m = 3).

* :func:`identity` -- ``lhs - rhs == 0`` decided exactly by
  :func:`fpc_verify.kernel.identities.check_identity`;
* :func:`certificate` -- ``lhs <= rhs`` (or ``>=``) certified by a decomposition
  ``rhs - lhs = sum_k coef_k * term_k`` whose algebra is checked exactly, with each ``coef_k``
  nonnegative by the sign assumptions of its symbols and each ``term_k >= 0`` by a named reason
  (Cauchy-Schwarz, a Property, a Lemma). The decomposition is then also evaluated at sampled points
  satisfying the hypotheses: a provably negative term means the certificate is wrong (the step is
  left ``not refuted``); a provably negative gap is a counterexample (``refuted``);
* :func:`search` -- adversarial sampling only: ``refuted`` with a point, or ``not refuted`` with
  the effort spent.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Sequence

import sympy as sp

from fpc_verify.kernel.identities import (
    ArbUndefined,
    arb_compile,
    arb_precision,
    check_identity,
    to_arb,
)
from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.paper.proof import Outcome
from fpc_verify.paper.proofs._setting import Display, Model

OPS = {"==": sp.Eq, "<=": sp.Le, ">=": sp.Ge, "<": sp.Lt, ">": sp.Gt}
MS = (2, 3)
_MODELS: dict[int, Model] = {}


def model(m: int) -> Model:
    """One cached :class:`Model` per task dimension (building it costs a few ms)."""
    if m not in _MODELS:
        _MODELS[m] = Model(m)
    return _MODELS[m]


def show(rel: Callable) -> Callable[[], sp.Basic]:
    """The display claim of a formula: a lazily built sympy relational."""

    def claim():
        lhs, op, rhs = rel(Display())
        return OPS[op](lhs, rhs, evaluate=False)

    return claim


def show_all(*rels: Callable) -> Callable[[], sp.Basic]:
    """Several relations printed as a tuple (a chain of equalities, say)."""

    def claim():
        d = Display()
        return sp.Tuple(
            *(OPS[op](lhs, rhs, evaluate=False) for lhs, op, rhs in (r(d) for r in rels))
        )

    return claim


def _sampler(c: Model, **kw):
    return lambda rng: c.sample(rng, **kw)


def identity(rel: Callable, ms: Sequence[int] = MS, scalar: bool = False, **sample_kw) -> Outcome:
    """Exact check of ``lhs == rhs`` for each task dimension in ``ms`` (``scalar``: no m at all)."""
    if scalar:
        ms = (2,)
    parts, worst = [], PROVED
    for m in ms:
        c = model(m)
        lhs, op, rhs = rel(c)
        assert op == "==", op
        diff = (
            (lhs - rhs)
            if not isinstance(lhs, sp.MatrixBase)
            else (lhs - rhs).applyfunc(lambda e: e)
        )
        res = check_identity(diff, sampler=_sampler(c, **sample_kw), name="lhs - rhs")
        tag = "" if scalar else f"m = {m}: "
        if res.status == REFUTED:
            return Outcome(
                REFUTED, f"{tag}{res.evidence}", "exact identity check; witness in ball arithmetic"
            )
        if res.status != PROVED:
            worst = NOT_REFUTED
        parts.append(f"{tag}{res.evidence.replace('lhs - rhs == 0: ', '')}")
    if worst == PROVED:
        how = (
            parts[0].split(": ", 1)[-1]
            if len(set(p.split(": ", 1)[-1] for p in parts)) == 1
            else "; ".join(parts)
        )
        dims = "" if scalar else f" for m = {', '.join(map(str, ms))}"
        return Outcome(PROVED, f"lhs == rhs{dims}: {how}", "exact identity check")
    return Outcome(NOT_REFUTED, "; ".join(parts), "exact identity check")


def _evaluator(exprs: Sequence[sp.Expr], extra: Sequence[sp.Basic] = ()):
    syms = set(extra)
    for e in exprs:
        syms |= e.free_symbols
    syms = sorted(syms, key=sp.default_sort_key)
    return syms, [arb_compile(e, syms) for e in exprs]


def _gap_refuted(m: int, val, values: dict, symbols) -> Outcome:
    """An inequality step refuted: the gap is negative at a point meeting its hypotheses."""
    return Outcome(
        REFUTED,
        f"m = {m}: gap = {val.str(6, radius=False)} < 0 at a point satisfying "
        f"the hypotheses ({_point_text(values, symbols)})",
        "adversarial search",
    )


def _point_text(values: dict, symbols) -> str:
    keep = [s for s in symbols if s in values][:14]
    more = "" if len(keep) == len([s for s in symbols if s in values]) else ", ..."
    return ", ".join(f"{s} = {values[s]}" for s in keep) + more


def sample_gap(
    c: Model, gap: sp.Expr, terms: Sequence[sp.Expr], samples: int, seed: int, sampler=None, **kw
):
    """Evaluate ``gap`` (must be >= 0) and ``terms`` at valid points; first violation or None.

    ``sampler(c, rng) -> values`` replaces :meth:`Model.sample` (for steps with extra hypotheses).
    """
    rng = random.Random(seed)
    syms, fs = _evaluator([gap, *terms])
    with arb_precision(160):
        for n in range(samples):
            v = sampler(c, rng) if sampler is not None else c.sample(rng, **kw)
            for s in syms:
                v.setdefault(s, sp.Rational(rng.randint(-16, 16), 8))
            balls = [to_arb(v[s]) for s in syms]
            for k, f in enumerate(fs):
                try:
                    val = f(*balls)
                except (ArbUndefined, ZeroDivisionError):
                    continue
                if val < 0:
                    return k, val, v, syms, n + 1
    return None


def certificate(
    rel: Callable,
    terms: Callable,
    ms: Sequence[int] = MS,
    samples: int = 60,
    sampler=None,
    **sample_kw,
) -> Outcome:
    """Check ``lhs <= rhs`` (or ``>=``) by an exact decomposition of the gap into named terms."""
    notes = []
    for m in ms:
        c = model(m)
        lhs, op, rhs = rel(c)
        gap = rhs - lhs if op in ("<=", "<") else lhs - rhs
        cert = terms(c)
        total = sum((coef * term for coef, term, _ in cert), sp.Integer(0))
        res = check_identity(
            gap - total, sampler=_sampler(c, **sample_kw), name="gap - sum of terms"
        )
        if res.status != PROVED:
            bad = sample_gap(c, gap, [], samples, 7, sampler, **sample_kw)
            if bad is not None:
                _, val, v, syms, n = bad
                return _gap_refuted(m, val, v, syms)
            return Outcome(
                NOT_REFUTED,
                f"m = {m}: certificate does not match the gap ({res.evidence}); "
                f"{samples} valid samples found no counterexample",
                "certificate (failed)",
            )
        for coef, _, why in cert:
            if not nonnegative(sp.sympify(coef)):
                return Outcome(
                    NOT_REFUTED,
                    f"m = {m}: coefficient {coef} of '{why}' not provably >= 0",
                    "certificate (failed)",
                )
        bad = sample_gap(c, gap, [t for _, t, _ in cert], samples, 11, sampler, **sample_kw)
        if bad is not None:
            k, val, v, syms, n = bad
            if k == 0:
                return _gap_refuted(m, val, v, syms)
            return Outcome(
                NOT_REFUTED,
                f"m = {m}: certificate term '{cert[k - 1][2]}' is negative "
                f"({val.str(5, radius=False)}) at a sampled point: the certificate is wrong",
                "certificate (failed)",
            )
        notes.append(f"m = {m}")
    reasons = "; ".join(dict.fromkeys(why for _, _, why in terms(model(ms[0]))))
    return Outcome(
        PROVED,
        f"gap = sum of {len(terms(model(ms[0])))} nonnegative terms, exact for "
        f"{', '.join(notes)} [{reasons}]; {samples} valid samples per m agree",
        "exact certificate",
    )


def nonnegative(e: sp.Expr) -> bool:
    """Structural proof that ``e >= 0`` (where defined): built by +, *, / and real roots from
    nonnegative symbols and numbers, or even powers of real expressions."""
    if e.is_number:
        return bool(e >= 0)
    if e.is_Symbol:
        return e.is_nonnegative is True
    if e.is_Add or e.is_Mul:
        return all(nonnegative(a) for a in e.args)
    if e.is_Pow:
        if e.exp.is_Integer and int(e.exp) % 2 == 0 and e.base.is_real:
            return True
        return nonnegative(e.base) and e.exp.is_real is True
    return e.is_nonnegative is True


def positive(e: sp.Expr) -> bool:
    """Structural proof that ``e > 0``: built by +, *, / and real powers from positive symbols
    and positive numbers."""
    if e.is_number:
        return bool(e > 0)
    if e.is_Symbol:
        return e.is_positive is True
    if e.is_Add or e.is_Mul:
        return all(positive(a) for a in e.args)
    if e.is_Pow:
        if e.exp.is_Integer and int(e.exp) % 2 == 0 and e.base.is_real and e.base.is_nonzero:
            return True
        return positive(e.base) and e.exp.is_real is True
    return e.is_positive is True


def search(
    rel: Callable, ms: Sequence[int] = MS, samples: int = 300, sampler=None, **sample_kw
) -> Outcome:
    """Adversarial numeric search for a counterexample to ``lhs <= rhs`` / ``>=`` / ``==``."""
    for m in ms:
        c = model(m)
        lhs, op, rhs = rel(c)
        gap = rhs - lhs if op in ("<=", "<") else lhs - rhs
        bad = sample_gap(c, gap, [], samples, 3, sampler, **sample_kw)
        if bad is not None:
            _, val, v, syms, n = bad
            return Outcome(
                REFUTED,
                f"m = {m}: gap = {val.str(6, radius=False)} < 0 at sample {n} "
                f"({_point_text(v, syms)})",
                "adversarial search",
            )
    return Outcome(
        NOT_REFUTED,
        f"{samples} valid samples per m in {list(ms)} found no counterexample",
        "adversarial search",
    )


def both(*outcomes: Outcome) -> Outcome:
    """All of several checks: refuted if one is, proved if all are."""
    for o in outcomes:
        if o.status == REFUTED:
            return o
    status = PROVED if all(o.status == PROVED for o in outcomes) else NOT_REFUTED
    ev = list(dict.fromkeys(o.evidence for o in outcomes))
    text = ev[0] if len(ev) == 1 else " | ".join(ev)
    if len(ev) == 1 and len(outcomes) > 1:
        text = f"all {len(outcomes)} relations: {text}"
    return Outcome(status, text, " + ".join(dict.fromkeys(o.method for o in outcomes)))


def explain(check: Callable[[], Outcome], why: str) -> Callable[[], Outcome]:
    """Prefix the evidence of a refuted check with the reason in words."""

    def run():
        out = check()
        if out.status != REFUTED:
            return out
        return Outcome(out.status, f"{why}: {out.evidence}", out.method)

    return run


def argument(text: str) -> Callable[[], Outcome]:
    """A step that applies a cited theorem to hypotheses that are other (checked) steps.

    The step must name the theorem in ``Step.cites``; the engine
    (:func:`fpc_verify.paper.proof.settle_citations`) keeps it ``cited`` only when every step in
    its ``uses`` is proved or cited.
    """
    return lambda: Outcome(CITED, text, "cited theorem")


#: Theorems the proofs cite (name and a reference), one string each so that outputs list them.
LYAPUNOV = "Lyapunov's direct method (Khalil, Nonlinear Systems, 3rd ed., Thm 4.1)"
SYLVESTER = "Sylvester's criterion (Horn & Johnson, Matrix Analysis, 2nd ed., Thm 7.2.5)"
RAYLEIGH = "Rayleigh-Ritz: w^T Q w >= lambda_min(Q) |w|^2 (Horn & Johnson, Thm 4.2.2)"
IVT = "intermediate value theorem (Rudin, Principles of Mathematical Analysis, Thm 4.23)"
CONVEX_MIN = (
    "a strictly increasing gradient has at most one zero, the unique minimiser of its potential "
    "(Boyd & Vandenberghe, Convex Optimization, Sect. 3.1.4)"
)
LOWER_BOUND = (
    "a function bounded below by a positive definite (radially unbounded) function and zero at "
    "the same point is itself so (Khalil, Nonlinear Systems, 3rd ed., Sect. 4.1)"
)
SPECTRAL = (
    "spectral theorem: a symmetric matrix S has ||S|| = max_|v|=1 |v^T S v| (Horn & Johnson, "
    "Matrix Analysis, 2nd ed., Thm 4.1.5)"
)
LOGIC = "chaining of proved implications (modus ponens)"
