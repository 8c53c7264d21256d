"""simulate_batch's per-run initial velocities, estimator states, robot parameters and threads.

Each new input is checked against the independent scipy reference (not only against the kernel
itself), and determinism is checked bit for bit across thread counts and batch positions.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.model.scenario import load_scenario
from fpc_verify.sim.reference import reference_run
from fpc_verify.sim.simulate import (
    max_threads,
    parameter_names,
    parameter_values,
    simulate,
    simulate_batch,
)

DATA = Path(__file__).parent / "data"


def scen(name: str, *overrides: str):
    return load_scenario(DATA / name, list(overrides))


@pytest.fixture(scope="module")
def spring():
    return scen("sim_scara_spring.toml", "simulation.duration=0.1")


def test_parameter_names_follow_the_robot_file_order(spring):
    names = parameter_names(spring.robot)
    assert names == ("L1", "L2", "rho1", "rho2", "rho3", "rho4", "fv1", "fv2")
    vals = parameter_values(spring.robot)
    assert vals[names.index("L2")] == pytest.approx(0.45)
    assert vals[names.index("rho3")] == pytest.approx(0.009131)


def test_initial_velocity_and_estimate_agree_with_solve_ivp(spring):
    qd0, th0 = np.array([0.4, -0.3]), np.array([0.05, -0.02])
    got = simulate_batch(spring, qdot0=qd0[None], theta0=th0[None])
    ref = reference_run(spring, sensing=False, qdot0=qd0, theta0=th0, rtol=1e-12, atol=1e-12)
    n = spring.robot.n
    assert np.abs(got.final[0, :n] - ref["q_final"]).max() < 1e-6
    assert abs(got.results[0].final_energy - ref["energy_final"]) < 1e-6
    rest = simulate_batch(spring)
    # the inputs matter: the run is not the run from rest
    assert np.abs(got.final[0, :n] - rest.final[0, :n]).max() > 1e-3
    # default theta0 and qdot0 are the run from rest, bit for bit the single-run path
    assert rest.results[0].to_dict() == simulate(spring, record=False).to_dict()


def test_theta0_only_changes_the_estimator_run(spring):
    th0 = np.array([[0.3, -0.1]])
    est = simulate_batch(spring, theta0=th0).final
    bd = simulate_batch(spring, "backward-difference", theta0=th0).final
    assert not np.array_equal(est, simulate_batch(spring).final)
    assert np.array_equal(bd, simulate_batch(spring, "backward-difference").final)


def test_parameters_agree_with_solve_ivp_on_the_changed_robot(spring):
    names = parameter_names(spring.robot)
    P = parameter_values(spring.robot).copy()
    for nm, f in (("rho1", 1.3), ("rho4", 0.8), ("L2", 1.1), ("fv1", 5.0)):
        P[names.index(nm)] *= f
    got = simulate_batch(spring, params=P[None])
    vals = dict(zip(names, P, strict=True))
    robot = replace(
        spring.robot,
        parameters=tuple(
            replace(p, value=sp.Float(vals[p.symbol.name], 17)) for p in spring.robot.parameters
        ),
    )
    ref = reference_run(replace(spring, robot=robot), sensing=False)
    n = spring.robot.n
    assert np.abs(got.final[0, :n] - ref["q_final"]).max() < 1e-6
    base = simulate_batch(spring).final
    assert np.abs(got.final[0, :n] - base[0, :n]).max() > 1e-4


def _mixed(sc, B=7):
    rng = np.random.default_rng(5)
    n, m = sc.robot.n, sc.robot.m
    P = parameter_values(sc.robot) * rng.uniform(0.9, 1.1, (B, len(parameter_values(sc.robot))))
    return dict(
        q0=np.asarray(sc.q0) + rng.uniform(-0.02, 0.02, (B, n)),
        qdot0=rng.uniform(-0.2, 0.2, (B, n)),
        theta0=rng.uniform(-0.02, 0.02, (B, m)),
        params=P,
        seeds=list(range(100, 100 + B)),
    )


def test_runs_are_bit_for_bit_the_same_for_any_thread_count_and_batch_position():
    sc = scen("sim_scara_noisy.toml")  # force and position noise: the seeds matter
    kw = _mixed(sc)
    one = simulate_batch(sc, **kw, threads=1)
    threads = min(2, max_threads())
    two = simulate_batch(sc, **kw, threads=threads)
    assert np.array_equal(one.out, two.out) and np.array_equal(one.final, two.final)
    perm = np.array([3, 0, 6, 1, 5, 2, 4])
    shuffled = {
        k: (np.asarray(v)[perm] if k != "seeds" else [v[i] for i in perm]) for k, v in kw.items()
    }
    sh = simulate_batch(sc, **shuffled, threads=threads)
    assert np.array_equal(sh.out, one.out[perm]) and np.array_equal(sh.final, one.final[perm])
    alone = simulate_batch(
        sc, **{k: (np.asarray(v)[4:5] if k != "seeds" else v[4:5]) for k, v in kw.items()}
    )
    assert np.array_equal(alone.out[0], one.out[4]) and np.array_equal(alone.final[0], one.final[4])
    # the runs differ, so equality across orders is not trivial
    assert len({float(v) for v in one.out[:, 0]}) == len(perm)


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"threads": 0}, "threads"),
        ({"threads": 1.5}, "threads"),
        ({"threads": 10_000}, "threads"),
        ({"params": np.ones((2, 3))}, "params"),
        ({"qdot0": np.ones((2, 3))}, "qdot0"),
        ({"theta0": [[np.nan, 0.0]]}, "theta0"),
        ({"qdot0": np.zeros((2, 2)), "theta0": np.zeros((3, 2))}, "qdot0"),
    ],
)
def test_bad_batch_inputs_name_the_argument(spring, kw, field):
    with pytest.raises(InputError) as exc:
        simulate_batch(spring, **kw)
    assert exc.value.field == field


def test_vector_lanes_and_remainder_lanes_give_the_same_bits():
    """37 runs: one full chunk of SIMD lanes plus a remainder of 5, which LLVM runs through its
    scalar remainder loops; each run alone (one lane, scalar) must give the same bits."""
    sc = scen("sim_scara_noisy.toml", "simulation.duration=0.1")
    seeds = list(range(500, 537))
    both = simulate_batch(sc, seeds=seeds, threads=min(2, max_threads()))
    for i in (0, 5, 31, 32, 36):
        alone = simulate_batch(sc, seeds=[seeds[i]])
        assert np.array_equal(alone.out[0], both.out[i]), i
        assert np.array_equal(alone.final[0], both.final[i]), i
    assert len({float(v) for v in both.out[:, 0]}) > 30  # the seeds matter
