"""The end-to-end regional statement of Propositions 1' and 1'' on the bundled scenarios."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.model.scenario import load_scenario
from fpc_verify.paper.end_to_end_search import evaluate
from tests.conftest import ROBOTS

NEAR_Q_STAR = np.deg2rad([68.6, -55.1])  # the wall-frame equilibrium of the SCARA experiment
BIG_W = tuple((np.deg2rad(a), np.deg2rad(b)) for a, b in ((0, 110), (-85, -25)))
WALL_GAINS = dict(  # tangential axis stiffer, idle tangential force terms small, (41) met
    K_P=(80.0, 8.0),
    M_P=(8.0, 1.5),
    L_P=(7.2, 1.35),
    M_F=(0.1, 1.5),
    L_F=(0.09, 1.35),
    M_D=(1.0, 1.0),
    M_E=(0.1, 11.0),
    L_E=(0.09, 10.5),
)


@pytest.fixture(scope="module")
def table4():
    return load_scenario(ROBOTS / "scara_experiment.toml")


def test_table4_in_the_wall_frame_is_not_proved_and_says_why(table4):
    r = evaluate(table4, "wall", (20.8, 20.89), q_guess=NEAR_Q_STAR)
    assert r.status == NOT_REFUTED
    assert r.checks["(41)"] == REFUTED  # 29.9 N > 20.89 N >= u_M
    assert r.checks["V(0) < l*(W)"] == NOT_REFUTED
    assert r.V0_upper > r.level["lower"]
    assert any("l*(W)" in e and "attained near" in e for e in r.evidence)


def test_repaired_wall_frame_gains_on_a_larger_box_are_certified_end_to_end(table4):
    sc = dataclasses.replace(
        table4, gains=dataclasses.replace(table4.gains, **WALL_GAINS), workspace=BIG_W
    )
    r = evaluate(sc, "wall", 20.0, q_guess=NEAR_Q_STAR)
    assert r.status == CITED, r.evidence
    assert all(v == PROVED for v in r.checks.values())
    assert r.V0_upper < r.level["lower"]


def test_the_same_gains_on_a_tight_box_do_not_conclude(table4):
    tight = tuple((np.deg2rad(a), np.deg2rad(b)) for a, b in ((42, 72), (-61, -52)))
    sc = dataclasses.replace(
        table4, gains=dataclasses.replace(table4.gains, **WALL_GAINS), workspace=tight
    )
    r = evaluate(sc, "wall", 20.0, q_guess=NEAR_Q_STAR)
    assert r.status == NOT_REFUTED
    assert r.checks["V(0) < l*(W)"] == NOT_REFUTED


def test_spring_scenario_end_to_end():
    sc = load_scenario(ROBOTS / "scara_spring.toml")
    r = evaluate(sc, "spring", 20.0)
    assert r.status == CITED, r.evidence
    assert r.statement_id == "1'"
