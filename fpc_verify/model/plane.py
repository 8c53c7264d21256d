"""The parts of the scenario loader only a plane environment needs (and the wall frame).

A plane contact: ``n . (x - point) < 0`` with ``n`` the outward unit normal; the environment
pushes back with ``stiffness * depth`` (+ damping) along n. The wall frame (Proposition 1''):
(7) in z = R x, R with rows (t, n) of the plane, gains given per wall-frame axis, possibly by
name (``K_P = { t = 80, n = 8 }``). Imported by :mod:`fpc_verify.model.scenario` only for such
scenarios, so the loader a recheck of a spring certificate runs stays small.
"""

from __future__ import annotations

import math

from fpc_verify.model.scenario import (
    GAIN_KEYS,
    Environment,
    Scenario,
    _diag,
    _environment,
    _gains,
)
from fpc_verify.model.tomlio import Table

#: names of the wall-frame axes, in the order of the gain vectors: tangential, then normal
WALL_AXES = ("t", "n")


def wall_rotation(sc: Scenario) -> tuple[tuple[float, ...], ...]:
    """R of the wall frame (rows t, n; z = R x), or the identity for the world frame."""
    if sc.frame != "wall":
        return tuple(tuple(float(i == j) for j in range(sc.m)) for i in range(sc.m))
    n1, n2 = sc.environment.normal
    return ((-n2, n1), (n1, n2))


def stiffness_matrix(env: Environment) -> list[list[float]]:
    """K_e in (4): diag(K_e) for a spring, stiffness * n n^T for a plane (rank one)."""
    if env.kind == "spring":
        return [
            [k if i == j else 0.0 for j, _ in enumerate(env.K_e)] for i, k in enumerate(env.K_e)
        ]
    n, k = env.normal, env.stiffness
    return [[k * a * b for b in n] for a in n]


def plane_environment(tab: Table, m: int) -> Environment:
    """``[environment]`` with ``type = "plane"``: the normal is normalised (not zero)."""
    tab.unknown_keys(
        {"type", "point", "normal", "stiffness", "damping", "force_bound", "printed_K_e"}
    )
    point = tuple(tab.numbers("point", m))
    normal = tab.numbers("normal", m)
    norm = math.sqrt(sum(v * v for v in normal))
    if norm == 0:
        raise tab.error("normal", "zero vector")
    return Environment(
        "plane",
        point=point,
        normal=tuple(v / norm for v in normal),
        stiffness=tab.number("stiffness", positive=True),
        damping=tab.number("damping", 0.0, nonneg=True),
        force_bound=_diag(tab, "force_bound", m, default=()) or None,
        printed_K_e=_diag(tab, "printed_K_e", m, positive=False, default=()) or None,
    )


def wall_gains_and_environment(top: Table, ctl: Table, m: int):
    """The gains (by axis name or as (t, n) lists) and the environment of a wall-frame
    scenario, which must be a plane contact of a planar task (m = 2)."""
    gtab = top.table("gains")
    for key in GAIN_KEYS:  # K_P = { t = 80, n = 8 } -> the (t, n) list the loader reads
        val = gtab.get(key, None)
        if not isinstance(val, dict):
            continue
        sub = gtab.table(key)
        sub.unknown_keys(set(WALL_AXES))
        for ax in WALL_AXES:
            if not sub.has(ax):
                raise sub.error(ax, "missing (a wall-frame gain names both axes t and n)")
        gtab.data[key] = [val[ax] for ax in WALL_AXES]
    gains = _gains(gtab, m)
    env = _environment(top.table("environment"), m)
    if env.kind != "plane":
        raise ctl.error("frame", f'"wall" needs a plane environment, not a {env.kind}')
    if m != 2:
        raise ctl.error("frame", f'"wall" is built for planar tasks (m = 2), not m = {m}')
    return gains, env
