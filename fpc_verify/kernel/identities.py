"""Exact identity checking for expressions in sin/cos of joint angles, velocities and parameters.

An expression (or matrix) is mapped into a polynomial ring over QQ (python-flint ``fmpq_mpoly``):

* ``sin(q)``, ``cos(q)`` of a symbol become generators ``s_q``, ``c_q``; trigonometric functions of
  integer combinations ``n1 q1 + n2 q2 + r pi`` are expanded in the ring (de Moivre), so
  ``sin(q1 + q2)`` never needs ``expand_trig``;
* ``sqrt(R)`` of a polynomial becomes a generator ``g`` with the rule ``g**2 = R``;
* any other atom (undefined functions and their derivatives, integrals, ``Abs``, ``exp`` ...) is an
  independent generator;
* floats are read as the exact rationals they print as, and the result says so.

The expression is a quotient ``N/D``; it is identically zero where ``D != 0`` exactly when ``N``
reduces to 0 modulo the rules (``s_i**2 + c_i**2 - 1`` and ``g**2 - R``). Those rules have pairwise
coprime leading monomials under the lex order used, so they are a Groebner basis and the reduced
form is unique: reduction to 0 is a proof. A nonzero reduced form is only a candidate: the verdict
``refuted`` needs a concrete point where the *original* expression, evaluated in ball arithmetic
(python-flint ``arb``), excludes 0. Angles of witness points are ``q = 2 atan(t)`` with rational
``t``, so ``sin q``, ``cos q`` are exact rationals and the ring value is exact as well. A float spot
check is never a proof, and ``simplify`` is never used.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from fractions import Fraction

import flint
import sympy as sp
from sympy.core.function import AppliedUndef

from fpc_verify.kernel.arb import NoBallRule, compile_expr
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED

# --------------------------------------------------------------------------------------------
# Ball arithmetic evaluation of sympy expressions (rigorous enclosures).
# --------------------------------------------------------------------------------------------


@contextmanager
def arb_precision(bits: int = 128):
    """Temporarily raise python-flint's working precision."""
    old = flint.ctx.prec
    flint.ctx.prec = bits
    try:
        yield
    finally:
        flint.ctx.prec = old


def to_arb(value) -> flint.arb:
    """An exact rational (or int) as an arb ball; floats are taken as their exact binary value."""
    if isinstance(value, flint.arb):
        return value
    if isinstance(value, int):
        return flint.arb(value)
    if isinstance(value, float):
        return flint.arb(value)
    if isinstance(value, Fraction):
        return flint.arb(flint.fmpq(value.numerator, value.denominator))
    value = sp.sympify(value)
    if value.is_Rational:
        return flint.arb(flint.fmpq(int(value.p), int(value.q)))
    return arb_compile(value, [])()  # an exact irrational constant such as 2*sqrt(2)


#: The expression cannot be enclosed (the one compiler's error, :mod:`fpc_verify.kernel.arb`).
ArbUndefined = NoBallRule


def arb_compile(expr: sp.Basic, args: Sequence[sp.Basic]) -> Callable[..., flint.arb]:
    """Compile ``expr`` once into ``f(*balls) -> arb`` enclosing its value over the balls.

    ``args`` are the symbols (or atoms, e.g. applied undefined functions) given values at call
    time. The package's one compiler (:func:`fpc_verify.kernel.arb.compile_expr`): a function
    class with a static ``arb_eval(*balls)`` method (e.g. a concrete saturation) is evaluated
    by that method. The enclosure is rigorous: the true value lies in the ball.
    """
    return compile_expr(expr, args)


# --------------------------------------------------------------------------------------------
# The polynomial ring.
# --------------------------------------------------------------------------------------------


@dataclass
class Frac:
    """``num / den`` with num, den in the ring (den never identically zero)."""

    num: flint.fmpq_mpoly
    den: flint.fmpq_mpoly


def _linear_trig_argument(arg: sp.Expr):
    """``arg = sum n_i q_i + r*pi`` with integer n_i, rational r: ``({q_i: n_i}, r)``, else None."""
    coeffs: dict[sp.Symbol, int] = {}
    r = sp.Integer(0)
    for term in sp.Add.make_args(sp.expand(arg)):
        c, rest = term.as_coeff_Mul()
        if rest == 1:
            return None  # a constant without pi: sin(q + 1/2) stays an opaque atom
        if rest is sp.pi and c.is_Rational:
            r += c
        elif rest.is_Symbol and c.is_Integer:
            coeffs[rest] = coeffs.get(rest, 0) + int(c)
        else:
            return None
    return coeffs, r


class TrigRing:
    """A polynomial ring over QQ holding a set of sympy expressions, with reduction rules.

    Parameters
    ----------
    exprs
        Expressions (or matrices) whose atoms define the generators.
    extra
        Symbols to include as generators even if absent (e.g. velocities for a quadratic form).
    """

    def __init__(self, exprs: Sequence[sp.Basic], extra: Sequence[sp.Symbol] = ()):
        self.notes: list[str] = []
        self._sqrt: dict[sp.Expr, int] = {}  # radicand -> generator index
        self._angle: dict[sp.Symbol, tuple[int, int]] = {}  # angle symbol -> (s, c)
        self._plain: dict[sp.Basic, int] = {}  # symbols and opaque atoms
        self._trig_const: dict[sp.Expr, tuple[sp.Expr, sp.Expr]] = {}
        self._floats: dict[sp.Float, sp.Rational] = {}
        order: list[tuple[str, object]] = []
        self._order = order
        for e in exprs:
            self._discover(sp.sympify(e))
        for s in extra:
            self._want_plain(s)
        names = [f"g{i}" for i in range(len(order))]
        kinds = [k for k, _ in order]
        # lex with sqrt generators first, then s, then c, then the rest (see module docstring).
        rank = {"sqrt": 0, "s": 1, "c": 2, "plain": 3}
        perm = sorted(range(len(order)), key=lambda i: (rank[kinds[i]], i))
        self._pos = {old: new for new, old in enumerate(perm)}
        self.ctx = flint.fmpq_mpoly_ctx.get(tuple(names[: len(order)]) or ("g0",), "lex")
        self._gens = self.ctx.gens()
        self.labels = [""] * len(order)
        for old, (kind, obj) in enumerate(order):
            self.labels[self._pos[old]] = (
                f"sqrt({sp.sstr(obj)})"
                if kind == "sqrt"
                else f"{kind}({obj})"
                if kind in "sc"
                else sp.sstr(obj)
            )
        self._rules: list[flint.fmpq_mpoly] = []
        self._memo: dict[sp.Basic, Frac] = {}
        sqrt_rules = []
        for rad, i in self._sqrt.items():
            R = self._convert(rad)
            if R.den.is_constant():
                g = self.gen(i)
                sqrt_rules.append((self._pos[i], g**2 - R.num * (1 / R.den.leading_coefficient())))
        for _, rule in sorted(sqrt_rules, key=lambda t: t[0]):
            self._rules.append(rule)
        for s, c in self._angle.values():
            self._rules.append(self.gen(s) ** 2 + self.gen(c) ** 2 - 1)

    # -- discovery ---------------------------------------------------------------------------
    def _add(self, kind: str, obj) -> int:
        self._order.append((kind, obj))
        return len(self._order) - 1

    def _want_plain(self, atom: sp.Basic) -> None:
        if atom not in self._plain:
            self._plain[atom] = self._add("plain", atom)

    def _want_angle(self, q: sp.Symbol) -> None:
        if q not in self._angle:
            self._angle[q] = (self._add("s", q), self._add("c", q))

    def _discover(self, e: sp.Basic) -> None:
        if isinstance(e, sp.MatrixBase):
            for v in e:
                self._discover(v)
            return
        if e.is_Rational:
            return
        if e.is_Float:
            self._floats.setdefault(e, sp.nsimplify(e, rational=True))
            return
        if e.is_Symbol or e.is_NumberSymbol:
            self._want_plain(e)
        elif e.is_Add or e.is_Mul:
            for a in e.args:
                self._discover(a)
        elif e.is_Pow:
            x = e.exp
            if x.is_Integer:
                self._discover(e.base)
            elif x.is_Rational and x.q == 2:
                if e.base not in self._sqrt:
                    self._sqrt[e.base] = self._add("sqrt", e.base)
                self._discover(e.base)
            else:
                self._want_plain(e)
        elif isinstance(e, (sp.sin, sp.cos, sp.tan)):
            lin = _linear_trig_argument(e.args[0])
            if lin is None:
                self._want_plain(e)
                return
            coeffs, r = lin
            for q in coeffs:
                self._want_angle(q)
            if r != 0:
                cr, sr = sp.cos(r * sp.pi), sp.sin(r * sp.pi)
                self._trig_const[r] = (cr, sr)
                self._discover(cr)
                self._discover(sr)
        else:
            self._want_plain(e)

    # -- conversion --------------------------------------------------------------------------
    def gen(self, old_index: int) -> flint.fmpq_mpoly:
        return self._gens[self._pos[old_index]]

    def _const(self, c) -> Frac:
        one = self.ctx.constant(1)
        return Frac(self.ctx.constant(flint.fmpq(int(c.p), int(c.q))), one)

    @staticmethod
    def add(a: Frac, b: Frac) -> Frac:
        if a.den == b.den:
            return Frac(a.num + b.num, a.den)
        if a.den.is_constant() or b.den.is_constant():
            return Frac(a.num * b.den + b.num * a.den, a.den * b.den)
        g = a.den.gcd(b.den)
        ad, bd = a.den / g, b.den / g
        return Frac(a.num * bd + b.num * ad, ad * b.den)

    @staticmethod
    def mul(a: Frac, b: Frac) -> Frac:
        return Frac(a.num * b.num, a.den * b.den)

    @staticmethod
    def power(a: Frac, n: int) -> Frac:
        return Frac(a.num**n, a.den**n) if n >= 0 else Frac(a.den ** (-n), a.num ** (-n))

    def _exp_i(self, arg: sp.Expr) -> tuple[Frac, Frac]:
        """(cos arg, sin arg) for a linear trig argument, by de Moivre in the ring."""
        coeffs, r = _linear_trig_argument(arg)
        one = self._const(sp.Integer(1))
        re, im = one, self._const(sp.Integer(0))
        if r != 0:
            cr, sr = self._trig_const[r]
            re, im = self._convert(cr), self._convert(sr)
        for q, n in coeffs.items():
            s_i, c_i = self._angle[q]
            c = Frac(self.gen(c_i), one.den)
            s = Frac(self.gen(s_i) * (1 if n > 0 else -1), one.den)
            for _ in range(abs(n)):
                re, im = (
                    self.add(self.mul(re, c), self.mul(Frac(-s.num, s.den), im)),
                    self.add(self.mul(im, c), self.mul(re, s)),
                )
        return re, im

    def _convert(self, e: sp.Basic) -> Frac:
        hit = self._memo.get(e)
        if hit is not None:
            return hit
        one = self.ctx.constant(1)
        if e.is_Rational:
            out = self._const(e)
        elif e.is_Float:
            out = self._const(self._floats[e])
        elif e in self._plain:
            out = Frac(self.gen(self._plain[e]), one)
        elif e.is_Add:
            out = self._convert(e.args[0])
            for a in e.args[1:]:
                out = self.add(out, self._convert(a))
        elif e.is_Mul:
            out = self._convert(e.args[0])
            for a in e.args[1:]:
                out = self.mul(out, self._convert(a))
        elif e.is_Pow and e.exp.is_Integer:
            out = self.power(self._convert(e.base), int(e.exp))
        elif e.is_Pow and e.base in self._sqrt:
            g = Frac(self.gen(self._sqrt[e.base]), one)
            out = self.power(g, int(e.exp * 2))
        elif isinstance(e, (sp.sin, sp.cos, sp.tan)):
            c, s = self._exp_i(e.args[0])
            out = (
                s
                if isinstance(e, sp.sin)
                else c
                if isinstance(e, sp.cos)
                else self.mul(s, Frac(c.den, c.num))
            )
        else:
            raise KeyError(f"atom not registered: {e}")
        self._memo[e] = out
        return out

    def frac(self, e: sp.Basic) -> Frac:
        """The ring fraction of a scalar expression (registered at construction)."""
        return self._convert(sp.sympify(e))

    def reduce(self, p: flint.fmpq_mpoly) -> flint.fmpq_mpoly:
        """Normal form modulo the rules (sqrt rules first, then s^2 + c^2 - 1)."""
        for rule in self._rules:
            if p.is_zero():
                break
            _, p = divmod(p, rule)
        return p

    def time_derivative(
        self, p: flint.fmpq_mpoly, rates: Mapping[sp.Symbol, sp.Symbol]
    ) -> flint.fmpq_mpoly:
        """d/dt of a polynomial whose angles and plain symbols move at ``rates`` (e.g. q -> qd)."""
        out = self.ctx.constant(0)
        for q, qd in rates.items():
            rate = self.gen(self._plain[qd])
            if q in self._angle:
                si, ci = (self._pos[i] for i in self._angle[q])
                s, c = self._gens[si], self._gens[ci]
                out += rate * (c * p.derivative(si) - s * p.derivative(ci))
            if q in self._plain:
                out += rate * p.derivative(self._pos[self._plain[q]])
        return out

    @property
    def angles(self) -> tuple[sp.Symbol, ...]:
        return tuple(self._angle)

    @property
    def has_radicals(self) -> bool:
        return bool(self._sqrt)

    @property
    def opaque_atoms(self) -> tuple[sp.Basic, ...]:
        """Generators that are not symbols: their relations (if any) are not used."""
        return tuple(a for a in self._plain if not a.is_Symbol)

    def float_notes(self) -> list[str]:
        return [
            f"float {sp.sstr(f)} read as the exact rational {v}" for f, v in self._floats.items()
        ]

    def point_values(
        self, values: Mapping[sp.Basic, sp.Rational], tvals: Mapping[sp.Symbol, sp.Rational]
    ):
        """Exact generator values: plain atoms from ``values``, angles 2 atan(t) from ``tvals``."""
        vals = [flint.fmpq(0)] * len(self._order)
        for q, (si, ci) in self._angle.items():
            t = sp.Rational(tvals[q])
            vals[self._pos[si]] = _fmpq(2 * t / (1 + t**2))
            vals[self._pos[ci]] = _fmpq((1 - t**2) / (1 + t**2))
        for a, i in self._plain.items():
            if a in values:
                vals[self._pos[i]] = _fmpq(values[a])
            elif a in tvals:
                return None  # a bare angle 2 atan(t) is irrational: no exact ring value
        return vals


def _fmpq(r) -> flint.fmpq:
    r = sp.Rational(r)
    return flint.fmpq(int(r.p), int(r.q))


# --------------------------------------------------------------------------------------------
# Results and the checker.
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class IdentityResult:
    """Verdict on "expression == 0 identically".

    ``status`` is ``proved`` (reduced to 0 exactly), ``refuted`` (``witness`` is a point where the
    ball enclosure ``value`` of the original expression excludes 0) or ``not refuted`` (reduced
    form nonzero but no witness found: relations between opaque atoms may exist).
    """

    status: str
    evidence: str
    witness: dict[str, str] | None = None
    value: str | None = None
    entry: tuple[int, int] | None = None
    notes: tuple[str, ...] = field(default=())
    terms: int = 0

    def to_dict(self) -> dict:
        return {
            "status": self.status,
            "evidence": self.evidence,
            "witness": self.witness,
            "value": self.value,
            "entry": list(self.entry) if self.entry else None,
            "notes": list(self.notes),
        }


Sampler = Callable[[random.Random], dict[sp.Basic, sp.Rational]]


def _rand_rational(rng: random.Random, lo=-2, hi=2) -> sp.Rational:
    den = rng.choice((2, 3, 5, 7, 11))
    return sp.Rational(rng.randint(lo * den, hi * den), den)


def _default_values(atoms, rng: random.Random) -> dict:
    vals = {}
    for a in atoms:
        v = _rand_rational(rng)
        if getattr(a, "is_positive", False) or getattr(a, "is_nonnegative", False):
            v = abs(v) + sp.Rational(1, 3)
        vals[a] = v
    return vals


def find_witness(
    exprs: Sequence[sp.Expr],
    ring: TrigRing | None = None,
    sampler: Sampler | None = None,
    tries: int = 12,
    seed: int = 0,
    angles: Sequence[sp.Symbol] = (),
):
    """A point where some expression of ``exprs`` is provably nonzero (ball excludes 0).

    Returns ``(index, point, ball)`` or None. Angles (symbols inside sin/cos) are set to
    ``2 atan(t)`` with rational ``t``; other atoms come from ``sampler`` or random rationals.
    Atoms without a ball evaluation (undefined functions) get independent values: a concrete
    choice for an arbitrary function.
    """
    rng = random.Random(seed)
    angles = tuple(angles) or (ring.angles if ring else ())
    free = set()
    for e in exprs:
        free |= e.free_symbols
        free |= {a for a in e.atoms(AppliedUndef) if not hasattr(type(a), "arb_eval")}
        free |= e.atoms(sp.Derivative) | e.atoms(sp.Integral)
    free -= set(angles)
    free_list = sorted(free, key=sp.default_sort_key)
    args = list(angles) + free_list
    with arb_precision(192):
        funcs = []
        for e in exprs:
            try:
                funcs.append(arb_compile(e, args))
            except ArbUndefined:
                funcs.append(None)
        for _ in range(tries):
            tvals = {q: _rand_rational(rng, -3, 3) for q in angles}
            vals = _default_values(free_list, rng)
            if sampler is not None:
                vals.update(sampler(rng))
            balls = [2 * to_arb(tvals[q]).atan() for q in angles] + [
                to_arb(vals[a]) for a in free_list
            ]
            for k, f in enumerate(funcs):
                if f is None:
                    continue
                try:
                    ball = f(*balls)
                except (ArbUndefined, ZeroDivisionError, ValueError):
                    continue
                if ball.is_finite() and not ball.contains(0):
                    point = {str(q): f"2*atan({tvals[q]})" for q in angles}
                    point |= {sp.sstr(a): str(vals[a]) for a in free_list if a in e_atoms(exprs[k])}
                    return k, point, ball, tvals, vals
    return None


def e_atoms(e: sp.Basic) -> set:
    return e.free_symbols | e.atoms(AppliedUndef) | e.atoms(sp.Derivative) | e.atoms(sp.Integral)


def rationalize_floats(e: sp.Basic) -> tuple[sp.Basic, list[str]]:
    """Replace every Float by the rational it prints as; the notes say which."""
    floats = (
        e.atoms(sp.Float)
        if not isinstance(e, sp.MatrixBase)
        else set().union(*(v.atoms(sp.Float) for v in e))
    )
    sub = {f: sp.nsimplify(f, rational=True) for f in floats}
    notes = [f"float {sp.sstr(f)} read as the exact rational {v}" for f, v in sub.items()]
    return (e.xreplace(sub) if sub else e), notes


def check_identity(
    expr: sp.Basic | sp.MatrixBase,
    *,
    sampler: Sampler | None = None,
    name: str = "expression",
    extra: Sequence[sp.Symbol] = (),
    tries: int = 12,
) -> IdentityResult:
    """Decide exactly whether ``expr`` (a scalar or matrix) is identically zero.

    Parameters
    ----------
    expr
        sympy expression or matrix in sin/cos of angles, other symbols and opaque atoms.
    sampler
        ``rng -> {atom: rational}`` for witness points (e.g. positive gains, PD matrices).
    name
        Used in the evidence text.

    Returns
    -------
    IdentityResult
    """
    expr, notes = rationalize_floats(
        sp.sympify(expr) if not isinstance(expr, sp.MatrixBase) else expr
    )
    entries = list(expr) if isinstance(expr, sp.MatrixBase) else [expr]
    shape = expr.shape if isinstance(expr, sp.MatrixBase) else (1, 1)
    ring = TrigRing(entries, extra)
    nonzero: list[int] = []
    terms = 0
    for k, e in enumerate(entries):
        if e == 0:
            continue
        f = ring.frac(e)
        if ring.reduce(f.den).is_zero():
            return IdentityResult(
                NOT_REFUTED, f"{name}: a denominator vanishes identically", notes=tuple(notes)
            )
        r = ring.reduce(f.num)
        terms = max(terms, len(r))
        if not r.is_zero():
            nonzero.append(k)
    if not nonzero:
        how = "reduced to 0 exactly modulo s^2 + c^2 = 1" if ring.angles else "reduced to 0 exactly"
        if ring.opaque_atoms:
            how += f" (with {len(ring.opaque_atoms)} opaque atoms as free generators)"
        return IdentityResult(PROVED, f"{name} == 0: {how}", notes=tuple(notes))
    bad = [entries[k] for k in nonzero]
    hit = find_witness(bad, ring, sampler=sampler, tries=tries)
    if hit is None:
        return IdentityResult(
            NOT_REFUTED,
            f"{name}: reduced form is nonzero in {len(nonzero)} entr(y/ies), but no point with a "
            f"provably nonzero value was found in {tries} tries",
            notes=tuple(notes),
            terms=terms,
        )
    k, point, ball, tvals, vals = hit
    idx = divmod(nonzero[k], shape[1])
    where = f" entry {idx}" if isinstance(expr, sp.MatrixBase) else ""
    pt = ", ".join(f"{a} = {v}" for a, v in point.items())
    exact = _exact_value(ring, entries[nonzero[k]], tvals, vals)
    shown = exact if exact is not None else fmt_ball(ball)
    return IdentityResult(
        REFUTED,
        f"{name}{where} = {shown} != 0 at {pt}",
        witness=point,
        value=shown,
        entry=idx if isinstance(expr, sp.MatrixBase) else None,
        notes=tuple(notes),
        terms=terms,
    )


def fmt_ball(ball: flint.arb, digits: int = 8) -> str:
    """A ball as ``mid (+- radius)``; the radius is a rigorous error bound."""
    if ball.rad() == 0:
        return ball.mid().str(digits, radius=False)
    rad = float(ball.rad().str(3, radius=False)) * 1.01
    return f"{ball.mid().str(digits, radius=False)} (+- {rad:.1e})"


def _exact_value(ring: TrigRing, e: sp.Expr, tvals, vals) -> str | None:
    """The exact rational value at a witness point when every generator has a rational value."""
    if ring.has_radicals or any(a not in vals for a in ring.opaque_atoms):
        return None
    pv = ring.point_values(vals, tvals)
    if pv is None:
        return None
    try:
        f = ring.frac(e)
        num, den = ring.reduce(f.num)(*pv), ring.reduce(f.den)(*pv)
    except (ZeroDivisionError, ValueError, TypeError):
        return None
    if den == 0:
        return None
    return f"{num / den} (exact)"


def is_identically_zero(expr: sp.Basic | sp.MatrixBase) -> bool:
    """True when :func:`check_identity` proves ``expr == 0``."""
    return check_identity(expr).status == PROVED
