"""How a proof step's status follows from the steps it uses (:mod:`fpc_verify.paper.proof`).

Kept apart from :mod:`.status` (the five words and a claim) because only the step engine of
``check-proofs`` and ``certify-gains`` needs it; a recheck of a certificate does not.
"""

from __future__ import annotations

from collections.abc import Iterable

from fpc_verify.kernel.status import CITED, ERROR, NOT_REFUTED, PROVED, REFUTED

#: Statuses a conclusion may rest on.
ESTABLISHED: tuple[str, ...] = (PROVED, CITED)


def established(status: str) -> bool:
    """True for ``proved`` and ``cited``: what a conclusion may rest on."""
    return status in ESTABLISHED


def weakest(statuses: Iterable[str]) -> str | None:
    """The status a step inherits from the steps it uses, or None when all are established.

    ``refuted`` beats ``error`` beats ``not refuted``: a counterexample is decisive, a failed
    check says nothing, and sampling is the weakest claim that is still not a failure.
    """
    found = set(statuses)
    for s in (REFUTED, ERROR, NOT_REFUTED):
        if s in found:
            return s
    return None
