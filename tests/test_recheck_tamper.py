"""Forged and tampered certificates: ``recheck`` rejects every one, naming the field.

The forger is careful: after each edit the digest is recomputed (it is an unkeyed sha256, so it
only catches accidents), and for the three forgeries of issue 10 every derived field is
recomputed with the package's own :func:`fpc_verify.certify.certify`. recheck must catch them by
re-deriving each claim from the robot and scenario files, never by trusting a label.
"""

from __future__ import annotations

import copy
import json
import shutil

import pytest

from fpc_verify.certificate_file import document, save, sha256_file
from fpc_verify.certify import CERTIFIED, certify
from fpc_verify.model.scenario import load_scenario
from fpc_verify.recheck import digest, recheck

from .test_certify import SPRING, constants_for, image_for, run


@pytest.fixture(scope="module")
def honest(tmp_path_factory):
    """(directory, certificate path, document) of an honest, certified SCARA certificate."""
    d = tmp_path_factory.mktemp("tamper")
    for name in ("scara_spring.toml", "scara.toml"):
        shutil.copy(SPRING.parent / name, d / name)
    sc, cert, *_ = run(d / "scara_spring.toml")
    assert cert.verdict == CERTIFIED
    doc = document(cert, sc)
    path = d / "cert.json"
    save(doc, path)
    rep = recheck(path)
    assert rep.ok, rep.failures
    return d, path, doc


def _write(tmp_path, doc, fix_digest=True):
    if fix_digest:
        doc["digest"] = digest(doc)
    out = tmp_path / "forged.json"
    out.write_text(json.dumps(doc))
    return out


def _rejected(path, *prefixes):
    rep = recheck(path)
    assert not rep.ok, "a tampered certificate passed recheck"
    for p in prefixes:
        assert any(f.startswith(p) for f in rep.failures), (p, rep.failures)
    return rep


def _recomputed(doc_src, scenario, bounds) -> dict:
    """What a forger gets by re-running the package's own certify on forged constants."""
    cert = certify(scenario, bounds)
    doc = document(cert, scenario)
    doc["files"] = copy.deepcopy(doc_src["files"])
    doc["digest"] = digest(doc)
    return doc


# ----------------------------------------------------------------- the three forgeries of issue 10


def test_forgery_constant_copied_under_another_key(honest, tmp_path):
    """(a) constants["f_m"] = constants["mu_m"], every field and the digest recomputed."""
    d, _, doc = honest
    sc = load_scenario(d / "scara_spring.toml")
    bounds = copy.deepcopy(doc["constants"])
    bounds["f_m"] = copy.deepcopy(bounds["mu_m"])
    forged = _recomputed(doc, sc, bounds)
    assert forged["constants"]["f_m"]["lower"] > 1.6  # the forged f_m (the true one is 0.089)
    rep = _rejected(_write(tmp_path, forged, fix_digest=False), "constants.f_m")
    assert not any(f.startswith("digest") for f in rep.failures)  # caught by recomputation


def test_forgery_B_J2_replaced_by_B_J1(honest, tmp_path):
    """(b) B_J2 := B_J1 makes u_M larger (26.7 N in place of 20.9 N)."""
    d, _, doc = honest
    sc = load_scenario(d / "scara_spring.toml")
    bounds = copy.deepcopy(doc["constants"])
    bounds["B_J2"] = copy.deepcopy(bounds["B_J1"])
    bounds["B_J2"]["name"] = "B_J2"  # even with the label fixed, the witness proves B_J1
    forged = _recomputed(doc, sc, bounds)
    assert forged["u_M"]["lower"] > 25
    _rejected(_write(tmp_path, forged, fix_digest=False), "constants.B_J2")


def test_forgery_robot_file_repointed(honest, tmp_path):
    """(c) computed honestly for a robot with friction x10, files.robot pointed at scara.toml."""
    d, _, doc = honest
    robot = (d / "scara.toml").read_text()
    fake = robot.replace(
        'value = 0.016366, unit = "N*m*s/rad"', 'value = 0.16366, unit = "N*m*s/rad"'
    )
    fake = fake.replace(
        'value = 0.019832, unit = "N*m*s/rad"', 'value = 0.19832, unit = "N*m*s/rad"'
    )
    assert fake != robot
    (tmp_path / "scara_x10.toml").write_text(fake)
    scen = (d / "scara_spring.toml").read_text().replace('"scara.toml"', '"scara_x10.toml"')
    (tmp_path / "scara_spring.toml").write_text(scen)
    sc = load_scenario(tmp_path / "scara_spring.toml")
    cert = certify(sc, constants_for(sc))
    forged = document(cert, sc)
    forged["files"]["robot"] = {
        "path": str((d / "scara.toml").resolve()),
        "sha256": sha256_file(d / "scara.toml"),
    }
    forged["digest"] = digest(forged)
    _rejected(_write(tmp_path, forged, fix_digest=False), "files.robot.path")


def test_forgery_robot_file_repointed_and_scenario_too(honest, tmp_path):
    """(c') the same, with files.scenario also pointed at the honest scenario file."""
    d, _, doc = honest
    robot = (d / "scara.toml").read_text()
    fake = robot.replace("value = 0.016366", "value = 0.16366")
    (tmp_path / "scara.toml").write_text(fake)
    shutil.copy(d / "scara_spring.toml", tmp_path / "scara_spring.toml")
    sc = load_scenario(tmp_path / "scara_spring.toml")
    image, fr = image_for(sc)
    forged = document(certify(sc, constants_for(sc), image=image, force_range=fr), sc)
    forged["files"] = copy.deepcopy(doc["files"])
    forged["digest"] = digest(forged)
    # the model recheck derives from the hashed files has the true friction: f_m differs
    _rejected(_write(tmp_path, forged, fix_digest=False), "constants.f_m")


# ------------------------------------------------------------------------------ tampered fields


def _set(path: str, value):
    def change(doc):
        *head, last = path.split("/")
        obj = doc
        for k in head:
            obj = obj[int(k)] if isinstance(obj, list) else obj[k]
        key = int(last) if isinstance(obj, list) else last
        obj[key] = value(obj[key]) if callable(value) else value

    return change


def _cond(doc, cid):
    return next(c for c in doc["conditions"] if c["id"] == cid)


def _outside(doc):
    q = doc["constants"]["B_J2"]["witness"]["other_side"]["q"]
    q[0] += 0.5


def _drop_condition(doc):
    doc["conditions"] = [c for c in doc["conditions"] if c["id"] != "(17)"]


def _flip_41(doc):
    _cond(doc, "(41)")["margin"] += 1.0


def _refute_25(doc):
    _cond(doc, "(25)")["status"] = "refuted"


def _holds_18(doc):
    _cond(doc, "(18)")["holds"] = False


def _gram(doc):
    g = doc["constants"]["mu_m"]["witness"]["gram0"]
    g[0][0] = "1/1000"


def _shrink_box(doc):
    w = doc["constants"]["mu_m"]["witness"]
    w["box"][0][1] = (w["box"][0][0] + w["box"][0][1]) / 2


def _tree(doc):
    doc["constants"]["B_J1"]["witness"]["faces"][0]["tree"] = "X"


def _swap_eq(doc):
    e = doc["equilibrium"]
    e["x_lower"], e["x_upper"] = e["x_upper"], e["x_lower"]


def _qstar(doc):
    doc["equilibrium"]["q_star"][0] += 0.01


def _extra_constant(doc):
    doc["constants"]["B_g3"] = copy.deepcopy(doc["constants"]["B_g2"])
    doc["constants"]["B_g3"]["name"] = "B_g3"


def _missing_constant(doc):
    del doc["constants"]["k_c"]


def _threshold(doc):
    w = doc["constants"]["B_J1"]["witness"]
    w["threshold"] = 0.30
    doc["constants"]["B_J1"]["upper"] = 0.30


def _mu_M_low(doc):
    doc["constants"]["mu_M"]["upper"] = 4.0


TAMPER = {
    "verdict": (_set("verdict", "not certified"), "verdict"),
    "proposition_1": (_set("proposition_1", "not applicable"), "proposition_1"),
    "section_4": (_set("section_4", "not certified"), "section_4"),
    "margin_41": (_flip_41, "conditions[(41)].margin"),
    "status_25": (_refute_25, "conditions[(25)].status"),
    "holds_18": (_holds_18, "conditions[(18)].holds"),
    "dropped_condition": (_drop_condition, "conditions"),
    "eps_3": (_set("quantities/eps_3/lower", lambda v: v * 1.5), "quantities.eps_3.lower"),
    "eps_M_view": (_set("eps/eps_M/upper", lambda v: v * 2), "eps.eps_M.upper"),
    "u_M": (_set("u_M/lower", 30.0), "u_M.lower"),
    "attained": (_set("attained/eps_M", 1.0), "attained.eps_M"),
    "kappa_min": (_set("kappa_min", 0.5), "kappa_min"),
    "f_m_raised": (_set("constants/f_m/lower", 0.2), "constants.f_m"),
    "mu_M_lowered": (_mu_M_low, "constants.mu_M"),
    "B_J1_threshold": (_threshold, "constants.B_J1"),
    "label_swap": (_set("constants/mu_m/name", "mu_M"), "constants.mu_m"),
    "side_swap": (_set("constants/f_m/side", "upper"), "constants.f_m"),
    "witness_claim": (_set("constants/k_c34/witness/claim", "k_c"), "constants.k_c34"),
    "witness_sign": (_set("constants/detJ_min/witness/sign", 2), "constants.detJ_min"),
    "witness_box": (_shrink_box, "constants.mu_m"),
    "witness_gram": (_gram, "constants.mu_m"),
    "witness_tree": (_tree, "constants.B_J1"),
    "other_side_outside": (_outside, "constants.B_J2"),
    "extra_constant": (_extra_constant, "constants.B_g3"),
    "missing_constant": (_missing_constant, "constants.k_c"),
    "gains": (_set("scenario_data/gains/K_P", [80.0, 80.0]), "scenario_data.gains.K_P"),
    "workspace": (_set("workspace/q1", [1.0, 1.3]), "workspace.q1"),
    "overrides": (_set("inputs/overrides", ["gains.B=[4, 4]"]), "scenario_data.gains.B"),
    "workspace_input": (_set("inputs/workspace", "q1=67:69,q2=-57:-55"), "constants.detJ_min"),
    "sdp_eps": (_set("sdp/eps_M_sdp", lambda v: v * 3), "conditions[(18')]"),
    "sdp_alpha": (_set("sdp/alpha", 1.5), "sdp.alpha"),
    "equilibrium_swap": (_swap_eq, "conditions[(17)]"),
    "equilibrium_q": (_qstar, "equilibrium"),
    "sound": (_set("sound", False), "reasons"),
    "statement": (_set("statement/0", "Everything is fine."), "statement[0]"),
    "corrections": (
        _set("corrections", ["(25): not needed [proof steps: P1.25 proved]"]),
        "corrections",
    ),
    "reasons": (_set("reasons", ["trust me"]), "reasons"),
    "force_range": (_set("force_range/upper/0", 1.0), "force_range.upper[0]"),
    "scenario_hash": (_set("files/scenario/sha256", "0" * 64), "files.scenario.sha256"),
}


@pytest.mark.parametrize("case", sorted(TAMPER))
def test_tampered_certificate_is_rejected(honest, tmp_path, case):
    _, _, doc = honest
    change, prefix = TAMPER[case]
    forged = copy.deepcopy(doc)
    change(forged)
    assert forged != doc
    _rejected(_write(tmp_path, forged), prefix)


def test_tamper_suite_is_large_enough():
    assert len(TAMPER) >= 20


def test_edited_robot_file_is_rejected(honest, tmp_path):
    """Editing the robot file after saving: the hash and the recomputed constants both fail."""
    d, path, _ = honest
    robot = d / "scara.toml"
    text = robot.read_text()
    try:
        robot.write_text(text.replace("value = 0.016366", "value = 0.16366"))
        _rejected(path, "files.robot.sha256", "constants.f_m")
    finally:
        robot.write_text(text)
    assert recheck(path).ok


# ------------------------------------------------- the statements of issue 11 (end-to-end 1'')


def _honest_with_statements(tmp_path_factory, scenario: str):
    """An honest certificate of ``robots/<scenario>`` with its statements, saved and accepted by
    recheck: (dir, path, doc, cert, recheck report)."""
    from fpc_verify.paper.statements import attach_statements

    d = tmp_path_factory.mktemp("tamper_" + scenario.removesuffix(".toml"))
    for name in (scenario, "scara.toml"):
        shutil.copy(SPRING.parent / name, d / name)
    sc, cert, *_ = run(d / scenario)
    attach_statements(cert, sc)
    doc = document(cert, sc)
    path = d / "cert.json"
    save(doc, path)
    rep = recheck(path)
    assert rep.ok, rep.failures
    return d, path, doc, cert, rep


@pytest.fixture(scope="module")
def wall_honest(tmp_path_factory):
    """An honest certificate of robots/scara_wall.toml, certified end to end by 1''."""
    d, path, doc, cert, rep = _honest_with_statements(tmp_path_factory, "scara_wall.toml")
    assert cert.verdict == CERTIFIED and cert.prop1 == "not applicable"
    assert any("obstructions are search output, not compared" in c for c in rep.checks)
    return d, path, doc


def _e2e(doc):
    return next(s for s in doc["statements"] if s["id"] == "1''")


def _V0_lowered(doc):
    e = _e2e(doc)
    e["numbers"]["V0_upper"] = 0.01


def _level_raised(doc):
    e = _e2e(doc)
    e["level"]["lower"] += 1.0
    e["numbers"]["l_star"][0] += 1.0


def _q_box_moved(doc):
    """A careful forger moves the Krawczyk box of q* and every number printed from it."""
    e = _e2e(doc)
    e["witness"]["q_center"][0] += 0.01
    e["numbers"]["q_star1"] = [v + 0.01 for v in e["numbers"]["q_star1"]]


def _prop1_certified(doc):
    doc["statements"][0]["verdict"] = "certified"


def _statements_dropped(doc):
    doc["statements"] = None


def _e2e_status(doc):
    _e2e(doc)["status"] = "proved"


WALL_TAMPER = {
    "V0_upper": (_V0_lowered, "statements[1''].numbers.V0_upper"),
    "level": (_level_raised, "statements[1''].level.lower"),
    "q_star_box": (_q_box_moved, "statements[1''].checks"),
    "status": (_e2e_status, "statements[1''].status"),
    "prop1_flipped": (_prop1_certified, "statements[1].verdict"),
    "frame": (_set("scenario_data/frame", "world"), "scenario_data.frame"),
    "dropped": (_statements_dropped, "verdict"),  # then the verdict is Proposition 1's
}


@pytest.mark.parametrize("case", sorted(WALL_TAMPER))
def test_tampered_statement_is_rejected(wall_honest, tmp_path, case):
    _, _, doc = wall_honest
    change, prefix = WALL_TAMPER[case]
    forged = copy.deepcopy(doc)
    change(forged)
    assert forged != doc
    _rejected(_write(tmp_path, forged), prefix)


def test_obstructions_are_search_output_and_not_compared(wall_honest, tmp_path):
    """recheck does not search again; an obstruction in the file decides nothing (the verdict is
    recomputed without it), so it is left out of the comparison, as the report says."""
    _, _, doc = wall_honest
    forged = copy.deepcopy(doc)
    _e2e(forged)["obstructions"] = [{"q_rad": [1.0, -1.0], "kind": "singular"}]
    rep = recheck(_write(tmp_path, forged))
    assert rep.ok, rep.failures


# ------------------------------------- the local statement (world-frame gains on a plane)


@pytest.fixture(scope="module")
def world_honest(tmp_path_factory):
    """An honest certificate of Table 4 (world frame): 1'' not covered, the local entry cited."""
    d, path, doc, cert, _ = _honest_with_statements(tmp_path_factory, "scara_experiment.toml")
    local = next(s for s in cert.statements if s["id"] == "local")
    assert local["status"] == "cited" and local["verdict"] == CERTIFIED, local
    return d, path, doc


def _local(doc):
    return next(s for s in doc["statements"] if s["id"] == "local")


def _P_broken(doc):
    _local(doc)["numbers"]["P[1,1]"] = -1.0


def _local_refuted(doc):
    _local(doc)["status"] = "refuted"


def _local_qstar_moved(doc):
    _local(doc)["numbers"]["q*_1"] += 0.05


LOCAL_TAMPER = {
    "P": (_P_broken, "statements[local]"),
    "status": (_local_refuted, "statements[local]"),
    "q_star": (_local_qstar_moved, "statements[local]"),
}


@pytest.mark.parametrize("case", sorted(LOCAL_TAMPER))
def test_tampered_local_statement_is_rejected(world_honest, tmp_path, case):
    _, _, doc = world_honest
    change, prefix = LOCAL_TAMPER[case]
    forged = copy.deepcopy(doc)
    change(forged)
    assert forged != doc
    _rejected(_write(tmp_path, forged), prefix)
