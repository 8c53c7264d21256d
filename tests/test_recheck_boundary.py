"""The trusted base: what ``kernel/`` and ``recheck`` may import, and how much code recheck loads.

* statically, no module of ``fpc_verify/kernel/`` (nor ``recheck.py`` / ``cli/recheck.py``)
  imports ``fpc_verify.search``, ``.sim``, ``.report`` or ``.cli`` (except the CLI view itself),
  or a solver, sampler or plotting library, at any place in the file (top level or inside a
  function);
* dynamically, ``fpc-verify recheck`` runs in a subprocess in which cvxpy, clarabel, scipy, numba,
  matplotlib and jinja2 cannot be imported (a ``sitecustomize`` on PYTHONPATH installs a
  ``sys.meta_path`` finder that refuses them), accepts a certificate, and the package code it
  loads is counted: every ``fpc_verify.*`` module in ``sys.modules`` except the CLI view
  (``fpc_verify.cli`` dispatch and ``fpc_verify.cli.recheck``, which parse arguments and print;
  they decide nothing), i.e. what ``fpc_verify.recheck.recheck`` loads.

How it is counted (the lead's decision, issue 10): the target "at most 4,000 lines of package
code" is measured in CODE lines, cloc's definition: no blank lines, no comment lines, no
docstring lines (``code_only`` below), because those are not code a certificate rests on.
Physical lines are printed too and ratcheted as a second budget. Both budgets are the measured
value plus a small margin, so the trusted base cannot grow unnoticed.

The target is asserted on the SCARA spring certificate (the one :func:`certificate` builds):
it is the paper's own example and the certificate that exercises every step of a recheck
(constants and their witnesses, eps and the SDP's Sylvester check, the equilibrium's Krawczyk
box, all conditions, Proposition 1 and the end-to-end statement 1'). The wall-frame certificate
(robots/scara_wall.toml: Proposition 1'' instead of 1', a plane) and the UR5 spring certificate
(robots/ur5_3_spring.toml: a URDF robot, 3 joints, the serial-chain model) load more, lazily,
for what only they need; their counts are printed and held to their own budgets.

The target is met (3,929 code lines since the fifth session):
:func:`test_spring_recheck_within_the_target` asserts it.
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
#: Code lines (cloc's "code") of package code a recheck may load: issue 10's target.
TARGET = 4000
#: (code lines, physical lines) a recheck may load, per certificate: measured + a small margin.
#: Issue 10's first cut (kernel/gsf.py instead of the whole saturation checker,
#: paper/certificate.py split from certify.py, ...) brought the spring recheck to 7,051
#: physical lines; the statements of issue 11 added about 1,100 (8,248 physical = 5,795 code).
#: This round moved out of the loaded modules what an accepted recheck never executes: the
#: certificate writer (certificate_file.py), the wording of a rejected file
#: (recheck_errors.py), the --set/--workspace parsing and wall-frame gain names
#: (model/scenario_input.py), C/Jdot/the task model (3)/the numeric evaluators
#: (model/symbolic.py; model/joint.py holds (1)), the world-frame and failure parts of the
#: statements, the statement's failure sentences, the wall frame of the level sets, the
#: searches of the end-to-end statement (paper/end_to_end_search.py), the bisection choice of
#: lower_bound (kernel/split.py) and of the search (search/quality.py, search/sos_basis.py),
#: the DH/URDF branch of the robot loader (model/chain.chain_parts); and merged what repeated
#: (ten-field Condition and SdpResult constructors, two readers of a term's saturations, two
#: JSON readers). Spring: 5,795 -> 4,865 code lines, 8,248 -> 7,089 physical (4,869 and 7,100 after
#: the constants of kernel.arb were rounded at a fixed precision).
#: The fifth session (two rounds of three helpers, one per group: kernel, model, paper +
#: recheck) cut by deleting dead code, merging repeats (one Sylvester test, one evaluator table
#: per model, one sub-table reader with its keys, ...), simpler code for the same balls, and
#: moving what only the search, the step engine or some certificate kinds need into modules
#: loaded only then (kernel/velocity.py, periodic.py, steps.py, arb_nonsmooth.py, model/plane.py,
#: paper/plane.py, paper/corrections.py, ...): spring 4,869 -> 3,929 code lines (7,100 -> 5,967
#: physical), wall 5,093 -> 4,165, UR5 5,723 -> 4,794.
BUDGETS = {"spring": (3960, 6010), "wall": (4200, 6350), "ur5": (4830, 7210)}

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


def _written(tmp_path_factory, scenario: str, *files: str):
    """A certificate as ``certify-gains SCENARIO --out`` writes it, on copies of the files."""
    import shutil

    from fpc_verify.cli import certify_gains

    d = tmp_path_factory.mktemp(scenario.split(".")[0])
    for name in (scenario, *files):
        shutil.copy(ROBOTS / name, d / name)
    path = d / "cert.json"
    assert certify_gains([str(d / scenario), "--samples", "300", "--out", str(path)]) in (0, 1)
    return path


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    d = tmp_path_factory.mktemp("site")
    (d / "sitecustomize.py").write_text(BLOCKER.format(banned=BANNED))
    return d


def _measure(path: Path, site: Path) -> dict:
    """Recheck ``path`` in a subprocess without solvers; what it loaded, in code/physical lines."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(site), str(PKG.parent), env.get("PYTHONPATH", "")])
    # the blocker works: scipy cannot be imported in such a process
    r = subprocess.run([sys.executable, "-c", "import scipy"], env=env, capture_output=True)
    assert r.returncode != 0 and b"blocked" in r.stderr
    code = PROBE.format(banned=BANNED, untrusted=UNTRUSTED)
    r = subprocess.run(
        [sys.executable, "-c", code, str(path)],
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
    res["total"], res["only"] = sum(res["lines"].values()), sum(res["code_only"].values())
    res["top"] = sorted(res["code_only"].items(), key=lambda kv: -kv[1])[:8]
    return res


def _within_budget(kind: str, res: dict) -> None:
    code_budget, phys_budget = BUDGETS[kind]
    only, total = res["only"], res["total"]
    print(f"{kind}: recheck loads {only} code lines ({total} physical) of package code")
    assert only <= code_budget, f"{kind}: {only} code lines > {code_budget}; largest {res['top']}"
    assert total <= phys_budget, f"{kind}: {total} physical lines > {phys_budget}"


@pytest.fixture(scope="module")
def spring_measured(certificate, site):
    return _measure(certificate, site)


def test_recheck_without_solvers_and_within_the_line_budget(spring_measured):
    _within_budget("spring", spring_measured)


def test_spring_recheck_within_the_target(spring_measured):
    assert spring_measured["only"] <= TARGET, f"{spring_measured['only']} code lines"


def test_wall_frame_recheck_within_its_budget(tmp_path_factory, site):
    _within_budget(
        "wall", _measure(_written(tmp_path_factory, "scara_wall.toml", "scara.toml"), site)
    )


def test_ur5_spring_recheck_within_its_budget(tmp_path_factory, site):
    path = _written(tmp_path_factory, "ur5_3_spring.toml", "ur5_3.toml", "ur5.urdf")
    _within_budget("ur5", _measure(path, site))
