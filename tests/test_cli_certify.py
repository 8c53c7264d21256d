"""certify-gains and fpc-verify recheck as a user runs them: exit codes, JSON, text, files."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from fpc_verify.cli import certify_gains, main

from .test_certify import DATA, PLANE, PLANE_BOX, SPRING

FAST = ["--samples", "300"]


def _json(capsys, argv):
    code = certify_gains([*argv, "--json", *FAST])
    out = capsys.readouterr().out
    return code, json.loads(out)


def test_certified_scenario_exits_0_with_the_json_keys(capsys):
    code, d = _json(capsys, [str(SPRING)])
    assert code == 0 and d["verdict"] == "certified"
    assert set(d) >= {"verdict", "constants", "conditions", "eps", "u_M", "repairs"}
    assert set(d["eps"]) == {"eps_1", "eps_2", "eps_3", "eps_4", "eps_M", "eps_M_sdp"}
    assert set(d["constants"]["f_m"]) >= {"sampled", "lower", "upper", "status", "witness"}
    ids = {c["id"] for c in d["conditions"]}
    assert ids >= {"(25)", "(41)", "A1", "A2", "(17)", "(8)", "SAT.F"}
    assert d["repairs"] == []


def test_proposition_1_prime_certifies_what_25_refutes(capsys):
    """Table 4's damping on the spring: (25) fails, Proposition 1' needs no (25) (issue 11)."""
    code, d = _json(capsys, [str(DATA / "cert_spring_table4_damping.toml")])
    assert code == 0 and d["verdict"] == "certified"
    assert d["proposition_1"] == "not certified"
    e = next(s for s in d["statements"] if s["id"] == "1'")
    assert e["verdict"] == "certified" and "from q(0) at rest" in e["statement"]


def test_not_certified_exits_1_with_repairs(capsys):
    table4 = str(DATA / "cert_spring_table4_damping.toml")
    code, d = _json(capsys, [table4, "--set", "gains.M_E=[14,14]"])  # (41) fails: 1' too
    assert code == 1 and d["verdict"] == "not certified"
    assert d["repairs"] and all(r["verdict"] == "certified" for r in d["repairs"])


def test_set_override_changes_the_verdict(capsys):
    code, d = _json(capsys, [str(SPRING), "--set", "gains.K_D=[70,70]"])
    assert d["proposition_1"] == "not certified"
    assert code == 0 and d["verdict"] == "certified"  # by Proposition 1', which needs no (25)
    assert next(c for c in d["conditions"] if c["id"] == "(25)")["status"] == "refuted"


def test_table4_human_output_says_why(capsys):
    code = certify_gains([str(PLANE), "--workspace", PLANE_BOX, *FAST])
    out = capsys.readouterr().out
    assert code == 1
    assert "VERDICT: NOT APPLICABLE" in out
    assert "Proposition 1 does NOT cover these gains" in out and "Assumption 2" in out
    assert "(25)" in out and "(41)" in out and "u_M" in out
    assert "What is certified:" in out and "Repairs" in out


@pytest.mark.parametrize(
    "argv,field",
    [
        (["--set", "gains.B=[1]"], "gains.B"),
        (["--samples", "0"], "--samples"),
        (["--workspace", "q1=1:2"], "--workspace"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_no_file(tmp_path, capsys, argv, field):
    out = tmp_path / "cert.json"
    code = certify_gains([str(SPRING), *argv, "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and field in err and len(err.strip().splitlines()) == 1
    assert "Traceback" not in err and not out.exists()


def test_out_then_recheck_on_the_command_line(tmp_path, capsys):
    out = tmp_path / "cert.json"
    assert certify_gains([str(SPRING), *FAST, "--out", str(out)]) == 0
    assert "certificate saved" in capsys.readouterr().out
    assert main(["recheck", str(out)]) == 0
    assert "recheck passed" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == [out]  # no temporary files left


def test_console_script_runs():
    exe = [sys.executable, "-m", "fpc_verify", "certify", str(SPRING), "--json", *FAST]
    r = subprocess.run(exe, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["verdict"] == "certified"
    assert r.stderr == ""  # no progress bar when stderr is not a terminal


def test_progress_bar_only_on_a_terminal():
    import io

    from fpc_verify.progress import Progress

    quiet = io.StringIO()
    with Progress("bounds", stream=quiet) as bar:
        bar(5, 10)
    assert quiet.getvalue() == ""  # StringIO is not a tty
    loud = io.StringIO()
    with Progress("bounds", stream=loud, enabled=True, interval=0) as bar:
        bar(5, 10)
        bar(1.0)
    text = loud.getvalue()
    assert "bounds" in text and "50.0%" in text and "100.0%" in text and text.endswith("\r")
