"""Small dense linear algebra on lists of lists, generic over the element type.

Elements may be arb balls, Taylor models (:mod:`.taylor`) or floats: only ``+ - *`` and
division by a scalar are used, so the same code encloses (arb, Taylor models) or estimates.
Sizes are the robot's n (2 or 3 in the bundled files), so cofactor formulas are fine.
"""

from __future__ import annotations

from collections.abc import Sequence

Mat = list[list]


def transpose(A: Mat) -> Mat:
    return [list(r) for r in zip(*A, strict=True)]


def matmul(A: Mat, B: Mat) -> Mat:
    Bt = transpose(B)
    return [[dot(a, b) for b in Bt] for a in A]


def matvec(A: Mat, x: Sequence) -> list:
    return [dot(a, x) for a in A]


def dot(a: Sequence, b: Sequence):
    s = a[0] * b[0]
    for x, y in zip(a[1:], b[1:], strict=True):
        s = s + x * y
    return s


def add(A: Mat, B: Mat) -> Mat:
    return [[a + b for a, b in zip(ra, rb, strict=True)] for ra, rb in zip(A, B, strict=True)]


def sub(A: Mat, B: Mat) -> Mat:
    return [[a - b for a, b in zip(ra, rb, strict=True)] for ra, rb in zip(A, B, strict=True)]


def scale(A: Mat, s) -> Mat:
    return [[s * a for a in r] for r in A]


def gram(A: Mat) -> Mat:
    """A^T A, computed symmetric (upper triangle mirrored) so it is exactly symmetric."""
    n = len(A[0])
    cols = transpose(A)
    G = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            G[i][j] = G[j][i] = dot(cols[i], cols[j])
    return G


def minor(A: Mat, i: int, j: int) -> Mat:
    return [r[:j] + r[j + 1 :] for k, r in enumerate(A) if k != i]


def det(A: Mat):
    """Determinant by cofactor expansion along the first row.

    For n = 2, 3 this performs exactly the operations of the explicit formulas
    ``a d - b c`` and ``a (e i - f h) - b (d i - f g) + c (d h - e g)``, in that order.
    """
    n = len(A)
    if n == 1:
        return A[0][0]
    s = None
    for j in range(n):
        t = A[0][j] * det(minor(A, 0, j))
        s = t if s is None else (s + t if j % 2 == 0 else s - t)
    return s


def adjugate(A: Mat) -> Mat:
    """adj A, so that A adj A = det(A) I."""
    n = len(A)
    if n == 1:
        return [[A[0][0] ** 0]]
    adj = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(n):
            c = det(minor(A, i, j))
            adj[j][i] = c if (i + j) % 2 == 0 else -c
    return adj


def pd_proved(A: Mat) -> bool:
    """Sylvester's criterion in ball arithmetic: every leading principal minor is certainly > 0."""
    return all(det([r[:k] for r in A[:k]]) > 0 for k in range(1, len(A) + 1))
