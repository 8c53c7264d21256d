"""Prove phi(z) > 0 on a box with Taylor models in ball arithmetic over an adaptive bisection.

Every sound constant of :mod:`fpc_verify.search` is a statement "phi > 0 on a box" for a scalar
function phi built from the robot (:mod:`.functions`). On a sub-box B, phi is evaluated on
Taylor models (:mod:`.taylor`) centred at the midpoint of B; their lower bound over B is a proved
lower bound of phi on B. A box that is not proved is bisected along the coordinate that causes
most of the gap (mixed terms and remainder of the model; :mod:`.split`), and so on.

The result is a bisection tree stored in pre-order as a string: a digit ``k`` (or ``(k)`` for
k >= 10) means "split coordinate k at the float ``split_point(lo, hi)``", ``L`` a proved leaf.
The two children share the float split point exactly, so the leaves cover the box exactly,
whatever the rounding of the midpoint. :func:`check_tree` re-proves every leaf (ball arithmetic
only), which is all a re-check needs. The strategies that grow such trees (which box to split,
where, when to stop) are search: :mod:`fpc_verify.search.bisection`.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from flint import arb

from fpc_verify.kernel.arb import lo_float
from fpc_verify.kernel.taylor import TM
from fpc_verify.kernel.taylor import Box as TMBox

Box = list[tuple[float, float]]
Phi = Callable[[list], object]


def split_point(lo: float, hi: float) -> float:
    """The float used to bisect [lo, hi]; any value in (lo, hi) keeps the cover exact."""
    m = lo + (hi - lo) / 2
    return m if lo < m < hi else (lo + hi) / 2


def taylor_model(phi: Phi, box: Box, degree: int = 2) -> tuple[object, list[float]]:
    """(phi on Taylor models centred at the box's midpoint and covering it, the centre).

    The first is a :class:`~.taylor.TM`, or a ball when phi does not depend on the box.
    """
    centre = [split_point(lo, hi) for lo, hi in box]
    rad = []
    for (lo, hi), c in zip(box, centre, strict=True):
        ac = arb(c)
        rad.append(arb((arb(hi) - ac).max(ac - arb(lo)).upper()))  # covers [lo, hi]
    ctx = TMBox(rad, degree)
    return phi([TM.variable(c, i, ctx) for i, c in enumerate(centre)]), centre


def proved_lower(out) -> float:
    """A proved lower bound (float, maybe -inf) of a :func:`taylor_model` result over its box."""
    return lo_float(out.lower() if isinstance(out, TM) else out)


def bisect(b: Box, k: int) -> tuple[Box, Box]:
    lo, hi = b[k]
    m = split_point(lo, hi)
    return [*b[:k], (lo, m), *b[k + 1 :]], [*b[:k], (m, hi), *b[k + 1 :]]


def tokens(tree: str) -> list[str]:
    """``(k)`` or one character per token; an unclosed ``(`` is malformed."""
    found = re.findall(r"\(([^)]*)\)|([^(])|(\()", tree)
    if any(unclosed for _, _, unclosed in found):
        raise ValueError("substring not found")  # the message recheck has always printed
    return [group or char for group, char, _ in found]


def leaves_of(tree: str, box: Box) -> list[Box]:
    """The leaf boxes of a pre-order tree; raises ``ValueError`` if the tree is malformed."""
    toks = iter(tokens(tree))
    out: list[Box] = []
    stack: list[Box] = [list(box)]
    while stack:
        if (t := next(toks, None)) is None:
            raise ValueError("bisection tree ends early")
        b = stack.pop()
        if t == "L":
            out.append(b)
            continue
        if not t.isdigit() or int(t) >= len(b):
            raise ValueError(f"bad token {t!r} in bisection tree")
        stack.extend(bisect(b, int(t))[::-1])  # (right, left): the left half is next
    if next(toks, None) is not None:
        raise ValueError("bisection tree has trailing tokens")
    return out


def check_tree(phi: Phi, box: Box, tree: str) -> tuple[bool, str, int]:
    """Re-verify phi > 0 on every leaf of ``tree`` (ball arithmetic only)."""
    try:
        leaves = leaves_of(tree, box)
    except ValueError as exc:
        return False, str(exc), 0
    for b in leaves:
        low = proved_lower(taylor_model(phi, b)[0])
        if not low > 0:
            return False, f"leaf {b} not proved (lower bound {low:g})", len(leaves)
    return True, f"{len(leaves)} leaves proved", len(leaves)
