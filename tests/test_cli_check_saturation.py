"""``fpc-verify check-saturation``: the two examples of the issue, JSON, exit codes, bad input."""

from __future__ import annotations

import json
import subprocess

import pytest

from fpc_verify.cli import main
from fpc_verify.kernel.status import STATUSES


def run(capsys, *argv):
    code = main(["check-saturation", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_sigma_s_example(capsys):
    code, out, err = run(capsys, "sigma_s:L=2.25,M=2.5")
    assert code == 0 and err == ""
    assert "GSF: proved" in out and "L-GSF: proved" in out and "strictly increasing: proved" in out
    assert "sigma'_M = 1" in out and "L_max = 9/4" in out
    # the table names every item, and item 1's Definition-level failure with its reason
    for cid in ("def1.a", "def1.b", "def1.c", "item1", "item3", "item6.b", "item7", "eq8"):
        assert f"\n{cid} " in out
    assert "NO (refuted)" in out and "bump" in out


def test_tanh_example_with_L_is_refuted_with_reason(capsys):
    code, out, _ = run(capsys, "2.5*tanh(x/2.5)", "--M", "2.5", "--L", "1")
    assert code == 1
    assert "GSF: proved" in out and "L-GSF: REFUTED" in out
    assert "sigma(1) in [0.9498" in out and "Taylor" in out
    code, out, _ = run(capsys, "M*tanh(x/M)", "--M", "2.5")  # without --L: a GSF, exit 0
    assert code == 0 and "is a GSF (proved" in out


def test_json_output(capsys):
    code, out, _ = run(capsys, "sigma_h:M=3.5", "--json", "--kd", "100,100,100")
    data = json.loads(out)
    assert code == 0 and data["function"] == "sigma_h(x; M=7/2)"
    ids = [i["id"] for i in data["items"]]
    assert ids[:5] == ["def1.nondecreasing", "def1.lipschitz", "def1.a", "def1.b", "def1.c"]
    assert "item7" in ids and "eq8" in ids
    for it in data["items"]:
        assert it["status"] in STATUSES and isinstance(it["evidence"], str) and it["evidence"]
    by_id = {i["id"]: i for i in data["items"]}
    assert by_id["si"]["status"] == "refuted" and by_id["item6.a"]["applies"] is False
    assert by_id["item1"]["implied_by_definition"]["status"] == "refuted"
    assert "smallest kappa = max_j k_Dj * sup sigma_j(u)/u = 100" in by_id["eq8"]["evidence"]
    assert data["sigma_prime_M"] == "1" and data["exit_code"] == 0


def test_non_gsf_exits_1_and_kappa_can_be_refuted(capsys):
    code, out, _ = run(capsys, "sin(x)", "--M", "1")
    assert code == 1 and "is NOT a GSF (refuted" in out
    code, out, _ = run(capsys, "sigma_h:M=3", "--kd", "100,50", "--kappa", "99", "--json")
    eq8 = next(i for i in json.loads(out)["items"] if i["id"] == "eq8")
    assert code == 0 and eq8["status"] == "refuted" and "theta = (" in eq8["evidence"]


@pytest.mark.parametrize(
    "argv, field",
    [
        (["sigma_h:M=-1"], "SPEC.M"),
        (["sigma_s:L=3,M=2"], "SPEC.L"),
        (["sigma_s:M=2"], "SPEC"),
        (["sigma_h:M=1,K=2"], "SPEC"),
        (["sigma_q:M=1"], "SPEC"),
        (["x"], "--M"),
        (["x", "--M", "0"], "--M"),
        (["foo(x)", "--M", "1"], "SPEC"),
        (["__import__('os').system('true')", "--M", "1"], "SPEC"),
        (["x", "--M", "1", "--kd", "1,,2"], "--kd"),
        (["x", "--M", "1", "--kd", "-1"], "--kd"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, argv, field):
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith(f"error: command line: {field}")


def test_argparse_error_exits_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["check-saturation"])
    assert exc.value.code == 2


def test_installed_entry_point():
    proc = subprocess.run(
        ["fpc-verify", "check-saturation", "sigma_s:L=2.25,M=2.5", "--json"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    items = {i["id"]: i["status"] for i in json.loads(proc.stdout)["items"]}
    assert items["gsf"] == items["lgsf"] == "proved" and items["item7"] == "cited"
    bad = subprocess.run(
        ["fpc-verify", "check-saturation", "x", "--M", "nope"], capture_output=True, text=True
    )
    assert bad.returncode == 2 and bad.stderr.startswith("error: command line: --M")
