"""The compiled sampled-data simulator against an independent scipy reference, and its bookkeeping.

The kernel is compiled once per test session (numba caches it on disk; a cold cache only costs
compile time). Runs are short (0.1-0.3 s of simulated time).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fpc_verify.model.robot import load_robot
from fpc_verify.model.scenario import load_scenario
from fpc_verify.model.symbolic import NumericModel
from fpc_verify.sim import codegen
from fpc_verify.sim.metrics import sigma, supplied_energy, trajectory_metrics
from fpc_verify.sim.reference import reference_run
from fpc_verify.sim.simulate import SimOptions, parameter_values, simulate, simulate_batch

DATA = Path(__file__).parent / "data"
ROBOTS = Path(__file__).parent.parent / "robots"


def scen(name: str, *overrides: str, workspace: str | None = None):
    return load_scenario(DATA / name, list(overrides), workspace=workspace)


@pytest.fixture(scope="module")
def spring():
    return scen("sim_scara_spring.toml", "simulation.duration=0.1")


@pytest.mark.parametrize("controller", ["estimator", "backward-difference"])
def test_agrees_with_solve_ivp_dop853_on_the_same_sample_schedule(spring, controller):
    res = simulate(spring, controller)
    ref = reference_run(spring, controller, method="DOP853", rtol=1e-12, atol=1e-12, sensing=False)
    tr = res.trajectory
    assert tr.q.shape == ref["q"].shape == (50, 2)
    assert np.abs(tr.q - ref["q"]).max() < 1e-6
    assert np.abs(tr.qd - ref["qd"]).max() < 1e-6
    assert np.abs(tr.tau - ref["tau"]).max() < 1e-6
    assert np.abs(tr.q_final - ref["q_final"]).max() < 1e-6
    assert abs(tr.energy_final - ref["energy_final"]) < 1e-6
    # the run moved: agreement is not the trivial agreement of two robots at rest
    assert np.abs(tr.q[-1] - tr.q[0]).max() > 1e-3


def test_agrees_with_solve_ivp_through_a_plane_contact():
    sc = scen("sim_scara_plane.toml", "simulation.duration=0.26")
    res = simulate(sc)
    assert res.contact_time is not None  # the run crosses the non-smooth contact onset
    ref = reference_run(sc, sensing=False)
    assert np.abs(res.trajectory.q - ref["q"]).max() < 1e-6
    assert np.abs(res.trajectory.q_final - ref["q_final"]).max() < 1e-6


def test_energy_is_the_sum_of_held_torques_times_joint_increments():
    res = simulate(scen("sim_scara_noisy.toml"))
    tr = res.trajectory
    E = supplied_energy(tr.q, tr.q_final, tr.tau)
    # the kernel integrates qdot^T tau as a state of RK4; the identity is exact for held tau
    assert np.allclose(tr.energy, E[:-1], rtol=1e-9, atol=1e-12)
    assert math.isclose(tr.energy_final, E[-1], rel_tol=1e-9, abs_tol=1e-12)
    assert math.isclose(res.max_energy, np.abs(E).max(), rel_tol=1e-9)
    assert res.max_energy > 1e-3


def test_torques_never_exceed_their_limits_even_when_the_demand_does():
    sc = scen(
        "sim_scara_plane.toml", "gains.K_P=[400, 400]", "gains.M_P=[40, 40]", "gains.L_P=[36, 36]"
    )
    res = simulate(sc)
    T = np.array([float(t) for t in sc.robot.T])
    assert res.max_demand_ratio > 1 and res.saturated
    assert np.all(np.abs(res.trajectory.tau) <= T)
    assert res.max_torque_ratio == pytest.approx(1.0)
    assert np.abs(res.trajectory.u).max() > T.max()


def test_a_wall_behind_the_start_gives_no_contact():
    res = simulate(scen("sim_scara_behind.toml"))
    assert res.status == "ok"
    assert res.contact_time is None and res.l2_force_error is None
    assert not res.trajectory.contact.any()
    assert np.all(res.trajectory.f_e == 0)
    assert res.lyapunov_increase_fraction is None


def test_a_wall_ahead_is_hit_and_the_kernel_metrics_equal_numpy_ones():
    sc = scen("sim_scara_noisy.toml")
    res = simulate(sc)
    assert res.contact_time is not None and 0 < res.contact_time < 0.3
    m = trajectory_metrics(res.trajectory, sc)
    for key, val in m.items():
        got = getattr(res, key)
        assert (got is None) == (val is None), key
        if val is not None:
            assert got == pytest.approx(val, rel=1e-9, abs=1e-12), key


def test_batch_equals_single_runs_element_by_element():
    base = "sim_scara_noisy.toml"
    variants = [("gains.K_P=[8, 8]",), ("gains.K_P=[12, 6]",), ("gains.K_D=[50, 90]",)]
    singles = []
    for i, ov in enumerate(variants):
        sc = scen(base, *ov, f"sensors.seed={11 + i}", f"initial.q=[{44 + i}, -58]")
        singles.append((sc, simulate(sc, record=False)))
    sc0 = scen(base)
    batch = simulate_batch(
        sc0,
        gains=[s.gains for s, _ in singles],
        q0=np.array([s.q0 for s, _ in singles]),
        seeds=[11, 12, 13],
    )
    assert len(batch.results) == 3
    for (_, single), got in zip(singles, batch.results, strict=True):
        a, b = single.to_dict(), got.to_dict()
        a.pop("scenario"), b.pop("scenario")
        assert a == b
    # the variants differ, so equality is not trivial
    assert len({r.l2_position_error for r in batch.results}) == 3


def test_estimator_is_the_exact_zero_order_hold_discretisation():
    sc = scen("sim_scara_spring.toml")
    tr = simulate(sc).trajectory
    a, b, Ts = np.asarray(sc.gains.A), np.asarray(sc.gains.B), sc.sample_time
    # theta_{k+1} = e^{-a Ts} theta_k + b (x_{k+1} - x_k), from (9)-(10) with x_bar held
    pred = np.exp(-a * Ts) * tr.velocity[:-1] + b * np.diff(tr.x, axis=0)
    assert np.allclose(tr.velocity[1:], pred, rtol=1e-10, atol=1e-12)
    assert np.abs(tr.velocity[0]).max() < 1e-12  # theta_c(0) = -B x_bar(0)
    assert np.allclose(tr.v_bd[1:], np.diff(tr.x, axis=0) / Ts)


def test_backward_difference_controller_uses_the_backward_difference():
    tr = simulate(scen("sim_scara_noisy.toml"), "backward-difference").trajectory
    assert np.array_equal(tr.velocity, tr.v_bd)


def test_spring_run_settles_at_the_equilibrium_17():
    sc = scen("sim_scara_spring.toml", "simulation.duration=8", "gains.K_D=[20, 20]")
    res = simulate(sc, record=False)
    assert res.equilibrium.exists and res.equilibrium.s_E_linear
    assert res.final_position_error < 1e-3
    assert res.final_force_error < 0.3


def test_runs_that_leave_the_workspace_stop_with_a_status():
    sc = scen("sim_scara_plane.toml", workspace="q1=44:46,q2=-59:-57")
    res = simulate(sc)
    assert res.status == "left workspace"
    assert 0 < res.t_end < sc.duration
    assert len(res.trajectory.t) == round(res.t_end / sc.sample_time)
    assert all(math.isfinite(v) for v in res.final_q)
    free = simulate(sc, options=SimOptions(stop_outside_workspace=False), record=False)
    assert free.status == "ok"


@pytest.mark.parametrize(
    ("opts", "status"),
    [(SimOptions(singular_tol=2.0), "singular"), (SimOptions(max_speed=1e-3), "diverged")],
)
def test_other_stops_have_their_status(opts, status):
    res = simulate(scen("sim_scara_plane.toml"), options=opts)
    assert res.status == status
    assert res.t_end < 0.3


def test_sensor_convention_is_converted_and_said():
    res = simulate(scen("sim_scara_behind.toml"), record=False)
    assert any("sensor convention" in n for n in res.notes)
    assert not simulate(scen("sim_scara_spring.toml"), record=False).notes


@pytest.mark.parametrize("robot", ["scara.toml", "anthropomorphic3.toml", "pelican.toml"])
def test_generated_model_code_equals_the_sympy_model(robot):
    r = load_robot(ROBOTS / robot)
    mod = codegen.load_kernel(r)
    num = NumericModel(r, task=False)
    rng = np.random.default_rng(3)
    n = r.n
    for _ in range(5):
        q, qd = rng.uniform(-3, 3, n), rng.uniform(-2, 2, n)
        w = np.zeros((mod.W_LEN, mod.V))
        mod.robot_consts(parameter_values(r), w, 0)
        w[mod.W_YS : mod.W_YS + 2 * n, 0] = np.concatenate([q, qd])
        w[mod.W_SN : mod.W_SN + n, 0], w[mod.W_CS : mod.W_CS + n, 0] = np.sin(q), np.cos(q)
        mod.robot_plant(w, 1)
        w = w[:, 0]
        H = w[mod.W_H : mod.W_H + n * n].reshape(n, n)
        h = w[mod.W_HV : mod.W_HV + n]
        x = w[mod.W_X : mod.W_X + n]
        J = w[mod.W_J : mod.W_J + n * n].reshape(n, n)
        want_h = num.C(q, qd) @ qd + num.F(q) @ qd + num.g(q)
        assert np.allclose(H, num.H(q), rtol=1e-12, atol=1e-12)
        assert np.allclose(h, want_h, rtol=1e-12, atol=1e-12)
        assert np.allclose(x, num.x(q), rtol=1e-12, atol=1e-13)
        assert np.allclose(J, num.J(q), rtol=1e-12, atol=1e-13)
        w2 = np.zeros((mod.W_LEN, mod.V))
        mod.robot_consts(parameter_values(r), w2, 0)
        w2[mod.W_YS : mod.W_YS + n, 0] = q
        mod.kin_at_stage(w2, 1)
        g = w2[mod.W_GQ : mod.W_GQ + n, 0]
        assert np.allclose(g, num.g(q), rtol=1e-12, atol=1e-12)


def test_generated_module_lives_in_the_cache_not_the_package(tmp_path):
    r = load_robot(ROBOTS / "pelican.toml")
    mod = codegen.load_kernel(r, tmp_path)
    path = Path(mod.__file__)
    assert path.parent == tmp_path and path.exists()
    assert codegen.model_key(r) in path.name
    pkg = Path(codegen.__file__).parent
    assert pkg not in path.parents
    other = replace(r, H=r.H * 2)
    assert codegen.model_key(other) != codegen.model_key(r)


@pytest.mark.parametrize("kind", ["sigma_h", "sigma_s"])
def test_kernel_saturations_agree_with_the_saturation_module(kind):
    saturation = pytest.importorskip("fpc_verify.model.saturation")
    mod = codegen.load_kernel(load_robot(ROBOTS / "scara.toml"))
    L, M = 2.25, 2.5
    ref = saturation.make_saturation(kind, M, L if kind == "sigma_s" else None)
    z = np.linspace(-8, 8, 161)
    code = 0 if kind == "sigma_h" else 1
    got = np.array([mod.sigma(code, v, L if code else M, M) for v in z])
    assert np.allclose(got, ref(z), rtol=1e-14, atol=1e-14)
    assert np.allclose(sigma(kind, z, L if code else M, M), ref(z), rtol=1e-14, atol=1e-14)
    from scipy.integrate import quad

    for v in (-7.0, -2.3, 0.4, 2.4, 6.0):
        want = quad(lambda s: float(ref(s)), 0, v, epsabs=1e-13, epsrel=1e-13)[0]
        assert mod.sigma_integral(code, v, L if code else M, M) == pytest.approx(want, rel=1e-9)
