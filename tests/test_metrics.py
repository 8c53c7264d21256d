"""Performance indices (section 5.2, Table 2) and the equilibrium (17), on hand-made data."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fpc_verify.model.scenario import load_scenario
from fpc_verify.sim.metrics import (
    contact_onset,
    equilibrium,
    l2_norm,
    lyapunov_increase_fraction,
    max_torque_ratio,
    sigma,
    sigma_inverse,
    supplied_energy,
)

DATA = Path(__file__).parent / "data"
ROBOTS = Path(__file__).parent.parent / "robots"


def test_l2_norm_is_the_time_averaged_norm_of_section_5_2():
    e = np.array([[3.0, 4.0], [0.0, 0.0], [0.0, 5.0], [1.0, 0.0]])
    assert l2_norm(e) == pytest.approx(math.sqrt((25 + 0 + 25 + 1) / 4))
    mask = np.array([False, True, True, False])
    assert l2_norm(e, mask) == pytest.approx(math.sqrt(25 / 2))
    assert l2_norm(e, np.zeros(4, bool)) is None


def test_supplied_energy_for_held_torques():
    q = np.array([[0.0, 0.0], [0.1, -0.2], [0.3, -0.1]])
    tau = np.array([[2.0, 1.0], [-1.0, 4.0], [0.5, 0.5]])
    E = supplied_energy(q, np.array([0.2, 0.0]), tau)
    assert E.tolist() == pytest.approx([0.0, 0.2 - 0.2, -0.2 + 0.4, 0.2 - 0.05 + 0.05])


def test_contact_onset_torque_ratio_and_lyapunov_fraction():
    t = np.arange(6) * 0.1
    c = np.array([False, False, True, True, False, True])
    assert contact_onset(t, c) == pytest.approx(0.2)
    assert contact_onset(t, np.zeros(6, bool)) is None
    assert max_torque_ratio(np.array([[1.0, -3.0], [2.0, 0.0]]), [2.0, 4.0]) == 1.0
    V = np.array([5.0, 4.0, 3.0, 3.5, 1.0, 0.5])
    # in-contact pairs: (2,3) only; V rose there
    assert lyapunov_increase_fraction(V, c) == (1.0, 1)
    assert lyapunov_increase_fraction(V, np.zeros(6, bool)) == (None, 0)


@given(st.floats(-0.999, 0.999), st.sampled_from(["sigma_h", "sigma_s"]))
def test_sigma_inverse_inverts(frac, kind):
    L, M = 2.25, 2.5
    y = frac * M
    z = sigma_inverse(kind, y, L if kind == "sigma_s" else M, M)
    assert sigma(kind, z, L if kind == "sigma_s" else M, M) == pytest.approx(y, abs=1e-12)
    assert sigma_inverse(kind, M, L, M) is None


def _residual(sc, eq):
    g = sc.gains
    xb = np.asarray(eq.x) - np.asarray(sc.targets.x_d)
    fb = np.asarray(eq.f_e) - np.asarray(sc.targets.f_d_eq1)
    sF = sigma(g.saturation["F"], np.asarray(g.K_F) * fb, np.asarray(g.L_F), np.asarray(g.M_F))
    sP = sigma(g.saturation["P"], np.asarray(g.K_P) * xb, np.asarray(g.L_P), np.asarray(g.M_P))
    return np.abs(sF + sP).max()


@pytest.mark.parametrize(
    "path",
    [
        ROBOTS / "scara_experiment.toml",
        ROBOTS / "anthropomorphic3_simulation.toml",
        DATA / "sim_scara_spring.toml",
    ],
)
def test_equilibrium_satisfies_17_and_the_environment(path):
    sc = load_scenario(path)
    eq = equilibrium(sc)
    assert eq.exists and eq.in_contact
    assert _residual(sc, eq) < 1e-9
    env = sc.environment
    x = np.asarray(eq.x)
    if env.kind == "plane":
        n = np.asarray(env.normal)
        depth = -float(n @ (x - np.asarray(env.point)))
        assert depth > 0
        assert np.allclose(eq.f_e, -env.stiffness * depth * n, atol=1e-9)
    else:
        assert np.allclose(eq.f_e, np.asarray(env.K_e) * (x - np.asarray(env.x_e)), atol=1e-9)


def test_free_space_equilibrium_when_the_target_is_reachable():
    # f_d = 0 and a wall beyond x_d: (17) gives x = x_d, outside the wall, f_e = 0
    sc = load_scenario(DATA / "sim_scara_behind.toml", ["targets.f_d=[0, 0]"])
    eq = equilibrium(sc)
    assert eq.exists and not eq.in_contact
    assert np.allclose(eq.x, sc.targets.x_d) and np.all(np.asarray(eq.f_e) == 0)
