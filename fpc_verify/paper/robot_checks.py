"""Robot-specific checks of the identities and definiteness facts the proof needs.

For one robot file (and, optionally, a workspace box of a scenario):

* ``H.symmetric``: H = H^T, exactly;
* ``H.pd``: H(q) positive definite on the workspace, proved by ball arithmetic: every leading
  principal minor of H has a positive lower bound on every box of an adaptive subdivision
  (Sylvester, box by box). Without a workspace, the box [-pi, pi]^n covers every configuration when
  H depends on q only through sin/cos; otherwise the verdict is at most ``not refuted``;
* ``Hdot=C+C^T``: with the Christoffel C of :mod:`fpc_verify.model.symbolic`, exactly (Appendix
A's premise);
* ``C.given`` (when the file copies a C): equal to the Christoffel C? Same dynamics C qdot? Does it
  satisfy Hdot = C + C^T? A mismatch is ``refuted`` with a point;
* ``detJ.nonzero``: det J(q) != 0 on the workspace (every box's enclosure excludes 0), refuted by
  two points of opposite sign (a zero lies between them) -- the task-space model (3) needs it;
* ``P7.task``: Hdot_x = C_x + C_x^T (Property 7) for the task-space model of
  :class:`fpc_verify.model.symbolic.TaskModel`, as the polynomial identity of numerators
  ``d/dt(N_H) det - 2 N_H d/dt(det) = N_C + N_C^T`` (H_x = N_H/det^2, C_x = N_C/det^3), which is
  Property 7 wherever det J != 0; and ``P7.task.quadratic``: v^T(Hdot_x - 2C_x)v = 0 for all v;
* ``Cx.symmetric``: C_x(q, v) w = C_x(q, w) v (with qdot = J^-1 v), which makes Property 5 and its
  matrix-norm form 5' the same constant (lemma L.5 of the proofs).

Identities are checked with the file's parameters kept symbolic (true for every parameter value)
and, if that fails, with the file's exact values.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import flint
import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.kernel.identities import (
    ArbUndefined,
    TrigRing,
    arb_compile,
    arb_precision,
    check_identity,
    fmt_ball,
    to_arb,
)
from fpc_verify.kernel.status import ERROR, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.model.robot import Robot
from fpc_verify.model.symbolic import JointModel, TaskModel, time_derivative
from fpc_verify.paper.joint_lyapunov import joint_vdot_identity, wall_vdot_identity


@dataclass(frozen=True)
class RobotCheck:
    """One robot-specific verdict, as data."""

    id: str
    robot: str
    statement: str
    status: str
    evidence: str
    required: bool
    condition: str = ""
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {
            "id": self.id,
            "robot": self.robot,
            "statement": self.statement,
            "status": self.status,
            "evidence": self.evidence,
            "required": self.required,
            "condition": self.condition,
        }


def _identity_both(symbolic: sp.Basic, values: dict, name: str, extra=()) -> tuple[str, str]:
    """Check with symbolic parameters; on failure, with the file's values. (status, evidence)."""
    r = check_identity(symbolic, name=name, extra=extra)
    notes = "".join(f"; {n}" for n in r.notes)
    if r.status == PROVED:
        return PROVED, f"{r.evidence}, for every value of the parameters{notes}"
    sub = (
        symbolic.xreplace(values)
        if not isinstance(symbolic, sp.MatrixBase)
        else symbolic.applyfunc(lambda e: e.xreplace(values))
    )
    r2 = check_identity(sub, name=name, extra=extra)
    notes = "".join(f"; {n}" for n in r2.notes)
    if r2.status == PROVED:
        return PROVED, f"{r2.evidence}, for the file's parameter values (not for all values){notes}"
    return r2.status, f"{r2.evidence} (file's parameter values){notes}"


def _guarded(fn, *args) -> tuple[str, str]:
    """Run an enclosure check; an expression it cannot enclose leaves the verdict open."""
    try:
        return fn(*args)
    except (ArbUndefined, ZeroDivisionError, ValueError, TypeError) as exc:
        return NOT_REFUTED, f"not decided: {type(exc).__name__}: {exc}"


# -- ball arithmetic over boxes -------------------------------------------------------------------


def _ball(lo, hi) -> flint.arb:
    return to_arb(lo).union(to_arb(hi)) if not isinstance(lo, flint.arb) else lo.union(hi)


def _full_box(n: int):
    pi = flint.arb.pi()
    return [(-pi, pi)] * n


def _periodic(exprs: Sequence[sp.Expr], q: Sequence[sp.Symbol]) -> bool:
    """True when q enters only through sin/cos (of integer combinations): 2 pi periodic."""
    ring = TrigRing(list(exprs))
    return not any(s in ring._plain for s in q)


def _mid(lo, hi):
    return (to_arb(lo) + to_arb(hi)) / 2 if not isinstance(lo, flint.arb) else (lo + hi) / 2


def prove_positive(exprs: Sequence[sp.Expr], q: Sequence[sp.Symbol], box, budget: int = 6000):
    """Every expression > 0 on the box? ``(status, evidence, lowest lower bound)``, by bisection."""
    fs = [arb_compile(e, list(q)) for e in exprs]
    todo, done, low = deque([list(box)]), 0, None  # breadth first: a bad region shows up early
    with arb_precision(96):
        while todo:
            b = todo.popleft()
            balls = [_ball(lo, hi) for lo, hi in b]
            try:
                vals = [f(*balls) for f in fs]
            except ArbUndefined:
                vals = [flint.arb(0, 1e300)]
            if all(v > 0 for v in vals):
                done += 1
                lb = min(v.lower() for v in vals)
                low = lb if low is None else low.min(lb)
                continue
            pt = [_mid(lo, hi) for lo, hi in b]
            for k, f in enumerate(fs):
                v = f(*pt)
                if v < 0:
                    where = ", ".join(
                        f"{s} = {p.mid().str(8, radius=False)}" for s, p in zip(q, pt, strict=True)
                    )
                    return REFUTED, f"leading minor {k + 1} = {fmt_ball(v, 6)} < 0 at {where}", None
            if done + len(todo) > budget:
                return (
                    NOT_REFUTED,
                    f"not all of {budget} boxes could be decided (no negative point found)",
                    None,
                )
            w = [(hi - lo) if not isinstance(lo, flint.arb) else (hi - lo).mid() for lo, hi in b]
            i = max(range(len(b)), key=lambda k: float(w[k]))
            lo, hi = b[i]
            m = _mid(lo, hi)
            todo += [b[:i] + [(lo, m)] + b[i + 1 :], b[:i] + [(m, hi)] + b[i + 1 :]]
    return PROVED, f"{done} boxes", low


def prove_nonzero(expr: sp.Expr, q: Sequence[sp.Symbol], box, budget: int = 6000):
    """expr != 0 on the box (proved), or two points of opposite sign (refuted: a zero between)."""
    f = arb_compile(expr, list(q))
    todo, done, seen = deque([list(box)]), 0, {}
    with arb_precision(96):
        while todo:
            b = todo.popleft()
            v = f(*[_ball(lo, hi) for lo, hi in b])
            pt = [_mid(lo, hi) for lo, hi in b]
            pv = f(*pt)
            for sign, ok in ((1, pv > 0), (-1, pv < 0)):
                if ok:
                    seen.setdefault(sign, pt)
            if 1 in seen and -1 in seen:
                fmt = lambda p: "(" + ", ".join(x.mid().str(6, radius=False) for x in p) + ")"  # noqa: E731
                return (
                    REFUTED,
                    (
                        f"det J changes sign: > 0 at q = {fmt(seen[1])}, < 0 at q = "
                        f"{fmt(seen[-1])} "
                        "(rad); it vanishes on the segment between them, inside the box"
                    ),
                    None,
                )
            if v > 0 or v < 0:
                done += 1
                continue
            if done + len(todo) > budget:
                return NOT_REFUTED, f"not decided within {budget} boxes", None
            w = [(hi - lo) if not isinstance(lo, flint.arb) else (hi - lo).mid() for lo, hi in b]
            i = max(range(len(b)), key=lambda k: float(w[k]))
            lo, hi = b[i]
            m = _mid(lo, hi)
            todo += [b[:i] + [(lo, m)] + b[i + 1 :], b[:i] + [(m, hi)] + b[i + 1 :]]
    sign = "positive" if 1 in seen else "negative"
    return PROVED, f"det J is {sign} on all {done} boxes of a subdivision", None


def _box_text(workspace) -> str:
    if workspace is None:
        return "all configurations"
    return (
        "workspace "
        + ", ".join(
            f"[{lo * 180 / 3.141592653589793:.4g}, {hi * 180 / 3.141592653589793:.4g}]"
            for lo, hi in workspace
        )
        + " deg"
    )


# -- the checks -----------------------------------------------------------------------------------


def check_robot(
    robot: Robot,
    workspace: Sequence[tuple[float, float]] | None = None,
    workspace_only: bool = False,
) -> list[RobotCheck]:
    """All robot-specific checks of one robot, on a workspace box (radians) or globally.

    ``workspace_only``: just the checks whose answer depends on the box (H.pd, detJ.nonzero);
    the identities are the same as in the robot's global run (``check-proofs`` reuses those)."""
    out: list[RobotCheck] = []
    name = robot.source
    vals = robot.values
    where = _box_text(workspace)

    def add(cid, statement, t0, status, evidence, required=True, condition=""):
        out.append(
            RobotCheck(
                cid,
                name,
                statement,
                status,
                evidence,
                required,
                condition,
                time.perf_counter() - t0,
            )
        )

    jm = JointModel(robot)
    qd = list(robot.qd)

    t0 = time.perf_counter()
    if not workspace_only:
        st, ev = _identity_both(robot.H - robot.H.T, vals, "H - H^T")
        add("H.symmetric", "H(q) = H(q)^T", t0, st, ev)

    t0 = time.perf_counter()
    add("H.pd", f"H(q) positive definite on {where}", t0, *_guarded(_check_pd, robot, workspace))
    if workspace_only:
        return out + _workspace_task_checks(robot, jm, where, workspace)

    t0 = time.perf_counter()
    Hd = jm.Hdot
    st, ev = _identity_both(Hd - jm.C - jm.C.T, vals, "Hdot - C - C^T", extra=qd)
    add("Hdot=C+C^T", "Hdot = C + C^T for the Christoffel C (Appendix A's premise)", t0, st, ev)

    t0 = time.perf_counter()
    st, ev = _guarded(joint_vdot_identity, robot)
    add(
        "P1p.joint",
        "Proposition 1': dV'/dt = -qdot^T F qdot - s_D^T B^-1 A theta in joint space (no J^-1)",
        t0,
        st,
        ev,
    )

    if len(robot.x) in (2, 3):
        t0 = time.perf_counter()
        st, ev = _guarded(wall_vdot_identity, robot)
        add(
            "P1w.joint",
            "Proposition 1'': dV_c/dt = -qdot^T F qdot - s_D^T B^-1 A theta in joint space at a "
            "symbolic wall orientation (no J^-1)",
            t0,
            st,
            ev,
        )

    if robot.C_given is not None:
        Cg = robot.C_given
        t0 = time.perf_counter()
        st, ev = _identity_both(Cg - jm.C, vals, "C_given - C_Christoffel", extra=qd)
        add("C.given", "the file's C equals the Christoffel C", t0, st, ev, required=False)
        t0 = time.perf_counter()
        st, ev = _identity_both((Cg - jm.C) * sp.Matrix(qd), vals, "(C_given - C) qdot", extra=qd)
        add(
            "C.given.dynamics",
            "the file's C gives the same C(q, qdot) qdot",
            t0,
            st,
            ev,
            required=False,
        )
        t0 = time.perf_counter()
        st, ev = _identity_both(Hd - Cg - Cg.T, vals, "Hdot - C_given - C_given^T", extra=qd)
        add("C.given.P7", "Hdot = C + C^T with the file's C", t0, st, ev, required=False)

    if robot.m != robot.n:
        t0 = time.perf_counter()
        add(
            "P7.task",
            "task-space Property 7",
            t0,
            NOT_REFUTED,
            f"not checked: the task-space model (3) needs m = n (m = {robot.m}, n = {robot.n})",
        )
        return out
    try:
        tm = TaskModel(jm)
    except InputError as exc:
        t0 = time.perf_counter()
        add("P7.task", "task-space Property 7", t0, NOT_REFUTED, f"not checked: {exc.problem}")
        return out

    t0 = time.perf_counter()
    add(
        "detJ.nonzero",
        f"det J(q) != 0 on {where} (the task-space model (3) exists)",
        t0,
        *_guarded(_check_det, robot, tm, workspace),
    )

    t0 = time.perf_counter()
    try:
        out.extend(_task_checks(robot, tm, name))
    except ValueError as exc:  # outside the checker's scope: the check failed, it did not pass
        add(
            "Property7.task", "Property 7 in task space (Hdot_x = C_x + C_x^T)", t0, ERROR, str(exc)
        )
    return out


def _workspace_task_checks(robot: Robot, jm, where: str, workspace) -> list[RobotCheck]:
    """detJ.nonzero as :func:`check_robot` adds it (nothing where it adds no such check)."""
    if robot.m != robot.n:
        return []
    try:
        tm = TaskModel(jm)
    except InputError:
        return []
    t0 = time.perf_counter()
    st, ev = _guarded(_check_det, robot, tm, workspace)
    statement = f"det J(q) != 0 on {where} (the task-space model (3) exists)"
    secs = time.perf_counter() - t0
    return [RobotCheck("detJ.nonzero", robot.source, statement, st, ev, True, "", secs)]


def _check_pd(robot: Robot, workspace):
    H = robot.substituted().H
    n = robot.n
    minors = [sp.expand(H[:k, :k].det(method="berkowitz")) for k in range(1, n + 1)]
    q = list(robot.q)
    if workspace is None:
        if not _periodic(minors, q):
            return (
                NOT_REFUTED,
                "no workspace given and H is not 2 pi periodic in q: no global argument",
            )
        box, scope = (
            _full_box(n),
            "[-pi, pi]^n (H depends on q only through sin/cos: every configuration)",
        )
    else:
        box, scope = [(lo, hi) for lo, hi in workspace], "the workspace box"
    status, ev, low = prove_positive(minors, q, box)
    if status == PROVED:
        ev = (
            f"all {n} leading principal minors of H have positive lower bounds on {ev} covering "
            f"{scope} "
            f"(smallest lower bound {fmt_ball(low, 5)}); Sylvester's criterion on each box"
        )
    return status, ev


def _check_det(robot: Robot, tm: TaskModel, workspace):
    det = tm.detJ.xreplace(robot.values)
    q = list(robot.q)
    if workspace is None:
        if not _periodic([det], q):
            return NOT_REFUTED, "no workspace given and det J is not periodic in q"
        box = _full_box(robot.n)
    else:
        box = [(lo, hi) for lo, hi in workspace]
    st, ev, _ = prove_nonzero(det, q, box)
    return st, ev


def _property7_task(
    name: str, cond: str, secs: float, status: str, evidence: str, quad_status: str, quad_ev: str
) -> list[RobotCheck]:
    """The two task-space Property 7 results: Hdot_x = C_x + C_x^T, and its quadratic form (61)."""
    return [
        RobotCheck(
            "P7.task",
            name,
            "Hdot_x = C_x + C_x^T (Property 7, task space)",
            status,
            evidence,
            True,
            cond,
            secs,
        ),
        RobotCheck(
            "P7.task.quadratic",
            name,
            "v^T (Hdot_x - 2 C_x) v = 0 for every v",
            quad_status,
            quad_ev,
            True,
            cond,
            0.0,
        ),
    ]


def _task_checks(robot: Robot, tm: TaskModel, name: str) -> list[RobotCheck]:
    """Property 7 in task space and the symmetry of C_x, as numerator identities (exact)."""
    out = []
    cond = "det J(q) != 0 (identities of numerators; the quotients exist where det J != 0)"
    q, qd = list(robot.q), list(robot.qd)
    rates = dict(zip(q, qd, strict=True))
    m = robot.m
    v = [sp.Symbol(f"v{i + 1}", real=True) for i in range(m)]
    w = [sp.Symbol(f"w{i + 1}", real=True) for i in range(m)]

    for values, label in (
        (None, "for every value of the parameters"),
        (robot.values, "for the file's values"),
    ):
        t0 = time.perf_counter()
        sub = (lambda e: e) if values is None else (lambda e, vals=values: e.xreplace(vals))
        det, Hn, Cn = sub(tm.detJ), tm.H_x_num.applyfunc(sub), tm.C_x_num.applyfunc(sub)
        ring = TrigRing([det, *Hn, *Cn], extra=[*qd, *v])
        D = ring.frac(det).num
        Dd = ring.time_derivative(D, rates)
        Hp = [[ring.frac(Hn[i, j]) for j in range(m)] for i in range(m)]
        Cp = [[ring.frac(Cn[i, j]) for j in range(m)] for i in range(m)]
        if any(not x.den.is_constant() for row in Hp + Cp for x in row):
            raise ValueError(
                "H_x or C_x numerators are not polynomials in sin/cos of q (a robot rational "
                "in q): the exact task-space check does not apply"
            )
        poly = lambda f: f.num * (1 / f.den.leading_coefficient())  # noqa: E731
        R = [
            [
                ring.time_derivative(poly(Hp[i][j]), rates) * D - 2 * poly(Hp[i][j]) * Dd
                for j in range(m)
            ]
            for i in range(m)
        ]
        bad = [
            (i, j)
            for i in range(m)
            for j in range(m)
            if not ring.reduce(R[i][j] - poly(Cp[i][j]) - poly(Cp[j][i])).is_zero()
        ]
        vv = [ring.gen(ring._plain[s]) for s in v]
        quad = sum(
            (vv[i] * (R[i][j] - 2 * poly(Cp[i][j])) * vv[j] for i in range(m) for j in range(m)),
            ring.ctx.constant(0),
        )
        quad_ok = ring.reduce(quad).is_zero()
        if not bad and quad_ok:
            secs = time.perf_counter() - t0
            out += _property7_task(
                name,
                cond,
                secs,
                PROVED,
                f"numerator identity reduced to 0 exactly, {label} ({ring.ctx.nvars()} variables)",
                PROVED,
                f"reduced to 0 exactly, {label}",
            )
            break
        if values is not None:
            expr = sp.Matrix(
                m,
                m,
                lambda i, j, Hn=Hn, Cn=Cn, det=det: (
                    time_derivative(sp.Matrix([Hn[i, j]]), q, qd)[0] * det
                    - 2 * Hn[i, j] * time_derivative(sp.Matrix([det]), q, qd)[0]
                    - Cn[i, j]
                    - Cn[j, i]
                ),
            )
            r = check_identity(expr, name="numerator of Hdot_x - C_x - C_x^T", extra=qd)
            secs = time.perf_counter() - t0
            out += _property7_task(
                name,
                cond,
                secs,
                r.status,
                r.evidence,
                PROVED if quad_ok else r.status,
                "reduced to 0 exactly" if quad_ok else r.evidence,
            )
    out.append(_cx_symmetric(robot, tm, name, v, w, cond))
    return out


def _cx_symmetric(robot: Robot, tm: TaskModel, name: str, v, w, cond) -> RobotCheck:
    t0 = time.perf_counter()
    qd = list(robot.qd)
    adj = tm.adjJ
    Cn = tm.C_x_num  # over det^3, linear in qdot; qdot = J^-1 v = adj v / det
    Cv = Cn.xreplace(dict(zip(qd, adj * sp.Matrix(v), strict=True))) * sp.Matrix(w)
    Cw = Cn.xreplace(dict(zip(qd, adj * sp.Matrix(w), strict=True))) * sp.Matrix(v)
    st, ev = _identity_both(
        Cv - Cw, robot.values, "numerator of C_x(q, v) w - C_x(q, w) v", extra=[*v, *w]
    )
    return RobotCheck(
        "Cx.symmetric",
        name,
        "C_x(q, v) w = C_x(q, w) v (Property 5 = Property 5', lemma L.5)",
        st,
        ev,
        False,
        cond,
        time.perf_counter() - t0,
    )


__all__ = ["RobotCheck", "check_robot", "prove_nonzero", "prove_positive"]
