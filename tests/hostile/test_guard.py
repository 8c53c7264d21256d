"""The one guard at the top (``fpc_verify.cli``): every way a command can end is one line and a
fixed exit status; negative values after options; the limits table in the docs."""

from __future__ import annotations

import argparse
import re
import warnings
from pathlib import Path

import pytest

from fpc_verify.cli import INTERNAL, INTERRUPTED, _guarded, join_negative_values
from fpc_verify.errors import InputError
from fpc_verify.limits import LIMITS, shown

ROOT = Path(__file__).resolve().parents[2]


def _raiser(exc: BaseException):
    def run(args):
        raise exc

    return run


@pytest.mark.parametrize(
    ("exc", "code", "start"),
    [
        (RuntimeError("boom\nsecond line"), INTERNAL, "error: internal: RuntimeError: boom second"),
        (MemoryError(), INTERNAL, "error: internal: MemoryError: out of memory"),
        (RecursionError("deep"), INTERNAL, "error: internal: RecursionError: recursion too deep"),
        (OverflowError("x" * 5000), INTERNAL, "error: internal: OverflowError: xxx"),
        (KeyError("k"), INTERNAL, "error: internal: KeyError"),
        (KeyboardInterrupt(), INTERRUPTED, "error: interrupted"),
        (InputError("f.toml", "a.b", "bad"), 2, "error: f.toml: a.b: bad"),
    ],
)
def test_guard_one_line(capsys, exc, code, start):
    assert _guarded(_raiser(exc), argparse.Namespace()) == code
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(start), err
    assert "Traceback" not in err and len(err) < 400


def test_debug_shows_the_traceback(capsys):
    assert _guarded(_raiser(ValueError("boom")), argparse.Namespace(), debug=True) == INTERNAL
    err = capsys.readouterr().err
    assert "Traceback" in err and err.rstrip().endswith("error: internal: ValueError: boom")


def test_warnings_do_not_reach_stderr(capsys):
    def run(args):
        warnings.warn("overflow encountered", RuntimeWarning, stacklevel=1)
        return 1

    assert _guarded(run, argparse.Namespace()) == 1
    assert capsys.readouterr().err == ""


def test_failed_run_removes_its_new_output(tmp_path, capsys):
    out = tmp_path / "new.json"
    existing = tmp_path / "old.json"
    existing.write_text("keep")

    def run(args):
        out.write_text("partial")
        existing.write_text("changed")
        raise RuntimeError("late failure")

    for dest in ("out", "report"):
        ns = argparse.Namespace(**{dest: str(out)}, output=str(existing))
        assert _guarded(run, ns) == INTERNAL
        assert not out.exists() and existing.exists()  # a file the user had stays


def test_output_directory_checked_before_work(tmp_path, capsys):
    ran = []
    ns = argparse.Namespace(out=str(tmp_path / "missing" / "c.json"))
    assert _guarded(lambda a: ran.append(1) or 0, ns) == 2
    assert not ran and "command line: --out: directory" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("dest", "value", "needle"),
    [
        ("eps", float("inf"), "--eps: must be finite"),
        ("M", float("nan"), "--M: must be finite"),
        ("L", 1e300, "max_magnitude"),
        ("samples", 0, "--samples"),
        ("certify_samples", 10**12, "max_samples"),
    ],
)
def test_common_option_limits(capsys, dest, value, needle):
    assert _guarded(lambda a: 0, argparse.Namespace(**{dest: value})) == 2
    assert needle in capsys.readouterr().err


def _parser():
    p = argparse.ArgumentParser()
    sub = p.add_subparsers(dest="cmd")
    m = sub.add_parser("model")
    m.add_argument("robot")
    m.add_argument("--q")
    m.add_argument("--json", action="store_true")
    m.add_argument("-o")
    return p


@pytest.mark.parametrize(
    ("argv", "joined"),
    [
        (["model", "R", "--q", "-10,110,-75"], ["model", "R", "--q=-10,110,-75"]),
        (["model", "R", "--q", "-1e3,2"], ["model", "R", "--q=-1e3,2"]),
        (["model", "R", "-o", "-x.html"], ["model", "R", "-o-x.html"]),
        (["model", "R", "--json", "--q", "1"], ["model", "R", "--json", "--q", "1"]),
        (["model", "R", "--q", "--json"], ["model", "R", "--q", "--json"]),  # an option: kept
        (["model", "--", "--q", "-1"], ["model", "--", "--q", "-1"]),
    ],
)
def test_join_negative_values(argv, joined):
    p = _parser()
    assert join_negative_values(p, argv) == joined


def test_join_negative_values_parses():
    args = _parser().parse_args(join_negative_values(_parser(), ["model", "R", "--q", "-10,-75"]))
    assert args.q == "-10,-75"


def test_limits_table_in_docs():
    """docs/file-format.md has the table of every limit, as fpc_verify.limits states them."""
    doc = (ROOT / "docs" / "file-format.md").read_text()
    rows = re.findall(r"^\| `(max_\w+)` \| ([^|]+) \| [^|]+ \|$", doc, re.M)
    assert rows == [(name, shown(name)) for name in LIMITS]


def test_ctrl_c_is_one_line(hostile):
    """SIGINT during real work (a 3-DOF numeric model): exit 130, one line, nothing left."""
    r = hostile.check(
        ["model", "{base}/anthropomorphic3.toml", "--q", "1,2,3"],
        expect=(0, INTERRUPTED),
        interrupt_after=0.3,
    )
    if r.rc == INTERRUPTED:
        assert r.lines == ["error: interrupted"]
