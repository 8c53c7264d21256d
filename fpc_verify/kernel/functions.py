"""Each workspace constant as a statement "phi > 0 on a box", inverse-free where possible.

With ``t`` the proposed bound (an exact float), the statements are:

=========  ==========================================  ==========================================
constant   claim                                       phi (> 0 on every leaf)
=========  ==========================================  ==========================================
detJ_min   |det J(q)| >= t                             sgn * det J(q) - t
mu_m       lambda_min(H_x) >= t       (Property 4)     det(H - t J^T J)          + PD at an anchor
mu_M       lambda_max(H_x) <= t       (Property 4)     det(t J^T J - H)          + PD at an anchor
f_m, f_M   the same with F for H      (Property 6)
B_gi       |g_i(q)| <= t              (Property 2)     t^2 - g_i(q)^2
B_Ji       ||J_i^T(q)|| <= t          (Property 3)     t^2 - sum_k J_ki(q)^2     (column i of J)
k_c        ||C_x(q, v) v|| <= t ||v||^2  (Property 5)  t^2 |p|^4 - ||C_x(q, p) p||^2
k_c34      ||C_x(q, v)||_2 <= t ||v||    (for (34))    det(t^2 |p|^2 I - C_x^T C_x) + PD anchor
k_F        ||C_x(q, v)||_F <= t ||v||    (=> both k)   det(t^2 I - G(q))            + PD anchor
=========  ==========================================  ==========================================

``k_F`` is position-only: with T_k(q) = C_x(q, e_k), C_x(q, v) = sum_k v_k T_k and
||C_x(q, v)||_F^2 = v^T G v, G_kl = <T_k, T_l>_F, so t^2 I - G > 0 gives
||C_x(q, v) v|| <= ||C_x(q, v)||_2 ||v|| <= ||C_x(q, v)||_F ||v|| < t ||v||^2: a bound of k_c and
k_c34 at once, tight when C_x(q, v) is nearly rank one at the worst point (both bundled robots).

Why the determinant tests are enough: H_x = J^-T H J^-1 is congruent to H by J^-1, so
H_x - t I = J^-T (H - t J^T J) J^-1 and H_x >= t I iff H - t J^T J >= 0 (J invertible, which
``detJ_min`` proves). A continuous symmetric matrix whose determinant never vanishes on a
connected box keeps its inertia, so det > 0 on every leaf plus positive definiteness at one
anchor point (leading minors in arb) proves positive definiteness on the whole box. Near the
extreme the determinant is almost stationary (one eigenvalue factor is small there), so its
Taylor model converges quadratically, unlike a direct enclosure of the matrix entries.

The task-space C_x enters through T_k(q), computed on degree-3 Taylor models of the position
coordinates alone (cached per position box), then promoted to the claim's full box.

Velocity directions: C_x(q, v) is linear in v, both k-claims are even in v and homogeneous, so
the unit sphere may be replaced by the n faces {p : p_k = 1, |p_j| <= 1} of the cube (every
v != 0 is a positive multiple of a point of one face or of its negative). A face adds n - 1
coordinates to the box. One anchor (on face 0) serves all faces of k_c34: the claim depends on
p only through its direction, adjacent faces share directions (p_k = p_l = 1), so the union of
the faces' direction sets times the q-box is connected and the inertia argument applies to it.
"""

from __future__ import annotations

from collections.abc import Callable

from flint import arb

from fpc_verify.kernel import linalg as la
from fpc_verify.kernel.arbmodel import ArbModel
from fpc_verify.kernel.taylor import TM, promote, restrict

#: side that needs a sound bound: "lower" for minima, "upper" for maxima.
SIDES = {
    "detJ_min": "lower",
    "mu_m": "lower",
    "mu_M": "upper",
    "f_m": "lower",
    "f_M": "upper",
    "k_c": "upper",
    "k_c34": "upper",
    "k_F": "upper",
}
MATRIX = {
    "mu_m": ("H", "lower"),
    "mu_M": ("H", "upper"),
    "f_m": ("F", "lower"),
    "f_M": ("F", "upper"),
}


def constant_names(n: int) -> list[str]:
    """The workspace constants of an n-joint robot, in certificate order."""
    return (
        ["detJ_min", "mu_m", "mu_M", "f_m", "f_M", "k_c", "k_c34"]
        + [f"B_g{i + 1}" for i in range(n)]
        + [f"B_J{i + 1}" for i in range(n)]
    )


def side_of(name: str) -> str:
    if name.startswith("B_g") or name.startswith("B_J"):
        return "upper"
    return SIDES[name]


def phi_for(model: ArbModel, name: str, t: float, sign: int = 1, face: int = 0) -> Callable:
    """phi of the claim "``name`` is bounded by ``t``" (see the module table)."""
    T = arb(t)
    if name == "detJ_min":
        s = arb(sign)
        return lambda z: s * model.detJ(z) - T
    if name in MATRIX:
        return lambda z: la.det(_pencil(model, name, z, T))
    if name.startswith("B_g"):
        i = int(name[3:]) - 1
        T2 = T * T
        return lambda z: T2 - model.g(z)[i] ** 2
    if name.startswith("B_J"):
        i = int(name[3:]) - 1

        def phi(z):
            col = [r[i] for r in model.J(z)]
            return T * T - la.dot(col, col)

        return phi
    if name in ("k_c", "k_c34"):  # velocity directions: only these witnesses need the module
        from fpc_verify.kernel.velocity import phi_velocity

        return phi_velocity(model, name, T, face)
    if name == "k_F":
        return lambda z: la.det(_frobenius_matrix(model, z, T))
    raise KeyError(name)


def _pencil(model: ArbModel, name: str, z, T):
    """H - t J^T J (lower) or t J^T J - H (upper), and the same with F (see :data:`MATRIX`)."""
    which, side = MATRIX[name]
    A = (model.H if which == "H" else model.F)(z)
    tJtJ = la.scale(la.gram(model.J(z)), T)
    return _symmetrise(la.sub(A, tJtJ) if side == "lower" else la.sub(tJtJ, A))


def _symmetrise(M):
    n = len(M)
    return [[M[min(i, j)][max(i, j)] for j in range(n)] for i in range(n)]


#: Degree of the Taylor models of T_k(q): the q-part carries most of the cancellation.
TENSOR_DEGREE = 3


def _tensor(model: ArbModel, z):
    """T_k(q) computed on the q coordinates only, then expressed in all box coordinates.

    Cached per q-box: bisecting a velocity coordinate keeps the q-box, so its children reuse it.
    """
    if not isinstance(z[0], TM):
        return model.C_x_tensor(z[: model.n])
    T = _tensor_q(model, restrict(z, model.n, TENSOR_DEGREE))
    return [[[promote(x, z[0]) for x in row] for row in Tk] for Tk in T]


def _tensor_q(model: ArbModel, zq):
    """T_k on position-only Taylor models, cached by (centre, radii) of the position box."""
    key = tuple((x.c0.mid().str(30), r.str(30)) for x, r in zip(zq, zq[0].ctx.radii, strict=True))
    cache = model.__dict__.setdefault("_tensor_cache", {})
    T = cache.get(key)
    if T is None:
        T = model.C_x_tensor(zq)
        if len(cache) > 512:
            cache.pop(next(iter(cache)))
        cache[key] = T
    return T


def _frobenius_matrix(model: ArbModel, z, T):
    """t^2 I - G(q), G_kl = <T_k, T_l>_F: v^T G v = ||C_x(q, v)||_F^2 >= ||C_x(q, v)||_2^2."""
    Tk = _tensor(model, z)
    n = model.n
    G = la.gram(la.transpose([[x for row in M for x in row] for M in Tk]))  # <T_k, T_l>_F
    s = T * T
    return [[(s - G[k][l]) if k == l else -G[k][l] for l in range(n)] for k in range(n)]


def anchor_matrix(model: ArbModel, name: str, t: float, z: list, face: int = 0):
    """The matrix whose positive definiteness at one point completes a determinant test."""
    T = arb(t)
    if name in MATRIX:
        return _pencil(model, name, z, T)
    if name == "k_c34":
        from fpc_verify.kernel.velocity import kc34_matrix

        return kc34_matrix(model, z, T, face)
    if name == "k_F":
        return _frobenius_matrix(model, z, T)
    raise KeyError(name)


def anchor_ok(model: ArbModel, claim: str, t: float, point: list[float]) -> bool:
    """Positive definiteness at the anchor, which with det > 0 on the box gives it everywhere."""
    return la.pd_proved(anchor_matrix(model, claim, t, [arb(x) for x in point], 0))


def domain(name: str, box, face: int = 0) -> list[tuple[float, float]]:
    """The box the prover bisects: q-box, times [-1, 1]^(n-1) for the velocity constants."""
    box = [tuple(map(float, b)) for b in box]
    if name in ("k_c", "k_c34"):
        return box + [(-1.0, 1.0)] * (len(box) - 1)
    return box
