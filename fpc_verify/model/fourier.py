"""Exact trigonometric polynomials in Fourier form, for deriving chain models fast.

A :class:`Trig` is a finite sum ``sum_k a_k cos(f_k . theta) + b_k sin(f_k . theta)`` with
integer frequency vectors ``f_k`` over a list of angle generators ``theta`` (joint variables,
and constant angles such as a URDF's ``rpy`` or a DH offset, each kept *exactly as written*
inside the argument) and coefficients in an exact sympy domain (QQ, or polynomials / rational
functions of the robot's parameters, or an algebraic extension). Products are linearised at
once (``cos A cos B = (cos(A - B) + cos(A + B)) / 2`` and the like), and each frequency vector
is normalised (first non-zero entry positive), so the representation is canonical: two equal
trigonometric polynomials have equal dicts, and sin^2 + cos^2 = 1 holds by construction.

This replaces repeated ``expand`` + ``TR8`` on growing sympy trees, which made the 6-joint
Puma 560 and a URDF with constant ``rpy`` angles (the UR5) take minutes: here a product is a
double loop over two dicts of exact numbers, and the result goes back to sympy once, as a flat
sum ``c * cos(q1 + q2 - 1.57079632679)``, shallow for ``lambdify`` and the ball compiler.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import sympy as sp
from sympy.polys.constructor import construct_domain

COS, SIN = 0, 1


class Basis:
    """Angle generators (sympy expressions) and the coefficient domain shared by Trig objects."""

    def __init__(self, angles: Sequence[sp.Expr] = (), domain=None):
        self.angles: list[sp.Expr] = list(angles)
        self.index = {a: i for i, a in enumerate(self.angles)}
        self.domain = sp.QQ if domain is None else domain
        self.half = self.domain.convert(sp.Rational(1, 2))

    # -------------------------------------------------------------- sympy -> Trig
    def angle(self, a: sp.Expr) -> int:
        if a not in self.index:
            self.index[a] = len(self.angles)
            self.angles.append(a)
        return self.index[a]

    def _freq(self, arg: sp.Expr) -> dict[int, int]:
        """The frequency dict of a trig argument (integer combination of generators)."""
        out: dict[int, int] = {}
        rest = sp.Integer(0)
        for term, c in sp.expand(arg).as_coefficients_dict().items():
            syms = term.free_symbols
            if syms and term.is_Symbol and c.is_Integer:
                k = self.angle(term)
                out[k] = out.get(k, 0) + int(c)
            elif syms:
                raise ValueError(f"not an integer combination of angles: {arg}")
            else:
                rest += c * term
        sign = 1
        if rest != 0:
            if -rest in self.index:
                rest, sign = -rest, -1
            k = self.angle(rest)
            out[k] = out.get(k, 0) + sign
        return out

    @staticmethod
    def coefficient_parts(e: sp.Expr) -> Iterable[sp.Expr]:
        """The non-trigonometric factors of each term of ``expand(e)`` (to build the domain)."""
        for term in sp.Add.make_args(sp.expand(e)):
            yield sp.Mul(*(f for f in sp.Mul.make_args(term) if not _is_trig_factor(f)))

    def convert(self, e: sp.Expr) -> Trig:
        """``e`` (a polynomial in sin/cos of integer combinations of angles) as a Trig."""
        total = Trig(self)
        for term in sp.Add.make_args(sp.expand(e)):
            coef, acc = [], Trig.constant(self, 1)
            for f in sp.Mul.make_args(term):
                if not _is_trig_factor(f):
                    coef.append(f)
                    continue
                base, power = (f.base, int(f.exp)) if f.is_Pow else (f, 1)
                freq = self._freq(base.args[0])
                t = Trig.wave(self, COS if isinstance(base, sp.cos) else SIN, freq)
                for _ in range(power):
                    acc = acc * t
            total = total + acc.scale(self.domain.from_sympy(sp.Mul(*coef)))
        return total

    @classmethod
    def for_expressions(cls, exprs: Iterable[sp.Expr], angles: Sequence[sp.Expr] = ()) -> Basis:
        """A basis whose domain holds every coefficient of ``exprs`` (an exact field)."""
        parts = [p for e in exprs for p in cls.coefficient_parts(e)]
        parts.append(sp.Rational(1, 2))
        domain, _ = construct_domain(parts, extension=True)
        return cls(angles, domain)


def _is_trig_factor(f: sp.Expr) -> bool:
    """sin/cos (or a positive integer power of one): of a joint variable or a constant angle."""
    base = f.base if f.is_Pow and f.exp.is_Integer and f.exp > 0 else f
    return isinstance(base, sp.sin | sp.cos)


def _norm(freq: dict[int, int]) -> tuple[tuple[tuple[int, int], ...], int]:
    """Canonical frequency (sorted, first entry positive) and the sign flip applied."""
    items = tuple(sorted((k, v) for k, v in freq.items() if v))
    if items and items[0][1] < 0:
        return tuple((k, -v) for k, v in items), -1
    return items, 1


def _combine(a, b, sign):
    out = dict(a)
    for k, v in b:
        out[k] = out.get(k, 0) + sign * v
    return out


def _accumulate(out: dict, key, c) -> None:
    """Add c to the coefficient of ``key`` in ``out``, dropping the term when it cancels."""
    v = out.get(key)
    v = c if v is None else v + c
    if v:
        out[key] = v
    else:
        out.pop(key, None)


class Trig:
    """A trigonometric polynomial: ``{(kind, freq): coefficient}`` over a :class:`Basis`."""

    __slots__ = ("basis", "terms")

    def __init__(self, basis: Basis, terms: dict | None = None):
        self.basis = basis
        self.terms = {} if terms is None else terms

    @classmethod
    def constant(cls, basis: Basis, c) -> Trig:
        c = basis.domain.convert(c)
        return cls(basis, {} if not c else {(COS, ()): c})

    @classmethod
    def wave(cls, basis: Basis, kind: int, freq: dict[int, int]) -> Trig:
        f, s = _norm(freq)
        one = basis.domain.one
        if not f:
            return cls(basis, {} if kind == SIN else {(COS, ()): one})
        return cls(basis, {(kind, f): one if (kind == COS or s > 0) else -one})

    def _add_term(self, out: dict, kind: int, freq: dict, c) -> None:
        f, s = _norm(freq)
        if not f:
            if kind == SIN:
                return
        elif kind == SIN and s < 0:
            c = -c
        _accumulate(out, (kind, f), c)

    def __add__(self, other: Trig) -> Trig:
        out = dict(self.terms)
        for key, c in other.terms.items():
            _accumulate(out, key, c)
        return Trig(self.basis, out)

    def __neg__(self) -> Trig:
        return Trig(self.basis, {k: -c for k, c in self.terms.items()})

    def __sub__(self, other: Trig) -> Trig:
        return self + (-other)

    def scale(self, c) -> Trig:
        if not c:
            return Trig(self.basis)
        return Trig(self.basis, {k: v * c for k, v in self.terms.items()})

    def __mul__(self, other: Trig) -> Trig:
        if not self.terms or not other.terms:
            return Trig(self.basis)
        out: dict = {}
        h = self.basis.half
        add = self._add_term
        for (ka, fa), ca in self.terms.items():
            if not fa:  # a constant factor: no linearisation
                for (kb, fb), cb in other.terms.items():
                    add(out, kb, dict(fb), ca * cb)
                continue
            for (kb, fb), cb in other.terms.items():
                c = ca * cb
                if not fb:
                    add(out, ka, dict(fa), c)
                    continue
                c = c * h
                plus, minus = _combine(fa, fb, 1), _combine(fa, fb, -1)
                if ka == COS and kb == COS:  # cos A cos B = (cos(A-B) + cos(A+B)) / 2
                    add(out, COS, minus, c)
                    add(out, COS, plus, c)
                elif ka == SIN and kb == SIN:  # sin A sin B = (cos(A-B) - cos(A+B)) / 2
                    add(out, COS, minus, c)
                    add(out, COS, plus, -c)
                elif ka == SIN:  # sin A cos B = (sin(A+B) + sin(A-B)) / 2
                    add(out, SIN, plus, c)
                    add(out, SIN, minus, c)
                else:  # cos A sin B = (sin(A+B) - sin(A-B)) / 2
                    add(out, SIN, plus, c)
                    add(out, SIN, minus, -c)
        return Trig(self.basis, out)

    def diff(self, x: sp.Symbol) -> Trig:
        """d/dx: of the waves if ``x`` is an angle generator, of the coefficients if ``x`` is a
        symbol of the coefficient domain (a prismatic joint's variable enters polynomially)."""
        basis = self.basis
        out = {}
        angle = basis.index.get(x)
        if angle is not None:
            for (kind, f), c in self.terms.items():
                k = dict(f).get(angle, 0)
                if k:
                    # d cos(F) = -k sin(F), d sin(F) = k cos(F)
                    out[(SIN if kind == COS else COS, f)] = c * (-k if kind == COS else k)
        dom = basis.domain
        if x in getattr(dom, "symbols", ()):
            gen = dom.from_sympy(x)
            dcoef = Trig(basis, {key: c.diff(gen) for key, c in self.terms.items()})
            return Trig(basis, out) + Trig(basis, {k: c for k, c in dcoef.terms.items() if c})
        if dom.is_EX and any(x in c.ex.free_symbols for c in self.terms.values()):
            d = {key: dom.from_sympy(sp.diff(c.ex, x)) for key, c in self.terms.items()}
            return Trig(basis, out) + Trig(basis, {k: c for k, c in d.items() if c})
        return Trig(basis, out)

    def one(self) -> Trig:
        return Trig.constant(self.basis, 1)

    def is_zero(self) -> bool:
        return not self.terms

    def as_expr(self, names: Sequence[sp.Expr] | None = None) -> sp.Expr:
        """The sympy sum; ``names`` replaces the generators in the arguments (default: them)."""
        dom = self.basis.domain
        angles = self.basis.angles if names is None else names
        terms = []
        for (kind, f), c in sorted(self.terms.items(), key=lambda kv: (kv[0][1], kv[0][0])):
            arg = sp.Add(*(v * angles[k] for k, v in f))
            wave = sp.Integer(1) if not f else (sp.cos(arg) if kind == COS else sp.sin(arg))
            terms.append(dom.to_sympy(c) * wave)
        return sp.Add(*terms)


class TrigMatrix:
    """A small dense matrix of :class:`Trig` entries (lists of rows)."""

    def __init__(self, rows: list[list[Trig]]):
        self.rows = rows

    @property
    def shape(self):
        return len(self.rows), len(self.rows[0]) if self.rows else 0

    @classmethod
    def convert(cls, basis: Basis, M: sp.Matrix) -> TrigMatrix:
        return cls([[basis.convert(M[i, j]) for j in range(M.cols)] for i in range(M.rows)])

    def __getitem__(self, ij):
        i, j = ij
        return self.rows[i][j]

    def __mul__(self, other: TrigMatrix) -> TrigMatrix:
        n, m = self.shape
        m2, p = other.shape
        assert m == m2
        basis = self.rows[0][0].basis
        out = []
        for i in range(n):
            row = []
            for j in range(p):
                acc = Trig(basis)
                for k in range(m):
                    a, b = self.rows[i][k], other.rows[k][j]
                    if a.terms and b.terms:
                        acc = acc + a * b
                row.append(acc)
            out.append(row)
        return TrigMatrix(out)

    def __add__(self, other: TrigMatrix) -> TrigMatrix:
        pairs = zip(self.rows, other.rows, strict=True)
        return TrigMatrix([[a + b for a, b in zip(ra, rb, strict=True)] for ra, rb in pairs])

    def scale(self, c) -> TrigMatrix:
        return TrigMatrix([[e.scale(c) for e in row] for row in self.rows])

    def scale_trig(self, t: Trig) -> TrigMatrix:
        return TrigMatrix([[t * e for e in row] for row in self.rows])

    def T(self) -> TrigMatrix:
        n, m = self.shape
        return TrigMatrix([[self.rows[i][j] for i in range(n)] for j in range(m)])

    def block(self, r0, r1, c0, c1) -> TrigMatrix:
        return TrigMatrix([row[c0:c1] for row in self.rows[r0:r1]])

    def as_matrix(self, names: Sequence[sp.Expr] | None = None) -> sp.Matrix:
        return sp.Matrix([[e.as_expr(names) for e in row] for row in self.rows])


def determinant_and_adjugate(J: TrigMatrix) -> tuple[Trig, TrigMatrix]:
    """det J and adj J by cofactor expansion with shared minors (exact, n <= 6 or so)."""
    n = J.shape[0]
    basis = J[0, 0].basis
    memo: dict[tuple[tuple[int, ...], tuple[int, ...]], Trig] = {}

    def minor(rows: tuple[int, ...], cols: tuple[int, ...]) -> Trig:
        if not rows:
            return Trig.constant(basis, 1)
        key = (rows, cols)
        if key not in memo:
            r0, rest = rows[0], rows[1:]
            acc = Trig(basis)
            for k, c in enumerate(cols):
                a = J[r0, c]
                if a.terms:
                    term = a * minor(rest, cols[:k] + cols[k + 1 :])
                    acc = acc + term if k % 2 == 0 else acc - term
            memo[key] = acc
        return memo[key]

    every = tuple(range(n))
    det = minor(every, every)
    # adj J [j][i] = (-1)^(i+j) * minor without row i and column j
    adj = [
        [
            minor(every[:i] + every[i + 1 :], every[:j] + every[j + 1 :]).scale(
                basis.domain.convert(-1 if (i + j) % 2 else 1)
            )
            for i in range(n)
        ]
        for j in range(n)
    ]
    return det, TrigMatrix(adj)
