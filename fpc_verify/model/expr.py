"""Safe parsing of the mathematical expressions found in robot, scenario and saturation specs.

Text from a file is never given to ``eval`` or ``sympy.sympify``. A small tokenizer and a
recursive-descent parser accept exactly: numbers, declared names, ``+ - * / **`` (``^`` is read
as ``**``), parentheses, and the whitelisted functions below; anything else is an
:class:`~fpc_verify.errors.InputError` naming the file and field.

Decimal literals become exact rationals (``0.35`` -> ``7/20``), so the exact identity checker
of the proof issue can work on the very numbers the file printed.
"""

from __future__ import annotations

import math
import re
from collections import namedtuple
from collections.abc import Mapping

import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.limits import clip, exceeded, limit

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
MAX_EXPONENT = int(limit("max_exponent"))

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(?P<name>[A-Za-z_][A-Za-z_0-9]*)"
    r"|(?P<op>\*\*|[-+*/^(),]))"
)
_NOT_FINITE = (sp.zoo, sp.nan, sp.oo, -sp.oo)


#: a token: its kind (a group name of _TOKEN: num, name or op) and its text
_Tok = namedtuple("_Tok", "kind text")


def _tokenize(text: str, source: str, field: str) -> list[_Tok]:
    toks, pos = [], 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            bad = text[pos:].lstrip()[:1]
            raise InputError(
                source, field, f"unexpected character {bad!r} in expression {clip(text)!r}"
            )
        kind = m.lastgroup
        toks.append(_Tok(kind, m.group(kind)))
        pos = m.end()
    return toks


def number(text: str, source: str = "expression", field: str = "") -> sp.Rational:
    """Exact rational of a decimal literal: ``"0.35"`` -> ``7/20``, ``"1e-3"`` -> ``1/1000``.

    The literal's digits, its exponent and its value are checked against ``max_literal_digits``,
    ``max_literal_exponent`` and ``max_magnitude`` before anything is converted (``1e999999999``
    would otherwise be built exactly).
    """
    mant, _, exp = text.lower().partition("e")
    digits = mant.replace(".", "").lstrip("0") or "0"
    if len(digits) > limit("max_literal_digits"):
        raise exceeded(
            source, field, f"number literal with {len(digits)} digits", "max_literal_digits"
        )
    if exp:
        body = exp.lstrip("+-")
        if not body.isdigit():
            raise InputError(source, field, f"not a number: {clip(text)!r}")
        if len(body.lstrip("0")) > 4 or int(body) > limit("max_literal_exponent"):
            raise exceeded(source, field, f"exponent of {clip(text, 40)!r}", "max_literal_exponent")
    value = sp.Rational(text)
    _check_number(value, source, field, clip(text, 40))
    return value


_MAG = int(limit("max_magnitude"))
_BITS = int(limit("max_number_bits"))


def _check_number(value: sp.Expr, source: str, field: str, shown: str) -> None:
    """A constant (sub)expression: finite, real, within max_magnitude and max_number_bits."""
    if isinstance(value, sp.Rational):  # the common case, in plain integer arithmetic
        p, q = int(value.p), int(value.q)
        if max(p.bit_length(), q.bit_length()) > _BITS:
            raise exceeded(source, field, f"{shown}: exact number too large", "max_number_bits")
        if abs(p) > _MAG * q:
            raise exceeded(source, field, f"{shown} is too large in magnitude", "max_magnitude")
        return
    if value in _NOT_FINITE or value.has(*_NOT_FINITE):
        raise InputError(source, field, f"{shown} is not finite (division by zero?)")
    try:
        v = complex(value.evalf(15))
    except (TypeError, ValueError, OverflowError, ArithmeticError):
        raise InputError(source, field, f"{shown} does not evaluate to a number") from None
    if not (math.isfinite(v.real) and math.isfinite(v.imag)):
        raise InputError(source, field, f"{shown} is not finite")
    if v.imag != 0 and abs(v.imag) > 1e-30 * max(1.0, abs(v.real)):
        raise InputError(source, field, f"{shown} is not real (it is complex)")
    if abs(v.real) > limit("max_magnitude"):
        raise exceeded(source, field, f"{shown} is too large in magnitude", "max_magnitude")


def check_constant(value: sp.Expr, source: str, field: str) -> None:
    """A constant (e.g. a parameter after unit conversion): finite, real, within
    ``max_magnitude`` and ``max_number_bits``; else an InputError naming ``field``."""
    _check_number(sp.sympify(value), source, field, "the value")


def _check_coefficients(e: sp.Expr, source: str, field: str, shown: str) -> None:
    """Every exact number inside ``e`` (coefficients of a symbolic expression) within limits."""
    for r in e.atoms(sp.Rational):
        _check_number(r, source, field, f"a number in {shown}")
    for p in e.atoms(sp.Pow):
        ex = p.exp
        if ex.is_Number and abs(ex) > MAX_EXPONENT:
            raise exceeded(
                source, field, f"exponent {clip(str(ex), 40)} in {shown}", "max_exponent"
            )


class _Parser:
    """Recursive descent with an explicit depth bound (``max_expr_depth``): every level of
    nesting (parentheses, function calls, signs, powers) passes through :meth:`unary`."""

    def __init__(self, text, symbols, source, field):
        self.text, self.symbols, self.source, self.field = text, symbols, source, field
        self.toks = _tokenize(text, source, field)
        self.i = 0
        self.depth = 0
        self.max_depth = int(limit("max_expr_depth"))

    def fail(self, problem: str):
        raise InputError(self.source, self.field, f"{problem} in expression {clip(self.text)!r}")

    def check(self, e: sp.Expr, what: str, coefficients: bool = True) -> sp.Expr:
        """``e`` just built: a constant must be finite, real and not too large; with
        ``coefficients``, so must every number in a symbolic ``e``."""
        if e.is_number:
            _check_number(e, self.source, self.field, what)
        elif coefficients:
            _check_coefficients(e, self.source, self.field, what)
        return e

    def peek(self) -> _Tok | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self, text: str | None = None) -> _Tok:
        tok = self.peek()
        if tok is None:
            self.fail("unexpected end")
        if text is not None and tok.text != text:
            self.fail(f"expected {text!r} but found {clip(tok.text, 40)!r}")
        self.i += 1
        return tok

    def parse(self) -> sp.Expr:
        if not self.toks:
            self.fail("empty expression")
        e = self.sum()
        if self.peek() is not None:
            self.fail(f"unexpected {clip(self.peek().text, 40)!r}")
        if e.has(*_NOT_FINITE):
            self.fail("not finite (division by zero?)")
        if e.has(sp.I):
            self.fail("not real (it is complex)")
        _check_coefficients(e, self.source, self.field, f"expression {clip(self.text)!r}")
        return e

    def sum(self):
        # Terms are collected and added once: adding one at a time re-flattens the sum each
        # time, which is quadratic in the number of terms.
        terms = [self.product()]
        while (t := self.peek()) is not None and t.text in "+-" and t.kind == "op":
            self.take()
            rhs = self.product()
            terms.append(rhs if t.text == "+" else -rhs)
        # (the coefficients of a sum are checked once, by parse(): its error names the expression)
        return terms[0] if len(terms) == 1 else self.check(sp.Add(*terms), "a sum", False)

    def product(self):
        factors = [self.unary()]
        while (t := self.peek()) is not None and t.text in ("*", "/"):
            self.take()
            rhs = self.unary()
            if t.text == "/" and rhs.is_zero:
                self.fail("division by zero")
            factors.append(rhs if t.text == "*" else sp.Pow(rhs, -1))
        return factors[0] if len(factors) == 1 else self.check(sp.Mul(*factors), "a product")

    def unary(self):
        self.depth += 1
        if self.depth > self.max_depth:
            raise exceeded(
                self.source,
                self.field,
                f"expression nested too deeply: {clip(self.text, 40)!r}",
                "max_expr_depth",
            )
        try:
            t = self.peek()
            if t is not None and t.text in ("+", "-"):
                self.take()
                e = self.unary()
                return -e if t.text == "-" else e
            return self.power()
        finally:
            self.depth -= 1

    def power(self):
        base = self.atom()
        t = self.peek()
        if t is not None and t.text in ("**", "^"):
            self.take()
            exponent = self.unary()  # right-associative, binds tighter than a unary minus before it
            if exponent.is_number:
                _check_number(exponent, self.source, self.field, "an exponent")
                if abs(exponent) > MAX_EXPONENT:
                    # sympy would evaluate e.g. 10**10**10 exactly and never return
                    raise exceeded(
                        self.source,
                        self.field,
                        f"exponent {clip(str(exponent), 40)}",
                        "max_exponent",
                    )
                if base.is_number:  # bound log10|base^exponent|: ((2^64)^64)^64 never runs
                    b = abs(complex(base.evalf(15)))
                    size = float(exponent) * math.log10(b) if b else 0.0
                    if abs(size) > limit("max_literal_exponent"):
                        what = f"a power of about 10^{size:.0f}"
                        raise exceeded(self.source, self.field, what, "max_literal_exponent")
                if base.is_zero and exponent.is_negative:
                    self.fail("division by zero")
            return self.check(base**exponent, "a power")
        return base

    def atom(self):
        t = self.take()
        if t.kind == "num":
            return number(t.text, self.source, self.field)
        if t.kind == "name":
            nxt = self.peek()
            if nxt is not None and nxt.text == "(":
                if t.text not in FUNCTIONS:
                    self.fail(f"unknown function {clip(t.text, 40)!r}")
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
                if t.text == "exp" and args[0].is_number:
                    # exp(1000) is a symbol to sympy but overflows every float evaluation
                    _check_number(sp.exp(args[0]), self.source, self.field, f"{t.text}(...)")
                return self.check(fn(*args), f"{t.text}(...)")
            e = self.symbols.get(t.text, CONSTANTS.get(t.text))  # a declared name shadows pi
            if e is None:
                self.fail(f"unknown symbol {clip(t.text, 40)!r}")
            return e
        if t.text == "(":
            e = self.sum()
            self.take(")")
            return e
        self.fail(f"unexpected {clip(t.text, 40)!r}")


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
        if abs(value) > limit("max_magnitude"):
            raise exceeded(source, field, "number too large", "max_magnitude")
        return sp.Integer(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise InputError(source, field, f"must be finite, got {value}")
        return number(repr(value), source, field)
    if not isinstance(value, str):
        raise InputError(
            source, field, f"expected an expression or number, got {type(value).__name__}"
        )
    if len(value) > limit("max_expr_chars"):
        raise exceeded(source, field, f"expression has {len(value)} characters", "max_expr_chars")
    return _Parser(value, symbols, source, field).parse()
