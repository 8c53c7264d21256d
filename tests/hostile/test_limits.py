"""The limits in-process: the parser, safe file reading, and a fuzz test of the parser (any text
is an expression or one InputError, quickly; never another exception)."""

from __future__ import annotations

import os
import threading
import time

import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fpc_verify.errors import InputError
from fpc_verify.limits import LIMITS, clip
from fpc_verify.model.expr import number, parse_expr
from fpc_verify.model.files import read_json_limited, read_text_limited
from fpc_verify.model.scenario_input import check_count, parse_value

Q = sp.Symbol("q", real=True)


def _err(fn, *args) -> str:
    with pytest.raises(InputError) as info:
        fn(*args)
    return info.value.line()


def test_literals():
    assert number("0.35") == sp.Rational(7, 20)
    assert number("1e-300") == sp.Rational(1, 10**300)
    assert "max_literal_exponent" in _err(number, "1e301")
    assert "max_literal_digits" in _err(number, "1" * 101)
    assert "max_magnitude" in _err(number, "2e15")


def test_limits_hold_at_their_values():
    """Just inside every expression limit is accepted; just outside is refused."""
    depth = LIMITS["max_expr_depth"]
    assert parse_expr("(" * (depth - 1) + "q" + ")" * (depth - 1), {"q": Q}, "f", "x") == Q
    assert "max_expr_depth" in _err(
        parse_expr, "(" * (depth + 1) + "q" + ")" * (depth + 1), {"q": Q}, "f", "x"
    )
    assert parse_expr("q^64", {"q": Q}, "f", "x") == Q**64
    assert "max_exponent" in _err(parse_expr, "q^65", {"q": Q}, "f", "x")
    n = LIMITS["max_expr_chars"]
    ok = "q" + " " * (n - 1)
    assert parse_expr(ok, {"q": Q}, "f", "x") == Q
    assert "max_expr_chars" in _err(parse_expr, ok + " ", {"q": Q}, "f", "x")


def test_long_sums():
    """A sum of ~700 distinct terms (near max_expr_chars) is one flat Add; the terms are added
    at once (adding one at a time is quadratic: the issue's 10 MB expression needed ~1 GB).
    The 60 s bound only catches a hang; speed is for benchmarks."""
    text = " + ".join(f"sin({i}*q)" for i in range(1, 700))
    assert len(text) < LIMITS["max_expr_chars"]
    t0 = time.perf_counter()
    e = parse_expr(text, {"q": Q}, "f", "x")
    assert isinstance(e, sp.Add) and len(e.args) == 699
    assert time.perf_counter() - t0 < 60


def test_check_count():
    assert check_count(5, "command line", "--samples", "max_samples") == 5
    assert "max_samples" in _err(check_count, 10**8, "command line", "--samples", "max_samples")
    assert ">= 1" in _err(check_count, 0, "command line", "--samples", "max_samples")


def test_clip():
    assert clip("abc") == "abc"
    assert len(clip("x" * 10_000)) < 100 and "10000 characters" in clip("x" * 10_000)


def test_fifo_never_blocks(tmp_path):
    fifo = tmp_path / "f.toml"
    os.mkfifo(fifo)
    done = []
    t = threading.Thread(target=lambda: done.append(_err(read_text_limited, fifo)), daemon=True)
    t.start()
    t.join(10)
    assert done and "not a regular file" in done[0]


def test_json_limits(tmp_path):
    p = tmp_path / "c.json"
    p.write_text('{"a": [1, 2.5, "x"]}')
    assert read_json_limited(p) == {"a": [1, 2.5, "x"]}
    p.write_text('{"a": NaN}')
    assert "malformed JSON" in _err(read_json_limited, p)
    p.write_text("[" * 40 + "]" * 40)
    assert "max_nesting" in _err(read_json_limited, p)


def test_parse_value_limits():
    assert parse_value("[1, 2]", "command line", "--set a") == [1, 2]
    assert parse_value("plane", "command line", "--set a") == "plane"
    assert "max_nesting" in _err(parse_value, "[" * 100 + "]" * 100, "command line", "--set a")
    assert "max_literal_digits" in _err(parse_value, "9" * 200, "command line", "--set a")


_ATOMS = st.sampled_from(
    [
        "q",
        "2",
        "0",
        "1e300",
        "1e-300",
        "64",
        "2^64",
        "pi",
        "-1",
        "0.5",
        "1e15",
        "(",
        ")",
        "^",
        "*",
        "/",
        "+",
        "-",
        ",",
        "sin(",
        "exp(",
        "sqrt(",
        "tan(",
        "min(",
        "abs(",
        " ",
        "x",
        "__",
    ]
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(_ATOMS, max_size=40).map("".join))
def test_fuzz_grammar_pieces(text):
    _one_outcome(text)


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=60))
def test_fuzz_any_text(text):
    _one_outcome(text)


def _one_outcome(text: str) -> None:
    t0 = time.perf_counter()
    try:
        e = parse_expr(text, {"q": Q}, "f.toml", "x")
    except InputError as exc:
        line = exc.line()
        assert "\n" not in line and len(line) < 400
    else:
        assert not e.has(sp.zoo, sp.nan, sp.oo, -sp.oo, sp.I)
        assert e.free_symbols <= {Q}
    assert time.perf_counter() - t0 < 30  # a hang detector, not a speed test
