"""Gain maps: every point of a grid (or random design) certified with the sound pipeline.

Each point is one scenario (the file plus ``--set`` overrides) certified exactly as
``certify-gains`` does (:func:`fpc_verify.certify.certify`), with the workspace constants of
:func:`fpc_verify.search.workspace_constants` computed once per (robot, workspace) and reused
by every point that does not change them: the constants depend on the robot and the box only,
the conditions (23)-(26), (18)-(22), (25'), (17), (41) are re-evaluated per point. One Dask task
is one point's certificate. Rows are written as they arrive (:mod:`fpc_verify.scale.table`).

Columns: ``point`` (index in the design), one per swept field, ``status`` (``ok``/``error``),
``verdict``, ``proposition_1``, ``section_4``, ``eps_M`` and ``u_M`` (sound lower ends),
``eps_M_sdp``, ``lhs_41``, ``tightest`` (the condition with the smallest relative margin among
those the verdict rests on), ``min_margin`` (that relative margin, (lhs - rhs) / max(|lhs|,
|rhs|): dimensionless, > 0 when it holds), ``margin <id>`` (every condition's margin, lhs - rhs,
its sound lower bound), ``time_s`` (certificate time on the worker), ``error``; with
``falsify=K`` also ``falsified`` and ``violation`` for each point that is not certified.
"""

from __future__ import annotations

import dataclasses
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pandas as pd

from fpc_verify.errors import InputError
from fpc_verify.scale.cluster import RETRIES, dask_client, share
from fpc_verify.scale.grid import Axis, design, overrides, parse_axis
from fpc_verify.scale.table import TableWriter, check_out, read_table

#: Conditions whose margin is structurally zero or absent (kappa of (8) is chosen as the
#: smallest that satisfies it; the saturation-class checks have no margin): not "tightest".
NO_MARGIN = ("(8)", "SAT.F", "SAT.P", "SAT.D")
ROUTES = (("(25)", "(18)"), ("(25')", "(18')"))
BASE_COLUMNS = [
    "point",
    "status",
    "verdict",
    "proposition_1",
    "section_4",
    "tightest",
    "min_margin",
    "eps_M",
    "eps_M_sdp",
    "u_M",
    "lhs_41",
    "time_s",
    "error",
]

# ----------------------------------------------------------------------------- worker side

_IMAGES: dict = {}


def _image(robot, workspace):
    """The workspace image of (robot, box), built once per worker (it costs about a second)."""
    from fpc_verify.paper.env_range import WorkspaceImage

    key = (id(robot), tuple(workspace))
    hit = _IMAGES.get(key)
    if hit is None or hit[0] is not robot:
        if len(_IMAGES) > 16:
            _IMAGES.clear()
        hit = _IMAGES[key] = (robot, WorkspaceImage(robot, workspace))
    return hit[1]


def constants_task(robot, workspace, samples: int, sound: bool) -> dict:
    """The workspace constants (Properties 2-6) of ``robot`` on ``workspace``, as dicts."""
    from fpc_verify.search import workspace_constants

    b = workspace_constants(robot, workspace, samples=samples, sound=sound)
    return {k: (v if isinstance(v, dict) else v.to_dict()) for k, v in b.items()}


def relative(c) -> float | None:
    if c.margin is None or c.lhs is None or c.rhs is None:
        return None
    scale = max(abs(c.lhs), abs(c.rhs))
    return c.margin / scale if scale > 0 else 0.0


def rested_on(cert) -> list:
    """The conditions the verdict rests on: Proposition 1's needs, (41), and the better route."""
    from fpc_verify.certify import PROP1_NEEDS
    from fpc_verify.kernel.status import PROVED

    by = {c.id: c for c in cert.conditions}
    ids = [i for i in (*PROP1_NEEDS, "A1", "A2", "(41)") if i in by and i not in NO_MARGIN]
    routes = [[by[i] for i in r if i in by] for r in ROUTES]
    routes = [r for r in routes if r]
    proved = [r for r in routes if all(c.status == PROVED for c in r)]

    def worst(r):
        vals = [relative(c) for c in r if relative(c) is not None]
        return min(vals) if vals else float("-inf")

    if proved:
        best = proved[0]
    elif routes:
        best = max(routes, key=worst)
    else:
        best = []
    return [by[i] for i in dict.fromkeys(ids)] + best


def row_of(cert) -> dict:
    """The table columns of one certificate (see the module docstring)."""
    q = cert.quantities
    low = lambda k: None if q.get(k) is None else q[k]["lower"]  # noqa: E731
    row: dict[str, Any] = {
        "status": "ok",
        "verdict": cert.verdict,
        "proposition_1": cert.prop1,
        "section_4": cert.sec4,
        "eps_M": low("eps_M"),
        "eps_M_sdp": None if cert.sdp is None else cert.sdp.get("eps_M_sdp"),
        "u_M": low("u_M"),
        "lhs_41": None if q.get("lhs_41") is None else q["lhs_41"]["value"],
        "error": None,
    }
    rel = [(relative(c), c.id) for c in rested_on(cert) if relative(c) is not None]
    tight = min(rel) if rel else (None, None)
    row["tightest"], row["min_margin"] = tight[1], tight[0]
    for c in cert.conditions:
        row[f"margin {c.id}"] = c.margin
    return row


def certify_task(robot, bounds: dict, scenario, samples: int, sound: bool) -> dict:
    """One point's certificate as a row; a point that raises is an ``error`` row."""
    from fpc_verify.certify import certify
    from fpc_verify.paper.env_range import force_law

    t0 = time.perf_counter()
    try:
        sc = dataclasses.replace(scenario, robot=robot)
        image = _image(robot, sc.workspace)
        fr = image.force_range(force_law(sc.environment))
        cert = certify(sc, bounds, image=image, force_range=fr, sound=sound)
        row = row_of(cert)
    except Exception as exc:  # noqa: BLE001 - recorded in the row, never lost
        row = error_row(exc)
    row["time_s"] = time.perf_counter() - t0
    return row


def error_row(exc: BaseException) -> dict:
    msg = str(exc) if str(exc) else exc.__class__.__name__
    if not isinstance(exc, InputError):
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" ({tb[-1].filename.rsplit('/', 1)[-1]}:{tb[-1].lineno})" if tb else ""
        msg = f"{exc.__class__.__name__}: {msg}{where}"
    return {"status": "error", "verdict": "error", "error": msg}


# ----------------------------------------------------------------------------- client side


def _key(point: dict) -> tuple:
    return tuple(
        (k, repr(float(v)) if isinstance(v, int | float) else repr(v)) for k, v in point.items()
    )


def sweep(
    scenario: str | Path,
    grid: list[str] | list[Axis],
    *,
    random: int | None = None,
    seed: int = 0,
    set: list[str] = (),
    samples: int = 20000,
    sound: bool = True,
    out: str | Path | None = None,
    resume: bool = False,
    scheduler: str | None = None,
    workers: int | None = None,
    falsify: int = 0,
    falsify_budget: float = 60.0,
    client=None,
    on_row: Callable[[dict, int, int], None] | None = None,
) -> pd.DataFrame:
    """Certify every point of a grid or random design; return the table (one row per point).

    Parameters
    ----------
    scenario
        The scenario file (TOML).
    grid
        ``FIELD=SPEC`` strings (see :mod:`fpc_verify.scale.grid`) or parsed :class:`Axis`.
    random, seed
        Instead of the full grid, ``random`` points drawn in the axes' ranges with ``seed``.
    set
        ``--set`` overrides applied to every point before the swept fields.
    samples, sound
        As ``certify-gains --samples`` / ``--sampled-only``.
    out
        ``.parquet`` or ``.csv``: rows are written as they arrive; ``resume`` skips the points
        already there with status ``ok`` (error rows are computed again).
    scheduler, workers, client
        ``tcp://HOST:PORT`` of a running Dask scheduler, or the size of the local cluster
        (default: the cores; 0: in this process, without Dask); or an existing
        ``distributed.Client`` (``False``: in this process).
    falsify
        K > 0: K falsification runs (:func:`fpc_verify.scale.falsify`) per point that is not
        certified, with ``falsify_budget`` seconds each.
    on_row
        ``on_row(row, done, total)`` after each row (the CLI's progress bar).
    """
    axes = [a if isinstance(a, Axis) else parse_axis(a) for a in grid]
    points = design(axes, random, seed)
    if samples < 1:
        raise InputError("command line", "--samples", f"must be a positive integer, got {samples}")
    if falsify < 0:
        raise InputError("command line", "--falsify", f"must be >= 0, got {falsify}")
    path = check_out(None if out is None else str(out))
    if resume and path is None:
        raise InputError("command line", "--resume", "needs --out TABLE")
    fields = [a.field for a in axes]
    _validate(str(scenario), list(set), axes)
    old = read_table(path) if resume else []
    if path is not None and not resume:
        from fpc_verify.scale.table import journal_path

        journal_path(path).unlink(missing_ok=True)
    done_keys = {_key({f: r.get(f) for f in fields}): r for r in old if r.get("status") == "ok"}
    writer = TableWriter(path, list(done_keys.values()), ["point", *fields, *BASE_COLUMNS[1:]])
    todo = []
    for i, p in enumerate(points):
        prev = done_keys.get(_key(p))
        if prev is not None:
            if int(prev["point"]) != i:  # the same point under another index: renumber
                writer.rows.pop(int(prev["point"]), None)
                writer.rows[i] = {**prev, "point": i}
            continue
        todo.append((i, p))
    total, count = len(points), len(points) - len(todo)
    complete = False
    try:
        if todo and (client is False or (workers == 0 and scheduler is None)):
            for row in _run_here(
                str(scenario), list(set), todo, samples, sound, falsify, falsify_budget
            ):
                count += 1
                writer.add(row)
                if on_row is not None:
                    on_row(row, count, total)
        elif todo:
            with _maybe_client(client, scheduler, workers) as cl:
                for row in _run(
                    cl, str(scenario), list(set), todo, samples, sound, falsify, falsify_budget
                ):
                    count += 1
                    writer.add(row)
                    if on_row is not None:
                        on_row(row, count, total)
        complete = True
    finally:
        writer.close(complete)
    return writer.frame()


def _validate(path: str, base: list[str], axes: list[Axis]) -> None:
    """Bad input before any work (exit 2): the file and ``--set`` must load, and every swept
    field must be one the scenario format knows (a bad *value* at a point is an error row)."""
    from fpc_verify.model.scenario import load_scenario

    load_scenario(path, base)
    for a in axes:
        try:
            load_scenario(path, overrides(path, {a.field: a.values[0]}, base))
        except InputError as exc:
            if "unknown field" in exc.problem:
                raise InputError("command line", f"--grid {a.field}", exc.problem) from None


class _maybe_client:
    def __init__(self, client, scheduler, workers):
        self.client, self.args, self.cm = client, (scheduler, workers), None

    def __enter__(self):
        if self.client is not None:
            return self.client
        self.cm = dask_client(*self.args)
        return self.cm.__enter__()

    def __exit__(self, *exc):
        if self.cm is not None:
            return self.cm.__exit__(*exc)
        return False


def _run(client, path, base, todo, samples, sound, falsify, budget):
    """Submit the constants once per (robot, workspace) group, then one task per point; yield
    rows as they complete (a falsification follows each point that is not certified)."""
    from distributed import as_completed

    from fpc_verify.model.scenario import load_scenario

    groups: dict[tuple, tuple] = {}
    futures, meta, immediate = [], {}, []
    for i, p in todo:
        head = {"point": i, **p}
        try:
            sc = load_scenario(path, overrides(path, p, base))
        except InputError as exc:
            immediate.append({**head, **error_row(exc), "time_s": 0.0})
            continue
        gk = (sc.robot.source, sc.workspace)
        if gk not in groups:
            robot_f = share(client, sc.robot)
            bounds_f = client.submit(
                constants_task, robot_f, sc.workspace, samples, sound, retries=RETRIES, pure=False
            )
            groups[gk] = (robot_f, bounds_f)
        robot_f, bounds_f = groups[gk]
        slim = dataclasses.replace(sc, robot=None)
        f = client.submit(
            certify_task, robot_f, bounds_f, slim, samples, sound, retries=RETRIES, pure=False
        )
        futures.append(f)
        meta[f.key] = (head, slim, robot_f)
    yield from immediate
    ac = as_completed(futures, with_results=False)
    for f in ac:
        head, slim, robot_f = meta[f.key]
        if f.key.startswith("falsify_task"):
            row = _result(f, head)
            yield row
            continue
        row = {**head, **_result(f, head)}
        if falsify and row.get("status") == "ok" and row["verdict"] != "certified":
            from fpc_verify.scale.falsify import falsify_task

            g = client.submit(
                falsify_task, robot_f, slim, falsify, budget, row, retries=RETRIES, pure=False
            )
            meta[g.key] = (head, slim, robot_f)
            ac.add(g)
            continue
        yield row


def _run_here(path, base, todo, samples, sound, falsify, budget):
    """The same work in this process, without Dask (``workers=0``)."""
    from fpc_verify.model.scenario import load_scenario

    groups: dict[tuple, tuple] = {}
    for i, p in todo:
        head = {"point": i, **p}
        try:
            sc = load_scenario(path, overrides(path, p, base))
        except InputError as exc:
            yield {**head, **error_row(exc), "time_s": 0.0}
            continue
        gk = (sc.robot.source, sc.workspace)
        if gk not in groups:
            groups[gk] = (sc.robot, constants_task(sc.robot, sc.workspace, samples, sound))
        robot, bounds = groups[gk]
        slim = dataclasses.replace(sc, robot=None)
        row = {**head, **certify_task(robot, bounds, slim, samples, sound)}
        if falsify and row.get("status") == "ok" and row["verdict"] != "certified":
            from fpc_verify.scale.falsify import falsify_task

            row = falsify_task(robot, slim, falsify, budget, row)
        yield row


def _result(f, head) -> dict:
    try:
        return f.result()
    except Exception as exc:  # noqa: BLE001 - a chunk lost after its retries: an error row
        return {**head, **error_row(exc), "time_s": None}
