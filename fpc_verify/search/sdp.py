"""SOS certificates for the inertia and friction constants, solved by SDP, checked exactly.

Claim (mu_m; the others alike): P(q) = H(q) - mu J(q)^T J(q) >= 0 on the box, so that
lambda_min(H_x) >= mu wherever det J != 0 (congruence). With s_i = sin q_i, c_i = cos q_i the
entries of P are polynomials with rational coefficients (the robot's parameters are exact
rationals), the circle is the ideal s_i^2 + c_i^2 = 1 and the joint range [lo_i, hi_i] is
contained in the arc a_i c_i + b_i s_i >= gamma_i (rational a, b, gamma; checked in arb). A
Putinar-type matrix certificate

    P  ==  Z0^T G0 Z0 + sum_i g_i(s, c) Z1^T G_i Z1     (mod s_i^2 + c_i^2 - 1),
    Z = I_n (x) (monomials),  G0, G_i >= 0,  g_i = a_i c_i + b_i s_i - gamma_i >= 0 on the box,

proves P >= 0 there. cvxpy + clarabel only *propose* the Gram matrices: they are rounded to
rationals, G0 is projected exactly onto the affine set where the identity holds (Peyrl-Parrilo),
and the result is accepted only if the identity holds exactly (normal forms modulo the circle
ideal, which is a Groebner basis) and G0, G_i are positive semidefinite by an exact LDL^T.
:func:`fpc_verify.kernel.sos.check_sos` (trusted kernel) redoes these checks from the stored
witness, without any solver.
"""

from __future__ import annotations

import numpy as np
from flint import fmpq, fmpq_mat

from fpc_verify.kernel.sos import check_sos, pencil, target
from fpc_verify.kernel.trigpoly import (
    _arc_poly,
    _mul,
    _q,
    ldl_psd,
    nf,
)
from fpc_verify.model.robot import Robot
from fpc_verify.search.sos_basis import _qs, arcs, monomials


def propose(robot: Robot, claim: str, box, degree: int = 1, max_gram: int = 60):
    """Solve the SOS program numerically and round it into a witness, or return (None, why)."""
    import cvxpy as cp

    n = robot.n
    pen = pencil(robot, claim)
    if pen is None:
        return None, "entries are not polynomials in sin/cos with rational coefficients"
    A, B = pen
    side = "lower" if claim.endswith("_m") else "upper"
    deg_p = max((sum(m) for M in (A, B) for r in M for p in r for m in p), default=0)
    d0 = max(degree, (deg_p + 1) // 2)
    z0 = monomials(n, d0)
    z1 = monomials(n, d0 - 1)
    if n * len(z0) > max_gram:
        return None, f"Gram matrix would be {n * len(z0)} x {n * len(z0)} (> {max_gram})"
    ar = arcs(box)
    G0 = cp.Variable((n * len(z0),) * 2, symmetric=True)
    Gs = [cp.Variable((n * len(z1),) * 2, symmetric=True) if a is not None else None for a in ar]
    mu = cp.Variable()
    cons = [G0 >> 0] + [G >> 0 for G in Gs if G is not None]
    # Linear map: coefficient of each reduced monomial in each entry.
    expr: dict = {}

    def add(key, term):
        expr[key] = expr.get(key, 0) + term

    for a in range(n):
        for b in range(a, n):
            for k, zk in enumerate(z0):
                for l, zl in enumerate(z0):
                    m = tuple(x + y for x, y in zip(zk, zl, strict=True))
                    for mm, c in nf({m: fmpq(1)}, n).items():
                        add((a, b, mm), float(c) * G0[a * len(z0) + k, b * len(z0) + l])
            for i, arc in enumerate(ar):
                if arc is None:
                    continue
                gp = _arc_poly(arc, i, n)
                for k, zk in enumerate(z1):
                    for l, zl in enumerate(z1):
                        m = tuple(x + y for x, y in zip(zk, zl, strict=True))
                        for mm, c in nf(_mul({m: fmpq(1)}, gp), n).items():
                            add((a, b, mm), float(c) * Gs[i][a * len(z1) + k, b * len(z1) + l])
    keys = set(expr)
    for a in range(n):
        for b in range(a, n):
            keys |= {(a, b, m) for m in A[a][b]} | {(a, b, m) for m in B[a][b]}
    sgn = -1.0 if side == "lower" else 1.0
    for key in keys:
        a, b, m = key
        rhs = sgn * mu * float(B[a][b].get(m, 0)) - sgn * float(A[a][b].get(m, 0))
        cons.append(expr.get(key, 0) == rhs)
    prob = cp.Problem(cp.Maximize(mu) if side == "lower" else cp.Minimize(mu), cons)
    try:
        prob.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:
        return None, f"solver failed: {exc}"
    if prob.status not in ("optimal", "optimal_inaccurate") or mu.value is None:
        return None, f"SDP status {prob.status}"
    return _round(robot, claim, box, A, B, side, float(mu.value), z0, z1, ar, n), ""


def _round(robot, claim, box, A, B, side, mu_opt, z0, z1, ar, n, tries=4):
    """Back off from mu_opt, re-solve for an interior point, round, project, check exactly."""
    import cvxpy as cp

    for back in (1e-6, 1e-5, 1e-4, 1e-3)[:tries]:
        mu = mu_opt * (1 - back) if side == "lower" else mu_opt * (1 + back)
        mu_q = _q(float(f"{mu:.9g}"))
        T = target(A, B, mu_q, side, n)
        N0, N1 = len(z0), len(z1)
        G0 = cp.Variable((n * N0,) * 2, symmetric=True)
        Gs = [cp.Variable((n * N1,) * 2, symmetric=True) if a is not None else None for a in ar]
        t = cp.Variable()
        cons = [G0 - t * np.eye(n * N0) >> 0]
        cons += [G - t * np.eye(n * N1) >> 0 for G in Gs if G is not None]
        rows, rhs_exact = _linear_system(T, z0, z1, ar, n)
        for (coeffs0, coeffs1), r in zip(rows, rhs_exact, strict=True):
            e = 0
            for (i, j), c in coeffs0.items():
                e = e + float(c) * G0[i, j]
            for (g, i, j), c in coeffs1.items():
                e = e + float(c) * Gs[g][i, j]
            cons.append(e == float(r))
        prob = cp.Problem(cp.Maximize(t), cons + [t <= 1])
        try:
            prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            continue
        if G0.value is None or t.value is None or t.value <= 0:
            continue
        R1 = [None if G is None else _round_sym(G.value) for G in Gs]
        G0r = _project(_round_sym(G0.value), rows, rhs_exact, R1, n * N0)
        if G0r is None or not ldl_psd(G0r) or not all(ldl_psd(G) for G in R1 if G is not None):
            continue
        wit = {
            "kind": "sos",
            "claim": claim,
            "threshold_exact": _qs(mu_q),
            "threshold": float(mu_q),
            "box": [list(b) for b in box],
            "n": n,
            "basis0": [list(m) for m in z0],
            "basis1": [list(m) for m in z1],
            "gram0": [[_qs(x) for x in r] for r in G0r],
            "multipliers": [
                None if G is None else {"arc": arc, "gram": [[_qs(x) for x in r] for r in G]}
                for arc, G in zip(ar, R1, strict=True)
            ],
        }
        ok, msg = check_sos(robot, wit)
        if ok:
            return wit
    return None


def _round_sym(M, bits: int = 30) -> list[list[fmpq]]:
    M = (np.asarray(M) + np.asarray(M).T) / 2
    return [[fmpq(int(round(x * 2**bits)), 2**bits) for x in r] for r in M]


def _linear_system(T, z0, z1, ar, n):
    """Rows (G0 coefficients, G_i coefficients) == rhs, one per (entry, reduced monomial)."""
    N0, N1 = len(z0), len(z1)
    eqs: dict = {}
    for a in range(n):
        for b in range(n):
            for k, zk in enumerate(z0):
                for l, zl in enumerate(z0):
                    m = tuple(x + y for x, y in zip(zk, zl, strict=True))
                    for mm, c in nf({m: fmpq(1)}, n).items():
                        row = eqs.setdefault((a, b, mm), ({}, {}))
                        key = (a * N0 + k, b * N0 + l)
                        row[0][key] = row[0].get(key, fmpq(0)) + c
            for g, arc in enumerate(ar):
                if arc is None:
                    continue
                gp = _arc_poly(arc, g, n)
                for k, zk in enumerate(z1):
                    for l, zl in enumerate(z1):
                        m = tuple(x + y for x, y in zip(zk, zl, strict=True))
                        for mm, c in nf(_mul({m: fmpq(1)}, gp), n).items():
                            row = eqs.setdefault((a, b, mm), ({}, {}))
                            key = (g, a * N1 + k, b * N1 + l)
                            row[1][key] = row[1].get(key, fmpq(0)) + c
    for a in range(n):
        for b in range(n):
            for m in T[a][b]:
                eqs.setdefault((a, b, m), ({}, {}))
    keys = sorted(eqs)
    rows = [eqs[k] for k in keys]
    rhs = [T[a][b].get(m, fmpq(0)) for a, b, m in keys]
    return rows, rhs


def _project(G0, rows, rhs, R1, size):
    """Least-norm exact correction of G0 so that every equation holds (G_i fixed)."""
    # Unknowns: upper triangle of G0; entries (i, j) and (j, i) share a variable.
    idx = {}
    for i in range(size):
        for j in range(i, size):
            idx[(i, j)] = len(idx)
    nv = len(idx)
    Arows, b = [], []
    for (c0, c1), r in zip(rows, rhs, strict=True):
        row = [fmpq(0)] * nv
        for (i, j), c in c0.items():
            row[idx[(min(i, j), max(i, j))]] += c
        rest = r
        for (g, i, j), c in c1.items():
            rest -= c * R1[g][i][j]
        Arows.append(row)
        b.append(rest)
    x0 = [G0[i][j] for (i, j) in idx]
    A = fmpq_mat(len(Arows), nv, [x for r in Arows for x in r])
    res = [
        bb - sum((Arows[k][v] * x0[v] for v in range(nv) if Arows[k][v] != 0), fmpq(0))
        for k, bb in enumerate(b)
    ]
    # Keep independent rows (rank of A A^T), then x = x0 + A^T (A A^T)^-1 res.
    AAt = A * A.transpose()
    R, rank = AAt.rref()
    piv = []
    col = 0
    for r in range(rank):
        while col < AAt.ncols() and R[r, col] == 0:
            col += 1
        piv.append(col)
        col += 1
    if not piv:
        return None
    Ap = fmpq_mat(len(piv), nv, [A[p, v] for p in piv for v in range(nv)])
    M = Ap * Ap.transpose()
    try:
        y = M.solve(fmpq_mat(len(piv), 1, [res[p] for p in piv]))
    except ZeroDivisionError:
        return None
    dx = Ap.transpose() * y
    x = [x0[v] + dx[v, 0] for v in range(nv)]
    # Consistency: the dropped rows must hold too (checked again by check_sos).
    out = [[fmpq(0)] * size for _ in range(size)]
    for (i, j), v in idx.items():
        out[i][j] = out[j][i] = x[v]
    return out
