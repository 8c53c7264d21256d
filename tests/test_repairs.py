"""Repairs: every proposal printed certifies when applied (re-certified from scratch here).

The end-to-end repairs (``end_to_end=True``) are tested in tests/test_repairs_e2e.py."""

from __future__ import annotations

from fpc_verify.certify import CERTIFIED, certify
from fpc_verify.model.scenario import load_scenario
from fpc_verify.search.repairs import propose, round_down, round_up

from .test_certify import DATA, PLANE, PLANE_BOX, SPRING, constants_for, image_for, run


def _recertify(path, repair, workspace=None):
    """Apply a repair the way a user would (its --set strings) and certify again."""
    sc = load_scenario(path, repair.overrides, workspace)
    image, fr = image_for(sc)
    return certify(sc, constants_for(sc), image=image, force_range=fr)


def test_rounding_is_on_the_safe_side():
    assert round_down(0.2071399) == 0.207 and round_up(0.2071399) == 0.208
    assert round_down(1234.5) == 1230 and round_up(1234.5) == 1240


def test_repairs_of_25_certify():
    path = DATA / "cert_spring_table4_damping.toml"
    sc, cert, b, image, fr = run(path)
    reps = propose(sc, cert, b, image, fr, end_to_end=False)
    assert reps, "a smaller b_j or k_Dj must certify"
    titles = " ".join(r.title for r in reps)
    assert "b_j" in titles and "k_Dj" in titles
    for r in reps:
        assert r.verdict == CERTIFIED
        assert _recertify(path, r).verdict == CERTIFIED, r
    # the single-matrix route (25') needs a 4x smaller change of b than the paper's (25)
    b25 = next(r for r in reps if r.title == "largest b_j with (25)")
    b25s = next(r for r in reps if r.title == "largest b_j with (25')")
    assert b25s.changes["B"][0] > 3.5 * b25.changes["B"][0]


def test_repairs_of_41_certify_and_only_those_are_printed():
    path = DATA / "cert_spring_big_M.toml"
    sc, cert, b, image, fr = run(path)
    reps = propose(sc, cert, b, image, fr, end_to_end=False)
    assert reps
    for r in reps:
        assert _recertify(path, r).verdict == CERTIFIED, r
    # scaling M_E alone would need L_E below the force on W (A3): it must not be proposed
    assert not any(r.title.startswith("scale of M_E only") for r in reps)


def test_plane_repairs_target_41_only():
    sc, cert, b, image, fr = run(PLANE, workspace=PLANE_BOX)
    reps = propose(sc, cert, b, image, fr, end_to_end=False)
    assert reps and all(r.target == "(41)" and r.sec4 == CERTIFIED for r in reps)
    for r in reps:
        assert _recertify(PLANE, r, PLANE_BOX).sec4 == CERTIFIED


def test_a_certified_scenario_needs_no_repair():
    sc, cert, b, image, fr = run(SPRING)
    assert propose(sc, cert, b, image, fr, end_to_end=False) == []


def test_sigma_h_repair_switches_to_sigma_s():
    path = DATA / "cert_spring_sigma_h_P.toml"
    sc, cert, b, image, fr = run(path)
    reps = propose(sc, cert, b, image, fr, end_to_end=False)
    assert [r.changes["saturation"]["P"] for r in reps] == ["sigma_s"]
    assert _recertify(path, reps[0]).verdict == CERTIFIED
