"""What only a plane contact (``environment.kind = "plane"``) needs of the certificate.

Assumption 2 refuted (K_e = k n n^T is rank one), the conditions a plane leaves unevaluated,
the plane's force law over x balls, and its wording in the statement. Imported lazily by
:mod:`fpc_verify.paper.conditions`, :mod:`fpc_verify.paper.env_range` and
:mod:`fpc_verify.paper.statement`, so a spring certificate's recheck does not load it.
"""

from __future__ import annotations

from flint import arb

from fpc_verify.kernel.arb import ball
from fpc_verify.kernel.status import REFUTED
from fpc_verify.paper.conditions import Condition

#: The statement's sentence on (41) for a plane (:func:`fpc_verify.paper.statement.statement`).
SEC4_TEXT = (
    "(41) holds for the plane independently of Proposition 1: the torque bound "
    "does not need Assumption 2."
)
NOT_EVALUATED = [
    "(17), (18), (18'), beta_F (23), beta_M (26), eps_1, eps_3, eps_4: need the "
    "k_ej of the spring (4); the plane has none (Assumption 2 fails)"
]


def environment_text(env) -> str:
    """The plane contact in the statement's words."""
    return (
        f"a plane contact (normal {[round(v, 4) for v in env.normal]}, stiffness "
        f"{env.stiffness:g} N/m)"
    )


def assumption_2(env, title: str) -> Condition:
    """A2 on a plane: refuted, with the rank-one stiffness matrix as the evidence."""
    K = [[round(v, 3) + 0.0 for v in r] for r in env.stiffness_matrix()]
    ev = (
        f"plane contact: K_e = k n n^T = {K} N/m is rank one (eigenvalues 0 and k), not "
        "diagonal positive definite; Proposition 1 assumes the spring (4)"
    )
    return Condition("A2", title, 0.0, 0.0, 0.0, 0.0, False, REFUTED, ev, "prop1")


def force_law(env):
    """``|f_ej| = k depth |n_j|`` with depth = max(0, -n.(x - p)), as a function of x balls."""
    n = [ball(v) for v in env.normal]
    p = [ball(v) for v in env.point]
    k = ball(env.stiffness)

    def plane(x):
        s = sum(((xj - pj) * nj for xj, pj, nj in zip(x, p, n, strict=True)), arb(0))
        depth = (-s).max(arb(0))
        return [k * depth * abs(nj) for nj in n]

    return plane
