"""Robot-specific checks: bundled robots, a C with one flipped sign, a singular workspace."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED
from fpc_verify.model.robot import load_robot
from fpc_verify.model.scenario import load_scenario
from fpc_verify.model.symbolic import JointModel, NumericModel
from fpc_verify.paper.robot_checks import check_robot

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"


def by_id(checks):
    return {c.id: c for c in checks}


def _angle(text: str) -> float:
    if text.startswith("2*atan("):
        return 2 * math.atan(float(sp.Rational(text[len("2*atan(") : -1])))
    return float(sp.Rational(text))


@pytest.fixture(scope="module")
def scara_checks():
    return by_id(check_robot(load_robot(ROOT / "robots" / "scara.toml")))


def test_scara_identities_hold_and_copied_C_matches(scara_checks):
    for cid in (
        "H.symmetric",
        "H.pd",
        "Hdot=C+C^T",
        "C.given",
        "C.given.dynamics",
        "C.given.P7",
        "P7.task",
        "P7.task.quadratic",
        "Cx.symmetric",
    ):
        assert scara_checks[cid].status == PROVED, (cid, scara_checks[cid].evidence)
    # without a workspace the SCARA's J is singular somewhere (det J = L1 L2 cos(q1 + q2))
    assert scara_checks["detJ.nonzero"].status == REFUTED


def test_flipped_sign_in_C_is_refuted_with_a_point():
    robot = load_robot(DATA / "proofs_scara_flipped_C.toml")
    checks = by_id(check_robot(robot))
    c = checks["C.given"]
    assert c.status == REFUTED and not c.required
    assert checks["C.given.P7"].status == REFUTED
    assert checks["P7.task"].status == PROVED  # the tool's own C is the Christoffel one
    # the witness, evaluated independently in floats, shows the two matrices differ
    pt = dict(
        part.split(" = ") for part in c.evidence.split(" at ", 1)[1].split(" (")[0].split(", ")
    )
    q = np.array([_angle(pt.get(str(s), "0")) for s in robot.q])
    qd = np.array([float(sp.Rational(pt.get(str(s), "0"))) for s in robot.qd])
    sub = robot.substituted()
    Cg = sp.lambdify([*robot.q, *robot.qd], sub.C_given, "numpy")(*q, *qd)
    C = NumericModel(robot, task=False).C(q, qd)
    assert np.max(np.abs(np.array(Cg, dtype=float) - C)) > 1e-6


def test_singular_workspace_is_reported_not_crashed_on():
    sc = load_scenario(DATA / "proofs_planar_singular.toml")
    checks = by_id(check_robot(sc.robot, sc.workspace))
    d = checks["detJ.nonzero"]
    assert d.status == REFUTED and d.required
    # both sign witnesses lie in the box and det J has opposite signs there (floats, independently)
    num = NumericModel(sc.robot)
    pts = [p.split(")")[0] for p in d.evidence.split("q = (")[1:]]
    vals = [num.detJ(np.array([float(v) for v in p.split(",")])) for p in pts]
    assert vals[0] > 0 > vals[1]
    assert checks["P7.task"].status == PROVED and "det J" in checks["P7.task"].condition


def test_nonsingular_workspace_is_proved():
    sc = load_scenario(ROOT / "robots" / "scara_experiment.toml")
    checks = by_id(check_robot(sc.robot, sc.workspace))
    assert checks["detJ.nonzero"].status == PROVED
    assert checks["H.pd"].status == PROVED


def test_indefinite_inertia_is_refuted(tmp_path):
    text = (
        (DATA / "proofs_planar_arm.toml")
        .read_text()
        .replace(
            'b = { value = 0.06, unit = "kg*m^2", note = "m2 l1 lc2" }',
            'b = { value = 0.3, unit = "kg*m^2" }',
        )
    )
    path = tmp_path / "bad_inertia.toml"
    path.write_text(text)
    robot = load_robot(path)
    c = by_id(check_robot(robot))["H.pd"]
    assert c.status == REFUTED
    q = [float(v.split(" = ")[1]) for v in c.evidence.split(" at ")[1].split(", ")]
    H = NumericModel(robot, task=False).H(np.array(q))
    assert np.linalg.eigvalsh(H).min() < 0


def test_wrong_task_dimension_is_not_checked_but_reported(tmp_path):
    text = (DATA / "proofs_planar_arm.toml").read_text()
    text = text.replace(
        'names = ["x", "y"]\nx = ["l1*cos(q1) + l2*cos(q1+q2)", "l1*sin(q1) + l2*sin(q1+q2)"]',
        'names = ["x"]\nx = ["l1*cos(q1) + l2*cos(q1+q2)"]',
    )
    path = tmp_path / "one_task.toml"
    path.write_text(text)
    checks = by_id(check_robot(load_robot(path)))
    assert checks["P7.task"].status == NOT_REFUTED and "m = n" in checks["P7.task"].evidence


@pytest.mark.parametrize("name", ["pelican.toml", "anthropomorphic3.toml"])
def test_bundled_robots_satisfy_property7(name):
    checks = by_id(check_robot(load_robot(ROOT / "robots" / name)))
    for cid in (
        "H.symmetric",
        "H.pd",
        "Hdot=C+C^T",
        "P7.task",
        "P7.task.quadratic",
        "Cx.symmetric",
    ):
        assert checks[cid].status == PROVED, (cid, checks[cid].evidence)
    assert all(
        set(c.to_dict()) >= {"id", "status", "evidence", "required"} for c in checks.values()
    )


def test_property7_numerically_on_the_arm():
    """Independent float check of what P7.task proves: Hdot_x = C_x + C_x^T (finite differences)."""
    robot = load_robot(ROOT / "robots" / "anthropomorphic3.toml")
    num = NumericModel(robot)
    rng = np.random.default_rng(0)
    q, qd = np.array([-0.2, 1.8, -1.2]), rng.normal(size=3)
    h = 1e-6
    Hxd = (num.H_x(q + h * qd) - num.H_x(q - h * qd)) / (2 * h)
    Cx = num.C_x(q, qd)
    assert np.max(np.abs(Hxd - Cx - Cx.T)) < 1e-5 * max(1.0, np.max(np.abs(Hxd)))
    assert JointModel(robot).C.shape == (3, 3)


def test_a_robot_rational_in_q_is_an_error_not_a_crash(variant):
    """Outside the exact task-space checker's scope (H rational in q): the check says `error`
    with the reason, check-proofs exits 1, nothing raises."""
    from fpc_verify.kernel.status import ERROR
    from fpc_verify.model.robot import load_robot
    from fpc_verify.paper.robot_checks import check_robot

    path = variant("scara.toml", 'H = [["rho1",', 'H = [["rho1 + 1/q1",')
    checks = {c.id: c for c in check_robot(load_robot(path))}
    assert checks["Property7.task"].status == ERROR
    assert "not polynomials" in checks["Property7.task"].evidence
