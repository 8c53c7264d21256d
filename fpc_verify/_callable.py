"""Sub-modules that are also API functions: ``fpc_verify.certify(scenario)`` and the like.

``certify``, ``recheck`` and ``report`` are names of the public API (:mod:`fpc_verify._api`) and
of sub-modules; once a sub-module is imported it is the package's attribute, so the module
itself is made callable. Tiny on purpose: ``recheck`` imports it (its trusted base is counted).
"""

from __future__ import annotations

import sys
import types
from typing import Any


class _CallableModule(types.ModuleType):
    """A module that is also the API function of the same name."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        from fpc_verify import _api

        return getattr(_api, self.__name__.rsplit(".", 1)[-1])(*args, **kwargs)


def callable_module(name: str) -> None:
    """Make the module ``name`` (``fpc_verify.certify``, ...) callable as its API function."""
    mod = sys.modules[name]
    if not isinstance(mod, _CallableModule):
        mod.__class__ = _CallableModule
