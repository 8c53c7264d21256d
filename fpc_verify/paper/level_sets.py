"""The storage U of Propositions 1' and 1'' per axis, and the level l*(Q) of a joint box.

Both repaired statements (:mod:`fpc_verify.paper.proofs.proposition1_prime`,
:mod:`fpc_verify.paper.proofs.proposition1_wall`) store position and force in

    U(z) = sum_j Phi_j(z_j) - Phi_j(z_j*),    Phi_j(r) = int_{c_j}^r St_j,

with one scalar field per (world or wall-frame) axis,

    St_j(r) = sigma_Fj(k_Fj (g_j(r) - f_dj)) + sigma_Pj(k_Pj (r - z_dj)) + g_j(r) - psi_j(g_j(r)),

g_j the environment force on that axis: a bilateral spring k (r - c), a unilateral wall
k min(0, r - c), or nothing (free axis). Phi_j has a closed form through the primitives of the
saturations, evaluated here in ball arithmetic. St_j is increasing, so Phi_j is convex with its
minimum at the root z_j*: over an interval its range is [Phi_j(clamp(z_j*)), max at an end].

:func:`level_lower_bound` bounds l*(Q) = min over the boundary of Q of U(z(q)) - U* from below
by branch and bound over the faces of the box (rigorous: every leaf's bound is an enclosure),
and :func:`u_minus_ustar` bounds V(0) = U(z(q0)) - U* + W(theta0) from above at a start at rest
(where W(theta0) = 0). Together they decide the regional claim "V(0) < l*(Q)". The wall and
free axes of Proposition 1'' are in :mod:`fpc_verify.paper.level_sets_wall`.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from flint import arb

from fpc_verify.kernel.arb import ball, hi_float, interval, lo_float

# -- saturations and their primitives in ball arithmetic ------------------------------------------


def _pieces(y: arb, pieces) -> arb:
    """Evaluate a piecewise function on a ball: each piece on its part of y, then the union."""
    out = None
    for lo, hi, f in pieces:
        a = y.lower() if lo is None else y.lower().max(lo)
        b = y.upper() if hi is None else y.upper().min(hi)
        if a > b:
            continue
        v = f(a.union(b))
        out = v if out is None else out.union(v)
    return out


@dataclass(frozen=True)
class Sat:
    """One saturation of the file: ``kind`` sigma_s (45)-(46) or sigma_h (44), or identity."""

    kind: str
    L: arb | None = None
    M: arb | None = None
    L_exact: object = None  # the numbers as written, for the compiled sigma
    M_exact: object = None

    def value(self, y: arb) -> arb:
        """sigma(y), compiled from the one definition (``kernel.arb.saturation_arb``)."""
        if self.kind == "identity":
            return y
        from fpc_verify.kernel.arb import saturation_arb

        return saturation_arb(self.kind, self.L_exact, self.M_exact)[0](y)

    def primitive(self, y: arb) -> arb:
        """int_0^y sigma(r) dr."""
        if self.kind == "identity":
            return y * y / 2
        L, M = self.L, self.M
        if self.kind == "sigma_h":
            far = lambda z: M * abs(z) - M * M / 2  # noqa: E731
            return _pieces(y, [(None, -M, far), (-M, M, lambda z: z * z / 2), (M, None, far)])

        def far_s(z):
            a = abs(z) - L
            return L * L / 2 + L * a + (M - L) ** 2 * (a / (M - L)).cosh().log()

        return _pieces(y, [(None, -L, far_s), (-L, L, lambda z: z * z / 2), (L, None, far_s)])


def saturation(kind: str, L=None, M=None) -> Sat:
    """A :class:`Sat` from the scenario's numbers, each a ball (``kernel.arb.ball``)."""
    if kind == "sigma_h":
        L = M  # (44) is linear on |x| <= M
    return Sat(kind, None if L is None else ball(L), None if M is None else ball(M), L, M)


# -- one axis -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Axis:
    """St_j and Phi_j of one axis against a bilateral spring (``env`` "spring"); the wall and
    free axes of Proposition 1'' are the subclasses of :mod:`fpc_verify.paper.level_sets_wall`."""

    env: str
    k: arb  # environment stiffness on the axis (unused for "free")
    c: arb  # spring rest position, wall position, or the reference point of a free axis
    kF: arb
    fd: arb
    kP: arb
    zd: arb
    sF: Sat
    sP: Sat
    psi: Sat  # the controller's force term: identity or s_E

    def g(self, r: arb) -> arb:
        return self.k * (r - self.c)

    def st(self, r: arb) -> arb:
        g = self.g(r)
        return (
            self.sF.value(self.kF * (g - self.fd))
            + self.sP.value(self.kP * (r - self.zd))
            + (g - self.psi.value(g))
        )

    def phi(self, r: arb) -> arb:
        """int_c^r St(s) ds in closed form (c: the axis' reference point)."""
        return self._position_part(r) + self._contact_part(self.k * (r - self.c))

    def _position_part(self, r: arb) -> arb:
        kP, zd = self.kP, self.zd
        return (self.sP.primitive(kP * (r - zd)) - self.sP.primitive(kP * (self.c - zd))) / kP

    def _contact_part(self, y: arb) -> arb:
        """int over the contact of sigma_F(k_F (g - f_d)) + g - psi(g), with g = y (dg = k dr)."""
        kF, fd, k = self.kF, self.fd, self.k
        force = (self.sF.primitive(kF * (y - fd)) - self.sF.primitive(-kF * fd)) / (k * kF)
        return force + (y * y / 2 - self.psi.primitive(y)) / k

    def root(self, lo: float, hi: float, iters: int = 200) -> arb | None:
        """The root z* of St, enclosed by bisection with signs certified in ball arithmetic."""
        a, b = lo, hi
        if not (self.st(arb(a)) < 0 and self.st(arb(b)) > 0):
            return None
        for _ in range(iters):
            mid = 0.5 * (a + b)
            if mid in (a, b):
                break
            s = self.st(arb(mid))
            if s < 0:
                a = mid
            elif s > 0:
                b = mid
            else:
                break
        return interval(a, b)

    def phi_range(self, z: arb, z_star: arb) -> arb:
        """An enclosure of Phi over the interval z (Phi convex with its minimum at z*)."""
        lo, hi = z.lower(), z.upper()
        zs_lo, zs_hi = z_star.lower(), z_star.upper()
        if hi < zs_lo:  # decreasing part
            low = self.phi(hi)
        elif lo > zs_hi:  # increasing part
            low = self.phi(lo)
        else:
            low = self.phi_min(z_star)
        high = self.phi(lo).union(self.phi(hi))
        return low.lower().union(high.upper())

    def phi_min(self, z_star: arb) -> arb:
        """A lower bound of Phi(z*) (as a ball whose lower end is valid), by convexity:
        Phi(z*) >= Phi(a) + St(a) (b - a) for z* in [a, b] with St(a) < 0."""
        a, b = z_star.lower(), z_star.upper()
        return (self.phi(a) + self.st(a) * (b - a)).lower().union(self.phi(a).upper())


# -- the level over a joint box -----------------------------------------------------------------


def _u_range(axes, z_of_box, z_star, box) -> arb:
    """U(z) - U* over a box; its lower end is a valid lower bound (U* <= Phi at any point)."""
    z = z_of_box(box)
    total = arb(0)
    for ax, zj, zs in zip(axes, z, z_star, strict=True):
        total = total + ax.phi_range(zj, zs) - ax.phi(zs.mid()).upper()
    return total


def u_minus_ustar(axes, z_of_point, z_star, q: Sequence[float]) -> arb:
    """U(z(q)) - U* at one configuration (U* bounded below, so this is an upper enclosure)."""
    z = z_of_point([arb(v) for v in q])
    total = arb(0)
    for ax, zj, zs in zip(axes, z, z_star, strict=True):
        total = total + ax.phi(zj) - ax.phi_min(zs)
    return total


def level_lower_bound(
    axes: Sequence[Axis],
    z_of_box: Callable[[list[tuple[float, float]]], list[arb]],
    z_of_point: Callable[[list[arb]], list[arb]],
    z_star: Sequence[arb],
    box: Sequence[tuple[float, float]],
    budget: int = 4000,
    rel_tol: float = 1e-3,
) -> dict:
    """Rigorous lower bound of min over the faces of ``box`` of U(z(q)) - U*: ``lower`` (the
    rigorous end), ``upper``, ``where_rad`` and ``face`` (the best evaluated point), ``boxes``.

    Branch and bound: each face is split along its widest side until the smallest leaf bound is
    within ``rel_tol`` of the best evaluated point, or the budget of boxes is spent. The returned
    lower bound is the minimum of the leaf bounds, each a ball-arithmetic enclosure.
    """
    heap: list = []
    best_up, best_at, best_face, count = float("inf"), [], "", 0
    n = len(box)
    for i in range(n):
        for side, v in (("lower", box[i][0]), ("upper", box[i][1])):
            face = [tuple(b) for b in box]
            face[i] = (v, v)
            name = f"q{i + 1} = {side} bound"
            lb = lo_float(_u_range(axes, z_of_box, z_star, face))
            heapq.heappush(heap, (lb, count, face, name))
            count += 1
    while heap:
        lb, _, face, name = heap[0]
        mid = [0.5 * (a + b) for a, b in face]
        up = hi_float(u_minus_ustar(axes, z_of_point, z_star, mid))
        if up < best_up:
            best_up, best_at, best_face = up, mid, name
        if best_up - lb <= rel_tol * max(abs(best_up), 1e-12) or count >= budget:
            break
        heapq.heappop(heap)
        widths = [b - a for a, b in face]
        k = max(range(n), key=lambda j: widths[j])
        a, b = face[k]
        for part in ((a, 0.5 * (a + b)), (0.5 * (a + b), b)):
            sub = list(face)
            sub[k] = part
            slb = lo_float(_u_range(axes, z_of_box, z_star, sub))
            heapq.heappush(heap, (slb, count, sub, name))
            count += 1
    low = min(h[0] for h in heap) if heap else best_up
    return {"lower": low, "upper": best_up, "where_rad": best_at, "face": best_face, "boxes": count}


# -- from a scenario ----------------------------------------------------------------------------


def _L(L, j):
    return None if L is None else L[j]  # sigma_h terms have no L (None for the whole vector)


def spring_axes(sc, psi_is_sE: bool = True) -> list[Axis]:
    """The axes of Proposition 1' for a spring scenario (world frame, bilateral contact)."""
    g, env, t = sc.gains, sc.environment, sc.targets
    sat = g.saturation
    out = []
    for j in range(sc.m):
        out.append(
            Axis(
                "spring",
                ball(env.K_e[j]),
                ball(env.x_e[j]),
                ball(g.K_F[j]),
                ball(t.f_d_eq1[j]),
                ball(g.K_P[j]),
                ball(t.x_d[j]),
                saturation(sat["F"], _L(g.L_F, j), g.M_F[j]),
                saturation(sat["P"], _L(g.L_P, j), g.M_P[j]),
                saturation(sat["E"], _L(g.L_E, j), g.M_E[j]) if psi_is_sE else Sat("identity"),
            )
        )
    return out


def world_maps(robot):
    """z = x(q): enclosures over a box and at a point (ball arithmetic)."""
    from fpc_verify.paper.env_range import BoxKinematics

    kin = BoxKinematics(robot)
    return (lambda box: kin.x_box([a for a, _ in box], [b for _, b in box])), kin.x
