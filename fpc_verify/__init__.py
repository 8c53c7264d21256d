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
:mod:`fpc_verify.scale`. All are loaded on first use (PEP 562, the table of them is
:data:`fpc_verify._api.ALL`), so ``import fpc_verify`` imports nothing else.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    # The public names (and ``__all__``) are resolved by fpc_verify._api, imported on first use:
    # a command that never asks for one (a recheck) never loads their table.
    from fpc_verify._api import package_attribute

    return package_attribute(name)


def __dir__() -> list[str]:
    from fpc_verify._api import ALL

    return sorted([*globals(), *ALL])
