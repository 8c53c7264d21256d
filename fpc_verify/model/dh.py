"""Model of a robot given by a Denavit-Hartenberg table (standard or modified convention).

Standard (``dh.convention = "standard"``, the default): frame i is reached from frame i-1 by
``Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``. Modified (Craig, ``"modified"``): by
``Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)``, row i holding alpha_{i-1} and a_{i-1}.
``theta_i = q_i + theta_offset`` (revolute) or ``d_i = q_i + d`` (prismatic; q_i in metres).
Each link's centre of mass ``com`` and inertia tensor ``inertia`` (about the centre of mass) are
given in frame i; a massless link has mass 0 and zero inertia. A link may carry a motor with rotor
inertia ``motor_inertia`` and ``gear_ratio`` G: G^2 I_m is added to H's diagonal. The world frame
is frame 0 moved by ``base_rotation`` and ``base_translation``; ``tool`` places the tool frame in
the last frame. H, g and x follow from :func:`fpc_verify.model.chain.chain_model`.
"""

from __future__ import annotations

import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.limits import clip
from fpc_verify.model.chain import (
    TASK_NAMES,
    Body,
    ChainJoint,
    chain_model,
    check_inertia,
    check_rotation,
    hom,
    rot_x,
    rot_z,
    trans,
)
from fpc_verify.model.expr import parse_expr
from fpc_verify.model.tomlio import Table
from fpc_verify.model.units import ANGLE_UNITS, unit_factor

Z = sp.Matrix([0, 0, 1])


def angle_factor(unit: object, source: str, field: str) -> sp.Expr:
    """Factor to radians of an angle unit, which must be ``"rad"`` or ``"deg"``."""
    if unit not in ANGLE_UNITS:
        raise InputError(
            source, field, f'angle unit must be "rad" or "deg", got {clip(repr(unit))}'
        )
    return ANGLE_UNITS[unit]


def _expr(tab: Table, key: str, symbols, scale=1, default=None) -> sp.Expr:
    if default is not None and not tab.has(key):
        return sp.sympify(default)
    return parse_expr(tab.get(key), symbols, tab.source, tab.key(key)) * scale


def _vec3(tab: Table, key: str, symbols, scale=1) -> sp.Matrix:
    items = tab.list(key, 3)
    return sp.Matrix(
        [
            parse_expr(v, symbols, tab.source, f"{tab.key(key)}[{i}]") * scale
            for i, v in enumerate(items)
        ]
    )


def _mat3(tab: Table, key: str, symbols, scale=1) -> sp.Matrix:
    rows = tab.list(key, 3)
    M = sp.zeros(3, 3)
    for i, row in enumerate(rows):
        if not isinstance(row, list) or len(row) != 3:
            raise InputError(tab.source, f"{tab.key(key)}[{i}]", "wrong shape: expected 3 entries")
        for j, v in enumerate(row):
            M[i, j] = parse_expr(v, symbols, tab.source, f"{tab.key(key)}[{i}][{j}]") * scale
    return M


def read_task(tab: Table) -> list[str]:
    """Task coordinate names: ``x``, ``y``, ``z`` (position), ``roll``, ``pitch``, ``yaw`` (ZYX)."""
    task = tab.list("task")
    for i, axis in enumerate(task):
        if axis not in TASK_NAMES:
            raise InputError(
                tab.source,
                f"{tab.key('task')}[{i}]",
                f"task coordinate must be one of {', '.join(TASK_NAMES)}, got {axis!r}",
            )
    if len(set(task)) != len(task) or not task:
        raise tab.error("task", "must list distinct coordinates")
    return task


def read_gravity(tab: Table, symbols) -> sp.Matrix:
    grav = tab.table("gravity")
    grav.unknown_keys({"values", "unit"})
    factor = unit_factor(grav.get("unit"), tab.source, grav.key("unit"))
    return _vec3(grav, "values", symbols, factor)


def read_frame(tab: Table, rot_key: str, pos_key: str, symbols, length, values) -> sp.Matrix:
    """A homogeneous transform from an exact rotation matrix and a translation (both optional)."""
    R = sp.eye(3)
    if tab.has(rot_key):
        R = _mat3(tab, rot_key, symbols)
        check_rotation(R.xreplace(values), tab.source, tab.key(rot_key))
    p = _vec3(tab, pos_key, symbols, length) if tab.has(pos_key) else sp.zeros(3, 1)
    return hom(R, p)


def _joint(convention: str, kind: str, a, alpha, d, off) -> ChainJoint:
    if convention == "standard":
        if kind == "revolute":
            return ChainJoint(kind, sp.eye(4), Z, trans([0, 0, d]) * _tx_rx(a, alpha), off)
        return ChainJoint(kind, hom(rot_z(off), sp.zeros(3, 1)), Z, _tx_rx(a, alpha), d)
    pre = hom(rot_x(alpha), sp.zeros(3, 1)) * trans([a, 0, 0])
    if kind == "revolute":
        return ChainJoint(kind, pre, Z, trans([0, 0, d]), off)
    return ChainJoint(kind, pre * hom(rot_z(off), sp.zeros(3, 1)), Z, sp.eye(4), d)


def _tx_rx(a, alpha) -> sp.Matrix:
    return trans([a, 0, 0]) * hom(rot_x(alpha), sp.zeros(3, 1))


LINK_KEYS = {
    "a",
    "alpha",
    "d",
    "theta_offset",
    "mass",
    "com",
    "inertia",
    "name",
    "motor_inertia",
    "gear_ratio",
}


def dh_model(tab: Table, q, types, symbols, values):
    """Derive x, H, g, F, T, the task names, the tip rotation and the constant-angle parameters
    (:func:`fpc_verify.model.chain.chain_model`) from the ``[dh]`` table."""
    from fpc_verify.model.robot import _friction, _limits  # shared field readers

    tab.unknown_keys(
        {
            "convention",
            "angle_unit",
            "length_unit",
            "mass_unit",
            "inertia_unit",
            "gravity",
            "task",
            "base_rotation",
            "base_translation",
            "tool",
            "friction",
            "torque_limits",
            "links",
        }
    )
    convention = tab.string("convention", "standard", choices=("standard", "modified"))
    ang = angle_factor(tab.get("angle_unit"), tab.source, tab.key("angle_unit"))
    length = unit_factor(tab.get("length_unit"), tab.source, tab.key("length_unit"))
    mass_u = unit_factor(tab.get("mass_unit", "kg"), tab.source, tab.key("mass_unit"))
    inertia_u = unit_factor(tab.get("inertia_unit", "kg*m^2"), tab.source, tab.key("inertia_unit"))
    g0 = read_gravity(tab, symbols)
    base = read_frame(tab, "base_rotation", "base_translation", symbols, length, values)
    tool = None
    if tab.has("tool"):
        tt = tab.table("tool")
        tt.unknown_keys({"rotation", "translation"})
        tool = read_frame(tt, "rotation", "translation", symbols, length, values)
    task = read_task(tab)
    links = tab.list("links", len(q))
    joints, bodies, rotor = [], [], []
    for i, raw in enumerate(links):
        if not isinstance(raw, dict):
            raise InputError(tab.source, f"{tab.key('links')}[{i}]", "expected a table")
        lk = Table(raw, tab.source, f"{tab.key('links')}[{i}]")
        lk.unknown_keys(LINK_KEYS)
        a, alpha = _expr(lk, "a", symbols, length), _expr(lk, "alpha", symbols, ang)
        d, off = _expr(lk, "d", symbols, length), _expr(lk, "theta_offset", symbols, ang)
        joints.append(_joint(convention, types[i], a, alpha, d, off))
        mass = _expr(lk, "mass", symbols, mass_u)
        com = _vec3(lk, "com", symbols, length)
        inertia = _mat3(lk, "inertia", symbols, inertia_u)
        check_inertia(mass, inertia, values, lk.source, lk.key("mass"), lk.key("inertia"))
        bodies.append(Body(i, sp.eye(4), mass, com, inertia))
        if lk.has("motor_inertia") != lk.has("gear_ratio"):
            raise lk.error("motor_inertia", "give both motor_inertia and gear_ratio, or neither")
        if lk.has("motor_inertia"):
            I_m = _expr(lk, "motor_inertia", symbols, inertia_u)
            G = _expr(lk, "gear_ratio", symbols)
            I_v, G_v = I_m.xreplace(values), G.xreplace(values)
            if I_v.is_number and I_v < 0:
                raise lk.error("motor_inertia", "must not be negative")
            if G_v.is_number and G_v == 0:
                raise lk.error("gear_ratio", "must not be zero (its sign is the direction)")
            rotor.append(G**2 * I_m)
        else:
            rotor.append(sp.Integer(0))
    x, H, g, R_tip, phases = chain_model(
        joints, q, bodies, g0, task, base, tool, rotor, taken=set(symbols)
    )
    F = _friction(tab, len(q), symbols)
    lim = _limits(tab, len(q), types)
    return x, H, g, F, lim, task, R_tip, phases
