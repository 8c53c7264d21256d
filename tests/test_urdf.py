"""URDF robots (model/urdf.py): exact twins of DH files, and one-line errors for bad URDFs."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from fpc_verify.cli.model import numeric_model
from fpc_verify.errors import InputError
from fpc_verify.model.robot import load_robot
from fpc_verify.model.symbolic import NumericModel

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"


def same_model(a, b) -> None:
    """Exactly the same x, H, g, F and T, once every parameter has its value."""
    a, b = a.substituted(), b.substituted()
    assert a.q == b.q and a.types == b.types
    for key in ("x", "H", "g", "F"):
        diff = (getattr(a, key) - getattr(b, key)).applyfunc(sp.expand)
        assert diff == sp.zeros(*diff.shape), key
    assert a.T == b.T


@pytest.fixture(scope="module")
def pelican_pair():
    return load_robot(ROBOTS / "pelican.toml"), load_robot(ROBOTS / "pelican_urdf.toml")


@pytest.fixture(scope="module")
def puma_pair():
    return load_robot(ROBOTS / "puma560_3.toml"), load_robot(ROBOTS / "puma560_3_urdf.toml")


def test_pelican_urdf_is_pelican_dh(pelican_pair):
    same_model(*pelican_pair)
    assert pelican_pair[1].form == "urdf"


def test_puma_urdf_is_puma_dh(puma_pair):
    same_model(*puma_pair)


@pytest.mark.parametrize("pair", ["pelican_pair", "puma_pair"])
def test_model_json_agrees(request, pair):
    """``model --json`` numbers of the URDF and DH forms agree to 1e-12 at random (q, qdot).

    Pelican: the whole ``--json`` object (joint and task space); Puma: the joint-space keys and
    x, J (its task-space model (3) takes minutes to compile, and follows from these).
    """
    dh, urdf = request.getfixturevalue(pair)
    rng = np.random.default_rng(3)
    if pair == "pelican_pair":
        keys = ("H", "C", "g", "F", "x", "J", "detJ", "H_x", "C_x", "F_x", "g_x")
        evaluate = numeric_model
    else:
        keys = ("H", "C", "g", "F", "x", "J")
        models = {id(r): NumericModel(r, task=False) for r in (dh, urdf)}

        def evaluate(robot, q, qd):
            m = models[id(robot)]
            return {
                "H": m.H(q),
                "C": m.C(q, qd),
                "g": m.g(q),
                "F": m.F(q),
                "x": m.x(q),
                "J": m.J(q),
            }

    for _ in range(10):
        q, qd = rng.uniform(-np.pi, np.pi, dh.n), rng.uniform(-2, 2, dh.n)
        a, b = evaluate(dh, q, qd), evaluate(urdf, q, qd)
        for key in keys:
            va, vb = np.asarray(a[key], float), np.asarray(b[key], float)
            assert np.allclose(va, vb, rtol=1e-12, atol=1e-12 * max(1, np.abs(va).max())), key


def test_model_cli_on_urdf():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-c", "from fpc_verify.cli import run_main; run_main()"]
    args = ["model", str(ROBOTS / "pelican_urdf.toml"), "--q", "0.3,0.4", "--json"]
    out = subprocess.run(cmd + args, capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    H = np.array(json.loads(out.stdout)["H"])
    # Pelican's H (Kelly et al. 2005, eq. (5.x)): H11 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 c2)
    # + I1 + I2, computed here from the URDF's numbers by hand
    m1, m2, l1, lc1, lc2, I1, I2 = 6.5225, 2.0458, 0.26, 0.0983, 0.0229, 0.1213, 0.01616
    c2 = np.cos(0.4)
    H11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    H12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    assert np.allclose(H, [[H11, H12], [H12, m2 * lc2**2 + I2]], rtol=1e-12)


# --- bad URDFs -----------------------------------------------------------------------------

GOOD = (ROBOTS / "pelican.urdf").read_text()


def _write(
    tmp_path, urdf_text: str, toml_extra: str = "", tip="tip", base="base_link", task='"x", "y"'
) -> Path:
    (tmp_path / "arm.urdf").write_text(urdf_text)
    toml = f"""
[robot]
name = "test arm"
form = "urdf"

[urdf]
file = "arm.urdf"
base_link = "{base}"
tip_link = "{tip}"
gravity = {{ values = [0, -9.81, 0], unit = "m/s^2" }}
task = [{task}]
{toml_extra}
"""
    path = tmp_path / "arm.toml"
    path.write_text(toml)
    return path


BAD = [
    # (description, replacement in pelican.urdf, element, words)
    ("missing link", ('<child link="forearm"/>', '<child link="elbow"/>'), "joint[name=q2]/child",
     "missing link"),
    ("two parents", ('<parent link="forearm"/>\n    <child link="tip"/>',
                     '<parent link="forearm"/>\n    <child link="upper_arm"/>'),
     "joint[name=tip_joint]", "two parents"),
    ("floating joint", ('name="q2" type="revolute"', 'name="q2" type="floating"'),
     "joint[name=q2]", "floating joint not supported"),
    ("planar joint", ('name="q1" type="revolute"', 'name="q1" type="planar"'),
     "joint[name=q1]", "planar joint not supported"),
    ("zero mass", ('<mass value="2.0458"/>', '<mass value="0"/>'),
     "link[name=forearm]/inertial/mass", "mass must be positive"),
    ("negative mass", ('<mass value="6.5225"/>', '<mass value="-6.5225"/>'),
     "link[name=upper_arm]/inertial/mass", "mass must be positive"),
    ("not definite", ('ixx="0.06065"', 'ixx="-0.06065"'),
     "link[name=upper_arm]/inertial/inertia", "not positive semidefinite"),
    ("triangle", ('ixx="0.00808" ixy="0" ixz="0" iyy="0.00808"',
                  'ixx="0.001" ixy="0" ixz="0" iyy="0.001"'),
     "link[name=forearm]/inertial/inertia", "triangle inequality"),
    ("no effort", ('effort="15"', 'effort="0"'), "joint[name=q2]/limit", "no positive effort"),
    ("bad damping", ('damping="0.175"', 'damping="-1"'), "joint[name=q2]/dynamics",
     "negative damping"),
    ("malformed", ("</robot>", "</robt>"), "robot", "cannot read URDF"),
]  # fmt: skip


@pytest.mark.parametrize("desc,pair,element,words", BAD, ids=[b[0] for b in BAD])
def test_bad_urdf(tmp_path, desc, pair, element, words):
    assert pair[0] in GOOD
    path = _write(tmp_path, GOOD.replace(pair[0], pair[1], 1))
    with pytest.raises(InputError) as info:
        load_robot(path)
    err = info.value
    assert err.source == str(tmp_path / "arm.urdf"), err.line()
    assert err.field == element, err.line()
    assert words in err.problem, err.line()


def test_tip_not_below_base(tmp_path):
    path = _write(tmp_path, GOOD, base="forearm", tip="upper_arm")
    with pytest.raises(InputError, match="not below base_link"):
        load_robot(path)


def test_unknown_link_and_unlocked_joint(tmp_path):
    with pytest.raises(InputError, match="no link 'hand'"):
        load_robot(_write(tmp_path, GOOD, tip="hand"))
    # the chain base -> forearm leaves tip_joint fixed (fine) but q2 beyond must be locked
    with pytest.raises(InputError, match="lock it"):
        load_robot(_write(tmp_path, GOOD, tip="upper_arm"))


def test_bad_urdf_cli_one_line(tmp_path):
    path = _write(tmp_path, GOOD.replace('<mass value="0"', "x").replace('"2.0458"', '"0"'))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-c", "from fpc_verify.cli import run_main; run_main()"]
    out = subprocess.run(cmd + ["model", str(path)], capture_output=True, text=True, env=env)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and out.stdout == ""
    assert lines[0] == (
        f"error: {tmp_path / 'arm.urdf'}: link[name=forearm]/inertial/mass: "
        "mass must be positive, got 0 (a massless link needs a zero tensor)"
    )


# --- locked joints, overrides, tool, exact rpy -----------------------------------------------


def test_locked_joint_and_overrides(tmp_path):
    """Lock q2 at 90 deg: a 1-joint robot whose forearm is folded into the upper arm."""
    extra = """locked = { q2 = { value = 90, unit = "deg" } }
friction = [0.5]
torque_limits = { values = [40], unit = "N*m" }
tool = { translation = [0, -0.1, 0], unit = "m" }
"""
    r = load_robot(_write(tmp_path, GOOD, extra, task='"x"'))
    (q1,) = r.q
    assert r.F == sp.Matrix([[sp.Rational(1, 2)]]) and r.T == (40,)
    # tip: 0.26 down the upper arm, then 0.26 + 0.1 along the forearm turned by +90 deg
    l1, l2 = sp.Rational(26, 100), sp.Rational(36, 100)
    assert sp.expand(r.x[0] - (l1 * sp.sin(q1) + l2 * sp.cos(q1))) == 0
    m2, lc2 = sp.Rational(20458, 10000), sp.Rational(229, 10000)
    I = sp.Rational(1213, 10000) + sp.Rational(1616, 100000)  # noqa: E741
    H11 = sp.Rational(65225, 10000) * sp.Rational(983, 10000) ** 2 + m2 * (l1**2 + lc2**2) + I
    assert sp.expand(r.H[0, 0] - H11) == 0


def test_axis_normalised():
    from fpc_verify.model.urdf import _axis

    assert _axis([0, 3, 4], "joint", "f.urdf") == sp.Matrix(
        [0, sp.Rational(3, 5), sp.Rational(4, 5)]
    )
    assert _axis([1, 1, 0], "joint", "f.urdf") == sp.Matrix([1, 1, 0]) / sp.sqrt(2)
    with pytest.raises(InputError, match="zero axis"):
        _axis([0, 0, 0], "joint", "f.urdf")


def test_exact_rpy(tmp_path):
    """rpy = "0.1 0.2 0.3" enters as the exact rationals 1/10, 1/5, 3/10."""
    from fpc_verify.model.chain import rpy_matrix

    text = GOOD.replace(
        '<origin xyz="0 -0.26 0" rpy="0 0 0"/>', '<origin xyz="0 -0.26 0" rpy="0.1 0.2 0.3"/>'
    )
    r = load_robot(_write(tmp_path, text, task='"x", "y", "z"'))
    R = rpy_matrix(sp.Rational(1, 10), sp.Rational(1, 5), sp.Rational(3, 10))
    q1, q2 = r.q
    x = r.substituted().x.subs({q1: 0, q2: 0})
    tip0 = sp.Matrix([0, -sp.Rational(26, 100), 0]) + R * sp.Matrix([0, -sp.Rational(26, 100), 0])
    # exact expressions, compared to 40 digits (their forms differ)
    assert max(abs(e) for e in (x - tip0).evalf(40)) < 1e-38
    # the constant angles are exact parameters (an angle each, inside the arguments), never floats
    angles = {p.value for p in r.parameters if p.unit == "rad"}
    assert angles == {sp.Rational(1, 10), sp.Rational(1, 5), sp.Rational(3, 10)}
    assert not r.substituted().x.atoms(sp.Float)


@pytest.mark.parametrize("name", ["pelican_urdf_spring.toml", "puma560_3_urdf_spring.toml"])
def test_shipped_urdf_scenarios_load(name):
    from fpc_verify.model.scenario import load_scenario

    s = load_scenario(ROBOTS / name)
    assert s.robot.form == "urdf" and len(s.q0) == s.robot.n
    assert all(lo <= q <= hi for q, (lo, hi) in zip(s.q0, s.workspace, strict=True))
