"""``report --summary`` (verdict, statements, conditions, one plot, refuted steps; <= 4 PDF
pages) and the certificate's ``statements`` side by side, from a hand-made certificate dict."""

from __future__ import annotations

import re
import shutil
import subprocess
from html import unescape

import pytest

from fpc_verify.model.scenario import load_scenario
from fpc_verify.report import gather, render_html, render_latex
from fpc_verify.report.latex import compile_pdf
from fpc_verify.report.results import statements_view
from tests.test_report_support import (
    SCENARIOS,
    StrictHTMLChecker,
    certificate_dict,
    proofs_dict,
    simulation_results,
)

STATEMENTS = [
    {
        "id": "local",
        "title": "Local stability on the plane (world-frame gains)",
        "verdict": "not covered",
        "status": "not refuted",
        "statement": "x_bar* is locally asymptotically stable",
        "reasons": ["the Lyapunov search found no certificate on the level set"],
        "evidence": [],
        "assumptions": ["contact maintained"],
        "numbers": {"rho": 0.125},
    },
    {
        "id": "1",
        "title": "Proposition 1 (the paper)",
        "verdict": "not applicable",
        "status": "refuted",
        "statement": "the equilibrium (17) is globally asymptotically stable",
        "reasons": ["A2 fails: K_e = k n n^T is singular (rank 1 < 2)"],
        "evidence": ["A2 refuted"],
        "assumptions": ["A1", "A2"],
        "numbers": {"eps_M": [0.0123, 0.0125], "u_M": 4.5},
    },
    {
        "id": "1''",
        "title": "Proposition 1'' (wall frame)",
        "verdict": "certified",
        "status": "proved",
        "statement": "stable in the wall frame <t, n> & bounded",
        "reasons": [],
        "evidence": ["eps_M'' > 0 proved"],
        "assumptions": [],
        "numbers": {"eps_M''": [0.5, 0.5], "junk": "text", "flag": True},
    },
]


def _data(statements=STATEMENTS, summary=False, name="scara"):
    sc = load_scenario(SCENARIOS[name])
    cert = certificate_dict("not certified", [s.name for s in sc.robot.q])
    if statements is not None:
        cert["statements"] = statements
    return gather(
        sc, cert, proofs_dict(sc.name), simulation_results(sc), output="r.pdf", summary=summary
    )


def test_statements_view_orders_and_reads_defensively():
    rows = statements_view(STATEMENTS + ["junk", {"id": 7}])
    assert [r["id"] for r in rows[:3]] == ["1", "1''", "local"]
    one = rows[0]
    assert one["verdict"] == "not applicable" and one["verdict_class"] == "bad"
    assert {"name": "eps_M", "value": "[0.0123, 0.0125]"} in one["numbers"]
    assert {"name": "u_M", "value": "4.5"} in one["numbers"]
    wall = rows[1]
    assert wall["numbers"] == [{"name": "eps_M''", "value": "0.5"}]  # text/bool never a number
    assert statements_view(None) == statements_view("x") == []


@pytest.mark.parametrize("summary", [False, True])
def test_statements_side_by_side_in_html_and_tex(summary):
    data = _data(summary=summary)
    html, tex = render_html(data), render_latex(data)
    assert StrictHTMLChecker().check(html) == []
    raw = html.split('id="statements-table"')[1].split("</table>")[0]
    assert "&lt;t, n&gt; &amp; bounded" in raw  # escaped
    table = unescape(raw)
    for st in STATEMENTS:
        assert st["title"] in table
        for r in st["reasons"]:
            assert r in table
    assert table.index("Proposition 1 (the paper)") < table.index("Local stability")
    assert "eps_M = [0.0123, 0.0125]" in table and "not covered" in table
    assert "Statements side by side" in tex
    # the statement's text (escaped) in the full report; the summary keeps the title only
    assert (r"\& bounded" in tex) is not summary


def test_no_statements_no_table():
    html = render_html(_data(statements=None))
    assert "statements-table" not in html


def test_summary_keeps_verdict_conditions_one_plot_refuted_steps():
    full, short = _data(), _data(summary=True)
    fh, sh = render_html(full), render_html(short)
    assert len(full["simulation"]["plots"]) > 1 and len(short["simulation"]["plots"]) == 1
    assert sh.count('<figure class="plot"') == 1
    for kept in ('id="summary"', 'id="conditions-table"', 'id="refuted-list"', "statements"):
        assert kept in sh, kept
    for dropped in ('id="scenario"', 'id="model"', 'id="proof-steps"', 'id="constants-table"'):
        assert dropped in fh and dropped not in sh, dropped
    refuted = [s["id"] for s in short["proofs"]["refuted"]]
    assert refuted and all(f"<b>{r}</b>" in sh for r in refuted)


def _pages(pdf: bytes, tmp_path) -> int:
    path = tmp_path / "r.pdf"
    path.write_bytes(pdf)
    out = subprocess.run(["pdfinfo", str(path)], capture_output=True, text=True, check=True)
    return int(re.search(r"^Pages:\s+(\d+)", out.stdout, re.M).group(1))


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_summary_pdf_has_at_most_four_pages(name, tmp_path):
    if shutil.which("pdfinfo") is None:
        pytest.skip("pdfinfo (poppler-utils) not installed: page count not checked")
    if shutil.which("pdflatex") is None:
        pytest.skip("pdflatex not installed")
    short = _pages(compile_pdf(render_latex(_data(summary=True, name=name))), tmp_path)
    full = _pages(compile_pdf(render_latex(_data(name=name))), tmp_path)
    assert 1 <= short <= 4 < full


def _local_with_matrices():
    nums = {"x*_1": 0.59, "x*_2": -0.24, "max Re eig": -0.114}
    nums.update({f"M[{i},{j}]": float(i - j) for i in range(1, 7) for j in range(1, 7)})
    nums.update({f"P[{i},{j}]": 1.0 for i in range(1, 7) for j in range(i, 7)})
    return [{**STATEMENTS[0], "verdict": "certified", "status": "cited", "numbers": nums}]


def test_matrix_entries_are_one_row_per_matrix():
    (row,) = statements_view(_local_with_matrices())
    shown = {n["name"]: n["value"] for n in row["numbers"]}
    assert shown["M"] == "6 x 6 matrix (entries in the certificate)"
    assert shown["P"] == "6 x 6 matrix (entries in the certificate)"
    assert not any("[" in k for k in shown) and shown["x*_1"] == "0.59"
    names = [n["name"] for n in row["numbers"]]
    assert names == ["x*_1", "x*_2", "max Re eig", "M", "P"]  # where each first appears


def test_summary_pdf_with_the_local_matrices_has_at_most_four_pages(tmp_path):
    if shutil.which("pdfinfo") is None or shutil.which("pdflatex") is None:
        pytest.skip("pdfinfo (poppler-utils) or pdflatex not installed: page count not checked")
    data = _data(statements=STATEMENTS + _local_with_matrices(), summary=True)
    assert 1 <= _pages(compile_pdf(render_latex(data)), tmp_path) <= 4
