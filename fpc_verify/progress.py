"""A tiny progress bar on stderr for long bound computations; silent when stderr is not a tty.

The bar is a callable, so it can be handed to any computation as ``progress=``:
``bar(done, total)``, ``bar(done, total, label)``, ``bar(fraction)`` or
``bar(fraction, message)`` (the form :func:`fpc_verify.search.workspace_constants` uses).
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """``with Progress("bounds") as bar: work(progress=bar)``."""

    def __init__(
        self,
        label: str = "",
        stream: TextIO | None = None,
        enabled: bool | None = None,
        width: int = 28,
        interval: float = 0.1,
    ):
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = enabled
        self.label, self.width, self.interval = label, width, interval
        self._last = 0.0
        self._shown = False
        self._t0 = time.monotonic()

    def __call__(self, done: float, total: float | None = None, label: str | None = None) -> None:
        if not self.enabled:
            return
        if isinstance(total, str):  # the ``progress(fraction, message)`` form
            total, label = None, total
        now = time.monotonic()
        frac = done if total is None else (done / total if total else 1.0)
        frac = min(max(float(frac), 0.0), 1.0)
        if now - self._last < self.interval and frac < 1.0:
            return
        self._last = now
        fill = int(round(frac * self.width))
        text = label if label is not None else self.label
        bar = "#" * fill + "-" * (self.width - fill)
        self.stream.write(f"\r{text[:30]:<30} [{bar}] {100 * frac:5.1f}% {now - self._t0:6.1f}s")
        self.stream.flush()
        self._shown = True

    def close(self) -> None:
        if self.enabled and self._shown:
            self.stream.write("\r" + " " * (self.width + 52) + "\r")
            self.stream.flush()
            self._shown = False

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# ----------------------------------------------------------------------------- stage timings


class Timings:
    """Wall seconds per named stage, each exclusive of the stages nested in it (issue 15: the
    benchmarks print where the time goes from the tool's own record, not from guesses).

    ``with timings.stage("bounds"): ...``; a stage entered twice adds up. ``to_dict()`` gives
    ``{"stages": {name: s}, "wall": s, "cpu": s}`` (cpu: user + sys of this process and of its
    waited-for children, which is how the forked workers count).
    """

    def __init__(self, t0: float | None = None):
        import os

        self.t0 = time.perf_counter() if t0 is None else t0
        self._cpu0 = sum(os.times()[:4])
        self.seconds: dict[str, float] = {}
        self.notes: dict[str, float] = {}
        self._inner: list[float] = []

    def add(self, name: str, seconds: float) -> None:
        self.seconds[name] = self.seconds.get(name, 0.0) + seconds

    def stage(self, name: str):
        from contextlib import contextmanager

        @contextmanager
        def _stage():
            t = time.perf_counter()
            self._inner.append(0.0)
            try:
                yield
            finally:
                dt = time.perf_counter() - t
                inner = self._inner.pop()
                self.add(name, dt - inner)
                if self._inner:
                    self._inner[-1] += dt

        return _stage()

    def to_dict(self) -> dict:
        import os

        return {
            "stages": {k: round(v, 4) for k, v in self.seconds.items()},
            "wall": round(time.perf_counter() - self.t0, 4),
            "cpu": round(sum(os.times()[:4]) - self._cpu0, 4),
            **({"notes": {k: round(v, 4) for k, v in self.notes.items()}} if self.notes else {}),
        }


#: The record the running command writes to (None: nothing is recorded).
ACTIVE: Timings | None = None


def stage(name: str):
    """``with stage("sdp"): ...`` adds to the active :class:`Timings`, if any (else a no-op)."""
    from contextlib import nullcontext

    return nullcontext() if ACTIVE is None else ACTIVE.stage(name)


def recording(t0: float | None = None):
    """``with recording() as t: ...``: the active record for the block (an enclosing one is
    reused, so a command that started its record early keeps it); None again afterwards."""
    from contextlib import contextmanager

    @contextmanager
    def _rec():
        global ACTIVE
        if ACTIVE is not None:
            yield ACTIVE
            return
        ACTIVE = Timings(t0)
        try:
            yield ACTIVE
        finally:
            ACTIVE = None

    return _rec()
