"""The trusted base: what ``kernel/`` and ``recheck`` may import, and how much code recheck loads.

* statically, no module of ``fpc_verify/kernel/`` (nor ``recheck.py`` / ``cli/recheck.py``)
  imports ``fpc_verify.search``, ``.sim``, ``.report`` or ``.cli`` (except the CLI view itself),
  or a solver, sampler or plotting library, at any place in the file (top level or inside a
  function);
* dynamically, ``fpc-verify recheck`` runs in a subprocess in which cvxpy, clarabel, scipy, numba,
  matplotlib and jinja2 cannot be imported (a ``sitecustomize`` on PYTHONPATH installs a
  ``sys.meta_path`` finder that refuses them), accepts a certificate, and loads at most
  :data:`BUDGET` lines of package code (every ``fpc_verify.*`` module in ``sys.modules``).
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import ROBOTS

PKG = ROBOTS.parent / "fpc_verify"
BANNED = ("cvxpy", "clarabel", "scipy", "numba", "matplotlib", "jinja2")
UNTRUSTED = ("fpc_verify.search", "fpc_verify.sim", "fpc_verify.report", "fpc_verify.cli")
#: Lines of package code a recheck may load. Issue 10 asks for 4,000; today's trusted base is
#: larger (docs/certificate.md, "Trusted base"): this bound stops it from growing while it is
#: cut down (the saturation checker and the model loaders are the largest parts). The input
#: limits of issue 14, the serial-chain model of issue 12 and the corrections table brought it
#: from 7,609 to about 9,234 lines when they were merged.
#: The statements of issue 11 (paper/statements.py 440, end_to_end.py 307, level_sets.py 367
#: lines, and 17 net lines of hooks in certify.py and recheck.py) added 1,131 lines to a base
#: that already loaded 9,310 (10 over the 9,300 above) when they were added.
TARGET = 4000
BUDGET = 10441

BLOCKER = """
import importlib.abc, sys
BANNED = {banned!r}
class _Refuse(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BANNED:
            raise ImportError(f"{{name}} is blocked for this test")
        return None
sys.meta_path.insert(0, _Refuse())
"""

PROBE = """
import sys
from fpc_verify.cli import main
code = main(["recheck", sys.argv[1]])
lines = {{}}
for name, mod in sorted(sys.modules.items()):
    f = getattr(mod, "__file__", None)
    if name.startswith("fpc_verify") and f:
        with open(f, encoding="utf-8") as fh:
            lines[name] = sum(1 for _ in fh)
leaked = sorted(m for m in sys.modules if m.split(".")[0] in {banned!r})
untrusted = sorted(m for m in lines if m.startswith({untrusted!r}) and m != "fpc_verify.cli"
                   and not m.startswith("fpc_verify.cli.recheck"))
print("RESULT", __import__("json").dumps({{"code": code, "lines": lines, "leaked": leaked,
                                            "untrusted": untrusted}}))
"""


def _imports(path: Path, root: Path = PKG.parent) -> list[str]:
    """Every module name a file imports, anywhere in it (relative imports resolved)."""
    tree = ast.parse(path.read_text(), str(path))
    pkg = ".".join(path.relative_to(root).with_suffix("").parts[:-1])
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = pkg.split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            out.append(base)
            out += [f"{base}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Call) and getattr(node.func, "id", "") == "__import__":
            out += [a.value for a in node.args if isinstance(a, ast.Constant)]
    return out


TRUSTED_FILES = sorted((PKG / "kernel").glob("*.py")) + [PKG / "recheck.py"]


@pytest.mark.parametrize("path", TRUSTED_FILES, ids=lambda p: p.name)
def test_trusted_files_import_no_solver_and_no_untrusted_code(path):
    bad = [
        m
        for m in _imports(path)
        if m.split(".")[0] in BANNED or any(m == u or m.startswith(u + ".") for u in UNTRUSTED)
    ]
    assert bad == [], f"{path.name} imports {bad}"


def test_the_cli_view_of_recheck_imports_only_recheck():
    mods = [m for m in _imports(PKG / "cli" / "recheck.py") if m.startswith("fpc_verify")]
    assert all(m.startswith("fpc_verify.recheck") for m in mods), mods


def test_static_check_would_see_a_banned_import(tmp_path):
    """The checker itself can fail: imports inside a function, relative or absolute, are found."""
    probe = tmp_path / "fpc_verify" / "kernel" / "probe.py"
    probe.parent.mkdir(parents=True)
    probe.write_text("def f():\n    from ..search import sdp\n    import scipy.linalg\n")
    found = _imports(probe, tmp_path)
    assert "fpc_verify.search.sdp" in found and "scipy.linalg" in found


@pytest.fixture(scope="module")
def certificate(tmp_path_factory):
    import shutil

    from fpc_verify.recheck import document, save

    from .test_certify import SPRING, run

    d = tmp_path_factory.mktemp("boundary")
    for name in ("scara_spring.toml", "scara.toml"):
        shutil.copy(SPRING.parent / name, d / name)
    sc, cert, *_ = run(d / "scara_spring.toml")
    from fpc_verify.paper.statements import attach_statements

    attach_statements(cert, sc)  # so that recheck also re-verifies the statements (issue 11)
    path = d / "cert.json"
    save(document(cert, sc), path)
    return path


def test_recheck_without_solvers_and_within_the_line_budget(certificate, tmp_path):
    site = tmp_path / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(BLOCKER.format(banned=BANNED))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(site), str(PKG.parent), env.get("PYTHONPATH", "")])
    code = PROBE.format(banned=BANNED, untrusted=UNTRUSTED)
    # the blocker works: scipy cannot be imported in such a process
    r = subprocess.run([sys.executable, "-c", "import scipy"], env=env, capture_output=True)
    assert r.returncode != 0 and b"blocked" in r.stderr
    r = subprocess.run(
        [sys.executable, "-c", code, str(certificate)],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    line = next((x for x in r.stdout.splitlines() if x.startswith("RESULT ")), None)
    assert line is not None, r.stdout + r.stderr
    res = json.loads(line[len("RESULT ") :])
    assert res["code"] == 0, r.stdout + r.stderr
    assert res["leaked"] == []
    assert res["untrusted"] == []
    total = sum(res["lines"].values())
    top = sorted(res["lines"].items(), key=lambda kv: -kv[1])[:8]
    assert total <= BUDGET, f"recheck loads {total} lines of package code; largest: {top}"
    assert TARGET <= BUDGET
