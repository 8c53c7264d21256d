"""workspace_constants: every constant of Properties 2-6 over a joint box, sampled and proved."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
from flint import arb

from fpc_verify.errors import InputError
from fpc_verify.kernel.arbmodel import ArbModel, arb_model
from fpc_verify.kernel.bound import Bound, constant_names
from fpc_verify.kernel.functions import side_of
from fpc_verify.kernel.periodic import PERIOD_BOX, periodic_in
from fpc_verify.kernel.pointwise import other_side
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED
from fpc_verify.kernel.witness import identically_zero
from fpc_verify.model.robot import Robot
from fpc_verify.model.symbolic import NumericModel
from fpc_verify.parallel import run_jobs, workers_for
from fpc_verify.search.prove import ClaimResult, prove_claim, prove_velocity, remaining
from fpc_verify.search.sampling import Estimate, estimate, points

#: How much looser than the sampled value the Frobenius bound of k_c / k_c34 may be before the
#: exact face-based claims are tried (they cost far more: the velocity directions are bisected).
FROBENIUS_SLACK = 0.01

#: Largest n for which the exact velocity claims are tried automatically.
EXACT_VELOCITY_MAX_N = 2


def models(robot: Robot) -> tuple[NumericModel, ArbModel]:
    """Compiled float and ball evaluators of ``robot`` (built once per robot object)."""
    am = arb_model(robot)
    nm = _NUMERIC.get(id(robot))
    if nm is None or nm[0] is not robot:
        if len(_NUMERIC) > 8:
            _NUMERIC.clear()
        nm = _NUMERIC[id(robot)] = (robot, NumericModel(robot))
    return nm[1], am


_NUMERIC: dict[int, tuple[Robot, NumericModel]] = {}

#: Constants ``only=`` cannot ask for (the velocity ones and det J come with the full set).
_NOT_ALONE = ("detJ_min", "k_c", "k_c34")


def check_box(robot: Robot, box) -> list[tuple[float, float]]:
    src = robot.source or "workspace"
    try:
        out = [(float(lo), float(hi)) for lo, hi in box]
    except (TypeError, ValueError) as exc:
        raise InputError(src, "workspace", f"expected (lo, hi) per joint: {exc}") from None
    if len(out) != robot.n:
        raise InputError(src, "workspace", f"{len(out)} ranges for {robot.n} joints")
    for i, (lo, hi) in enumerate(out):
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise InputError(
                src, "workspace", f"joint {i + 1}: need finite lo < hi, got [{lo}, {hi}]"
            )
    return out


def singularity_check(
    nm: NumericModel, am: ArbModel, robot: Robot, box, samples: int
) -> tuple[int, float]:
    """The sign of det J on the box and max |det J| sampled; raises InputError if the box
    holds a singularity that sampling finds (a sign change, or |det J| ~ 0)."""
    Q = points(box, max(samples, 4096), velocity=False, seed=7)
    d = nm.detJ(Q)
    src = robot.source or "workspace"
    pos, neg = d > 0, d < 0
    if pos.any() and neg.any():
        # det J changes sign: by continuity it vanishes on the segment between two samples.
        a = Q[np.where(pos)[0][np.argmin(d[pos])]]
        b = Q[np.where(neg)[0][np.argmax(d[neg])]]
        da, db = am.detJ([arb(x) for x in a]), am.detJ([arb(x) for x in b])
        for _ in range(200):
            mid = (a + b) / 2
            if nm.detJ(mid[None])[0] > 0:
                a = mid
            else:
                b = mid
        root = ", ".join(f"{x:.4g}" for x in np.degrees((a + b) / 2))
        how = (
            "proved: det J has opposite signs at two points of the box"
            if (da > 0 and db < 0)
            else "det J changes sign in the samples"
        )
        raise InputError(
            src,
            "workspace",
            f"the box contains a singular configuration: det J = 0 near q = "
            f"[{root}] deg ({how}); the task-space model (3) and Properties 4-6 "
            "do not hold there: shrink the workspace box",
        )
    k = int(np.argmin(np.abs(d)))
    scale = float(np.max(np.abs(d)))
    if scale == 0 or abs(d[k]) <= 1e-12 * scale:
        where = ", ".join(f"{x:.4g}" for x in np.degrees(Q[k]))
        raise InputError(
            src,
            "workspace",
            f"the box contains a singular configuration: det J = {d[k]:.3g} at "
            f"q = [{where}] deg; the task-space model (3) needs det J != 0: "
            "shrink the workspace box",
        )
    return 1 if pos.any() else -1, scale


def workspace_constants(
    robot: Robot,
    box,
    samples: int = 20000,
    sound: bool = True,
    progress: Callable[[float, str], None] | None = None,
    *,
    time_budget: float | None = None,
    exact_velocity: bool | None = None,
    sos: bool = True,
    cache: bool = False,
    workers: int | None = None,
    only: tuple[str, ...] | None = None,
) -> dict[str, Bound]:
    """The constants of Properties 2-6 over the joint box ``box`` (radians, one (lo, hi) each).

    Definitions (all over q in the box, H_x, C_x, F_x of (3)):

    * ``mu_m = min lambda_min(H_x(q))``, ``mu_M = max lambda_max(H_x(q))`` (Property 4);
    * ``f_m``, ``f_M`` the same for F_x (Property 6);
    * ``k_c = max_{|v| = 1} ||C_x(q, v) v||`` (Property 5; C_x(q, xdot) is linear in xdot);
    * ``k_c34 = max_{|v| = 1} ||C_x(q, v)||_2``: the form (34) needs, since it bounds
      |xdot^T C_x s| for s independent of xdot (k_c34 >= k_c);
    * ``B_gi = max |g_i(q)|`` (Property 2, over the box), ``B_Ji = max ||J_i^T(q)||``, the
      norm of column i of J (Property 3), ``detJ_min = min |det J(q)|``.

    Each gets a sampled estimate (dense Sobol sampling plus L-BFGS-B refinement, with the worst
    configuration) and, if ``sound``, a proved bound from Taylor models in arb ball arithmetic
    over an adaptive bisection (:mod:`.interval`), with a witness :func:`recheck_bound` can
    re-check. H_x >= mu I is proved as det(H - mu J^T J) > 0 (J invertible, congruence) plus
    positive definiteness at one point, and likewise for F_x. k_c and k_c34 are first bounded
    by the position-only Frobenius form k_c <= k_c34 <= max_q sqrt(lambda_max(G(q))),
    G_kl = <C_x(q, e_k), C_x(q, e_l)>_F; if that is more than 1 % above the sampled value
    (or ``exact_velocity``), the exact definitions are proved with the velocity directions
    bisected too (automatically only for n <= 2: for n = 3 that costs minutes, so it runs
    only with ``exact_velocity=True``; ``time_budget`` (s) bounds the whole call).

    For mu_m, mu_M, f_m, f_M of small robots (``sos``) an SOS certificate (:mod:`.sdp`, solved
    by cvxpy + clarabel, rounded, checked exactly) is also tried; the tighter of the two proved
    bounds is reported, the other kept as an alternative witness.

    The box is taken exactly as the given floats (a box in degrees converted to radians is the
    float box it converts to).

    ``workers``: processes (forked) the independent claims are proved in (default
    :data:`WORKERS`); the results are the same as with one.

    ``cache``: reuse the constants of an earlier run on the same robot, box and settings from
    the disk cache (:mod:`fpc_verify.cache`) once the kernel re-checks every witness (a failed
    re-check recomputes them); a sound result is stored there (with ``time_budget`` too: only
    a result whose every bound is proved is stored, and a proved bound does not depend on the
    budget).

    ``only``: just these position constants (``B_gi``, ``B_Ji``, ``mu_m``, ``mu_M``, ``f_m``,
    ``f_M``; det J is still checked for singularities by sampling), e.g. the B_g, B_J that u_M
    (41) rests on for a repair's box; the result holds exactly these names.

    Raises
    ------
    InputError
        If the box is malformed or contains a singular configuration (det J = 0), with its
        location in degrees.
    """
    box = check_box(robot, box)
    report = progress or (lambda f, m: None)
    if only is not None:
        only = tuple(only)
        bad = [k for k in only if k not in constant_names(robot.n) or k in _NOT_ALONE]
        if bad or not only:
            raise ValueError(f"only: not position constants of this robot: {bad or only}")
    if cache and sound:
        from fpc_verify.cache import cached_constants

        settings = {"samples": int(samples), "exact_velocity": exact_velocity, "sos": bool(sos)}
        if only is not None:
            settings["only"] = list(only)
        out, how = cached_constants(
            robot,
            box,
            lambda: workspace_constants(
                robot,
                box,
                samples,
                True,
                progress,
                time_budget=time_budget,
                exact_velocity=exact_velocity,
                sos=sos,
                workers=workers,
                only=only,
            ),
            names=only,
            **settings,
        )
        report(1.0, f"constants: cache {how}")
        return out
    nm, am = models(robot)
    n = robot.n
    report(0.0, "sampling det J")
    sign, det_scale = singularity_check(nm, am, robot, box, samples)
    deadline = None if time_budget is None else time.monotonic() + time_budget
    congruence = ("mu_m", "mu_M", "f_m", "f_M")
    need_det = only is None or any(k in only for k in congruence)
    if only is None:
        names = constant_names(n)
    else:  # det J is proved only for the congruence behind mu / f
        names = (["detJ_min"] if need_det else []) + list(only)
    ests: dict[str, Estimate] = {}
    for i, name in enumerate(names):
        report(0.3 * i / len(names) if sound else i / len(names), f"sampling {name}")
        ests[name] = estimate(nm, name, box, samples)
    out: dict[str, Bound] = {}
    if not sound:
        for name in names:
            out[name] = _bound(am, name, ests[name], None, box, sound=False)
        report(1.0, "sampled estimates done")
        return out if only is None else {k: out[k] for k in only}
    det = None
    if need_det:
        report(0.3, "proving det J bounded away from 0")
        det = prove_claim(nm, am, "detJ_min", box, ests["detJ_min"], sign, deadline)
        if not det.proved and det.estimate.value <= 1e-9 * det_scale:
            # The refinement behind the failed proof walked to det J ~ 0 (a zero without a
            # sign change, which sampling alone misses).
            where = ", ".join(f"{x:.4g}" for x in np.degrees(det.estimate.q))
            raise InputError(
                robot.source or "workspace",
                "workspace",
                f"the box contains a singular configuration: |det J| = "
                f"{det.estimate.value:.3g} at q = [{where}] deg; the task-space model (3) needs "
                "det J != 0: shrink the workspace box",
            )
        out["detJ_min"] = _bound(am, "detJ_min", det.estimate, det, box)
    position = (
        list(congruence) + [f"B_g{i + 1}" for i in range(n)] + [f"B_J{i + 1}" for i in range(n)]
    )

    def position_claim(name: str) -> ClaimResult:
        res = _zero_bound(am, name, ests[name])
        if res is None:
            res = prove_claim(nm, am, name, box, ests[name], sign, deadline)
        if name in congruence and res.proved:
            if det.proved:
                res.witness["requires"] = det.witness
                if sos:
                    res = _with_sos(robot, name, box, res, det)
            else:
                res = ClaimResult(
                    False,
                    None,
                    res.estimate,
                    boxes=res.boxes,
                    note="det J != 0 on the box not proved: the congruence "
                    "H_x >= mu I <=> H - mu J^T J >= 0 needs it",
                )
        return res

    if only is not None:
        position = [k for k in position if k in only]
        done = run_jobs({k: (lambda k=k: position_claim(k)) for k in position}, workers)
        for name in position:
            out[name] = _bound(am, name, done[name].estimate, done[name], box)
        report(1.0, "constants done")
        return {name: out[name] for name in only}

    # k_F is the costliest claim for n >= 3: its bisection is split over the workers; the
    # position claims (with their SOS searches) then run side by side.
    report(0.35, "proving k_c, k_c34 (Frobenius form)")
    kF = prove_claim(
        nm,
        am,
        "k_F",
        box,
        estimate(nm, "k_F", box, samples),
        1,
        deadline,
        workers=workers_for(workers),
    )
    report(0.45, f"proving {', '.join(position)}")
    jobs = {name: (lambda name=name: position_claim(name)) for name in position}
    done = run_jobs(jobs, workers)
    for name in position:
        out[name] = _bound(am, name, done[name].estimate, done[name], box)
    vel = {name: kF for name in ("k_c", "k_c34")}
    loose = [
        name
        for name in ("k_c", "k_c34")
        if not kF.proved or kF.threshold > (1 + FROBENIUS_SLACK) * ests[name].value
    ]
    # The exact claims bisect n - 1 velocity coordinates per face as well: cheap for n = 2,
    # minutes for n = 3, so by default only tried there (or when asked).
    auto = exact_velocity is None and loose and n <= EXACT_VELOCITY_MAX_N
    if exact_velocity or (auto and remaining(deadline) > 0):
        report(0.7, "proving k_c, k_c34 (velocity directions bisected)")
        which = ("k_c", "k_c34") if exact_velocity else tuple(loose)
        exact = prove_velocity(nm, am, box, {k: ests[k] for k in which}, deadline)
        for name, res in exact.items():
            if res.proved and (not kF.proved or res.threshold < kF.threshold):
                vel[name] = res
            ests[name] = res.estimate
    for name in ("k_c", "k_c34"):
        out[name] = _bound(am, name, ests[name], vel[name], box)
    report(1.0, "constants done")
    return {name: out[name] for name in names}


def global_gravity_bounds(robot: Robot, samples: int = 20000) -> dict[str, Bound]:
    """B_gi = max over all of R^n of |g_i(q)|: Property 2 as the paper states it.

    Valid when g_i is 2 pi-periodic in every joint (revolute joints, q entering only through
    sin and cos of integer combinations; checked exactly): then R^n is covered by the box
    [-3.2, 3.2]^n, on which the bound is proved like the workspace ones. Otherwise the bound is
    ``not refuted`` with the reason (a prismatic joint can make g unbounded on R^n).
    """
    nm, am = models(robot)
    n = robot.n
    box = [(-PERIOD_BOX, PERIOD_BOX)] * n
    out = {}
    for i in range(n):
        name = f"B_g{i + 1}"
        est = estimate(nm, name, box, samples)
        per = periodic_in(robot, am.joint.g[i])
        if not all(per):
            bad = ", ".join(str(q) for q, ok in zip(robot.q, per, strict=True) if not ok)
            res = ClaimResult(False, None, est, note=f"g_{i + 1} is not 2 pi-periodic in {bad}")
        else:
            res = _zero_bound(am, name, est) or prove_claim(nm, am, name, box, est)
            if res.proved:
                res.witness["global"] = True
        out[name] = _bound(am, name, res.estimate, res, box)
    return out


def _with_sos(robot: Robot, name: str, box, res: ClaimResult, det: ClaimResult) -> ClaimResult:
    """The arb result, or the SOS one if it is tighter (the other kept in ``alternatives``)."""
    from fpc_verify.search.sdp import propose

    try:
        wit, why = propose(robot, name, box)
    except Exception as exc:  # a solver problem never costs the arb bound
        wit, why = None, f"{type(exc).__name__}: {exc}"
    if wit is None:
        res.witness["sos"] = f"not used: {why}"
        return res
    wit["requires"] = det.witness
    t = wit["threshold"]
    tighter = t > res.threshold if side_of(name) == "lower" else t < res.threshold
    if not tighter:
        res.witness.setdefault("alternatives", []).append(wit)
        return res
    arb_w = dict(res.witness)
    wit["alternatives"] = [arb_w]
    return ClaimResult(
        True, t, res.estimate, wit, res.boxes, res.leaves, note=f"SOS; arb gives {res.threshold:g}"
    )


def _zero_bound(am: ArbModel, name: str, est: Estimate) -> ClaimResult | None:
    """B_gi = 0 exactly when g_i vanishes identically (e.g. gravity along the joint axes)."""
    if not name.startswith("B_g") or est.value != 0:
        return None
    i = int(name[3:]) - 1
    if identically_zero(am.joint.g[i]):
        return ClaimResult(
            True,
            0.0,
            est,
            {"kind": "exact-zero", "claim": name, "expression": f"g_{i + 1}"},
            note="g_i = 0 identically",
        )
    return None


def _bound(
    am: ArbModel, name: str, est: Estimate, res: ClaimResult | None, box, sound: bool = True
) -> Bound:
    side = side_of(name)
    q = tuple(float(x) for x in est.q)
    if not sound:
        return Bound(
            name,
            est.value,
            None,
            None,
            NOT_REFUTED,
            side,
            q,
            f"sampled ({est.count} evaluations), no sound bound requested",
            {},
        )
    other, data = other_side(am, name, est.q, est.v)
    if not math.isfinite(other):
        other = None
    if other is not None:
        # Any value beyond a sound bound is a sound bound: keep the float estimate inside.
        other = max(other, est.value) if side == "lower" else min(other, est.value)
    witness = dict(res.witness) if res and res.proved else {}
    if witness:
        witness["other_side"] = data
    lower = upper = None
    if side == "lower":
        upper = other
        if res and res.proved:
            lower = res.threshold
    else:
        lower = other
        if res and res.proved:
            upper = res.threshold
    status = PROVED if res and res.proved else NOT_REFUTED
    if name in ("mu_m", "f_m", "detJ_min") and upper is not None and upper <= 0:
        status = REFUTED  # e.g. F = 0: f_m > 0 of Property 6 fails at worst_q
        lower = None
    method = _method(name, res, est)
    return Bound(name, est.value, lower, upper, status, side, q, method, witness)


def _method(name: str, res: ClaimResult | None, est: Estimate) -> str:
    if res is None or not res.proved:
        why = res.note if res else "not attempted"
        return f"sampled ({est.count} evaluations); sound bound not proved: {why}"
    w = res.witness
    if w.get("kind") == "exact-zero":
        return "exact: g_i(q) = 0 identically"
    if w.get("kind") == "sos":
        size = len(w["gram0"])
        alt = w.get("alternatives", [{}])[0]
        return (
            f"SOS certificate (degree {2 * max(map(sum, w['basis0']))}, {size}x{size} Gram "
            f"matrix from cvxpy + clarabel, rounded to rationals, identity and PSD checked "
            f"exactly) + det J != 0 (arb); arb Taylor-model subdivision gives "
            f"{alt.get('threshold')} ({alt.get('leaves')} leaves)"
        )
    via = ""
    if w.get("claim") == "k_F" and name in ("k_c", "k_c34"):
        via = "Frobenius form: k_c <= k_c34 <= max sqrt(lambda_max <C_x(q,e_k), C_x(q,e_l)>_F), "
    test = ""
    if w.get("anchor") is not None:
        test = ", determinant test + PD anchor"
    sos = ""
    alts = [a for a in w.get("alternatives", []) if a.get("kind") == "sos"]
    if alts:
        sos = f"; SOS alternative gives {alts[0]['threshold']}"
    elif isinstance(w.get("sos"), str):
        sos = f"; SOS {w['sos']}"
    return (
        f"{via}arb Taylor-model subdivision ({w.get('leaves')} leaves, {w.get('boxes')} "
        f"boxes{test}, margin {w.get('margin'):g}){sos}"
    )
