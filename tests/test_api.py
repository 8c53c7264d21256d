"""Issue 10.6: the public Python API, and the README's "Python API" example (run as written)."""

from __future__ import annotations

import contextlib
import io
import os
import re
import subprocess
import sys

import fpc_verify

from .conftest import ROOT


def test_import_is_light():
    code = (
        "import sys, fpc_verify; "
        "print(sorted(m for m in sys.modules if m.startswith(('fpc_verify', 'sympy', 'numpy'))))"
    )
    env = os.environ | {"PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.stdout.strip() == "['fpc_verify']", out.stdout + out.stderr


def test_every_name_has_a_numpy_docstring():
    import fpc_verify._api as api_module

    for name in [n for n in fpc_verify.__all__ if hasattr(api_module, n)]:  # the eight of _api
        fn = getattr(fpc_verify, name)
        assert callable(fn), name
        import fpc_verify._api as api

        doc = getattr(api, name).__doc__
        assert "Parameters\n    ----------" in doc and "Returns\n    -------" in doc, name


def test_module_names_stay_callable():
    """certify, recheck and report are also sub-modules: importing them keeps the API call."""
    import fpc_verify.certify
    import fpc_verify.recheck
    import fpc_verify.report

    for name in ("certify", "recheck", "report"):
        assert callable(getattr(fpc_verify, name)), name
    assert fpc_verify.certify.CERTIFIED == "certified"  # and still the module


def test_readme_python_api_example_runs(monkeypatch):
    text = (ROOT / "README.md").read_text()
    section = text.split("## Python API", 1)[1].split("\n## ", 1)[0]
    (code,) = re.findall(r"```python\n(.+?)\n```", section, re.S)
    monkeypatch.chdir(ROOT)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("certified [('W', 'proved')")
    assert re.fullmatch(r"0 \d+ machine-proved, \d+ cited", lines[1])
    assert lines[2] == "proved"


def test_api_recheck_and_load_robot(tmp_path):
    robot = fpc_verify.load_robot(ROOT / "robots" / "scara.toml")
    assert robot.n == 2
    bad = tmp_path / "cert.json"
    bad.write_text("{}")
    import pytest

    from fpc_verify.errors import InputError

    with pytest.raises(InputError):
        fpc_verify.recheck(bad)


def test_sweep_and_falsify_are_top_level_api():
    """Issue 13: fpc_verify.sweep(...) and fpc_verify.falsify(...) (from fpc_verify.scale)."""
    import fpc_verify
    from fpc_verify import scale

    assert fpc_verify.sweep is scale.sweep and fpc_verify.falsify is scale.falsify
    assert fpc_verify.Counterexample is scale.Counterexample
    assert {"sweep", "falsify", "replay"} <= set(dir(fpc_verify))
