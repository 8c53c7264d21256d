"""``fpc-verify report`` and ``write_report``: formats, bad input, no partial files.

The three computations are replaced by the small results of ``test_report_support`` here
(their own tests live with issues 4-6; the real pipeline runs in ``test_report_e2e.py``).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys

import pytest

import fpc_verify.report.compute as compute
import fpc_verify.report.latex as latex
from fpc_verify.cli import main
from fpc_verify.model.scenario import load_scenario
from fpc_verify.report import command_line, report_path, write_report
from fpc_verify.report.data import Unavailable
from tests.test_report_support import (
    SCENARIOS,
    StrictHTMLChecker,
    certificate_dict,
    proofs_dict,
    simulation_results,
)


@pytest.fixture
def fake_results(monkeypatch):
    calls = []

    def cert(scenario, samples=None, progress=False):
        calls.append(("certificate", samples))
        return certificate_dict(joints=[s.name for s in scenario.robot.q])

    def proofs(scenario):
        calls.append(("proofs", None))
        return proofs_dict(scenario.name)

    def sims(scenario, controllers=compute.CONTROLLERS):
        calls.append(("simulation", None))
        return simulation_results(scenario)

    monkeypatch.setenv("FPC_VERIFY_WORKERS", "1")  # the plain order (no proof check forked)
    monkeypatch.setattr(compute, "run_certificate", cert)
    monkeypatch.setattr(compute, "run_proofs", proofs)
    monkeypatch.setattr(compute, "run_simulations", sims)
    return calls


def test_report_command_writes_html(tmp_path, fake_results, capsys):
    out = tmp_path / "scara.html"
    code = main(["report", str(SCENARIOS["scara"]), "-o", str(out), "--samples", "500"])
    assert code == 0
    text = out.read_text(encoding="utf-8")
    assert StrictHTMLChecker().check(text) == []
    assert [c[0] for c in fake_results] == ["certificate", "proofs", "simulation"]
    assert ("certificate", 500) in fake_results
    assert f"fpc-verify report {SCENARIOS['scara']} --output {out} --samples 500" in text
    assert "report written to" in capsys.readouterr().out
    assert [p.name for p in tmp_path.iterdir()] == ["scara.html"]  # no temporary left


def test_report_command_tex_and_skipped_simulation(tmp_path, fake_results):
    out = tmp_path / "scara.tex"
    assert (
        main(["report", str(SCENARIOS["scara"]), "-o", str(out), "--no-simulation", "--quiet"]) == 0
    )
    tex = out.read_text(encoding="utf-8")
    assert tex.startswith("\\documentclass") and "simulation not run" in tex
    assert "simulation" not in [c[0] for c in fake_results]


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="pdflatex not installed")
def test_write_report_pdf(tmp_path):
    sc = load_scenario(SCENARIOS["anthropomorphic"])
    out = tmp_path / "a.pdf"
    write_report(
        out,
        sc,
        certificate=certificate_dict(joints=["q1", "q2", "q3"]),
        proofs=proofs_dict(),
        simulation=simulation_results(sc),
        argv=["certify-gains", str(SCENARIOS["anthropomorphic"]), "--report", str(out)],
    )
    assert out.read_bytes().startswith(b"%PDF-")


def test_write_report_computes_what_is_missing(tmp_path, fake_results):
    sc = load_scenario(SCENARIOS["scara"])
    write_report(tmp_path / "r.html", sc, certificate=certificate_dict())
    assert [c[0] for c in fake_results] == ["proofs", "simulation"]


def test_missing_api_is_reported_and_exit_1(tmp_path, fake_results, monkeypatch, capsys):
    monkeypatch.setattr(
        compute,
        "run_proofs",
        lambda sc: Unavailable("proof check", "paper.proof is missing"),
    )
    out = tmp_path / "r.html"
    assert main(["report", str(SCENARIOS["scara"]), "-o", str(out), "--quiet"]) == 1
    assert "proof check unavailable: paper.proof is missing" in out.read_text()
    assert "warning: proof check unavailable" in capsys.readouterr().err


@pytest.mark.parametrize(
    "name, problem",
    [
        ("r.docx", "expected a .html, .tex or .pdf file name"),
        ("nodir/r.html", "does not exist"),
    ],
)
def test_bad_output_is_one_line_exit_2(tmp_path, fake_results, capsys, name, problem):
    out = tmp_path / name
    assert main(["report", str(SCENARIOS["scara"]), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("error: command line: --output: ")
    assert problem in err
    assert not out.exists() and fake_results == []  # checked before any work


def test_pdf_without_pdflatex_says_how_to_get_it(tmp_path, fake_results, monkeypatch, capsys):
    monkeypatch.setattr(latex.shutil, "which", lambda name: None)
    out = tmp_path / "r.pdf"
    assert main(["report", str(SCENARIOS["scara"]), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "pdflatex" in err and "apt-get install texlive-latex-base" in err
    assert not out.exists() and list(tmp_path.iterdir()) == []
    with pytest.raises(argparse.ArgumentTypeError, match="needs pdflatex"):
        report_path(str(out))


def test_bad_scenario_leaves_nothing(tmp_path, fake_results, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[scenario]\nname = 'x'\n")
    out = tmp_path / "r.html"
    assert main(["report", str(bad), "-o", str(out)]) == 2
    assert capsys.readouterr().err.startswith(f"error: {bad}")
    assert not out.exists()


def test_failed_render_leaves_no_partial_file(tmp_path, fake_results, monkeypatch):
    import fpc_verify.report as report

    def boom(data):
        raise RuntimeError("render failed")

    monkeypatch.setattr(report, "render_html", boom)
    out = tmp_path / "r.html"
    with pytest.raises(RuntimeError):
        write_report(out, load_scenario(SCENARIOS["scara"]))
    assert list(tmp_path.iterdir()) == []


def test_command_line_inverts_argparse():
    ns = argparse.Namespace(
        scenario="robots/s.toml",
        json=False,
        workspace=None,
        set=["gains.B=[1,1]", "gains.A=[2,2]"],
        samples=500,
        out=None,
        sampled_only=True,
        report="r.html",
        _run=print,
    )
    assert command_line("certify-gains", ns) == [
        "certify-gains",
        "robots/s.toml",
        "--set",
        "gains.B=[1,1]",
        "--set",
        "gains.A=[2,2]",
        "--samples",
        "500",
        "--sampled-only",
        "--report",
        "r.html",
    ]


def test_report_help_runs():
    res = subprocess.run(
        [sys.executable, "-m", "fpc_verify", "report", "--help"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert res.returncode == 0 and "--output" in res.stdout and ".pdf" in res.stdout


def test_simulator_refusal_becomes_a_section_note(monkeypatch):
    import fpc_verify.sim.simulate as simulate_mod
    from fpc_verify.errors import InputError

    def refuse(sc, controller="estimator", record=True, options=None):
        raise InputError(sc.source, "initial.q", "q(0) is a singular configuration")

    monkeypatch.setattr(simulate_mod, "simulate", refuse)
    out = compute.run_simulations(load_scenario(SCENARIOS["scara"]))
    assert isinstance(out, Unavailable)
    assert "initial.q: q(0) is a singular configuration" in out.to_dict()["error"]
