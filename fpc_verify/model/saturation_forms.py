"""The parts of the saturation model that certify and recheck do not need.

Float forms of :func:`fpc_verify.model.saturation.sigma_expr` (numpy, scalar source for the
compiled simulator kernel, the inverse), user saturations from an expression, the splitter of a
piecewise expression into analytic pieces (what the full checker
:mod:`fpc_verify.paper.saturation_check` works on), and the bump counterexample to item 1.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import numpy as np
import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.model.expr import parse_expr
from fpc_verify.model.saturation import GSF, L_SYM, M_SYM, X, _positive, sigma_expr

_PIECEWISE_HEADS = (sp.Abs, sp.sign, sp.Min, sp.Max, sp.Piecewise, sp.Heaviside)


@lru_cache(maxsize=256)
def _lambdified(expr: sp.Expr):
    return sp.lambdify(X, expr, "numpy")


def evaluate(expr: sp.Expr, s):
    """``expr`` (sigma or D+sigma in ``X``) at ``s``, vectorised (floats: never proof)."""
    out = _lambdified(expr)(np.asarray(s, dtype=float))
    return np.asarray(out, dtype=float) + 0.0 * np.asarray(s)


class UnsupportedStructure(Exception):
    """The expression's piecewise structure could not be split into intervals."""


@dataclass(frozen=True)
class Piece:
    """``sigma(x) = expr`` for ``lo < x < hi`` (endpoints exact sympy numbers or +-oo)."""

    expr: sp.Expr
    lo: sp.Expr
    hi: sp.Expr


def decompose(expr: sp.Expr) -> tuple[list[Piece], list[tuple[sp.Expr, sp.Expr]]]:
    """Split ``expr`` into analytic pieces on intervals covering R.

    Raises
    ------
    UnsupportedStructure
        When a condition is not an interval in ``x`` (e.g. ``abs(sin(x))``).
    """
    if not expr.has(*_PIECEWISE_HEADS):
        return [Piece(expr, -sp.oo, sp.oo)], []
    folded = sp.piecewise_fold(expr.rewrite(sp.Piecewise))
    if not isinstance(folded, sp.Piecewise):
        return [Piece(folded, -sp.oo, sp.oo)], []
    try:
        pairs = folded.as_expr_set_pairs(sp.S.Reals)
    except Exception as exc:  # sympy raises several types for non-interval conditions
        raise UnsupportedStructure(f"conditions of {expr} are not intervals: {exc}") from exc
    pieces, points = [], []
    for e, s in pairs:
        for part in s.args if isinstance(s, sp.Union) else (s,):
            if isinstance(part, sp.Interval) and part.measure > 0:
                pieces.append(Piece(e, part.start, part.end))
            elif isinstance(part, sp.FiniteSet):
                points.extend((pt, e) for pt in part)
            elif part is not sp.S.EmptySet:
                raise UnsupportedStructure(f"piece set {part} of {expr} is not an interval")
    pieces.sort(key=lambda p: -sp.oo if p.lo == -sp.oo else p.lo)
    if not pieces or pieces[0].lo != -sp.oo or pieces[-1].hi != sp.oo:
        raise UnsupportedStructure(f"pieces of {expr} do not cover R")
    for a, b in zip(pieces, pieces[1:], strict=False):
        if a.hi != b.lo:
            raise UnsupportedStructure(f"pieces of {expr} leave a gap at {a.hi}..{b.lo}")
    return _merge(pieces, points), points


def _merge(pieces: list[Piece], points: list) -> list[Piece]:
    """Join neighbours with the same expression when the point value between them agrees."""
    out = [pieces[0]]
    for p in pieces[1:]:
        q = out[-1]
        at = [v for pt, v in points if pt == q.hi]
        if p.expr == q.expr and all(sp.simplify(v - p.expr.subs(X, q.hi)) == 0 for v in at):
            out[-1] = Piece(q.expr, q.lo, p.hi)
        else:
            out.append(p)
    return out


def _dplus_expr(gsf: GSF) -> sp.Expr:
    """D+sigma as a Piecewise: on ``[lo, hi)`` the derivative of the piece (right-sided)."""
    pcs = gsf.pieces
    args = [(sp.diff(p.expr, X), X < p.hi) for p in pcs[:-1]]
    args.append((sp.diff(pcs[-1].expr, X), True))
    return sp.Piecewise(*args) if len(args) > 1 else args[0][0]


#: ``gsf.NAME`` -> how it is made from the GSF (:meth:`fpc_verify.model.saturation.GSF.__getattr__`)
_GSF_FORMS: dict[str, Callable] = {
    # sigma as a sympy expression, of X or of ``arg``
    "sympy": lambda g: lambda arg=None: g.expr if arg is None else g.expr.subs(X, arg),
    # D+sigma(s), vectorised (floats: evidence, never proof); sigma(s) is GSF.__call__
    "dplus": lambda g: lambda s: evaluate(g.dplus_expr, s),
    # (pieces, points): analytic pieces left to right, isolated point values (decompose)
    "structure": lambda g: decompose(g.expr),
    "pieces": lambda g: g.structure[0],
    "dplus_expr": _dplus_expr,
}


def gsf_form(gsf: GSF, name: str):
    """``gsf.NAME`` of :data:`_GSF_FORMS`; ``structure`` and ``dplus_expr`` are made once."""
    if name not in _GSF_FORMS:
        raise AttributeError(f"'{type(gsf).__name__}' object has no attribute {name!r}")
    value = _GSF_FORMS[name](gsf)
    if name in ("structure", "dplus_expr"):
        gsf.__dict__[name] = value  # as functools.cached_property does (GSF is frozen)
    return value


_NUMPY: dict[str, object] = {}


def numpy_sigma(kind: str):
    """``f(z, L, M)``: :func:`sigma_expr` lambdified for numpy (vectorised; floats, not proof)."""
    if kind not in _NUMPY:
        _NUMPY[kind] = sp.lambdify((X, L_SYM, M_SYM), sigma_expr(kind), "numpy")
    return _NUMPY[kind]


_SCALAR: dict[str, dict] = {}


def scalar_sigma(kind: str):
    """``f(z, L, M)`` on floats, compiled from :func:`scalar_source`: 300x numpy's scalar call."""
    if kind not in _SCALAR:
        ns = _SCALAR.setdefault(kind, {"math": __import__("math")})
        exec(scalar_source(kind, "f"), ns)  # noqa: S102 - generated from sympy, not user text
    return _SCALAR[kind]["f"]


def scalar_source(kind: str, name: str) -> str:
    """Python source of ``def name(x, L, M)`` (``math`` only, no numpy) generated from
    :func:`sigma_expr`: what a compiled (e.g. numba) kernel inlines, so that the simulator runs
    the same definition as the certificate."""
    from sympy.printing.pycode import pycode

    return f"def {name}(x, L, M):\n    return {pycode(sigma_expr(kind))}\n"


def sigma_inverse(kind: str, y: float, L: float, M: float) -> float | None:
    """The z with sigma(z) = y (inverting :func:`sigma_expr` piecewise), None if |y| >= M."""
    import math

    if not abs(y) < M:
        return None
    if kind == "sigma_h" or abs(y) <= L:
        return float(y)
    s = math.copysign(1.0, y)
    return s * L + (M - L) * math.atanh((y - s * L) / (M - L))


def from_expression(
    text: str, M: object, L: object | None = None, *, source="command line", field="SPEC"
) -> GSF:
    """A user saturation from an expression in ``x``; ``M`` and ``L`` may appear in it.

    Parsed only with :func:`fpc_verify.model.expr.parse_expr`. ``sigma_prime_M`` and strictness are
    left unknown: the checker establishes them.
    """
    Mv = _positive(M, source, "--M")
    Lv = None if L is None else _positive(L, source, "--L")
    symbols = {"x": X, "M": Mv} | ({"L": Lv} if Lv is not None else {})
    expr = parse_expr(text, symbols, source, field)
    if expr.free_symbols - {X}:
        raise InputError(source, field, f"unexpected symbols in {text!r}")
    if expr.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
        raise InputError(source, field, f"expression {text!r} is not finite")
    return GSF(text, "expression", expr, Mv, Lv)


class BumpSaturation:
    """The counterexample to item 1: a GSF whose ``D+sigma`` does not tend to 0.

    For ``s >= 0`` (odd extension for ``s < 0``)::

        sigma(s) = min(s, 1)/2 + sum_{n >= 2} B_n(s),   B_n(s) = int_0^s b_n,
        b_n(r)   = max(0, 1 - 2^(n+1) |r - n|)   (a triangle of height 1, half-width 2^-(n+1)).

    The triangles are disjoint and lie in ``s > 1``, so ``0 <= D+sigma <= 1`` (nondecreasing,
    Lipschitz 1), ``sigma(s) >= min(s,1)/2 > 0`` for ``s > 0`` (item a), and
    ``|sigma| < 1/2 + sum 2^-(n+1) = 3/4 = M`` (item b). Yet ``D+sigma(n) = b_n(n) = 1`` for every
    integer ``n >= 2`` while ``D+sigma(n + 1/2) = 0``: the limit of item 1 does not exist.
    Values are exact (:class:`fractions.Fraction`); only the finitely many bumps with
    ``n - 2^-(n+1) < |s|`` contribute. :meth:`expr` is the same function as a sympy expression;
    its right derivative is computed from it (no derivative is typed in here).
    """

    name = "bump(s) = sign(s)[min(|s|,1)/2 + sum_{n>=2} int_0^|s| max(0, 1-2^(n+1)|r-n|) dr]"
    M = Fraction(3, 4)

    @staticmethod
    def _pieces(n: int) -> list[tuple[Fraction | None, Callable]]:
        """B_n as (upper end, polynomial) pieces: the one definition of the bumps, used both by
        :meth:`value` (exact rationals) and :meth:`expr` (sympy)."""
        w = Fraction(1, 2 ** (n + 1))
        return [
            (n - w, lambda s: 0 * s),
            (Fraction(n), lambda s: (s - n + w) ** 2 / (2 * w)),
            (n + w, lambda s: w - (n + w - s) ** 2 / (2 * w)),
            (None, lambda s: w + 0 * s),
        ]

    @classmethod
    def _B(cls, n: int, s: Fraction) -> Fraction:
        for hi, f in cls._pieces(n):
            if hi is None or s <= hi:
                return Fraction(f(s))
        raise AssertionError("unreachable")

    @classmethod
    def expr(cls, upto: int) -> sp.Expr:
        """sigma on ``0 <= x <= upto`` as a sympy expression in ``X`` (bumps 2..upto+1)."""
        total = sp.Min(X, 1) / 2
        for n in range(2, upto + 2):
            args = [
                (f(X), True if hi is None else X <= sp.Rational(hi.numerator, hi.denominator))
                for hi, f in cls._pieces(n)
            ]
            total += sp.Piecewise(*args)
        return total

    def value(self, s: Fraction | int) -> Fraction:
        s = Fraction(s)
        a = abs(s)
        total = min(a, Fraction(1)) / 2
        # bumps 2..N are complete (area 2^-(n+1) each, sum 1/4 - 2^-(N+1)); N+1 may be partial
        N = int(a)
        while N >= 1 and N + Fraction(1, 2 ** (N + 1)) >= a:
            N -= 1
        if N >= 2:
            total += Fraction(1, 4) - Fraction(1, 2 ** (N + 1))
        if N + 1 >= 2:
            total += self._B(N + 1, a)
        return total if s >= 0 else -total

    def __call__(self, s):
        arr = np.asarray(s, dtype=float)
        out = [float(self.value(Fraction(v))) for v in arr.ravel()]
        return np.asarray(out, dtype=float).reshape(arr.shape)
