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
    proofs=None,
) -> Certificate:
    """The whole job of ``certify-gains``: workspace constants, then :func:`certify`, then repairs.

    The corrections' proof steps are checked in a forked process meanwhile (the second core),
    and the statements and repairs are computed while they run, on the assumption that every
    correction is confirmed (the usual case: then confirming them changes only
    ``corrections``); if one is not, the certificate is evaluated again in the plain order
    (corrections, statements, repairs), so the answer never depends on the overlap.
    ``cert.timings`` holds the wall seconds per stage (:class:`fpc_verify.progress.Timings`).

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
        Reuse kernel-re-checked workspace constants from the disk cache (:mod:`fpc_verify.cache`),
        and the search's proposals (repair boxes, Lyapunov matrices; checked again as ever).
    proofs
        A :class:`fpc_verify.parallel.Background` computing this run's whole proof check (a
        :class:`~fpc_verify.paper.proof.ProofReport`, e.g. the report's): the corrections are
        confirmed from its steps instead of being checked once more (if it fails, they are).
    """
    from fpc_verify import cache as _cache
    from fpc_verify.progress import Progress, recording, stage

    with recording() as timings, _cache.proposals(cache):
        steps = _correction_steps(proofs)  # first: the child starts at once
        try:
            with stage("imports"):
                from fpc_verify.search import workspace_constants  # heavy: only for a real run
                from fpc_verify.search.repairs import propose

            samples = 20000 if samples is None else samples
            with Progress("workspace constants", enabled=None if progress else False) as bar:
                # Forked workers for the claims even beside the forked proof steps: on the idle
                # 2-core machine that is faster (3-DOF 14-16 s against 21-30 s serially; the
                # serial choice had been measured on a loaded machine).
                with stage("bounds"):
                    bounds = workspace_constants(
                        scenario.robot,
                        scenario.workspace,
                        samples,
                        sound,
                        bar,
                        cache=cache,
                        workers=None,
                    )

            with stage("workspace image"):
                image = WorkspaceImage(scenario.robot, scenario.workspace)
                fr = image.force_range(force_law(scenario.environment))

            def evaluate():
                with stage("conditions"):
                    return certify(scenario, bounds, image=image, force_range=fr, sound=sound)

            def finish(cert):
                from fpc_verify.paper.statements import attach_statements  # 1', 1'', local

                with stage("statements"):
                    attach_statements(cert, scenario)  # a certified 1'/1'' certifies too
                if repairs and cert.verdict != CERTIFIED:
                    with stage("repairs"):
                        found = propose(scenario, cert, bounds, image, fr, cache=cache)
                        cert.repairs = [r.to_dict() for r in found]
                return cert

            cert = finish(evaluate())
            with stage("proof steps"):
                results = steps()
        except BaseException:
            steps.cancel()
            raise
        if _corrections.confirmed_corrections(results)[1]:  # one not confirmed: plain order
            cert = _corrections.apply_corrections(evaluate(), scenario, results)
            cert = finish(cert)
        else:
            cert = _corrections.apply_corrections(cert, scenario, results)
        timings.notes["proof steps (forked)"] = steps.seconds
        cert.timings = timings.to_dict()
    return cert


class _CorrectionSteps:
    """The corrections' proof steps (:data:`fpc_verify.paper.correction_table.CORRECTION_TABLE`)
    checked in a forked process (:class:`fpc_verify.parallel.Background`); once per process, as
    the steps do not depend on the robot. Calling it gives ``{id: result}`` (a crash of the check
    is an ``error`` status for every step, never a confirmation)."""

    _done: dict | None = None

    def __init__(self, proofs=None):
        from fpc_verify.parallel import Background

        self.seconds = 0.0
        self._proofs = proofs
        self._bg = None
        if _CorrectionSteps._done is None and proofs is None:
            self._bg = Background(_step_results)

    def __call__(self) -> dict:
        from types import SimpleNamespace

        from fpc_verify.kernel.status import ERROR

        raw = _CorrectionSteps._done
        if raw is None and self._proofs is not None:
            raw = _from_report(self._proofs)
            if raw is None:  # the proof check failed: the steps are checked here
                from fpc_verify.parallel import Background

                self._bg = Background(_step_results)
        if raw is None:
            try:
                raw = _CorrectionSteps._done = self._bg.result()
            except Exception as exc:  # noqa: BLE001 - an error, never a confirmation
                ids = [i for _, r, c in _corrections.CORRECTION_TABLE for i in (*r, *c)]
                raw = {i: (ERROR, f"{type(exc).__name__}: {exc}") for i in ids}
            self.seconds = self._bg.seconds if self._bg is not None else 0.0
        return {k: SimpleNamespace(status=st, evidence=ev) for k, (st, ev) in raw.items()}

    @property
    def forked(self) -> bool:
        """Whether a child process checks the steps (or the whole proof check) now."""
        bg = self._bg if self._bg is not None else self._proofs
        return bool(getattr(bg, "forked", False))

    def cancel(self) -> None:
        if self._bg is not None:
            self._bg.cancel()


def _step_results() -> dict:
    return _corrections._correction_results()


def _from_report(proofs) -> dict | None:
    """The correction steps' ``{id: (status, evidence)}`` from a whole proof check of this run
    (None if it failed or lacks one of them)."""
    try:
        report = proofs.result()
        by = report.by_id()
    except Exception:  # noqa: BLE001 - then the steps are checked on their own
        return None
    ids = [i for _, r, c in _corrections.CORRECTION_TABLE for i in (*r, *c)]
    if not all(i in by for i in ids):
        return None
    return {i: (by[i].status, by[i].evidence) for i in ids}


def _correction_steps(proofs=None) -> _CorrectionSteps:
    return _CorrectionSteps(proofs)


from fpc_verify._callable import callable_module  # noqa: E402 - the module is also the API call

callable_module(__name__)
