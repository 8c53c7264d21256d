"""The five words of a verdict, kept apart everywhere in fpc-verify.

``proved``
    Exact algebra, a symbolic argument checked by the machine, or a rigorous enclosure (ball
    arithmetic) that covers the whole domain of the claim.
``cited``
    A named theorem of the literature (e.g. LaSalle's invariance principle) applied to hypotheses
    that are other steps; it stands only if every one of those steps is ``proved`` or ``cited``.
``refuted``
    A concrete counterexample exists and is printed in the evidence.
``not refuted``
    Only sampling was done and it found nothing; the evidence says how many samples. A sampled
    estimate is never a proof.
``error``
    The check itself failed (it raised); the message is kept. A crash is never a weak success.
"""

from __future__ import annotations

from dataclasses import dataclass

PROVED = "proved"
CITED = "cited"
REFUTED = "refuted"
NOT_REFUTED = "not refuted"
ERROR = "error"

#: Every allowed status, strongest claim first.
STATUSES: tuple[str, ...] = (PROVED, CITED, REFUTED, NOT_REFUTED, ERROR)


def check_status(status: str) -> str:
    """Return ``status`` unchanged, or raise ``ValueError`` if it is not one of :data:`STATUSES`."""
    if status not in STATUSES:
        raise ValueError(f"status must be one of {STATUSES}, got {status!r}")
    return status


@dataclass(frozen=True)
class Claim:
    """One verdict about one statement.

    Parameters
    ----------
    id
        Stable identifier of the statement, e.g. ``"def1.a"`` or ``"eq8"``.
    status
        One of :data:`STATUSES`.
    evidence
        The argument, the counterexample, or the sample count, in words a user can check.
    cites, uses
        For a ``cited`` claim: the theorem applied (name, and where it is stated) and the ids of
        the claims that are its hypotheses (each ``proved`` or ``cited``).
    """

    id: str
    status: str
    evidence: str
    cites: str = ""
    uses: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        check_status(self.status)

    @property
    def proved(self) -> bool:
        return self.status == PROVED

    @property
    def refuted(self) -> bool:
        return self.status == REFUTED

    def to_dict(self) -> dict:
        out = {"id": self.id, "status": self.status, "evidence": self.evidence}
        if self.cites:
            out |= {"cites": self.cites, "uses": list(self.uses)}
        return out


def conjunction(id: str, claims: list[Claim], what: str) -> Claim:
    """The verdict of "all of ``claims`` hold": refuted if one is, proved if all are.

    ``what`` names the conjunction in the evidence, e.g. ``"sigma is a GSF"``. A failed check
    (``error``) makes the conjunction ``error``; a ``cited`` part makes it ``cited``.
    """
    bad = [c for c in claims if c.status == REFUTED]
    if bad:
        return Claim(id, REFUTED, f"{what} fails: " + "; ".join(f"{c.id} refuted" for c in bad))
    err = [c for c in claims if c.status == ERROR]
    if err:
        return Claim(id, ERROR, f"{what}: check of " + ", ".join(c.id for c in err) + " failed")
    open_ = [c for c in claims if c.status == NOT_REFUTED]
    if open_:
        ids = ", ".join(c.id for c in open_)
        return Claim(id, NOT_REFUTED, f"{what}: {ids} only sampled, not proved")
    ids = ", ".join(c.id for c in claims)
    if any(c.status == CITED for c in claims):
        return Claim(id, CITED, f"{what}: {ids} all proved or cited")
    return Claim(id, PROVED, f"{what}: {ids} all proved")
