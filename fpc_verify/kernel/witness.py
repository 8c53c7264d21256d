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

from fpc_verify.kernel.functions import domain, phi_for, side_of
from fpc_verify.kernel.interval import check_tree
from fpc_verify.kernel.pointwise import other_side
from fpc_verify.model.robot import Robot
from fpc_verify.search.constants import models
from fpc_verify.search.prove import anchor_ok


def _same_box(a, b) -> bool:
    return len(a) == len(b) and all(
        float(x[0]) == float(y[0]) and float(x[1]) == float(y[1]) for x, y in zip(a, b, strict=True)
    )


def check_arb(robot: Robot, w: dict) -> tuple[bool, str]:
    """Re-prove an ``arb-taylor`` witness; returns (ok, message)."""
    _, am = models(robot)
    claim, t, sign = w["claim"], float(w["threshold"]), int(w.get("sign", 1))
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
    req = w.get("requires")
    if claim in ("mu_m", "mu_M", "f_m", "f_M"):
        if not req or req.get("claim") != "detJ_min" or not _same_box(req["box"], box):
            return False, f"{claim}: the congruence argument needs a det J witness on the box"
        ok, msg = check_arb(robot, req)
        if not ok:
            return False, f"{claim}: det J witness: {msg}"
    return True, f"{claim} threshold {t:.9g} re-proved on {total} leaves"


def recheck_bound(robot: Robot, bound_dict: dict, box=None) -> tuple[bool, str]:
    """Re-verify a saved ``Bound.to_dict()`` from its witness (ball/exact arithmetic only).

    Checks that the witness proves the side that matters (``lower`` <= proved minimum bound, or
    ``upper`` >= proved maximum bound), that the other side re-evaluates rigorously at the
    stored point, and, if ``box`` is given, that the witness is for that box.
    """
    name = bound_dict["name"]
    side = bound_dict.get("side", side_of(name))
    if side != side_of(name):
        return False, f"{name}: side {side!r} is wrong (should be {side_of(name)!r})"
    w = bound_dict.get("witness") or {}
    status = bound_dict.get("status")
    if status != "proved":
        return True, f"{name}: {status}, nothing to re-check (no sound bound claimed)"
    if not w:
        return False, f"{name}: marked proved but has no witness"
    kind = w.get("kind")
    value = bound_dict.get("lower") if side == "lower" else bound_dict.get("upper")
    if value is None or not math.isfinite(float(value)):
        return False, f"{name}: proved but the {side} bound is missing"
    if kind == "exact-zero":
        if not name.startswith("B_g"):
            return False, f"{name}: exact-zero witness only applies to B_g"
        from fpc_verify.search.constants import _identically_zero

        _, am = models(robot)
        i = int(name[3:]) - 1
        if not _identically_zero(am.joint.g[i]):
            return False, f"{name}: g_{i + 1} is not identically zero"
        ok, msg = float(value) >= 0, f"{name}: g_{i + 1} = 0 identically"
    elif kind == "sos":
        from fpc_verify.search.sdp import check_sos

        if w.get("claim") != name:
            return False, f"{name}: witness proves {w.get('claim')!r}"
        if box is not None and not _same_box(w["box"], box):
            return False, f"{name}: witness box {w['box']} differs from the workspace {box}"
        t = float(w["threshold"])
        if (side == "lower" and float(value) > t) or (side == "upper" and float(value) < t):
            return False, f"{name}: stated {side} bound {value} not implied by threshold {t}"
        ok, msg = check_sos(robot, w)
        req = w.get("requires")
        if ok:
            if not req or req.get("claim") != "detJ_min" or not _same_box(req["box"], w["box"]):
                return False, f"{name}: the congruence argument needs a det J witness on the box"
            r_ok, r_msg = check_arb(robot, req)
            if not r_ok:
                return False, f"{name}: det J witness: {r_msg}"
        msg = f"{name}: {msg}"
    elif kind == "arb-taylor":
        claim = w.get("claim")
        allowed = {name} | ({"k_F"} if name in ("k_c", "k_c34") else set())
        if claim not in allowed:
            return False, f"{name}: witness proves {claim!r}, not {name}"
        if box is not None and not _same_box(w["box"], box):
            return False, f"{name}: witness box {w['box']} differs from the workspace {box}"
        t = float(w["threshold"])
        if (side == "lower" and float(value) > t) or (side == "upper" and float(value) < t):
            return False, f"{name}: stated {side} bound {value} not implied by threshold {t}"
        ok, msg = check_arb(robot, w)
        msg = f"{name}: {msg}"
    else:
        return False, f"{name}: unknown witness kind {kind!r}"
    if ok and w.get("global"):
        from fpc_verify.search.constants import PERIOD_BOX, periodic_in

        _, am = models(robot)
        i = int(name[3:]) - 1
        wide = all(
            float(lo) <= -PERIOD_BOX and float(hi) >= PERIOD_BOX
            for lo, hi in w.get("box", [[-PERIOD_BOX, PERIOD_BOX]] * robot.n)
        )
        if not (name.startswith("B_g") and wide and all(periodic_in(robot, am.joint.g[i]))):
            return False, f"{name}: global bound needs g 2 pi-periodic and a full-period box"
        msg += "; g is 2 pi-periodic in every joint, so the bound holds on all of R^n"
    if not ok:
        return False, msg
    for alt in w.get("alternatives", []):
        if alt.get("kind") == "sos":
            from fpc_verify.search.sdp import check_sos

            a_ok, a_msg = check_sos(robot, alt)
        else:
            a_ok, a_msg = check_arb(robot, alt)
        if not a_ok:
            return False, f"{name}: alternative witness: {a_msg}"
        msg += f"; alternative re-checked ({a_msg})"
    o = w.get("other_side")
    other = bound_dict.get("upper") if side == "lower" else bound_dict.get("lower")
    if o is not None and other is not None:
        _, am = models(robot)
        val, _ = other_side(am, name, o["q"], o.get("v"))
        sampled = float(bound_dict.get("sampled", val))
        fixed = max(val, sampled) if side == "lower" else min(val, sampled)
        if (side == "lower" and float(other) < fixed) or (side == "upper" and float(other) > fixed):
            return False, f"{name}: other side {other} not re-derived ({fixed})"
    return True, msg
