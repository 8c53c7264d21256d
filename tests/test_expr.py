"""The whitelist expression parser: exact numbers, only declared names, no code."""

from __future__ import annotations

import pytest
import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.model.expr import parse_expr

q = sp.Symbol("q", real=True)


@pytest.mark.parametrize(
    "text,expected",
    [
        ("0.35", sp.Rational(7, 20)),
        ("1e-3", sp.Rational(1, 1000)),
        ("2*sin(q)^2", 2 * sp.sin(q) ** 2),
        ("-2**2", sp.Integer(-4)),
        ("2**-1", sp.Rational(1, 2)),
        ("(1 + q) / 2", (1 + q) / 2),
        ("max(q, 1, 2)", sp.Max(q, 2)),
        ("pi/180", sp.pi / 180),
        ("sqrt(abs(q))", sp.sqrt(sp.Abs(q))),
    ],
)
def test_accepted(text, expected):
    assert sp.simplify(parse_expr(text, {"q": q}, "f", "k") - expected) == 0


@pytest.mark.parametrize(
    "text,words",
    [
        ("__import__('os')", "unexpected character"),
        ("q.real", "unexpected character"),
        ("lambda", "unknown symbol"),
        ("Symbol(q)", "unknown function"),
        ("exec(q)", "unknown function"),
        ("q +", "unexpected end"),
        ("2 q", "unexpected 'q'"),
        ("sin(q, q)", "takes 1 argument"),
        ("", "empty expression"),
        ("10**10**10", "exponent"),
        ("q[0]", "unexpected character"),
    ],
)
def test_rejected(text, words):
    with pytest.raises(InputError) as info:
        parse_expr(text, {"q": q}, "robot.toml", "kinematics.x[0]")
    line = info.value.line()
    assert line.startswith("error: robot.toml: kinematics.x[0]: ") and words in line


def test_numbers_from_toml():
    assert parse_expr(0.1, {}, "f", "k") == sp.Rational(1, 10)
    assert parse_expr(3, {}, "f", "k") == 3
    with pytest.raises(InputError):
        parse_expr(True, {}, "f", "k")
    with pytest.raises(InputError):
        parse_expr([1], {}, "f", "k")
