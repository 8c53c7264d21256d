"""The statements beside the certificate (issue 11): Proposition 1 unchanged, the end-to-end 1''
on the wall-frame experiment, 1' on the spring, world-frame gains not covered (with the curl),
and the guarded ``local`` entry. Each verdict is made to change by changing its input."""

from __future__ import annotations

import dataclasses
import json

import pytest

from fpc_verify.certify import CERTIFIED, NOT_APPLICABLE, certify
from fpc_verify.kernel.status import CITED, ERROR, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.paper import statements as st
from fpc_verify.paper.statements import attach_statements, evaluate_statements

from .conftest import ROBOTS
from .test_certify import PLANE, PLANE_BOX, SPRING, image_for, run

WALL = ROBOTS / "scara_wall.toml"
KEYS = {"id", "title", "verdict", "status", "statement", "reasons", "evidence", "assumptions"}
FIVE = {"proved", "cited", "refuted", "not refuted", "error"}


def _attach(sc, cert):
    attach_statements(cert, sc)
    return cert


def _recert(sc, bounds, **gains):
    """The same scenario with changed gains, certified with the same (gain-free) bounds."""
    sc2 = dataclasses.replace(sc, gains=dataclasses.replace(sc.gains, **gains))
    image, fr = image_for(sc2)
    return sc2, _attach(sc2, certify(sc2, bounds, image=image, force_range=fr))


def _by(cert):
    return {s["id"]: s for s in cert.statements}


@pytest.fixture(scope="module")
def wall():
    sc, cert, bounds, *_ = run(WALL)
    before = cert.to_dict()
    return sc, _attach(sc, cert), bounds, before


def test_wall_frame_experiment_is_certified_end_to_end(wall):
    sc, cert, _, before = wall
    assert cert.verdict == CERTIFIED
    assert [s["id"] for s in cert.statements] == ["1", "1''"]
    e = _by(cert)["1''"]
    assert e["verdict"] == CERTIFIED and e["status"] == CITED
    assert all(v == PROVED for v in e["checks"].values()), e["checks"]
    assert e["statement"].startswith("Proposition 1'': from q(0) at rest: stays in W")
    assert "no actuator saturates, converges to x* = (" in e["statement"]
    assert "q* = (" in e["statement"]
    for a in ("continuous-time", "exact force measurement", "frictionless, undamped wall"):
        assert any(a in t for t in e["assumptions"]), a
    n = e["numbers"]
    assert n["V0_upper"] < n["l_star"][0] <= n["l_star"][1]
    assert n["lhs_41"] < n["u_M_lower"] == cert.quantities["u_M"]["lower"]
    # Proposition 1 and everything it reports stay as they were
    assert cert.prop1 == NOT_APPLICABLE and before["verdict"] == NOT_APPLICABLE
    after = cert.to_dict()
    for k in before:
        if k not in ("verdict", "statements"):
            assert after[k] == before[k], k
    p1 = _by(cert)["1"]
    assert p1["verdict"] == NOT_APPLICABLE and p1["reasons"] == cert.reasons


def test_statement_entries_follow_the_interface(wall):
    _, cert, _, _ = wall
    doc = json.loads(json.dumps(cert.to_dict()["statements"], allow_nan=False))
    for s in doc:
        assert KEYS <= set(s) and s["status"] in FIVE
        for v in s["numbers"].values():
            assert v is None or isinstance(v, float) or (isinstance(v, list) and len(v) == 2)


def test_raising_an_M_makes_41_fail_and_the_verdict_falls(wall):
    sc, _, bounds, _ = wall
    _, cert = _recert(sc, bounds, M_E=(0.1, 30.0))
    e = _by(cert)["1''"]
    assert e["checks"]["(41)"] == REFUTED
    assert e["verdict"] == "not certified" and e["status"] == NOT_REFUTED
    assert any(r.startswith("(41) refuted") for r in e["reasons"])
    assert cert.verdict == NOT_APPLICABLE  # Proposition 1's, as before


def test_damping_in_the_wall_is_not_covered_by_the_statement(wall):
    sc, _, bounds, _ = wall
    sc2 = dataclasses.replace(sc, environment=dataclasses.replace(sc.environment, damping=5.0))
    cert = certify(sc2, bounds)
    e = _by(_attach(sc2, cert))["1''"]
    assert e["verdict"] == "not certified"
    assert any("damping" in r for r in e["reasons"])


def test_sampled_constants_never_certify(wall):
    sc, _, bounds, _ = wall
    cert = _attach(sc, certify(sc, bounds, sound=False))
    assert cert.verdict != CERTIFIED
    assert _by(cert)["1''"]["verdict"] == "not certified"


def test_a_tight_box_puts_V0_above_the_level_and_says_where():
    sc, cert, *_ = run(WALL, workspace="q1=42:72,q2=-61:-52")
    cert = _attach(sc, cert)
    e = _by(cert)["1''"]
    assert e["verdict"] == "not certified" and e["checks"]["V(0) < l*(W)"] == NOT_REFUTED
    n = e["numbers"]
    assert n["V0_upper"] >= n["l_star"][0]
    assert any("reaches the boundary of W" in r and "attained near q" in r for r in e["reasons"])
    assert any(r.startswith("obstruction search") for r in e["reasons"])
    assert cert.verdict != CERTIFIED


def test_table4_gains_in_the_wall_frame_explain_why_not():
    sc, cert, *_ = run(PLANE, overrides=['controller.frame="wall"'])
    assert sc.frame == "wall"  # --set creates the [controller] section the file lacks
    e = _by(_attach(sc, cert))["1''"]
    assert e["verdict"] == "not certified"
    assert e["checks"]["(41)"] == REFUTED
    n = e["numbers"]
    assert n["V0_upper"] > n["l_star"][1]  # both numbers: V(0) above l*(W)
    assert any("l*(W) <=" in r and "on the face" in r for r in e["reasons"])


def test_world_frame_gains_are_not_covered_with_the_curl(monkeypatch):
    sc, cert, bounds, *_ = run(PLANE, workspace=PLANE_BOX)
    monkeypatch.delattr("fpc_verify.paper.local_stability.local_statement", raising=False)
    cert = _attach(sc, cert)
    assert [s["id"] for s in cert.statements] == ["1", "1''", "local"]
    e = _by(cert)["1''"]
    assert e["verdict"] == "not covered"
    env, kF = sc.environment, sc.gains.K_F
    expected = env.stiffness * env.normal[0] * env.normal[1] * (kF[1] - kF[0])
    lo, hi = e["numbers"]["curl_S"]
    assert lo <= expected <= hi and hi - lo < 1e-9 * abs(expected) and expected != 0
    assert any("not a gradient" in r and "nonzero (proved)" in r for r in e["reasons"])
    loc = _by(cert)["local"]
    assert loc["status"] == ERROR and "not available" in loc["reasons"][0]  # never a fake result
    # isotropic K_F: the curl vanishes, and the reason says so instead
    _, cert2 = _recert(sc, bounds, K_F=(5.0, 5.0))
    e2 = _by(cert2)["1''"]
    assert e2["numbers"]["curl_S"] == [0.0, 0.0]
    assert not any("not a gradient" in r for r in e2["reasons"])


def test_the_local_entry_is_passed_through_or_reported_as_an_error(monkeypatch):
    sc, cert, *_ = run(PLANE, workspace=PLANE_BOX)
    mine = st.entry("local", "certified", CITED, "a local statement")

    def fake(scenario, cert=None):
        return mine

    monkeypatch.setattr("fpc_verify.paper.local_stability.local_statement", fake, raising=False)
    assert evaluate_statements(sc, cert)[-1] is mine

    def broken(scenario, cert=None):
        raise RuntimeError("the enclosure blew up")

    monkeypatch.setattr("fpc_verify.paper.local_stability.local_statement", broken, raising=False)
    loc = evaluate_statements(sc, cert)[-1]
    assert loc["status"] == ERROR and "the enclosure blew up" in loc["reasons"][0]
    # the overall verdict never comes from the local entry
    assert st.overall_verdict(cert, [*evaluate_statements(sc, cert)[:-1], mine]) != CERTIFIED


def test_spring_gets_proposition_1_prime():
    sc, cert, *_ = run(SPRING)
    cert = _attach(sc, cert)
    assert [s["id"] for s in cert.statements] == ["1", "1'"]
    p1, e = _by(cert)["1"], _by(cert)["1'"]
    assert p1["verdict"] == CERTIFIED == cert.verdict
    assert e["verdict"] == CERTIFIED, e["reasons"]
    assert any("bilateral" in a for a in e["assumptions"])


def test_spring_without_A3_is_not_covered_by_the_steps_of_1_prime():
    sc, _, bounds, *_ = run(SPRING)
    _, cert = _recert(sc, bounds, L_E=(1.0, 1.0))  # s_E(f_e) != f_e on W
    assert cert.condition("A3").status != PROVED
    e = _by(cert)["1'"]
    assert e["verdict"] == "not certified"
    assert any(r.startswith("A3") and "along (14)" in r for r in e["reasons"])


def test_without_a_sound_u_M_41_is_undecided(wall):
    _, cert, _, _ = wall
    broken = dataclasses.replace(
        cert,
        constants={**cert.constants, "B_J1": {**cert.constants["B_J1"], "status": NOT_REFUTED}},
    )
    assert st.sound_u_M(broken) is None
    assert st.sound_u_M(cert) == (cert.quantities["u_M"]["lower"], cert.quantities["u_M"]["upper"])


def test_a_failing_evaluation_is_an_error_never_a_verdict(wall, monkeypatch):
    sc, cert, bounds, _ = wall

    def broken(*a, **k):
        raise FloatingPointError("enclosure lost")

    monkeypatch.setattr("fpc_verify.paper.end_to_end.evaluate", broken)
    fresh = _attach(sc, certify(sc, bounds))
    e = _by(fresh)["1''"]
    assert e["status"] == ERROR and "enclosure lost" in e["reasons"][0]
    assert fresh.verdict == NOT_APPLICABLE
