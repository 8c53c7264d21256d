"""Gain maps and falsification at scale, on Dask (issue 13).

* :func:`sweep`: certify every point of a grid / random design (a pandas DataFrame, one row per
  point), see :mod:`fpc_verify.scale.sweep`;
* :func:`falsify`: search the batch simulator for a run that breaks what a certificate
  promises; returns a :class:`Counterexample` or a ``not refuted`` result,
  see :mod:`fpc_verify.scale.falsify`.
"""

from __future__ import annotations

from fpc_verify.scale.falsify import Counterexample, FalsifyResult, Vary, falsify
from fpc_verify.scale.replay import Replay, replay
from fpc_verify.scale.sweep import sweep

__all__ = ["Counterexample", "FalsifyResult", "Replay", "Vary", "falsify", "replay", "sweep"]
