"""Every step of fpc_verify/proofs runs; the engine's bookkeeping; findings re-derived numerically.

The findings about the paper are not taken from the paper or from the checker: the sign of the
C_x term in (33), the set (37) and V (27) at the equilibrium are re-derived here by simulating a
concrete closed loop in floats and differentiating V numerically along it.
"""

from __future__ import annotations

import types

import numpy as np
import pytest
from scipy.integrate import quad

from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED, STATUSES
from fpc_verify.model.saturation import make_saturation
from fpc_verify.paper.proof import Outcome, ProofReport, Step, check_all, proof_modules, run_steps


@pytest.fixture(scope="module")
def results():
    res, concl = run_steps()
    return {r.id: r for r in res}, concl


def test_every_step_runs_and_has_a_verdict(results):
    steps, _ = results
    assert len(steps) > 60
    for r in steps.values():
        assert r.status in STATUSES
        assert r.method != "error", (r.id, r.evidence)
        assert r.claim and not r.claim.startswith("<claim not printable"), r.id
        assert r.kind in (
            "identity",
            "inequality",
            "definiteness",
            "implication",
            "definition",
            "lemma",
        )


def test_refuted_steps_show_evidence_and_corrections_are_proved(results):
    steps, concl = results
    for r in steps.values():
        if r.status == REFUTED:
            assert len(r.evidence) > 20
        if r.corrects:
            assert r.corrects in steps and not r.printed
            assert steps[r.corrects].status == REFUTED, (r.id, r.corrects)
    report = ProofReport(list(steps.values()), concl)
    required = report.required_steps()
    # issue 10.1: theorem applications are "cited" now, standing on proved or cited steps
    assert all(steps[s].status in (PROVED, CITED) for s in required if s in steps)
    assert report.exit_code() == 0


def test_corrected_steps_map(results):
    steps, concl = results
    corr = ProofReport(list(steps.values()), concl).corrected_steps()
    assert all(
        steps[k].status == REFUTED and steps[v].status in (PROVED, CITED) for k, v in corr.items()
    )


def test_modules_declare_conclusions():
    for mod in proof_modules():
        ids = {s.id for s in mod.steps()}
        assert set(mod.CONCLUSION) <= ids | set().union(
            *({s.id for s in m.steps()} for m in proof_modules())
        )


def _fake(steps, conclusion):
    return types.SimpleNamespace(__name__="fake.mod", steps=lambda: steps, CONCLUSION=conclusion)


def _step(i, status, uses=(), corrects=None):
    return Step(
        i,
        "(0)",
        "identity",
        i,
        lambda: 0,
        lambda: Outcome(status, "x"),
        uses=uses,
        corrects=corrects,
        printed=corrects is None,
    )


def test_exit_status_follows_the_steps_used_by_the_conclusion():
    bad = _fake([_step("a", REFUTED), _step("b", PROVED, uses=("a",))], ("b",))
    assert check_all(modules=[bad]).exit_code() == 1
    fixed = _fake(
        [_step("a", REFUTED), _step("a2", PROVED, corrects="a"), _step("b", PROVED, uses=("a",))],
        ("b",),
    )
    rep = check_all(modules=[fixed])
    assert rep.exit_code() == 0 and rep.required_steps() == ["b", "a2"]
    unused = _fake([_step("a", REFUTED), _step("b", PROVED)], ("b",))
    assert check_all(modules=[unused]).exit_code() == 0
    open_ = _fake([_step("a", NOT_REFUTED), _step("b", PROVED, uses=("a",))], ("b",))
    assert check_all(modules=[open_]).exit_code() == 1


def test_report_json_has_exactly_the_documented_keys(results):
    steps, concl = results
    d = ProofReport(list(steps.values()), concl).to_dict()
    # issue 10.1 adds keys (the JSON may gain keys): per-conclusion tallies, per-step seconds
    assert set(d) == {
        "steps",
        "assumption_checks",
        "robot_checks",
        "conclusions",
        "tally",
        "seconds",
    }
    for s in d["steps"]:
        keys = {"id", "equation", "kind", "claim", "status", "evidence", "assumptions", "corrects"}
        keys |= {"method", "uses", "seconds"} | ({"cites"} if s["status"] == "cited" else set())
        assert set(s) == keys


# -- independent numerical re-derivation on a concrete closed loop --------------------------------

D = [np.array([[0.3, -0.2], [-0.2, 0.1]]), np.array([[-0.1, 0.25], [0.25, 0.2]])]
KF, KP, KD = np.array([2.0, 1.5]), np.array([3.0, 2.0]), np.array([4.0, 5.0])
KE, A, B = np.array([2.0, 3.0]), np.array([6.0, 7.0]), np.array([2.0, 1.0])
C0, FR, EPS, KAPPA = np.array([0.4, -0.3]), 0.8, 0.3, 5.0
SF = [make_saturation("sigma_s", 1.0, 0.9)] * 2
SP = SF
SD = [make_saturation("sigma_h", 1.0, None)] * 2


def H(x):
    return np.eye(2) + x[0] * D[0] + x[1] * D[1]


def Cchr(v):
    return np.array(
        [
            [
                sum(0.5 * (D[k][i, j] + D[j][i, k] - D[i][j, k]) * v[k] for k in range(2))
                for j in range(2)
            ]
            for i in range(2)
        ]
    )


def sat(fs, y):
    return np.array([float(f(t)) for f, t in zip(fs, y, strict=True)])


def dsat(fs, y):
    return np.array([float(f.dplus(t)) for f, t in zip(fs, y, strict=True)])


def parts(z):
    xb, xd, th = z[:2], z[2:4], z[4:]
    fb = KE * xb + C0  # (4) with x_d = 0: fbar = K_e xbar + c_0
    return xb, xd, th, fb, sat(SF, KF * fb), sat(SP, KP * xb), sat(SD, KD * th)


def rhs(z):
    xb, xd, th, fb, sF, sP, sD = parts(z)
    acc = np.linalg.solve(H(xb), -sF - sP - sD - Cchr(xd) @ xd - FR * xd)  # (14)
    return np.concatenate([xd, acc, -A * th + B * xd])  # (12), (14), (13)


def V(z):
    xb, xd, th, fb, sF, sP, _ = parts(z)
    IF = sum(quad(lambda r, j=j: float(SF[j](KF[j] * r)), 0, fb[j])[0] / KE[j] for j in range(2))
    IP = sum(quad(lambda r, j=j: float(SP[j](KP[j] * r)), 0, xb[j])[0] for j in range(2))
    Hx = H(xb)
    return (
        0.5 * xd @ Hx @ xd
        + IF
        + EPS * xd @ Hx @ sF
        + KAPPA / 2 * th @ (th / B)
        + IP
        + EPS * xd @ Hx @ sP
    )


def rk4(z, h):
    k1 = rhs(z)
    k2 = rhs(z + h / 2 * k1)
    k3 = rhs(z + h / 2 * k2)
    k4 = rhs(z + h * k3)
    return z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def vdot_33(z, sign):
    xb, xd, th, fb, sF, sP, sD = parts(z)
    Hx, Cx, s = H(xb), Cchr(xd), sF + sP
    dF, dP = dsat(SF, KF * fb), dsat(SP, KP * xb)
    return (
        xd @ (KAPPA * th - sD)
        - FR * xd @ xd
        - EPS * sF @ sF
        - 2 * EPS * sF @ sP
        - EPS * sD @ s
        + sign * EPS * xd @ Cx @ s
        - EPS * FR * xd @ s
        + EPS * xd @ Hx @ (dF * KF * KE * xd)
        - KAPPA * th @ (A / B * th)
        - EPS * sP @ sP
        + EPS * xd @ Hx @ (dP * KP * xd)
    )


@pytest.mark.parametrize(
    "z",
    [
        np.array([0.05, -0.04, 0.3, -0.2, 0.1, 0.05]),
        np.array([-0.02, 0.03, -0.25, 0.4, -0.08, 0.12]),
    ],
)
def test_sign_of_the_Cx_term_in_33_by_finite_differences(z):
    h = 1e-4
    fd = (V(rk4(z, h)) - V(rk4(z, -h))) / (2 * h)
    good, printed = vdot_33(z, +1), vdot_33(z, -1)
    assert abs(fd - good) < 1e-5
    assert abs(fd - printed) > 1e-3  # the printed sign is off by 2 eps xdot^T C_x s


def test_37_dV_dt_is_negative_at_rest_away_from_the_equilibrium():
    z = np.array([0.1, 0.2, 0.0, 0.0, 0.0, 0.0])  # theta = xdot = 0, s_F + s_P != 0
    _, _, _, _, sF, sP, _ = parts(z)
    h = 1e-4
    fd = (V(rk4(z, h)) - V(rk4(z, -h))) / (2 * h)
    assert abs(fd + EPS * np.sum((sF + sP) ** 2)) < 1e-6 and fd < -1e-3


def test_27_V_is_not_zero_at_the_equilibrium():
    from scipy.optimize import brentq

    xs = np.array(
        [
            brentq(
                lambda u, j=j: float(SF[j](KF[j] * (KE[j] * u + C0[j])) + SP[j](KP[j] * u)), -5, 5
            )
            for j in range(2)
        ]
    )
    z = np.concatenate([xs, np.zeros(4)])
    assert np.allclose(rhs(z), 0, atol=1e-9)  # it is the equilibrium
    assert V(z) > 1e-3  # but V, centred at fbar = xbar = 0, does not vanish there


def test_34_counterexample_model_rechecked_in_floats():
    from fpc_verify.paper.proofs.proposition1_vdot import counterexample_34_model

    ce = counterexample_34_model()
    Dm = [np.array(M.tolist(), dtype=float) for M in ce["D"]]
    n = np.array([float(v) for v in ce["n"]])
    R = np.array([[0.0, 1.0], [-1.0, 0.0]])

    def Cp(v):
        G = np.array(
            [
                [
                    [0.5 * (Dm[k][i, j] + Dm[j][i, k] - Dm[i][j, k]) for k in range(2)]
                    for j in range(2)
                ]
                for i in range(2)
            ]
        )
        return G @ v + (n @ v) * R

    T = np.linspace(0, 2 * np.pi, 20001)
    vs = np.stack([np.cos(T), np.sin(T)], 1)
    kc_sampled = max(np.linalg.norm(Cp(v) @ v) for v in vs)
    assert kc_sampled <= float(ce["k_c"])  # the rigorous bound is above every sample
    v = np.array([float(e) for e in ce["v"]])
    assert np.allclose(Cp(v) + Cp(v).T, Dm[0] * v[0] + Dm[1] * v[1])  # Property 7 for the model
    # the quantity (34) must bound: |v^T C(v) s| with ||s|| = B_FP, s along C(v)^T v
    assert np.linalg.norm(Cp(v).T @ v) > 1.2 * float(ce["k_c"])
