"""Workspace constants of fpc_verify.search against independent computations.

The SCARA's J, H and F are typed in here from the paper's (50)-(52) and Table 3, C_x is built
from finite differences of H and J (not from fpc_verify.model.symbolic), and the eigenvalue / norm
definitions are evaluated with numpy. The sound bounds must never be on the wrong side of any
of these values.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from flint import arb

from fpc_verify.errors import InputError
from fpc_verify.kernel.arbmodel import ArbModel
from fpc_verify.kernel.pointwise import other_side
from fpc_verify.kernel.witness import recheck_bound
from fpc_verify.model.robot import load_robot
from fpc_verify.model.symbolic import NumericModel
from fpc_verify.search import Bound, workspace_constants
from fpc_verify.search.sampling import values

ROOT = Path(__file__).resolve().parents[1]
SCARA = ROOT / "robots" / "scara.toml"
ARM3 = ROOT / "robots" / "anthropomorphic3.toml"
L1, L2 = 0.35, 0.45
RHO = (0.536032, 0.295742, 0.009131, 0.336187)
FV = (0.016366, 0.019832)
DEG = np.pi / 180


def J_(q):
    q1, q2 = q
    return np.array([[L1 * np.cos(q1), -L2 * np.sin(q2)], [-L1 * np.sin(q1), L2 * np.cos(q2)]])


def H_(q):
    s, c = np.sin(q[0] + q[1]), np.cos(q[0] + q[1])
    h12 = -RHO[1] * s - RHO[2] * c
    return np.array([[RHO[0], h12], [h12, RHO[3]]])


def task(A, q):
    Ji = np.linalg.inv(J_(q))
    return Ji.T @ A @ Ji


def C_x_(q, v, h=1e-6):
    """C_x(q, v) from its definition after (3), with Christoffel C and Jdot by differences."""
    q = np.asarray(q, float)
    qd = np.linalg.solve(J_(q), v)
    dH = [(H_(q + h * e) - H_(q - h * e)) / (2 * h) for e in np.eye(2)]
    C = np.zeros((2, 2))
    for i in range(2):
        for j in range(2):
            C[i, j] = sum(0.5 * (dH[k][i, j] + dH[j][i, k] - dH[i][j, k]) * qd[k] for k in range(2))
    Jdot = (J_(q + h * qd) - J_(q - h * qd)) / (2 * h)
    Ji = np.linalg.inv(J_(q))
    return (Ji.T @ C - task(H_(q), q) @ Jdot) @ Ji


def independent(name, q, dirs=720):
    """The constant's function at q, computed without fpc_verify."""
    if name == "detJ_min":
        return abs(np.linalg.det(J_(q)))
    if name in ("mu_m", "mu_M", "f_m", "f_M"):
        A = H_(q) if name.startswith("mu") else np.diag(FV)
        ev = np.linalg.eigvalsh(task(A, q))
        return ev[0] if name.endswith("_m") else ev[-1]
    if name.startswith("B_g"):
        return 0.0
    if name.startswith("B_J"):
        return np.linalg.norm(J_(q)[:, int(name[3:]) - 1])
    ang = np.linspace(0, np.pi, dirs, endpoint=False)
    vals = []
    for a in ang:
        v = np.array([np.cos(a), np.sin(a)])
        C = C_x_(q, v)
        vals.append(np.linalg.norm(C @ v) if name == "k_c" else np.linalg.norm(C, 2))
    return max(vals)


@pytest.fixture(scope="module")
def scara():
    return load_robot(SCARA)


@pytest.fixture(scope="module")
def scara_box():
    return ((30 * DEG, 80 * DEG), (-75 * DEG, -40 * DEG))


NAMES2 = ["detJ_min", "mu_m", "mu_M", "f_m", "f_M", "k_c", "k_c34", "B_g1", "B_g2", "B_J1", "B_J2"]


def test_functions_match_independent_formulas(scara, scara_box):
    nm = NumericModel(scara)
    am = ArbModel(scara)
    rng = np.random.default_rng(3)
    for q in rng.uniform([b[0] for b in scara_box], [b[1] for b in scara_box], (6, 2)):
        for name in NAMES2:
            ours = values(nm, name, np.array([[*q, 0.0, 1.0]]))[0]
            if name in ("k_c", "k_c34"):
                # values() takes one direction; compare the max over directions.
                ang = np.linspace(0, np.pi, 720, endpoint=False)
                Z = np.array([[*q, np.cos(a), np.sin(a)] for a in ang])
                ours = values(nm, name, Z).max()
            ref = independent(name, q)
            assert ours == pytest.approx(ref, rel=1e-6, abs=1e-12), name
        # The ball evaluation at a point encloses the independent value too.
        for name in ("mu_m", "mu_M", "f_m", "f_M", "detJ_min", "B_J1"):
            val, _ = other_side(am, name, q)
            ref = independent(name, q)
            assert val == pytest.approx(ref, rel=1e-9), name


def test_property7_for_the_C_x_used_by_the_bounds(scara):
    """Hdot_x = C_x + C_x^T (Property 7) with the tensor T_k(q) of the ball model."""
    am = ArbModel(scara)
    q = np.array([0.9, -1.0])
    v = np.array([0.3, -0.8])
    T = am.C_x_tensor([arb(x) for x in q])
    C = sum(np.array([[float(e.mid()) for e in r] for r in T[k]]) * v[k] for k in range(2))
    h = 1e-6
    qd = np.linalg.solve(J_(q), v)
    Hdot = (task(H_(q + h * qd), q + h * qd) - task(H_(q - h * qd), q - h * qd)) / (2 * h)
    assert np.allclose(Hdot, C + C.T, atol=1e-6)
    assert np.allclose(C, C_x_(q, v), atol=1e-6)


def _subbox(rng, box, frac):
    out = []
    for lo, hi in box:
        w = (hi - lo) * frac
        a = rng.uniform(lo, hi - w)
        out.append((a, a + w))
    return tuple(out)


def _check_sides(B: dict[str, Bound], box, rng, count=400):
    Q = rng.uniform([b[0] for b in box], [b[1] for b in box], (count, len(box)))
    corners = np.array(np.meshgrid(*box, indexing="ij")).reshape(len(box), -1).T
    Q = np.vstack([Q, corners])
    for name, b in B.items():
        assert b.status == "proved", (name, b.method)
        vals = [independent(name, q, dirs=180) for q in (Q if "k_c" not in name else Q[:60])]
        if b.side == "lower":
            assert min(vals) >= b.lower, name
            assert b.lower <= b.sampled <= b.upper
        else:
            assert max(vals) <= b.upper, name
            assert b.lower <= b.sampled <= b.upper


def test_soundness_on_random_sub_boxes(scara, scara_box):
    rng = np.random.default_rng(11)
    for frac in (0.25, 0.6):
        box = _subbox(rng, scara_box, frac)
        B = workspace_constants(scara, box, samples=512, sos=(frac > 0.5))
        _check_sides(B, box, rng)


def test_scara_tightness_and_recheck(scara, scara_box):
    calls = []
    B = workspace_constants(scara, scara_box, samples=4096, progress=lambda f, m: calls.append(f))
    assert calls == sorted(calls) and calls[-1] == 1.0
    for name, b in B.items():
        assert b.status == "proved"
        if b.sampled > 0:
            assert abs(b.value / b.sampled - 1) <= 0.01, (name, b.value, b.sampled)
        d = json.loads(json.dumps(b.to_dict()))
        ok, msg = recheck_bound(scara, d, scara_box)
        assert ok, msg
    # Independent spot values at the reported worst configurations.
    for name in ("mu_m", "mu_M", "detJ_min", "k_c34"):
        assert independent(name, B[name].worst_q) == pytest.approx(B[name].sampled, rel=1e-5)
    assert B["k_c34"].sampled >= B["k_c"].sampled - 1e-9
    assert B["mu_m"].witness["kind"] == "sos"  # the SOS path is tighter on the SCARA


def test_singular_box_is_refused(scara):
    box = ((30 * DEG, 80 * DEG), (-20 * DEG, 30 * DEG))  # q1 + q2 reaches 90 deg
    with pytest.raises(InputError, match=r"singular.*q = \[.*\] deg"):
        workspace_constants(scara, box, samples=256)
    with pytest.raises(InputError, match=r"singular"):
        workspace_constants(scara, box, samples=256, sound=False)


def test_singular_box_3dof_names_the_joint_angles():
    arm = load_robot(ARM3)
    box = ((-0.2, 0.2), (1.5, 2.0), (-0.2, 0.3))  # q3 crosses 0: sin q3 = 0
    with pytest.raises(InputError) as exc:
        workspace_constants(arm, box, samples=256)
    msg = str(exc.value)
    assert "det J = 0" in msg and "deg" in msg
    q = [float(t) for t in msg.split("q = [")[1].split("]")[0].split(",")]
    assert abs(q[2]) < 1e-6  # located on the singular surface q3 = 0


CUBIC = """
[robot]
name = "toy with a double zero of det J"
form = "explicit"
[joints]
names = ["q1", "q2"]
[kinematics]
names = ["x", "y"]
x = ["q1", "q2^3/3"]
[dynamics]
H = [["1", "0"], ["1"]]
g = ["0", "0"]
friction = ["1", "1"]
torque_limits = { values = [1, 1], unit = "N*m" }
"""


def test_singularity_without_sign_change_is_refused(tmp_path):
    """det J = q2^2 >= 0 vanishes at q2 = 0 without changing sign: sampling alone misses it."""
    p = tmp_path / "cubic.toml"
    p.write_text(CUBIC)
    with pytest.raises(InputError, match=r"singular.*q = \[.*\] deg"):
        workspace_constants(load_robot(p), ((0.0, 1.0), (-0.5, 0.7)), samples=512)


@pytest.mark.parametrize(
    "box, what",
    [
        (((0.1, 0.2),), "ranges"),
        (((0.5, 0.4), (0.0, 0.1)), "lo < hi"),
        (((0.0, float("nan")), (0.0, 0.1)), "lo < hi"),
    ],
)
def test_bad_box_is_input_error(scara, box, what):
    with pytest.raises(InputError, match=what):
        workspace_constants(scara, box, samples=64)


def test_sampled_only_has_no_bounds(scara, scara_box):
    B = workspace_constants(scara, scara_box, samples=256, sound=False)
    for b in B.values():
        assert b.status == "not refuted" and b.lower is None and b.upper is None
        assert recheck_bound(scara, b.to_dict())[0]  # nothing claimed, nothing to check


def test_exact_velocity_path(scara):
    box = ((40 * DEG, 55 * DEG), (-60 * DEG, -50 * DEG))
    B = workspace_constants(scara, box, samples=1024, exact_velocity=True, sos=False)
    for name in ("k_c", "k_c34"):
        b = B[name]
        assert b.status == "proved" and b.witness["claim"] == name
        assert len(b.witness["faces"]) == 2
        assert b.sampled <= b.upper <= 1.01 * b.sampled
        assert recheck_bound(scara, b.to_dict(), box)[0]


def test_three_dof_small_box():
    arm = load_robot(ARM3)
    box = ((-10 * DEG, -5 * DEG), (100 * DEG, 105 * DEG), (-70 * DEG, -65 * DEG))
    B = workspace_constants(arm, box, samples=256)
    nm = NumericModel(arm)
    rng = np.random.default_rng(5)
    Q = rng.uniform([b[0] for b in box], [b[1] for b in box], (300, 3))
    for name, b in B.items():
        assert b.status == "proved", (name, b.method)
        if name in ("k_c", "k_c34"):
            V = rng.normal(size=(300, 3))
            vals = values(nm, name, np.hstack([Q, V]))
        else:
            vals = values(nm, name, Q)
        if b.side == "lower":
            assert vals.min() >= b.lower
        else:
            assert vals.max() <= b.upper
        assert recheck_bound(arm, b.to_dict(), box)[0]
