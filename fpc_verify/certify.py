"""``certify-gains`` for one scenario: the workspace constants, the evaluation, the repairs.

:func:`certify_scenario` searches the workspace constants (:mod:`fpc_verify.search`), evaluates
Proposition 1 and section 4 with :func:`certify` (:mod:`fpc_verify.paper.certificate`, the part
``recheck`` also runs, re-exported here with :class:`Certificate` and :class:`Condition`), lists
the corrections this run's proof steps confirmed, and proposes repairs. A refuted condition is a
sufficient condition that fails here; it is not a proof of instability (Remark 1).

Corrections to the paper used here (each found by computation, see ``proofs/``):

* (26): Property 5's k_c bounds ||C_x(q, v) v||, but (34) needs |v^T C_x(q, v) s| <= k ||v||^2
  ||s||, i.e. ||C_x(q, v)^T v||; we use k_c34 >= ||C_x(q, v)||_2 / ||v||, which implies it.
* (27): V is centred at the equilibrium (17): P(x_bar) - P(x_bar*), P = int s_F^T K_e^-1 +
  int s_P^T (needs K_e diagonal PD). Its gradient s_F + s_P is (beta_F + beta_P)-Lipschitz, so the
  3x3 (31) becomes a 2x2 in (||s_F + s_P||, ||xdot||) with the same eps_1 (19) = (67).
* (33): the C_x cross term is +eps xdot^T C_x s, not minus (harmless: (34) bounds |.|).
* (39): |J_i^T u_FPD + g_i| (the printed form adds the vector g_x to a scalar); (40)-(41) follow.

Decisions (documented in the output too):

* A plane contact (K_e = k n n^T, rank one) fails Assumption 2: Proposition 1 is *not applicable*,
  but every condition that does not need K_e ((25), (25'), (41), A1, saturations) is still
  evaluated; (41) is section 4's own result and is reported separately.
* kappa = max_j k_Dj satisfies (8) for sigma_h (and sigma_s) s_D; the kernel proves it from the
  saturations' own expressions (:mod:`fpc_verify.kernel.gsf`), and the smallest kappa for which
  (8) holds is reported (anything below is refuted).
* The closed loop (14) needs the controller's force term s_e(f_e) to equal f_e (A3: |f_ej| <=
  L_Ej on W) and no actuator saturation (A4: supplied by (41)).
"""

from __future__ import annotations

from fpc_verify.kernel.status import NOT_REFUTED
from fpc_verify.paper import corrections as _corrections
from fpc_verify.paper.certificate import (
    APPLICABILITY,
    CERTIFIED,
    EPS_KEYS,
    NOT_APPLICABLE,
    NOT_CERTIFIED,
    PROP1_NEEDS,
    QUANTITY_KEYS,
    Certificate,
    GainBalls,
    certify,
    constant_balls,
    derived,
    gain_balls,
    kappa_of,
    saturations,
    sdp_constants,
    verdicts,
)
from fpc_verify.paper.conditions import Condition
from fpc_verify.paper.env_range import WorkspaceImage, force_law

#: Corrections to the paper (and the proof steps that confirm them): fpc_verify.paper.corrections.
CORRECTION_STEPS = _corrections.CORRECTION_STEPS

__all__ = [
    "APPLICABILITY",
    "CERTIFIED",
    "EPS_KEYS",
    "NOT_APPLICABLE",
    "NOT_CERTIFIED",
    "PROP1_NEEDS",
    "QUANTITY_KEYS",
    "Certificate",
    "GainBalls",
    "certify",
    "constant_balls",
    "derived",
    "gain_balls",
    "kappa_of",
    "saturations",
    "sdp_constants",
    "verdicts",
    "Condition",
    "certify_scenario",
    "CORRECTION_STEPS",
    "NOT_REFUTED",
]


def certify_scenario(
    scenario,
    samples: int | None = None,
    progress: bool = False,
    *,
    sound: bool = True,
    repairs: bool = True,
    cache: bool = True,
) -> Certificate:
    """The whole job of ``certify-gains``: workspace constants, then :func:`certify`, then repairs.

    Parameters
    ----------
    scenario
        A validated :class:`fpc_verify.model.scenario.Scenario`.
    samples
        Samples for the sampled estimates (default 20000).
    progress
        Show a progress bar on stderr (only when stderr is a terminal).
    sound
        ``False``: sampled estimates only (fast; such a certificate never says ``certified``).
    repairs
        Search for the smallest changes that certify when the verdict is not ``certified``.
    cache
        Reuse kernel-re-checked workspace constants from the disk cache (:mod:`fpc_verify.cache`).
    """
    from fpc_verify.progress import Progress
    from fpc_verify.search import workspace_constants  # heavy: imported only for a real run
    from fpc_verify.search.repairs import propose

    samples = 20000 if samples is None else samples
    pending = _corrections.PendingCorrections()
    with Progress("workspace constants", enabled=None if progress else False) as bar:
        bounds = workspace_constants(
            scenario.robot, scenario.workspace, samples, sound, bar, cache=cache
        )
    image = WorkspaceImage(scenario.robot, scenario.workspace)
    fr = image.force_range(force_law(scenario.environment))
    cert = certify(scenario, bounds, image=image, force_range=fr, sound=sound)
    cert = _corrections.apply_corrections(cert, scenario, pending.results())
    from fpc_verify.paper.statements import attach_statements  # issue 11: 1', 1'', local

    attach_statements(cert, scenario)  # the verdict is also certified by a certified 1'/1''
    if repairs and cert.verdict != CERTIFIED:
        cert.repairs = [r.to_dict() for r in propose(scenario, cert, bounds, image, fr)]
    return cert


from fpc_verify._callable import callable_module  # noqa: E402 - the module is also the API call

callable_module(__name__)
