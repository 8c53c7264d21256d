"""Joint- and task-space models of the bundled robots (eqs. (1), (3), (50)-(52))."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from fpc_verify.model.robot import load_robot
from fpc_verify.model.symbolic import JointModel, NumericModel, TaskModel, christoffel_C

from .conftest import ROBOTS

RNG = np.random.default_rng(7)


@pytest.fixture(scope="module")
def scara():
    return load_robot(ROBOTS / "scara.toml")


@pytest.fixture(scope="module")
def arm3():
    return load_robot(ROBOTS / "anthropomorphic3.toml")


@pytest.fixture(scope="module")
def pelican():
    return load_robot(ROBOTS / "pelican.toml")


@pytest.fixture(scope="module")
def numeric(scara, arm3, pelican):
    return {
        "scara": NumericModel(scara),
        "arm3": NumericModel(arm3),
        "pelican": NumericModel(pelican),
    }


def test_scara_christoffel_C_equals_printed_52(scara):
    # The file carries (52) as printed; the tool derives C from H alone.
    C = JointModel(scara).C
    assert scara.C_given is not None
    assert (C - scara.C_given).applyfunc(sp.expand) == sp.zeros(2, 2)


def test_christoffel_C_detects_a_different_C(scara):
    wrong = scara.C_given.copy()
    wrong[0, 1] = -wrong[0, 1]
    assert (JointModel(scara).C - wrong).applyfunc(sp.expand) != sp.zeros(2, 2)


def test_christoffel_makes_Hdot_minus_2C_skew(arm3):
    jm = JointModel(arm3)
    N = (jm.Hdot - 2 * jm.C).applyfunc(sp.expand)
    assert (N + N.T).applyfunc(sp.expand) == sp.zeros(3, 3)


def test_christoffel_of_a_constant_H_is_zero():
    q = sp.symbols("a b", real=True)
    qd = sp.symbols("ad bd", real=True)
    assert christoffel_C(sp.Matrix([[2, 1], [1, 3]]), q, qd) == sp.zeros(2, 2)


def test_scara_x0_reproduces_section_6(numeric):
    x0 = numeric["scara"].x(np.deg2rad([45.0, -58.0]))
    assert np.allclose(x0, [0.4860, -0.1341], atol=5e-5)


def test_arm3_x0_reproduces_section_5(numeric):
    x0 = numeric["arm3"].x(np.deg2rad([-10.0, 110.0, -75.0]))
    assert np.allclose(x0, [0.364, 0.627, -0.215], atol=5e-4)


def test_scara_jacobian_is_50(scara):
    q1, q2 = scara.q
    L1, L2 = (p.symbol for p in scara.parameters[:2])
    J50 = sp.Matrix([[L1 * sp.cos(q1), -L2 * sp.sin(q2)], [-L1 * sp.sin(q1), L2 * sp.cos(q2)]])
    assert (JointModel(scara).J - J50).applyfunc(sp.expand) == sp.zeros(2, 2)


@pytest.mark.parametrize("name", ["scara", "arm3", "pelican"])
def test_H_symmetric_positive_definite_at_random_configurations(numeric, name):
    num = numeric[name]
    q = RNG.uniform(-np.pi, np.pi, size=(500, num.robot.n))
    H = num.H(q)
    assert np.allclose(H, np.swapaxes(H, -1, -2), atol=0)
    assert np.linalg.eigvalsh(H).min() > 0


def _pelican_textbook(q, qd):
    """Kelly, Santibanez and Loria's Pelican model, written out by hand (independent of DH)."""
    l1, lc1, lc2, m1, m2, I1, I2, g = 0.26, 0.0983, 0.0229, 6.5225, 2.0458, 0.1213, 0.01616, 9.81
    q1, q2 = q
    H = np.array(
        [
            [
                m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * np.cos(q2)) + I1 + I2,
                m2 * (lc2**2 + l1 * lc2 * np.cos(q2)) + I2,
            ],
            [m2 * (lc2**2 + l1 * lc2 * np.cos(q2)) + I2, m2 * lc2**2 + I2],
        ]
    )
    h = m2 * l1 * lc2 * np.sin(q2)
    C = np.array([[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]])
    gv = np.array(
        [
            (m1 * lc1 + m2 * l1) * g * np.sin(q1) + m2 * lc2 * g * np.sin(q1 + q2),
            m2 * lc2 * g * np.sin(q1 + q2),
        ]
    )
    x = np.array(
        [l1 * np.sin(q1) + 0.26 * np.sin(q1 + q2), -l1 * np.cos(q1) - 0.26 * np.cos(q1 + q2)]
    )
    return H, C, gv, x


def test_dh_model_agrees_with_hand_derivation(numeric):
    num = numeric["pelican"]
    for _ in range(50):
        q, qd = RNG.uniform(-np.pi, np.pi, 2), RNG.uniform(-3, 3, 2)
        H, C, g, x = _pelican_textbook(q, qd)
        assert np.abs(num.H(q) - H).max() < 1e-10
        assert np.abs(num.C(q, qd) - C).max() < 1e-10
        assert np.abs(num.g(q) - g).max() < 1e-10
        assert np.abs(num.x(q) - x).max() < 1e-10


def test_dh_spatial_arm_matches_sympy_mechanics(tmp_path):
    """A non-planar 2-link DH arm against an independent Lagrangian from sympy.physics.mechanics."""
    me = pytest.importorskip("sympy.physics.mechanics")
    text = """
[robot]
name = "spatial test arm"
form = "dh"
[joints]
names = ["q1", "q2"]
[parameters]
a2 = { value = 0.4, unit = "m" }
m1 = { value = 2.0, unit = "kg" }
m2 = { value = 1.5, unit = "kg" }
[dh]
angle_unit = "deg"
length_unit = "m"
gravity = { values = [0, 0, -9.81], unit = "m/s^2" }
task = ["x", "y"]
friction = [0, 0]
torque_limits = { values = [10, 10], unit = "N*m" }
[[dh.links]]
a = 0
alpha = 90
d = 0.3
theta_offset = 0
mass = "m1"
com = [0, -0.1, 0]
inertia = [[0.02, 0, 0], [0, 0.01, 0], [0, 0, 0.02]]
[[dh.links]]
a = "a2"
alpha = 0
d = 0
theta_offset = 0
mass = "m2"
com = [-0.2, 0, 0]
inertia = [[0.001, 0, 0], [0, 0.03, 0], [0, 0, 0.03]]
"""
    path = tmp_path / "spatial.toml"
    path.write_text(text)
    num = NumericModel(load_robot(path), task=True)

    # Independent: frames rotated by sympy.physics.vector, kinetic energy from velocities.
    q1, q2 = me.dynamicsymbols("q1 q2")
    N = me.ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [q1, N.z])
    B1 = A.orientnew("B1", "Axis", [sp.pi / 2, A.x])  # frame 1 (alpha = 90 deg)
    B2 = B1.orientnew("B2", "Axis", [q2, B1.z])  # frame 2
    O = me.Point("O")
    O.set_vel(N, 0)
    P1 = O.locatenew("P1", 0.3 * N.z)  # frame 1 origin (d = 0.3)
    G1 = P1.locatenew("G1", -0.1 * B1.y)
    G2 = P1.locatenew("G2", sp.Rational(2, 5) * B2.x - 0.2 * B2.x)  # frame 2 origin + com
    G1.set_vel(N, G1.pos_from(O).dt(N))
    G2.set_vel(N, G2.pos_from(O).dt(N))
    I1 = me.inertia(B1, 0.02, 0.01, 0.02)
    I2 = me.inertia(B2, 0.001, 0.03, 0.03)
    b1 = me.RigidBody("b1", G1, B1, 2.0, (I1, G1))
    b2 = me.RigidBody("b2", G2, B2, 1.5, (I2, G2))
    b1.potential_energy = 2.0 * 9.81 * G1.pos_from(O).dot(N.z)
    b2.potential_energy = 1.5 * 9.81 * G2.pos_from(O).dot(N.z)
    Lag = me.Lagrangian(N, b1, b2)
    qdd = [sp.diff(qi, me.dynamicsymbols._t, 2) for qi in (q1, q2)]
    lm = me.LagrangesMethod(Lag, [q1, q2])
    eom = lm.form_lagranges_equations()
    Hm = eom.jacobian(qdd)
    gm = eom.subs({d: 0 for d in qdd}).subs({sp.diff(q1): 0, sp.diff(q2): 0})
    for _ in range(10):
        qv = RNG.uniform(-np.pi, np.pi, 2)
        s = {q1: qv[0], q2: qv[1]}
        assert np.abs(np.array(Hm.subs(s), dtype=float) - num.H(qv)).max() < 1e-10
        assert np.abs(np.array(gm.subs(s), dtype=float).ravel() - num.g(qv)).max() < 1e-10


@pytest.mark.parametrize("name", ["scara", "arm3", "pelican"])
def test_task_space_evaluators_agree_with_numpy_formulas_3(numeric, name):
    num = numeric[name]
    n = num.robot.n
    q = RNG.uniform(-np.pi, np.pi, size=(300, n))
    qd = RNG.uniform(-2, 2, size=(300, n))
    J = num.J(q)
    ok = np.abs(np.linalg.det(J)) > 1e-3  # nonsingular points only: (3) needs det J != 0
    q, qd, J = q[ok], qd[ok], J[ok]
    Ji = np.linalg.inv(J)
    JiT = np.swapaxes(Ji, -1, -2)
    H_x = JiT @ num.H(q) @ Ji
    C_x = (JiT @ num.C(q, qd) - H_x @ num.Jdot(q, qd)) @ Ji
    F_x = JiT @ num.F(q) @ Ji
    g_x = (JiT @ num.g(q)[..., None])[..., 0]
    scale = lambda a: 1 + np.abs(a).max()  # noqa: E731
    assert np.abs(num.H_x(q) - H_x).max() / scale(H_x) < 1e-9
    assert np.abs(num.C_x(q, qd) - C_x).max() / scale(C_x) < 1e-9
    assert np.abs(num.F_x(q) - F_x).max() / scale(F_x) < 1e-9
    assert np.abs(num.g_x(q) - g_x).max() / scale(g_x) < 1e-9
    assert np.allclose(num.detJ(q), np.linalg.det(J))


def test_task_model_quotients_are_the_numerators(scara):
    tm = TaskModel(JointModel(scara))
    assert (tm.H_x * tm.detJ**2 - tm.H_x_num).applyfunc(sp.simplify) == sp.zeros(2, 2)


def test_jdot_is_time_derivative_of_J(numeric):
    num = numeric["arm3"]
    q, qd, h = RNG.uniform(-1, 1, 3), RNG.uniform(-1, 1, 3), 1e-6
    fd = (num.J(q + h * qd) - num.J(q - h * qd)) / (2 * h)
    assert np.abs(fd - num.Jdot(q, qd)).max() < 1e-7
