"""``fpc-verify simulate``: certify first, outputs, and bad input (exit 2, nothing written)."""

from __future__ import annotations

import json
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from fpc_verify.cli import main
from fpc_verify.cli.simulate import JSON_KEYS

DATA = Path(__file__).parent / "data"
PLANE = str(DATA / "sim_scara_plane.toml")
SHORT = ["--set", "simulation.duration=0.1"]


def run(capsys, *argv):
    try:
        code = main(["simulate", *argv])
    except SystemExit as exc:  # argparse usage errors
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture
def no_certify(monkeypatch):
    """Make fpc_verify.certify unimportable (as in a build without it)."""
    monkeypatch.setitem(sys.modules, "fpc_verify.certify", None)


def fake_certify(monkeypatch, verdict):
    mod = types.ModuleType("fpc_verify.certify")
    calls = []

    def certify_scenario(scenario, samples=None, progress=False):
        calls.append(samples)
        return types.SimpleNamespace(verdict=verdict, reasons=[f"test double: {verdict}"])

    mod.certify_scenario = certify_scenario
    monkeypatch.setitem(sys.modules, "fpc_verify.certify", mod)
    return calls


def test_json_has_the_documented_keys_and_is_marked_uncertified(capsys):
    code, out, _ = run(capsys, PLANE, *SHORT, "--force", "--no-certify", "--json")
    assert code == 0
    d = json.loads(out)
    assert set(JSON_KEYS) <= set(d)
    assert d["certified"] is False and d["status"] == "ok"
    assert d["certification"]["verdict"] == "not checked"
    assert any("sensor convention" in n for n in d["notes"])


def test_without_certification_it_refuses_unless_forced(capsys, no_certify, tmp_path):
    out_file = tmp_path / "t.npz"
    code, out, err = run(capsys, PLANE, *SHORT, "--out", str(out_file))
    assert code == 1
    assert "certification unavailable" in out and "--force" in err
    assert not out_file.exists()
    code, out, _ = run(capsys, PLANE, *SHORT, "--force", "--out", str(out_file))
    assert code == 0 and "UNCERTIFIED (certification unavailable)" in out
    assert out_file.exists()


def test_a_certified_set_runs_without_force(capsys, monkeypatch):
    calls = fake_certify(monkeypatch, "certified")
    code, out, _ = run(capsys, PLANE, *SHORT, "--json", "--certify-samples", "50")
    assert code == 0 and calls == [50]
    d = json.loads(out)
    assert d["certified"] is True and d["certification"]["verdict"] == "certified"


@pytest.mark.parametrize("verdict", ["not certified", "not applicable"])
def test_other_verdicts_refuse_without_force(capsys, monkeypatch, verdict):
    fake_certify(monkeypatch, verdict)
    code, out, err = run(capsys, PLANE, *SHORT)
    assert code == 1 and f"certification: {verdict}" in out and "refused" in err


def test_trajectory_files_and_plot(capsys, tmp_path):
    npz, csv, png = tmp_path / "t.npz", tmp_path / "t.csv", tmp_path / "p.png"
    code, out, _ = run(
        capsys,
        PLANE,
        *SHORT,
        "--force",
        "--no-certify",
        "--out",
        str(npz),
        "--plot",
        str(png),
        "--controller",
        "backward-difference",
    )
    assert code == 0 and "backward-difference" in out
    data = np.load(npz)
    assert data["t"].shape == (50,) and "tau2" in data and "v_bd1" in data
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, _, _ = run(capsys, PLANE, *SHORT, "--force", "--no-certify", "--out", str(csv))
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "q1", "q2"] and "V" in header
    assert np.loadtxt(csv, delimiter=",", skiprows=1).shape == (50, len(header))


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        ([str(DATA / "sim_bad_singular.toml")], "singular"),
        ([str(DATA / "sim_bad_outside.toml")], "outside the workspace"),
        ([PLANE, "--set", "gains.K_P=[1, 2, 3]"], "gains.K_P"),
        ([PLANE, "--set", "simulation.duration=0.0001"], "shorter than one sample"),
        ([PLANE, "--set", "nonsense"], "--set"),
        ([PLANE, "--out", "x.txt"], "--out"),
        ([PLANE, "--plot", "x.pdf"], "--plot"),
        ([PLANE, "--eps", "0"], "--eps"),
        ([str(DATA / "missing.toml")], "missing.toml"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, tmp_path, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    extra = [] if "--out" in argv else ["--out", "t.npz"]  # no partial output file either
    code, out, err = run(capsys, *argv, "--force", "--no-certify", *extra)
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and message in err
    assert "Traceback" not in err and out.strip() == ""
    assert list(tmp_path.iterdir()) == []


def test_no_certify_needs_force_and_bad_controller_is_a_usage_error(capsys):
    assert run(capsys, PLANE, "--no-certify")[0] == 2
    code, _, err = run(capsys, PLANE, "--controller", "pid")
    assert code == 2 and "pid" in err


def test_console_script_in_a_fresh_process():
    proc = subprocess.run(
        ["fpc-verify", "simulate", PLANE, *SHORT, "--force", "--no-certify", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["status"] == "ok"
