"""The velocity-direction claims k_c and k_c34 of :mod:`.functions`, one cube face at a time.

Loaded only for a witness that bisects velocity directions (the exact forms of k_c, k_c34); the
Frobenius form ``k_F``, which bounds both from position alone, does not need this module. See
the module docstring of :mod:`.functions` for the faces {p : p_k = 1, |p_j| <= 1} and why one
anchor on face 0 serves all faces of k_c34.
"""

from __future__ import annotations

from collections.abc import Callable

from flint import arb

from fpc_verify.kernel import linalg as la
from fpc_verify.kernel.arbmodel import ArbModel
from fpc_verify.kernel.functions import MATRIX, _tensor


def face_point(z: list, n: int, face: int) -> tuple[list, list]:
    """Split box coordinates z = (q, t) into q and p = (t with 1 inserted at ``face``)."""
    q = z[:n]
    t = z[n:]
    p = list(t[:face]) + [arb(1)] + list(t[face:])
    return q, p


def phi_velocity(model: ArbModel, name: str, T: arb, face: int) -> Callable:
    """phi of "k_c (or k_c34) is bounded by T" on velocity face ``face``."""
    n = model.n
    if name == "k_c":
        T2 = T * T

        def phi(z):
            q, p = face_point(z, n, face)
            p2 = la.dot(p, p)
            C = _C_x(model, z, p)
            Cp = la.matvec(C, p)
            return T2 * p2 * p2 - la.dot(Cp, Cp)

        return phi

    def phi34(z):
        return la.det(kc34_matrix(model, z, T, face))

    return phi34


def _C_x(model: ArbModel, z, p):
    """C_x(q, p) = sum_k p_k T_k(q)."""
    T = _tensor(model, z)
    n = model.n
    return [[_lin(T, p, i, j) for j in range(n)] for i in range(n)]


def _lin(T, p, i, j):
    s = T[0][i][j] * p[0]
    for k in range(1, len(p)):
        s = s + T[k][i][j] * p[k]
    return s


def kc34_matrix(model: ArbModel, z, T, face: int):
    """t^2 |p|^2 I - C_x(q, p)^T C_x(q, p) on face ``face``."""
    n = model.n
    q, p = face_point(z, n, face)
    C = _C_x(model, z, p)
    G = la.gram(C)
    s = T * T * la.dot(p, p)
    return [[(s if i == j else 0) - G[i][j] for j in range(n)] for i in range(n)]


def needs_anchor(name: str) -> bool:
    return name in MATRIX or name in ("k_c34", "k_F")


def velocity_faces(name: str, n: int) -> list[int]:
    """Faces of the velocity cube a constant runs over ([0] for position-only constants)."""
    return list(range(n)) if name in ("k_c", "k_c34") else [0]
