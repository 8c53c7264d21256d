"""Issue 10.2: the certificate's corrections come from this run's proof steps, not a literal."""

from __future__ import annotations

import copy
from types import SimpleNamespace

import pytest

from fpc_verify.kernel.status import CITED, ERROR, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.paper.corrections import CORRECTION_TABLE, apply_corrections, confirmed_corrections

IDS = [i for _, r, c in CORRECTION_TABLE for i in (*r, *c)]
PRINTED = {i for _, r, _ in CORRECTION_TABLE for i in r}


def results(**changed):
    out = {i: SimpleNamespace(status=REFUTED if i in PRINTED else PROVED, evidence="") for i in IDS}
    for k, v in changed.items():
        out[k.replace("_", ".", 1)] = SimpleNamespace(status=v, evidence="check raised: boom")
    return out


def test_all_corrections_listed_when_their_steps_have_the_statuses():
    listed, missing = confirmed_corrections(results())
    assert len(listed) == len(CORRECTION_TABLE) and not missing
    assert "[proof steps: P1.34 refuted, P1.34c proved]" in listed[0]


@pytest.mark.parametrize(
    "step, status",
    [("P1_34c", NOT_REFUTED), ("P1_34c", ERROR), ("P1_34", PROVED), ("S4_39c", REFUTED)],
)
def test_a_correction_disappears_when_a_step_changes(step, status):
    listed, missing = confirmed_corrections(results(**{step: status}))
    sid = step.replace("_", ".", 1)
    assert len(listed) == len(CORRECTION_TABLE) - 1
    assert not any(f"{sid} " in t for t in listed)
    assert len(missing) == 1 and f"{sid} {status}" in missing[0]
    if status == ERROR:
        assert "boom" in missing[0]


def test_cited_corrected_step_is_accepted_and_tagged():
    listed, _ = confirmed_corrections(results(**{"P1_Vcpd": CITED}))
    assert any("P1.Vcpd cited" in t for t in listed)


def test_a_missing_confirmation_withdraws_a_certified_verdict(monkeypatch):
    import fpc_verify.paper.statement as st

    monkeypatch.setattr(st, "statement", lambda cert, sc: [f"verdict {cert.verdict}"])
    cert = SimpleNamespace(
        verdict="certified", prop1="certified", sec4="certified", reasons=[], statement=[]
    )
    ok = apply_corrections(copy.copy(cert), None, results())
    assert ok.verdict == "certified" and len(ok.corrections) == len(CORRECTION_TABLE)
    bad = apply_corrections(copy.copy(cert), None, results(P1_33c=ERROR))
    assert bad.verdict == "not certified" and bad.statement == ["verdict not certified"]
    assert any("P1.33c error" in r for r in bad.reasons)


def test_the_real_steps_confirm_every_correction():
    listed, missing = confirmed_corrections()
    assert not missing and len(listed) == len(CORRECTION_TABLE)
