"""World-frame gains on a plane: the local verdict, its kernel checks, and the tool's own search."""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import numpy as np
import pytest
from flint import arb, arb_mat

from fpc_verify.kernel.status import CITED, NOT_REFUTED, REFUTED
from fpc_verify.model.scenario import load_scenario
from fpc_verify.paper.local_stability import (
    curl_at_equilibrium,
    lyapunov_holds,
    positive_definite,
    right_half_plane_roots,
)
from fpc_verify.search.local_lyapunov import search_unstable, world_frame_verdict
from tests.conftest import ROBOTS

Q0 = np.deg2rad([68.6, -53.9])  # near the Table 4 contact equilibrium


@pytest.fixture(scope="module")
def table4():
    return load_scenario(ROBOTS / "scara_experiment.toml")


def test_routh_counts_right_half_plane_roots():
    assert right_half_plane_roots(arb_mat([[-1, 0], [0, -2]])) == 0
    assert right_half_plane_roots(arb_mat([[1, 0], [0, -2]])) == 1
    assert right_half_plane_roots(arb_mat([[0, 1], [-4, 1]])) == 2  # s^2 - s + 4


def test_ball_cholesky_decides_definiteness():
    assert positive_definite(arb_mat([[2, 1], [1, 2]]))
    assert not positive_definite(arb_mat([[1, 2], [2, 1]]))
    wide = arb_mat([[arb(1, 2), 0], [0, 1]])  # contains singular and indefinite matrices
    assert not positive_definite(wide)


def test_lyapunov_check_rejects_wrong_matrices():
    M = arb_mat([[-1, 3], [0, -1]])
    good = [[Fraction(1), Fraction(1)], [Fraction(1), Fraction(5)]]
    assert lyapunov_holds(M, good)
    assert not lyapunov_holds(M, [[Fraction(1), 0], [0, Fraction(1)]])  # I fails for this M
    assert not lyapunov_holds(M, [[-v for v in r] for r in good])
    assert not lyapunov_holds(M, [[Fraction(1), Fraction(1)], [Fraction(0), Fraction(5)]])


def test_curl_of_table4_world_frame_field(table4):
    curl = curl_at_equilibrium(table4)  # k n1 n2 (k_F2 - k_F1) = 3000 (-0.6)(0.8)(1)
    assert curl.contains(arb(-1440)) and curl.rad() < 1e-9


def test_table4_world_frame_is_locally_stable(table4):
    v = world_frame_verdict(table4, Q0)
    assert v.status == CITED, v.evidence
    assert "Lyapunov's indirect method" in v.cites
    lo, hi = v.curl
    assert lo < -1439 and hi > -1441


def test_search_finds_an_unstable_world_frame_case_and_the_kernel_refutes_it(table4):
    hit = search_unstable(table4, Q0, np.linspace(0.5, 3.0, 11), [(50, 0.1), (20, 0.5)])
    assert hit is not None
    angle, kf, variant = hit
    v = world_frame_verdict(variant, Q0)
    assert v.status == REFUTED, v.evidence
    assert "positive real part" in v.evidence
    assert max(r["growth"] for r in v.witness["runs"]) > 100  # the simulator diverges from x*


def test_outside_the_linear_zones_nothing_is_claimed(table4):
    g = dataclasses.replace(table4.gains, K_P=(800.0, 800.0))  # s_P leaves its linear zone
    v = world_frame_verdict(dataclasses.replace(table4, gains=g), Q0)
    assert v.status == NOT_REFUTED
    assert "linear zone" in v.evidence
