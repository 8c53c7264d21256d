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


def run_certificate(scenario, samples: int | None = None, progress: bool = False):
    """``fpc_verify.certify.certify_scenario`` (issue 5), or Unavailable."""
    try:
        from fpc_verify.certify import certify_scenario
    except ImportError as exc:
        return _missing("certificate", "fpc_verify.certify.certify_scenario", exc)
    return certify_scenario(scenario, samples=samples, progress=progress)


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
    workers: int | None = None,
):
    """Fill in whichever of the three results was not given (None); returns the triple.

    ``simulation=False`` or ``run_simulation=False`` skips the simulation (the report then
    says it was skipped). The missing parts (certificate, each proof module, the scenario's
    checks, the simulation) are independent: they run as one batch of jobs over ``workers``
    forked processes (:func:`fpc_verify.parallel.run_jobs`, default 2), costliest first.
    """
    from fpc_verify.parallel import run_jobs, workers_for

    tell = say or (lambda _msg: None)
    parallel = workers_for(workers) > 1
    jobs: dict = {}
    cost: dict = {}
    assemble = None
    if certificate is None:
        # a progress bar from a worker would interleave with the others: only when serial
        jobs["certificate"] = lambda: run_certificate(
            scenario, samples=samples, progress=say is not None and not parallel
        )
        cost["certificate"] = 12.0 if scenario.robot.n > 2 else 6.0
        tell("certifying the gain set (sound bounds) ...")
    if proofs is None:
        try:
            from fpc_verify.paper.proof import check_jobs
        except ImportError as exc:
            proofs = _missing("proof check", "fpc_verify.paper.proof.check_all", exc)
        else:
            pj, pc, assemble = check_jobs([], [scenario])
            jobs.update(pj)
            cost.update(pc)
            tell("checking the proofs ...")
    if simulation is False or not run_simulation:
        simulation = None
    elif simulation is None:
        jobs["simulation"] = lambda: run_simulations(scenario)
        cost["simulation"] = 3.0
        tell("simulating (velocity estimator, backward difference) ...")
    done = run_jobs({k: jobs[k] for k in sorted(jobs, key=lambda k: -cost[k])}, workers)
    if "certificate" in done:
        certificate = done["certificate"]
    if assemble is not None:
        proofs = assemble(done)
    if "simulation" in done:
        simulation = done["simulation"]
    return certificate, proofs, simulation
