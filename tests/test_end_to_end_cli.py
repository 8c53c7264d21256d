"""certify-gains and recheck on the end-to-end scenarios, as a user runs them (issue 11)."""

from __future__ import annotations

import json

import pytest

from fpc_verify.cli import certify_gains, main

from .conftest import ROBOTS

FAST = ["--samples", "300"]
WALL = ROBOTS / "scara_wall.toml"


def test_scara_wall_is_certified_end_to_end_and_rechecks(capsys, tmp_path):
    out_file = tmp_path / "wall.json"
    code = certify_gains([str(WALL), *FAST, "--out", str(out_file)])
    out = capsys.readouterr().out
    assert code == 0
    assert "VERDICT: CERTIFIED" in out and "Proposition 1'' end to end: certified" in out
    assert "Proposition 1: not applicable" in out  # the paper's verdict, unchanged
    assert "1'': Proposition 1'': from q(0) at rest: stays in W" in out
    assert "no actuator saturates, converges to x* = (" in out
    for a in ("continuous-time", "exact force measurement", "frictionless, undamped wall"):
        assert a in out
    doc = json.loads(out_file.read_text())
    assert doc["verdict"] == "certified"
    assert [s["id"] for s in doc["statements"]] == ["1", "1''"]
    assert doc["scenario_data"]["frame"] == "wall"
    assert main(["recheck", str(out_file)]) == 0
    assert "recheck passed" in capsys.readouterr().out


@pytest.mark.slow
def test_table4_in_the_wall_frame_exits_1_and_says_why(capsys):
    argv = [str(ROBOTS / "scara_experiment.toml"), "--set", 'controller.frame="wall"']
    code = certify_gains([*argv, *FAST, "--no-repairs", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 1 and d["verdict"] == "not applicable"
    e = next(s for s in d["statements"] if s["id"] == "1''")
    assert e["numbers"]["V0_upper"] > e["numbers"]["l_star"][1]
    assert any(r.startswith("(41) refuted") for r in e["reasons"])
    assert any("reaches the boundary of W" in r for r in e["reasons"])
    assert any(r.startswith("obstruction search") for r in e["reasons"])
