"""Exact re-check of an SOS witness (no solver): the trusted half of :mod:`fpc_verify.search.sdp`.

Claim (mu_m; the others alike): P(q) = H(q) - mu J(q)^T J(q) >= 0 on the box (lower claims;
mu J^T J - H for upper ones, F in place of H for f_m, f_M). The witness holds rational Gram
matrices G0, G_i and arcs a_i c_i + b_i s_i >= gamma_i containing the joint ranges;
:func:`check_sos` re-checks the arcs in arb, the identity

    P  ==  Z0^T G0 Z0 + sum_i g_i(s, c) Z1^T G_i Z1     (mod s_i^2 + c_i^2 - 1)

exactly (normal forms modulo the circle ideal) and G0, G_i >= 0 by an exact LDL^T.
"""

from __future__ import annotations

import math

from flint import fmpq

from fpc_verify.kernel.trigpoly import (
    Poly,
    _add,
    _arc_poly,
    _gram_poly,
    _mul,
    _q,
    arc_ok,
    ldl_psd,
    nf,
    trig_poly,
)
from fpc_verify.model.joint import JointModel
from fpc_verify.model.robot import Robot


def pencil(robot: Robot, claim: str) -> tuple[list[list[Poly]], list[list[Poly]]] | None:
    """(A, B) with P = A - mu B (lower claims) or mu B - A (upper claims) as trig polynomials."""
    jm = JointModel(robot.substituted())
    n = robot.n
    A = jm.H if claim.startswith("mu") else jm.F
    B = jm.J.T * jm.J
    polys = [[[trig_poly(M[i, j], robot.q, n) for j in range(n)] for i in range(n)] for M in (A, B)]
    if any(p is None for P in polys for row in P for p in row):
        return None
    return tuple([[nf(p, n) for p in row] for row in P] for P in polys)


def target(A, B, mu: fmpq, side: str, n: int) -> list[list[Poly]]:
    """P = A - mu B (lower claims) or mu B - A (upper claims), entry by entry."""

    def entry(a: Poly, b: Poly) -> Poly:
        mb = {m: c * mu for m, c in b.items()}
        return _add(a, mb, -1) if side == "lower" else _add(mb, a, -1)

    return [[entry(A[i][j], B[i][j]) for j in range(n)] for i in range(n)]


def check_sos(robot: Robot, w: dict) -> tuple[bool, str]:
    """Re-check an SOS witness: arcs (arb), exact identity mod the circle ideal, exact PSD."""
    n = robot.n
    if int(w.get("n", -1)) != n:
        return False, "witness is for another number of joints"
    claim = w["claim"]
    pen = pencil(robot, claim)
    if pen is None:
        return False, "robot entries are not trig polynomials with rational coefficients"
    A, B = pen
    side = "lower" if claim.endswith("_m") else "upper"
    mu = _q(w["threshold_exact"])
    t = _q(float(w["threshold"]))  # the float the bound reports, exactly
    if (side == "lower" and t > mu) or (side == "upper" and t < mu):
        return False, "the float threshold is not implied by the exact one"
    box = [tuple(map(float, b)) for b in w["box"]]
    if len(box) != n or len(w["multipliers"]) != n:
        return False, "witness box or multipliers do not match the number of joints"
    z0 = [tuple(m) for m in w["basis0"]]
    z1 = [tuple(m) for m in w["basis1"]]
    G0 = [[_q(x) for x in r] for r in w["gram0"]]
    if len(G0) != n * len(z0) or not ldl_psd(G0):
        return False, "G0 is not positive semidefinite (exact LDL^T)"
    S = _gram_poly(G0, z0, n)
    for i, mult in enumerate(w["multipliers"]):
        if mult is None:
            if box[i][1] - box[i][0] < 2 * math.pi:
                return False, f"joint {i + 1}: no arc constraint on a partial range"
            continue
        if not arc_ok(mult["arc"], *box[i]):
            return False, f"joint {i + 1}: arc constraint does not contain the joint range"
        Gi = [[_q(x) for x in r] for r in mult["gram"]]
        if len(Gi) != n * len(z1) or not ldl_psd(Gi):
            return False, f"joint {i + 1}: multiplier Gram matrix not PSD"
        L = _gram_poly(Gi, z1, n)
        gp = _arc_poly(mult["arc"], i, n)
        S = [[_add(S[a][b], nf(_mul(L[a][b], gp), n)) for b in range(n)] for a in range(n)]
    T = target(A, B, mu, side, n)
    for a in range(n):
        for b in range(n):
            if _add(T[a][b], S[a][b], -1):
                return False, f"identity fails in entry ({a + 1}, {b + 1})"
    return True, (
        f"exact SOS identity, {len(G0)}x{len(G0)} Gram matrix PSD, "
        f"{claim} {'>=' if side == 'lower' else '<='} {mu}"
    )
