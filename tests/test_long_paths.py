"""Issue 16: text outputs never cut a status, a verdict, a step id or a number, wherever the files
are. The scenario files are copied under a directory path of at least 150 characters and the
commands are run both from inside it (relative names) and from elsewhere (absolute names), with a
narrow terminal. ``.ci/run`` also runs this file from a clone in a deep directory."""

from __future__ import annotations

import re
import shutil

import pytest

from fpc_verify.cli import certify_gains, main

from .conftest import ROBOTS, ROOT

DATA = ROOT / "tests" / "data"


@pytest.fixture(scope="module")
def deep(tmp_path_factory):
    d = tmp_path_factory.mktemp("long")
    while len(str(d)) < 150:
        d = d / "a-rather-long-directory-name-for-issue-16"
    d.mkdir(parents=True)
    for f in [*ROBOTS.glob("*.toml"), DATA / "proofs_planar_arm.toml"]:
        shutil.copy(f, d / f.name)
    shutil.copy(DATA / "proofs_planar_singular.toml", d / "proofs_planar_singular.toml")
    assert len(str(d / "scara_spring.toml")) >= 150
    return d


@pytest.fixture(params=["inside", "outside"])
def where(request, deep, monkeypatch, tmp_path):
    monkeypatch.setenv("COLUMNS", "100")
    if request.param == "inside":
        monkeypatch.chdir(deep)
        return lambda name: name
    monkeypatch.chdir(tmp_path)
    return lambda name: str(deep / name)


def _run(capsys, fn, argv):
    code = fn(argv)
    out = capsys.readouterr()
    return code, out.out


def _no_long_path(out: str, deep) -> None:
    assert str(deep) not in out  # a long path is shown short (the JSON keeps it)


def test_check_proofs_text_keeps_every_id_and_status(capsys, deep, where):
    import json

    argv = ["check-proofs", "--scenario", where("proofs_planar_singular.toml")]
    code, out = _run(capsys, main, argv)
    assert code == 1
    assert "detJ.nonzero refuted" in out  # the failure of issue 16
    _no_long_path(out, deep)
    code_j, js = _run(capsys, main, [*argv, "--json"])
    d = json.loads(js)
    lines = out.splitlines()
    for s in d["steps"]:
        row = [ln for ln in lines if re.match(rf"\s+{re.escape(s['id'])}\+?\s", ln)]
        assert row and any(f" {s['status']} " in ln + " " for ln in row), s["id"]
    for checks in d["robot_checks"].values():
        for c in checks:
            assert any(
                re.match(rf"\s+{re.escape(c['id'])}\s+{c['status']}\b", ln) for ln in lines
            ), c["id"]
    if where("x").startswith("/"):
        assert any(str(deep) in k for k in d["robot_checks"])  # the JSON keeps the full path
    for c in d["conclusions"]:
        assert re.search(
            rf"^\s+{re.escape(c)}.*: \d+ steps: \d+ machine-proved, \d+ cited", out, re.M
        )


_JSON: dict = {}


def test_certify_text_keeps_the_verdict_and_every_condition(capsys, deep, where):
    import json

    code, out = _run(capsys, certify_gains, [where("scara_spring.toml")])
    assert code == 0 and "VERDICT: CERTIFIED" in out
    _no_long_path(out, deep)
    if "certify" not in _JSON:  # the same certificate from inside and outside: one JSON run
        _JSON["certify"] = json.loads(
            _run(capsys, certify_gains, [where("scara_spring.toml"), "--json"])[1]
        )
    d = _JSON["certify"]
    for c in d["conditions"]:
        assert re.search(rf"^\s+{re.escape(c['id'])}\s.*\b{c['status']}\b", out, re.M), c["id"]
    for name, b in d["constants"].items():
        assert re.search(rf"^\s+{re.escape(name)}\s.*\b{b['status']}\b", out, re.M), name


def test_report_text_keeps_the_headline(capsys, deep, tmp_path, monkeypatch):
    from fpc_verify.report.data import HEADLINES

    monkeypatch.chdir(tmp_path)
    out_file = deep / "report.html"
    argv = ["report", str(deep / "scara_spring.toml"), "--output", str(out_file)]
    code, out = _run(capsys, main, [*argv, "--no-simulation", "--quiet"])
    assert code == 0 and out_file.is_file()
    assert out.startswith("report written to") and HEADLINES["certified"] in out
