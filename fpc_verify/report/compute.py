"""Run the three computations a report needs: certificate, proof check, simulations.

Each runner calls the public API of its issue and nothing else. When that API is missing
from this build, the runner returns an :class:`~fpc_verify.report.data.Unavailable` naming
the missing function, so the report says so instead of showing a made-up section. Any other
failure (bad input, a bug) propagates.
"""

from __future__ import annotations

from collections.abc import Callable

from fpc_verify.errors import InputError
from fpc_verify.report.data import Unavailable

CONTROLLERS = ("estimator", "backward-difference")


def _missing(what: str, api: str, exc: Exception) -> Unavailable:
    return Unavailable(what, f"{api} is not available in this build ({type(exc).__name__}: {exc})")


def run_certificate(scenario, samples: int | None = None, progress: bool = False, proofs=None):
    """``fpc_verify.certify.certify_scenario`` (issue 5), or Unavailable. ``proofs``: the
    proof check of this run computing beside it (its steps confirm the corrections)."""
    try:
        from fpc_verify.certify import certify_scenario
    except ImportError as exc:
        return _missing("certificate", "fpc_verify.certify.certify_scenario", exc)
    if proofs is None:
        return certify_scenario(scenario, samples=samples, progress=progress)
    return certify_scenario(scenario, samples=samples, progress=progress, proofs=proofs)


def run_proofs(scenario):
    """``fpc_verify.paper.proof.check_all`` (issue 4) for this scenario, or Unavailable."""
    try:
        from fpc_verify.paper.proof import check_all
    except ImportError as exc:
        return _missing("proof check", "fpc_verify.paper.proof.check_all", exc)
    return check_all([], [scenario])


def run_simulations(scenario, controllers: tuple[str, ...] = CONTROLLERS):
    """``fpc_verify.sim.simulate.simulate`` (issue 6) for each controller, trajectories kept."""
    try:
        from fpc_verify.sim.simulate import simulate
    except ImportError as exc:
        return _missing("simulation", "fpc_verify.sim.simulate.simulate", exc)
    try:
        return [simulate(scenario, c, record=True) for c in controllers]
    except InputError as exc:  # e.g. q(0) singular: the rest of the report still stands
        return Unavailable("simulation", f"the simulator refused the scenario: {exc.line()}")


def compute_all(
    scenario,
    certificate=None,
    proofs=None,
    simulation=None,
    *,
    samples: int | None = None,
    run_simulation: bool = True,
    say: Callable[[str], None] | None = None,
):
    """Fill in whichever of the three results was not given (None); returns the triple.

    ``simulation=False`` or ``run_simulation=False`` skips the simulation (the report then
    says it was skipped).
    """
    tell = say or (lambda _msg: None)
    pending = None
    if certificate is None and proofs is None:
        # The proof check runs in a forked process beside the certificate (the second core);
        # the certificate's corrections are confirmed from its steps, not checked again.
        from fpc_verify.parallel import Background

        # not a daemon: its check_all may use the workers too (the cores share the two jobs)
        pending = Background(lambda: run_proofs(scenario), daemon=False)
        if not pending.forked:  # one process: the plain order
            pending = None
        else:
            tell("checking the proofs (beside the certificate) ...")
    if certificate is None:
        tell("certifying the gain set (sound bounds) ...")
        beside = {} if pending is None else {"proofs": pending}
        try:
            certificate = run_certificate(
                scenario, samples=samples, progress=say is not None, **beside
            )
        except BaseException:
            if pending is not None:
                pending.cancel()
            raise
    from fpc_verify.progress import stage

    if proofs is None and pending is not None:
        with stage("proof check (waited for)"):
            try:
                proofs = pending.result()
            except RuntimeError:  # the child failed: check here, so that its error surfaces
                proofs = None
    if proofs is None:
        tell("checking the proofs ...")
        with stage("proof check"):
            proofs = run_proofs(scenario)
    if simulation is False or not run_simulation:
        simulation = None
    elif simulation is None:
        tell("simulating (velocity estimator, backward difference) ...")
        with stage("simulation"):
            simulation = run_simulations(scenario)
    return certificate, proofs, simulation
