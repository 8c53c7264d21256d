"""Hostile files: not regular, too large, not text, too deeply nested, numbers no parser should
convert; as a robot, a scenario (and the robot it names) and a certificate."""

from __future__ import annotations

import json

import pytest

from tests.hostile.inputs import nested, scenario

MiB = 1 << 20
#: (id, file content, needle) for a file given where a TOML file is expected
BAD_TOML = [
    ("fifo", "<fifo>", "not a regular file"),
    ("symlink-loop", "<loop>", "symbolic links"),
    ("dev-zero", "<devzero>", "not a regular file"),
    ("directory", "<dir>", "directory"),
    ("binary", bytes(range(256)) * 8, "not UTF-8"),
    ("nul-bytes", "a = 1\n\x00\x00\n", "NUL"),
    ("utf16", "[robot]\nname = 'x'\n".encode("utf-16"), "not UTF-8"),
    ("two-mib", "# " + "x" * (2 * MiB) + "\n", "max_toml_bytes"),
    ("nested-array", "a = " + nested(100_000) + "\n", "max_nesting"),
    ("nested-table", "a = " + "{b = " * 2000 + "1" + "}" * 2000 + "\n", "max_nesting"),
    ("digits-5000", "a = " + "1" * 5000 + "\n", "max_literal_digits"),
    ("digits-underscored", "a = " + "1_" * 3000 + "1\n", "max_literal_digits"),
    ("malformed", "[robot\nname = ", "malformed TOML"),
    ("duplicate-key", "[robot]\nname = 'a'\nname = 'b'\n", "malformed TOML"),
    ("empty", "", "missing field"),
    ("not-a-table", "robot = 5\n", "expected a table"),
    ("unknown-top-field", "evil = 1\n", "unknown field"),
]


@pytest.mark.parametrize(
    ("content", "needle"), [c[1:] for c in BAD_TOML], ids=[c[0] for c in BAD_TOML]
)
def test_robot_file(hostile, content, needle):
    r = hostile.check(["model", "f.toml"], {"f.toml": content}, contains=needle)
    assert "f.toml" in r.lines[0]


@pytest.mark.parametrize("kind", ["<fifo>", "<loop>", "<devzero>"])
def test_scenario_file_certify(hostile, kind):
    hostile.check(["certify", "s.toml"], {"s.toml": kind}, contains="s.toml")


@pytest.mark.parametrize("kind", ["<fifo>", "<loop>", "<devzero>"])
def test_robot_named_by_scenario(hostile, kind):
    files = {"r.toml": kind, "s.toml": scenario(robot_path="r.toml")}
    hostile.check(["simulate", "s.toml"], files, contains="r.toml")


def test_scenario_too_large_report(hostile):
    hostile.check(
        ["report", "s.toml", "-o", "out.html"],
        {"s.toml": "#" * (2 * MiB)},
        contains="max_toml_bytes",
    )


def test_check_proofs_fifo(hostile):
    hostile.check(
        ["check-proofs", "--robot", "r.toml"], {"r.toml": "<fifo>"}, contains="not a regular file"
    )


def test_check_proofs_scenario_nested(hostile):
    hostile.check(
        ["check-proofs", "--scenario", "s.toml"],
        {"s.toml": "x = " + nested(5000) + "\n"},
        contains="max_nesting",
    )


#: (id, certificate content, needle)
BAD_CERTIFICATES = [
    ("fifo", "<fifo>", "not a regular file"),
    ("symlink-loop", "<loop>", "symbolic links"),
    ("dev-zero", "<devzero>", "not a regular file"),
    ("binary", bytes(range(256)) * 4, "not UTF-8"),
    ("seventeen-mib", " " * (17 * MiB), "max_certificate_bytes"),
    ("nested", nested(200_000), "max_nesting"),
    ("nested-objects", '{"a": ' * 5000 + "1" + "}" * 5000, "max_nesting"),
    ("digits-5000", '{"format": ' + "9" * 5000 + "}", "max_literal_digits"),
    ("nan", '{"format": NaN}', "format: expected a finite number"),
    ("infinity", '{"format": -Infinity}', "format: expected a finite number"),
    ("truncated", '{"format": "fpc', "malformed JSON"),
    ("empty", "", "malformed JSON"),
    ("list", "[1, 2]", "certificate"),
    ("wrong-format", json.dumps({"format": "evil"}), "certificate"),
]


@pytest.mark.parametrize(
    ("content", "needle"), [c[1:] for c in BAD_CERTIFICATES], ids=[c[0] for c in BAD_CERTIFICATES]
)
def test_recheck_certificate(hostile, content, needle):
    hostile.check(["recheck", "c.json"], {"c.json": content}, contains=("c.json", needle))


def test_recheck_fresh_interpreter(hostile):
    """The console-script path too (fresh imports), on a FIFO that must not block."""
    hostile.check(
        ["recheck", "c.json"], {"c.json": "<fifo>"}, fresh=True, contains="not a regular file"
    )


def test_model_fresh_interpreter(hostile):
    hostile.check(
        ["model", "f.toml"],
        {"f.toml": "a = " + nested(3000) + "\n"},
        fresh=True,
        contains="max_nesting",
    )
