"""Proposition 1' (spring, no (25)): its steps are decided by computation, and they notice changes.

Each mutation below replaces one ingredient of the repaired argument with something plausible but
wrong (the paper's own filter storage, a wrong sign, a non-Christoffel C) and checks that the
exact identity that used to be proved is now refuted with a witness.
"""

from __future__ import annotations

import pytest
import sympy as sp

from fpc_verify.kernel.status import PROVED, REFUTED
from fpc_verify.model.robot import load_robot
from fpc_verify.model.symbolic import JointModel
from fpc_verify.paper.joint_lyapunov import joint_vdot_identity, wall_vdot_identity
from fpc_verify.paper.proof import run_step
from fpc_verify.paper.proofs import proposition1_prime as p1p
from fpc_verify.paper.proofs import proposition1_wall as p1w
from fpc_verify.paper.proofs._checks import identity
from tests.conftest import ROBOTS


def _steps():
    return {s.id: s for s in p1p.steps()}


@pytest.mark.parametrize("sid", ["P1p.W", "P1p.eq", "P1p.33", "P1p.neg", "P1p.37"])
def test_machine_checked_steps_are_proved(sid):
    r = run_step(_steps()[sid])
    assert r.status == PROVED, r.evidence


def test_the_papers_filter_storage_breaks_the_identity(monkeypatch):
    """With (kappa/2) theta^T B^-1 theta in place of W, dV/dt keeps xdot^T(kappa theta - s_D)."""

    def paper_storage(c):
        return c.kappa / 2 * c.sc(c.th.T * c.Binv * c.th)

    monkeypatch.setattr(p1p, "W", paper_storage)
    out = identity(p1p.fVdot)
    assert out.status == REFUTED, out.evidence


def test_a_wrong_sign_in_the_claimed_rate_is_refuted(monkeypatch):
    monkeypatch.setattr(
        p1p,
        "decrease",
        lambda c: -c.sc(c.xd.T * c.Fx * c.xd) + c.sc(c.sD.T * c.Binv * c.A * c.th),
    )
    assert identity(p1p.fVdot).status == REFUTED


def test_the_decrease_bound_fails_without_property_6(monkeypatch):
    """Claiming dV'/dt <= -2 f_m ||xdot||^2 is not implied: the certificate no longer matches."""
    monkeypatch.setattr(
        p1p, "fneg", lambda c: (p1p.decrease(c), "<=", -2 * c.f_m * c.norm(c.xd) ** 2)
    )
    r = run_step(_steps()["P1p.neg"])
    assert r.status != PROVED


@pytest.mark.parametrize("name", ["scara.toml", "pelican.toml", "anthropomorphic3.toml"])
def test_joint_space_identity_holds_for_each_bundled_robot(name):
    status, evidence = joint_vdot_identity(load_robot(ROBOTS / name))
    assert status == PROVED, evidence


def test_joint_space_identity_sees_the_energy_of_C_and_nothing_else():
    """Only qdot^T (Hdot/2 - C) qdot matters: C^T passes, 2 C is refuted with a witness."""
    robot = load_robot(ROBOTS / "pelican.toml")
    C = JointModel(robot).C
    assert joint_vdot_identity(robot, C=C.T)[0] == PROVED
    status, evidence = joint_vdot_identity(robot, C=2 * C)
    assert status == REFUTED, evidence


def test_display_claims_print():
    for s in p1p.steps():
        assert isinstance(s.claim(), sp.Basic)


# -- Proposition 1'': the wall-frame statement --------------------------------------------------


@pytest.mark.parametrize("sid", ["P1w.cont", "P1w.mono", "P1w.Vc", "P1w.neg"])
def test_wall_steps_are_proved(sid):
    r = run_step({s.id: s for s in p1w.steps()}[sid])
    assert r.status == PROVED, r.evidence


@pytest.mark.parametrize("controller, filt", [(False, True), (True, False)])
def test_wall_identity_needs_controller_and_filter_in_the_wall_frame(controller, filt):
    out = identity(lambda c: p1w.wall_rate(c, controller, filt), ms=(2,))
    assert out.status == REFUTED, out.evidence


def test_wall_slopes_refute_a_wrong_claimed_slope(monkeypatch):
    axis = p1w.axis()
    wrong = axis.outside(False)
    monkeypatch.setattr(p1w._Axis, "outside", lambda self, psi_identity: wrong + self.r)
    assert run_step({s.id: s for s in p1w.steps()}["P1w.mono"]).status == REFUTED


@pytest.mark.parametrize("name", ["scara.toml", "anthropomorphic3.toml"])
def test_wall_joint_identity_per_robot(name):
    status, evidence = wall_vdot_identity(load_robot(ROBOTS / name))
    assert status == PROVED, evidence
