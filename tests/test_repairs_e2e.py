"""End-to-end repairs: from Table 4 (world frame) to a gain set certified end-to-end.

Every repair is applied here the way a user applies it (``load_scenario`` with its ``--set``
options) and certified again from scratch: workspace constants on its box, the sound u_M lower
bound from the certificate, then :func:`fpc_verify.paper.end_to_end.evaluate`.
"""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fpc_verify.certify import CERTIFIED, certify
from fpc_verify.kernel.status import CITED, PROVED
from fpc_verify.model.scenario import load_scenario
from fpc_verify.paper.end_to_end_search import evaluate
from fpc_verify.search import workspace_constants
from fpc_verify.search.repairs import propose
from fpc_verify.search.repairs_e2e import (
    Nonsingular,
    Storage,
    box_overrides,
    fit_41,
    lhs_41,
    propose_end_to_end,
    tangential_idle,
)

from .test_certify import PLANE, ROBOTS, constants_for, image_for, run

WALL = ROBOTS / "scara_wall.toml"


def _certify_end_to_end(path, overrides):
    """The user's run of a repair: re-read, constants on its box, u_M from certify, evaluate."""
    sc = load_scenario(path, overrides)
    b = workspace_constants(sc.robot, sc.workspace, samples=2000, sound=True)
    cert = certify(sc, b)
    u = cert.quantities["u_M"]["lower"]
    return sc, cert, evaluate(sc, "wall", u)


@pytest.fixture(scope="module")
def table4_repairs():
    sc, cert, b, image, fr = run(PLANE)
    assert cert.verdict != CERTIFIED
    return sc, propose(sc, cert, b, image, fr)


def test_set_creates_the_controller_section():
    for value in ('"wall"', "wall"):
        sc = load_scenario(PLANE, [f"controller.frame={value}"])
        assert sc.frame == "wall"
    assert load_scenario(PLANE).frame == "world"


def test_table4_world_frame_reaches_an_end_to_end_yes(table4_repairs):
    sc, reps = table4_repairs
    e2e = [r for r in reps if r.target.startswith("end-to-end")]
    assert e2e, "the repairs must reach a certified end-to-end gain set from Table 4"
    r = e2e[0]
    assert r.target == "end-to-end 1''" and r.verdict == CERTIFIED
    assert 'controller.frame="wall"' in r.overrides
    assert r.numbers["V0_upper"] < r.numbers["l_star_lower"]
    assert r.numbers["lhs_41"] < r.numbers["u_M_lower"]
    # applied with its --set options and certified again from scratch
    trial, cert, res = _certify_end_to_end(PLANE, r.overrides)
    assert trial.frame == "wall"
    assert res.status == CITED and all(v == PROVED for v in res.checks.values()), res.evidence
    assert res.V0_upper < res.level["lower"]
    # the printed --workspace string is the same box
    gains_only = [o for o in r.overrides if not o.startswith("workspace.")]
    assert load_scenario(PLANE, gains_only, r.workspace).workspace == trial.workspace


def test_the_original_proposals_are_kept_beside(table4_repairs):
    _, reps = table4_repairs
    assert any(r.target == "(41)" for r in reps)
    first_e2e = next(i for i, r in enumerate(reps) if r.target.startswith("end-to-end"))
    assert all(r.target == "(41)" for r in reps[:first_e2e])


def test_a_scenario_already_certified_end_to_end_gets_no_repair():
    sc = load_scenario(WALL)
    b = constants_for(sc)
    image, fr = image_for(sc)
    cert = certify(sc, b, image=image, force_range=fr)
    assert propose_end_to_end(sc, cert, b) == []


def test_table4_read_in_the_wall_frame_does_not_conclude_as_written():
    sc = load_scenario(PLANE, ['controller.frame="wall"'])
    ok, face, where = Storage(sc, "wall").decide(sc.workspace)
    assert ok is False and face.startswith("q") and len(where) == 2


def test_fit_41_meets_41_and_keeps_the_fixed_terms():
    sc = load_scenario(PLANE)
    g = sc.gains
    assert lhs_41(g) > 20.8
    ch = fit_41(g, {}, {("P", 0)}, 20.8)
    new = dataclasses.replace(g, **{k: tuple(v) for k, v in ch.items()})
    assert lhs_41(new) < 20.8
    assert new.M_P[0] == g.M_P[0] and new.M_P[1] < g.M_P[1]
    assert all(abs(L / M - 0.9) < 1e-9 for L, M in zip(new.L_P, new.M_P, strict=True))
    assert fit_41(g, {}, {(t, j) for t in "PFDE" for j in range(2)}, 20.8) is None


def test_idle_tangential_terms_need_a_zero_tangential_force_target():
    sc = load_scenario(PLANE)
    assert tangential_idle(sc)  # f_d = 10 n
    tilted = dataclasses.replace(sc.targets, f_d=(-5.0, 8.0))
    assert not tangential_idle(dataclasses.replace(sc, targets=tilted))


def test_nonsingular_check_and_box_options_round_trip():
    sc = load_scenario(PLANE)
    ns = Nonsingular(sc.robot)
    good = [(math.radians(30), math.radians(90)), (math.radians(-85), math.radians(-15))]
    assert ns(good)
    # q1 + q2 reaches 90 deg inside this box: det J vanishes there (the kernel refuses it)
    bad = [(math.radians(30), math.radians(120)), (math.radians(-60), math.radians(-15))]
    assert not ns(bad)
    again = load_scenario(PLANE, box_overrides(sc, good))
    assert all(
        abs(a - b) < 1e-12
        for p, q in zip(again.workspace, good, strict=True)
        for a, b in zip(p, q, strict=True)
    )


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(0.05, 20.0), min_size=8, max_size=8),
    st.floats(5.0, 40.0),
    st.sets(st.sampled_from([(t, j) for t in "PFDE" for j in range(2)]), max_size=4),
)
def test_fit_41_always_meets_41_or_says_it_cannot(Ms, u, fixed):
    sc = load_scenario(PLANE)
    g = dataclasses.replace(
        sc.gains,
        M_P=tuple(Ms[0:2]),
        M_F=tuple(Ms[2:4]),
        M_D=tuple(Ms[4:6]),
        M_E=tuple(Ms[6:8]),
        L_P=tuple(0.9 * v for v in Ms[0:2]),
        L_F=tuple(0.9 * v for v in Ms[2:4]),
        L_E=tuple(0.9 * v for v in Ms[6:8]),
    )
    ch = fit_41(g, {}, set(fixed), u)
    if ch is None:  # only when the fixed terms alone already reach u_M
        held = [sum(getattr(g, f"M_{t}")[j] for t in "PFDE" if (t, j) in fixed) for j in range(2)]
        assert math.hypot(*held) >= 0.99 * u * (1 - 1e-9)
        return
    new = dataclasses.replace(g, **{k: tuple(v) for k, v in ch.items()})
    assert lhs_41(new) < u
    for t, j in fixed:
        assert getattr(new, f"M_{t}")[j] == getattr(g, f"M_{t}")[j]
