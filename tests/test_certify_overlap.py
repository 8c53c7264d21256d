"""certify_scenario: the correction steps checked beside the statements and repairs (issue 15)
give the plain order's answer, also when a correction is not confirmed."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

import fpc_verify.certify as C
from fpc_verify.kernel.status import ERROR
from fpc_verify.model.scenario import load_scenario

from .conftest import ROBOTS

SPRING = ROBOTS / "scara_spring.toml"


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return tmp_path_factory.mktemp("cache")  # the constants are computed once for the module


@pytest.fixture
def fresh_steps(monkeypatch, store):
    monkeypatch.setenv("FPC_VERIFY_CACHE", str(store))
    monkeypatch.setattr(C._CorrectionSteps, "_done", None)  # checked again in this test


def _steps_in_a_child() -> dict:
    """The real step results, checked in a forked child: run here, they would leave sympy's and
    the proof modules' memoised state behind, which changes the digits of later evidence
    (tests/test_proof_docs.py compares those byte for byte)."""
    import os

    from fpc_verify.parallel import Background

    old = os.environ.get("FPC_VERIFY_WORKERS")
    os.environ["FPC_VERIFY_WORKERS"] = "2"
    try:
        bg = Background(C._step_results)
        assert bg.forked
        return bg.result()
    finally:
        if old is None:
            del os.environ["FPC_VERIFY_WORKERS"]
        else:
            os.environ["FPC_VERIFY_WORKERS"] = old


def _broken(step: str):
    real = _steps_in_a_child()

    def results():
        return {**real, step: (ERROR, "boom (test)")}

    return results


def test_an_unconfirmed_correction_withdraws_proposition_1(monkeypatch, fresh_steps):
    monkeypatch.setenv("FPC_VERIFY_WORKERS", "2")  # the steps in a child, beside the rest
    sc = load_scenario(SPRING)
    good = C.certify_scenario(sc, 300, repairs=False)
    assert good.verdict == C.CERTIFIED and len(good.corrections) == 5
    assert "proof steps" in good.timings["stages"] and good.timings["wall"] > 0
    monkeypatch.setattr(C._CorrectionSteps, "_done", None)
    monkeypatch.setattr(C, "_step_results", _broken("P1.33c"))
    bad = C.certify_scenario(sc, 300, repairs=False)
    assert bad.prop1 == C.NOT_CERTIFIED and bad.sec4 == C.NOT_CERTIFIED
    assert len(bad.corrections) == 4 and not any(c.startswith("(33)") for c in bad.corrections)
    assert any("P1.33c error (boom (test))" in r for r in bad.reasons)
    # the plain order: corrections first, then the statements (1' end to end may certify)
    by = {s["id"]: s for s in bad.statements}
    e2e = by.get("1'", {}).get("verdict") == C.CERTIFIED
    assert bad.verdict == (C.CERTIFIED if e2e else C.NOT_CERTIFIED)


def test_corrections_from_a_proof_check_of_the_same_run(monkeypatch, fresh_steps):
    monkeypatch.setenv("FPC_VERIFY_WORKERS", "1")
    sc = load_scenario(SPRING)
    real = C._step_results
    steps = {
        k: SimpleNamespace(status=st, evidence=ev) for k, (st, ev) in _steps_in_a_child().items()
    }
    report = SimpleNamespace(by_id=lambda: steps)  # as a ProofReport of this run answers
    seen = []

    def proofs():
        seen.append(1)
        return report

    monkeypatch.setattr(C, "_step_results", lambda: pytest.fail("steps checked twice"))
    cert = C.certify_scenario(sc, 300, repairs=False, proofs=SimpleNamespace(result=proofs))
    assert seen and len(cert.corrections) == 5 and cert.verdict == C.CERTIFIED
    steps.pop("P1.34c")  # a proof check without a step: checked on their own
    monkeypatch.setattr(C, "_step_results", real)
    monkeypatch.setattr(C._CorrectionSteps, "_done", None)
    monkeypatch.setenv("FPC_VERIFY_WORKERS", "2")  # checked in a child, not here (see above)
    again = C.certify_scenario(sc, 300, repairs=False, proofs=SimpleNamespace(result=proofs))
    assert len(again.corrections) == 5
