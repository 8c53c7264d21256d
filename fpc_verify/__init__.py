"""fpc-verify: check the force/position controller of the paper for a given robot and gain set.

Equation numbers such as ``(33)`` refer to ``shared/paper/force-position-controller.txt``.

Public Python API (the command-line tools are thin views over it)::

    import fpc_verify
    sc = fpc_verify.load_scenario("robots/scara_spring.toml")
    cert = fpc_verify.certify(sc)                      # Certificate: .verdict, .conditions
    proofs = fpc_verify.check_proofs(scenarios=[sc])   # ProofReport: .exit_code(), .tally()

``load_robot``, ``load_scenario``, ``certify``, ``check_proofs``, ``check_saturation``,
``simulate``, ``report`` and ``recheck`` are defined in :mod:`fpc_verify._api`; ``sweep``,
``falsify``, ``replay`` and their result types (``Counterexample``, ``FalsifyResult``) in
:mod:`fpc_verify.scale`. All are loaded on first use (PEP 562), so ``import fpc_verify`` imports
nothing else.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

#: defined in fpc_verify._api
_API = (
    "load_robot",
    "load_scenario",
    "certify",
    "check_proofs",
    "check_saturation",
    "simulate",
    "report",
    "recheck",
)
_SCALE = ("sweep", "falsify", "replay", "Counterexample", "FalsifyResult")  # fpc_verify.scale
__all__ = [*_API, *_SCALE]

_MODULES = {"certify", "recheck", "report"}  # sub-modules that are callable as the API function


def __getattr__(name: str) -> Any:
    import importlib

    if name in _MODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if name in _SCALE:
        return getattr(importlib.import_module(f"{__name__}.scale"), name)
    if name in __all__:
        return getattr(importlib.import_module(f"{__name__}._api"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
