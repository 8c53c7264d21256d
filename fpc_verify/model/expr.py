"""Safe parsing of the mathematical expressions found in robot, scenario and saturation specs.

Text from a file is never given to ``eval`` or ``sympy.sympify``. A small tokenizer and a
recursive-descent parser accept exactly: numbers, declared names, ``+ - * / **`` (``^`` is read
as ``**``), parentheses, and the whitelisted functions below; anything else is an
:class:`~fpc_verify.errors.InputError` naming the file and field.

Decimal literals become exact rationals (``0.35`` -> ``7/20``), so the exact identity checker
of the proof issue can work on the very numbers the file printed.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

import sympy as sp

from fpc_verify.errors import InputError

#: Whitelisted functions: name -> (sympy constructor, number of arguments or None for 2+).
FUNCTIONS: dict[str, tuple[object, int | None]] = {
    "sin": (sp.sin, 1),
    "cos": (sp.cos, 1),
    "tan": (sp.tan, 1),
    "exp": (sp.exp, 1),
    "sqrt": (sp.sqrt, 1),
    "abs": (sp.Abs, 1),
    "tanh": (sp.tanh, 1),
    "atan": (sp.atan, 1),
    "sign": (sp.sign, 1),
    "min": (sp.Min, None),
    "max": (sp.Max, None),
}
CONSTANTS = {"pi": sp.pi}
MAX_EXPONENT = 64

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[A-Za-z_][A-Za-z_0-9]*)"
    r"|(?P<op>\*\*|[-+*/^(),]))"
)


@dataclass(frozen=True)
class _Tok:
    kind: str
    text: str
    pos: int


def _tokenize(text: str, source: str, field: str) -> list[_Tok]:
    toks, pos = [], 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            bad = text[pos:].lstrip()[:1]
            raise InputError(source, field, f"unexpected character {bad!r} in expression {text!r}")
        kind = m.lastgroup
        toks.append(_Tok(kind, m.group(kind), m.start(kind)))
        pos = m.end()
    return toks


def number(text: str) -> sp.Rational:
    """Exact rational of a decimal literal: ``"0.35"`` -> ``7/20``, ``"1e-3"`` -> ``1/1000``."""
    return sp.Rational(text)


class _Parser:
    def __init__(self, text, symbols, source, field):
        self.text, self.symbols, self.source, self.field = text, symbols, source, field
        self.toks = _tokenize(text, source, field)
        self.i = 0

    def fail(self, problem: str):
        raise InputError(self.source, self.field, f"{problem} in expression {self.text!r}")

    def peek(self) -> _Tok | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self, text: str | None = None) -> _Tok:
        tok = self.peek()
        if tok is None:
            self.fail("unexpected end")
        if text is not None and tok.text != text:
            self.fail(f"expected {text!r} but found {tok.text!r}")
        self.i += 1
        return tok

    def parse(self) -> sp.Expr:
        if not self.toks:
            self.fail("empty expression")
        e = self.sum()
        if self.peek() is not None:
            self.fail(f"unexpected {self.peek().text!r}")
        return e

    def sum(self):
        e = self.product()
        while (t := self.peek()) is not None and t.text in "+-" and t.kind == "op":
            self.take()
            rhs = self.product()
            e = e + rhs if t.text == "+" else e - rhs
        return e

    def product(self):
        e = self.unary()
        while (t := self.peek()) is not None and t.text in ("*", "/"):
            self.take()
            rhs = self.unary()
            e = e * rhs if t.text == "*" else e / rhs
        return e

    def unary(self):
        t = self.peek()
        if t is not None and t.text in ("+", "-"):
            self.take()
            e = self.unary()
            return -e if t.text == "-" else e
        return self.power()

    def power(self):
        base = self.atom()
        t = self.peek()
        if t is not None and t.text in ("**", "^"):
            self.take()
            exponent = self.unary()  # right-associative, binds tighter than a unary minus before it
            if exponent.is_number and abs(exponent) > MAX_EXPONENT:
                # sympy would evaluate e.g. 10**10**10 exactly and never return
                self.fail(f"exponent {exponent} exceeds {MAX_EXPONENT}")
            return base**exponent
        return base

    def atom(self):
        t = self.take()
        if t.kind == "num":
            return number(t.text)
        if t.kind == "name":
            nxt = self.peek()
            if nxt is not None and nxt.text == "(":
                if t.text not in FUNCTIONS:
                    self.fail(f"unknown function {t.text!r}")
                fn, arity = FUNCTIONS[t.text]
                self.take("(")
                args = [self.sum()]
                while self.peek() is not None and self.peek().text == ",":
                    self.take(",")
                    args.append(self.sum())
                self.take(")")
                if arity is not None and len(args) != arity:
                    self.fail(f"{t.text} takes {arity} argument(s)")
                if arity is None and len(args) < 2:
                    self.fail(f"{t.text} takes at least 2 arguments")
                return fn(*args)
            if t.text in self.symbols:
                return self.symbols[t.text]
            if t.text in CONSTANTS:
                return CONSTANTS[t.text]
            self.fail(f"unknown symbol {t.text!r}")
        if t.text == "(":
            e = self.sum()
            self.take(")")
            return e
        self.fail(f"unexpected {t.text!r}")


def parse_expr(value: object, symbols: Mapping[str, sp.Expr], source: str, field: str) -> sp.Expr:
    """Parse ``value`` (a string, int or float from TOML) into a sympy expression.

    Parameters
    ----------
    value
        Expression text such as ``"L1*sin(q1) + L2*cos(q2)"``, or a TOML number.
    symbols
        The names the expression may use (parameters, joints, velocities), mapped to sympy objects.
    source, field
        Where the value came from, for the error message.

    Returns
    -------
    sympy.Expr
        Exact: decimal literals are rationals.

    Examples
    --------
    >>> import sympy as sp
    >>> q = sp.Symbol("q")
    >>> parse_expr("2*sin(q)^2", {"q": q}, "f.toml", "x")
    2*sin(q)**2
    """
    if isinstance(value, bool):
        raise InputError(source, field, "expected an expression or number, got a boolean")
    if isinstance(value, int):
        return sp.Integer(value)
    if isinstance(value, float):
        return number(repr(value))
    if not isinstance(value, str):
        raise InputError(
            source, field, f"expected an expression or number, got {type(value).__name__}"
        )
    return _Parser(value, symbols, source, field).parse()
