"""fpc-verify falsify and simulate --replay: violations found where they exist, replayed bit for
bit; nothing found (not refuted) on the certified scenario; recorded batches equal
simulate_batch's."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fpc_verify.cli import main
from fpc_verify.model.scenario import load_scenario
from fpc_verify.scale.falsify import (
    NOT_REFUTED,
    REFUTED,
    Vary,
    _lyap_scores,
    falsify,
    kinematics,
    lyap_settings,
    make_box,
)
from fpc_verify.scale.runs import Runs, RunSettings, full_batch, record_batch

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
SPRING = ROOT / "robots" / "scara_spring.toml"
TABLE4 = DATA / "falsify_scara_spring_table4.toml"
WEAK = DATA / "falsify_scara_weak.toml"
HERE = ["--workers", "0"]


def _falsify_and_replay(tmp_path, capsys, scenario, *extra):
    cx = tmp_path / "cx.json"
    code = main(["falsify", str(scenario), *HERE, "--runs", "1024", "--out", str(cx), *extra])
    out = capsys.readouterr().out
    assert code == 1 and REFUTED in out and "proved" not in out
    saved = json.loads(cx.read_text())
    code = main(["simulate", str(scenario), "--replay", str(cx)])
    rep = capsys.readouterr().out
    assert code == 0 and "reproduced bit for bit" in rep
    return saved, out


def test_table4_against_a_spring_makes_V_increase(tmp_path, capsys):
    saved, out = _falsify_and_replay(tmp_path, capsys, TABLE4, "--checks", "lyapunov")
    assert saved["kind"] == "lyapunov" and saved["value"] > 0
    assert "V (27) increases" in out and "integration error" in out
    assert len(saved["outputs"]["V_hex"]) > 1 and saved["run"]["q0_hex"]


def _issue_state_rate(*overrides):
    sc = load_scenario(TABLE4, list(overrides))
    q = np.radians([[45.0, -58.0]])
    _, J = kinematics(sc, q)
    qd = np.linalg.solve(J[0], [0.3, 0.0])[None]  # xdot(0) = (0.3, 0) m/s
    one = Runs(q, qd, np.array([[0.15, 0.0]]), make_box(sc, Vary()).p0[None].copy(), np.zeros(1))
    rates = []
    for div in (20, 40):
        st = lyap_settings(sc, 1e-9)
        ts = sc.sample_time / div
        st = RunSettings(ts, 2 * ts, st.substeps, None, 0.0, 0.0, 1e-9)
        inc, _, _ = _lyap_scores(sc, one, st)
        rates.append(inc[0] / ts)
    return rates


def test_issue_state_V_rate_matches_the_independent_analysis_of_14():
    """Issue 13 quotes dV/dt = +0.52 W at q = (45, -58) deg, xdot = (0.3, 0) m/s, theta =
    (0.15, 0) for (27) along (14). With actuators that do not saturate and a linear s_E the
    simulated loop is (14); its V increases at that rate (and converges as the step halves)."""
    r20, r40 = _issue_state_rate(
        'scenario.robot="falsify_scara_strong_robot.toml"',
        "gains.M_E=[10000, 10000]",
        "gains.L_E=[9000, 9000]",
    )
    assert r40 == pytest.approx(0.52, abs=0.03) and abs(r40 - r20) < 0.02


def test_issue_state_V_rate_in_the_implemented_loop_is_larger():
    """With the file's T = 9.4 N m and s_E bounds, |f_e| ~ 140 N there: s_E and the actuators
    saturate, (14) does not hold, and V increases much faster."""
    r20, r40 = _issue_state_rate()
    assert r40 > 5.0 and r20 > 5.0


def test_lowered_torque_limits_saturate(tmp_path, capsys):
    code = main(["certify", str(WEAK), "--samples", "300", "--json", "--no-repairs"])
    d = json.loads(capsys.readouterr().out)
    c41 = next(c for c in d["conditions"] if c["id"] == "(41)")
    assert code == 1 and c41["status"] == "refuted" and c41["lhs"] < 0.5 * c41["rhs"]
    saved, out = _falsify_and_replay(tmp_path, capsys, WEAK, "--checks", "saturation")
    assert saved["kind"] == "saturation" and saved["value"] > 0
    assert "torque at its limit" in out


def test_certified_scenario_is_not_refuted(capsys):
    code = main(["falsify", str(SPRING), *HERE, "--runs", "768", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["status"] == NOT_REFUTED and d["counterexample"] is None
    assert d["line"].startswith("not refuted (") and "runs, budget" in d["line"]
    assert d["runs"] >= 768 and set(d["checks"]) == {
        "saturation",
        "lyapunov",
        "workspace",
        "convergence",
    }


def test_record_batch_equals_simulate_batch_bit_for_bit():
    sc = load_scenario(TABLE4)
    box = make_box(sc, Vary(parameters=0.05))
    Z = np.random.default_rng(1).random((5, box.dim))
    runs = box.runs(Z, np.arange(5))
    st = RunSettings.of(sc, 1e-9)
    short = RunSettings(st.sample_time, 0.05, st.substeps, None, 0.0, 0.0, 1e-9)
    res = full_batch(sc, runs, short)
    out, fin, V, _, _ = record_batch(sc, runs, short)
    assert np.array_equal(res.out, out) and np.array_equal(res.final, fin)
    # batch position does not matter: run 3 alone gives the same bits
    alone = full_batch(sc, runs.take(3), short)
    assert np.array_equal(alone.out[0], res.out[3])


def test_api_returns_a_counterexample_dataclass():
    r = falsify(WEAK, runs=256, budget=30, checks=("saturation",), client=False)
    assert r.status == REFUTED and r.counterexample.kind == "saturation"
    d = r.counterexample.to_dict()
    assert d["format"].startswith("fpc-verify counterexample") and "seed" in d["run"]


def test_varied_parameters_are_saved_and_replayed(tmp_path, capsys):
    r = falsify(
        WEAK, runs=256, budget=30, checks=("saturation",), vary="parameters=5%", client=False
    )
    cx = r.counterexample
    nominal = make_box(load_scenario(WEAK), Vary()).p0
    assert cx is not None and not np.allclose(cx.run["params"], nominal)
    assert np.allclose(cx.run["params"], nominal, rtol=0.05 + 1e-12)
    p = tmp_path / "cx.json"
    cx.save(p)
    assert main(["simulate", str(WEAK), "--replay", str(p), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["reproduced"] is True


def test_replay_detects_a_tampered_file(tmp_path, capsys):
    r = falsify(WEAK, runs=256, budget=30, checks=("saturation",), client=False)
    d = r.counterexample.to_dict()
    d["outputs"]["out_hex"][8] = (float.fromhex(d["outputs"]["out_hex"][8]) * 1.5).hex()
    p = tmp_path / "cx.json"
    p.write_text(json.dumps(d))
    assert main(["simulate", str(WEAK), "--replay", str(p)]) == 1
    assert "NOT reproduced" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv",
    [
        ["--vary", "parameters=200%"],
        ["--vary", "speed"],
        ["--checks", "nothing"],
        ["--runs", "0"],
        ["--budget", "-1"],
        ["--out", "cx.txt"],
    ],
)
def test_bad_command_lines(argv, capsys):
    assert main(["falsify", str(SPRING), *HERE, *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: command line: ") and err.count("\n") == 1


def test_bad_replay_file(tmp_path, capsys):
    p = tmp_path / "cx.json"
    p.write_text('{"format": "something else"}')
    assert main(["simulate", str(SPRING), "--replay", str(p)]) == 2
    assert capsys.readouterr().err.startswith(f"error: {p}: format: ")
