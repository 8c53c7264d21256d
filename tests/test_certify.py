"""The certificate of Proposition 1 and (41): a gain set that certifies, gain sets that do not
(each with its reason), the plane contact (not applicable), and the enclosure rule."""

from __future__ import annotations

import dataclasses
import math

import pytest

from fpc_verify.certify import CERTIFIED, NOT_APPLICABLE, NOT_CERTIFIED, certify
from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED
from fpc_verify.model.scenario import load_scenario
from fpc_verify.paper.env_range import WorkspaceImage, force_law

from .conftest import ROBOTS

DATA = ROBOTS.parent / "tests" / "data"
SPRING = ROBOTS / "scara_spring.toml"
PLANE = ROBOTS / "scara_experiment.toml"
PLANE_BOX = "q1=60:64,q2=-60:-56"  # a sub-box of the Table 4 workspace, to keep the bounds quick
SAMPLES = 300


_CONSTANTS: dict = {}
_IMAGES: dict = {}


def constants_for(sc) -> dict:
    """Sound workspace constants, shared by every certify test module (gain-independent)."""
    from fpc_verify.search import workspace_constants

    key = (sc.robot.source, tuple(sc.workspace))
    if key not in _CONSTANTS:
        _CONSTANTS[key] = workspace_constants(sc.robot, sc.workspace, samples=SAMPLES, sound=True)
    return _CONSTANTS[key]


def image_for(sc):
    key = (sc.robot.source, tuple(sc.workspace), repr(sc.environment))
    if key not in _IMAGES:
        image = WorkspaceImage(sc.robot, sc.workspace)
        _IMAGES[key] = (image, image.force_range(force_law(sc.environment)))
    return _IMAGES[key]


def run(path, overrides=(), workspace=None):
    """(scenario, certificate, bounds, image, force range), with shared constants and image."""
    sc = load_scenario(path, list(overrides), workspace)
    b = constants_for(sc)
    image, fr = image_for(sc)
    return sc, certify(sc, b, image=image, force_range=fr), b, image, fr


@pytest.fixture(scope="module")
def spring():
    return run(SPRING)


def test_spring_gains_certify(spring):
    sc, cert, *_ = spring
    assert cert.verdict == CERTIFIED, cert.reasons
    assert cert.prop1 == CERTIFIED and cert.sec4 == CERTIFIED
    for c in cert.conditions:
        assert c.status == PROVED and c.holds, c
        if c.margin is not None:  # (8) is kappa >= kappa_min: margin 0 at the smallest kappa
            assert c.margin > 0 or (c.id == "(8)" and c.margin == 0)
    text = " ".join(cert.statement)
    assert "Proposition 1 is CERTIFIED" in text and "(41): CERTIFIED" in text
    assert "q1 in [67.82, 68.42] deg" in text


def test_eps_enclosures_and_the_sdp(spring):
    _, cert, b, *_ = spring
    d = cert.to_dict()
    eps = d["eps"]
    for k in ("eps_1", "eps_2", "eps_3", "eps_4", "eps_M"):
        assert 0 < eps[k]["lower"] <= eps[k]["upper"]
    low = min(eps[k]["lower"] for k in ("eps_1", "eps_2", "eps_3", "eps_4"))
    assert eps["eps_M"]["lower"] == pytest.approx(low, rel=1e-12)
    # the single matrix is never worse than the split blocks (36): Q > 0 if the blocks are
    assert d["sdp"]["eps_sup"]["upper"] >= eps["eps_M"]["lower"]
    assert eps["eps_M_sdp"]["lower"] >= 0.99 * eps["eps_M"]["lower"]
    assert 0 < eps["eps_M_sdp"]["alpha"] < 1
    # eps_3 (21) from the sound ends, by hand, lies in the enclosure
    q = d["quantities"]
    fm = b["f_m"].to_dict()["lower"]
    bd, kap, bM = q["beta_d"]["lower"], q["kappa"]["upper"], q["beta_M"]["upper"]
    e3 = (bd * fm - kap) / (bd * bM)
    assert eps["eps_3"]["lower"] <= e3 * (1 + 1e-12) and e3 <= eps["eps_3"]["upper"] * (1 + 1e-9)
    assert math.isclose(q["kappa"]["value"], max(load_scenario(SPRING).gains.K_D))


def test_single_matrix_route_certifies_where_25_fails():
    # beta_d = 162.65 / 27 = 6.0: below kappa / f_m ~ 11.2 (25), above kappa / (4 f_m) ~ 2.8 (25')
    sc, cert, *_ = run(SPRING, overrides=["gains.B=[27,27]"])
    assert cert.condition("(25)").status == REFUTED and cert.condition("(18)").status == REFUTED
    assert cert.condition("(25')").status == PROVED and cert.condition("(18')").status == PROVED
    assert cert.verdict == CERTIFIED
    assert "single-matrix" in cert.statement[0] and "(25) itself fails" in cert.statement[0]


def test_table4_damping_is_not_certified_because_of_25():
    sc, cert, *_ = run(DATA / "cert_spring_table4_damping.toml")
    assert cert.verdict == NOT_CERTIFIED and cert.prop1 == NOT_CERTIFIED
    c25, c25s = cert.condition("(25)"), cert.condition("(25')")
    assert c25.status == REFUTED and c25s.status == REFUTED
    assert c25.lhs == pytest.approx(1.0) and c25.rhs > 100  # beta_d = 1 vs kappa/f_m
    assert any(r.startswith("(25) refuted") for r in cert.reasons)
    assert cert.condition("(41)").status == PROVED and cert.sec4 == CERTIFIED


def test_big_saturation_bounds_fail_41_only():
    sc, cert, *_ = run(DATA / "cert_spring_big_M.toml")
    assert cert.verdict == NOT_CERTIFIED
    assert cert.condition("(41)").status == REFUTED
    assert cert.condition("A4").status == NOT_REFUTED  # (41) is only sufficient (Remark 2)
    assert cert.condition("(25)").status == PROVED and cert.condition("(18)").status == PROVED
    assert any(r.startswith("(41) refuted") for r in cert.reasons)


def test_hard_saturation_for_P_is_not_an_SI_GSF():
    sc, cert, *_ = run(DATA / "cert_spring_sigma_h_P.toml")
    assert cert.condition("SAT.P").status == REFUTED
    assert cert.condition("SAT.F").status == PROVED
    assert cert.verdict == NOT_CERTIFIED


def test_plane_contact_is_not_applicable_but_evaluated():
    sc, cert, *_ = run(PLANE, workspace=PLANE_BOX)
    assert cert.verdict == NOT_APPLICABLE and cert.prop1 == NOT_APPLICABLE
    assert cert.condition("A2").status == REFUTED
    for cid in ("W", "A1", "(25)", "(25')", "(41)", "SAT.D", "(8)"):
        assert cert.condition(cid) is not None, cid
    assert cert.condition("(17)") is None and cert.condition("(18)") is None
    assert any("(17)" in n for n in cert.not_evaluated)
    assert cert.condition("(25)").status == REFUTED  # Table 4: beta_d = 1, kappa = 70
    assert cert.condition("(41)").status == REFUTED  # 29.9 N > 9.4 / 0.45 N
    text = " ".join(cert.statement)
    assert "does NOT cover" in text and "Assumption 2" in text and "(41)" in text
    q = cert.to_dict()["quantities"]
    assert q["beta_F"] is None and q["eps_2"] is not None


def test_a_condition_holds_only_on_the_whole_enclosure(spring):
    sc, cert, b, image, fr = spring
    c = cert.condition("(25)")
    # widen f_m's sound lower end until kappa / f_m passes beta_d: the attained end still passes
    fm = b["f_m"].to_dict()
    loose = dict(b)
    kappa = max(sc.gains.K_D)
    beta_d = min(a / x for a, x in zip(sc.gains.A, sc.gains.B, strict=True))
    loose["f_m"] = {**fm, "lower": 0.5 * kappa / beta_d}
    cert2 = certify(sc, loose, image=image, force_range=fr)
    c2 = cert2.condition("(25)")
    assert c.status == PROVED and c2.status == NOT_REFUTED and not c2.holds
    assert c2.margin < 0 < c2.margin_upper
    # a bound whose sound side is missing can never make a condition proved
    unsound = {k: {**v.to_dict(), "status": NOT_REFUTED} for k, v in b.items()}
    cert3 = certify(sc, unsound, image=image, force_range=fr, sound=False)
    assert cert3.verdict == NOT_CERTIFIED
    assert cert3.condition("(25)").status != PROVED


def test_certificate_is_plain_data(spring):
    import json

    from fpc_verify.recheck import jsonable

    _, cert, *_ = spring
    d = jsonable(cert.to_dict())
    text = json.dumps(d, allow_nan=False)
    assert '"verdict": "certified"' in text
    assert set(d["constants"]["mu_m"]) >= {"sampled", "lower", "upper", "status", "witness"}
    for c in d["conditions"]:
        assert set(c) >= {"id", "lhs", "rhs", "margin", "holds", "status"}
    assert set(d["eps"]) == {"eps_1", "eps_2", "eps_3", "eps_4", "eps_M", "eps_M_sdp"}
    assert dataclasses.is_dataclass(cert)


def test_corrections_match_the_proof_check():
    """Each correction the certificate uses: the printed step is refuted, its correction proved."""
    from fpc_verify.certify import CORRECTION_STEPS
    from fpc_verify.paper.proof import proof_modules, run_step

    wanted = set(CORRECTION_STEPS) | set(CORRECTION_STEPS.values()) | {"SM.vdot", "SM.small_eps"}
    found = {}
    for mod in proof_modules():
        for step in mod.steps() if hasattr(mod, "steps") else ():
            if step.id in wanted:
                found[step.id] = run_step(step).status
    assert set(found) == wanted
    for printed, corrected in CORRECTION_STEPS.items():
        assert found[printed] == REFUTED and found[corrected] == PROVED, (printed, corrected)
    assert found["SM.vdot"] == PROVED and found["SM.small_eps"] == PROVED
