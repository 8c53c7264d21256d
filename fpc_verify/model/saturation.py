"""Generalized saturation functions (Definition 1 of the paper) and the built-ins (44)-(46).

A :class:`GSF` is a *candidate*: it carries the value (sympy, and numpy vectorised), the upper
right-hand derivative ``D+sigma``, the declared bound ``M`` and linear range ``L``, and, when
they are established, the bound ``sigma_prime_M`` of ``D+sigma`` (item 2 of Definition 1) and
whether it is strictly increasing. Whether a candidate *is* a GSF is the job of
:mod:`fpc_verify.paper.saturation_check`; for the built-ins the established values set here are the
ones that checker proves symbolically (see ``tests/test_saturation_check.py``).

The variable of every expression is :data:`X` (real). Pieces of a piecewise definition
(``min``, ``max``, ``abs``, ``sign``) are found with sympy's ``piecewise_fold``; each piece is an
analytic expression on an interval, which is what the enclosure proofs work on.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property

import numpy as np
import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.model.expr import parse_expr

#: The argument ``varsigma`` of every saturation expression.
X = sp.Symbol("x", real=True)
KINDS = ("sigma_h", "sigma_s")
_PIECEWISE_HEADS = (sp.Abs, sp.sign, sp.Min, sp.Max, sp.Piecewise, sp.Heaviside)


class UnsupportedStructure(Exception):
    """The expression's piecewise structure could not be split into intervals."""


@dataclass(frozen=True)
class Piece:
    """``sigma(x) = expr`` for ``lo < x < hi`` (endpoints exact sympy numbers or +-oo)."""

    expr: sp.Expr
    lo: sp.Expr
    hi: sp.Expr


@dataclass(frozen=True)
class GSF:
    """A candidate generalized saturation function (Definition 1).

    Attributes
    ----------
    name
        Display name, e.g. ``"sigma_s(x; L=9/4, M=5/2)"``.
    kind
        ``"sigma_h"`` (44), ``"sigma_s"`` (45)-(46) or ``"expression"``.
    expr
        Exact sympy expression in :data:`X`.
    M
        Declared bound of item (b).
    L
        Declared linear range of item (c), or ``None`` when none is claimed.
    sigma_prime_M
        Exact bound of ``D+sigma`` (item 2) when established, else ``None``.
    is_strictly_increasing
        ``True``/``False`` when established, ``None`` when unknown.
    """

    name: str
    kind: str
    expr: sp.Expr
    M: sp.Expr
    L: sp.Expr | None = None
    sigma_prime_M: sp.Expr | None = None
    is_strictly_increasing: bool | None = None
    params: dict = field(default_factory=dict, compare=False)

    def sympy(self, arg: sp.Expr | None = None) -> sp.Expr:
        """sigma as a sympy expression, of :data:`X` or of ``arg``."""
        return self.expr if arg is None else self.expr.subs(X, arg)

    @cached_property
    def _np(self):
        return sp.lambdify(X, self.expr, "numpy")

    @cached_property
    def _np_dplus(self):
        return sp.lambdify(X, self.dplus_expr, "numpy")

    def __call__(self, s):
        """sigma(s), vectorised over numpy arrays (floats: evidence, never proof)."""
        return np.asarray(self._np(np.asarray(s, dtype=float)), dtype=float) + 0.0 * np.asarray(s)

    def dplus(self, s):
        """D+sigma(s), vectorised (floats)."""
        return np.asarray(
            self._np_dplus(np.asarray(s, dtype=float)), dtype=float
        ) + 0.0 * np.asarray(s)

    @cached_property
    def structure(self) -> tuple[list[Piece], list[tuple[sp.Expr, sp.Expr]]]:
        """``(pieces, points)``: analytic pieces left to right, and isolated point values."""
        return decompose(self.expr)

    @property
    def pieces(self) -> list[Piece]:
        return self.structure[0]

    @cached_property
    def dplus_expr(self) -> sp.Expr:
        """D+sigma as a Piecewise: on ``[lo, hi)`` the derivative of the piece (right-sided)."""
        pcs = self.pieces
        args = [(sp.diff(p.expr, X), X < p.hi) for p in pcs[:-1]]
        args.append((sp.diff(pcs[-1].expr, X), True))
        return sp.Piecewise(*args) if len(args) > 1 else args[0][0]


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


def exact_number(value: object, source: str, field: str) -> sp.Expr:
    """An exact real constant from an int, float (its decimal repr), string or sympy number."""
    if isinstance(value, sp.Basic):
        num = value
    else:
        num = parse_expr(
            value if not isinstance(value, Fraction) else str(value), {}, source, field
        )
    if not (num.is_number and num.is_real and num.is_finite):
        raise InputError(source, field, f"expected a real number, got {value!r}")
    return num


def _positive(value, source, field) -> sp.Expr:
    num = exact_number(value, source, field)
    if not num.is_positive:
        raise InputError(source, field, f"must be > 0, got {num}")
    return num


def sigma_h(M: object, L: object | None = None, *, source="saturation", field="") -> GSF:
    """Hard saturation (44): ``sigma_h(x; M) = M sat(x/M)``; linear on ``|x| <= M``.

    ``L`` (optional, ``0 < L <= M``) is the linear range to claim; the default is ``M``.
    D+sigma_h is 1 on ``[-M, M)`` and 0 elsewhere, so ``sigma'_M = 1``; not strictly
    increasing (constant for ``x >= M``).
    """
    M = _positive(M, source, f"{field}M")
    L = M if L is None else _positive(L, source, f"{field}L")
    if (L - M).is_positive:
        raise InputError(source, f"{field}L", f"sigma_h is linear only on |x| <= M, L={L} > M={M}")
    expr = sigma_expr("sigma_h", X, M, M)
    return GSF(f"sigma_h(x; M={M})", "sigma_h", expr, M, L, sp.Integer(1), False, {"M": M})


def sigma_s(L: object, M: object, *, source="saturation", field="") -> GSF:
    """Smooth saturation (45)-(46): identity on ``|x| <= L``, ``rho_s`` outside, ``0 < L < M``.

    ``rho_s(x) = sign(x) L + (M - L) tanh((x - sign(x) L)/(M - L))``; ``L = M`` would divide by
    zero in (46), so it is rejected. D+sigma_s is 1 on ``[-L, L]`` and ``sech^2`` outside, so
    ``sigma'_M = 1``; strictly increasing.
    """
    L = _positive(L, source, f"{field}L")
    M = _positive(M, source, f"{field}M")
    if not (M - L).is_positive:
        raise InputError(source, f"{field}L", f"sigma_s needs 0 < L < M, got L={L}, M={M}")
    expr = sigma_expr("sigma_s", X, L, M)
    params = {"L": L, "M": M}
    return GSF(f"sigma_s(x; L={L}, M={M})", "sigma_s", expr, M, L, sp.Integer(1), True, params)


#: Symbols of the parametric definitions (positive reals).
L_SYM, M_SYM = sp.symbols("L M", positive=True)


def sigma_expr(kind: str, x: sp.Expr = X, L: sp.Expr = L_SYM, M: sp.Expr = M_SYM) -> sp.Expr:
    """THE definition of the built-in saturations, as a sympy Piecewise in ``x``.

    ``sigma_h`` (44): ``-M`` below ``-M``, ``x`` on ``[-M, M]``, ``M`` above (``L`` unused).
    ``sigma_s`` (45)-(46): ``x`` on ``[-L, L]``, ``+-L + (M - L) tanh((x -+ L)/(M - L))``
    outside. Every other form is generated from this one: the exact :class:`GSF` of
    :func:`sigma_h` / :func:`sigma_s` (sympy; arb via :func:`fpc_verify.kernel.arb.gsf_arb`),
    :func:`numpy_sigma` (floats), and the simulator's compiled kernel (``sim/codegen``).
    """
    if kind == "sigma_h":
        return sp.Piecewise((-M, x < -M), (x, x <= M), (M, True))
    if kind == "sigma_s":
        w = M - L
        return sp.Piecewise(
            (-L + w * sp.tanh((x + L) / w), x < -L),
            (x, x <= L),
            (L + w * sp.tanh((x - L) / w), True),
        )
    raise ValueError(f"unknown saturation {kind!r}")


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
        exec(scalar_source(kind, "f"), _SCALAR.setdefault(kind, {"math": __import__("math")}))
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


def make_saturation(
    kind: str, M: object, L: object | None = None, *, source="saturation", field=""
) -> GSF:
    """The saturation of a controller term from a scenario's names (for certification).

    ``kind`` is ``"sigma_h"`` (44, ``L`` optional, default ``M``) or ``"sigma_s"`` (45)-(46),
    ``L`` required). Bad values raise :class:`~fpc_verify.errors.InputError`.
    """
    if kind == "sigma_h":
        return sigma_h(M, L, source=source, field=field)
    if kind == "sigma_s":
        if L is None:
            raise InputError(source, f"{field}L", "sigma_s needs L")
        return sigma_s(L, M, source=source, field=field)
    raise InputError(source, f"{field}kind", f"unknown saturation {kind!r}; use one of {KINDS}")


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
    params = {"M": Mv} | ({"L": Lv} if Lv is not None else {})
    return GSF(text, "expression", expr, Mv, Lv, None, None, params)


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
