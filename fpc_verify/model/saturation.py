"""Generalized saturation functions (Definition 1 of the paper) and the built-ins (44)-(46).

A :class:`GSF` is a *candidate*: it carries the value (sympy, and numpy vectorised), the upper
right-hand derivative ``D+sigma`` (those forms made in :mod:`fpc_verify.model.saturation_forms`),
the declared bound ``M`` and linear range ``L``, and, when they are established, the bound
``sigma_prime_M`` of ``D+sigma`` (item 2 of Definition 1) and whether it is strictly increasing.
Whether a candidate *is* a GSF is the job of
:mod:`fpc_verify.paper.saturation_check`; for the built-ins the established values set here are the
ones that checker proves symbolically (see ``tests/test_saturation_check.py``).

The variable of every expression is :data:`X` (real). Pieces of a piecewise definition
(``min``, ``max``, ``abs``, ``sign``) are found with sympy's ``piecewise_fold``; each piece is an
analytic expression on an interval, which is what the enclosure proofs work on.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.model.expr import parse_expr

#: The argument ``varsigma`` of every saturation expression.
X = sp.Symbol("x", real=True)
KINDS = ("sigma_h", "sigma_s")


@dataclass(frozen=True)
class GSF:
    """A candidate generalized saturation function (Definition 1).

    Attributes
    ----------
    name
        Display name, e.g. ``"sigma_s(x; L=9/4, M=5/2)"``.
    kind
        ``"sigma_h"`` (44), ``"sigma_s"`` (45)-(46) or ``"expression"``.
    expr
        Exact sympy expression in :data:`X`.
    M
        Declared bound of item (b).
    L
        Declared linear range of item (c), or ``None`` when none is claimed.
    sigma_prime_M
        Exact bound of ``D+sigma`` (item 2) when established, else ``None``.
    is_strictly_increasing
        ``True``/``False`` when established, ``None`` when unknown.
    """

    name: str
    kind: str
    expr: sp.Expr
    M: sp.Expr
    L: sp.Expr | None = None
    sigma_prime_M: sp.Expr | None = None
    is_strictly_increasing: bool | None = None

    def __call__(self, s):
        """sigma(s), vectorised over numpy arrays (floats: evidence, never proof)."""
        from fpc_verify.model.saturation_forms import evaluate

        return evaluate(self.expr, s)

    def __getattr__(self, name: str):
        """``sympy(arg)``, ``dplus(s)`` (D+sigma), ``structure``, ``pieces`` and
        ``dplus_expr``: the forms certify and recheck never use, made on first use by
        :func:`fpc_verify.model.saturation_forms.gsf_form`."""
        if name.startswith("__"):  # copy, pickle and friends probe for these
            raise AttributeError(name)
        from fpc_verify.model.saturation_forms import gsf_form

        return gsf_form(self, name)


def exact_number(value: object, source: str, field: str) -> sp.Expr:
    """An exact real constant from an int, float (its decimal repr), string or sympy number."""
    num = value
    if not isinstance(value, sp.Basic):
        num = parse_expr(str(value) if isinstance(value, Fraction) else value, {}, source, field)
    if not (num.is_number and num.is_real and num.is_finite):
        raise InputError(source, field, f"expected a real number, got {value!r}")
    return num


def _positive(value, source, field) -> sp.Expr:
    num = exact_number(value, source, field)
    if not num.is_positive:
        raise InputError(source, field, f"must be > 0, got {num}")
    return num


def sigma_h(M: object, L: object | None = None, *, source="saturation", field="") -> GSF:
    """Hard saturation (44): ``sigma_h(x; M) = M sat(x/M)``; linear on ``|x| <= M``.

    ``L`` (optional, ``0 < L <= M``) is the linear range to claim; the default is ``M``.
    D+sigma_h is 1 on ``[-M, M)`` and 0 elsewhere, so ``sigma'_M = 1``; not strictly
    increasing (constant for ``x >= M``).
    """
    M = _positive(M, source, f"{field}M")
    L = M if L is None else _positive(L, source, f"{field}L")
    if (L - M).is_positive:
        raise InputError(source, f"{field}L", f"sigma_h is linear only on |x| <= M, L={L} > M={M}")
    expr = sigma_expr("sigma_h", X, M, M)
    return GSF(f"sigma_h(x; M={M})", "sigma_h", expr, M, L, sp.Integer(1), False)


def sigma_s(L: object, M: object, *, source="saturation", field="") -> GSF:
    """Smooth saturation (45)-(46): identity on ``|x| <= L``, ``rho_s`` outside, ``0 < L < M``.

    ``rho_s(x) = sign(x) L + (M - L) tanh((x - sign(x) L)/(M - L))``; ``L = M`` would divide by
    zero in (46), so it is rejected. D+sigma_s is 1 on ``[-L, L]`` and ``sech^2`` outside, so
    ``sigma'_M = 1``; strictly increasing.
    """
    L = _positive(L, source, f"{field}L")
    M = _positive(M, source, f"{field}M")
    if not (M - L).is_positive:
        raise InputError(source, f"{field}L", f"sigma_s needs 0 < L < M, got L={L}, M={M}")
    expr = sigma_expr("sigma_s", X, L, M)
    return GSF(f"sigma_s(x; L={L}, M={M})", "sigma_s", expr, M, L, sp.Integer(1), True)


#: Symbols of the parametric definitions (positive reals).
L_SYM, M_SYM = sp.symbols("L M", positive=True)


def sigma_expr(kind: str, x: sp.Expr = X, L: sp.Expr = L_SYM, M: sp.Expr = M_SYM) -> sp.Expr:
    """THE definition of the built-in saturations, as a sympy Piecewise in ``x``.

    ``sigma_h`` (44): ``-M`` below ``-M``, ``x`` on ``[-M, M]``, ``M`` above (``L`` unused).
    ``sigma_s`` (45)-(46): ``x`` on ``[-L, L]``, ``+-L + (M - L) tanh((x -+ L)/(M - L))``
    outside. Every other form is generated from this one: the exact :class:`GSF` of
    :func:`sigma_h` / :func:`sigma_s` (sympy; arb via :func:`fpc_verify.kernel.arb.gsf_arb`),
    :func:`numpy_sigma` (floats), and the simulator's compiled kernel (``sim/codegen``).
    """
    if kind == "sigma_h":
        return sp.Piecewise((-M, x < -M), (x, x <= M), (M, True))
    if kind == "sigma_s":
        w = M - L
        return sp.Piecewise(
            (-L + w * sp.tanh((x + L) / w), x < -L),
            (x, x <= L),
            (L + w * sp.tanh((x - L) / w), True),
        )
    raise ValueError(f"unknown saturation {kind!r}")


def make_saturation(
    kind: str, M: object, L: object | None = None, *, source="saturation", field=""
) -> GSF:
    """The saturation of a controller term from a scenario's names (for certification).

    ``kind`` is ``"sigma_h"`` (44, ``L`` optional, default ``M``) or ``"sigma_s"`` (45)-(46),
    ``L`` required). Bad values raise :class:`~fpc_verify.errors.InputError`.
    """
    if kind == "sigma_h":
        return sigma_h(M, L, source=source, field=field)
    if kind == "sigma_s":
        if L is None:
            raise InputError(source, f"{field}L", "sigma_s needs L")
        return sigma_s(L, M, source=source, field=field)
    raise InputError(source, f"{field}kind", f"unknown saturation {kind!r}; use one of {KINDS}")


def term_saturations(gains, term: str) -> list[GSF]:
    """The saturations of term ``term`` (``"F"``, ``"P"``, ...) of a gain set, one per axis."""
    M, L = getattr(gains, f"M_{term}"), getattr(gains, f"L_{term}")
    kind = gains.saturation[term]
    return [make_saturation(kind, M[j], None if L is None else L[j]) for j in range(len(M))]
