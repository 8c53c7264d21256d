"""The complete DH form (model/dh.py): conventions, motors, frames, units, inertia checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from fpc_verify.cli import main
from fpc_verify.errors import InputError
from fpc_verify.model.robot import load_robot
from fpc_verify.model.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"
PELICAN = (ROBOTS / "pelican.toml").read_text()
I2_OK = '[["I2/2", 0, 0], [0, "I2/2", 0], [0, 0, "I2"]]'


def _same(a, b, keys=("x", "H", "g", "F")) -> None:
    a, b = a.substituted(), b.substituted()
    for key in keys:
        diff = (getattr(a, key) - getattr(b, key)).applyfunc(sp.expand)
        assert diff == sp.zeros(*diff.shape), key


@pytest.fixture(scope="module")
def pelican():
    return load_robot(ROBOTS / "pelican.toml")


def _write(tmp_path, text, name="r.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_modified_convention_same_robot(tmp_path, pelican):
    """Pelican in Craig's modified DH: frame i sits at joint i, the tip is a tool offset."""
    i = PELICAN.index("[[dh.links]]")
    head = PELICAN[:i].replace('angle_unit = "rad"', 'convention = "modified"\nangle_unit = "rad"')
    head = head.replace("task = [", 'tool = { translation = ["l2", 0, 0] }\ntask = [')
    links = """
[[dh.links]]
a = 0
alpha = 0
d = 0
theta_offset = 0
mass = "m1"
com = ["lc1", 0, 0]
inertia = [["I1/2", 0, 0], [0, "I1/2", 0], [0, 0, "I1"]]

[[dh.links]]
a = "l1"
alpha = 0
d = 0
theta_offset = 0
mass = "m2"
com = ["lc2", 0, 0]
inertia = [["I2/2", 0, 0], [0, "I2/2", 0], [0, 0, "I2"]]
"""
    _same(load_robot(_write(tmp_path, head + links)), pelican)


def test_motor_inertia_adds_reflected_inertia(tmp_path, pelican):
    text = PELICAN.replace('mass = "m2"', 'mass = "m2"\nmotor_inertia = 2\ngear_ratio = -50', 1)
    text = text.replace('length_unit = "m"', 'length_unit = "m"\ninertia_unit = "kg*mm^2"')
    text = text.replace('"I2/2", 0, 0], [0, "I2/2", 0], [0, 0, "I2"]', "0,0,0],[0,0,0],[0,0,0]")
    text = text.replace('"I1/2", 0, 0], [0, "I1/2", 0], [0, 0, "I1"]', "0,0,0],[0,0,0],[0,0,0]")
    r = load_robot(_write(tmp_path, text)).substituted()
    p = pelican.substituted()
    I1, I2 = (v for s, v in pelican.values.items() if s.name in ("I1", "I2"))
    # G^2 I_m = 2500 * 2e-6 kg m^2 on joint 2's diagonal; link inertias removed
    expected = p.H - sp.Matrix([[I1 + I2, I2], [I2, I2]]) + sp.diag(0, sp.Rational(1, 200))
    assert (r.H - expected).applyfunc(sp.expand) == sp.zeros(2, 2)


def test_motor_needs_both_fields(tmp_path):
    text = PELICAN.replace('mass = "m2"', 'mass = "m2"\nmotor_inertia = 2', 1)
    with pytest.raises(InputError, match="give both motor_inertia and gear_ratio"):
        load_robot(_write(tmp_path, text))


def test_base_translation_moves_x_only(tmp_path, pelican):
    text = PELICAN.replace("task = [", "base_translation = [0.1, 0.5, 0]\ntask = [")
    r = load_robot(_write(tmp_path, text))
    _same(r, pelican, keys=("H", "g", "F"))
    d = (r.substituted().x - pelican.substituted().x).applyfunc(sp.expand)
    assert d == sp.Matrix([sp.Rational(1, 10), sp.Rational(1, 2)])


def test_units_on_mass_and_inertia(tmp_path, pelican):
    """m1 written in g, I1 in kg*cm^2: the same SI model."""
    text = PELICAN.replace('mass = "m1"', 'mass = "1000*m1"', 1).replace(
        'length_unit = "m"', 'length_unit = "m"\nmass_unit = "g"\ninertia_unit = "kg*cm^2"'
    )
    text = text.replace(
        '"I1/2", 0, 0], [0, "I1/2", 0], [0, 0, "I1"]',
        '"5000*I1",0,0],[0,"5000*I1",0],[0,0,"10000*I1"]',
    )
    text = text.replace(
        '"I2/2", 0, 0], [0, "I2/2", 0], [0, 0, "I2"]',
        '"5000*I2",0,0],[0,"5000*I2",0],[0,0,"10000*I2"]',
    )
    text = text.replace('mass = "m2"', 'mass = "1000*m2"')
    _same(load_robot(_write(tmp_path, text)), pelican)


BAD_INERTIA = [
    ("negative mass", ('mass = "m2"', "mass = -1"), "dh.links[1].mass", "non-positive mass"),
    ("massless with inertia", ('mass = "m2"', "mass = 0"), "dh.links[1].inertia", "massless"),
    (
        "not semidefinite",
        (I2_OK, '[["I2", 0, 0], [0, "-I2", 0], [0, 0, "I2"]]'),
        "dh.links[1].inertia",
        "not positive semidefinite",
    ),
    (
        "triangle inequality",
        (I2_OK, '[[0, 0, 0], [0, 0, 0], [0, 0, "I2"]]'),
        "dh.links[1].inertia",
        "triangle inequality",
    ),
    (
        "not symmetric",
        (I2_OK, '[["I2/2", 0.001, 0], [0, "I2/2", 0], [0, 0, "I2"]]'),
        "dh.links[1].inertia",
        "not symmetric",
    ),
]  # fmt: skip


@pytest.mark.parametrize("desc,pair,field,words", BAD_INERTIA, ids=[b[0] for b in BAD_INERTIA])
def test_bad_inertia(tmp_path, capsys, desc, pair, field, words):
    path = _write(tmp_path, PELICAN.replace(*pair))
    assert main(["model", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: {path}: {field}: ") and words in err[0]


def test_massless_link_loads(tmp_path):
    text = PELICAN.replace('mass = "m2"', "mass = 0").replace(
        '[["I2/2", 0, 0], [0, "I2/2", 0], [0, 0, "I2"]]', "[[0, 0, 0], [0, 0, 0], [0, 0, 0]]"
    )
    r = load_robot(_write(tmp_path, text)).substituted()
    assert r.H[1, 1] == 0 and r.g[1] == 0


def test_puma_source_tensor_refused(tmp_path):
    """Corke's Puma 560 link 3 tensor diag(0.066, 0.086, 0.0125) is not a rigid body's."""
    text = (ROBOTS / "puma560_3.toml").read_text().replace("[0, 0, 0.02]]", "[0, 0, 0.0125]]")
    with pytest.raises(InputError, match="triangle inequality") as info:
        load_robot(_write(tmp_path, text))
    assert info.value.field == "dh.links[2].inertia"


# --- prismatic joints: SI metres whatever the length unit (the mm bug) ------------------------

RP_ARM = """
[robot]
name = "RP arm"
form = "dh"

[joints]
names = ["q1", "q2"]
types = ["revolute", "prismatic"]

[parameters]
m2 = { value = 3, unit = "kg" }

[dh]
angle_unit = "deg"
length_unit = "mm"
gravity = { values = [0, 0, -9.81], unit = "m/s^2" }
task = ["x", "y"]
friction = [0, 0]
torque_limits = { values = [20, 100], unit = ["N*m", "N"] }

[[dh.links]]
a = 0
alpha = 90
d = 0
theta_offset = 0
mass = 0
com = [0, 0, 0]
inertia = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]

[[dh.links]]
a = 0
alpha = 0
d = 200
theta_offset = 0
mass = "m2"
com = [0, 0, 0]
inertia = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
"""


def test_prismatic_joint_is_si_metres(tmp_path):
    r = load_robot(_write(tmp_path, RP_ARM)).substituted()
    q1, q2 = r.q
    assert r.types == ("revolute", "prismatic")
    # the slider moves along z1 = (sin q1, -cos q1, 0); its offset d = 200 mm = 1/5 m
    reach = q2 + sp.Rational(1, 5)
    assert (r.x - sp.Matrix([reach * sp.sin(q1), -reach * sp.cos(q1)])).applyfunc(
        sp.expand
    ) == sp.zeros(2, 1)
    assert sp.expand(r.H[1, 1] - 3) == 0  # m2, not m2 * 1e-6
    assert sp.expand(r.H[0, 0] - 3 * reach**2) == 0
    assert r.T == (20, 100)


def test_torque_limit_units_needed_per_joint(tmp_path):
    text = RP_ARM.replace('unit = ["N*m", "N"]', 'unit = "N*m"')
    with pytest.raises(InputError, match="one unit per joint"):
        load_robot(_write(tmp_path, text))


SCEN = """
[scenario]
name = "RP arm test"
robot = "rp.toml"

[gains]
K_P = [1, 1]
K_F = [1, 1]
K_D = [1, 1]
A = [1, 1]
B = [1, 1]
M_P = [1, 1]
M_F = [1, 1]
M_D = [1, 1]
M_E = [1, 1]
L_P = [0.5, 0.5]
L_F = [0.5, 0.5]
L_E = [0.5, 0.5]

[environment]
type = "spring"
K_e = [100, 100]
x_e = [0.2, -0.2]

[targets]
x_d = [0.2, -0.2]
f_d = [0, 0]
force_convention = "eq1"

[initial]
q = [30, 50]
unit = UNIT

[workspace]
unit = WSUNIT
q1 = [10, 60]
q2 = [0, 100]

[simulation]
sample_time = 0.001
duration = 1.0
"""


def _scenario(tmp_path, unit, wsunit):
    _write(tmp_path, RP_ARM, "rp.toml")
    return _write(tmp_path, SCEN.replace("WSUNIT", wsunit).replace("UNIT", unit), "s.toml")


def test_scenario_units_per_joint(tmp_path):
    s = load_scenario(_scenario(tmp_path, '["deg", "mm"]', '["deg", "mm"]'))
    assert s.q0 == pytest.approx((np.radians(30), 0.05), rel=1e-15)
    assert s.workspace[1] == pytest.approx((0.0, 0.1), rel=1e-15)
    assert s.workspace[0] == pytest.approx(tuple(np.radians([10, 60])), rel=1e-15)


def test_scenario_angle_unit_on_prismatic_refused(tmp_path):
    with pytest.raises(InputError, match="prismatic joint q2 needs a length unit") as info:
        load_scenario(_scenario(tmp_path, '"deg"', '["deg", "mm"]'))
    assert info.value.field == "initial.unit"
    with pytest.raises(InputError, match="revolute joint q1 needs an angle unit") as info:
        load_scenario(_scenario(tmp_path, '["mm", "mm"]', '["deg", "mm"]'))
    assert info.value.field == "initial.unit[0]"


def test_cli_deg_leaves_prismatic_in_metres(tmp_path, capsys):
    import json

    path = _write(tmp_path, RP_ARM)
    assert main(["model", str(path), "--q", "90,0.3", "--deg", "--json"]) == 0
    x = json.loads(capsys.readouterr().out)["x"]
    assert x == pytest.approx([0.5, 0.0], abs=1e-15)  # reach 0.2 + 0.3 m at q1 = 90 deg


# --- ZYX orientation task coordinates ----------------------------------------------------------

PAN_TILT = """
[robot]
name = "pan-tilt"
form = "dh"

[joints]
names = ["q1", "q2"]

[dh]
angle_unit = "deg"
length_unit = "m"
gravity = { values = [0, 0, -9.81], unit = "m/s^2" }
task = ["yaw", "pitch"]
friction = [0.1, 0.1]
torque_limits = { values = [10, 10], unit = "N*m" }

[[dh.links]]
a = 0
alpha = -90
d = 0
theta_offset = 0
mass = 1
com = [0, 0, 0]
inertia = [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]]

[[dh.links]]
a = 0.2
alpha = 0
d = 0
theta_offset = 0
mass = 0.5
com = [-0.1, 0, 0]
inertia = [[0.001, 0, 0], [0, 0.002, 0], [0, 0, 0.002]]
"""


def test_orientation_task_and_pitch_singularity(tmp_path):
    """Tool frame R = Rz(q1) Rx(-90 deg) Rz(q2): R[2,0] = -sin q2, so pitch = q2 on |q2| < 90."""
    r = load_robot(_write(tmp_path, PAN_TILT, "rp.toml"))
    assert r.task_names == ("yaw", "pitch") and r.pitch_cos2 is not None
    f = sp.lambdify(r.q, r.x, "numpy")
    yaw, pitch = np.asarray(f(0.3, 0.5), float).ravel()
    assert pitch == pytest.approx(0.5, abs=1e-15)
    assert sp.simplify(r.pitch_cos2 - sp.cos(r.q[1]) ** 2) == 0
    ok = SCEN.replace("WSUNIT", '"deg"').replace("UNIT", '"deg"').replace("[0, 100]", "[10, 60]")
    scen = _write(tmp_path, ok, "s.toml")
    load_scenario(scen)
    bad = ok.replace("q2 = [10, 60]", "q2 = [60, 100]")
    with pytest.raises(InputError, match="pitch = \\+/-90 deg") as info:
        load_scenario(_write(tmp_path, bad, "s.toml"))
    assert info.value.field == "workspace"


def test_pitch_refusal_is_a_proof_three_ways(tmp_path):
    """Accepted only when cos(pitch)^2 > 0 is proved; refused boxes say which case they are."""
    from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED
    from fpc_verify.paper.pitch import prove_pitch_regular

    r = load_robot(_write(tmp_path, PAN_TILT, "rp.toml"))
    deg = np.pi / 180
    st, ev = prove_pitch_regular(r, [(0, 10 * deg), (10 * deg, 60 * deg)])
    assert st == PROVED and "proved nonzero" in ev
    st, ev = prove_pitch_regular(r, [(0, 10 * deg), (60 * deg, 100 * deg)])
    assert st == REFUTED and "contains the singularity" in ev and "pi/2" in ev
    # touches 90 deg only at an irrational-looking end: no exact zero at a pi/12 point, and
    # positivity cannot be proved either (cos(pitch)^2 -> 0 at the end of the box)
    st, ev = prove_pitch_regular(r, [(0, 10 * deg), (80 * deg, 89.9999999 * deg)], budget=50)
    assert st == NOT_REFUTED and "not proved" in ev


def test_pitch_refusal_cli_one_line(tmp_path):
    import subprocess
    import sys

    write = lambda t, n: _write(tmp_path, t, n)  # noqa: E731
    write(PAN_TILT, "rp.toml")
    ok = SCEN.replace("WSUNIT", '"deg"').replace("UNIT", '"deg"').replace("[0, 100]", "[60, 100]")
    scen = write(ok, "s.toml")
    res = subprocess.run(
        [sys.executable, "-c", "from fpc_verify.cli import run_main; run_main()", "simulate"]
        + [str(scen)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert "workspace" in lines[0] and "contains the singularity" in lines[0]
