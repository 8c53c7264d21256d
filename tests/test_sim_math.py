"""The kernel's SIMD-friendly sin/cos and tanh against mpmath (the bounds of docs/simulation.md).

Evidence for the documented bounds, not their proof (the proof is the error analysis in the
docs); the certificate never uses these functions.
"""

from __future__ import annotations

from pathlib import Path

import mpmath
import numpy as np
import pytest

from fpc_verify.model.robot import load_robot
from fpc_verify.sim import codegen

ROBOTS = Path(__file__).parent.parent / "robots"
ULP1 = 2.0**-52


@pytest.fixture(scope="module")
def mod():
    return codegen.load_kernel(load_robot(ROBOTS / "scara.toml"))


def test_sincos_is_within_one_ulp_of_one(mod):
    rng = np.random.default_rng(7)
    xs = np.concatenate([rng.uniform(-20, 20, 3000), np.arange(-12, 13) * np.pi / 4, [0.0]])
    with mpmath.workdps(40):
        for x in xs:
            s, c = mod.sincos(float(x))
            assert abs(s - float(mpmath.sin(x))) <= ULP1, x
            assert abs(c - float(mpmath.cos(x))) <= ULP1, x


def test_vtanh_is_within_the_documented_six_ulp(mod):
    rng = np.random.default_rng(8)
    xs = np.concatenate(
        [rng.uniform(-1e-3, 1e-3, 500), rng.uniform(-3, 3, 2000), rng.uniform(-25, 25, 500)]
    )
    with mpmath.workdps(40):
        for x in xs:
            want = float(mpmath.tanh(x))
            got = mod.vtanh(float(x))
            assert abs(got - want) <= 6 * 2.0**-53 * abs(want), x
    assert mod.vtanh(30.0) == 1.0 and mod.vtanh(-30.0) == -1.0 and mod.vtanh(0.0) == 0.0
