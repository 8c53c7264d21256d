"""Matrix checks of the local statement, in ball arithmetic (no solver, no sampling).

Each holds for EVERY matrix in a ball matrix (an enclosure of the loop's Jacobian):

* :func:`lyapunov_holds`: P > 0 and -(M^T P + P M) > 0 (LDL^T pivots on balls);
* :func:`eigen_enclosures`: enclosures of the eigenvalues (Rump's method in arb, simple
  eigenvalues certified);
* :func:`right_half_plane_roots`: the number of roots of det(sI - M) with positive real part
  (Routh table with certain signs).
"""

from __future__ import annotations

from fractions import Fraction

from flint import arb, arb_mat, fmpq

from fpc_verify.kernel.arb import mid_float


def positive_definite(S: arb_mat) -> bool:
    """Every symmetric matrix in the balls of ``S`` is positive definite: LDL^T in ball
    arithmetic on the lower triangle, every pivot d_j certainly > 0 (d_j is the ratio of two
    leading minors, so this is Sylvester's criterion without the cofactor expansion, whose
    ball wrapping grows quickly with the size). ``S[i, j]`` and ``S[j, i]`` must overlap (else no
    symmetric matrix lies in the balls)."""
    n = S.nrows()
    if S.ncols() != n:
        return False
    if any(not S[i, j].overlaps(S[j, i]) for i in range(n) for j in range(i)):
        return False
    L = [[arb(0)] * n for _ in range(n)]
    d = [arb(0)] * n
    for j in range(n):
        dj = S[j, j] - sum((L[j][k] * L[j][k] * d[k] for k in range(j)), arb(0))
        if not dj > 0:
            return False
        d[j] = dj
        for i in range(j + 1, n):
            L[i][j] = (S[i, j] - sum((L[i][k] * L[j][k] * d[k] for k in range(j)), arb(0))) / dj
    return True


def _exact(v) -> arb:
    """A float or a Fraction as an exact arb (a float is a binary rational)."""
    if isinstance(v, Fraction):
        return arb(fmpq(v.numerator, v.denominator))
    return arb(float(v))


def lyapunov_holds(M: arb_mat, P: list[list[float | Fraction]]) -> bool:
    """P > 0 and -(M^T P + P M) > 0 for every M in the enclosure (P exact: floats or
    Fractions, symmetric), by LDL^T pivots in ball arithmetic (:func:`positive_definite`)."""
    n = len(P)
    if any(len(row) != n for row in P) or M.nrows() != n or M.ncols() != n:
        return False
    if any(P[i][j] != P[j][i] for i in range(n) for j in range(n)):
        return False
    Pa = arb_mat([[_exact(v) for v in row] for row in P])
    return positive_definite(Pa) and positive_definite(-(M.transpose() * Pa + Pa * M))


def eigen_enclosures(M: arb_mat) -> list[tuple[arb, arb]] | None:
    """(Re, Im) enclosures of the eigenvalues of every matrix in the ball matrix ``M`` (Rump's
    method in arb, simple eigenvalues certified), or None when arb cannot certify them."""
    from flint import acb_mat

    try:
        ev = acb_mat(M).eig(algorithm="rump")
    except (ValueError, ZeroDivisionError):
        return None
    out = [(e.real, e.imag) for e in ev]
    if not all(r.is_finite() and i.is_finite() for r, i in out):
        return None
    return out


def right_half_plane_roots(M: arb_mat) -> int | None:
    """Sign changes of the Routh table's first column of det(sI - M), in ball arithmetic.

    Returns the number of roots with positive real part, valid for every matrix in the
    enclosure, or None when a sign is not certain (a zero or an undecided entry).
    """
    c = M.charpoly().coeffs()[::-1]  # leading coefficient first
    rows = [c[0::2], c[1::2]]
    width = len(rows[0])
    rows[1] = rows[1] + [arb(0)] * (width - len(rows[1]))
    for _ in range(len(c) - 2):
        a, b = rows[-2], rows[-1]
        if not (b[0] > 0 or b[0] < 0):
            return None
        nxt = [(b[0] * a[i + 1] - a[0] * b[i + 1]) / b[0] for i in range(width - 1)] + [arb(0)]
        rows.append(nxt)
    first = [r[0] for r in rows if len(r)]
    signs = []
    for v in first:
        if v > 0:
            signs.append(1)
        elif v < 0:
            signs.append(-1)
        else:
            return None
    return sum(1 for s, t in zip(signs, signs[1:], strict=False) if s != t)


def _fmt_eig(re: arb, im: arb) -> str:
    r = f"{mid_float(re):.6g}"
    if im.contains(0):
        return r  # real (the enclosure of its imaginary part contains 0)
    return f"{r} {'-' if im < 0 else '+'} {abs(mid_float(im)):.6g}i"


def eigen_text(M: arb_mat) -> tuple[str, ...]:
    """Eigenvalues of every matrix in the enclosure (display of :func:`eigen_enclosures`)."""
    ev = eigen_enclosures(M)
    return () if ev is None else tuple(_fmt_eig(r, i) for r, i in ev)
