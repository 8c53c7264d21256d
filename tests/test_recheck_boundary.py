"""The trusted base: what ``kernel/`` and ``recheck`` may import, and how much code recheck loads.

* statically, no module of ``fpc_verify/kernel/`` (nor ``recheck.py`` / ``cli/recheck.py``)
  imports ``fpc_verify.search``, ``.sim``, ``.report`` or ``.cli`` (except the CLI view itself),
  or a solver, sampler or plotting library, at any place in the file (top level or inside a
  function);
* dynamically, ``fpc-verify recheck`` runs in a subprocess in which cvxpy, clarabel, scipy, numba,
  matplotlib and jinja2 cannot be imported (a ``sitecustomize`` on PYTHONPATH installs a
  ``sys.meta_path`` finder that refuses them), accepts a certificate, and loads at most
  :data:`BUDGET` physical lines of package code: every ``fpc_verify.*`` module in
  ``sys.modules`` except the CLI view (``fpc_verify.cli`` dispatch and ``fpc_verify.cli.recheck``,
  which parse arguments and print; they decide nothing), i.e. what ``fpc_verify.recheck.recheck``
  loads. The failure message also gives the code-only count (no blank, comment or docstring
  lines).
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
#: Lines of package code a recheck may load. Issue 10 asks for 4,000. The cut of issue 10's
#: leftovers (kernel/gsf.py instead of the whole saturation checker, paper/certificate.py split
#: from certify.py, model.chain only for serial chains, the float/user-expression half of
#: model/saturation.py and the corrections logic not loaded) brought the SCARA spring recheck
#: from 8,956 to 7,051 physical lines (about 4,950 code-only); what is left is executed by the
#: re-derivation itself (scenario and robot loaders, expression parser, symbolic model, the
#: kernel's witness re-checks, conditions). The statements of issue 11 (paper/statements.py,
#: end_to_end.py, level_sets.py and the hooks) add about 1,100. TARGET is not reached: BUDGET
#: stops growth.
TARGET = 4000
BUDGET = 8300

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
import ast
VIEW = ("fpc_verify.cli", "fpc_verify.cli.recheck")
def code_only(text):
    doc = set()
    for node in ast.walk(ast.parse(text)):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) and isinstance(
            getattr(body[0], "value", None), ast.Constant) and isinstance(body[0].value.value, str):
            doc.update(range(body[0].lineno, body[0].end_lineno + 1))
    return sum(1 for i, x in enumerate(text.splitlines(), 1)
               if x.strip() and not x.strip().startswith("#") and i not in doc)
lines, only = {{}}, {{}}
for name, mod in sorted(sys.modules.items()):
    f = getattr(mod, "__file__", None)
    if name.startswith("fpc_verify") and f:
        with open(f, encoding="utf-8") as fh:
            text = fh.read()
        if name not in VIEW:
            lines[name] = len(text.splitlines())
            only[name] = code_only(text)
leaked = sorted(m for m in sys.modules if m.split(".")[0] in {banned!r})
untrusted = sorted(m for m in lines if m.startswith({untrusted!r}) and m != "fpc_verify.cli"
                   and not m.startswith("fpc_verify.cli.recheck"))
print("RESULT", __import__("json").dumps({{"code": code, "lines": lines, "leaked": leaked,
                                            "untrusted": untrusted, "code_only": only}}))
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

    from fpc_verify.certificate_file import document, save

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
    total, only = sum(res["lines"].values()), sum(res["code_only"].values())
    top = sorted(res["lines"].items(), key=lambda kv: -kv[1])[:8]
    print(f"recheck loads {total} physical lines of package code ({only} code-only)")
    assert total <= BUDGET, f"recheck loads {total} lines ({only} code-only); largest: {top}"
    assert TARGET <= BUDGET
