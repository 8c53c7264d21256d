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

The re-check of a saved bound, :func:`fpc_verify.kernel.witness.recheck_bound`, lives in the
trusted kernel: search only proposes.

How a bound is proved: sampling (:mod:`.sampling`) proposes the extreme; the proposal, moved
outward by a small margin, becomes a claim "phi > 0 on the box" (:mod:`.functions`), proved by
Taylor models in arb ball arithmetic over an adaptive bisection (:mod:`.taylor`,
:mod:`.interval`). An SOS certificate (:mod:`.sdp`, cvxpy + clarabel, rounded to rationals and
checked exactly) is an alternative path for the inertia and friction constants of small robots.
"""

from fpc_verify.kernel.bound import Bound
from fpc_verify.search.constants import global_gravity_bounds, workspace_constants

__all__ = ["Bound", "global_gravity_bounds", "workspace_constants"]
