"""Oracle: every bundled DH and URDF robot against Pinocchio (``pip install '.[oracle]'``).

H, C(q, qdot) qdot, g, x and J of our exact model, evaluated in floating point, are compared at
50 random configurations with Pinocchio's ``crba``, ``computeCoriolisMatrix``,
``computeGeneralizedGravity``, ``forwardKinematics`` and ``computeJointJacobians``, to 1e-12
relative. Pinocchio reads URDF files with its own parser; DH robots are built here joint by joint
from the raw ``[dh]`` table, so neither side shares our kinematics code. Robots given by
explicit expressions (``scara.toml``, ``anthropomorphic3.toml``) have no link geometry to give
Pinocchio and are not compared here; ``pelican.toml`` and ``puma560_3.toml`` have URDF twins.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

pin = pytest.importorskip(
    "pinocchio", reason="Pinocchio not installed: pip install '.[oracle]' (the pin wheel)"
)

from fpc_verify.model.expr import parse_expr  # noqa: E402
from fpc_verify.model.robot import load_robot  # noqa: E402
from fpc_verify.model.symbolic import NumericModel  # noqa: E402
from fpc_verify.model.units import unit_factor  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"
BUNDLED = sorted(
    p
    for p in (ROOT / "robots").glob("*.toml")
    if tomllib.loads(p.read_text()).get("robot", {}).get("form") in ("dh", "urdf")
)
FIXTURES = [DATA / "arm4_modified.toml", DATA / "arm_rpy.toml"]
N_CONFIGS = 50


def _num(value, robot, factor=1) -> float:
    symbols = {p.symbol.name: p.symbol for p in robot.parameters}
    return float(parse_expr(value, symbols, "oracle", "oracle").xreplace(robot.values) * factor)


def _se3(R=None, p=(0, 0, 0)):
    return pin.SE3(np.eye(3) if R is None else np.asarray(R, float), np.asarray(p, float))


def _rx(t):
    return _se3(pin.utils.rotate("x", t))


def _rz(t):
    return _se3(pin.utils.rotate("z", t))


def _dh_pinocchio(path: Path, robot):
    """A Pinocchio model built joint by joint from the file's DH table (not from our chain)."""
    dh = tomllib.loads(path.read_text())["dh"]
    ang = float(unit_factor(dh["angle_unit"], "", ""))
    length = float(unit_factor(dh["length_unit"], "", ""))
    mass_u = float(unit_factor(dh.get("mass_unit", "kg"), "", ""))
    inertia_u = float(unit_factor(dh.get("inertia_unit", "kg*m^2"), "", ""))
    modified = dh.get("convention", "standard") == "modified"
    R0 = [[_num(v, robot) for v in row] for row in dh.get("base_rotation", np.eye(3).tolist())]
    p0 = [_num(v, robot, length) for v in dh.get("base_translation", [0, 0, 0])]
    model = pin.Model()
    parent, placement = 0, _se3(R0, p0)
    for i, (link, kind) in enumerate(zip(dh["links"], robot.types, strict=True)):
        a, alpha = _num(link["a"], robot, length), _num(link["alpha"], robot, ang)
        d, off = _num(link["d"], robot, length), _num(link["theta_offset"], robot, ang)
        tz = _se3(p=(0, 0, d))
        if modified:
            pre = placement * _rx(alpha) * _se3(p=(a, 0, 0)) * _rz(off)
            post = tz if kind == "revolute" else _se3()
            place = pre if kind == "revolute" else pre * tz
        else:
            post = _se3(p=(a, 0, 0)) * _rx(alpha)
            place = placement * _rz(off) if kind == "revolute" else placement * _rz(off) * tz
            post = tz * post if kind == "revolute" else post
        joint = pin.JointModelRZ() if kind == "revolute" else pin.JointModelPZ()
        jid = model.addJoint(parent, joint, place, f"j{i}")
        inertia = np.array([[_num(v, robot, inertia_u) for v in row] for row in link["inertia"]])
        com = [_num(v, robot, length) for v in link["com"]]
        model.appendBodyToJoint(
            jid, pin.Inertia(_num(link["mass"], robot, mass_u), np.array(com), inertia), post
        )
        if "motor_inertia" in link:
            G = _num(link["gear_ratio"], robot)
            model.armature[i] = G**2 * _num(link["motor_inertia"], robot, inertia_u)
        parent, placement = jid, post
    tool = dh.get("tool", {})
    R_t = [[_num(v, robot) for v in row] for row in tool.get("rotation", np.eye(3).tolist())]
    p_t = [_num(v, robot, length) for v in tool.get("translation", [0, 0, 0])]
    fid = model.addFrame(
        pin.Frame("tool", parent, placement * _se3(R_t, p_t), pin.FrameType.OP_FRAME)
    )
    grav = dh["gravity"]
    g0 = [_num(v, robot, unit_factor(grav["unit"], "", "")) for v in grav["values"]]
    return model, fid, g0


def _urdf_pinocchio(path: Path, robot):
    """Pinocchio's own URDF parser, locked joints removed by buildReducedModel."""
    top = tomllib.loads(path.read_text())["urdf"]
    full = pin.buildModelFromUrdf(str(path.parent / top["file"]))
    assert full.names[1] != "root_joint"  # a fixed base
    locked = top.get("locked", {})
    qref = pin.neutral(full)
    ids = []
    for name, value in locked.items():
        jid = full.getJointId(name)
        qref[full.joints[jid].idx_q] = value
        ids.append(jid)
    model = pin.buildReducedModel(full, ids, qref) if ids else full
    assert list(model.names)[1:] == [s.name for s in robot.q]
    assert model.frames[model.getFrameId(top["base_link"])].parentJoint == 0
    tip = model.getFrameId(top["tip_link"])
    frame = model.frames[tip]
    tool = top.get("tool", {})
    p_t = [
        float(v) * float(unit_factor(tool.get("unit", "m"), "", ""))
        for v in tool.get("translation", [0, 0, 0])
    ]
    R_t = np.asarray(tool.get("rotation", np.eye(3)), float)
    place = frame.placement * _se3(R_t, p_t)
    fid = model.addFrame(pin.Frame("tool", frame.parentJoint, tip, place, pin.FrameType.OP_FRAME))
    grav = top["gravity"]
    g0 = [float(v) * float(unit_factor(grav["unit"], "", "")) for v in grav["values"]]
    return model, fid, g0


def _pinocchio_values(model, fid, task, q, v):
    data = model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle
    Cv = pin.computeCoriolisMatrix(model, data, q, v) @ v
    g = pin.computeGeneralizedGravity(model, data, q)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    pin.computeJointJacobians(model, data, q)
    J6 = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    pose = data.oMf[fid]
    rpy = pin.rpy.matrixToRpy(pose.rotation)
    # omega = E(rpy) rpy_dot (world frame), so the angle rows of J are E^-1 J_omega
    J_rpy = np.linalg.solve(pin.rpy.computeRpyJacobian(rpy, pin.ReferenceFrame.WORLD), J6[3:])
    rows = {"x": 0, "y": 1, "z": 2}
    x, J = [], []
    for name in task:
        if name in rows:
            x.append(pose.translation[rows[name]])
            J.append(J6[rows[name]])
        else:
            k = ("roll", "pitch", "yaw").index(name)
            x.append(rpy[k])
            J.append(J_rpy[k])
    return {"H": M, "Cqd": Cv, "g": g, "x": np.array(x), "J": np.array(J)}


def _close(ours, theirs, what):
    scale = max(1.0, float(np.abs(theirs).max()))
    err = float(np.abs(np.asarray(ours) - theirs).max())
    assert err <= 1e-12 * scale, f"{what}: max error {err:.3g} (scale {scale:.3g})"


# the two feature fixtures take minutes (4 joints, rpy constants): slow; bundled robots always run
CASES = BUNDLED + [pytest.param(p, marks=pytest.mark.slow) for p in FIXTURES]


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.name)
def test_against_pinocchio(path):
    robot = load_robot(path)
    if robot.form == "dh":
        model, fid, g0 = _dh_pinocchio(path, robot)
    else:
        model, fid, g0 = _urdf_pinocchio(path, robot)
    model.gravity = pin.Motion(np.array(g0), np.zeros(3))
    num = NumericModel(robot, task=False)
    rng = np.random.default_rng(12)
    for k in range(N_CONFIGS):
        q = np.array(
            [
                rng.uniform(-np.pi, np.pi) if t == "revolute" else rng.uniform(-0.1, 0.2)
                for t in robot.types
            ]
        )
        v = rng.uniform(-2, 2, robot.n)
        ref = _pinocchio_values(model, fid, robot.task_names, q, v)
        ours = {
            "H": num.H(q),
            "Cqd": num.C(q, v) @ v,
            "g": num.g(q),
            "x": num.x(q),
            "J": num.J(q),
        }
        for key, value in ours.items():
            _close(value, ref[key], f"{path.name} config {k}: {key}")


def test_bundled_robots_found():
    names = {p.name for p in BUNDLED}
    assert {"pelican.toml", "pelican_urdf.toml", "puma560_3.toml", "puma560_3_urdf.toml"} <= names


def _example_robot_data_urdf(rel: str) -> Path:
    from importlib import metadata

    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        pytest.skip("example-robot-data not installed: pip install '.[oracle]'")
    for f in dist.files or []:
        if str(f).endswith(rel):
            return Path(dist.locate_file(f))
    pytest.skip(f"example-robot-data has no {rel}")


@pytest.mark.slow
def test_real_arm_subchain_ur5(tmp_path):
    """A real arm: UR5 (example-robot-data) base_link -> wrist_1_link, wrist joints locked.

    Its URDF has rpy origins (1.57079632679, -3.14159265359), a massless ee_link and meshes
    that are not loaded. Compared with Pinocchio's own parse of the same file.
    """
    urdf = _example_robot_data_urdf("ur_description/urdf/ur5_robot.urdf")
    path = tmp_path / "ur5_3.toml"
    path.write_text(
        f"""
[robot]
name = "UR5 joints 1-3, wrist locked"
form = "urdf"

[urdf]
file = "{urdf}"
base_link = "base_link"
tip_link = "wrist_1_link"
locked = {{ wrist_1_joint = 0.3, wrist_2_joint = -0.5, wrist_3_joint = 0 }}
gravity = {{ values = [0, 0, -9.81], unit = "m/s^2" }}
task = ["x", "y", "z"]
friction = [1, 1, 1]
"""
    )
    robot = load_robot(path)
    assert [s.name for s in robot.q] == ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"]
    assert robot.T == (150, 150, 150)  # <limit effort>
    model, fid, g0 = _urdf_pinocchio(path, robot)
    model.gravity = pin.Motion(np.array(g0), np.zeros(3))
    num = NumericModel(robot, task=False)
    rng = np.random.default_rng(4)
    for k in range(N_CONFIGS):
        q, v = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-2, 2, 3)
        ref = _pinocchio_values(model, fid, robot.task_names, q, v)
        ours = {"H": num.H(q), "Cqd": num.C(q, v) @ v, "g": num.g(q), "x": num.x(q), "J": num.J(q)}
        for key, value in ours.items():
            _close(value, ref[key], f"UR5 config {k}: {key}")
