"""World-frame gains on a plane: the local verdict, its kernel checks, and the tool's own search."""

from __future__ import annotations

import copy
import dataclasses
import json
from fractions import Fraction

import numpy as np
import pytest
from flint import arb, arb_mat
from hypothesis import given, settings
from hypothesis import strategies as st

from fpc_verify.kernel.status import CITED, NOT_REFUTED, REFUTED
from fpc_verify.model.scenario import load_scenario
from fpc_verify.paper.local_stability import (
    curl_at_equilibrium,
    eigen_enclosures,
    local_statement,
    lyapunov_holds,
    positive_definite,
    recheck_local,
    right_half_plane_roots,
)
from fpc_verify.search.local_lyapunov import search_unstable, world_frame_verdict
from tests.conftest import ROBOTS

Q0 = np.deg2rad([68.6, -53.9])  # near the Table 4 contact equilibrium
KEYS = {"id", "title", "verdict", "status", "statement", "reasons", "evidence", "assumptions"}


@pytest.fixture(scope="module")
def table4():
    return load_scenario(ROBOTS / "scara_experiment.toml")


@pytest.fixture(scope="module")
def table4_entry(table4):
    return local_statement(table4)


@pytest.fixture(scope="module")
def unstable(table4):
    """The tool's own search over wall orientations and anisotropic K_F (not a fixed case)."""
    hit = search_unstable(table4, Q0, np.linspace(0.5, 3.0, 11), [(50, 0.1), (20, 0.5)])
    assert hit is not None, "the search over wall angles and K_F finds no unstable case"
    angle, kf, variant = hit
    return angle, kf, variant, local_statement(variant)


def test_routh_counts_right_half_plane_roots():
    assert right_half_plane_roots(arb_mat([[-1, 0], [0, -2]])) == 0
    assert right_half_plane_roots(arb_mat([[1, 0], [0, -2]])) == 1
    assert right_half_plane_roots(arb_mat([[0, 1], [-4, 1]])) == 2  # s^2 - s + 4


def test_eigen_enclosures_hold_for_the_whole_ball_matrix():
    ev = eigen_enclosures(arb_mat([[arb(1, 1e-6), 0], [0, -2]]))
    assert ev is not None and any(r > 0 for r, _ in ev) and any(r < 0 for r, _ in ev)
    assert eigen_enclosures(arb_mat([[arb(0, 2), 0], [0, -2]])) is None or not any(
        r > 0 for r, _ in eigen_enclosures(arb_mat([[arb(0, 2), 0], [0, -2]]))
    )


def test_ball_cholesky_decides_definiteness():
    assert positive_definite(arb_mat([[2, 1], [1, 2]]))
    assert not positive_definite(arb_mat([[1, 2], [2, 1]]))
    wide = arb_mat([[arb(1, 2), 0], [0, 1]])  # contains singular and indefinite matrices
    assert not positive_definite(wide)


def test_lyapunov_check_rejects_wrong_matrices():
    M = arb_mat([[-1, 3], [0, -1]])
    good = [[1.0, 1.0], [1.0, 5.0]]
    assert lyapunov_holds(M, good)
    assert lyapunov_holds(M, [[Fraction(1), Fraction(1)], [Fraction(1), Fraction(5)]])
    assert not lyapunov_holds(M, [[1.0, 0.0], [0.0, 1.0]])  # I fails for this M
    assert not lyapunov_holds(M, [[-v for v in r] for r in good])
    assert not lyapunov_holds(M, [[1.0, 1.0], [0.0, 5.0]])  # not symmetric
    assert not lyapunov_holds(M, [[1.0]])  # wrong size


def test_curl_of_table4_world_frame_field(table4):
    curl = curl_at_equilibrium(table4)  # k n1 n2 (k_F2 - k_F1) = 3000 (-0.6)(0.8)(1)
    assert curl.contains(arb(-1440)) and curl.rad() < 1e-9


def test_table4_world_frame_local_statement_is_certified_locally(table4_entry):
    e = table4_entry
    assert KEYS <= set(e) and e["id"] == "local"
    assert e["verdict"] == "certified" and e["status"] == CITED
    assert "LOCAL" in e["statement"] and "not end-to-end" in e["statement"]
    assert any("Lyapunov's indirect method" in t for t in e["evidence"])
    assert any("curl" in r and "-1440" in r and "not covered" in r for r in e["reasons"])
    lo, hi = e["numbers"]["curl_S"]
    assert lo < -1439.99 and hi > -1440.01
    assert e["numbers"]["max_Re_eig"][1] < 0
    # the witness is in the entry: P (6 x 6 upper triangle) and the enclosure M
    assert sum(k.startswith("P[") for k in e["numbers"]) == 21
    assert sum(k.startswith("M[") for k in e["numbers"]) == 36
    json.dumps(e)  # plain JSON


def test_the_saved_witness_rechecks_without_a_solver_and_tampering_fails(table4, table4_entry):
    saved = json.loads(json.dumps(table4_entry))
    assert recheck_local(table4, saved)[0]
    bad = copy.deepcopy(saved)
    bad["numbers"]["P[1,1]"] = -bad["numbers"]["P[1,1]"]
    assert not recheck_local(table4, bad)[0]
    moved = copy.deepcopy(saved)
    moved["numbers"]["q*_1"] += 1e-3  # the Krawczyk box no longer holds q*
    assert not recheck_local(table4, moved)[0]
    flipped = copy.deepcopy(saved)
    flipped["status"] = REFUTED  # a stable equilibrium has no right-half-plane eigenvalue
    assert not recheck_local(table4, flipped)[0]


def test_search_finds_an_unstable_world_frame_case_and_the_kernel_refutes_it(unstable):
    angle, kf, variant, e = unstable
    assert e["verdict"] == "not certified" and e["status"] == REFUTED, e["reasons"]
    re_lo, _ = e["numbers"]["unstable_eig_re"]
    assert re_lo > 0  # a certified eigenvalue with positive real part
    assert e["numbers"]["rhp_roots"] >= 1
    assert any("positive real part" in r for r in e["reasons"])
    # the simulated witness from 1 mm (and closer starts): printed evidence
    sims = [t for t in e["evidence"] if t.startswith("simulated")]
    assert len(sims) == 3 and "0.001 m off x*" in sims[0]
    assert e["numbers"]["sim_growth_1e-07m"] > 100  # the simulator moves away from x*
    assert e["numbers"]["sim_final_deviation_0.001m"] > 1e-4  # and never settles back
    assert recheck_local(variant, json.loads(json.dumps(e)))[0]


def test_flipping_K_F_changes_the_verdict(unstable):
    angle, kf, variant, e = unstable
    flipped = dataclasses.replace(
        variant, gains=dataclasses.replace(variant.gains, K_F=tuple(reversed(kf)))
    )
    f = local_statement(flipped, simulate=False)
    assert e["status"] == REFUTED and f["status"] == CITED and f["verdict"] == "certified"
    assert np.sign(f["numbers"]["curl_S"][0]) == -np.sign(e["numbers"]["curl_S"][0])


def test_outside_the_linear_zones_nothing_is_claimed(table4):
    g = dataclasses.replace(table4.gains, K_P=(800.0, 800.0))  # s_P leaves its linear zone
    e = local_statement(dataclasses.replace(table4, gains=g))
    assert e["status"] == NOT_REFUTED and e["verdict"] == "not certified"
    assert any("linear zone" in r for r in e["reasons"])


def test_not_applicable_outside_world_frame_planes(table4):
    wall = load_scenario(ROBOTS / "scara_wall.toml")
    assert local_statement(wall)["verdict"] == "not applicable"
    spring = load_scenario(ROBOTS / "scara_spring.toml")
    assert local_statement(spring)["verdict"] == "not applicable"


def test_world_frame_verdict_api_is_kept(table4):
    v = world_frame_verdict(table4, Q0)
    assert v.status == CITED and "Lyapunov's indirect method" in v.cites


def test_spatial_plane_world_frame_is_certified_locally_and_rechecks():
    """m = 3 (9 x 9 Jacobian, a lightly damped stiff mode): the tight q* box and LDL^T pivots."""
    sc = load_scenario(ROBOTS / "anthropomorphic3_simulation.toml")
    e = local_statement(sc)
    assert e["verdict"] == "certified" and e["status"] == CITED, e["reasons"]
    assert e["numbers"]["asymmetry_DS"][0] > 0
    assert any("not a gradient" in r for r in e["reasons"])
    assert e["numbers"]["q*_tight_radius"] <= 1e-10
    assert recheck_local(sc, json.loads(json.dumps(e)))[0]


@settings(max_examples=60, deadline=None)
@given(
    st.integers(2, 6),
    st.integers(0, 2**32 - 1),
    st.floats(1e-6, 0.5),
)
def test_ball_ldl_is_sound_for_every_symmetric_point_matrix(n, seed, rad):
    """positive_definite(S) == True must hold for every symmetric matrix in the balls."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n, n))
    S = A @ A.T + rng.uniform(-1.0, 1.0) * np.eye(n)  # sometimes indefinite
    S = 0.5 * (S + S.T)
    balls = arb_mat([[arb(float(S[i, j]), rad) for j in range(n)] for i in range(n)])
    if not positive_definite(balls):
        return
    for _ in range(20):
        E = rng.uniform(-rad, rad, size=(n, n))
        pt = S + np.triu(E) + np.triu(E, 1).T  # a symmetric matrix inside the balls
        assert np.linalg.eigvalsh(pt).min() > 0
    assert np.linalg.eigvalsh(S - rad * np.eye(n)).min() > 0  # the diagonal at its lower end
