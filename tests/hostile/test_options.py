"""Hostile command lines and scenario values: the right source is blamed, limits hold before
any work, every float is finite, and negative numbers after options are values."""

from __future__ import annotations

import json

import pytest

from tests.hostile.conftest import CANARY
from tests.hostile.inputs import nested, scenario

S = "{base}/scara_experiment.toml"
A3 = "{base}/anthropomorphic3.toml"

#: (id, argv, needle): certify-gains/certify options and overrides
CERTIFY = [
    ("samples-zero", ["--samples", "0"], "command line: --samples"),
    ("samples-negative", ["--samples", "-5"], "command line: --samples"),
    ("samples-huge", ["--samples", "1000000000000"], "max_samples"),
    ("samples-float", ["--samples", "1e3"], "command line"),
    ("samples-digits", ["--samples", "9" * 5000], "command line"),
    ("workspace-two-dots", ["--workspace", "q1=1..2:3,q2=-75:-40"], "command line: --workspace"),
    ("workspace-reversed", ["--workspace", "q1=80:30,q2=-75:-40"], "command line: --workspace"),
    ("workspace-equal", ["--workspace", "q1=30:30,q2=-75:-40"], "command line: --workspace"),
    ("workspace-inf", ["--workspace", "q1=-1e999:30,q2=-75:-40"], "command line: --workspace"),
    ("workspace-nan-word", ["--workspace", "q1=nan:30,q2=-75:-40"], "command line: --workspace"),
    ("workspace-huge", ["--workspace", "q1=1:1e300,q2=-75:-40"], "max_magnitude"),
    ("workspace-unknown-joint", ["--workspace", "q1=1:2,q9=1:2"], "command line: --workspace"),
    ("workspace-missing-joint", ["--workspace", "q1=1:2"], "command line: --workspace"),
    ("workspace-twice", ["--workspace", "q1=1:2,q1=1:2,q2=1:2"], "command line: --workspace"),
    ("workspace-long", ["--workspace", "q1=1:2," * 20_000], "max_option_chars"),
    ("workspace-negative-first", ["--workspace", "q1=-80:-30,q2=-75:-40x"], "--workspace"),
    ("set-nested", ["--set", "gains.K_P=" + nested(500)], "command line: --set gains.K_P"),
    ("set-nan", ["--set", "gains.K_P=[nan, 1]"], "command line: --set gains.K_P[0]"),
    ("set-inf", ["--set", "gains.K_P=[1e400, 1]"], "command line: --set gains.K_P[0]"),
    ("set-huge-int", ["--set", "gains.K_P=[" + "9" * 60 + ", 1]"], "max_magnitude"),
    ("set-digits", ["--set", "gains.K_P=[" + "9" * 5000 + ", 1]"], "max_literal_digits"),
    ("set-shape", ["--set", "gains.K_P=[1]"], "command line: --set gains.K_P"),
    ("set-negative", ["--set", "gains.K_P=[-1, 1]"], "command line: --set gains.K_P[0]"),
    ("set-string", ["--set", f"gains.K_P={CANARY}"], "command line: --set gains.K_P"),
    ("set-malformed", ["--set", "gains.K_P=[1, 2"], "command line: --set gains.K_P"),
    ("set-no-equals", ["--set", "gains.K_P"], "command line: --set"),
    ("set-empty-key", ["--set", "=5"], "command line: --set"),
    ("set-empty-part", ["--set", "gains..K_P=1"], "command line: --set"),
    ("set-not-a-table", ["--set", "gains.K_P.x=1"], "command line: --set gains.K_P.x"),
    ("set-unknown", ["--set", "gains.K_X=[1, 1]"], "command line: --set gains.K_X"),
    ("set-long", ["--set", "gains.K_P=[" + "1," * 100_000 + "1]"], "max_option_chars"),
    ("set-L-above-M", ["--set", "gains.L_P=[3, 3]"], "command line: --set gains.L_P[0]"),
    ("set-robot-fifo", ["--set", "scenario.robot='/dev/zero'"], "not a regular file"),
    ("set-duration", ["--set", "simulation.duration=1e9"], "command line: --set"),
    ("set-seed", ["--set", "sensors.seed=-1"], "command line: --set sensors.seed"),
    ("out-missing-dir", ["--out", "no/such/dir/c.json"], "command line"),
    ("report-bad-suffix", ["--report", "r.docx"], "command line"),
]


@pytest.mark.parametrize(("argv", "needle"), [c[1:] for c in CERTIFY], ids=[c[0] for c in CERTIFY])
def test_certify_options(hostile, argv, needle):
    hostile.check([S, *argv], entry="certify-gains", contains=needle)


def test_singular_workspace_blames_the_command_line(hostile):
    """det J of the SCARA (50) is L1 L2 cos(q1 + q2): the box below contains q1 + q2 = 90 deg."""
    hostile.check(
        ["certify", S, "--workspace", "q1=40:50,q2=40:50", "--sampled-only", "--samples", "100"],
        contains=("command line: --workspace", "singular"),
    )


def test_singular_workspace_in_the_file_blames_the_scenario(hostile):
    files = {"s.toml": scenario("q1 = [30, 80]\nq2 = [-75, -40]", "q1 = [40, 50]\nq2 = [40, 50]")}
    hostile.check(
        ["certify", "s.toml", "--sampled-only", "--samples", "100"],
        files,
        contains=("s.toml: workspace", "singular"),
    )


#: (id, old, new, needle): scenario file values
SCENARIO_VALUES = [
    ("gain-nan", "K_P = [8, 8]", "K_P = [nan, 8]", "s.toml: gains.K_P[0]"),
    ("gain-inf", "K_P = [8, 8]", "K_P = [inf, 8]", "gains.K_P[0]"),
    ("gain-401-digits", "K_P = [8, 8]", "K_P = [" + "1" * 401 + ", 8]", "max_literal_digits"),
    ("gain-50-digits", "K_P = [8, 8]", "K_P = [" + "1" * 50 + ", 8]", "max_magnitude"),
    ("gain-string", "K_P = [8, 8]", f'K_P = ["{CANARY}", 8]', "gains.K_P[0]"),
    ("gain-nested", "K_P = [8, 8]", "K_P = " + nested(60), "max_nesting"),
    ("workspace-reversed", "q1 = [30, 80]", "q1 = [80, 30]", "s.toml: workspace.q1"),
    ("workspace-inf", "q1 = [30, 80]", "q1 = [-inf, 80]", "workspace.q1"),
    ("workspace-unit", 'unit = "deg"\nq1', 'unit = "deg^2"\nq1', "workspace.unit"),
    ("sample-time-tiny", "sample_time = 0.002", "sample_time = 1e-300", "max_steps"),
    ("duration-huge", "duration = 10.0", "duration = 1e9", "max_steps"),
    ("substeps-huge", "substeps = 4", "substeps = 1000000000", "max_substeps"),
    ("substeps-zero", "substeps = 4", "substeps = 0", "simulation.substeps"),
    ("substeps-float", "substeps = 4", "substeps = 4.5", "simulation.substeps"),
    ("time-unit-power", 'unit = "s"', 'unit = "ms^999999999"', "max_unit_power"),
    ("seed-negative", "seed = 1", "seed = -1", "sensors.seed"),
    ("seed-huge", "seed = 1", "seed = " + "9" * 30, "sensors.seed"),
    (
        "encoder-tiny",
        "encoder_counts_per_rev = 10000",
        "encoder_counts_per_rev = 1e-300",
        "encoder_counts_per_rev",
    ),
    ("normal-zero", "normal = [-0.6, 0.8]", "normal = [0, 0]", "environment.normal"),
    ("stiffness-nan", "stiffness = 3000.0", "stiffness = nan", "environment.stiffness"),
    ("convention", 'force_convention = "sensor"', 'force_convention = "evil"', "force_convention"),
    ("initial-unit", 'q = [45, -58]\nunit = "deg"', 'q = [45, -58]\nunit = "grad"', "initial.unit"),
    ("saturation-kind", 'P = "sigma_s"', 'P = "sigma_x"', "gains.saturation.P"),
    ("L-equals-M", "L_P = [2.25, 2.25]", "L_P = [2.5, 2.5]", "gains.L_P[0]"),
]


@pytest.mark.parametrize(
    ("old", "new", "needle"), [c[1:] for c in SCENARIO_VALUES], ids=[c[0] for c in SCENARIO_VALUES]
)
def test_scenario_value(hostile, old, new, needle):
    hostile.check(["simulate", "s.toml"], {"s.toml": scenario(old, new)}, contains=needle)


#: (id, argv after simulate SCENARIO, needle)
SIMULATE = [
    ("eps-inf", ["--eps", "inf"], "command line: --eps"),
    ("eps-nan", ["--eps", "nan"], "command line: --eps"),
    ("eps-negative", ["--eps", "-1"], "command line: --eps"),
    ("eps-overflow", ["--eps", "1e400"], "command line: --eps"),
    ("certify-samples-negative", ["--certify-samples", "-5"], "--certify-samples"),
    ("certify-samples-huge", ["--certify-samples", "10000000000"], "max_samples"),
    ("out-suffix", ["--out", "t.txt"], "command line: --out"),
    ("plot-suffix", ["--plot", "t.jpg"], "command line: --plot"),
    ("no-certify-alone", ["--no-certify"], "command line: --no-certify"),
    ("controller", ["--controller", "evil"], "command line"),
    ("sample-time-tiny", ["--set", "simulation.sample_time=1e-300"], "--set simulation"),
    ("substeps-huge", ["--set", "simulation.substeps=100000"], "max_substeps"),
]


@pytest.mark.parametrize(
    ("argv", "needle"), [c[1:] for c in SIMULATE], ids=[c[0] for c in SIMULATE]
)
def test_simulate_options(hostile, argv, needle):
    hostile.check(["simulate", S, *argv], contains=needle)


#: (id, argv after model ROBOT, needle)
MODEL = [
    ("q-count", ["--q", "1,2"], "command line: --q"),
    ("q-inf", ["--q", "1,inf,2"], "command line: --q"),
    ("q-nan", ["--q", "nan,1,2"], "command line: --q"),
    ("q-overflow", ["--q", "1e400,1,2"], "command line: --q"),
    ("q-digits", ["--q", "9" * 5000 + ",1,2"], "command line: --q"),
    ("q-empty-item", ["--q", "1,,2"], "command line: --q"),
    ("q-huge", ["--q", "1e300,1,2"], "max_magnitude"),
    ("q-long", ["--q", "1," * 100_000 + "1"], "max_option_chars"),
    ("q-canary", ["--q", CANARY], "command line: --q"),
    ("qd-without-q", ["--qd", "1,2,3"], "command line: --qd"),
    ("qd-negative-inf", ["--q", "1,2,3", "--qd", "-inf,2,3"], "command line: --qd"),
]


@pytest.mark.parametrize(("argv", "needle"), [c[1:] for c in MODEL], ids=[c[0] for c in MODEL])
def test_model_options(hostile, argv, needle):
    hostile.check(["model", A3, *argv], contains=needle)


#: (id, argv after report SCENARIO, needle)
REPORT = [
    ("no-output", [], "command line"),
    ("bad-suffix", ["-o", "r.docx"], "command line"),
    ("samples-zero", ["-o", "r.html", "--samples", "0"], "--samples"),
    ("samples-huge", ["-o", "r.html", "--samples", "99999999999"], "max_samples"),
    ("workspace", ["-o", "r.html", "--workspace", "q1=1..2:3,q2=1:2"], "--workspace"),
    ("set", ["-o", "r.html", "--set", "gains.K_P=" + nested(100)], "--set gains.K_P"),
]


@pytest.mark.parametrize(("argv", "needle"), [c[1:] for c in REPORT], ids=[c[0] for c in REPORT])
def test_report_options(hostile, argv, needle):
    hostile.check(["report", S, *argv], contains=needle)


def test_negative_numbers_after_options(hostile):
    """``--q -10,110,-75`` is a value, not an option (issue 12 point 3)."""
    r = hostile.check(["model", "{base}/scara.toml", "--q", "-10,-75", "--deg", "--json"], expect=0)
    assert len(json.loads(r.stdout)["H"]) == 2


def test_negative_workspace(hostile):
    """A workspace with negative bounds right after the option, and a bad one to stop early."""
    hostile.check(
        ["certify", S, "--workspace", "q1=-80:-30,q2=-75:-40", "--samples", "-1"],
        contains="--samples",
    )


def test_negative_value_of_check_saturation(hostile):
    hostile.check(["check-saturation", "sigma_h:M=2", "--kd", "-1,-2"], contains="--kd")


@pytest.mark.parametrize("where", ["before", "after"])
def test_debug_flag_anywhere(hostile, where):
    argv = ["model", "/nonexistent.toml"]
    argv = ["--debug", *argv] if where == "before" else [*argv, "--debug"]
    hostile.check(argv, contains="no such file")


def test_usage_errors(hostile):
    hostile.check(["no-such-command"], contains="command line")
    hostile.check([], contains="command line")


def test_certify_gains_fresh_interpreter(hostile):
    hostile.check(
        [S, "--set", "gains.K_P=" + nested(500)],
        entry="certify-gains",
        fresh=True,
        contains="max_nesting",
    )
