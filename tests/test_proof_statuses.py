"""Issue 10.1/10.2: the five statuses of the step engine, and verdicts that follow computation."""

from __future__ import annotations

import sympy as sp

from fpc_verify.kernel.status import CITED, ERROR, NOT_REFUTED, PROVED, REFUTED, STATUSES
from fpc_verify.paper.proof import Outcome, ProofReport, Step, run_step, settle_citations


def _step(sid, status=PROVED, uses=(), cites=None, boom=False):
    def check():
        if boom:
            raise ZeroDivisionError("division by zero in the check")
        return Outcome(status, f"{sid} evidence", "test")

    return Step(sid, "(1)", "lemma", sid, lambda: sp.true, check, uses=uses, cites=cites)


def _run(*steps):
    return settle_citations([run_step(s, "m") for s in steps])


def test_five_statuses():
    assert STATUSES == ("proved", "cited", "refuted", "not refuted", "error")


def test_an_exception_is_error_with_its_message_and_fails_the_run():
    (r,) = _run(_step("X", boom=True))
    assert r.status == ERROR and "ZeroDivisionError: division by zero" in r.evidence
    rep = ProofReport([r], [])
    assert rep.exit_code() == 1 and any(f.startswith("X (1): error") for f in rep.failures())


def test_cited_stands_only_on_established_steps():
    th = "LaSalle's invariance principle (Khalil, Thm 4.4)"
    res = _run(_step("A"), _step("B", CITED, ("A",), "IVT"), _step("C", CITED, ("A", "B"), th))
    assert [r.status for r in res] == [PROVED, CITED, CITED]
    assert res[2].to_dict()["cites"] == th and res[2].to_dict()["uses"] == ["A", "B"]
    rep = ProofReport(res, ["C"])
    t = rep.tally()
    assert (t["proved"], t["cited"]) == (1, 2) and rep.exit_code() == 0
    assert [c["theorem"] for c in t["cites"]] == ["IVT", th]


def test_cited_inherits_the_weakest_of_what_it_uses():
    for bad, want in ((REFUTED, REFUTED), (NOT_REFUTED, NOT_REFUTED)):
        res = _run(_step("A", bad), _step("B", CITED, ("A",), "IVT"))
        assert res[1].status == want and "A " + bad in res[1].evidence
    res = _run(_step("A", boom=True), _step("B", CITED, ("A",), "IVT"))
    assert res[1].status == ERROR
    (r,) = _run(_step("B", CITED, ("nowhere",), "IVT"))
    assert r.status == ERROR and "nowhere" in r.evidence
    # a chain: the failure travels through a cited step to the next
    res = _run(_step("A", REFUTED), _step("B", CITED, ("A",), "T"), _step("C", CITED, ("B",), "T"))
    assert res[2].status == REFUTED


def test_a_theorem_step_cannot_claim_proved_and_a_plain_step_cannot_cite():
    (r,) = _run(_step("A", PROVED, ("x",), "T"))
    assert r.status == ERROR
    (r,) = _run(_step("A", CITED))
    assert r.status == ERROR


def test_no_step_of_the_paper_is_proved_by_theorem_application():
    from fpc_verify.paper.proof import run_steps

    res, _ = run_steps()
    by = {r.id: r for r in res}
    for r in res:
        assert r.method != "theorem application", r.id
        if r.cites:
            assert r.status == CITED and r.uses, r.id
    for sid in ("P1.finalc", "P1.18", "B.A", "L.5", "P1.17c", "S4.final"):
        assert by[sid].status == CITED, sid
    for sid in ("B.64", "B.66", "B.67", "B.W1c", "P1.17m"):
        assert by[sid].status == PROVED, sid
    assert "checked structurally" in by["B.64"].evidence


def test_cert_step_checks_the_other_factors():
    """A factor that is not provably > 0 leaves the step unproved."""
    from fpc_verify.paper.proofs import _checks

    eps, a = sp.Symbol("eps", positive=True), sp.Symbol("a", real=True)
    assert _checks.positive(eps**2 * (1 + eps))
    assert not _checks.positive(a * eps) and not _checks.positive(eps - 1)


def test_phi_monotonicity_is_machine_checked():
    from fpc_verify.paper.proofs import proposition1 as p1

    assert p1._check_phi_increasing().status == PROVED
    slopes = p1._phi_slopes(p1.model(2))
    assert all(len(sp.Add.make_args(sp.expand(s))) == 2 for s in slopes)


def test_37_is_refuted_only_where_dvdt_is_nonzero():
    """(37) is refuted by evaluating dV/dt at the witness; moved onto the equilibrium
    (s_F + s_P = 0) the same check finds dV/dt = 0 and no longer refutes."""
    from fpc_verify.paper.proofs import proposition1_vdot as v

    assert v._check37().status == REFUTED
    half = sp.Rational(1, 2)
    for fb, xb in (((0, 0), (0, 0)), ((half, half), (-half, -half))):
        out = v._check37({"fbar": fb, "xbar": xb, "eps": sp.Rational(1, 4)})
        assert out.status == NOT_REFUTED, out.evidence
    other = v._check37({"fbar": (1, 0), "xbar": (0, 0), "eps": sp.Rational(1, 3)})
    assert other.status == REFUTED and "1/3" in other.evidence
