"""Taylor models in ball arithmetic: the enclosure engine of :mod:`.interval`.

A :class:`TM` on a box ``c + dz``, |dz_i| <= r_i, is a polynomial of degree <= k in dz with arb
coefficients plus a remainder bound R >= 0: at every point of the box the exact function lies
in P(dz) + [-R, R]. Arithmetic keeps the degree-<=k part and moves everything else into R,
bounded by magnitudes over the box. The dependency problem of naive interval arithmetic
(x - x != 0) thus only reaches the O(r^(k+1)) remainder: expressions with heavy cancellation,
like det(H - t J^T J) or the task-space C_x built through J^-1, are enclosed about as tightly as
their own Taylor polynomial.

Soundness rests on python-flint's arb (every ball operation is outward rounded) and on these
elementary bounds:
  * product: with S_m(a) = sum over monomials of degree m of |a_alpha| r^alpha, the dropped
    terms of P_a P_b are at most sum_{i + j > k} S_i(a) S_j(b); remainders add
    R_a |P_b| + |P_a| R_b + R_a R_b, where |P| <= |a_0| + sum_m S_m;
  * f(a0 + u) = sum_{m <= k} f^(m)(a0) u^m / m! + f^(k+1)(xi) u^(k+1) / (k+1)! with |u| <= U over
    the box and xi in a0 + [-U, U] (Taylor's theorem, Lagrange remainder); the coefficients and
    the bound of f^(k+1)/(k+1)! on that range come from arb power series (``arb_series``).
"""

from __future__ import annotations

from functools import cache, reduce
from itertools import combinations_with_replacement
from operator import add, mul, sub

from flint import arb, arb_series

_ZERO = arb(0)
_ONE = arb(1)


class Tables:
    """Monomials of degree <= k in d variables and their multiplication table."""

    def __init__(self, d: int, k: int):
        self.d, self.k = d, k
        monos = [(0,) * d]
        for m in range(1, k + 1):
            for combo in combinations_with_replacement(range(d), m):
                monos.append(tuple(combo.count(i) for i in range(d)))
        self.monos = monos
        self.index = {e: i for i, e in enumerate(monos)}
        self.deg = [sum(e) for e in monos]
        self.M = len(monos)
        self.var = [self.index[tuple(1 if j == i else 0 for j in range(d))] for i in range(d)]
        self.rows = []
        for ia, ea in enumerate(monos):
            row = []
            for ib, eb in enumerate(monos):
                if self.deg[ia] + self.deg[ib] <= k:
                    row.append((ib, self.index[tuple(x + y for x, y in zip(ea, eb, strict=True))]))
            self.rows.append(row)
        # Degree-2 structure for lower(): pure squares (per coordinate) and mixed pairs.
        self.square = [self.index[tuple(2 * x for x in monos[v])] for v in self.var if k > 1]
        self.mixed = [i for i, e in enumerate(monos) if self.deg[i] == 2 and max(e) == 1]

    @classmethod
    @cache
    def get(cls, d: int, k: int) -> Tables:
        """The tables of (d, k), built once."""
        return cls(d, k)


class Box:
    """The box of one evaluation: radii, their monomial products, the tables."""

    __slots__ = ("radii", "rpow", "tab")

    def __init__(self, radii: list[arb], k: int):
        self.radii = list(radii)
        self.tab = Tables.get(len(radii), k)
        # r^alpha = 1 * r_1^alpha_1 * r_2^alpha_2 ..., the factors with alpha_i = 0 skipped
        self.rpow = [
            reduce(mul, (r**x for r, x in zip(self.radii, e, strict=True) if x), _ONE)
            for e in self.tab.monos
        ]


class TM:
    """sum_alpha c_alpha dz^alpha (degree <= k) + [-R, R] over the box ``ctx``."""

    __slots__ = ("c", "R", "ctx", "_s", "_nz")

    def __init__(self, c, R, ctx: Box):
        self.c = c
        self.R = R  # arb ball; its upper endpoint bounds the remainder
        self.ctx = ctx
        self._s = None

    @staticmethod
    def variable(centre: float, index: int, ctx: Box) -> TM:
        c = [_ZERO] * ctx.tab.M
        c[0] = arb(centre)
        c[ctx.tab.var[index]] = _ONE
        return TM(c, _ZERO, ctx)

    @property
    def c0(self) -> arb:
        return self.c[0]

    def sums(self) -> list[arb]:
        """[|c_0|, S_1, ..., S_k]: magnitude of each degree's part over the box."""
        if self._s is None:
            deg = self.ctx.tab.deg
            rp = self.ctx.rpow
            self._nz = [i for i, c in enumerate(self.c) if not c.is_zero()]
            s = [_ZERO] * (self.ctx.tab.k + 1)
            for i in self._nz:  # i = 0 gives s[0] = 0 + |c_0| * 1 = |c_0| exactly
                s[deg[i]] = s[deg[i]] + self.c[i].abs_upper() * rp[i]
            self._s = s
        return self._s

    def bound(self) -> arb:
        """|f| over the box: |P| + R."""
        return reduce(add, self.sums(), self.R)  # R + |c_0| + S_1 + ... in this order

    def __add__(self, o):
        if isinstance(o, TM):
            return TM([a + b for a, b in zip(self.c, o.c, strict=True)], self.R + o.R, self.ctx)
        c = list(self.c)
        c[0] = c[0] + o
        return TM(c, self.R, self.ctx)

    __radd__ = __add__

    def __sub__(self, o):
        return self + (-o)  # negation is exact, so a + (-b) is the ball a - b

    def __rsub__(self, o):
        return -self + o

    def __neg__(self):
        return TM([-a for a in self.c], self.R, self.ctx)

    def _scale(self, s):
        if not isinstance(s, arb):
            s = arb(s)  # an int or float constant: exact
        if s.is_zero():
            return _ZERO
        return TM([a * s for a in self.c], self.R * s.abs_upper(), self.ctx)

    def __mul__(self, o):
        if not isinstance(o, TM):
            return self._scale(o)
        tab = self.ctx.tab
        sa, sb = self.sums(), o.sums()  # and _nz, the indices of the nonzero coefficients
        a, b, na, nb = self.c, o.c, self._nz, o._nz
        if len(na) > len(nb):
            a, b, na, nb = b, a, nb, na
        c = [_ZERO] * tab.M
        rows, bset = tab.rows, set(nb)
        for ia in na:
            ca = a[ia]
            for ib, ic in rows[ia]:
                if ib in bset:
                    c[ic] = c[ic] + ca * b[ib]
        k = tab.k
        R = reduce(
            add, (sa[i] * sb[j] for i in range(1, k + 1) for j in range(k + 1 - i, k + 1)), _ZERO
        )
        Ra, Rb = self.R, o.R
        if not (Ra.is_zero() and Rb.is_zero()):
            Pa = sum(sa[1:], sa[0])
            Pb = sum(sb[1:], sb[0])
            R = R + Ra * Pb + Pa * Rb + Ra * Rb
        return TM(c, R, self.ctx)

    __rmul__ = __mul__

    def compose(self, f) -> TM:
        """f(self) for an arb_series method name ``f`` ("sin", "cos", "exp", ...)."""
        k = self.ctx.tab.k
        c0 = self.c[0]
        u = TM([_ZERO] + self.c[1:], self.R, self.ctx)
        U = u.bound()
        if not U.is_finite():
            return TM([arb("nan")] * len(self.c), arb("inf"), self.ctx)
        rng = c0 + arb(0, U.upper())
        coef = _series(f, c0, k + 1)
        rem = _series(f, rng, k + 2)[k + 1]
        out = TM([coef[0]] + [_ZERO] * (len(self.c) - 1), _ZERO, self.ctx)
        power = u
        for m in range(1, k + 1):
            out = out + power._scale(coef[m])
            if m < k:
                power = power * u
        return TM(out.c, out.R + rem.abs_upper() * U ** (k + 1), self.ctx)

    def reciprocal(self) -> TM:
        return self.compose("inv")

    def __truediv__(self, o):
        if isinstance(o, TM):
            return self * o.reciprocal()
        return self._scale(_ONE / o)

    def __rtruediv__(self, o):
        return self.reciprocal()._scale(o)

    def __pow__(self, n):
        if not isinstance(n, int) or n < 0:  # 1 / x^n is compiled as such (kernel.arb._ipow)
            raise TypeError("TM ** needs a nonnegative integer exponent")
        if n == 0:
            return TM([_ONE] + [_ZERO] * (len(self.c) - 1), _ZERO, self.ctx)
        out, base = None, self
        while n:
            if n & 1:
                out = base if out is None else out * base
            n >>= 1
            if n:
                base = base * base
        return out

    def range(self) -> arb:
        """An enclosure of the function over the box."""
        return self.c[0] + arb(0, (self.bound() - self.sums()[0]).upper())

    def lower(self) -> arb:
        """A lower bound of the function over the box (use the ball's lower endpoint).

        Each coordinate's part c_i t + c_ii t^2 is minimised exactly over |t| <= r_i; mixed
        quadratic terms count at -|c_ij| r_i r_j, terms of degree >= 3 at -S_m, the remainder
        at -R.
        """
        tab = self.ctx.tab
        rad, rp, c = self.ctx.radii, self.ctx.rpow, self.c
        lo = reduce(sub, (c[idx].abs_upper() * rp[idx] for idx in tab.mixed), c[0] - self.R)
        lo = reduce(sub, self.sums()[3:], lo)
        for i in range(tab.d):
            b = c[tab.var[i]]
            a = c[tab.square[i]] if tab.k >= 2 else _ZERO
            ri = rad[i]
            mb = b.abs_upper()
            edge = a.lower().min(_ZERO) * ri * ri - mb * ri  # valid for any sign of a
            if a > 0:
                if mb >= 2 * a * ri:  # vertex outside: the minimum is at an endpoint
                    edge = a * ri * ri - mb * ri
                else:
                    edge = edge.max(-(b * b) / (4 * a))
            lo = lo + edge
        return lo


def _series(f: str, x: arb, n: int) -> list[arb]:
    """Taylor coefficients f^(m)(x) / m!, m < n, enclosing all points of the ball x."""
    s = arb_series([x, 1], prec=n)
    try:
        out = 1 / s if f == "inv" else getattr(s, f)()
    except (ValueError, ZeroDivisionError):  # e.g. 1/x on a range containing 0
        return [arb("nan")] * n
    co = out.coeffs()
    return co + [_ZERO] * (n - len(co))


def restrict(z: list, n: int, k: int) -> list:
    """Degree-``k`` TMs of the first ``n`` variables alone, on the same box."""
    if not z or not isinstance(z[0], TM):
        return z[:n]
    ctx = Box(z[0].ctx.radii[:n], k)
    return [TM.variable(z[i].c[0], i, ctx) for i in range(n)]


@cache
def _plan(src: Tables, dst: Tables) -> list[tuple[int, int]]:
    """(index in src, index in dst) of every monomial of src that dst keeps."""
    pad = (0,) * (dst.d - src.d)
    return [(i, dst.index[e + pad]) for i, e in enumerate(src.monos) if src.deg[i] <= dst.k]


def promote(x, full):
    """A TM of the first variables, re-expressed (and truncated) on the box of TM ``full``."""
    if not isinstance(x, TM) or not isinstance(full, TM):
        return x
    dst = full.ctx.tab
    R = reduce(add, x.sums()[dst.k + 1 :], x.R)  # the dropped degrees move into the remainder
    c = [_ZERO] * dst.M
    for i, j in _plan(x.ctx.tab, dst):
        c[j] = x.c[i]
    return TM(c, R, full.ctx)
