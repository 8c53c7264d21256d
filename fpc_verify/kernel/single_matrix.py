"""The single-matrix bounds of :mod:`fpc_verify.search.single_matrix`, checked in arb.

Trusted half: Q(eps), (31), the centred 2x2, their closed forms, and :func:`verify` (Sylvester's
criterion in ball arithmetic at a given eps and alpha, with the sound worst-case ends of the
constants). The untrusted half (cvxpy + Clarabel propose eps and alpha) stays in search.
"""

from __future__ import annotations

from dataclasses import dataclass

from flint import arb

from fpc_verify.kernel.arb import Enclosure
from fpc_verify.kernel.linalg import pd_proved
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED

#: Constants of the decrease and positivity bounds, as balls on their safe side.
KEYS = ("kappa", "beta_d", "f_m", "f_M", "beta_M", "mu_m", "mu_M", "beta_F", "beta_P")


def Q_matrix(eps, c: dict):
    """Q(eps) of the single-matrix decrease bound (see module docstring)."""
    k, bd, fm, fM, bM = c["kappa"], c["beta_d"], c["f_m"], c["f_M"], c["beta_M"]
    return [
        [eps, -eps * k / 2, -eps * fM / 2],
        [-eps * k / 2, k * bd, -k / 2],
        [-eps * fM / 2, -k / 2, fm - eps * bM],
    ]


def W1_matrix(eps, alpha, c: dict):
    """The paper's positivity matrix (31) (= A of (62))."""
    mM, mm = c["mu_M"], c["mu_m"]
    return [
        [alpha / c["beta_F"], -eps * mM, 0 * eps],
        [-eps * mM, mm, -eps * mM],
        [0 * eps, -eps * mM, alpha / c["beta_P"]],
    ]


def W1c_matrix(eps, alpha, c: dict):
    """Positivity matrix of the equilibrium-centred V, in (||s_F + s_P||, ||xdot||)."""
    return [[alpha / (c["beta_F"] + c["beta_P"]), -eps * c["mu_M"]], [-eps * c["mu_M"], c["mu_m"]]]


def eps_Q_closed(c: dict) -> arb | None:
    """Enclosure of sup{eps > 0 : Q(eps) > 0}: the smallest positive root of det Q(eps)/eps.

    det Q / eps = c0 + c1 eps + c2 eps^2 with c0 = K f_m - kappa^2/4 (K = kappa beta_d),
    c1 = -(K beta_M + kappa^2 (f_m + f_M)/4 + K f_M^2/4), c2 = kappa^2 beta_M / 4. ``None`` when
    c0 is not proved > 0 (then no eps > 0 is proved admissible).
    """
    k, bd, fm, fM, bM = (c[key] for key in ("kappa", "beta_d", "f_m", "f_M", "beta_M"))
    K = k * bd
    c0 = K * fm - k * k / 4
    c1 = -(K * bM + k * k * (fm + fM) / 4 + K * fM * fM / 4)
    c2 = k * k * bM / 4
    if not c0 > 0:
        return None
    disc = c1 * c1 - 4 * c0 * c2
    return 2 * c0 / (-c1 + disc.sqrt())  # the smaller root, without cancellation


def eps_1(c: dict) -> arb:
    """(19) = (67) with alpha -> 1: sqrt(mu_m / (mu_M^2 (beta_F + beta_P)))."""
    return (c["mu_m"] / (c["mu_M"] ** 2 * (c["beta_F"] + c["beta_P"]))).sqrt()


@dataclass(frozen=True)
class SdpResult:
    """The single-matrix bound: verified eps_0 and alpha_0, the solver's eps*, closed forms."""

    status: str
    eps: float | None  # eps_M_sdp: every eps in (0, eps] is proved admissible
    alpha: float | None
    eps_solver: float | None
    eps_sup: Enclosure | None  # closed form of min(eps_1, eps_Q)
    eps_Q: Enclosure | None
    evidence: str

    def to_dict(self) -> dict:
        return {
            "status": self.status,
            "eps_M_sdp": self.eps,
            "alpha": self.alpha,
            "eps_solver": self.eps_solver,
            "eps_sup": None if self.eps_sup is None else self.eps_sup.to_dict(),
            "eps_Q": None if self.eps_Q is None else self.eps_Q.to_dict(),
            "evidence": self.evidence,
        }


def verify(eps: float, alpha: float, c: dict) -> tuple[bool, str]:
    """Exact re-check (no solver): Q(eps), W1(eps, alpha), W1c(eps, alpha) > 0 and alpha < 1."""
    e, a = arb(eps), arb(alpha)
    parts = [
        ("Q(eps)", pd_proved(Q_matrix(e, c))),
        ("W1 (31)", pd_proved(W1_matrix(e, a, c))),
        ("W1c", pd_proved(W1c_matrix(e, a, c))),
        ("0 < alpha < 1", 0 < alpha < 1),
        ("eps > 0", eps > 0),
    ]
    bad = [n for n, ok in parts if not ok]
    if bad:
        return False, "not proved: " + ", ".join(bad)
    return True, (
        f"Sylvester minors > 0 in ball arithmetic at eps = {eps:.6g}, alpha = {alpha:.6g} "
        "for Q, (31) and the centred 2x2"
    )


def _evidence(eps_solver: float | None, ev: str, sup: Enclosure) -> str:
    note = (
        "solver gave no solution; closed form used as the candidate"
        if eps_solver is None
        else f"Clarabel eps* = {eps_solver:.9g}"
    )
    return f"{note}; {ev}; closed form sup eps in [{sup.lower:.9g}, {sup.upper:.9g}]"


def closed_forms(c: dict, c_attained: dict | None = None):
    """(sup, eps_Q) enclosures, or a final :class:`SdpResult` when (25') is not proved.

    ``c`` holds the sound worst-case ends (balls); ``c_attained`` the attained ends, used only
    to say ``refuted`` when even those fail (25').
    """
    e1 = eps_1(c)
    eQ = eps_Q_closed(c)
    if eQ is None:
        status, why = NOT_REFUTED, "not proved"
        if c_attained is not None:
            ca = c_attained
            c0 = ca["kappa"] * ca["beta_d"] * ca["f_m"] - ca["kappa"] ** 2 / 4
            if c0 <= 0:
                status, why = REFUTED, "refuted at the attained constants"
        ev = f"Q(eps) > 0 for small eps needs beta_d f_m > kappa/4 (25'): {why}"
        return SdpResult(status, None, None, None, None, None, ev)
    return Enclosure.of(e1.min(eQ)), Enclosure.of(eQ)


def recheck(c: dict, c_attained: dict | None, given: dict) -> SdpResult:
    """Re-verify a saved :meth:`SdpResult.to_dict` (its eps and alpha): no solver runs."""
    forms = closed_forms(c, c_attained)
    if isinstance(forms, SdpResult):
        return forms
    sup, encQ = forms
    eps_star = given.get("eps_solver")
    eps0, alpha = given.get("eps_M_sdp"), given.get("alpha")
    ok, ev = False, "no candidate eps verified in ball arithmetic"
    if eps0 is not None and alpha is not None:
        ok, ev = verify(float(eps0), float(alpha), c)
    ev = _evidence(eps_star, ("verified: " if ok else "") + ev, sup)
    if not ok:
        return SdpResult(NOT_REFUTED, None, None, eps_star, sup, encQ, ev)
    return SdpResult(PROVED, eps0, alpha, eps_star, sup, encQ, ev)
