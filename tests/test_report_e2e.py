"""The real pipeline: certify-gains' certificate, the proof check and both simulations, for
both bundled scenarios, into HTML, LaTeX and PDF. Slow (minutes): ``pytest -m slow``."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile

import pytest

from fpc_verify.model.scenario import load_scenario
from fpc_verify.report import build_report, render_html, render_latex
from fpc_verify.report.data import HEADLINES
from fpc_verify.report.latex import compile_pdf
from tests.test_report_support import ROOT, SCENARIOS, StrictHTMLChecker

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module", params=sorted(SCENARIOS))
def real(request):
    rel = os.path.relpath(SCENARIOS[request.param], ROOT)
    cwd = os.getcwd()
    os.chdir(ROOT)  # relative paths, as a user in a checkout would type them
    try:
        sc = load_scenario(rel)
        data = build_report(sc, output="report.html")
    finally:
        os.chdir(cwd)
    return sc, data


def test_every_section_computed(real):
    _, data = real
    for key in ("certificate", "proofs", "simulation"):
        assert data[key]["available"], data[key].get("error")
    assert data["proofs"]["steps"] and data["proofs"]["assumption_checks"]
    assert data["certificate"]["constants"] and data["certificate"]["conditions"]
    assert len(data["simulation"]["runs"]) == 2 and len(data["simulation"]["plots"]) == 5


def test_verdict_on_top_matches_the_certificate(real):
    _, data = real
    html = render_html(data)
    headline = HEADLINES[data["certificate"]["verdict"]]
    assert headline.startswith("CERTIFIED") == (data["certificate"]["verdict"] == "certified")
    assert f'id="verdict">{headline}' in html.split("<main>")[0]


def test_real_report_is_valid_and_clean(real):
    _, data = real
    html, tex = render_html(data), render_latex(data)
    assert StrictHTMLChecker().check(html) == []
    for text in (html, tex):
        for p in (str(ROOT), tempfile.gettempdir(), os.path.expanduser("~"), sys.prefix):
            assert p not in text, p


@pytest.mark.skipif(shutil.which("pdflatex") is None, reason="pdflatex not installed")
def test_real_report_compiles(real):
    _, data = real
    assert compile_pdf(render_latex(data)).startswith(b"%PDF-")


def test_cli_as_a_new_user(tmp_path):
    out = tmp_path / "scara.html"
    exe = shutil.which("fpc-verify")
    cmd = ([exe] if exe else [sys.executable, "-m", "fpc_verify"]) + [
        "report",
        "robots/scara_experiment.toml",
        "-o",
        str(out),
        "--no-simulation",
    ]
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=1800, check=False)
    assert res.returncode == 0, res.stderr[-3000:]
    html = out.read_text(encoding="utf-8")
    assert "fpc-verify report robots/scara_experiment.toml --output" in html
    assert StrictHTMLChecker().check(html) == []
