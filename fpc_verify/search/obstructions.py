"""Other equilibria of the loop in a joint box: why a level-set argument cannot conclude.

Every equilibrium of the repaired loops (Propositions 1', 1'') at rest is a critical point of
q -> U(z(q)): grad_q U = J(q)^T R^T St(z(q)) = 0. Besides q* (St = 0, J nonsingular) that means
another preimage of z* in the box, or a singular configuration where St(z(q)) lies in the left
null space of J. Any such point whose storage U - U* lies below V(0) sits in the sublevel set
the argument needs to be a single basin, so "V(0) < l*(Q)" can only fail there: each point
found is a concrete obstruction, printed with its storage.

Untrusted search (scipy least squares from a grid of starts); every storage value printed is a
ball-arithmetic enclosure at the point found.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from flint import arb

from fpc_verify.kernel.arb import hi_float, lo_float


@dataclass(frozen=True)
class Obstruction:
    """A critical point of U(z(q)) in the box other than q*."""

    q: tuple[float, ...]  # rad
    kind: str  # "singular" or "another preimage of z*"
    det_J: float
    storage: tuple[float, float]  # U - U* enclosure

    def to_dict(self) -> dict:
        return {
            "q_rad": list(self.q),
            "kind": self.kind,
            "det_J": self.det_J,
            "storage": {"lower": self.storage[0], "upper": self.storage[1]},
        }


def critical_points(
    axes, R, kin_float, z_of_point, z_star, box, q_star, starts: int = 9, below: float | None = None
) -> list[Obstruction]:
    """Critical points of U(z(q)) in ``box`` other than ``q_star``; with ``below``, only those
    whose storage can be below it.

    ``R``: the wall-frame rotation as floats (identity for Proposition 1'); ``kin_float``: an
    object with ``x(q)`` and ``J(q)`` in floats (the search's model).
    """
    from scipy.optimize import least_squares

    R = np.asarray(R, dtype=float)
    lo = np.array([a for a, _ in box])
    hi = np.array([b for _, b in box])

    def residual(q):
        z = R @ kin_float.x(q)
        st = np.array([float(ax.st(arb(float(v))).mid()) for ax, v in zip(axes, z, strict=True)])
        return kin_float.J(q).T @ (R.T @ st)

    grids = np.meshgrid(*[np.linspace(a, b, starts) for a, b in box], indexing="ij")
    found: list[np.ndarray] = []
    for q0 in np.stack([g.ravel() for g in grids], axis=1):
        sol = least_squares(residual, q0, bounds=(lo, hi), xtol=1e-14, ftol=1e-14, gtol=1e-14)
        if np.linalg.norm(sol.fun) > 1e-8:
            continue
        q = sol.x
        if np.linalg.norm(q - np.asarray(q_star)) < 1e-5:
            continue
        if any(np.linalg.norm(q - f) < 1e-5 for f in found):
            continue
        found.append(q)
    out = []
    from fpc_verify.paper.level_sets import u_minus_ustar

    for q in found:
        d = float(np.linalg.det(kin_float.J(q)))
        s = u_minus_ustar(axes, z_of_point, z_star, list(q))
        enc = (lo_float(s), hi_float(s))
        if below is not None and enc[0] >= below:
            continue
        kind = "singular" if abs(d) < 1e-6 else "another preimage of z*"
        out.append(Obstruction(tuple(float(v) for v in q), kind, d, enc))
    return out
