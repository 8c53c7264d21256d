"""Re-check a saved bound from its witness: ball or exact arithmetic only, no solver, no sampling.

Witness kinds:

``arb-taylor``
    ``claim``, ``threshold``, ``sign``, ``box``, ``faces`` (one bisection tree per velocity face,
    see :mod:`.interval`), ``anchor`` (for determinant tests), ``requires`` (the det J witness a
    congruence argument needs), ``other_side`` (the point, and vectors, of the rigorous value on
    the other side). Every leaf is re-proved with the same Taylor-model bound.
``exact-zero``
    g_i simplifies to 0.
``sos`` (in ``alternatives``)
    a rounded SOS certificate, re-checked by :func:`.sdp.check_sos` in exact rationals.
"""

from __future__ import annotations

import math

import sympy as sp

from fpc_verify.kernel.arbmodel import arb_model
from fpc_verify.kernel.functions import anchor_ok, domain, phi_for, side_of
from fpc_verify.kernel.interval import check_tree
from fpc_verify.kernel.pointwise import other_side
from fpc_verify.kernel.sos import check_sos
from fpc_verify.model.robot import Robot


def identically_zero(expr) -> bool:
    """``expr`` simplifies to 0 (exact: sympy, trigonometric identities expanded)."""
    return sp.simplify(sp.expand_trig(expr)) == 0


def _in_box(q, box) -> bool:
    return len(q) == len(box) and all(
        float(lo) <= float(x) <= float(hi) for x, (lo, hi) in zip(q, box, strict=True)
    )


def _same_box(a, b) -> bool:
    return len(a) == len(b) and all(
        float(x[0]) == float(y[0]) and float(x[1]) == float(y[1]) for x, y in zip(a, b, strict=True)
    )


def check_arb(robot: Robot, w: dict) -> tuple[bool, str]:
    """Re-prove an ``arb-taylor`` witness; returns (ok, message)."""
    am = arb_model(robot)
    claim, t, sign = w["claim"], float(w["threshold"]), w.get("sign", 1)
    if sign not in (1, -1):
        return False, f"witness sign {sign!r} is not +1 or -1"
    box = [tuple(map(float, b)) for b in w["box"]]
    if len(box) != robot.n:
        return False, f"witness box has {len(box)} ranges for {robot.n} joints"
    total = 0
    faces = w["faces"]
    want = list(range(robot.n)) if claim in ("k_c", "k_c34") else [0]
    if sorted(int(f["face"]) for f in faces) != want:
        return False, f"witness faces {[f['face'] for f in faces]} do not cover {want}"
    for f in faces:
        face = int(f["face"])
        ok, msg, leaves = check_tree(
            phi_for(am, claim, t, sign, face), domain(claim, box, face), f["tree"]
        )
        total += leaves
        if not ok:
            return False, f"{claim} <= / >= {t:g}: face {face}: {msg}"
    if w.get("anchor") is not None and not anchor_ok(am, claim, t, [float(x) for x in w["anchor"]]):
        return False, f"{claim}: matrix not positive definite at the anchor"
    if claim == "detJ_min" and not t > 0:
        return False, "det J threshold must be positive"
    if claim in ("mu_m", "mu_M", "f_m", "f_M") and (bad := _det_j(robot, claim, w, box)):
        return False, bad
    return True, f"{claim} threshold {t:.9g} re-proved on {total} leaves"


def _det_j(robot: Robot, claim: str, w: dict, box) -> str | None:
    """The det J witness the congruence argument needs: None if it re-proves, else why not."""
    req = w.get("requires")
    if not req or req.get("claim") != "detJ_min" or not _same_box(req["box"], box):
        return f"{claim}: the congruence argument needs a det J witness on the box"
    ok, msg = check_arb(robot, req)
    return None if ok else f"{claim}: det J witness: {msg}"


def recheck_bound(
    robot: Robot, bound_dict: dict, box=None, *, key: str | None = None
) -> tuple[bool, str]:
    """Re-verify a saved ``Bound.to_dict()`` from its witness (ball/exact arithmetic only).

    ``key`` is the constant the entry is used as (a certificate's dictionary key; default the
    entry's ``name``): everything is checked against it, and an entry naming another constant
    is rejected. The witness must prove that constant on ``box`` (``recheck`` passes the
    workspace; ``None`` accepts the witness's own box, e.g. for a global B_g), on the side that
    matters (``lower`` <= proved minimum bound, ``upper`` >= proved maximum bound); the other
    side must re-evaluate rigorously at the stored point, which must lie in the box.
    """
    name = bound_dict.get("name") if key is None else key
    if bound_dict.get("name") != name or not isinstance(name, str):
        return False, f"{key}: entry names {bound_dict.get('name')!r}, stored under {key!r}"
    side = side_of(name)
    if bound_dict.get("side") != side:
        return False, f"{name}: side {bound_dict.get('side')!r} is wrong (should be {side!r})"
    w = bound_dict.get("witness") or {}
    status = bound_dict.get("status")
    if status != "proved":
        msg = f"{name}: {status}, no sound bound claimed"
        if w.get("other_side") is None:
            return True, msg + ", nothing to re-check"
        return _check_other_side(robot, name, side, bound_dict, box, w["other_side"], msg)
    if not w:
        return False, f"{name}: marked proved but has no witness"
    kind = w.get("kind")
    value = bound_dict.get("lower") if side == "lower" else bound_dict.get("upper")
    if value is None or not math.isfinite(float(value)):
        return False, f"{name}: proved but the {side} bound is missing"
    if kind == "exact-zero":
        if not name.startswith("B_g") or w.get("claim", name) != name:
            return (
                False,
                f"{name}: exact-zero witness only applies to B_g (claims {w.get('claim')!r})",
            )
        am = arb_model(robot)
        i = int(name[3:]) - 1
        if not identically_zero(am.joint.g[i]):
            return False, f"{name}: g_{i + 1} is not identically zero"
        ok, msg = float(value) >= 0, f"{name}: g_{i + 1} = 0 identically"
    elif kind in ("sos", "arb-taylor"):
        claim = w.get("claim")
        allowed = {name} | ({"k_F"} if name in ("k_c", "k_c34") and kind == "arb-taylor" else set())
        if claim not in allowed:
            return False, f"{name}: witness proves {claim!r}, not {name}"
        if box is not None and not _same_box(w["box"], box):
            return False, f"{name}: witness box {w['box']} differs from the workspace {box}"
        t = float(w["threshold"])
        if (side == "lower" and float(value) > t) or (side == "upper" and float(value) < t):
            return False, f"{name}: stated {side} bound {value} not implied by threshold {t}"
        ok, msg = check_sos(robot, w) if kind == "sos" else check_arb(robot, w)
        if ok and kind == "sos" and (bad := _det_j(robot, name, w, w["box"])):
            return False, bad
        msg = f"{name}: {msg}"
    else:
        return False, f"{name}: unknown witness kind {kind!r}"
    if ok and w.get("global"):  # a bound on all of R^n (the API's; never a certificate's)
        from fpc_verify.kernel.periodic import check_global

        ok, msg = check_global(robot, name, w, box, msg)
    if not ok:
        return False, msg
    wbox = box if box is not None else w.get("box")
    for alt in w.get("alternatives", []):
        if alt.get("claim") not in (name, "k_F") or not _same_box(alt.get("box", []), wbox):
            return False, f"{name}: alternative witness is for {alt.get('claim')!r} on another box"
        a_ok, a_msg = check_sos(robot, alt) if alt.get("kind") == "sos" else check_arb(robot, alt)
        if not a_ok:
            return False, f"{name}: alternative witness: {a_msg}"
        msg += f"; alternative re-checked ({a_msg})"
    return _check_other_side(robot, name, side, bound_dict, wbox, w.get("other_side"), msg)


def _check_other_side(robot, name, side, bound_dict, box, o, msg) -> tuple[bool, str]:
    """The attained side: a rigorous value at a point of the box (the extreme is no better)."""
    other = bound_dict.get("upper") if side == "lower" else bound_dict.get("lower")
    if other is None:
        return True, msg
    if o is None:
        return False, f"{name}: {'upper' if side == 'lower' else 'lower'} side {other} has no point"
    if box is not None and not _in_box(o["q"], box):
        return False, f"{name}: other-side point {o['q']} is outside the workspace"
    val, _ = other_side(arb_model(robot), name, o["q"], o.get("v"))
    if val is None or not math.isfinite(val):
        return False, f"{name}: other side not re-derived at {o['q']}"
    if (side == "lower" and float(other) < val) or (side == "upper" and float(other) > val):
        return False, f"{name}: other side {other} not re-derived ({val})"
    return True, msg
