"""Bisection strategies that grow the proof trees :func:`fpc_verify.kernel.interval.check_tree`
re-checks (untrusted: a wrong strategy can only fail to find a tree, never make a false one).

:func:`prove_positive` bisects a box adaptively until phi > 0 is proved on every leaf (by the
kernel's :func:`~fpc_verify.kernel.interval.lower_bound`) or a counterexample is found.
:func:`prove_nested` is the variant for the velocity constants: it bisects the position
coordinates first and, on each position box, the velocity coordinates of several claims that
share the expensive position-only part (cached by :mod:`fpc_verify.kernel.functions`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

from fpc_verify.kernel.interval import Box, Phi, bisect
from fpc_verify.kernel.split import lower_bound


@dataclass
class Proof:
    """Result of :func:`prove_positive`."""

    proved: bool
    tree: str  # pre-order bisection tree; complete only if proved
    leaves: int
    boxes: int  # boxes evaluated
    min_lower: float  # smallest proved lower bound of phi over the leaves
    failure: str = ""
    counterexample: list[float] | None = None
    failed_box: Box | None = None


def _token(k: int) -> str:
    return str(k) if k < 10 else f"({k})"


class Bisection:
    """A resumable bisection proof of phi > 0 on ``box`` (see :func:`prove_positive`)."""

    def __init__(
        self,
        phi: Phi,
        box: Box,
        max_depth: int = 60,
        dims: Sequence[int] | None = None,
        scale: Sequence[float] | None = None,
    ):
        self.phi, self.max_depth = phi, max_depth
        self.dims = None if dims is None else list(dims)
        self.scale = list(scale) if scale is not None else [hi - lo for lo, hi in box]
        self.tree: list[str] = []
        self.stack: list[tuple[Box, int]] = [(list(box), 0)]
        self.boxes = self.leaves = 0
        self.min_lower = math.inf

    def run(self, max_boxes: int, deadline: float | None = None) -> Proof:
        """Continue until done, a failure, or ``max_boxes`` evaluations in total."""
        while self.stack:
            b, depth = self.stack[-1]
            fail = ""
            if self.boxes >= max_boxes:
                fail = f"more than {max_boxes} boxes"
            elif deadline is not None and time.monotonic() > deadline:
                fail = "time budget exhausted"
            if fail:
                return Proof(False, "", self.leaves, self.boxes, self.min_lower, fail, None, b)
            self.boxes += 1
            v = lower_bound(self.phi, b, self.scale, self.dims)
            if v.lower > 0:
                self.stack.pop()
                self.tree.append("L")
                self.leaves += 1
                self.min_lower = min(self.min_lower, v.lower)
                continue
            if v.counterexample is not None or v.split is None or depth >= self.max_depth:
                fail = "counterexample" if v.counterexample else "inconclusive at maximum depth"
                return Proof(
                    False, "", self.leaves, self.boxes, self.min_lower, fail, v.counterexample, b
                )
            self.stack.pop()
            self.tree.append(_token(v.split))
            left, right = bisect(b, v.split)
            self.stack.append((right, depth + 1))
            self.stack.append((left, depth + 1))
        return Proof(True, "".join(self.tree), self.leaves, self.boxes, self.min_lower)


def prove_positive(
    phi: Phi,
    box: Box,
    max_boxes: int = 200_000,
    max_depth: int = 60,
    deadline: float | None = None,
    dims: Sequence[int] | None = None,
    scale: Sequence[float] | None = None,
) -> Proof:
    """Bisect ``box`` until phi > 0 is proved on every leaf, or give up.

    Gives up (``proved=False``) at a proved counterexample (a point with phi < 0), at a box that
    is still inconclusive at ``max_depth``, past ``max_boxes`` evaluations or past ``deadline``
    (a ``time.monotonic()`` value). Only coordinates in ``dims`` are bisected (default: all).
    """
    return Bisection(phi, box, max_depth, dims, scale).run(max_boxes, deadline)


def prove_positive_parallel(
    phi: Phi,
    box: Box,
    workers: int = 2,
    max_boxes: int = 200_000,
    max_depth: int = 60,
    deadline: float | None = None,
    dims: Sequence[int] | None = None,
    scale: Sequence[float] | None = None,
    pieces: int = 8,
) -> Proof:
    """:func:`prove_positive` with the subtrees below the first levels proved in ``workers``
    forked processes: the same tree when it succeeds (bisection is depth first and each box's
    decision depends on that box alone).

    The top of the tree is expanded here breadth first until ``pieces`` boxes are open; each
    open box is proved as its own :func:`prove_positive` and its tree spliced in, in pre-order.
    """
    from fpc_verify.parallel import run_jobs

    scale = list(scale) if scale is not None else [hi - lo for lo, hi in box]
    # A node is ("L",), (token, left, right) or ("open", index).
    root: list = [None]
    queue: list[tuple[list, int, Box, int]] = [(root, 0, list(box), 0)]
    holes: list[tuple[Box, int]] = []
    boxes = leaves = 0
    min_lower = math.inf
    while queue:
        if len(queue) + len(holes) >= pieces:
            for parent, i, b, depth in queue:
                parent[i] = ("open", len(holes))
                holes.append((b, depth))
            break
        parent, i, b, depth = queue.pop(0)
        boxes += 1
        v = lower_bound(phi, b, scale, dims)
        if v.lower > 0:
            parent[i] = ("L",)
            leaves += 1
            min_lower = min(min_lower, v.lower)
            continue
        if v.counterexample is not None or v.split is None or depth >= max_depth:
            fail = "counterexample" if v.counterexample else "inconclusive at maximum depth"
            return Proof(False, "", leaves, boxes, min_lower, fail, v.counterexample, b)
        node = [_token(v.split), None, None]
        parent[i] = node
        left, right = bisect(b, v.split)
        queue += [(node, 1, left, depth + 1), (node, 2, right, depth + 1)]
    jobs = {
        k: (
            lambda b=b, d=d: prove_positive(
                phi, b, max(1, max_boxes - boxes), max_depth - d, deadline, dims, scale
            )
        )
        for k, (b, d) in enumerate(holes)
    }
    done = run_jobs(jobs, workers) if jobs else {}
    for k in range(len(holes)):
        pr = done[k]
        boxes += pr.boxes
        leaves += pr.leaves
        min_lower = min(min_lower, pr.min_lower)
        if not pr.proved:
            return replace(pr, leaves=leaves, boxes=boxes, min_lower=min_lower)
    out: list[str] = []
    stack = [root[0]]
    while stack:
        node = stack.pop()
        if node[0] == "open":
            out.append(done[node[1]].tree)
        elif node[0] == "L":
            out.append("L")
        else:
            out.append(node[0])
            stack += [node[2], node[1]]
    return Proof(True, "".join(out), leaves, boxes, min_lower)


@dataclass
class NestedProof:
    """Result of :func:`prove_nested`: one tree per claim, sharing the position splits."""

    proved: bool
    trees: dict = field(default_factory=dict)
    leaves: dict = field(default_factory=dict)
    boxes: int = 0
    position_boxes: int = 0
    failure: str = ""
    failed_claim: object = None
    counterexample: list[float] | None = None


def prove_nested(
    claims: dict,
    box: Box,
    outer: int,
    position_ok: Callable[[Box], tuple[bool, int | None]] | None = None,
    max_inner: int = 20_000,
    inner_depth: int = 24,
    max_boxes: int = 400_000,
    max_depth: int = 40,
    deadline: float | None = None,
) -> NestedProof:
    """Prove several claims ``{key: (phi, domain)}`` whose domains share the first ``outer``
    coordinates (the position box ``box``), bisecting those first.

    A position box is bisected while ``position_ok(box)`` says it is too coarse (it returns
    ``(ok, coordinate to split)``), or when a claim cannot be proved on it by bisecting its own
    coordinates alone (``max_inner`` boxes, ``inner_depth`` levels). Each claim's tree is then
    a plain bisection tree of its domain (position splits above the inner ones), checked by
    :func:`check_tree` like any other.
    """
    keys = list(claims)
    tokens: dict = {k: [] for k in keys}
    leaves = dict.fromkeys(keys, 0)
    scales = {k: [hi - lo for lo, hi in claims[k][1]] for k in keys}
    stack: list[tuple[Box, int]] = [(list(box), 0)]
    boxes = pboxes = 0
    while stack:
        qb, depth = stack.pop()
        pboxes += 1
        if deadline is not None and time.monotonic() > deadline:
            return NestedProof(
                False, boxes=boxes, position_boxes=pboxes, failure="time budget exhausted"
            )
        if boxes >= max_boxes:
            return NestedProof(
                False, boxes=boxes, position_boxes=pboxes, failure=f"more than {max_boxes} boxes"
            )
        split = None
        if position_ok is not None:
            ok, hint = position_ok(qb)
            if not ok:
                split = hint if hint is not None else _widest(qb, box)
        inner: dict = {}
        if split is None:
            for key in keys:
                phi, dom = claims[key]
                sub = list(qb) + list(dom[outer:])
                pr = prove_positive(
                    phi,
                    sub,
                    max_boxes=max_inner,
                    max_depth=inner_depth,
                    deadline=deadline,
                    dims=range(outer, len(sub)),
                    scale=scales[key],
                )
                boxes += pr.boxes
                if pr.counterexample is not None:
                    return NestedProof(
                        False,
                        boxes=boxes,
                        position_boxes=pboxes,
                        failure="counterexample",
                        failed_claim=key,
                        counterexample=pr.counterexample,
                    )
                if not pr.proved:
                    keys.remove(key)
                    keys.insert(0, key)  # the hardest claim first next time: fail fast
                    w = lower_bound(phi, pr.failed_box, scales[key], dims=range(outer))
                    split = w.split if w.split is not None else _widest(qb, box)
                    break
                inner[key] = pr
        if split is None:
            for key in keys:
                tokens[key].append(inner[key].tree)
                leaves[key] += inner[key].leaves
            continue
        if depth >= max_depth:
            return NestedProof(
                False, boxes=boxes, position_boxes=pboxes, failure="inconclusive at maximum depth"
            )
        for kk in tokens:
            tokens[kk].append(_token(split))
        left, right = bisect(qb, split)
        stack.append((right, depth + 1))
        stack.append((left, depth + 1))
    return NestedProof(True, {k: "".join(t) for k, t in tokens.items()}, leaves, boxes, pboxes)


def _widest(b: Box, root: Box) -> int:
    rel = [(hi - lo) / (rh - rl) for (lo, hi), (rl, rh) in zip(b, root, strict=True)]
    return rel.index(max(rel))
