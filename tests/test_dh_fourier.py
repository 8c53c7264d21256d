"""The exact Fourier arithmetic behind the DH/URDF chain model (fpc_verify/model/fourier.py)."""

from __future__ import annotations

import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from fpc_verify.model.fourier import Basis, Trig, TrigMatrix, determinant_and_adjugate

q1, q2, a = sp.symbols("q1 q2 a", real=True)
C = sp.Rational(157079632679, 10**11)  # a URDF's rpy, kept exact inside the arguments

WAVES = [sp.sin(q1), sp.cos(q2), sp.cos(q1 + q2), sp.sin(q2 - C), sp.cos(C), q2]
terms = st.lists(
    st.tuples(st.integers(-3, 3), st.sampled_from(WAVES), st.sampled_from(WAVES)), max_size=4
)


def _expr(ts):
    return sp.Add(*(sp.Rational(k, 2) * u * v * (1 + a) for k, u, v in ts))


def _same(e, f):
    pt = {q1: sp.Rational(3, 7), q2: sp.Rational(-5, 11), a: sp.Rational(2, 3)}
    return abs(sp.N((e - f).xreplace(pt), 40)) < 1e-35


@settings(max_examples=40, deadline=None)
@given(terms, terms)
def test_product_and_derivative_are_exact(ta, tb):
    ea, eb = _expr(ta), _expr(tb)
    basis = Basis.for_expressions([ea, eb], angles=[q1, q2])
    A, B = basis.convert(ea), basis.convert(eb)
    assert _same((A * B).as_expr(), ea * eb)
    assert _same((A + B).as_expr(), ea + eb)
    for x in (q1, q2, a):
        assert _same(A.diff(x).as_expr(), sp.diff(ea, x))


def test_canonical_form_sin2_plus_cos2():
    e = sp.sin(q1 + C) ** 2 + sp.cos(q1 + C) ** 2 - 1
    basis = Basis.for_expressions([e], angles=[q1])
    assert basis.convert(e).is_zero()


def test_determinant_and_adjugate():
    M = sp.Matrix([[sp.cos(q1), sp.sin(q2)], [a * sp.sin(q1 + q2), sp.cos(q2 - C)]])
    basis = Basis.for_expressions(list(M), angles=[q1, q2])
    det, adj = determinant_and_adjugate(TrigMatrix.convert(basis, M))
    assert _same(det.as_expr(), M.det())
    prod = (TrigMatrix.convert(basis, M) * adj).as_matrix()
    for i in range(2):
        for j in range(2):
            assert _same(prod[i, j], M.det() if i == j else 0)
    assert Trig.constant(basis, 0).is_zero()
