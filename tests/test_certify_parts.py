"""Building blocks of the certificate that need no workspace bound: ball arithmetic helpers,
the environment force range, the equilibrium (17), and the single-matrix algebra."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from flint import arb

from fpc_verify.kernel.arb import Enclosure, ball, compile_arb, gsf_arb, hi_float, lo_float
from fpc_verify.kernel.status import PROVED, REFUTED
from fpc_verify.model.saturation import make_saturation
from fpc_verify.model.scenario import load_scenario
from fpc_verify.model.symbolic import NumericModel
from fpc_verify.paper.env_range import WorkspaceImage, force_law
from fpc_verify.paper.equilibrium import locate, phi_functions
from fpc_verify.search.single_matrix import (
    Q_matrix,
    algebra_claims,
    eps_Q_closed,
    pd_proved,
    verify,
)

from .conftest import ROBOTS

DATA = ROBOTS.parent / "tests" / "data"


def test_outward_rounding_brackets_the_exact_value():
    third = arb(1) / 3
    lo, hi = lo_float(third), hi_float(third)
    assert lo < hi and Fraction(lo) < Fraction(1, 3) < Fraction(hi)
    assert math.nextafter(lo, math.inf) >= 1 / 3 - 1e-16
    # a decimal gain: the ball holds both the decimal and its float
    b = ball(162.65)
    assert b.contains(arb("162.65")) and b.contains(arb(162.65))
    assert Enclosure.of(b).lower <= 162.65 <= Enclosure.of(b).upper


def test_compiled_expression_encloses_numeric_values():
    import sympy as sp

    q1, q2 = sp.symbols("q1 q2", real=True)
    f = compile_arb([sp.sin(q1) * sp.Rational(7, 20) + sp.cos(q2) ** 2 / 3], [q1, q2])
    rng = np.random.default_rng(1)
    for _ in range(20):
        a, b = rng.uniform(-3, 3, 2)
        v = f(arb(a), arb(b))[0]
        assert (
            v.contains(arb(0.35 * math.sin(a) + math.cos(b) ** 2 / 3))
            or abs(float(v.mid()) - (0.35 * math.sin(a) + math.cos(b) ** 2 / 3)) < 1e-14
        )


@pytest.mark.parametrize("kind,M,L", [("sigma_s", 2.5, 2.25), ("sigma_h", 3.5, None)])
def test_saturation_ball_matches_the_function(kind, M, L):
    s = make_saturation(kind, M, L)
    fb = gsf_arb(s)
    for x in (-10.0, -2.3, -0.5, 0.0, 1.0, 2.25, 2.4, 7.0):
        v = fb(arb(x))
        assert abs(float(v.mid()) - float(s(x))) < 1e-12
    wide = fb(arb(2.0).union(arb(3.0)))  # spans two pieces
    assert wide.contains(arb(float(s(2.0)))) and wide.contains(arb(float(s(2.9))))


@pytest.fixture(scope="module")
def spring():
    sc = load_scenario(ROBOTS / "scara_spring.toml")
    image = WorkspaceImage(sc.robot, sc.workspace, budget=1024)
    return sc, image


def test_force_range_encloses_sampled_forces(spring):
    sc, image = spring
    fr = image.force_range(force_law(sc.environment))
    num = NumericModel(sc.robot, task=False)
    rng = np.random.default_rng(2)
    lo, hi = np.array(sc.workspace).T
    q = lo + (hi - lo) * rng.random((3000, 2))
    f = np.abs((num.x(q) - np.array(sc.environment.x_e)) * np.array(sc.environment.K_e))
    assert np.all(f.max(0) <= np.array(fr.upper))
    assert np.all(np.array(fr.attained) <= f.max(0) + 1e-6 * np.array(fr.upper))
    # the attained value is a real value at the witness
    for j in range(2):
        fw = abs((num.x(np.array(fr.witness[j])) - sc.environment.x_e)[j] * sc.environment.K_e[j])
        assert fw >= fr.attained[j] - 1e-9


def test_equilibrium_is_proved_inside_the_workspace(spring):
    sc, image = spring
    eq = locate(sc, image)
    assert eq.status == PROVED and eq.margin > 0 and eq.unique_x
    num = NumericModel(sc.robot, task=False)
    x = num.x(np.array(eq.q_star))
    assert np.all(np.array(eq.x_lower) - 1e-9 <= x) and np.all(x <= np.array(eq.x_upper) + 1e-9)
    for j in range(2):  # (16): s_F + s_P = 0 at x*
        f, _, _ = phi_functions(sc, j)
        assert abs(f(float(x[j]))) < 1e-6


def test_equilibrium_outside_the_workspace_is_refuted(spring):
    sc, _ = spring
    # the equilibrium stays near x_e; a box elsewhere cannot contain it
    far = load_scenario(ROBOTS / "scara_spring.toml", workspace="q1=40:45,q2=-40:-35")
    image = WorkspaceImage(far.robot, far.workspace, budget=256)
    assert locate(far, image).status == REFUTED


def test_single_matrix_algebra_is_proved():
    claims = algebra_claims()
    assert {c.id for c in claims} >= {"sdp.Q", "sdp.split", "sdp.detQ", "sdp.W1", "sdp.blocks"}
    assert all(c.status == PROVED for c in claims), [c for c in claims if c.status != PROVED]


def _consts(**kw):
    base = {
        "kappa": 1.0,
        "beta_d": 30.0,
        "f_m": 0.09,
        "f_M": 0.15,
        "beta_M": 7e4,
        "mu_m": 1.6,
        "mu_M": 4.5,
        "beta_F": 15000.0,
        "beta_P": 8.0,
    }
    base.update(kw)
    return {k: arb(v) for k, v in base.items()}


def test_closed_form_sup_is_where_Q_stops_being_definite():
    c = _consts()
    sup = eps_Q_closed(c)
    s = float(sup.mid())
    assert pd_proved(Q_matrix(arb(s * (1 - 1e-6)), c))
    Q = np.array([[float(x.mid()) for x in row] for row in Q_matrix(arb(s * (1 + 1e-6)), c)])
    assert np.linalg.eigvalsh(Q)[0] < 0
    ok, _ = verify(s * 0.5, 0.9, c)
    assert ok
    bad, why = verify(s * 1.01, 0.9, c)
    assert not bad and "Q(eps)" in why


def test_single_matrix_needs_only_a_quarter_of_25():
    # beta_d f_m = 0.5 kappa: (25) fails, (25') holds, and an eps > 0 exists
    c = _consts(beta_d=0.5 / 0.09)
    assert eps_Q_closed(c) is not None and eps_Q_closed(c) > 0
    c_bad = _consts(beta_d=0.2 / 0.09)
    assert eps_Q_closed(c_bad) is None


def test_saturations_scale_exactly_with_M():
    """The identity the certificate uses to check one normalised shape per saturation kind."""
    import sympy as sp

    from fpc_verify.model.saturation import X

    L, M, x = sp.symbols("L M x", positive=True)
    r = L / M
    for lo, hi, piece in (
        (-sp.oo, -L, -L + (M - L) * sp.tanh((x + L) / (M - L))),
        (-L, L, x),
        (L, sp.oo, L + (M - L) * sp.tanh((x - L) / (M - L))),
    ):
        # the normalised piece on the matching interval x/M in (lo/M, hi/M)
        u = x / M
        if lo == -sp.oo:
            norm = -r + (1 - r) * sp.tanh((u + r) / (1 - r))
        elif hi == sp.oo:
            norm = r + (1 - r) * sp.tanh((u - r) / (1 - r))
        else:
            norm = u
        assert sp.simplify(M * norm - piece) == 0
    # and numerically for the built-in implementation
    a = make_saturation("sigma_s", 2.5, 2.25)
    b = make_saturation("sigma_s", 1, sp.Rational(9, 10))
    h, h1 = make_saturation("sigma_h", 3.5), make_saturation("sigma_h", 1)
    xs = np.linspace(-9, 9, 101)
    assert np.allclose(a(xs), 2.5 * b(xs / 2.5)) and np.allclose(h(xs), 3.5 * h1(xs / 3.5))
    assert X in a.expr.free_symbols
