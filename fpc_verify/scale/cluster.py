"""Dask plumbing: a client on a local cluster or an existing scheduler, and per-worker caches.

The work functions of :mod:`fpc_verify.scale` run on Dask workers. What is expensive to build
and does not depend on a point (the robot's compiled models and simulator kernel, the workspace
image of :mod:`fpc_verify.paper.env_range`) is kept in module-level caches of the worker
process, keyed by the identity of the robot object: the robot is shipped once per worker as a
Dask future (see :func:`share`), so every task on a worker sees the same object.
"""

from __future__ import annotations

import logging
import os
import warnings
from collections.abc import Iterator
from contextlib import contextmanager

from fpc_verify.errors import InputError

#: Dask retries of a chunk whose worker died (a point that raises is an ``error`` row instead).
RETRIES = 2


def default_workers() -> int:
    """The number of cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None) -> Iterator:
    """A ``distributed.Client``: on ``scheduler`` (``tcp://HOST:PORT``) if given, else on a new
    ``LocalCluster`` of ``workers`` single-threaded worker processes (default: the cores)."""
    from distributed import Client, LocalCluster

    if workers is not None and workers < 0:
        raise InputError("command line", "--workers", f"must be >= 0, got {workers}")
    if scheduler is not None:
        if scheduler.count(":") < 1:
            raise InputError(
                "command line", "--scheduler", f"expected tcp://HOST:PORT, got {scheduler!r}"
            )
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise InputError(
                "command line", "--scheduler", f"cannot connect to {scheduler}: {exc}"
            ) from None
        try:
            yield client
        finally:
            client.close()
        return
    with warnings.catch_warnings():  # "port 8787 in use" when another cluster runs: harmless
        warnings.simplefilter("ignore", UserWarning)
        cluster = LocalCluster(
            n_workers=workers if workers else default_workers(),
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
    client = Client(cluster)
    try:
        yield client
    finally:
        # closing races the workers' heartbeats (CommClosedError logs): not failures of ours
        log = logging.getLogger("distributed")
        level = log.level
        log.setLevel(logging.CRITICAL)
        try:
            client.close()
            cluster.close()
        finally:
            log.setLevel(level)


def share(client, obj):
    """Ship ``obj`` to every worker once; tasks given the returned future receive that object."""
    return client.scatter(obj, broadcast=True, hash=False)
