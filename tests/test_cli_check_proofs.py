"""``fpc-verify check-proofs``: tables, JSON, exit status, bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from fpc_verify.cli import main

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"
ROBOTS = ROOT / "robots"


def run(capsys, *argv):
    code = main(["check-proofs", *map(str, argv)])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_spring_scenario_is_established(capsys):
    code, out, _ = run(capsys, "--scenario", ROBOTS / "scara_spring.toml")
    assert code == 0
    assert "established: every step the corrected conclusions use is proved" in out
    assert "P1.33 " in out and "refuted" in out  # the paper's printed errors are still shown


def test_paper_experiment_explains_what_fails(capsys):
    code, out, _ = run(
        capsys, "--robot", ROBOTS / "scara.toml", "--scenario", ROBOTS / "scara_experiment.toml"
    )
    assert code == 1
    for text in (
        "ID",
        "EQUATION",
        "KIND",
        "STATUS",
        "EVIDENCE",
        "Robot checks:",
        "Assumption checks:",
        "Summary",
        "corrected by",
        "NOT established",
        "Assumption 2",
    ):
        assert text in out, text
    assert (
        "detJ.nonzero refuted" in out
    )  # on all configurations the SCARA's J is singular somewhere


def test_json_output(capsys):
    code, out, _ = run(capsys, "--robot", DATA / "proofs_scara_flipped_C.toml", "--json")
    assert code == 1
    d = json.loads(out)
    # issue 10.1: the JSON gains keys (tallies, per-step seconds, cites/uses on cited steps)
    assert set(d) >= {"steps", "assumption_checks", "robot_checks", "conclusions", "tally"}
    ids = {s["id"]: s for s in d["steps"]}
    for s in d["steps"]:
        assert set(s) >= {
            "id",
            "equation",
            "kind",
            "claim",
            "status",
            "evidence",
            "assumptions",
            "corrects",
            "seconds",
        }
        assert s["status"] in ("proved", "cited", "refuted", "not refuted")
        if s["status"] == "cited":
            assert s["cites"] and s["uses"]
        if s["corrects"]:
            assert ids[s["corrects"]]["status"] == "refuted"
    (checks,) = d["robot_checks"].values()
    flipped = {c["id"]: c for c in checks}["C.given"]
    assert flipped["status"] == "refuted" and " at q1 = " in flipped["evidence"]


def test_singular_workspace_fails_without_crashing(capsys):
    code, out, _ = run(capsys, "--scenario", DATA / "proofs_planar_singular.toml")
    assert code == 1
    assert "detJ.nonzero refuted" in out


@pytest.mark.parametrize(
    "argv",
    [
        ["--robot", "no/such/robot.toml"],
        ["--scenario", "no/such/scenario.toml"],
        ["--robot", ROBOTS / "scara_spring.toml"],
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, argv):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == "" and err.count("\n") == 1 and err.startswith("error: ")


def test_console_script_runs():
    proc = subprocess.run(
        [sys.executable, "-m", "fpc_verify", "check-proofs", "--bogus"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
