"""The simulator with the controller in the wall frame (issue 11, point 2; Proposition 1'').

``[controller] frame = "wall"``: (7), (9), (10) act on z = R x (R with rows t, n of the plane),
with the measured force R f, targets z_d = R x_d and f_dz = R f_d, and u_x = R^T u_z + g_x.
The world frame must stay exactly what it was.
"""

from __future__ import annotations

import hashlib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fpc_verify.model.plane import wall_rotation
from fpc_verify.model.scenario import GAIN_KEYS, Sensors, load_scenario
from fpc_verify.sim import lyapunov as ly
from fpc_verify.sim.metrics import equilibrium
from fpc_verify.sim.reference import reference_run
from fpc_verify.sim.simulate import simulate, simulate_batch

ROBOTS = Path(__file__).parent.parent / "robots"


def wall(*overrides: str):
    return load_scenario(ROBOTS / "scara_wall.toml", list(overrides))


def _digest(tr) -> str:
    h = hashlib.sha256()
    for a in (tr.q, tr.qd, tr.x, tr.f_e, tr.f_meas, tr.velocity, tr.v_bd, tr.u, tr.tau):
        h.update(np.ascontiguousarray(a).tobytes())
    for a in (tr.energy, tr.V):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def test_world_frame_runs_are_bit_for_bit_those_of_main_before_the_wall_frame():
    # Recorded on main (commit 4be605e, before the wall frame existed) on this machine's
    # x86-64 build: the whole 2-s trajectory of the paper's experiment, hashed, and the final
    # state to the last bit. Strict IEEE arithmetic makes these reproducible; the noise
    # generator's log/cos are libm calls, so another libm could in principle differ.
    sc = load_scenario(ROBOTS / "scara_experiment.toml", ["simulation.duration=2.0"])
    assert sc.frame == "world"
    res = simulate(sc)
    assert [v.hex() for v in res.final_q] == ["0x1.33323b0b08fddp+0", "-0x1.fcf5d11a1604dp-1"]
    assert res.l2_position_error.hex() == "0x1.4b6a138803e2bp-3"
    assert res.max_energy.hex() == "0x1.0694a7736b413p-5"
    assert _digest(res.trajectory) == (
        "3875ba42c6df2bcc3ca19e6b55b35550cd0581b8e3a7ed88c9f8fcbce54b23eb"
    )
    b = simulate_batch(sc, q0=np.array([sc.q0, np.array(sc.q0) + 0.001]), threads=1)
    assert hashlib.sha256(b.out.tobytes() + b.final.tobytes()).hexdigest() == (
        "4431f768985c5a2e3c6add71f50fd9bc0baad03802006d29c488249a31cb995c"
    )


def _mapped_world_twin(sc):
    """The world-frame scenario equal to the wall-frame ``sc`` when R is a signed permutation:
    world axis i carries the wall-frame gains of the axis j with R[j, i] = +-1 (the saturations
    are odd, so the sign drops out)."""
    R = np.asarray(wall_rotation(sc))
    assert set(np.abs(R).ravel()) == {0.0, 1.0}
    perm = [int(np.flatnonzero(R[:, i])[0]) for i in range(sc.m)]  # world axis i <- z axis
    g = sc.gains
    mapped = {
        f: None if getattr(g, f) is None else tuple(getattr(g, f)[perm[i]] for i in range(sc.m))
        for f in GAIN_KEYS
    }
    return replace(sc, frame="world", gains=replace(g, **mapped)), perm


@pytest.mark.parametrize(
    "normal, point", [([0, 1], [0.5, -0.2]), ([-1, 0], [0.6, -0.2]), ([0, -1], [0.5, 0.0])]
)
def test_a_signed_permutation_wall_frame_equals_the_world_frame_with_mapped_gains(normal, point):
    sc = wall(f"environment.normal={normal}", f"environment.point={point}", "simulation.duration=2")
    twin, perm = _mapped_world_twin(sc)
    assert len(set(perm)) == 2 and (normal[0] == 0) == (perm == [0, 1])
    a, b = simulate(sc), simulate(twin)
    ta, tb = a.trajectory, b.trajectory
    assert a.status == b.status and a.t_end == b.t_end
    for name in ("q", "qd", "x", "f_e", "u", "tau"):
        assert np.abs(getattr(ta, name) - getattr(tb, name)).max() < 1e-12, name
    # the controller's own signals are in its frame: z_j = +-x_i
    R = np.asarray(wall_rotation(sc))
    assert np.abs(ta.velocity - tb.velocity @ R.T).max() < 1e-12
    assert np.abs(np.array(a.final_q) - np.array(b.final_q)).max() < 1e-12
    # and the equilibria agree (the twin's is the paper's world-frame (17) solver's)
    ea, eb = a.equilibrium, equilibrium(twin)
    assert ea.exists == eb.exists
    if ea.exists:
        assert np.abs(np.array(ea.x) - np.array(eb.x)).max() < 1e-9


def test_the_wall_frame_differs_from_the_world_frame_for_an_oblique_wall():
    sc = wall("simulation.duration=2")
    world = replace(sc, frame="world")
    a, b = simulate(sc), simulate(world)
    assert np.abs(a.trajectory.q - b.trajectory.q).max() > 1e-3


def test_numba_and_reference_agree_in_the_wall_frame_through_contact():
    sc = wall("initial.q=[65, -65]", "simulation.duration=0.44")
    sc = replace(sc, sensors=Sensors(None, 0.0, 0.0, 1))  # the reference runs without sensing
    res = simulate(sc)
    assert res.contact_time is not None and res.contact_time < 0.4  # impact inside the run
    ref = reference_run(sc, sensing=False)
    tr = res.trajectory
    assert np.abs(tr.q - ref["q"]).max() < 1e-6
    assert np.abs(tr.qd - ref["qd"]).max() < 1e-5
    # fixed-step RK4 vs DOP853 across the impact (a kink of f_e in time): torques agree to
    # ~1e-5 N m out of a few N m
    assert np.abs(tr.tau - ref["tau"]).max() < 1e-4
    assert np.abs(tr.q_final - ref["q_final"]).max() < 1e-6
    assert np.abs(tr.q[-1] - tr.q[0]).max() > 1e-2  # it moved


def test_scara_wall_makes_contact_and_settles_at_the_wall_frame_equilibrium():
    sc = wall()
    assert sc.frame == "wall"
    res = simulate(sc)
    assert res.status == "ok" and not res.saturated
    assert res.contact_time is not None
    eq = res.equilibrium
    assert eq.exists and eq.in_contact and "wall frame" in eq.note
    # the wall-frame equilibrium is St_j(z_j*) = 0 per axis: check it independently
    R = np.asarray(wall_rotation(sc))
    ax = ly.axes(sc)
    z = R @ np.array(eq.x)
    assert abs(ax[0].st(z[0])) < 1e-9 and abs(ax[1].st(z[1])) < 1e-9
    # tangential force ~0 (frictionless), normal force near |f_d| = 10 N plus s_E's share
    fz = R @ np.array(res.final_f_e)
    assert abs(fz[0]) < 1e-9 and 9 < -fz[1] < 11
    # with 10000-count encoders (2 pi / 1e4 rad ~ 0.2 mm at the tip) and 0.025 N force noise the
    # sampled loop settles within the quantisation of the equilibrium
    assert res.final_position_error < 5e-4
    # and without sensing effects it converges to it
    clean = simulate(wall("sensors.encoder_counts_per_rev=1e12", "sensors.force_noise_N=0"))
    assert clean.final_position_error < 1e-5 and clean.final_force_error < 1e-2
    # the world-frame equilibrium (17) with the same numbers is elsewhere
    other = equilibrium(replace(sc, frame="world"))
    assert np.abs(np.array(other.x) - np.array(eq.x)).max() > 1e-2


def test_batch_of_wall_frame_runs_matches_single_runs():
    sc = wall("simulation.duration=1")
    q0 = np.array([sc.q0, np.add(sc.q0, 0.01), np.add(sc.q0, -0.01)])
    b = simulate_batch(sc, q0=q0, threads=1)
    for i, q in enumerate(q0):
        one = simulate(replace(sc, q0=tuple(q)), record=False)
        assert b.results[i].final_q == one.final_q
        assert b.results[i].equilibrium == one.equilibrium
