"""The corrections to the paper a certificate uses, confirmed by this run's proof steps.

Each correction names the printed steps it replaces (which must be ``refuted``) and the steps
that establish the corrected form (which must be ``proved`` or ``cited``). A certificate lists a
correction, with tags built from the statuses found, only when this run's check of those steps
gave those statuses; otherwise the correction is absent, the reason says which step, and a
certified verdict becomes ``not certified`` (the conditions use every correction).
"""

from __future__ import annotations

from fpc_verify.kernel.status import CITED, ERROR, PROVED, REFUTED
from fpc_verify.paper.correction_table import CORRECTION_TABLE

#: Printed step -> its correction (for tests and reports; recheck does not need it).
CORRECTION_STEPS = {r[0]: c[0] for _, r, c in CORRECTION_TABLE if r}


def confirmed_corrections(results: dict | None = None) -> tuple[list[str], list[str]]:
    """The corrections this run confirms, and why the others are not confirmed.

    ``results`` maps step id -> an object with ``status`` and ``evidence`` (default: the steps
    are checked now, :func:`fpc_verify.paper.proof.run_only`). A correction is listed, tagged
    with the statuses found, only if each of its printed steps is ``refuted`` and each of its
    corrected steps ``proved`` or ``cited``.
    """
    if results is None:
        from fpc_verify.paper.proof import run_only

        results = run_only([i for _, r, c in CORRECTION_TABLE for i in (*r, *c)])
    listed, missing = [], []
    for text, refuted, corrected in CORRECTION_TABLE:
        got = {i: results.get(i) for i in (*refuted, *corrected)}
        bad = [
            f"{i} {'missing' if got[i] is None else got[i].status}"
            + (f" ({got[i].evidence})" if got[i] is not None and got[i].status == ERROR else "")
            for i in refuted
            if got[i] is None or got[i].status != REFUTED
        ] + [
            f"{i} {'missing' if got[i] is None else got[i].status}"
            + (f" ({got[i].evidence})" if got[i] is not None and got[i].status == ERROR else "")
            for i in corrected
            if got[i] is None or got[i].status not in (PROVED, CITED)
        ]
        if bad:
            missing.append(f"correction {text.split(':')[0]} not confirmed: {', '.join(bad)}")
            continue
        tags = ", ".join(f"{i} {got[i].status}" for i in (*refuted, *corrected))
        listed.append(f"{text} [proof steps: {tags}]")
    return listed, missing


def _correction_results() -> dict[str, tuple[str, str]]:
    from fpc_verify.paper.proof import run_only

    ids = [i for _, r, c in CORRECTION_TABLE for i in (*r, *c)]
    return {k: (v.status, v.evidence) for k, v in run_only(ids).items()}


class PendingCorrections:
    """The correction steps, checked in a forked process while the workspace constants are
    computed (2 cores: the check costs no wall time); :meth:`results` waits for them. Where no
    process can be forked they are checked in :meth:`results`, in this process."""

    _done: dict | None = None  # one check per process: the steps do not depend on the robot

    def __init__(self):
        self._pool = self._future = None
        if PendingCorrections._done is not None:
            return
        try:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            ctx = multiprocessing.get_context("fork")
            self._pool = ProcessPoolExecutor(1, mp_context=ctx)
            self._future = self._pool.submit(_correction_results)
        except (ValueError, OSError, ImportError):
            self._pool = None

    def results(self) -> dict:
        from types import SimpleNamespace

        try:
            if PendingCorrections._done is not None:
                raw = PendingCorrections._done
            else:
                raw = _correction_results() if self._future is None else self._future.result()
                PendingCorrections._done = raw
        except Exception as exc:  # noqa: BLE001 - a crash is an error, never a confirmation
            ids = [i for _, r, c in CORRECTION_TABLE for i in (*r, *c)]
            raw = {i: (ERROR, f"{type(exc).__name__}: {exc}") for i in ids}
        finally:
            if self._pool is not None:
                self._pool.shutdown(wait=True)
        return {k: SimpleNamespace(status=st, evidence=ev) for k, (st, ev) in raw.items()}


def apply_corrections(cert, scenario, results: dict | None = None) -> object:
    """Set ``cert.corrections`` from this run's proof steps. The conditions use every
    correction, so one that is not confirmed makes a certified verdict ``not certified``."""
    listed, missing = confirmed_corrections(results)
    cert.corrections = listed
    if missing:
        from fpc_verify.paper.certificate import CERTIFIED, NOT_CERTIFIED
        from fpc_verify.paper.statement import statement

        cert.reasons = [*cert.reasons, *missing]
        if cert.verdict == CERTIFIED:
            cert.verdict = NOT_CERTIFIED
            cert.prop1 = NOT_CERTIFIED if cert.prop1 == CERTIFIED else cert.prop1
            cert.sec4 = NOT_CERTIFIED if cert.sec4 == CERTIFIED else cert.sec4
            cert.statement = statement(cert, scenario)
    return cert
