"""Independent, deterministic jobs over a few forked processes (the machine has 2 cores).

Used by the workspace constants (:mod:`fpc_verify.search.constants`) and ``check-proofs``
(:func:`fpc_verify.paper.proof.check_all`). Every job is a pure function of data the parent
already holds, so the answers equal those of a serial run; jobs reach the workers through
fork (their closures hold compiled models that do not pickle), only results are pickled.
Inside a worker, or where fork is unavailable, jobs run one after another.
"""

from __future__ import annotations

from collections.abc import Callable

#: Default number of processes for the independent claims (env FPC_VERIFY_WORKERS overrides).
WORKERS = 2

_JOBS: dict = {}


def _run_job(name):
    return _JOBS[name]()


def workers_for(workers: int | None) -> int:
    import os

    if workers is None:
        try:
            workers = int(os.environ.get("FPC_VERIFY_WORKERS", WORKERS))
        except ValueError:
            workers = WORKERS
    return max(1, min(workers, os.cpu_count() or 1))


def run_jobs(jobs: dict[str, Callable[[], object]], workers: int | None = None) -> dict:
    """``{name: job()}``, the jobs run in up to ``workers`` forked processes, in the given order.

    Each job is deterministic, so the answers equal a serial run; where fork is unavailable or
    the pool breaks, the jobs run here, one after another.
    """
    import multiprocessing as mp
    import threading

    workers = min(workers_for(workers), len(jobs))
    # Fork only from a single-threaded, non-daemon process: a daemon (e.g. a Dask worker) may
    # not have children, and a fork beside other threads (a Dask client) can inherit a held lock.
    safe = threading.active_count() == 1 and not mp.current_process().daemon
    if workers > 1 and safe and "fork" in mp.get_all_start_methods() and not _JOBS:
        from concurrent.futures import ProcessPoolExecutor

        _JOBS.update(jobs)  # the forked workers inherit the jobs (closures do not pickle)
        try:
            with ProcessPoolExecutor(workers, mp_context=mp.get_context("fork")) as pool:
                futures = {name: pool.submit(_run_job, name) for name in jobs}
                return {name: f.result() for name, f in futures.items()}
        except (
            OSError,
            RuntimeError,
            EOFError,
            ImportError,
            AttributeError,
            TypeError,
            AssertionError,
        ):
            pass  # BrokenProcessPool is a RuntimeError; a pickling problem a TypeError
        finally:
            _JOBS.clear()
    return {name: job() for name, job in jobs.items()}


def _background_child(job, conn) -> None:
    import time

    t = time.perf_counter()
    try:
        out = (True, job(), time.perf_counter() - t)
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, never lost
        out = (False, f"{type(exc).__name__}: {exc}", time.perf_counter() - t)
    try:
        conn.send(out)
    finally:
        conn.close()


class Background:
    """One deterministic job in a forked process while this one works on (the second core).

    Unlike a ``ProcessPoolExecutor`` it starts no thread here, so :func:`run_jobs` can still
    fork its workers meanwhile. :meth:`result` waits for the answer (raising ``RuntimeError``
    with the child's message if the job raised or the child died). Inside a daemon or a
    threaded process, where fork is unavailable, or with ``FPC_VERIFY_WORKERS=1``, the job runs
    in :meth:`result`, here. ``daemon=False``: the child may fork workers of its own
    (:func:`run_jobs`); it is then waited for at exit unless :meth:`cancel` ended it.
    """

    def __init__(self, job: Callable[[], object], daemon: bool = True):
        import multiprocessing as mp
        import threading

        self._job, self._proc, self._conn = job, None, None
        #: wall seconds the job took (in the child, or here)
        self.seconds = 0.0
        safe = threading.active_count() == 1 and not mp.current_process().daemon
        if not safe or "fork" not in mp.get_all_start_methods() or workers_for(None) < 2:
            return  # FPC_VERIFY_WORKERS=1: one process, the job runs in result()
        try:
            ctx = mp.get_context("fork")
            recv, send = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_background_child, args=(job, send), daemon=daemon)
            proc.start()
        except (OSError, ValueError, AssertionError):
            return
        send.close()
        self._proc, self._conn = proc, recv

    @property
    def forked(self) -> bool:
        """Whether the job runs in a child (else :meth:`result` runs it here)."""
        return self._proc is not None

    def result(self):
        """The job's answer (computed once; later calls give the same answer or error)."""
        if not hasattr(self, "_answer"):
            self._answer = self._fetch()
        ok, value = self._answer
        if not ok:
            raise RuntimeError(value)
        return value

    def _fetch(self) -> tuple[bool, object]:
        import time

        if self._proc is None:
            t = time.perf_counter()
            try:
                return True, self._job()
            except Exception as exc:  # noqa: BLE001 - kept, raised by result() as in a child
                return False, f"{type(exc).__name__}: {exc}"
            finally:
                self.seconds = time.perf_counter() - t
        try:
            ok, value, self.seconds = self._conn.recv()
        except (EOFError, OSError):
            ok, value = False, "the background process died"
        finally:
            self._conn.close()
            self._proc.join()
        return ok, value

    def cancel(self) -> None:
        """End the child if its answer was not fetched (e.g. the run failed meanwhile)."""
        if self._proc is not None and self._conn is not None and not self._conn.closed:
            self._conn.close()
            self._proc.terminate()
            self._proc.join()
