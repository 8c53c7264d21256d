"""What the SOS search proposes from: the monomial basis and one rational arc per joint.

Search side (:mod:`fpc_verify.search.sdp`): the kernel's :func:`fpc_verify.kernel.sos.check_sos`
re-checks whatever arcs a witness holds (:func:`fpc_verify.kernel.trigpoly.arc_ok`), so a
recheck never loads this module.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

from flint import arb

from fpc_verify.kernel.arb import rational_ball as exact_arb
from fpc_verify.kernel.trigpoly import _q


def _qs(x) -> str:
    """A rational as the string a witness stores (e.g. "3/7")."""
    return str(x)


def monomials(n: int, degree: int) -> list[tuple[int, ...]]:
    """Reduced monomials (c_i power <= 1) in (s_i, c_i) of total degree <= ``degree``."""
    out = []
    for e in itertools.product(*[range(degree + 1), range(2)] * n):
        if sum(e) <= degree:
            out.append(tuple(e))
    return sorted(out, key=lambda m: (sum(m), m))


def arcs(box) -> list[dict | None]:
    """Per joint, a rational half-plane a c + b s >= gamma containing the arc [lo, hi]."""
    out = []
    for lo, hi in box:
        if hi - lo >= 2 * math.pi:
            out.append(None)
            continue
        m = (lo + hi) / 2
        a, b = _q(round(math.cos(m) * 2**20) / 2**20), _q(round(math.sin(m) * 2**20) / 2**20)
        A, Bb = exact_arb(Fraction(str(a))), exact_arb(Fraction(str(b)))
        v = [A * arb(x).cos() + Bb * arb(x).sin() for x in (lo, hi)]
        g = min(float(v[0].lower()), float(v[1].lower()))
        gamma = _q(math.floor(g * 2**30) / 2**30)
        out.append({"a": _qs(a), "b": _qs(b), "gamma": _qs(gamma)})
    return out
