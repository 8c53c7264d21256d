"""Saved certificates: recheck accepts one as saved and rejects any hand edit, naming the field."""

from __future__ import annotations

import json
import shutil

import pytest

from fpc_verify.certificate_file import document, save
from fpc_verify.cli import main
from fpc_verify.errors import InputError
from fpc_verify.recheck import digest, recheck

from .test_certify import SPRING, run


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    d = tmp_path_factory.mktemp("cert")
    for name in ("scara_spring.toml", "scara.toml"):
        shutil.copy(SPRING.parent / name, d / name)
    sc, cert, *_ = run(d / "scara_spring.toml")
    path = d / "cert.json"
    save(document(cert, sc), path)
    return path


def _edit(saved, tmp_path, change, fix_digest=True):
    doc = json.loads(saved.read_text())
    change(doc)
    if fix_digest:  # a careful forger recomputes the digest: the recomputation must still catch it
        doc["digest"] = digest(doc)
    out = tmp_path / "edited.json"
    out.write_text(json.dumps(doc))
    return out


def test_saved_certificate_rechecks(saved):
    rep = recheck(saved)
    assert rep.ok, rep.failures
    assert any("digest matches" in c for c in rep.checks)
    assert any(c.startswith("constants.mu_m") for c in rep.checks)
    assert main(["recheck", str(saved)]) == 0


def test_edited_eps_is_detected(saved, tmp_path):
    def change(doc):
        doc["quantities"]["eps_3"]["lower"] *= 1.5

    rep = recheck(_edit(saved, tmp_path, change))
    assert not rep.ok
    assert any(f.startswith("quantities.eps_3.lower") for f in rep.failures), rep.failures


def test_edited_margin_and_gain_are_detected(saved, tmp_path):
    def change(doc):
        c = next(c for c in doc["conditions"] if c["id"] == "(41)")
        c["margin"] += 1.0
        doc["scenario_data"]["gains"]["B"][0] = 4.0

    rep = recheck(_edit(saved, tmp_path, change))
    assert any(f.startswith("conditions[(41)].margin") for f in rep.failures), rep.failures
    assert any(f.startswith("scenario_data.gains.B[0]") for f in rep.failures), rep.failures


def test_tightened_bound_is_detected(saved, tmp_path):
    def change(doc):
        b = doc["constants"]["f_m"]
        b["lower"] = b["sampled"] * 1.5  # a "bound" above the attained minimum is false

    rep = recheck(_edit(saved, tmp_path, change))
    assert any(f.startswith("constants.f_m") for f in rep.failures), rep.failures


def test_edit_without_new_digest_is_detected(saved, tmp_path):
    def change(doc):
        doc["statement"][0] = "Everything is fine."

    rep = recheck(_edit(saved, tmp_path, change, fix_digest=False))
    assert any(f.startswith("digest") for f in rep.failures)
    assert any(f.startswith("statement[0]") for f in rep.failures)
    assert main(["recheck", str(tmp_path / "edited.json")]) == 1


def test_changed_scenario_file_is_detected(saved, tmp_path):
    scen = saved.parent / "scara_spring.toml"
    text = scen.read_text()
    try:
        scen.write_text(text.replace("K_D = [1, 1]", "K_D = [2, 2]"))
        rep = recheck(saved)
        assert any(f.startswith("files.scenario.sha256") for f in rep.failures)
        assert any(f.startswith("scenario_data.gains.K_D") for f in rep.failures)
    finally:
        scen.write_text(text)


def test_malformed_json_is_bad_input(tmp_path, capsys):
    bad = tmp_path / "broken.json"
    bad.write_text('{"format": "fpc-verify certificate 1", ')
    with pytest.raises(InputError) as e:
        recheck(bad)
    assert str(bad) in e.value.line()
    assert main(["recheck", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "malformed JSON" in err and "Traceback" not in err


def test_corrections_checked_against_the_table_and_said_not_rerun(saved, tmp_path):
    from fpc_verify.paper.corrections import confirmed_corrections

    from .test_corrections import results

    listed, _ = confirmed_corrections(results(P1_Vcpd="cited"))  # what certify-gains lists

    def listing(doc):
        doc["corrections"] = list(listed)

    good = _edit(saved, tmp_path, listing)
    rep = recheck(good)
    assert rep.ok, rep.failures
    line = next(c for c in rep.checks if c.startswith("corrections:"))
    assert "5 listed" in line and "not re-run" in line and "check-proofs" in line

    def retag(doc):  # the printed step claimed proved: not a status the table allows
        doc["corrections"] = [c.replace("P1.34 refuted", "P1.34 proved") for c in listed]

    def twice(doc):
        doc["corrections"] = listed + listed[:1]

    def drop_step(doc):  # a tag list that leaves out one of the entry's steps
        doc["corrections"] = [c.replace(", P1.Vcpd cited", "") for c in listed]

    def invented(doc):
        doc["corrections"] = [
            *listed,
            "(17): the equilibrium is unique [proof steps: P1.17 proved]",
        ]

    for change in (retag, twice, drop_step, invented):
        rep = recheck(_edit(saved, tmp_path, change))
        assert not rep.ok and any(f.startswith("corrections:") for f in rep.failures), change
