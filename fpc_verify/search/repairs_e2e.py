"""Repairs that reach a yes: changes after which the end-to-end statement is certified.

The end-to-end statements (:mod:`fpc_verify.paper.end_to_end`: Proposition 1'' for a plane
with the controller in the wall frame, 1' for a spring) conclude from the scenario's own start
when (41) holds with a sound u_M over the box W, det J != 0 on W, q* is the only preimage of the
equilibrium in W, and V(0) < l*(W) = min over the boundary of W of U - U*. The changes tried,
smallest first:

* the wall frame instead of the world frame (``--set controller.frame="wall"``): world-frame
  gains on a plane have a curl in their stiffness field, so no statement of this family covers
  them (:mod:`fpc_verify.paper.local_stability` says what holds locally);
* the idle tangential terms: on a frictionless wall the tangential force is zero, so with a
  tangential force target f_dt = 0 the terms sigma_Ft and s_Et are constant zero and M_Ft, M_Et
  only spend the budget of (41); they are set small;
* a stiffer tangential axis (K_Pt, M_Pt): U grows faster along the wall, where the boundary of
  W is closest to x* in storage while V(0) is mostly stored along the normal;
* a common scale of the other M's (and L's with them) so that (41) holds against u_M;
* a larger W inside the nonsingular set: the face where l*(W) is attained is pushed outward
  while the kernel still proves det J != 0 on the box (``prove_nonzero``).

The search is untrusted and fast: it uses the ball-arithmetic V(0) and l*(W) bounds of
:mod:`fpc_verify.paper.level_sets` on candidate gains. A candidate is only returned after the
full re-certification: the scenario re-read with the repair's ``--set`` options (exactly what the
user will run), the workspace constants proved again on a changed box, the sound u_M lower bound
from them by the certificate's own code (:func:`fpc_verify.certify.derived`; the certificate's
``u_M.lower`` when the box is unchanged), and :func:`fpc_verify.paper.end_to_end.evaluate`
giving ``cited`` with every check ``proved``. The workspace side is :mod:`.repairs_box`.
"""

from __future__ import annotations

import copy
import itertools
import math
import time
from dataclasses import dataclass, replace

from flint import ctx

from fpc_verify.errors import InputError
from fpc_verify.kernel.status import CITED, PROVED
from fpc_verify.search.repairs_box import (  # noqa: F401 (part of this module's API)
    Nonsingular,
    Storage,
    box_overrides,
    grow,
    workspace_option,
)

PREC = 128
#: the idle tangential M_Ft, M_Et as a fraction of the sound u_M lower bound
IDLE_FRACTION = 0.005
#: tangential ladders: factors of K_Pt and of M_Pt (L_Pt with it), tried smallest change first
K_PT_FACTORS = (1.0, 2.0, 4.0, 10.0)
M_PT_FACTORS = (1.0, 1.5, 2.0, 3.2)
#: the margin the search keeps on (41) (the re-certification needs none): 1 % below u_M, so a
#: run with fewer samples (a slightly looser proved u_M) still certifies
SAFETY = 1e-2


def statement_frame(sc) -> str | None:
    """The end-to-end statement that can apply: "wall" (1'', plane, m = 2), "spring" (1')."""
    env = sc.environment
    if env.kind == "plane" and sc.m == 2:
        return "wall"
    if env.kind == "spring":
        return "spring"
    return None


def lhs_41(g) -> float:
    """sqrt(sum_j (M_Fj + M_Pj + M_Dj + M_Ej)^2), the left side of (41) (either frame)."""
    return math.sqrt(
        sum((g.M_F[j] + g.M_P[j] + g.M_D[j] + g.M_E[j]) ** 2 for j in range(len(g.M_P)))
    )


# -- gain changes -------------------------------------------------------------------------------


def _set_term(g, ch: dict, term: str, j: int, M_new: float) -> None:
    """M_term[j] = M_new in ``ch`` (L with it, keeping L / M)."""
    M = list(ch.get(f"M_{term}", getattr(g, f"M_{term}")))
    L0 = getattr(g, f"L_{term}")
    L = None if L0 is None else list(ch.get(f"L_{term}", L0))
    old = getattr(g, f"M_{term}")[j]
    M[j] = M_new
    ch[f"M_{term}"] = M
    if L is not None:
        L[j] = float(f"{M_new * (L0[j] / old):.12g}")
        ch[f"L_{term}"] = L


def tangential_idle(sc) -> bool:
    """True when the tangential force target is zero (to 1e-9 relative): sigma_Ft, s_Et idle."""
    n1, n2 = sc.environment.normal
    fd = sc.targets.f_d_eq1
    f_t = -n2 * fd[0] + n1 * fd[1]
    return abs(f_t) <= 1e-9 * max(1.0, math.hypot(*fd))


def fit_41(g, ch: dict, fixed: set[tuple[str, int]], u_M: float) -> dict | None:
    """Scale every M not in ``fixed`` by the largest common c <= 1 with (41) strict, or None."""
    from fpc_verify.search.repairs import round_down

    cur = replace(g, **{k: tuple(v) for k, v in ch.items()})
    m = len(g.M_P)
    free = [sum(getattr(cur, f"M_{t}")[j] for t in "PFDE" if (t, j) not in fixed) for j in range(m)]
    held = [sum(getattr(cur, f"M_{t}")[j] for t in "PFDE" if (t, j) in fixed) for j in range(m)]
    if lhs_41(cur) < u_M * (1 - SAFETY):
        return ch
    a = sum(s * s for s in free)
    b = 2 * sum(s * f for s, f in zip(free, held, strict=True))
    c0 = sum(f * f for f in held) - (u_M * (1 - SAFETY)) ** 2
    if c0 >= 0 or a == 0:
        return None
    c = (-b + math.sqrt(b * b - 4 * a * c0)) / (2 * a)
    out = dict(ch)
    for t in "PFDE":
        for j in range(m):
            if (t, j) not in fixed:
                _set_term(cur, out, t, j, round_down(c * getattr(cur, f"M_{t}")[j], 3))
    return out


def candidate(sc, u_M: float, kf: float, mf: float) -> tuple[str, dict] | None:
    """(title, changes): K_Pt x kf, M_Pt x mf, the idle tangential terms small (a plane with
    f_dt = 0), then the other M's scaled for (41) against ``u_M``; None if (41) cannot hold."""
    from fpc_verify.search.repairs import round_down

    g = sc.gains
    ch, fixed, parts = {}, set(), []
    if statement_frame(sc) == "wall" and tangential_idle(sc):
        small = round_down(IDLE_FRACTION * u_M, 2)
        if any(getattr(g, f"M_{t}")[0] > small for t in "FE"):
            for t in "FE":
                _set_term(g, ch, t, 0, min(small, getattr(g, f"M_{t}")[0]))
            parts.append(f"idle tangential M_Ft, M_Et = {small:g} (f_dt = 0, frictionless wall)")
        fixed |= {("F", 0), ("E", 0)}
    if kf != 1.0:
        ch["K_P"] = [float(f"{g.K_P[0] * kf:.6g}"), *g.K_P[1:]]
    if mf != 1.0:
        _set_term(g, ch, "P", 0, float(f"{g.M_P[0] * mf:.4g}"))
    if kf != 1.0 or mf != 1.0:
        fixed.add(("P", 0))
        parts.append(f"tangential K_Pt x{kf:g}, M_Pt x{mf:g}")
    fitted = fit_41(g, ch, fixed, u_M)
    if fitted is None:
        return None
    if fitted != ch:
        parts.append("common scale of the other M's (L's with them) for (41)")
    return " + ".join(parts), fitted


def gain_candidates(sc, u_M: float) -> list[tuple[tuple[float, float], str, dict]]:
    """((kf, mf), title, changes) of the gain families, smallest change first (untrusted)."""
    from fpc_verify.search.repairs import _size

    wall = statement_frame(sc) == "wall"
    out = []
    for kf, mf in itertools.product(
        K_PT_FACTORS if wall else (1.0,), M_PT_FACTORS if wall else (1.0,)
    ):
        c = candidate(sc, u_M, kf, mf)
        if c is not None:
            out.append(((kf, mf), *c, _size(sc.gains, c[1])))
    out.sort(key=lambda t: t[3])
    return [t[:3] for t in out]


# -- re-certification ----------------------------------------------------------------------------


def reload(sc, overrides: list[str]):
    """The scenario as ``certify-gains FILE <its options> <overrides>`` reads it: the file's data
    with the user's options already applied (``Scenario.raw``), then ``overrides``, validated."""
    from pathlib import Path

    from fpc_verify.model.scenario import _validate
    from fpc_verify.model.scenario_input import _from_command_line, _set_override

    data = copy.deepcopy(sc.raw)
    keys = [_set_override(data, o) for o in overrides]
    try:
        return _validate(data, sc.source, Path(sc.source), None)
    except InputError as exc:
        raise _from_command_line(exc, sc.source, keys, False) from None


def _gain_overrides(ch: dict) -> list[str]:
    from fpc_verify.search.repairs import _overrides

    return _overrides(ch)


@dataclass(frozen=True)
class Checked:
    """A candidate after the full re-certification."""

    ok: bool
    trial: object
    verdicts: tuple[str, str] | None  # Proposition 1's, (41)'s
    result: object
    u_M: float | None


def sound_u_M(trial, bounds) -> float | None:
    """The lower end of u_M (41) = min_i (T_i - B_gi) / B_Ji from proved bounds, computed by the
    certificate's own code (:func:`fpc_verify.certify.derived`); None if a bound is unproved."""
    from fpc_verify.certify import constant_balls, derived, gain_balls, kappa_of
    from fpc_verify.kernel.arb import lo_float

    with ctx.workprec(PREC):
        iv, _, proved = constant_balls(bounds)
        n = trial.robot.n
        if not all(proved.get(f"{b}{i + 1}") for b in ("B_g", "B_J") for i in range(n)):
            return None
        u = derived(iv, gain_balls(trial), kappa_of(trial.gains))["u_M"]
    return None if u is None else float(lo_float(u))


def recertify(
    sc, overrides: list[str], frame: str, cache: dict, deadline: float, disk: bool = False
) -> Checked:
    """Re-read ``sc`` with ``overrides``; on a changed box prove the workspace constants again;
    the sound u_M lower bound from them; then the end-to-end check, which must be ``cited`` with
    every check ``proved``. For a spring scenario Proposition 1 and (41) are re-run as well (for
    the repair's prop1 / sec4 fields); for a plane Proposition 1 stays not applicable (K_e has
    rank one whatever the gains) and (41) is the end-to-end check's, so only B_g, B_J are
    proved on the new box. ``disk``: reuse constants from the disk cache once the kernel
    re-checks them (:mod:`fpc_verify.cache`)."""
    from fpc_verify.certify import NOT_APPLICABLE, certify
    from fpc_verify.paper.end_to_end_search import evaluate

    trial = same_robot(reload(sc, overrides), sc)
    plane = trial.environment.kind == "plane"
    key = tuple(map(tuple, trial.workspace))
    if key not in cache:
        from fpc_verify.search import workspace_constants

        n = trial.robot.n
        # SOS only tightens mu_m, mu_M, f_m, f_M; u_M rests on B_g, B_J alone
        cache[key] = workspace_constants(
            trial.robot,
            trial.workspace,
            sound=True,
            time_budget=max(1.0, deadline - time.monotonic()),
            sos=False,
            cache=disk,
            only=tuple(f"{b}{i + 1}" for b in ("B_g", "B_J") for i in range(n)) if plane else None,
        )
    bounds = cache[key]
    u = sound_u_M(trial, bounds)
    if u is None:
        return Checked(False, trial, None, None, u)
    res = evaluate(trial, frame, u, obstruction_starts=2)
    ok = res.status == CITED and all(v == PROVED for v in res.checks.values())
    if plane:
        verdicts = (
            NOT_APPLICABLE,
            "certified" if res.checks.get("(41)") == PROVED else "not certified",
        )
    else:
        rc = certify(trial, bounds, sound=True)
        verdicts = (rc.prop1, rc.sec4)
    return Checked(ok, trial, verdicts, res, u)


def same_robot(trial, sc):
    """``trial`` with ``sc``'s robot object when the two models are the same (the overrides of
    a repair never touch the robot file), so the compiled evaluators are reused, not rebuilt."""
    from fpc_verify.cache import robot_hash

    if trial.robot is sc.robot or robot_hash(trial.robot) != robot_hash(sc.robot):
        return trial
    return replace(trial, robot=sc.robot)


def _already_holds(sc, cert, frame: str, bounds) -> bool:
    if frame == "wall" and sc.frame != "wall":
        return False
    u = (cert.quantities.get("u_M") or {}).get("lower")
    if u is None or not lhs_41(sc.gains) < u or not Storage(sc, frame).decide(sc.workspace)[0]:
        return False
    cache = {tuple(map(tuple, sc.workspace)): bounds}
    return recertify(sc, [], frame, cache, time.monotonic() + 60).ok


def propose_end_to_end(
    scenario, cert, bounds, limit: int = 3, time_budget: float = 50.0, cache: bool = False
):
    """Repairs after which the end-to-end statement (1'' or 1') is certified, each re-certified.

    Returns a list of :class:`fpc_verify.search.repairs.Repair` (target ``"end-to-end 1''"`` or
    ``"end-to-end 1'"``), smallest gain change first; at most ``limit``; the search stops after
    ``time_budget`` seconds (what was re-certified by then is returned). ``cache``: the
    constants on a repair's box may come from the disk cache, re-checked by the kernel.
    """
    from fpc_verify.search.repairs import Repair

    frame = statement_frame(scenario)
    u = (cert.quantities.get("u_M") or {}).get("lower")
    if frame is None or u is None or u <= 0 or not cert.sound:
        return []
    deadline = time.monotonic() + time_budget
    if _already_holds(scenario, cert, frame, bounds):
        return []
    base, pre, pre_title = scenario, [], []
    if frame == "wall" and scenario.frame != "wall":
        base = replace(scenario, frame="wall")
        pre, pre_title = ['controller.frame="wall"'], ["wall frame instead of the world frame"]
    nonsingular = Nonsingular(scenario.robot)
    out, seen, disk = [], set(), cache
    cache = {tuple(map(tuple, scenario.workspace)): bounds}
    cands = gain_candidates(base, u)
    trials = [
        replace(base, gains=replace(base.gains, **{k: tuple(v) for k, v in ch.items()}))
        for _, _, ch in cands
    ]
    boxes = GrownBoxes(trials, frame, base.workspace, nonsingular, deadline)
    for k, (knobs, title, ch) in enumerate(cands):
        if len(out) >= limit or time.monotonic() > deadline:
            break
        box = boxes[k]
        if box is None:
            continue
        changed_box = [tuple(b) for b in box] != [tuple(b) for b in base.workspace]
        chk, u_used = None, u
        for _ in range(2):  # a larger box can lower u_M: then fit (41) once more against it
            ovr = pre + _gain_overrides(ch) + (box_overrides(base, box) if changed_box else [])
            if tuple(ovr) in seen:
                break
            seen.add(tuple(ovr))
            try:
                chk = recertify(scenario, ovr, frame, cache, deadline, disk=disk)
            except (InputError, RuntimeError, ValueError):
                chk = None  # e.g. rounding made L >= M: not a valid proposal
                break
            if chk.ok or chk.u_M is None or chk.u_M >= u_used:
                break
            u_used = chk.u_M
            again = candidate(base, u_used, *knobs)
            if again is None:
                break
            title, ch = again
        if chk is None or not chk.ok:
            continue
        res = chk.result
        parts = (
            pre_title
            + [title]
            + (
                [f"W = {workspace_option(base, chk.trial.workspace)} deg (det J != 0 proved)"]
                if changed_box
                else []
            )
        )
        out.append(
            Repair(
                title=" + ".join(p for p in parts if p),
                changes={
                    **({"frame": "wall"} if pre else {}),
                    **ch,
                    **(
                        {"workspace": workspace_option(base, chk.trial.workspace)}
                        if changed_box
                        else {}
                    ),
                },
                overrides=ovr,
                target=f"end-to-end {res.statement_id}",
                verdict="certified",
                prop1=chk.verdicts[0],
                sec4=chk.verdicts[1],
                size=_size_of(scenario.gains, ch),
                evidence=tuple(res.evidence),
                numbers={
                    "V0_upper": res.V0_upper,
                    "l_star_lower": res.level["lower"],
                    "lhs_41": lhs_41(chk.trial.gains),
                    "u_M_lower": chk.u_M,
                },
                workspace=workspace_option(base, chk.trial.workspace) if changed_box else None,
            )
        )
    return out


class GrownBoxes:
    """``grow`` of each candidate, computed a few at a time side by side in forked processes
    (:func:`fpc_verify.parallel.run_jobs`; each is a pure function of its candidate, so the
    boxes equal a serial run's); at most ``workers - 1`` are computed beyond the last used."""

    def __init__(self, trials, frame, workspace, nonsingular, deadline):
        from fpc_verify.parallel import workers_for

        self._args = (frame, workspace, nonsingular, deadline)
        self._trials, self._done = trials, {}
        self._w = workers_for(None)

    def __getitem__(self, k: int):
        if k not in self._done:
            from fpc_verify import cache
            from fpc_verify.parallel import run_jobs
            from fpc_verify.search.repairs_box import grow_decided

            frame, workspace, nonsingular, deadline = self._args
            keys = {}
            for j in range(k, min(k + self._w, len(self._trials))):
                keys[j] = self._key(j)
                hit = cache.read_proposal("grown-box", keys[j])
                box = _cached_box(hit, len(workspace))  # untrusted: re-certified anyway
                if box is not False:
                    self._done[j] = box
            jobs = {
                j: (
                    lambda j=j: grow_decided(
                        self._trials[j], frame, workspace, nonsingular, deadline
                    )
                )
                for j in keys
                if j not in self._done
            }
            grown = run_jobs(jobs, self._w) if jobs else {}
            for j, (box, decided) in grown.items():
                self._done[j] = box
                if decided:  # a box cut short by the deadline is not stored
                    cache.write_proposal("grown-box", keys[j], {"box": box})
        return self._done[k]

    def _key(self, j: int) -> str:
        from fpc_verify import cache

        t = self._trials[j]
        frame, workspace, _, _ = self._args
        parts = (t.gains, t.environment, t.targets, t.q0, t.frame, frame, workspace)
        return cache.proposal_key("grown-box", cache.robot_hash(t.robot), *parts)


def _size_of(g, ch):
    from fpc_verify.search.repairs import _size

    return _size(g, ch)


def _cached_box(hit, n: int):
    """A cached grown box (n pairs of finite floats lo < hi, or None: nothing grew), else
    False: a malformed entry is a miss, recomputed and overwritten, never a crash."""
    if not isinstance(hit, dict) or "box" not in hit:
        return False
    box = hit["box"]
    if box is None:
        return None
    try:
        out = [(float(lo), float(hi)) for lo, hi in box]
    except (TypeError, ValueError):
        return False
    ok = len(out) == n and all(math.isfinite(a) and math.isfinite(b) and a < b for a, b in out)
    return out if ok else False
