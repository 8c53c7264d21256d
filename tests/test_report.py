"""Report views: every section present, verdict on top, valid HTML, escaping, path hygiene."""

from __future__ import annotations

import hashlib
import json
import os
import re
import site
import tempfile
from html import unescape
from pathlib import Path

import pytest

from fpc_verify.model.scenario import load_scenario
from fpc_verify.report import gather, render, render_html, render_latex
from fpc_verify.report.data import Unavailable
from fpc_verify.report.latex import escape_tex
from fpc_verify.report.plots import decimate, nice_ticks
from fpc_verify.report.provenance import machine_paths, redact
from tests.test_report_support import (
    NASTY,
    SCENARIOS,
    StrictHTMLChecker,
    certificate_dict,
    proofs_dict,
    simulation_results,
)

SECTION_IDS = ("summary", "scenario", "model", "proofs", "certificate", "simulation", "provenance")


@pytest.fixture(scope="module", params=sorted(SCENARIOS))
def case(request):
    sc = load_scenario(SCENARIOS[request.param])
    joints = [s.name for s in sc.robot.q]
    data = gather(
        sc,
        certificate_dict(joints=joints),
        proofs_dict(sc.name),
        simulation_results(sc),
        output="report.html",
    )
    return request.param, sc, data, render_html(data), render_latex(data)


def test_data_is_plain_json(case):
    _, _, data, _, _ = case
    assert json.loads(json.dumps(data, allow_nan=False)) == data


def test_every_section_in_html(case):
    name, sc, _, html, _ = case
    for sid in SECTION_IDS:
        assert f'id="{sid}"' in html, sid
    for key in ("H", "C", "g", "J"):  # the model in MathML
        block = html.split(f'id="matrix-{key}"')[1].split("</div>\n</div>")[0]
        assert "<math" in block and "<mi>" in block, key
    for step in ("P7.a", "P1.33", "P1.33c", "P1.34"):
        assert f'id="step-{step}"' in html
    assert "Correction P1.33c" in html  # the refuted step shows its correction
    assert "Assumption 2 (K_e diagonal PD)" in html and 'class="status fails"' in html
    for const in ("mu_m", "k_c34", "B_J1"):
        assert f'<td class="mono">{const}</td>' in html
    rows = {r.split("</td>")[0]: r for r in html.split('<tr><td class="mono">')[1:]}
    assert "≥ 0.2</td>" in rows["mu_m"]  # proved: the sound end, with its direction
    assert (
        "arb Taylor-model subdivision (12 leaves); attained at q = [28.6479, 57.2958]"
        in (rows["mu_m"])
    )
    assert "not proved" in rows["k_c34"] and "1.5</td>" in rows["k_c34"]  # sampled only
    assert "eps_M_sdp" in html and "(41)" in html and "margin" in html
    assert "certify-gains robots/x.toml --set 'gains.B=[0.19,0.19]'" in unescape(html)  # repair
    assert "velocity estimator (9)-(10)</th>" in html and "backward difference</th>" in html
    for pid in (
        "fig-position",
        "fig-force",
        "fig-velocity",
        "fig-backward-difference",
        "fig-torque",
    ):
        fig = html.split(f'id="{pid}"')[1].split("</figure>")[0]
        assert fig.count("<polyline") >= 1, pid
    torque = html.split('id="fig-torque"')[1].split("</figure>")[0]
    assert torque.count('class="limit"') >= 2 * sc.robot.n  # +-T_i drawn
    for f in (sc.source, sc.robot.source):
        assert hashlib.sha256(Path(f).read_bytes()).hexdigest() in html
    assert "fpc-verify report" in html and "report.html" in html


def test_every_section_in_latex(case):
    _, sc, _, _, tex = case
    for title in (
        "Scenario",
        "Robot model",
        "Proof check",
        "Certificate",
        "Simulation",
        "Provenance",
    ):
        assert f"\\subsection{{{title}}}" in tex
    assert "H(q) =" in tex or "H_{11} &=" in tex
    assert r"C(q,\dot{q}) =" in tex or "C_{12} &=" in tex
    assert r"\texttt{P1.33c}" in tex and "correction P1.33c" in tex
    assert r"Assumption 2 (K\_e diagonal PD)" in tex
    assert r"\texttt{k\_\allowbreak{}c34}" in tex and r"\texttt{eps\_M\_sdp}" in tex
    assert tex.count(r"\begin{figure}") == 5 and tex.count(r"\put(0,0){\fpcliteral{q") == 5
    assert hashlib.sha256(Path(sc.source).read_bytes()).hexdigest() in tex


def test_big_matrices_are_broken_into_lines(case):
    name, _, data, _, tex = case
    C = next(m for m in data["model"]["matrices"] if m["key"] == "C")
    if name == "anthropomorphic":  # 3-DOF C is too long for one formula
        assert not C["whole"] and C["entries"]
        assert all(len("".join(t["tex"] for t in r["terms"])) < 200 for r in C["rows"])
        assert "C_{11} &=" in tex
    else:
        assert C["whole"]


@pytest.mark.parametrize(
    "verdict, headline, cls",
    [
        ("not certified", "NOT CERTIFIED", "bad"),
        ("not applicable", "NOT CERTIFIED: Proposition 1 not applicable", "bad"),
        ("certified", "CERTIFIED", "ok"),
    ],
)
def test_verdict_is_at_the_top(verdict, headline, cls):
    sc = load_scenario(SCENARIOS["scara"])
    data = gather(sc, certificate_dict(verdict), proofs_dict(), simulation_results(sc))
    html, tex = render_html(data), render_latex(data)
    top = html.split('id="scenario"')[0]
    assert f'<header id="summary" class="banner {cls}">' in top
    assert f'<p class="verdict" id="verdict">{headline}</p>' in top
    assert html.index(headline) < html.index("<main>")
    head = tex.split(r"\appendix")[0]
    assert f"\\Large\\bfseries {headline}" in head
    if verdict != "certified":
        assert "This gain set is not certified." in html
        assert "This gain set is not certified." in tex


def test_missing_results_are_said_not_faked():
    sc = load_scenario(SCENARIOS["scara"])
    data = gather(
        sc,
        Unavailable("certificate", "certify_scenario is missing"),
        Unavailable("proof check", "check_all is missing"),
        None,
    )
    html = render_html(data)
    assert "NO CERTIFICATE" in html
    assert "certificate unavailable: certify_scenario is missing" in html
    assert "proof check unavailable: check_all is missing" in html
    assert "simulation not run" in html
    assert "<polyline" not in html and 'id="constants-table"' not in html
    assert data["summary"]["certified"] is False


def test_html_is_well_formed(case):
    _, _, _, html, _ = case
    assert StrictHTMLChecker().check(html) == []


def test_html_is_self_contained(case):
    _, _, _, html, _ = case
    assert not re.search(r"<(script|link|img|iframe)\b", html)
    assert not re.search(r"""(src|href)=["'](https?:|//|file:)""", html)
    assert "mathjax" not in html.lower()


def test_latex_specials_are_escaped(case):
    _, _, _, html, tex = case
    assert NASTY not in tex
    assert escape_tex(NASTY) in tex
    assert "&amp; $5 #3" in html  # HTML escaping too


def test_escape_tex():
    assert escape_tex("a_b & 50% $x$ #1 {y} ~ ^ \\") == (
        r"a\_b \& 50\% \$x\$ \#1 \{y\} \textasciitilde{} \textasciicircum{} \textbackslash{}"
    )
    assert escape_tex("≈ ≤ ϑ₁ q̇") == r"$\approx$ $\leq$ $\vartheta$$_{1}$ $\dot{q}$"
    assert escape_tex("☃") == "[U+2603]"


def test_no_machine_path_in_reports(tmp_path, monkeypatch):
    """Only the input and output paths the user gave may appear, even when results carry
    others (a module path in an error, a temporary file in evidence)."""
    src = SCENARIOS["scara"]
    work = tmp_path / "work"
    work.mkdir()
    for f in (src, src.parent / "scara.toml"):
        (work / f.name).write_text(f.read_text())
    monkeypatch.chdir(work)
    sc = load_scenario("scara_experiment.toml")  # relative, as a user would type it
    leak = [
        str(tmp_path / "secret" / "x.json"),
        str(Path.home() / ".cache" / "k.py"),
        site.getsitepackages()[0] + "/fpc_verify/certify.py",
        tempfile.gettempdir() + "/z",
    ]
    cert = certificate_dict()
    cert["reasons"] = [f"failed near {p}" for p in leak]
    pr = proofs_dict()
    pr["steps"][0]["evidence"] = "see " + leak[0]
    data = gather(
        sc, cert, pr, Unavailable("simulation", f"import failed: {leak[2]}"), output="out.html"
    )
    forbidden = {
        str(tmp_path),
        str(Path.home()),
        tempfile.gettempdir(),
        os.getcwd(),
        *site.getsitepackages(),
        str(Path(__file__).resolve().parent.parent),
    }
    views = (
        (render_html(data), "&lt;path&gt;"),
        (json.dumps(data), "<path>"),
        (render_latex(data), r"\textless{}path\textgreater{}"),
    )
    for text, marker in views:
        for p in forbidden:
            assert p not in text, p
        assert marker in text
        assert "scara_experiment.toml" in text.replace("\\_", "_")


def test_user_given_absolute_paths_are_kept(tmp_path):
    p = str(SCENARIOS["scara"])
    sc = load_scenario(p)
    data = gather(sc, certificate_dict(), proofs_dict(), None, output=str(tmp_path / "r.html"))
    html = render_html(data)
    assert p in html and str(tmp_path / "r.html") in html
    assert redact({"a": f"{tmp_path}/other"}, [p])["a"] == "<path>"


def test_machine_paths_cover_the_obvious():
    paths = machine_paths()
    assert tempfile.gettempdir() in paths and os.getcwd() in paths
    assert all(os.path.isabs(p) and p != "/" for p in paths)


def test_reproducing_command_restates_overrides():
    src = str(SCENARIOS["scara"])
    sc = load_scenario(src, ["gains.K_P=[10, 10]"], "q1=31:79,q2=-74:-41")
    data = gather(sc, certificate_dict(), proofs_dict(), None, output="r.html")
    cmd = data["provenance"]["command"]
    assert cmd.startswith(f"fpc-verify report {src} -o r.html")
    assert "--set 'gains.K_P=[10, 10]'" in cmd and "workspace.q1=[31.0, 79.0]" in cmd
    sets = re.findall(r"--set '([^']*)'", cmd)
    again = load_scenario(src, sets)
    assert again.raw == sc.raw and again.workspace == sc.workspace


def test_argv_wins_and_drops_the_install_dir():
    sc = load_scenario(SCENARIOS["scara"])
    argv = ["/opt/venv/bin/certify-gains", str(SCENARIOS["scara"]), "--report", "o file.html"]
    data = gather(sc, certificate_dict(), proofs_dict(), None, output="o file.html", argv=argv)
    assert data["provenance"]["command"] == (
        f"certify-gains {SCENARIOS['scara']} --report 'o file.html'"
    )


def test_decimate_keeps_ends_and_envelope():
    import numpy as np

    t = np.linspace(0, 10, 20001)
    y = np.sin(t)
    y[7777] = 5.0  # a spike must survive decimation
    pts = decimate(t, y, 300)
    assert len(pts) <= 300 and pts[0][0] == 0.0 and pts[-1][0] == 10.0
    assert max(p[1] for p in pts) == 5.0
    assert [p[0] for p in pts] == sorted(p[0] for p in pts)


@pytest.mark.parametrize("lo, hi", [(0, 10), (-0.13, 0.05), (-150, 150), (3, 3), (0, 1e-5)])
def test_ticks_cover_the_range(lo, hi):
    a, b, ticks = nice_ticks(lo, hi, 7)
    assert a <= lo and b >= hi and a < b
    assert ticks[0] == pytest.approx(a) and ticks[-1] == pytest.approx(b) and len(ticks) <= 9


def test_render_formats():
    sc = load_scenario(SCENARIOS["scara"])
    data = gather(sc, certificate_dict(), proofs_dict(), None)
    assert render(data, "html").startswith(b"<!DOCTYPE html>")
    assert render(data, "tex").startswith(b"\\documentclass")


def test_plot_geometry_svg_is_flipped_pdf_is_not():
    from fpc_verify.report.latex import pdf_plot
    from fpc_verify.report.plots import plot, series
    from fpc_verify.report.svg import svg_plot

    s = series("a", "a", (0, 0, 1), [0.0, 1.0], [0.0, 1.0])
    spec = plot("p", "t", "t", "y", "y", ("c", "c"), [s], xrange=(0.0, 1.0), yrange=(0.0, 1.0))
    svg, pdf = svg_plot(spec, 200, 100), pdf_plot(spec, 200, 100)
    (x0, y0), (x1, y1) = (
        tuple(map(float, p.split(","))) for p in svg["series"][0]["points"].split()
    )
    assert x1 > x0 and y1 < y0  # SVG: up is smaller y
    (a0, b0), (a1, b1) = (tuple(map(float, p.split())) for p in pdf["series"][0]["path"])
    assert a1 > a0 and b1 > b0  # PDF: up is larger y
    assert svg["frame"]["x"] <= x0 and x1 <= svg["frame"]["x"] + svg["frame"]["w"] + 1e-9
