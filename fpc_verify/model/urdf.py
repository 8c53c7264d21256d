"""Model of a robot given by a chain of a URDF file, read with ``yourdfpy`` (meshes not loaded).

The ``[urdf]`` table of a robot file names the URDF ``file`` (relative to the TOML), the chain's
``base_link`` and ``tip_link``, joints held ``locked`` at a value, the ``task`` coordinates (as in
the DH form), a ``tool`` frame in the tip link's frame, the ``gravity`` vector in the base link's
frame, and optionally ``friction`` / ``torque_limits`` that replace the URDF's ``<dynamics
damping>`` / ``<limit effort>``.

Revolute and continuous joints are revolute, prismatic joints prismatic; fixed and locked joints
fold their child links into the parent's frame; a ``floating`` or ``planar`` joint is refused.
Every movable joint below the base that is not on the chain must be locked. A link without
``<inertial>``, or with mass 0 and a zero tensor, is massless; any other mass <= 0 is refused.
Numbers are exact rationals of the decimals written: yourdfpy returns floats, and a decimal
with at most 15 significant digits is recovered exactly from its float; the ``rpy`` angles of an
``<origin>`` are recovered as the shortest decimals whose rotation matrix reproduces yourdfpy's
bit for bit. Such a constant angle (and a locked joint's value) that is not a rational multiple
of pi stays exact inside the model's sin/cos arguments as a parameter ``angle_c<k>`` (unit rad,
value the decimal written), see :func:`fpc_verify.model.chain.chain_model`.
"""

from __future__ import annotations

import itertools
import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.model.chain import (
    Body,
    ChainJoint,
    chain_model,
    check_inertia,
    hom,
    motion,
    rpy_matrix,
)
from fpc_verify.model.tomlio import Table
from fpc_verify.model.units import unit_factor

MOVABLE = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
KEYS = {"file", "base_link", "tip_link", "locked", "task", "tool", "gravity", "friction",
        "torque_limits"}  # fmt: skip


@dataclass
class Chain:
    """The chain base_link -> tip_link: joint names/types, transforms, bodies, URDF limits."""

    source: str
    names: list[str] = field(default_factory=list)
    types: list[str] = field(default_factory=list)
    joints: list[ChainJoint] = field(default_factory=list)
    bodies: list[Body] = field(default_factory=list)
    effort: list[sp.Expr | None] = field(default_factory=list)
    damping: list[sp.Expr] = field(default_factory=list)
    tip: sp.Matrix | None = None


def exact(value: float) -> sp.Rational:
    """The decimal a float was read from (its shortest round-trip repr), as an exact rational."""
    return sp.Rational(repr(float(value)))


def _rpy(M: np.ndarray, where: str, source: str) -> list[sp.Rational]:
    """The written rpy of a yourdfpy origin matrix: shortest decimals that reproduce it exactly."""
    from yourdfpy.urdf import tra  # yourdfpy's own composition, so the match is bit for bit

    if np.array_equal(M[:3, :3], np.eye(3)):
        return [sp.Integer(0)] * 3
    est = np.array(tra.euler_from_matrix(M, "sxyz"))

    def same(c):
        return np.array_equal(tra.compose_matrix(translate=M[:3, 3], angles=np.array(c)), M)

    # the written angles may be another solution than euler_from_matrix's (yaw -pi for +pi, or
    # roll + pi, pi - pitch, yaw + pi): try those and their 2 pi shifts, shortest decimals first
    r, p, y = est
    bases = [est, np.array([r + np.pi, np.pi - p, y + np.pi])]
    shifts = (0.0, -2 * np.pi, 2 * np.pi)
    triples = [b + np.array(s) for b in bases for s in itertools.product(shifts, repeat=3)]
    for digits in range(1, 18):
        for t in triples:
            cand = [float(f"{a:.{digits}g}") for a in t]
            if same(cand):
                return [exact(c) for c in cand]
    steps = [[a, np.nextafter(a, np.inf), np.nextafter(a, -np.inf)] for a in est]
    for cand in itertools.product(*steps):
        if same(cand):
            return [exact(c) for c in cand]
    raise InputError(source, f"{where}/origin", "cannot recover the rpy angles exactly")


def _origin(M, where: str, source: str) -> sp.Matrix:
    if M is None:
        return sp.eye(4)
    M = np.asarray(M, dtype=float)
    p = sp.Matrix([exact(v) for v in M[:3, 3]])
    return hom(rpy_matrix(*_rpy(M, where, source)), p)


def _axis(a, where: str, source: str) -> sp.Matrix:
    v = sp.Matrix([exact(x) for x in np.asarray(a, dtype=float)])
    norm2 = (v.T * v)[0, 0]
    if norm2 == 0:
        raise InputError(source, f"{where}/axis", "zero axis")
    return v if norm2 == 1 else v / sp.sqrt(norm2)


def _load(path: Path, source: str):
    import yourdfpy

    if not path.is_file():
        raise InputError(source, "urdf.file", f"no such file: {path}")
    log = logging.getLogger("yourdfpy")
    seen: list[str] = []
    catch = logging.Handler(logging.ERROR)
    catch.emit = lambda record: seen.append(record.getMessage())
    # yourdfpy logs a parse error and then parses in "recover" mode: that is an error here, and
    # its log lines must not reach stderr (one line per error)
    propagate, log.propagate = log.propagate, False
    log.addHandler(catch)
    try:
        urdf = yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
        )
    except Exception as exc:  # yourdfpy raises whatever its parser hits on malformed XML
        problem = f"cannot read URDF: {exc.__class__.__name__}"
        raise InputError(str(path), "robot", problem) from None
    finally:
        log.removeHandler(catch)
        log.propagate = propagate
    if seen:
        raise InputError(str(path), "robot", f"cannot read URDF: {seen[0].splitlines()[0]}")
    return urdf


def _locked(tab: Table) -> dict[str, sp.Expr]:
    lk = tab.table("locked", default={})
    out = {}
    for name, v in lk.data.items():
        if isinstance(v, dict):
            t = Table(v, tab.source, lk.key(name))
            t.unknown_keys({"value", "unit"})
            out[name] = exact(t.number("value")) * unit_factor(t.get("unit"), tab.source,
                                                               t.key("unit"))  # fmt: skip
        else:
            out[name] = exact(lk.number(name))
    return out


def urdf_joints(top: Table, folder: Path) -> tuple[Table, Chain]:
    """The robot file's ``[urdf]`` table and the chain base_link -> tip_link of the URDF it
    names (module docstring); the URDF form has no ``[joints]``."""
    if top.has("joints"):
        raise top.error("joints", "not used in the URDF form: joints come from the URDF chain")
    tab = top.table("urdf")
    tab.unknown_keys(KEYS)
    path = folder / tab.string("file")
    src = str(path)
    urdf = _load(path, tab.source)
    links = {lk.name: lk for lk in urdf.robot.links}
    parent_joint, children = {}, {}
    for j in urdf.robot.joints:
        where = f"joint[name={j.name}]"
        for role in ("parent", "child"):
            if getattr(j, role) not in links:
                raise InputError(src, f"{where}/{role}", f"missing link {getattr(j, role)!r}")
        if j.child in parent_joint:
            raise InputError(src, where, f"link {j.child!r} has two parents (a loop)")
        parent_joint[j.child] = j
        children.setdefault(j.parent, []).append(j)
    base, tip = tab.string("base_link"), tab.string("tip_link")
    for key, name in (("base_link", base), ("tip_link", tip)):
        if name not in links:
            raise tab.error(key, f"no link {name!r} in {src}")
    path_joints, link, seen = [], tip, set()
    while link != base:
        if link in seen or link not in parent_joint:
            raise tab.error("tip_link", f"{tip!r} is not below base_link {base!r}")
        seen.add(link)
        path_joints.append(parent_joint[link])
        link = parent_joint[link].parent
    on_path = {j.name for j in path_joints}
    locked = _locked(tab)
    for name in locked:
        if name not in {j.name for j in urdf.robot.joints}:
            raise InputError(tab.source, f"{tab.key('locked')}.{name}", "no such joint")

    chain = Chain(src)
    # depth-first from the base: each link's (frame index, transform from that frame); -1 = world
    stack, visited = [(base, -1, sp.eye(4))], set()
    while stack:
        link, k, X = stack.pop()
        if link in visited:
            raise InputError(src, f"link[name={link}]", "reached twice (a loop)")
        visited.add(link)
        if link != base:
            _body(chain, links[link], k, X, src)
        if link == tip:
            chain.tip = (k, X)
        for j in children.get(link, []):
            where = f"joint[name={j.name}]"
            origin = X * _origin(j.origin, where, src)
            kind = j.type
            if kind in ("floating", "planar"):
                raise InputError(
                    src, where, f"{kind} joint not supported (a chain of 1-DOF joints)"
                )
            if kind != "fixed" and kind not in MOVABLE:
                raise InputError(src, where, f"unknown joint type {kind!r}")
            if kind == "fixed":
                stack.append((j.child, k, origin))
                continue
            axis = _axis(j.axis, where, src)
            cj = ChainJoint(MOVABLE[kind], origin, axis, sp.eye(4))
            if j.name in locked:
                stack.append((j.child, k, origin * motion(cj, locked[j.name])))
            elif j.name in on_path:
                _add_joint(chain, j, cj, where, src)
                stack.append((j.child, len(chain.joints) - 1, sp.eye(4)))
            else:
                raise tab.error(
                    "locked",
                    f"{kind} joint {j.name!r} is not on the chain {base} -> {tip}: lock it, "
                    f"e.g. locked = {{ {j.name} = 0 }}",
                )
    if not chain.joints:
        raise tab.error("tip_link", "no movable joint between base_link and tip_link")
    return tab, chain


def _add_joint(chain: Chain, j, cj: ChainJoint, where: str, src: str) -> None:
    from fpc_verify.model.robot import RESERVED

    if not j.name.isidentifier() or j.name in RESERVED or j.name.endswith("_dot"):
        raise InputError(src, where, f"joint name {j.name!r} is not usable as a symbol name")
    # the depth-first walk meets chain joints in chain order, parents before children
    chain.names.append(j.name)
    chain.types.append(cj.kind)
    chain.joints.append(cj)
    effort = None if j.limit is None or j.limit.effort is None else exact(j.limit.effort)
    chain.effort.append(effort)
    damp = 0.0 if j.dynamics is None or j.dynamics.damping is None else j.dynamics.damping
    try:
        damp = float(damp)  # yourdfpy keeps this attribute as the text written
    except ValueError:
        raise InputError(src, f"{where}/dynamics", f"damping is not a number: {damp!r}") from None
    if not np.isfinite(damp) or damp < 0:
        raise InputError(src, f"{where}/dynamics", f"negative damping {damp:g}")
    chain.damping.append(exact(damp))


def _body(chain: Chain, link, k: int, X: sp.Matrix, src: str) -> None:
    inertial = link.inertial
    if inertial is None or k < 0:
        return  # no <inertial>: massless; fixed to the world: no dynamics
    where = f"link[name={link.name}]/inertial"
    mass = exact(0 if inertial.mass is None else inertial.mass)
    inertia = sp.Matrix(3, 3, [exact(v) for v in np.asarray(inertial.inertia).ravel()])
    if mass == 0 and inertia == sp.zeros(3, 3):
        return  # an explicitly massless link (common for tool and sensor frames)
    if mass <= 0:
        raise InputError(
            src,
            f"{where}/mass",
            f"mass must be positive, got {float(mass):g} (a massless link needs a zero tensor)",
        )
    check_inertia(mass, inertia, {}, src, f"{where}/mass", f"{where}/inertia")
    X_b = X * _origin(inertial.origin, where, src)
    chain.bodies.append(Body(k, X_b, mass, sp.zeros(3, 1), inertia))


def urdf_model(tab: Table, chain: Chain, q, symbols, values):
    """x, H, g, F, T, task names, the tip rotation and the constant-angle parameters of a URDF
    chain (module docstring)."""
    from fpc_verify.model.dh import read_frame, read_gravity, read_task
    from fpc_verify.model.robot import _friction, _limits

    n = len(q)
    g0 = read_gravity(tab, symbols)
    task = read_task(tab)
    if chain.tip is None:
        raise tab.error("tip_link", "not reached from base_link")
    k, X_tip = chain.tip
    if k != n - 1:
        raise tab.error("tip_link", "the last chain joint must be above the tip link")
    tool = X_tip
    if tab.has("tool"):
        tt = tab.table("tool")
        tt.unknown_keys({"rotation", "translation", "unit"})
        length = unit_factor(tt.get("unit"), tab.source, tt.key("unit"))
        tool = X_tip * read_frame(tt, "rotation", "translation", symbols, length, values)
    x, H, g, R_tip, phases = chain_model(
        chain.joints, q, chain.bodies, g0, task, None, tool, taken=set(symbols)
    )
    if tab.has("friction"):
        F = _friction(tab, n, symbols)
    else:
        F = sp.diag(*chain.damping)
    if tab.has("torque_limits"):
        T = _limits(tab, n, chain.types)
    else:
        for name, e in zip(chain.names, chain.effort, strict=True):
            if e is None or e <= 0:
                raise InputError(
                    chain.source,
                    f"joint[name={name}]/limit",
                    "no positive effort limit: give urdf.torque_limits in the robot file",
                )
        T = tuple(chain.effort)
    return x, H, g, F, T, task, R_tip, phases
