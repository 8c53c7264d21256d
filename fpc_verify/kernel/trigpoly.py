"""Exact trigonometric polynomials: the algebra behind the SOS certificates of :mod:`.sdp`.

A polynomial in s_i = sin q_i, c_i = cos q_i with rational (python-flint ``fmpq``) coefficients is
a dict {exponents (s1, c1, s2, c2, ...): coefficient}. Normal forms modulo the circle ideal
(c_i^2 -> 1 - s_i^2; the generators s_i^2 + c_i^2 - 1 have coprime leading terms c_i^2, so they
are a Groebner basis and the normal form is unique) make "identity on the torus" an exact
comparison of dicts. Joint ranges become rational half-planes checked in arb, and positive
semidefiniteness of rational matrices is decided by an exact LDL^T.
"""

from __future__ import annotations

import math
from fractions import Fraction
from itertools import product

import sympy as sp
from flint import arb, fmpq

from fpc_verify.kernel.arb import rational_ball as exact_arb

Poly = dict  # exponent tuple (s1, c1, s2, c2, ...) -> fmpq


def _q(x) -> fmpq:
    """The exact rational of a float, int or decimal string (e.g. a witness's "3/7")."""
    f = Fraction(x)
    return fmpq(f.numerator, f.denominator)


def trig_poly(expr: sp.Expr, q, n: int) -> Poly | None:
    """``expr`` as an exact polynomial in (s_i, c_i), or None if it is not one."""
    s = sp.symbols(f"s1:{n + 1}")
    c = sp.symbols(f"c1:{n + 1}")
    e = sp.expand(sp.expand_trig(sp.sympify(expr)))
    e = e.subs({sp.sin(qi): si for qi, si in zip(q, s, strict=True)})
    e = e.subs({sp.cos(qi): ci for qi, ci in zip(q, c, strict=True)})
    gens = [v for pair in zip(s, c, strict=True) for v in pair]
    try:
        P = sp.Poly(sp.expand(e), *gens, domain="QQ")
    except (sp.PolynomialError, sp.CoercionFailed, sp.GeneratorsNeeded):
        return None
    if P.free_symbols - set(gens):
        return None
    return {tuple(mon): fmpq(int(co.p), int(co.q)) for mon, co in P.terms()}  # co: Rational


def nf(p: Poly, n: int) -> Poly:
    """Normal form modulo c_i^2 = 1 - s_i^2 (every c_i to power <= 1)."""
    out: Poly = {}
    for mon, co in p.items():
        ks = [mon[2 * i + 1] // 2 for i in range(n)]  # c_i^(2k + r) = c_i^r (1 - s_i^2)^k
        for js in product(*(range(k + 1) for k in ks)):
            m = [x + 2 * js[i // 2] if i % 2 == 0 else x % 2 for i, x in enumerate(mon)]
            cf = co * math.prod(math.comb(k, j) * (-1) ** j for k, j in zip(ks, js, strict=True))
            t = tuple(m)
            out[t] = out.get(t, fmpq(0)) + cf
    return {m: c for m, c in out.items() if c != 0}


def _mul(a: Poly, b: Poly) -> Poly:
    out: Poly = {}
    for ma, ca in a.items():
        for mb, cb in b.items():
            m = tuple(x + y for x, y in zip(ma, mb, strict=True))
            out[m] = out.get(m, fmpq(0)) + ca * cb
    return out


def _add(a: Poly, b: Poly, s=1) -> Poly:
    out = dict(a)
    for m, c in b.items():
        out[m] = out.get(m, fmpq(0)) + c * s
    return {m: c for m, c in out.items() if c != 0}


def arc_ok(arc: dict, lo: float, hi: float) -> bool:
    """In arb: the arc [lo, hi] lies in {a cos + b sin >= gamma} (see module docstring)."""
    a, b, g = (exact_arb(Fraction(arc[k])) for k in ("a", "b", "gamma"))
    if not (a * a + b * b > 0):
        return False
    m = arb.atan2(b, a)
    two_pi = 2 * arb.pi()
    mid = arb((lo + hi) / 2)
    k = round(float(((mid - m) / two_pi).mid()))
    m = m + k * two_pi
    L, H = arb(lo), arb(hi)
    inside = bool(m > L) and bool(m < H) and bool(H - m < arb.pi()) and bool(m - L < arb.pi())
    ends = all(bool(a * x.cos() + b * x.sin() >= g) for x in (L, H))
    return inside and ends


def _gram_poly(G: list[list[fmpq]], basis, n: int) -> list[list[Poly]]:
    """(I_n (x) z)^T G (I_n (x) z), entry (a, b) = sum_kl G[aN + k][bN + l] z_k z_l."""
    N = len(basis)

    def entry(a: int, b: int) -> Poly:
        p: Poly = {}
        for k in range(N):
            for l in range(N):
                m = tuple(x + y for x, y in zip(basis[k], basis[l], strict=True))
                p[m] = p.get(m, fmpq(0)) + G[a * N + k][b * N + l]
        return nf(p, n)

    return [[entry(a, b) for b in range(n)] for a in range(n)]


def _arc_poly(arc: dict, i: int, n: int) -> Poly:
    """a c_i + b s_i - gamma, the arc constraint of joint i as a polynomial."""
    c_i, s_i, one = (tuple(int(j == k) for j in range(2 * n)) for k in (2 * i + 1, 2 * i, None))
    return {
        c_i: _q(arc["a"]),
        s_i: _q(arc["b"]),
        one: -_q(arc["gamma"]),
    }


def ldl_psd(G: list[list[fmpq]]) -> bool:
    """Exact test that the symmetric rational matrix G is positive semidefinite (LDL^T)."""
    n = len(G)
    M = [list(r) for r in G]
    if any(M[i][j] != M[j][i] for i in range(n) for j in range(n)):
        return False
    for k in range(n):
        p = M[k][k]
        if p < 0:
            return False
        if p == 0:
            if any(M[k][j] != 0 for j in range(k, n)):
                return False
            continue
        for i in range(k + 1, n):
            f = M[i][k] / p
            if f == 0:
                continue
            for j in range(k + 1, n):
                M[i][j] -= f * M[k][j]
    return True
