"""One box of a search for phi > 0: its proved lower bound, and which coordinate to bisect next.

The choice of the split steers the subdivision, never decides a bound; the bound is the one
:func:`fpc_verify.kernel.interval.check_tree` re-proves on every leaf. Used while a tree is
grown (during a search), so a recheck of an accepted witness tree does not load it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from fpc_verify.kernel.interval import Box, Phi, proved_lower, taylor_model
from fpc_verify.kernel.taylor import TM


@dataclass
class Verdict:
    """Outcome on one box: ``lower`` is a proved lower bound of phi there (float, maybe -inf)."""

    lower: float
    split: int | None  # coordinate to bisect next (None: nothing to split)
    counterexample: list[float] | None = None  # a point of the box where phi < 0 is proved


def lower_bound(
    phi: Phi,
    box: Box,
    scale: Sequence[float] | None = None,
    dims: Sequence[int] | None = None,
    degree: int = 2,
) -> Verdict:
    """A proved lower bound of ``phi`` over ``box``, from its Taylor model at the box centre.

    ``scale`` (the widths of the whole domain) and ``dims`` (coordinates that may be split)
    only steer the choice of the next split, never the bound.
    """
    out, centre = taylor_model(phi, box, degree)
    low = proved_lower(out)
    if not isinstance(out, TM) or low > 0:  # proved, or phi does not depend on the box
        return Verdict(low, None)
    if out.c0 < 0:  # phi(centre) < 0: the claim is false
        return Verdict(low, None, centre)
    return Verdict(low, choose_split(out, box, scale, dims))


def choose_split(out: TM, box, scale: Sequence[float] | None, dims: Sequence[int] | None) -> int:
    """The coordinate whose width contributes most to the gap of ``out`` (else the widest)."""
    allowed = list(range(len(box))) if dims is None else list(dims)
    widths = [hi - lo for lo, hi in box]
    rel = [w / s for w, s in zip(widths, scale or widths, strict=True)]
    loose = looseness(out, rel)
    if all(math.isfinite(loose[i]) for i in allowed) and max(loose[i] for i in allowed) > 0:
        return max(allowed, key=lambda i: loose[i])
    return max(allowed, key=lambda i: rel[i])


def looseness(tm: TM, rel: list[float]) -> list[float]:
    """Per coordinate, how much of the gap between lower() and the true minimum it causes.

    Linear and pure quadratic terms are minimised exactly; mixed and higher terms are
    charged to the coordinates they contain, the remainder in proportion to ``rel`` (each
    coordinate's width relative to the whole domain).
    """
    tab = tm.ctx.tab
    out = [0.0] * tab.d
    rp = tm.ctx.rpow
    for i, e in enumerate(tab.monos):
        if tab.deg[i] < 2 or (tab.deg[i] == 2 and max(e) == 2) or tm.c[i].is_zero():
            continue
        w = float(tm.c[i].abs_upper() * rp[i])
        for j, x in enumerate(e):
            if x:
                out[j] += w
    total = sum(rel) or 1.0
    R = float(tm.R.upper()) if tm.R.is_finite() else math.inf
    return [o + R * w / total for o, w in zip(out, rel, strict=True)]
