"""A bisection strategy of the search: how coarse a position box is for the velocity claims.

Search only (it chooses where to split, it proves nothing); kept out of
:mod:`fpc_verify.kernel.functions` so that a recheck does not load it.
"""

from __future__ import annotations

from flint import arb

from fpc_verify.kernel.arbmodel import ArbModel
from fpc_verify.kernel.functions import TENSOR_DEGREE, _tensor_q
from fpc_verify.kernel.interval import split_point
from fpc_verify.kernel.split import looseness
from fpc_verify.kernel.taylor import TM
from fpc_verify.kernel.taylor import Box as TMBox


def tensor_quality(model: ArbModel, qbox) -> tuple[float, int]:
    """How coarse a position box is for the velocity claims: the largest remainder of the
    Taylor models of T_k(q) relative to the largest |T_k| entry, and the coordinate that
    contributes most to the models' gaps (where to bisect)."""
    centre = [split_point(lo, hi) for lo, hi in qbox]
    rad = [
        arb((arb(hi) - arb(c)).max(arb(c) - arb(lo)).upper())
        for (lo, hi), c in zip(qbox, centre, strict=True)
    ]
    ctx = TMBox(rad, TENSOR_DEGREE)
    z = [TM.variable(c, i, ctx) for i, c in enumerate(centre)]
    T = _tensor_q(model, z)
    flat = [x for Tk in T for row in Tk for x in row if isinstance(x, TM)]
    if not flat:
        return 0.0, 0
    big = max(float(x.c0.abs_upper()) for x in flat) or 1.0
    worst = max(float(x.R.upper()) for x in flat) / big
    rel = [hi - lo for lo, hi in qbox]
    loose = [0.0] * len(qbox)
    for x in flat:
        for i, w in enumerate(looseness(x, rel)):
            loose[i] += w
    return worst, loose.index(max(loose))
