"""The certificate's V along a simulated run (issue 11, point 6): the float view of
:mod:`fpc_verify.sim.lyapunov` against :mod:`fpc_verify.paper.level_sets`' balls, V(t) below the
level l*, and its increases explained by the sampled loop's discretisation."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from flint import arb, ctx

from fpc_verify.cli import main
from fpc_verify.model.scenario import load_scenario
from fpc_verify.paper import level_sets as ls
from fpc_verify.paper import level_sets_wall as lw
from fpc_verify.report.plots import lyapunov_figure
from fpc_verify.sim import lyapunov as ly
from fpc_verify.sim.simulate import simulate

ROBOTS = Path(__file__).parent.parent / "robots"
DATA = Path(__file__).parent / "data"
CLEAN = ["sensors.encoder_counts_per_rev=1e12", "sensors.force_noise_N=0"]


def _close(a: float, b: float, tol: float = 1e-9) -> bool:
    return abs(a - b) <= tol * max(1.0, abs(b))


def _filter_storage(sD, kD, b, theta):
    """W(theta) = sum_j int_0^theta_j sigma_Dj(k_Dj r) dr / b_j (Proposition 1'), in arb."""
    total = arb(0)
    for s, k, bj, t in zip(sD, kD, b, theta, strict=True):
        total = total + s.primitive(k * t) / (k * bj)
    return total


@pytest.fixture(scope="module")
def wall():
    return load_scenario(ROBOTS / "scara_wall.toml", [])


@pytest.fixture(scope="module")
def spring():
    return load_scenario(ROBOTS / "scara_spring.toml", [])


@pytest.mark.parametrize("name", ["wall", "spring"])
def test_float_storage_matches_level_sets_balls_at_random_points(name, request):
    sc = request.getfixturevalue(name)
    rng = np.random.default_rng(7)
    fl = ly.axes(sc)
    with ctx.workprec(128):
        ba = lw.wall_axes(sc) if name == "wall" else ls.spring_axes(sc)
        zs_ball = [a.root(-50.0, 50.0) for a in ba]
        zs = [a.root() for a in fl]
        for z, zb in zip(zs, zs_ball, strict=True):
            assert zb.lower() <= z + 1e-12 and z - 1e-12 <= zb.upper()
        for fa, bb, z in zip(fl, ba, zs, strict=True):
            for r in z + rng.uniform(-0.3, 0.3, 40):
                assert _close(float(fa.st(r)), float(bb.st(arb(r)).mid())), r
                ref = bb.phi(arb(r)) - bb.phi(arb(z))
                assert _close(float(fa.phi(r) - fa.phi(z)), float(ref.mid())), r
        # U(z(q)) - U* at random q in W against level_sets' upper enclosure
        z_box, z_pt = (
            lw.wall_maps(sc.robot, sc.environment.normal)
            if name == "wall"
            else ls.world_maps(sc.robot)
        )
        from fpc_verify.sim.reference import numeric_model

        num = numeric_model(sc)
        R = ly.frame_map(sc)
        lo, hi = np.array(sc.workspace).T
        for q in lo + (hi - lo) * rng.random((10, sc.robot.n)):
            u_ball = ls.u_minus_ustar(ba, z_pt, zs_ball, list(q))
            u = float(ly.storage(fl, R @ num.x(q), zs))
            assert _close(u, float(u_ball.mid()), 1e-8), q
        # W(theta) against its closed form in ball arithmetic
        g = sc.gains
        L_D = g.L_D or (None,) * sc.m
        sD = [ls.saturation(g.saturation["D"], L_D[j], g.M_D[j]) for j in range(sc.m)]
        kD = [ls.ball(v) for v in g.K_D]
        b = [ls.ball(v) for v in g.B]
        for th in rng.normal(0, 0.3, (20, sc.m)):
            ref = _filter_storage(sD, kD, b, [arb(v) for v in th])
            assert _close(float(ly.filter_storage(sc, th[None])[0]), float(ref.mid())), th


def test_no_v_for_world_frame_gains_on_a_plane():
    sc = load_scenario(ROBOTS / "scara_experiment.toml", [])
    assert ly.statement(sc) is None
    res = simulate(sc)
    assert ly.trace(sc, res.trajectory) is None


def test_v_stays_below_the_level_and_its_increases_are_the_sampling(wall):
    sc = load_scenario(ROBOTS / "scara_wall.toml", CLEAN)
    tr = ly.trace(sc, simulate(sc).trajectory)
    assert tr.statement_id == "1''"
    # l* from level_sets (rigorous lower end), V(0) below it: the end-to-end premise
    assert tr.level_lower is not None and tr.V[0] < tr.level_lower
    assert tr.V.max() < tr.level_lower  # the whole run stays in the sublevel set
    assert tr.V[-1] < 1e-6 * tr.V[0]  # and V decays to 0 at the equilibrium
    # The sampled loop (T_s = 2 ms zero-order hold against a 3000 N/m wall) raises V between
    # some samples in contact. The bounds are empirical with a margin of 2 and 11 over what this
    # run shows (5.1e-4 V(0) per sample, 9e-7 V(0) above V(0)); they catch a wrong V (a
    # sign or a missing term gives increases of order V(0)), and the next check shows the cause.
    assert 0 < tr.max_increase < 1e-3 * tr.V[0]
    assert tr.max_rise < 1e-5 * tr.V[0]
    # ... and it is the sampling: with T_s / 4 the increases shrink by far more than 4^2
    fine = load_scenario(
        ROBOTS / "scara_wall.toml",
        [*CLEAN, "simulation.sample_time=0.0005", "simulation.duration=4"],
    )
    tf = ly.trace(fine, simulate(fine).trajectory, level=False)
    assert tf.max_increase < tr.max_increase / 16
    # with the bundled sensing (quantisation, force noise) V still stays below l*
    noisy = ly.trace(wall, simulate(wall).trajectory)
    assert noisy.V.max() < noisy.level_lower and noisy.max_rise < 1e-2 * noisy.V[0]


def test_the_plot_spec_carries_v_and_the_level(wall):
    tr = ly.trace(wall, simulate(wall).trajectory)
    fig = lyapunov_figure(tr)
    assert fig["id"] == "fig-lyapunov" and fig["hlines"][0]["y"] == tr.level_lower
    assert fig["y"]["max"] >= tr.level_lower
    assert "continuous-time" in fig["caption"]


def test_simulate_cli_reports_v_the_level_and_the_discretisation(capsys, tmp_path):
    png = tmp_path / "v.png"
    argv = [
        "simulate", str(ROBOTS / "scara_wall.toml"), "--force", "--no-certify", "--json",
        "--set", "simulation.duration=3", "--plot", str(png),
    ]  # fmt: skip
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    ly_ = d["lyapunov"]
    assert d["frame"] == "wall" and ly_["statement_id"] == "1''"
    assert ly_["below_level"] is True and ly_["V_max"] < ly_["level_lower"]
    assert ly_["max_increase_between_samples"] >= 0 and ly_["max_rise_above_V0"] >= 0
    for word in ("continuous-time", "T_s = 2 ms", "RK4 substeps", "encoder", "force noise"):
        assert word in ly_["note"], word
    assert png.stat().st_size > 0
    # text mode says it too; a world-frame plane says why there is no V
    assert main([*argv[:4], "--set", "simulation.duration=0.5"]) == 0
    out = capsys.readouterr().out
    assert "V of Proposition 1''" in out and "continuous-time loop" in out
    plane = ["simulate", str(DATA / "sim_scara_plane.toml"), "--force", "--no-certify"]
    main([*plane, "--set", "simulation.duration=0.1"])
    assert "not covered by Propositions 1'/1''" in capsys.readouterr().out
