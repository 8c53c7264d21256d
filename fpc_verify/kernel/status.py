"""The three words of a verdict, kept apart everywhere in fpc-verify.

``proved``
    Exact algebra, a symbolic argument, or a rigorous enclosure (ball arithmetic) that covers
    the whole domain of the claim.
``refuted``
    A concrete counterexample exists and is printed in the evidence.
``not refuted``
    Only sampling was done and it found nothing; the evidence says how many samples. A sampled
    estimate is never a proof.
"""

from __future__ import annotations

from dataclasses import dataclass

PROVED = "proved"
REFUTED = "refuted"
NOT_REFUTED = "not refuted"

#: Every allowed status, strongest claim first.
STATUSES: tuple[str, ...] = (PROVED, REFUTED, NOT_REFUTED)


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
        :data:`PROVED`, :data:`REFUTED` or :data:`NOT_REFUTED`.
    evidence
        The argument, the counterexample, or the sample count, in words a user can check.
    """

    id: str
    status: str
    evidence: str

    def __post_init__(self) -> None:
        check_status(self.status)

    @property
    def proved(self) -> bool:
        return self.status == PROVED

    @property
    def refuted(self) -> bool:
        return self.status == REFUTED

    def to_dict(self) -> dict[str, str]:
        return {"id": self.id, "status": self.status, "evidence": self.evidence}


def conjunction(id: str, claims: list[Claim], what: str) -> Claim:
    """The verdict of "all of ``claims`` hold": refuted if one is, proved if all are.

    ``what`` names the conjunction in the evidence, e.g. ``"sigma is a GSF"``.
    """
    bad = [c for c in claims if c.status == REFUTED]
    if bad:
        return Claim(id, REFUTED, f"{what} fails: " + "; ".join(f"{c.id} refuted" for c in bad))
    open_ = [c for c in claims if c.status == NOT_REFUTED]
    if open_:
        ids = ", ".join(c.id for c in open_)
        return Claim(id, NOT_REFUTED, f"{what}: {ids} only sampled, not proved")
    ids = ", ".join(c.id for c in claims)
    return Claim(id, PROVED, f"{what}: {ids} all proved")
