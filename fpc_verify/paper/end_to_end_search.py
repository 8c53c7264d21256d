"""The searches of the end-to-end statement (certify only; a recheck re-verifies stored boxes).

q* by Newton then Krawczyk, det J != 0 on W by subdivision when the certificate has not proved
it, and the obstructions (critical points of the storage below V(0)): untrusted output that is
printed as reasons and never decides a verdict. :func:`evaluate` is the searching end-to-end
check; :func:`fpc_verify.paper.end_to_end.evaluate` alone re-verifies stored witnesses.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp


def evaluate(sc, frame: str, u_M_lower, q_guess=None, obstruction_starts: int = 7, *, det_J=None):
    """:func:`fpc_verify.paper.end_to_end.evaluate` with the searches: det J != 0 on W by
    subdivision unless ``det_J`` is given, q* by Newton from ``q_guess`` (else q(0), the centre
    of W), and the obstructions from a grid of ``obstruction_starts`` starts per joint."""
    from flint import ctx

    from fpc_verify.paper import end_to_end

    if det_J is None:
        with ctx.workprec(end_to_end.PREC):
            det_J = det_nonzero(sc.robot, list(sc.workspace))
    return end_to_end.evaluate(
        sc, frame, u_M_lower, det_J, search=Search(q_guess, obstruction_starts)
    )


@dataclass(frozen=True)
class Search:
    """The searches :func:`fpc_verify.paper.end_to_end.evaluate` runs in certify mode."""

    q_guess: object = None
    starts: int = 7

    def q_star(self, sc, x_star):
        return q_star_search(sc, x_star, self.q_guess)

    def obstructions(self, sc, axes, R, z_pt, zs, W, q_star, V0) -> tuple[dict, ...]:
        return obstructions_of(sc, axes, R, z_pt, zs, W, q_star, self.q_guess, V0, self.starts)


def det_nonzero(robot, box) -> tuple[str, str]:
    """(status, evidence) of det J != 0 on ``box``, proved by subdivision of the task model."""
    from fpc_verify.model.symbolic import JointModel, TaskModel
    from fpc_verify.paper.robot_checks import prove_nonzero

    sub = robot.substituted()
    tm = TaskModel(JointModel(sub))
    status, evidence, _ = prove_nonzero(sp.expand(tm.detJ), list(sub.q), box)
    return status, evidence


def guesses(sc, q_guess=None) -> list:
    """Newton's starts for q*: the caller's guess, else q(0) and the centre of W."""
    return [q_guess] if q_guess is not None else [sc.q0, [0.5 * (a + b) for a, b in sc.workspace]]


def q_star_search(sc, x_star, q_guess=None):
    """A Krawczyk box (q~, r) of a preimage of x* from the first guess that converges, or None."""
    from fpc_verify.paper.local_stability import locate_q_star  # Newton, then Krawczyk

    for guess in guesses(sc, q_guess):
        found = locate_q_star(sc, x_star, guess)
        if found is not None:
            return found
    return None


def obstructions_of(sc, axes, R, z_pt, zs, W, q_star, q_guess, V0, starts) -> tuple[dict, ...]:
    """Critical points of U(z(q)) in W other than q*, with storage below V(0) (a search)."""
    from fpc_verify.paper.equilibrium import _FloatKinematics
    from fpc_verify.search.obstructions import critical_points

    Rf = [[float(v.mid()) for v in row] for row in R]
    qs = [0.5 * (a + b_) for a, b_ in q_star] if q_star else list(guesses(sc, q_guess)[0])
    # a grid of starts: 6 x 6 for two joints, 3^3 for three, 2^n beyond
    starts = min(starts, max(2, round(32 ** (1 / len(W)))))
    obs = critical_points(
        axes, Rf, _FloatKinematics(sc.robot), z_pt, zs, W, qs, starts=starts, below=V0
    )
    return tuple(o.to_dict() for o in obs)
