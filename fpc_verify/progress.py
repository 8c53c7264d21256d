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
