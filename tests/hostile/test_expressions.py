"""Hostile expressions in a robot file (``model``, ``check-proofs``, ``certify``) and as a
saturation SPEC (``check-saturation``): one line, exit 2, no code run, fast."""

from __future__ import annotations

import pytest

from tests.hostile.conftest import CANARY
from tests.hostile.inputs import robot, robot_h00, scenario

POW = "rho1 + ((((((2^64)^64)^64)^64)^64)^64)"
#: (id, expression in H[0][0], text the error line must contain)
BAD_EXPRESSIONS = [
    ("power-tower", POW, "dynamics.H[0][0]"),
    ("power-right-assoc", "2^2^2^2^2^2", "max_exponent"),
    ("huge-exponent-literal", "1e999999999", "max_literal_exponent"),
    ("tiny-exponent-literal", "rho1 + 1e-999999999", "max_literal_exponent"),
    ("parens-300", "(" * 300 + "rho1" + ")" * 300, "max_expr_depth"),
    ("sin-400", "sin(" * 400 + "q1" + ")" * 400, "max_expr_depth"),
    ("minus-2000", "-" * 2000 + "rho1", "max_expr_depth"),
    ("ten-megabytes", "rho1" + " + q1" * 2_000_000, "max_toml_bytes"),
    ("twenty-thousand-chars", "rho1" + " + q1" * 5_000, "max_expr_chars"),
    ("digits-5000", "rho1 + " + "7" * 5000, "max_literal_digits"),
    ("sqrt-minus-one", "rho1 + sqrt(-1)", "not real"),
    ("one-over-zero", "rho1 + 1/0", "division by zero"),
    ("zero-over-zero", "rho1 + 0/0", "division by zero"),
    ("zero-power-negative", "rho1 + 0^-1", "division by zero"),
    ("tan-pole", "rho1 + tan(pi/2)", "not finite"),
    ("exp-tower", "exp(exp(exp(exp(1000))))", "dynamics.H[0][0]"),
    ("big-power", "rho1 * 2^64", "max_magnitude"),
    ("coefficient-blowup", "(2*q1)^64", "max_magnitude"),
    ("exponent-combined", "(q1^64)^64", "max_exponent"),
    ("exponent-product", "q1^64*q1^64", "max_exponent"),
    ("tiny-product", "*".join(["1e-300"] * 12), "max_number_bits"),
    ("complex-root", "rho1 + (-8)^(1/3)", "not real"),
    ("canary-call", CANARY, "unexpected character"),
    ("canary-lambda", "(lambda: __import__('os').system('touch CANARY'))()", "unexpected"),
    ("dunder-attribute", "q1.__class__", "unexpected character"),
    ("unknown-function", "eval(q1)", "unknown function"),
    ("unknown-symbol", "rho1 + zeta", "unknown symbol"),
    ("empty", "", "empty expression"),
    ("blank", "   ", "empty expression"),
    ("dangling-operator", "rho1 +", "unexpected end"),
    ("unbalanced", "(rho1", "unexpected end"),
    ("wrong-arity", "sin(q1, q2)", "takes 1"),
    ("min-one-argument", "min(q1)", "at least 2"),
    ("unicode", "rho1 + \u03c0", "unexpected character"),
    ("backslash", "rho1 \\ 2", "unexpected character"),
    ("semicolon", "rho1; 2", "unexpected character"),
]


@pytest.mark.parametrize(
    ("expr", "needle"), [c[1:] for c in BAD_EXPRESSIONS], ids=[c[0] for c in BAD_EXPRESSIONS]
)
def test_model_rejects_expression(hostile, expr, needle):
    r = hostile.check(["model", "bad.toml"], {"bad.toml": robot_h00(expr)}, contains=needle)
    assert "bad.toml" in r.lines[0]
    assert len(r.lines[0]) < 300  # the echoed expression is cut


FIELDS = [
    (
        "x",
        '"L1*sin(q1) + L2*cos(q2)"',
        '"' + "sin(" * 100 + "q1" + ")" * 100 + '"',
        "kinematics.x[0]",
    ),
    ("g", 'g = ["0", "0"]', f'g = ["{POW}", "0"]', "dynamics.g[0]"),
    ("friction-nan", 'friction = ["fv1", "fv2"]', "friction = [nan, nan]", "friction[0]"),
    ("friction-inf", 'friction = ["fv1", "fv2"]', "friction = [inf, 0]", "friction[0]"),
    ("C-canary", '["0", "q2_dot*', f'["{CANARY.replace(chr(39), "")}", "q2_dot*', "dynamics.C"),
    ("param-canary", "L1 = { value = 0.35,", f"L1 = {{ value = {CANARY!r},", "L1.value"),
    ("param-huge-int", "L1 = { value = 0.35,", "L1 = { value = " + "9" * 60 + ",", "L1.value"),
    ("param-1e400", "L1 = { value = 0.35,", "L1 = { value = 1e400,", "L1.value"),
    ("param-nan", "L1 = { value = 0.35,", "L1 = { value = nan,", "L1.value"),
    (
        "unit-power",
        'unit = "m", note = "section 6.1" }',
        'unit = "mm^999999999" }',
        "max_unit_power",
    ),
    (
        "unit-negative-power",
        'unit = "m", note = "section 6.1" }',
        'unit = "m^-9999999" }',
        "max_unit_power",
    ),
    ("unit-unknown", 'unit = "m", note = "section 6.1" }', 'unit = "furlong" }', "unknown unit"),
    (
        "param-unit-blowup",
        'L1 = { value = 0.35, unit = "m"',
        'L1 = { value = 1e14, unit = "mm^-12"',
        "parameters.L1",
    ),
    ("torque-inf", "values = [9.4, 9.4]", "values = [inf, 9.4]", "torque_limits.values[0]"),
    (
        "torque-huge-int",
        "values = [9.4, 9.4]",
        "values = [" + "1" * 401 + ", 9.4]",
        "max_literal_digits",
    ),
    ("joint-reserved", 'names = ["q1", "q2"]', 'names = ["pi", "q2"]', "joints.names[0]"),
    (
        "joint-not-identifier",
        'names = ["q1", "q2"]',
        'names = ["__import__(1)", "q2"]',
        "joints.names[0]",
    ),
    ("H-shape", '["rho4"]]', '["rho4", "1", "2"]]', "dynamics.H[1]"),
    ("form-huge", 'form = "explicit"', 'form = "' + "x" * 500_000 + '"', "robot.form"),
    (
        "joint-name-huge",
        'names = ["q1", "q2"]',
        'names = ["q-' + "q" * 200_000 + '", "q2"]',
        "joints.names[0]",
    ),
    ("symbol-huge", '"L1*sin(q1) + L2*cos(q2)"', '"L1 + ' + "z" * 9000 + '"', "unknown symbol"),
    ("H-nested", '["rho4"]]', "[" * 40 + '"rho4"' + "]" * 40 + "]", "max_nesting"),
]


@pytest.mark.parametrize(
    ("old", "new", "needle"), [c[1:] for c in FIELDS], ids=[c[0] for c in FIELDS]
)
def test_model_rejects_field(hostile, old, new, needle):
    hostile.check(["model", "bad.toml"], {"bad.toml": robot(old, new)}, contains=needle)


def test_nan_at_a_configuration_is_named(hostile):
    """1/q1 is a fine expression, but not at q1 = 0: the value is named, no NaN is printed."""
    text = robot_h00("rho1 + 1/q1")
    hostile.check(
        ["model", "r.toml", "--q", "0,0", "--json"],
        {"r.toml": text},
        contains=("H[0][0]", "not finite", "q = (0, 0)"),
    )


def test_sqrt_of_negative_on_the_workspace(hostile):
    """sqrt(q1 - 3) is real only for q1 >= 3 rad: certify refuses it on the scenario's box."""
    files = {"r.toml": robot_h00("rho1 + sqrt(q1 - 3)"), "s.toml": scenario(robot_path="r.toml")}
    hostile.check(
        ["certify", "s.toml", "--sampled-only"],
        files,
        contains=("r.toml", "dynamics.H", "not finite"),
    )


@pytest.mark.parametrize("cmd", ["model", "check-proofs"])
def test_parameter_division_by_zero_after_substitution(hostile, cmd):
    """1/(L1 - 0.35) parses, but L1 = 0.35: refused at load, by every command."""
    argv = ["model", "r.toml"] if cmd == "model" else ["check-proofs", "--robot", "r.toml"]
    hostile.check(
        argv,
        {"r.toml": robot_h00("rho1 + 1/(L1 - 0.35)")},
        contains=("r.toml: dynamics.H", "once the parameters are substituted"),
    )


def test_check_proofs_robot_expression(hostile):
    hostile.check(
        ["check-proofs", "--robot", "bad.toml"], {"bad.toml": robot_h00(POW)}, contains="bad.toml"
    )


def test_certify_robot_expression(hostile):
    files = {
        "r.toml": robot_h00("sin(" * 400 + "q1" + ")" * 400),
        "s.toml": scenario(robot_path="r.toml"),
    }
    hostile.check(["certify", "s.toml"], files, contains=("r.toml", "max_expr_depth"))


#: (id, argv after check-saturation, needle)
SATURATION = [
    ("parens-300", ["(" * 300 + "x" + ")" * 300, "--M", "1"], "max_expr_depth"),
    ("sin-400", ["sin(" * 400 + "x" + ")" * 400, "--M", "1"], "max_expr_depth"),
    ("ten-megabytes", ["x" + "+x" * 5_000_000, "--M", "1"], "max_option_chars"),
    ("twenty-thousand-chars", ["x" + "+x" * 10_000, "--M", "1"], "max_expr_chars"),
    ("kd-long", ["sigma_h:M=2", "--kd", "1," * 60_000 + "1"], "command line: --kd"),
    ("power-tower", ["x + ((((((2^64)^64)^64)^64)^64)^64)", "--M", "1"], "SPEC"),
    ("huge-literal", ["x*1e999999999", "--M", "1"], "max_literal_exponent"),
    ("canary", [CANARY, "--M", "1"], "SPEC"),
    ("division-by-zero", ["x/0", "--M", "1"], "division by zero"),
    ("M-1e400", ["M*tanh(x/M)", "--M", "1e400"], "--M"),
    ("M-inf", ["M*tanh(x/M)", "--M", "inf"], "--M"),
    ("M-nan", ["M*tanh(x/M)", "--M", "nan"], "--M"),
    ("M-negative", ["M*tanh(x/M)", "--M", "-1"], "--M"),
    ("M-zero", ["M*tanh(x/M)", "--M", "0"], "--M"),
    ("M-expression", ["M*tanh(x/M)", "--M", "exp(1000)"], "--M"),
    ("M-digits", ["M*tanh(x/M)", "--M", "9" * 5000], "max_literal_digits"),
    ("L-negative", ["M*tanh(x/M)", "--M", "2", "--L", "-1"], "--L"),
    ("kd-negative", ["sigma_h:M=2", "--kd", "-1"], "--kd"),
    ("kd-empty-item", ["sigma_h:M=2", "--kd", "1,,2"], "--kd"),
    ("kd-huge", ["sigma_h:M=2", "--kd", "1e999"], "--kd"),
    ("kappa-nan", ["sigma_h:M=2", "--kappa", "nan"], "--kappa"),
    ("unknown-builtin", ["sigma_x:M=1"], "unknown built-in"),
    ("builtin-huge", ["sigma_h:M=1e999"], "SPEC.M"),
    ("builtin-reversed", ["sigma_s:L=2,M=1"], "SPEC"),
    ("builtin-twice", ["sigma_h:M=2,M=3"], "twice"),
    ("no-M", ["tanh(x)"], "--M"),
    ("unknown-symbol", ["x + y", "--M", "1"], "unknown symbol"),
]


@pytest.mark.parametrize(
    ("argv", "needle"), [c[1:] for c in SATURATION], ids=[c[0] for c in SATURATION]
)
def test_check_saturation_rejects(hostile, argv, needle):
    hostile.check(["check-saturation", *argv], contains=("command line", needle))


@pytest.mark.parametrize("spec", ["x - sin(x)", "exp(x)"])
def test_check_saturation_unbounded_is_refuted(hostile, spec):
    """Valid, but not a GSF: exit 1 with the items refuted, never an internal error."""
    hostile.check(["check-saturation", spec, "--M", "100"], expect=1)


@pytest.mark.parametrize("spec", ["x - sin(x)", "exp(x)"])
def test_check_saturation_unbounded_never_a_traceback(hostile, spec):
    """Whatever the checker does with an unbounded function: one line at most, no warnings."""
    r = hostile.check(["check-saturation", spec, "--M", "100"], expect=(1, 2, 3))
    assert "RuntimeWarning" not in r.stderr
