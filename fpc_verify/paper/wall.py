"""The wall-frame setting of Proposition 1'': one frictionless plane, unilateral contact.

Shared by the abstract steps (:mod:`fpc_verify.paper.proofs.proposition1_wall`) and the per-robot
joint-space identity (:mod:`fpc_verify.paper.joint_lyapunov`). The controller runs in the wall frame
z = R x (one axis along the plane's normal); per axis j the closed loop only sees

    St_j(r) = sigma_Fj(k_Fj (g_j(r) - f_dj)) + sigma_Pj(k_Pj (r - z_dj)) + g_j(r) - psi_j(g_j(r)),

with g_n(r) = -k max(0, p - r) on the normal axis and g_t = 0 on tangential ones, and psi the
controller's force term (identity, or s_E). For the energy identity St_j is an opaque function with
an opaque primitive U_j (d U_j / dr = St_j): the identity then holds for every such St, and the
properties of St itself (continuity at the contact point, monotonicity, one root) are separate
steps on its explicit pieces.
"""

from __future__ import annotations

import sympy as sp


def rotation(angles: list[sp.Symbol]) -> sp.Matrix:
    """R(phi) for m = 2, or R = Rx(c) Ry(b) Rz(a) for m = 3: a symbolic wall orientation."""
    if len(angles) == 1:
        (p,) = angles
        return sp.Matrix([[sp.cos(p), sp.sin(p)], [-sp.sin(p), sp.cos(p)]])
    a, b, c = angles
    Rz = sp.Matrix([[sp.cos(a), sp.sin(a), 0], [-sp.sin(a), sp.cos(a), 0], [0, 0, 1]])
    Ry = sp.Matrix([[sp.cos(b), 0, -sp.sin(b)], [0, 1, 0], [sp.sin(b), 0, sp.cos(b)]])
    Rx = sp.Matrix([[1, 0, 0], [0, sp.cos(c), sp.sin(c)], [0, -sp.sin(c), sp.cos(c)]])
    return Rx * Ry * Rz


def wall_angles(m: int) -> list[sp.Symbol]:
    """The symbolic angles of a wall frame in task dimension m (1 for m = 2, 3 for m = 3)."""
    if m == 2:
        return [sp.Symbol("phi", real=True)]
    if m == 3:
        return [sp.Symbol(f"phi{k}", real=True) for k in (1, 2, 3)]
    raise ValueError(f"wall frame for task dimension {m} is not built (m = 2 or 3)")


def st_primitive(j: int) -> tuple[type, type]:
    """Opaque (St_j, U_j) with d U_j(r)/dr = St_j(r).

    For witness points only they evaluate as the admissible St_j(r) = r, U_j(r) = r^2/2
    (continuous, strictly increasing, one root), so a failed identity can be refuted.
    """
    st = type(
        f"St_{j}",
        (sp.Function,),
        {"nargs": 1, "is_real": True, "arb_eval": staticmethod(lambda r: r)},
    )
    u = type(
        f"U_{j}",
        (sp.Function,),
        {
            "nargs": 1,
            "is_real": True,
            "fdiff": lambda self, argindex=1: st(self.args[0]),
            "arb_eval": staticmethod(lambda r: r * r / 2),
        },
    )
    return st, u
