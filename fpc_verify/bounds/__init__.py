"""Sound bounds of the model constants of Properties 2-6 over a workspace box.

Public API
----------
:class:`Bound`
    One constant: sampled estimate, sound lower/upper bounds of the true extreme, status,
    worst configuration, method, witness.
:func:`workspace_constants`
    ``(robot, box, samples=20000, sound=True, progress=None) -> dict[str, Bound]``.
:func:`global_gravity_bounds`
    ``(robot) -> dict[str, Bound]``: B_gi over all of R^n (Property 2 as stated), proved on one
    period when g is 2 pi-periodic in every joint.
:func:`recheck_bound`
    ``(robot, bound_dict, box=None) -> (ok, message)``: re-verify a saved bound from its witness
    with ball or exact arithmetic only.

How a bound is proved: sampling (:mod:`.sampling`) proposes the extreme; the proposal, moved
outward by a small margin, becomes a claim "phi > 0 on the box" (:mod:`.functions`), proved by
Taylor models in arb ball arithmetic over an adaptive bisection (:mod:`.taylor`,
:mod:`.interval`). An SOS certificate (:mod:`.sdp`, cvxpy + clarabel, rounded to rationals and
checked exactly) is an alternative path for the inertia and friction constants of small robots.
"""

from .bound import Bound
from .constants import global_gravity_bounds, workspace_constants
from .witness import recheck_bound

__all__ = ["Bound", "global_gravity_bounds", "recheck_bound", "workspace_constants"]
