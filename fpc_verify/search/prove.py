"""From a sampled estimate to a proved bound: propose a threshold, prove it, record a witness.

The threshold is the estimate moved outward by a margin (0.4 % first, so the bound lands within
1 % of the estimate); a proved counterexample sends the point back to local refinement (the
estimate was not the extreme) and the claim is tried again; a claim that exhausts its box
budget is retried with a wider margin. Solvers and sampling only propose: what is returned as
proved has passed the ball-arithmetic checks of :mod:`.interval`, and the witness lets
:mod:`.witness` re-prove it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from fpc_verify.kernel.arbmodel import ArbModel
from fpc_verify.kernel.functions import anchor_ok, domain, phi_for, side_of
from fpc_verify.kernel.interval import split_point
from fpc_verify.kernel.velocity import face_point, needs_anchor, velocity_faces
from fpc_verify.search.bisection import prove_nested, prove_positive, prove_positive_parallel
from fpc_verify.search.quality import tensor_quality
from fpc_verify.search.sampling import Estimate, estimate

MARGINS = (0.004, 0.012, 0.04, 0.12, 0.4, 1.5)
#: Smallest threshold tried for an upper bound whose estimate is 0 (e.g. g = 0, C_x = 0).
FLOOR = 2.0**-40


@dataclass
class ClaimResult:
    """Outcome of proving one claim (see :func:`prove_claim`)."""

    proved: bool
    threshold: float | None
    estimate: Estimate
    witness: dict = field(default_factory=dict)
    boxes: int = 0
    leaves: int = 0
    note: str = ""
    refuted: bool = False


def nice(x: float, side: str, digits: int = 6) -> float:
    """``x`` rounded to ``digits`` significant digits towards the safe side (a float)."""
    if x == 0 or not math.isfinite(x):
        return x
    r = float(f"{x:.{digits - 1}e}")
    if side == "lower":
        while r > x:
            r = float(f"{r - abs(r) * 10 ** (1 - digits):.{digits - 1}e}")
    else:
        while r < x:
            r = float(f"{r + abs(r) * 10 ** (1 - digits):.{digits - 1}e}")
    return r


def threshold(value: float, side: str, margin: float) -> float | None:
    if side == "lower":
        return nice(value * (1 - margin), "lower") if value > 0 else None
    return nice(value * (1 + margin), "upper") if value > 0 else FLOOR


def anchor_point(box, claim: str) -> list[float]:
    """The centre of the claim's (first face) domain."""
    dom = domain(claim, box, 0)
    return [split_point(lo, hi) for lo, hi in dom]


def prove_claim(
    nm,
    model: ArbModel,
    claim: str,
    box,
    est: Estimate,
    sign: int = 1,
    deadline: float | None = None,
    max_boxes: int = 60_000,
    margins=MARGINS,
    samples: int = 2000,
    workers: int = 1,
) -> ClaimResult:
    """Prove ``claim`` (a position-only claim of :mod:`.functions`) near the estimate ``est``.

    ``workers > 1`` proves the subtrees of each bisection in forked processes (same tree)."""
    side = side_of(claim)
    n = model.n
    boxes = 0
    first = est.value
    for m in margins:
        for _ in range(5):  # counterexample -> refine -> retry at the same margin
            t = threshold(est.value, side, m)
            if t is None:
                return ClaimResult(
                    False,
                    None,
                    est,
                    boxes=boxes,
                    note="estimate <= 0: no positive lower bound",
                    refuted=True,
                )
            dom = domain(claim, box, 0)
            prover = prove_positive if workers <= 1 else prove_positive_parallel
            extra = {} if workers <= 1 else {"workers": workers}
            pr = prover(
                phi_for(model, claim, t, sign), dom, max_boxes=max_boxes, deadline=deadline, **extra
            )
            boxes += pr.boxes
            if pr.counterexample is not None:
                better = estimate(nm, claim, box, samples, extra=np.array(pr.counterexample[:n]))
                if _worse(better.value, est.value, side):
                    est = better
                    if side == "lower" and est.value <= 1e-9 * first:
                        return ClaimResult(
                            False, None, est, boxes=boxes, note="the minimum is (numerically) 0"
                        )
                    continue
                return ClaimResult(
                    False,
                    None,
                    est,
                    boxes=boxes,
                    note=f"counterexample at {pr.counterexample} not reproduced",
                )
            break
        if not pr.proved:
            if pr.failure == "time budget exhausted":
                return ClaimResult(False, None, est, boxes=boxes, note=pr.failure)
            continue
        anchor = None
        if needs_anchor(claim):
            anchor = anchor_point(box, claim)
            if not anchor_ok(model, claim, t, anchor):
                return ClaimResult(
                    False,
                    None,
                    est,
                    boxes=boxes,
                    refuted=True,
                    note="determinant test holds but the matrix is not "
                    "positive definite at the anchor",
                )
        wit = {
            "kind": "arb-taylor",
            "claim": claim,
            "threshold": t,
            "sign": sign,
            "box": [list(b) for b in box],
            "degree": 2,
            "faces": [{"face": 0, "tree": pr.tree}],
            "anchor": anchor,
            "boxes": boxes,
            "leaves": pr.leaves,
            "margin": m,
        }
        return ClaimResult(
            True, t, est, wit, boxes, pr.leaves, note=f"margin {m:g}, {pr.leaves} leaves"
        )
    return ClaimResult(False, None, est, boxes=boxes, note="no margin could be proved")


def _worse(new: float, old: float, side: str) -> bool:
    return new < old if side == "lower" else new > old


def prove_velocity(
    nm,
    model: ArbModel,
    box,
    ests: dict[str, Estimate],
    deadline: float | None = None,
    margin: float = 0.004,
    rho: float = 0.01,
    samples: int = 2000,
) -> dict[str, ClaimResult]:
    """The face-based claims of k_c and k_c34 (exact definitions), proved together.

    Position boxes are bisected until the Taylor models of T_k(q) have relative remainder
    <= ``rho``, then the velocity faces of each claim (:func:`prove_nested`).
    """
    n = model.n
    out: dict[str, ClaimResult] = {}
    for _ in range(4):
        ts = {name: threshold(e.value, "upper", margin) for name, e in ests.items()}
        claims = {}
        for name, t in ts.items():
            for face in velocity_faces(name, n):
                claims[(name, face)] = (phi_for(model, name, t, 1, face), domain(name, box, face))

        def position_ok(qb):
            w, k = tensor_quality(model, qb)
            return w <= rho, k

        pr = prove_nested(
            claims, [tuple(b) for b in box], n, position_ok=position_ok, deadline=deadline
        )
        if pr.counterexample is not None:
            name, face = pr.failed_claim
            q, p = face_point(list(pr.counterexample), n, face)
            extra = np.concatenate([q, np.array(p, float) / np.linalg.norm(p)])
            better = estimate(nm, name, box, samples, extra=extra)
            if better.value > ests[name].value:
                ests = dict(ests, **{name: better})
                continue
        if not pr.proved:
            return {
                name: ClaimResult(False, None, e, boxes=pr.boxes, note=pr.failure)
                for name, e in ests.items()
            }
        for name, t in ts.items():
            faces = [{"face": f, "tree": pr.trees[(name, f)]} for f in velocity_faces(name, n)]
            anchor = anchor_point(box, name) if needs_anchor(name) else None
            if anchor is not None and not anchor_ok(model, name, t, anchor):
                out[name] = ClaimResult(
                    False,
                    None,
                    ests[name],
                    boxes=pr.boxes,
                    note="matrix not positive definite at the anchor",
                )
                continue
            leaves = sum(pr.leaves[(name, f)] for f in velocity_faces(name, n))
            wit = {
                "kind": "arb-taylor",
                "claim": name,
                "threshold": t,
                "sign": 1,
                "box": [list(b) for b in box],
                "degree": 2,
                "faces": faces,
                "anchor": anchor,
                "boxes": pr.boxes,
                "leaves": leaves,
                "margin": margin,
                "position_boxes": pr.position_boxes,
            }
            out[name] = ClaimResult(
                True,
                t,
                ests[name],
                wit,
                pr.boxes,
                leaves,
                note=f"margin {margin:g}, {leaves} leaves",
            )
        return out
    return {
        name: ClaimResult(False, None, e, note="estimate kept moving") for name, e in ests.items()
    }


def remaining(deadline: float | None) -> float:
    return math.inf if deadline is None else deadline - time.monotonic()
