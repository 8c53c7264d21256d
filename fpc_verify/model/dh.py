"""Model of a robot given by a standard Denavit-Hartenberg table.

Frame i is reached from frame i-1 by ``Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``, with
``theta_i = q_i + offset`` (revolute) or ``d_i = q_i + offset`` (prismatic). Each link's centre of
mass ``com`` and inertia tensor ``inertia`` (about the centre of mass) are given in frame i. Then

* H(q) = sum_i m_i J_vi^T J_vi + J_wi^T R_i I_i R_i^T J_wi   (Lagrange, kinetic energy),
* g(q) = dU/dq with U = -sum_i m_i g0 . p_ci                 (potential energy),

where p_ci is the world position of the centre of mass and J_vi, J_wi its linear and angular
Jacobians. The world frame is frame 0 rotated by ``base_rotation`` (identity by default).
"""

from __future__ import annotations

import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.model.expr import parse_expr
from fpc_verify.model.tomlio import Table
from fpc_verify.model.units import angle_factor, unit_factor

AXES = {"x": 0, "y": 1, "z": 2}


def _rot_z(t):
    return sp.Matrix([[sp.cos(t), -sp.sin(t), 0], [sp.sin(t), sp.cos(t), 0], [0, 0, 1]])


def _rot_x(t):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(t), -sp.sin(t)], [0, sp.sin(t), sp.cos(t)]])


def _hom(R: sp.Matrix, p: sp.Matrix) -> sp.Matrix:
    return sp.Matrix(sp.BlockMatrix([[R, p], [sp.zeros(1, 3), sp.ones(1, 1)]]))


def _expr(tab: Table, key: str, symbols, scale=1) -> sp.Expr:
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


def dh_model(tab: Table, q, types, symbols, values):
    """Derive x, H, g, F, T and the task names from the ``[dh]`` table of a robot file."""
    from fpc_verify.model.robot import _friction, _limits  # shared field readers

    tab.unknown_keys(
        {
            "angle_unit",
            "length_unit",
            "gravity",
            "task",
            "base_rotation",
            "friction",
            "torque_limits",
            "links",
        }
    )
    ang = angle_factor(tab.get("angle_unit"), tab.source, tab.key("angle_unit"))
    length = unit_factor(tab.get("length_unit"), tab.source, tab.key("length_unit"))
    grav = tab.table("gravity")
    grav.unknown_keys({"values", "unit"})
    g0 = _vec3(grav, "values", symbols, unit_factor(grav.get("unit"), tab.source, grav.key("unit")))
    R0 = sp.eye(3)
    if tab.has("base_rotation"):
        R0 = _mat3(tab, "base_rotation", symbols)
        if sp.simplify(R0.T * R0 - sp.eye(3)) != sp.zeros(3, 3) or sp.simplify(R0.det() - 1) != 0:
            raise tab.error("base_rotation", "not a rotation matrix (R^T R = I, det R = 1)")
    task = tab.list("task")
    for i, axis in enumerate(task):
        if axis not in AXES:
            raise InputError(
                tab.source,
                f"{tab.key('task')}[{i}]",
                f"task coordinate must be x, y or z, got {axis!r}",
            )
    links = tab.list("links", len(q))
    T = _hom(R0, sp.zeros(3, 1))
    n = len(q)
    H = sp.zeros(n, n)
    U = sp.Integer(0)
    z_axes, origins = [], []
    for i, raw in enumerate(links):
        if not isinstance(raw, dict):
            raise InputError(tab.source, f"{tab.key('links')}[{i}]", "expected a table")
        lk = Table(raw, tab.source, f"{tab.key('links')}[{i}]")
        lk.unknown_keys({"a", "alpha", "d", "theta_offset", "mass", "com", "inertia", "name"})
        a, alpha = _expr(lk, "a", symbols, length), _expr(lk, "alpha", symbols, ang)
        d, off = _expr(lk, "d", symbols, length), _expr(lk, "theta_offset", symbols)
        if types[i] == "revolute":
            theta, d = q[i] + off * ang, d
        else:
            theta, d = off * ang, d + q[i] * length
        z_axes.append(T[:3, 2])
        origins.append(T[:3, 3])
        A = _hom(_rot_z(theta), sp.Matrix([0, 0, d])) * _hom(_rot_x(alpha), sp.Matrix([a, 0, 0]))
        T = T * A
        mass = _expr(lk, "mass", symbols)
        mass_value = mass.xreplace(values)
        if mass_value.is_number and mass_value <= 0:
            raise lk.error("mass", f"non-positive mass: {float(mass_value):g}")
        com = _vec3(lk, "com", symbols, length)
        inertia = _mat3(lk, "inertia", symbols)
        if sp.expand(inertia - inertia.T) != sp.zeros(3, 3):
            raise lk.error("inertia", "inertia tensor not symmetric")
        R = T[:3, :3]
        p_c = (T * sp.Matrix([*com, 1]))[:3, 0]
        Jv = p_c.jacobian(q)
        Jw = sp.zeros(3, n)
        for j in range(i + 1):
            if types[j] == "revolute":
                Jw[:, j] = z_axes[j]
        H += mass * Jv.T * Jv + Jw.T * R * inertia * R.T * Jw
        U += -mass * (g0.T * p_c)[0, 0]
    p_end = T[:3, 3]
    x = sp.Matrix([sp.trigsimp(p_end[AXES[a]]) for a in task])
    H = H.applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
    g = sp.Matrix([sp.trigsimp(sp.expand(sp.diff(U, qi))) for qi in q])
    F = _friction(tab, n, symbols)
    lim = _limits(tab, n)
    return x, H, g, F, lim, [str(a) for a in task]
