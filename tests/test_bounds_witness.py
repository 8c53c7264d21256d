"""Witnesses of fpc_verify.search: re-checks pass on genuine bounds and fail on tampered ones."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from flint import fmpq

from fpc_verify.kernel.trigpoly import ldl_psd, nf, trig_poly
from fpc_verify.kernel.witness import recheck_bound
from fpc_verify.model.robot import load_robot
from fpc_verify.search import workspace_constants
from fpc_verify.search.sdp import check_sos, propose

ROOT = Path(__file__).resolve().parents[1]
DEG = np.pi / 180
BOX = ((30 * DEG, 80 * DEG), (-75 * DEG, -40 * DEG))


@pytest.fixture(scope="module")
def scara():
    return load_robot(ROOT / "robots" / "scara.toml")


@pytest.fixture(scope="module")
def bounds(scara):
    B = workspace_constants(scara, BOX, samples=1024)
    return {k: json.loads(json.dumps(b.to_dict())) for k, b in B.items()}


def test_genuine_bounds_recheck(scara, bounds):
    for name, d in bounds.items():
        ok, msg = recheck_bound(scara, d, BOX)
        assert ok, (name, msg)


def _arb_bound(bounds):
    return next(d for d in bounds.values() if d["witness"].get("kind") == "arb-taylor")


def test_tighter_stated_bound_is_rejected(scara, bounds):
    d = copy.deepcopy(bounds["mu_M"])
    d["upper"] = d["upper"] * 0.999
    assert not recheck_bound(scara, d)[0]
    d = copy.deepcopy(bounds["detJ_min"])
    d["lower"] = d["lower"] * 1.001
    assert not recheck_bound(scara, d)[0]


def test_false_threshold_fails_the_leaf_checks(scara, bounds):
    d = copy.deepcopy(bounds["detJ_min"])  # arb-taylor
    d["witness"]["threshold"] = d["sampled"] * 1.01  # above the true minimum: must fail
    d["lower"] = d["witness"]["threshold"]
    ok, msg = recheck_bound(scara, d)
    assert not ok and "not proved" in msg


def test_tampered_tree_and_box(scara, bounds):
    d = copy.deepcopy(_arb_bound(bounds))
    d["witness"]["faces"][0]["tree"] += "L"
    assert not recheck_bound(scara, d)[0]
    d = copy.deepcopy(_arb_bound(bounds))
    assert not recheck_bound(scara, d, ((0.6, 1.3), (-1.3, -0.7)))[0]
    d = copy.deepcopy(bounds["detJ_min"])
    d["witness"]["box"][1][1] += 0.6  # the same tree on a box reaching closer to det J = 0
    ok, msg = recheck_bound(scara, d)
    assert not ok and "not proved" in msg


def test_missing_det_witness_is_rejected(scara, bounds):
    d = copy.deepcopy(bounds["mu_m"])
    d["witness"].pop("requires")
    assert not recheck_bound(scara, d)[0]


def test_sos_witness_exact_check(scara, bounds):
    w = bounds["mu_m"]["witness"]
    assert w["kind"] == "sos"
    assert check_sos(scara, w)[0]
    bad = copy.deepcopy(w)
    g = bad["gram0"]
    g[0][1] = g[1][0] = "1/7" if g[0][1] != "1/7" else "1/8"
    assert not check_sos(scara, bad)[0]
    bad = copy.deepcopy(w)
    bad["threshold_exact"] = "2"
    bad["threshold"] = 2.0
    assert not check_sos(scara, bad)[0]
    bad = copy.deepcopy(w)
    bad["multipliers"][0]["arc"]["gamma"] = "1"  # the arc constraint no longer holds on the box
    assert not check_sos(scara, bad)[0]


def test_sos_matches_sampled_within_tolerance(scara, bounds):
    wit, why = propose(scara, "f_M", BOX)
    assert wit is not None, why
    assert bounds["f_M"]["sampled"] <= wit["threshold"] <= bounds["f_M"]["sampled"] * 1.0001


def test_trig_normal_form_and_ldl():
    import sympy as sp

    q1, q2 = sp.symbols("q1 q2", real=True)
    p = trig_poly(sp.sin(q1 + q2) ** 2 + sp.cos(q1 + q2) ** 2 - 1, (q1, q2), 2)
    assert nf(p, 2) == {}
    assert trig_poly(sp.sqrt(2) * sp.sin(q1), (q1, q2), 2) is None
    assert ldl_psd([[fmpq(2), fmpq(1)], [fmpq(1), fmpq(1)]])
    assert not ldl_psd([[fmpq(1), fmpq(2)], [fmpq(2), fmpq(1)]])
    assert ldl_psd([[fmpq(0), fmpq(0)], [fmpq(0), fmpq(1)]])
    assert not ldl_psd([[fmpq(0), fmpq(1)], [fmpq(1), fmpq(1)]])


def test_global_gravity_bound_pelican():
    """Property 2 over R^n: 2 pi-periodic g, bound proved on one period, checked at far q."""
    from fpc_verify.model.symbolic import NumericModel
    from fpc_verify.search import global_gravity_bounds

    pel = load_robot(ROOT / "robots" / "pelican.toml")
    G = global_gravity_bounds(pel, samples=1024)
    nm = NumericModel(pel)
    Q = np.random.default_rng(2).uniform(-50, 50, (2000, 2))  # far outside one period
    g = np.abs(nm.g(Q))
    for i, (_name, b) in enumerate(sorted(G.items())):
        assert b.status == "proved" and b.witness["global"]
        assert g[:, i].max() <= b.upper <= 1.01 * b.sampled
        ok, msg = recheck_bound(pel, json.loads(json.dumps(b.to_dict())))
        assert ok and "R^n" in msg
        bad = copy.deepcopy(b.to_dict())
        bad["witness"]["box"] = [[-1.0, 1.0]] * 2  # not a full period any more
        assert not recheck_bound(pel, bad)[0]
