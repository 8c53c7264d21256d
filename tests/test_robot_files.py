"""Robot and scenario files: every class of bad input is one line, names file and field, exit 2."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from fpc_verify.cli import main
from fpc_verify.errors import InputError
from fpc_verify.model.robot import load_robot
from fpc_verify.model.scenario import load_scenario

from .conftest import ROBOTS


def run_cli(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


BAD_ROBOTS = [
    # (description, replacements in scara.toml, expected field, expected words)
    ("malformed TOML", ("[joints]", "[joints"), "", "malformed TOML"),
    (
        "unknown symbol",
        ('"L1*sin(q1) + L2*cos(q2)"', '"L1*sin(q1) + L9*cos(q2)"'),
        "kinematics.x[0]",
        "unknown symbol 'L9'",
    ),
    (
        "code injection",
        ('"L1*sin(q1) + L2*cos(q2)"', "\"__import__('os').system('true')\""),
        "kinematics.x[0]",
        "unexpected character",
    ),
    (
        "attribute access",
        ('"L1*sin(q1) + L2*cos(q2)"', '"q1.__class__"'),
        "kinematics.x[0]",
        "unexpected character",
    ),
    (
        "unknown function",
        ('"L1*sin(q1) + L2*cos(q2)"', '"L1*eval(q1)"'),
        "kinematics.x[0]",
        "unknown function 'eval'",
    ),
    (
        "wrong shape",
        ('friction = ["fv1", "fv2"]', 'friction = ["fv1"]'),
        "dynamics.friction",
        "wrong shape",
    ),
    ("wrong H row", ('["rho4"]]', '["rho4", "rho1", "rho2"]]'), "dynamics.H[1]", "wrong shape"),
    (
        "H not symmetric",
        (
            'H = [["rho1", "-rho2*sin(q1+q2) - rho3*cos(q1+q2)"],'
            '            # (51), upper triangle\n     ["rho4"]]',
            'H = [["rho1", "rho2"], ["rho3", "rho4"]]',
        ),
        "dynamics.H[0][1]",
        "not symmetric",
    ),
    (
        "unknown unit",
        ('L1 = { value = 0.35, unit = "m"', 'L1 = { value = 0.35, unit = "furlong"'),
        "parameters.L1.unit",
        "unknown unit",
    ),
    (
        "missing unit",
        ('L1 = { value = 0.35, unit = "m", ', "L1 = { value = 0.35, "),
        "parameters.L1.unit",
        "missing unit",
    ),
    ("missing field", ('g = ["0", "0"]', ""), "dynamics.g", "exactly one of g"),
    (
        "negative friction",
        ("fv1 = { value = 0.016366", "fv1 = { value = -0.016366"),
        "dynamics.friction[0]",
        "must not be negative",
    ),
    (
        "non-positive torque limit",
        ("values = [9.4, 9.4]", "values = [9.4, 0]"),
        "dynamics.torque_limits.values[1]",
        "must be positive",
    ),
    (
        "unknown field",
        ("[kinematics]", "[kinematics]\nspeed = 3"),
        "kinematics.speed",
        "unknown field",
    ),
]


@pytest.mark.parametrize("desc,pair,field,words", BAD_ROBOTS, ids=[b[0] for b in BAD_ROBOTS])
def test_bad_robot_file_is_one_line_exit_2(variant, capsys, desc, pair, field, words):
    path = variant("scara.toml", *pair)
    code, out, err = run_cli(capsys, "model", str(path))
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert str(path) in err and words in err
    if field:
        assert f": {field}: " in err


def test_non_positive_mass_in_dh_file(variant, capsys):
    path = variant("pelican.toml", "m1 = { value = 6.5225", "m1 = { value = -6.5225")
    code, _, err = run_cli(capsys, "model", str(path))
    assert code == 2 and "dh.links[0].mass" in err and "non-positive mass" in err


def test_dh_bad_angle_unit(variant, capsys):
    path = variant("pelican.toml", 'angle_unit = "rad"', 'angle_unit = "grad"')
    code, _, err = run_cli(capsys, "model", str(path))
    assert code == 2 and "dh.angle_unit" in err


def test_missing_file(capsys, tmp_path):
    code, _, err = run_cli(capsys, "model", str(tmp_path / "none.toml"))
    assert code == 2 and "no such file" in err


BAD_SCENARIOS = [
    (
        "non-positive stiffness",
        ("stiffness = 3000.0", "stiffness = 0.0"),
        "environment.stiffness",
        "must be positive",
    ),
    ("negative gain", ("K_P = [8, 8]", "K_P = [-8, 8]"), "gains.K_P[0]", "must be positive"),
    ("gain wrong shape", ("K_D = [70, 70]", "K_D = [70, 70, 70]"), "gains.K_D", "wrong shape"),
    ("L not below M", ("L_P = [2.25, 2.25]", "L_P = [2.5, 2.25]"), "gains.L_P[0]", "0 < L < M"),
    ("unknown saturation", ('D = "sigma_h"', 'D = "tanh"'), "gains.saturation.D", "must be one of"),
    (
        "unknown convention",
        ('force_convention = "sensor"', 'force_convention = "up"'),
        "targets.force_convention",
        "must be one of",
    ),
    (
        "angle unit",
        ('[initial]\nq = [45, -58]\nunit = "deg"', '[initial]\nq = [45, -58]\nunit = "grad"'),
        "initial.unit",
        "angle unit",
    ),
    ("empty workspace", ("q1 = [30, 80]", "q1 = [80, 30]"), "workspace.q1", "empty range"),
    ("missing robot", ('robot = "scara.toml"', 'robot = "nobody.toml"'), "", "no such file"),
]


@pytest.mark.parametrize("desc,pair,field,words", BAD_SCENARIOS, ids=[b[0] for b in BAD_SCENARIOS])
def test_bad_scenario_file(variant, desc, pair, field, words):
    path = variant("scara_experiment.toml", *pair)
    with pytest.raises(InputError) as info:
        load_scenario(path)
    line = info.value.line()
    assert words in line and "\n" not in line
    if field:
        assert str(path) in line and f": {field}: " in line


def test_set_override_and_workspace():
    s = load_scenario(
        ROBOTS / "scara_experiment.toml", ["gains.B=[0.1,0.1]"], "q1=20:70,q2=-80:-30"
    )
    assert s.gains.B == (0.1, 0.1)
    assert s.workspace[0] == pytest.approx((0.349065850, 1.221730476))
    assert s.targets.f_d_eq1 == (6.0, -8.0)  # sensor convention converted to the f_e of (1)


@pytest.mark.parametrize(
    "bad,words",
    [
        (["gains.B=[0.1,"], "not a TOML value"),
        (["gainsB"], "expected section.key=value"),
        (["gains.K_F=[-1, 1]"], "must be positive"),
    ],
)
def test_bad_override(bad, words):
    with pytest.raises(InputError) as info:
        load_scenario(ROBOTS / "scara_experiment.toml", bad)
    assert words in info.value.line()


@pytest.mark.parametrize(
    "ws,words",
    [
        ("q1=20:70", "no range for joint"),
        ("q1=20-70,q2=1:2", "name=lo:hi"),
        ("q1=1:2,q2=1:2,q9=1:2", "unknown joint"),
    ],
)
def test_bad_workspace(ws, words):
    with pytest.raises(InputError) as info:
        load_scenario(ROBOTS / "scara_experiment.toml", [], ws)
    assert words in info.value.line() and "--workspace" in info.value.line()


def test_explicit_potential_energy_gives_gradient(variant):
    path = variant("scara.toml", 'g = ["0", "0"]', 'U = "2*sin(q1) + 3*cos(q1 + q2)"')
    r = load_robot(path)
    q1, q2 = r.q
    import sympy as sp

    assert sp.simplify(r.g[0] - (2 * sp.cos(q1) - 3 * sp.sin(q1 + q2))) == 0
    assert sp.simplify(r.g[1] + 3 * sp.sin(q1 + q2)) == 0


def test_model_json_keys_at_experiment_start(capsys):
    code, out, _ = run_cli(
        capsys, "model", str(ROBOTS / "scara.toml"), "--q", "45,-58", "--deg", "--json"
    )
    assert code == 0
    data = json.loads(out)
    assert list(data) == ["H", "C", "g", "F", "x", "J", "detJ", "H_x", "C_x", "F_x", "g_x"]
    assert data["x"] == pytest.approx([0.4860, -0.1341], abs=5e-5)
    assert len(data["H_x"]) == 2 and len(data["H_x"][0]) == 2


def test_model_symbolic_and_latex(capsys):
    code, out, _ = run_cli(capsys, "model", str(ROBOTS / "pelican.toml"), "--latex")
    assert code == 0 and r"\dot{q_{2}}" in out and "\\sin" in out


def test_console_script_has_no_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot\n")
    proc = subprocess.run(
        [sys.executable, "-m", "fpc_verify", "model", str(bad)], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1
