"""Rigorous values at one configuration: the other side of each bound.

The true extreme over the box is at least as bad as the value at any point, so a rigorous
enclosure at the sampled worst point bounds the extreme from the other side. Eigenvalues use
Rayleigh quotients (lambda_min(A) <= u^T A u / u^T u <= lambda_max(A) for any u != 0) with a
floating-point eigenvector as u: the quotient is evaluated in ball arithmetic, so only its
tightness, not its validity, depends on the float vector.
"""

from __future__ import annotations

import numpy as np
from flint import arb

from fpc_verify.kernel import linalg as la
from fpc_verify.kernel.arb import hi_float, lo_float
from fpc_verify.kernel.arbmodel import ArbModel


def _arbs(x) -> list[arb]:
    return [arb(float(v)) for v in x]


def _task_matrix(model: ArbModel, which: str, q) -> list[list[arb]]:
    """H_x or F_x at a point, J^-T A J^-1."""
    J = model.J(q)
    Jinv = la.scale(la.adjugate(J), 1 / la.det(J))
    A = model.H(q) if which == "H" else model.F(q)
    return la.matmul(la.transpose(Jinv), la.matmul(A, Jinv))


def other_side(model: ArbModel, name: str, q, v=None) -> tuple[float | None, dict]:
    """A rigorous bound of the extreme from the side opposite to ``side``, and how it was got.

    For a lower-side constant (mu_m, f_m, detJ_min) this is an upper bound of the minimum; for
    an upper-side constant a lower bound of the maximum. ``v`` is the unit task velocity of the
    sampled extreme for k_c / k_c34.
    """
    qa = _arbs(q)
    data: dict = {"q": [float(x) for x in q]}
    if name == "detJ_min":
        return hi_float(abs(model.detJ(qa))), data
    if name in ("mu_m", "mu_M", "f_m", "f_M"):
        M = _task_matrix(model, "H" if name.startswith("mu") else "F", qa)
        Mf = np.array([[float(x.mid()) for x in row] for row in M])
        w, U = np.linalg.eigh((Mf + Mf.T) / 2)
        u = U[:, 0] if name.endswith("_m") else U[:, -1]
        data["u"] = [float(x) for x in u]
        ua = _arbs(u)  # Rayleigh quotient u^T M u / u^T u
        r = la.dot(ua, la.matvec(M, ua)) / la.dot(ua, ua)
        return (hi_float(r) if name.endswith("_m") else lo_float(r)), data
    if name.startswith("B_g"):
        return lo_float(abs(model.g(qa)[int(name[3:]) - 1])), data
    if name.startswith("B_J"):
        i = int(name[3:]) - 1
        J = model.J(qa)
        return lo_float(la.dot([r[i] for r in J], [r[i] for r in J]).sqrt()), data
    if name in ("k_c", "k_c34"):
        va = _arbs(v)
        data["v"] = [float(x) for x in v]
        T = model.C_x_tensor(qa)
        n = model.n
        C = [
            [sum((T[k][i][j] * va[k] for k in range(1, n)), T[0][i][j] * va[0]) for j in range(n)]
            for i in range(n)
        ]
        nv = la.dot(va, va)
        if name == "k_c":
            Cv = la.matvec(C, va)
            return lo_float(la.dot(Cv, Cv).sqrt() / nv), data
        Cf = np.array([[float(x.mid()) for x in row] for row in C])
        U, _, Vt = np.linalg.svd(Cf)
        u, w = U[:, 0], Vt[0]
        data["u"], data["w"] = [float(x) for x in u], [float(x) for x in w]
        ua, wa = _arbs(u), _arbs(w)
        val = la.dot(ua, la.matvec(C, wa)) / (la.dot(ua, ua) * la.dot(wa, wa) * nv).sqrt()
        return lo_float(abs(val)), data
    raise KeyError(name)
