"""Ball arithmetic for compiled sympy expressions on arb balls *and* Taylor models.

:func:`arb_lambdify` compiles, once per model, sympy expressions with the package's one compiler
(:mod:`fpc_verify.kernel.arb`, ``taylor=True``): the result runs unchanged on arb balls (point or
interval evaluation) and on Taylor models (:mod:`.taylor`).

Soundness: python-flint's ``arb`` is midpoint-radius ball arithmetic (the Arb library): every
operation returns a ball containing the exact result for all points of its input balls, the
radius rounded outward. Constants are exact balls; :func:`lo_float` / :func:`hi_float` turn a
ball (or a Taylor model's range) into a float on the safe side.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import sympy as sp

from fpc_verify.kernel import arb as _arb
from fpc_verify.kernel.arb import compile_arb, interval
from fpc_verify.kernel.taylor import TM

__all__ = ["arb_lambdify", "exact_arb", "hi_float", "interval", "lo_float", "value"]

#: An arb ball containing the exact rational ``r`` (sympy Rational, Fraction or int).
exact_arb = _arb.exact_ball


def value(x):
    """An arb ball enclosing ``x`` (a ball, or a Taylor model over its box)."""
    return x.range() if isinstance(x, TM) else x


def lo_float(x) -> float:
    """A float <= every point of the ball (or Taylor model) ``x`` (-inf if not finite)."""
    return _arb.lo_float(value(x))


def hi_float(x) -> float:
    """A float >= every point of the ball (or Taylor model) ``x`` (+inf if not finite)."""
    return _arb.hi_float(value(x))


def arb_lambdify(args: Sequence[sp.Symbol], exprs: Sequence[sp.Expr]) -> Callable[..., list]:
    """Compile ``exprs`` into ``f(*args) -> list`` that evaluates on arb balls or Taylor models.

    Common subexpressions are shared; raises ``ValueError`` for a construct with no
    Taylor-model rule (abs, sign, min, max, piecewise: not differentiable).
    """
    return compile_arb(list(exprs), list(args), taylor=True)
