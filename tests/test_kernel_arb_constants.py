"""A compiled expression's constants do not depend on the working precision that compiled it.

Compiled functions are cached (per robot model), and the certificate (128 bits) and the local
statement (192 bits) share them; the balls a proof step prints must not depend on which ran first.
"""

import sympy as sp
from flint import arb, ctx

from fpc_verify.kernel.arb import compile_arb


def test_constants_are_rounded_independently_of_the_compiling_precision():
    x = sp.Symbol("x")
    exprs = [sp.pi * x + sp.Float("0.1") * x + sp.Rational(1, 3), sp.E * x**2]
    with ctx.workprec(192):
        f192 = compile_arb(exprs, [x])
    with ctx.workprec(128):
        f128 = compile_arb(exprs, [x])
        a, b = f192(arb(1)), f128(arb(1))
    for u, v in zip(a, b, strict=True):
        assert u.mid() == v.mid() and u.rad() == v.rad()
        assert u.contains(v) and v.contains(u)
