"""The :class:`Bound` record: one workspace constant, sampled and (maybe) soundly bounded."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from fpc_verify.kernel.functions import constant_names  # noqa: F401 (re-exported)
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED

__all__ = ["Bound", "PROVED", "REFUTED", "NOT_REFUTED", "constant_names"]


@dataclass(frozen=True)
class Bound:
    """A constant of Properties 2-6 over a workspace box.

    Attributes
    ----------
    name
        ``"mu_m"``, ``"mu_M"``, ``"k_c"``, ``"k_c34"``, ``"f_m"``, ``"f_M"``, ``"B_g1"`` ..
        ``"B_gn"``, ``"B_J1"`` .. ``"B_Jn"`` or ``"detJ_min"``.
    sampled
        The worst value found by sampling and local refinement: an estimate, never a bound.
    lower, upper
        Sound bounds of the true extreme over the box (``None`` where nothing is proved). One
        side comes from a certificate over the whole box (``witness``), the other from a
        rigorous evaluation at ``worst_q`` (the extreme is at least as bad as any point).
    status
        ``"proved"`` if the side that matters (``side``) is proved; ``"refuted"`` if a
        configuration is shown to break the property the constant stands for (e.g.
        lambda_min(H_x) <= 0 for mu_m); otherwise ``"not refuted"``.
    side
        ``"lower"`` for mu_m, f_m, detJ_min (a sound lower bound is what the proof needs),
        ``"upper"`` for the others.
    worst_q
        Configuration (rad) of the sampled extreme.
    method
        How the sound side was obtained, e.g. ``"arb Taylor subdivision (37 boxes)"``.
    witness
        JSON-serialisable data from which :func:`~fpc_verify.search.recheck_bound` re-proves
        the bound with ball or exact arithmetic only (no solver, no sampling).
    """

    name: str
    sampled: float
    lower: float | None
    upper: float | None
    status: str
    side: str
    worst_q: tuple[float, ...]
    method: str
    witness: dict = field(default_factory=dict)

    @property
    def proved(self) -> bool:
        return self.status == PROVED

    @property
    def value(self) -> float | None:
        """The sound bound on the side that matters (``None`` if not proved)."""
        return self.lower if self.side == "lower" else self.upper

    def to_dict(self) -> dict:
        d = asdict(self)
        d["worst_q"] = list(self.worst_q)
        for k in ("sampled", "lower", "upper"):
            if isinstance(d[k], float) and not math.isfinite(d[k]):
                d[k] = None
        return d

    @classmethod
    def from_dict(cls, d: dict) -> Bound:
        return cls(
            name=d["name"],
            sampled=d["sampled"],
            lower=d.get("lower"),
            upper=d.get("upper"),
            status=d["status"],
            side=d["side"],
            worst_q=tuple(d.get("worst_q", ())),
            method=d.get("method", ""),
            witness=d.get("witness", {}),
        )
