"""The certificate's JSON Schema (issue 14.3): what ``certify-gains --out`` writes validates, and
``recheck`` rejects a malformed file before reading any field, with one line naming the field."""

from __future__ import annotations

import json
import os
import shutil
import sys

import jsonschema
import pytest

from fpc_verify.cli import certify_gains, main
from fpc_verify.errors import InputError
from fpc_verify.limits import limit
from fpc_verify.recheck import SCHEMA_FILE, digest, recheck

from .conftest import ROBOTS
from .test_certify import DATA, PLANE, PLANE_BOX, SPRING

MAX_BYTES = int(limit("max_certificate_bytes"))
FAST = ["--samples", "300"]
DOCS_SCHEMA = ROBOTS.parent / "docs" / "certificate.schema.json"
SCENARIOS = {
    "spring": [str(SPRING)],
    "spring_sampled": [str(SPRING), "--sampled-only"],
    "not_certified": [str(DATA / "cert_spring_table4_damping.toml"), "--no-repairs"],
    "plane": [str(PLANE), "--workspace", PLANE_BOX, "--set", "gains.K_D=[2, 2]"],
}


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    d = tmp_path_factory.mktemp("schema")
    out = {}
    for name, argv in SCENARIOS.items():
        path = d / f"{name}.json"
        assert certify_gains([*argv, *FAST, "--out", str(path)]) in (0, 1)
        out[name] = path
    return out


def _validator():
    return jsonschema.Draft202012Validator(json.loads(SCHEMA_FILE.read_text()))


def test_published_schema_is_the_one_recheck_uses():
    assert DOCS_SCHEMA.read_text() == SCHEMA_FILE.read_text()
    jsonschema.Draft202012Validator.check_schema(json.loads(DOCS_SCHEMA.read_text()))


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_every_written_certificate_validates_and_rechecks(written, name):
    doc = json.loads(written[name].read_text())
    errors = [f"{list(e.absolute_path)}: {e.message}" for e in _validator().iter_errors(doc)]
    assert errors == []
    rep = recheck(written[name])
    assert rep.ok, rep.failures


def _bad(tmp_path, doc, fix_digest=True):
    if fix_digest and isinstance(doc, dict):
        doc["digest"] = digest(doc)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(doc) if not isinstance(doc, str) else doc)
    return p


def _one_line(capsys, path, field_and_problem):
    assert main(["recheck", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err == f"error: {path}: {field_and_problem}\n", err


def _edit(written, change):
    doc = json.loads(written["spring"].read_text())
    change(doc)
    return doc


STRUCTURE = {
    "lower_is_text": (
        lambda d: d["constants"]["mu_m"].__setitem__("lower", "1.7"),
        "constants.mu_m.lower: expected a number",
    ),
    "files_list": (lambda d: d.__setitem__("files", []), "files: expected a table (JSON object)"),
    "inputs_string": (
        lambda d: d.__setitem__("inputs", "x"),
        "inputs: expected a table (JSON object)",
    ),
    "constants_list": (
        lambda d: d.__setitem__("constants", [1]),
        "constants: expected a table (JSON object)",
    ),
    "overrides_ints": (
        lambda d: d["inputs"].__setitem__("overrides", [1]),
        "inputs.overrides[0]: expected a string",
    ),
    "workspace_number": (
        lambda d: d.__setitem__("workspace", 5),
        "workspace: expected a table (JSON object)",
    ),
    "missing_field": (lambda d: d.pop("conditions"), "conditions: missing"),
    "missing_bound_field": (
        lambda d: d["constants"]["f_m"].pop("side"),
        "constants.f_m.side: missing",
    ),
    "unknown_bound_field": (
        lambda d: d["constants"]["f_m"].__setitem__("trust_me", True),
        "constants.f_m.trust_me: unknown field",
    ),
    "status_word": (
        lambda d: d["constants"]["f_m"].__setitem__("status", "certainly"),
        "constants.f_m.status: expected 'proved' or 'cited' or 'refuted' or 'not refuted' or "
        "'error'",
    ),
    "sha_malformed": (
        lambda d: d["files"]["robot"].__setitem__("sha256", "abc"),
        "files.robot.sha256: malformed (expected a sha256 hex digest)",
    ),
    "condition_margin_text": (
        lambda d: d["conditions"][0].__setitem__("margin", "big"),
        "conditions[0].margin: expected a number",
    ),
}


@pytest.mark.parametrize("case", sorted(STRUCTURE))
def test_wrong_structure_is_one_line_exit_2(written, tmp_path, capsys, case):
    change, message = STRUCTURE[case]
    path = _bad(tmp_path, _edit(written, change))
    with pytest.raises(InputError):
        recheck(path)
    _one_line(capsys, path, message)


def test_nan_and_infinite_numbers(written, tmp_path, capsys):
    doc = _edit(written, lambda d: None)
    text = json.dumps(doc).replace('"lower": 1.65606916', '"lower": NaN', 1)
    assert "NaN" in text
    path = _bad(tmp_path, text)
    _one_line(capsys, path, "constants.mu_m.lower: expected a finite number")
    path.write_text(json.dumps(doc).replace('"lower": 1.65606916', '"lower": 1e999', 1))
    _one_line(capsys, path, "constants.mu_m.lower: expected a finite number")


def test_huge_integer(written, tmp_path, capsys):
    doc = _edit(written, lambda d: None)
    text = json.dumps(doc).replace('"kappa_min": 1.0', '"kappa_min": ' + "9" * 5000, 1)
    path = _bad(tmp_path, text)
    assert main(["recheck", str(path)]) == 2
    err = capsys.readouterr().err
    assert (
        err.startswith(f"error: {path}: line 1: a number with 5000 digits") and err.count("\n") == 1
    )


def test_nested_json(tmp_path, capsys):
    for depth in (100, 100000):
        path = _bad(
            tmp_path,
            '{"format": "fpc-verify certificate 1", "x": ' + "[" * depth + "]" * depth + "}",
        )
        assert main(["recheck", str(path)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err and str(path) in err, err


def test_binary_file(tmp_path, capsys):
    path = tmp_path / "bin.json"
    path.write_bytes(b"\xff\xfe\x00\x01" * 100)
    _one_line(capsys, path, "not UTF-8 text (byte 0)")


def test_file_too_large(tmp_path, capsys):
    path = tmp_path / "big.json"
    with open(path, "wb") as fh:
        fh.truncate(MAX_BYTES + 1)  # sparse: nothing is written
    _one_line(
        capsys,
        path,
        f"file has {MAX_BYTES + 1} bytes (limit max_certificate_bytes = {MAX_BYTES:_})",
    )


@pytest.mark.skipif(not hasattr(os, "mkfifo") or sys.platform == "win32", reason="no FIFOs")
def test_fifo(tmp_path, capsys):
    path = tmp_path / "fifo.json"
    os.mkfifo(path)
    _one_line(capsys, path, "cannot read: not a regular file (FIFO, device or socket)")


def test_not_a_certificate(tmp_path, capsys):
    path = _bad(tmp_path, "[1, 2]")
    _one_line(
        capsys, path, "format: not a fpc-verify certificate (expected 'fpc-verify certificate 1')"
    )


def test_referenced_file_must_be_regular(written, tmp_path, capsys):
    sub = tmp_path / "d"
    sub.mkdir()
    doc = _edit(written, lambda d: d["files"]["robot"].__setitem__("path", str(sub)))
    path = _bad(tmp_path, doc)
    assert main(["recheck", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {path}: files.robot.path:") and err.count("\n") == 1


def test_moved_files_are_bad_input(written, tmp_path, capsys):
    doc = _edit(written, lambda d: None)
    copy = tmp_path / "scara_spring.toml"
    shutil.copy(SPRING, copy)
    doc["files"]["scenario"]["path"] = str(tmp_path / "gone.toml")
    path = _bad(tmp_path, doc)
    assert main(["recheck", str(path)]) == 2
    assert "files.scenario.path: file not found" in capsys.readouterr().err
