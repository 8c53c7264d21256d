"""The public Python API: the functions :mod:`fpc_verify` exposes (see its docstring).

Kept apart from ``fpc_verify/__init__.py`` so that importing the package stays light: each
function imports what it needs when called. ``certify``, ``recheck`` and ``report`` are also the
names of sub-modules; :func:`fpc_verify._callable.callable_module` makes those modules callable, so
``fpc_verify.certify(scenario)`` calls :func:`certify` whether or not ``fpc_verify.certify`` has
been imported as a module.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover - for type checkers only
    from fpc_verify.certify import Certificate
    from fpc_verify.model.robot import Robot
    from fpc_verify.model.scenario import Scenario
    from fpc_verify.paper.proof import ProofReport
    from fpc_verify.paper.saturation_check import SaturationReport
    from fpc_verify.recheck import RecheckReport
    from fpc_verify.sim.simulate import SimulationResult

NAMES = (
    "load_robot",
    "load_scenario",
    "certify",
    "check_proofs",
    "check_saturation",
    "simulate",
    "report",
    "recheck",
)

#: fpc_verify.scale's public names (``fpc_verify.sweep``, ...)
SCALE = ("sweep", "falsify", "replay", "Counterexample", "FalsifyResult")
#: ``fpc_verify.__all__``
ALL = [*NAMES, *SCALE]
#: sub-modules that are callable as the API function of the same name
_MODULES = {"certify", "recheck", "report"}

PathLike = str | os.PathLike


def package_attribute(name: str) -> Any:
    """``fpc_verify.NAME`` (PEP 562): ``__all__``, the functions below, fpc_verify.scale's names."""
    import importlib

    if name == "__all__":
        return ALL
    if name in _MODULES:
        return importlib.import_module(f"fpc_verify.{name}")
    if name in SCALE:
        return getattr(importlib.import_module("fpc_verify.scale"), name)
    if name in NAMES:
        return globals()[name]
    raise AttributeError(f"module 'fpc_verify' has no attribute {name!r}")


def load_robot(path: PathLike) -> Robot:
    """Read and validate a robot file (TOML: explicit expressions or DH).

    Parameters
    ----------
    path
        The robot file.

    Returns
    -------
    fpc_verify.model.robot.Robot
        The robot, with its symbolic joint-space model.

    Raises
    ------
    fpc_verify.errors.InputError
        For a bad file (``error: FILE: FIELD: PROBLEM``).
    """
    from fpc_verify.model.robot import load_robot as _load

    return _load(path)


def load_scenario(
    path: PathLike, overrides: list[str] | tuple[str, ...] = (), workspace: str | None = None
) -> Scenario:
    """Read, override and validate a scenario file (robot, gains, environment, workspace).

    Parameters
    ----------
    path
        The scenario file.
    overrides
        ``"key=value"`` assignments, as ``--set`` on the command line.
    workspace
        A joint box in degrees, e.g. ``"q1=20:70,q2=-80:-30"`` (as ``--workspace``).

    Returns
    -------
    fpc_verify.model.scenario.Scenario
    """
    from fpc_verify.model.scenario import load_scenario as _load

    return _load(path, list(overrides), workspace)


def _scenario(s: Scenario | PathLike) -> Scenario:
    return load_scenario(s) if isinstance(s, str | os.PathLike) else s


def certify(
    scenario: Scenario | PathLike,
    samples: int | None = None,
    *,
    sound: bool = True,
    repairs: bool = True,
    progress: bool = False,
    cache: bool = True,
) -> Certificate:
    """Certify a gain set: the conditions of Proposition 1 and (41) on the scenario's workspace.

    The same computation as ``certify-gains SCENARIO``.

    Parameters
    ----------
    scenario
        A :class:`~fpc_verify.model.scenario.Scenario` or the path of a scenario file.
    samples
        Samples for the sampled estimates shown beside the sound bounds (default 20000).
    sound
        ``False``: sampled estimates only (fast; such a certificate is never ``certified``).
    repairs
        Search for the smallest changes that certify when the verdict is not ``certified``.
    progress
        Show a progress bar on stderr (only when stderr is a terminal).
    cache
        Reuse the workspace constants of an earlier run from the disk cache once the kernel
        re-checks their witnesses (:mod:`fpc_verify.cache`); ``False`` recomputes them.

    Returns
    -------
    fpc_verify.certify.Certificate
        ``verdict`` (``"certified"`` or not), ``conditions``, ``reasons``, ``corrections``, ...
    """
    from fpc_verify.certify import certify_scenario

    return certify_scenario(
        _scenario(scenario), samples, progress, sound=sound, repairs=repairs, cache=cache
    )


def check_proofs(robots=(), scenarios=()) -> ProofReport:
    """Check the paper's proofs step by step, plus robot checks and the proof's assumptions.

    The same computation as ``fpc-verify check-proofs``.

    Parameters
    ----------
    robots
        Robots (or robot file paths): H, C, Property 7 and det J on all configurations.
    scenarios
        Scenarios (or scenario file paths): their robot on their workspace, and the assumptions
        of the proof tested against them.

    Returns
    -------
    fpc_verify.paper.proof.ProofReport
        ``steps`` (status ``proved``/``cited``/``refuted``/``not refuted``/``error`` each),
        ``exit_code()``, ``failures()``, ``tally()``, ``to_dict()``.
    """
    from fpc_verify.paper.proof import check_all

    rs = [load_robot(r) if isinstance(r, str | os.PathLike) else r for r in robots]
    ss = [_scenario(s) for s in scenarios]
    return check_all(rs, ss)


def check_saturation(
    gsf: Any, *, M: Any = None, L: Any = None, K_D=(1,), kappa: Any = None
) -> SaturationReport:
    """Check Definition 1, its items 1-7 and (8) for one saturation function.

    The same computation as ``fpc-verify check-saturation``.

    Parameters
    ----------
    gsf
        A :class:`~fpc_verify.model.saturation.GSF`, or a SPEC as on the command line:
        ``"sigma_s:L=9/4,M=5/2"``, ``"sigma_h:M=3"`` or an expression in ``x`` (needs ``M``).
    M
        The bound of item (b), for an expression.
    L
        The linear range of item (c) to check (None: the largest one found).
    K_D, kappa
        Gains of ``s_D(K_D theta)`` and the kappa of (8) to check.

    Returns
    -------
    fpc_verify.paper.saturation_check.SaturationReport
        One verdict per statement (``items``), ``exit_code(with_L)``, ``to_dict()``.
    """
    from fpc_verify.model.saturation import exact_number
    from fpc_verify.paper.saturation_check import check_saturation as _check

    if isinstance(gsf, str):
        from fpc_verify.cli.check_saturation import parse_spec

        gsf = parse_spec(gsf, None if M is None else str(M), None if L is None else str(L))
    Lx = None if L is None else exact_number(str(L), "api", "L")
    kx = None if kappa is None else exact_number(str(kappa), "api", "kappa")
    kd = [exact_number(str(k), "api", "K_D") for k in K_D]
    return _check(gsf, L=Lx, K_D=kd, kappa=kx)


def simulate(
    scenario: Scenario | PathLike, controller: str = "estimator", record: bool = True, **options
) -> SimulationResult:
    """Simulate the sampled-data closed loop of a scenario (no certification first).

    Parameters
    ----------
    scenario
        A scenario or the path of a scenario file.
    controller
        ``"estimator"`` (the paper's controller) or another name ``fpc-verify simulate`` accepts.
    record
        Keep the sampled trajectory in the result.
    **options
        Fields of :class:`fpc_verify.sim.simulate.SimOptions` (e.g. ``eps``).

    Returns
    -------
    fpc_verify.sim.simulate.SimulationResult
    """
    from fpc_verify.sim.simulate import SimOptions
    from fpc_verify.sim.simulate import simulate as _simulate

    return _simulate(_scenario(scenario), controller, record, SimOptions(**options))


def report(path: PathLike, scenario: Scenario | PathLike, **kwargs: Any) -> dict:
    """Write the HTML, LaTeX or PDF report of a scenario (the extension of ``path`` decides).

    Parameters
    ----------
    path
        ``.html``, ``.tex`` or ``.pdf``.
    scenario
        A scenario or the path of a scenario file.
    **kwargs
        ``certificate``, ``proofs``, ``simulation`` (results already computed; ``simulation=False``
        leaves it out), ``samples``: as :func:`fpc_verify.report.write_report`.

    Returns
    -------
    dict
        The report's data (what the document shows), as written.
    """
    from pathlib import Path

    from fpc_verify.report import atomic_write, build_report, render, report_format

    fmt = report_format(path)
    data = build_report(_scenario(scenario), output=str(path), **kwargs)
    atomic_write(Path(path), render(data, fmt))
    return data


def recheck(certificate: PathLike) -> RecheckReport:
    """Re-check a certificate written by ``certify-gains --out`` against the files it names.

    Parameters
    ----------
    certificate
        The certificate file.

    Returns
    -------
    fpc_verify.recheck.RecheckReport
    """
    from fpc_verify.recheck import recheck as _recheck

    return _recheck(certificate)
