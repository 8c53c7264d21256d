"""A real arm: the UR5 of example-robot-data (robots/ur5.urdf), joints 1-3 with the wrist locked.

Its URDF has rpy origins (1.57079632679, -3.14159265359), locked joints (constant angles 0.3 and
-0.5 rad) and a massless ee_link; the chain model keeps every such angle exact (a parameter
``angle_c<k>`` with the rational value written), in Fourier form. ``certify-gains`` on
robots/ur5_3_spring.toml computes a verdict in about 40 s of CPU (2-core machine): the gains as
written are certified, and a larger force bound M_E is refuted by (41) with the same constants.
Pinocchio's view of the same robot is in tests/oracle/ (every bundled URDF robot).
"""

from __future__ import annotations

from pathlib import Path

import pytest
import sympy as sp

from fpc_verify.model.robot import load_robot
from fpc_verify.model.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "robots"


def _packaged_ur5() -> Path:
    from importlib import metadata

    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        pytest.skip("example-robot-data not installed: pip install '.[oracle]'")
    for f in dist.files or []:
        if str(f).endswith("ur_description/urdf/ur5_robot.urdf"):
            return Path(dist.locate_file(f))
    pytest.skip("example-robot-data has no ur_description/urdf/ur5_robot.urdf")


def test_ur5_copy_is_stripped_and_keeps_the_notice():
    text = (ROBOTS / "ur5.urdf").read_text()
    assert "<mesh" not in text and "package://" not in text
    assert "BSD 2-Clause" in text and "LAAS-CNRS" in text


def test_ur5_copy_gives_the_packaged_model_exactly(tmp_path):
    """robots/ur5.urdf (meshes stripped) and the package's file: the same model, exactly."""
    src = (ROBOTS / "ur5_3.toml").read_text()
    path = tmp_path / "ur5_3.toml"
    path.write_text(src.replace('file = "ur5.urdf"', f'file = "{_packaged_ur5()}"'))
    a, b = load_robot(ROBOTS / "ur5_3.toml"), load_robot(path)
    assert a.parameters == b.parameters  # the constant angles, exact rationals as written
    assert {p.value for p in a.parameters} == {
        sp.Rational("1.57079632679"),
        sp.Rational(3, 10),
        sp.Rational(1, 2),
    }
    for key in ("x", "H", "g", "F"):
        assert (getattr(a, key) - getattr(b, key)).applyfunc(sp.expand) == sp.zeros(
            *getattr(a, key).shape
        ), key
    assert a.T == b.T == (150, 150, 150)  # <limit effort>


@pytest.fixture(scope="module")
def ur5_constants():
    from fpc_verify.search import workspace_constants

    sc = load_scenario(ROBOTS / "ur5_3_spring.toml")
    return workspace_constants(sc.robot, sc.workspace, samples=4000, sound=True)


def _certify(overrides, bounds):
    from fpc_verify.certify import certify
    from fpc_verify.paper.env_range import WorkspaceImage, force_law

    sc = load_scenario(ROBOTS / "ur5_3_spring.toml", overrides)
    image = WorkspaceImage(sc.robot, sc.workspace)
    fr = image.force_range(force_law(sc.environment))
    return certify(sc, bounds, image=image, force_range=fr, sound=True)


def test_ur5_scenario_is_certified(ur5_constants):
    """Sound constants of the real arm, then the verdict: certified, every condition proved."""
    from fpc_verify.certify import CERTIFIED

    cert = _certify([], ur5_constants)
    assert cert.verdict == CERTIFIED, cert.reasons
    assert all(c.status == "proved" for c in cert.conditions), [
        (c.id, c.status) for c in cert.conditions if c.status != "proved"
    ]
    for name in ("mu_m", "mu_M", "detJ_min"):
        assert ur5_constants[name].status == "proved"


def test_ur5_large_force_bound_is_refuted(ur5_constants):
    """M_E = 200 N per axis: (41) needs sqrt(sum (M_F + M_P + M_D + M_E)^2) < u_M, which fails."""
    from fpc_verify.certify import NOT_CERTIFIED

    cert = _certify(["gains.M_E=[200, 200, 200]", "gains.L_E=[190, 190, 190]"], ur5_constants)
    assert cert.verdict == NOT_CERTIFIED
    assert cert.condition("(41)").status == "refuted"
