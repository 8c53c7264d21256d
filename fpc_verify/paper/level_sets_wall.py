"""The wall frame of Proposition 1'': z = R x with R's rows (t, n), and the axes read in it.

Only plane scenarios with ``controller.frame = "wall"`` need it; their callers
(:func:`fpc_verify.paper.end_to_end.evaluate`) import it only then.
"""

from __future__ import annotations

from flint import arb

from fpc_verify.kernel.arb import ball
from fpc_verify.paper.level_sets import _L, Axis, Sat, _pieces, saturation, world_maps


class WallAxis(Axis):
    """An axis against a unilateral wall at c: g(r) = k min(0, r - c)."""

    def g(self, r: arb) -> arb:
        return self.k * (r - self.c).min(arb(0))

    def phi(self, r: arb) -> arb:
        c, free = self.c, self.sF.value(-self.kF * self.fd)
        inside = lambda z: self._position_part(z) + self._contact_part(self.k * (z - c))  # noqa: E731
        outside = lambda z: self._position_part(z) + free * (z - c)  # noqa: E731
        return _pieces(r, [(None, c, inside), (c, None, outside)])


class FreeAxis(Axis):
    """An axis without contact (g = 0); c is its reference point."""

    def g(self, r: arb) -> arb:
        return 0 * r

    def phi(self, r: arb) -> arb:
        return self.sF.value(-self.kF * self.fd) * (r - self.c) + self._position_part(r)


def wall_frame(normal) -> list[list[arb]]:
    """R with rows (t, n): n the plane's outward normal, t = (-n_2, n_1) (planar tasks)."""
    if len(normal) != 2:
        raise ValueError("the wall frame is built for planar tasks (m = 2) only")
    n1, n2 = (ball(v) for v in normal)
    return [[-n2, n1], [n1, n2]]


def wall_axes(sc, psi_is_sE: bool = True) -> list[Axis]:
    """The axes of Proposition 1'' for a plane, with the gains read per wall-frame axis
    (tangential, then normal): z = R x, z_d = R x_d, f_dz = R f_d, the wall at z_n = n . p."""
    g, env, t = sc.gains, sc.environment, sc.targets
    sat = g.saturation
    R = wall_frame(env.normal)
    rot = lambda v: [sum((R[i][k] * ball(v[k]) for k in range(2)), arb(0)) for i in range(2)]  # noqa: E731
    zd, fd, p = rot(t.x_d), rot(t.f_d_eq1), rot(env.point)
    k = ball(env.stiffness)
    out = []
    for j, kind in enumerate(("free", "wall")):
        out.append(
            (FreeAxis if kind == "free" else WallAxis)(
                kind,
                k,
                p[j] if kind == "wall" else zd[j],
                ball(g.K_F[j]),
                fd[j],
                ball(g.K_P[j]),
                zd[j],
                saturation(sat["F"], _L(g.L_F, j), g.M_F[j]),
                saturation(sat["P"], _L(g.L_P, j), g.M_P[j]),
                saturation(sat["E"], _L(g.L_E, j), g.M_E[j]) if psi_is_sE else Sat("identity"),
            )
        )
    return out


def wall_maps(robot, normal):
    """z = R x(q) over a box and at a point."""
    z_box, z_pt = world_maps(robot)
    R = wall_frame(normal)

    def rot(x):
        return [sum((R[i][k] * x[k] for k in range(2)), arb(0)) for i in range(2)]

    return (lambda box: rot(z_box(box))), (lambda q: rot(z_pt(q)))
