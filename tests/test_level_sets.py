"""The storage U per axis and the level l*(Q): closed forms against their derivatives, bounds
against dense sampling, and the regional claim V(0) < l*(Q) on the bundled scenarios."""

from __future__ import annotations

import numpy as np
import pytest
from flint import arb
from hypothesis import given, settings
from hypothesis import strategies as st

from fpc_verify.kernel.arb import ball, hi_float
from fpc_verify.model.scenario import load_scenario
from fpc_verify.paper.level_sets import (
    Axis,
    Sat,
    level_lower_bound,
    saturation,
    spring_axes,
    u_minus_ustar,
    world_maps,
)
from fpc_verify.paper.level_sets_wall import FreeAxis, WallAxis, wall_axes, wall_frame, wall_maps
from tests.conftest import ROBOTS

SATS = [saturation("sigma_s", 0.9, 1.0), saturation("sigma_h", None, 0.5), Sat("identity")]


@settings(max_examples=60, deadline=None)
@given(
    kind=st.integers(0, 2),
    y=st.floats(-5, 5, allow_nan=False),
)
def test_primitive_derivative_is_the_saturation(kind, y):
    s, h = SATS[kind], 1e-6
    slope = (s.primitive(arb(y + h)) - s.primitive(arb(y - h))) / (2 * h)
    assert abs(float(slope.mid()) - float(s.value(arb(y)).mid())) < 1e-5


@settings(max_examples=40, deadline=None)
@given(
    env=st.sampled_from(["spring", "wall", "free"]),
    r=st.floats(-0.2, 0.2, allow_nan=False),
    psi=st.integers(0, 1),
)
def test_phi_derivative_is_St(env, r, psi):
    ax = {"spring": Axis, "wall": WallAxis, "free": FreeAxis}[env](
        env,
        ball(3000),
        ball(0.01),
        ball(4),
        ball(-6),
        ball(8),
        ball(0.05),
        saturation("sigma_s", 2.25, 2.5),
        saturation("sigma_s", 2.25, 2.5),
        saturation("sigma_s", 9, 10) if psi else Sat("identity"),
    )
    h = 1e-7
    if env == "wall" and abs(r - 0.01) < 2 * h:
        return  # St is continuous there but the difference quotient straddles the kink
    slope = (ax.phi(arb(r + h)) - ax.phi(arb(r - h))) / (2 * h)
    assert abs(float(slope.mid()) - float(ax.st(arb(r)).mid())) < 1e-3 * (
        1 + abs(float(slope.mid()))
    )


def _boundary_min(axes, zp, zs, W, k=150):
    vals = []
    for i in range(2):
        for v in W[i]:
            for s in np.linspace(W[1 - i][0], W[1 - i][1], k):
                q = [0.0, 0.0]
                q[i], q[1 - i] = v, s
                vals.append(float(u_minus_ustar(axes, zp, zs, q).mid()))
    return min(vals)


@pytest.fixture(scope="module")
def spring():
    sc = load_scenario(ROBOTS / "scara_spring.toml")
    axes = spring_axes(sc)
    zb, zp = world_maps(sc.robot)
    zs = [ax.root(float(v) - 1, float(v) + 1) for ax, v in zip(axes, sc.targets.x_d, strict=True)]
    return sc, axes, zb, zp, zs


def test_level_bounds_bracket_the_sampled_boundary_minimum(spring):
    sc, axes, zb, zp, zs = spring
    lv = level_lower_bound(axes, zb, zp, zs, sc.workspace)
    sampled = _boundary_min(axes, zp, zs, sc.workspace)
    assert lv["lower"] <= sampled + 1e-12
    assert lv["lower"] <= lv["upper"]
    assert (lv["upper"] - lv["lower"]) <= 2e-3 * lv["upper"]


def test_a_larger_box_has_a_larger_level(spring):
    sc, axes, zb, zp, zs = spring
    small = level_lower_bound(axes, zb, zp, zs, sc.workspace)
    grown = [(a - 0.002, b + 0.002) for a, b in sc.workspace]
    big = level_lower_bound(axes, zb, zp, zs, grown)
    assert big["lower"] > small["upper"]


def test_spring_scenario_starts_below_its_level(spring):
    sc, axes, zb, zp, zs = spring
    lv = level_lower_bound(axes, zb, zp, zs, sc.workspace)
    assert hi_float(u_minus_ustar(axes, zp, zs, sc.q0)) < lv["lower"]


def test_table4_in_the_wall_frame_starts_above_its_level():
    """The paper's experiment: from q(0) the storage exceeds l*(W) by an order of magnitude, so
    the regional argument cannot conclude on this workspace (both numbers are computed)."""
    sc = load_scenario(ROBOTS / "scara_experiment.toml")
    axes = wall_axes(sc)
    zb, zp = wall_maps(sc.robot, sc.environment.normal)
    zs = [ax.root(-5, 5) for ax in axes]
    lv = level_lower_bound(axes, zb, zp, zs, sc.workspace)
    v0 = hi_float(u_minus_ustar(axes, zp, zs, sc.q0))
    assert lv["lower"] <= _boundary_min(axes, zp, zs, sc.workspace) + 1e-12
    assert v0 > 5 * lv["upper"]


def test_the_critical_point_search_finds_an_equilibrium_it_was_not_told_about():
    """With q* withheld, the search reports the true equilibrium as a second critical point,
    with storage ~0: the machinery that prints obstructions sees real equilibria."""
    import dataclasses

    from fpc_verify.paper.equilibrium import _FloatKinematics
    from fpc_verify.search.obstructions import critical_points

    sc = load_scenario(ROBOTS / "scara_experiment.toml")
    axes = wall_axes(sc)
    _, zp = wall_maps(sc.robot, sc.environment.normal)
    zs = [ax.root(-5, 5) for ax in axes]
    R = [[float(v.mid()) for v in row] for row in wall_frame(sc.environment.normal)]
    W = tuple((np.deg2rad(a), np.deg2rad(b)) for a, b in ((50, 90), (-70, -40)))
    sc = dataclasses.replace(sc, workspace=W)
    far = np.deg2rad([0.0, 0.0])
    obs = critical_points(axes, R, _FloatKinematics(sc.robot), zp, zs, W, far, starts=3)
    assert len(obs) == 1 and obs[0].kind == "another preimage of z*"
    assert obs[0].storage[0] <= 0 <= obs[0].storage[1] + 1e-12
    x = np.asarray(_FloatKinematics(sc.robot).x(np.array(obs[0].q)))
    z = np.asarray(R) @ x
    assert abs(z[0] - float(zs[0].mid())) < 1e-9 and abs(z[1] - float(zs[1].mid())) < 1e-9
