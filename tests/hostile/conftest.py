"""Fixtures of the hostile-input suite: a shared copy of the robot files, the fork server, and
``hostile.run(...)``, which runs one case and checks the contract of issue 14.

Contract of every error case: the expected exit status (2 for bad input), exactly one line on
stderr starting ``error: ``, no traceback anywhere, nothing new in the case's directory (no
output or temporary file left behind), no canary file (no input ever runs code), and an answer
within the time limit under a 4 GiB address-space limit.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MEMORY = 4 << 30  # RLIMIT_AS of every case, bytes
TIMEOUT = 60.0  # seconds: the bound; a case that needs it fails anyway
#: text that would create CANARY in the case's directory if any input were ever evaluated
CANARY = "__import__('os').system('touch CANARY')"


def limit_memory() -> None:
    """``preexec_fn`` of the cases run as a fresh ``python -m fpc_verify``."""
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


@dataclass
class Result:
    rc: int
    stdout: str
    stderr: str
    elapsed: float
    timeout: bool

    @property
    def lines(self) -> list[str]:
        return [ln for ln in self.stderr.splitlines() if ln.strip()]


class Hostile:
    """Runs cases (through the fork server, or as a fresh interpreter) and checks them."""

    def __init__(self, base: Path, work: Path):
        self.base, self.work, self.n = base, work, 0
        self.server = subprocess.Popen(
            [sys.executable, str(Path(__file__).with_name("forkserver.py"))],
            cwd=ROOT,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=os.environ | {"PYTHONPATH": str(ROOT)},
        )
        ready = self.server.stdout.readline()
        assert json.loads(ready) == {"ready": True}, ready
        self.base_files = sorted(p.name for p in base.iterdir())

    def close(self) -> None:
        self.server.stdin.close()
        self.server.wait(timeout=30)

    def case_dir(self, files: dict | None = None) -> Path:
        """A fresh directory with the case's own input ``files`` (name -> text, bytes or a
        special: ``"<fifo>"``, ``"<loop>"`` (a symlink loop), ``"<devzero>"``, ``"<dir>"``)."""
        self.n += 1
        d = self.work / f"case{self.n:03d}"
        d.mkdir()
        for name, content in (files or {}).items():
            p = d / name
            if content == "<fifo>":
                os.mkfifo(p)
            elif content == "<loop>":
                os.symlink(p.name + ".b", p)
                os.symlink(p.name, d / (p.name + ".b"))
            elif content == "<devzero>":
                os.symlink("/dev/zero", p)
            elif content == "<dir>":
                p.mkdir()
            elif isinstance(content, bytes):
                p.write_bytes(content)
            else:
                p.write_text(content.replace("{base}", str(self.base)))
        return d

    def run(
        self,
        argv: list[str],
        files: dict | None = None,
        entry: str = "fpc-verify",
        fresh: bool = False,
        timeout: float = TIMEOUT,
        interrupt_after: float | None = None,
    ) -> tuple[Result, Path]:
        d = self.case_dir(files)
        argv = [a.replace("{base}", str(self.base)) for a in argv]
        out, err = self.work / f"out{self.n:03d}.txt", self.work / f"err{self.n:03d}.txt"
        t0 = time.monotonic()
        if fresh:  # a real interpreter: the console script as a user runs it
            cmd = [sys.executable, "-m", "fpc_verify", *argv]
            if entry == "certify-gains":
                cmd = [
                    sys.executable,
                    "-c",
                    "from fpc_verify.cli import run_certify_gains as r; r()",
                ]
                cmd += argv
            try:
                p = subprocess.run(
                    cmd,
                    cwd=d,
                    capture_output=True,
                    text=True,
                    timeout=timeout,
                    preexec_fn=limit_memory,
                    env=os.environ | {"PYTHONPATH": str(ROOT)},
                    stdin=subprocess.DEVNULL,
                )
                res = Result(p.returncode, p.stdout, p.stderr, time.monotonic() - t0, False)
            except subprocess.TimeoutExpired:
                res = Result(-9, "", "", time.monotonic() - t0, True)
        else:
            req = {
                "argv": argv,
                "entry": entry,
                "cwd": str(d),
                "stdout": str(out),
                "stderr": str(err),
                "timeout": timeout,
                "memory": MEMORY,
                "interrupt_after": interrupt_after,
            }
            self.server.stdin.write(json.dumps(req) + "\n")
            self.server.stdin.flush()
            reply = json.loads(self.server.stdout.readline())
            res = Result(
                reply["rc"],
                out.read_text(errors="replace") if out.exists() else "",
                err.read_text(errors="replace") if err.exists() else "",
                reply["elapsed"],
                reply["timeout"],
            )
        return res, d

    def check(
        self,
        argv: list[str],
        files: dict | None = None,
        expect: int | tuple[int, ...] = 2,
        contains: str | tuple[str, ...] = (),
        entry: str = "fpc-verify",
        fresh: bool = False,
        timeout: float = TIMEOUT,
        interrupt_after: float | None = None,
    ) -> Result:
        """Run one case and assert the contract; returns the result for further checks."""
        before = set((files or {}).keys())
        res, d = self.run(argv, files, entry, fresh, timeout, interrupt_after)
        shown = f"argv={[a[:80] for a in argv]} rc={res.rc} stderr={res.stderr[-600:]!r}"
        assert not res.timeout, f"no answer within {timeout} s: {shown}"
        expected = (expect,) if isinstance(expect, int) else expect
        assert res.rc in expected, shown
        assert "Traceback" not in res.stderr + res.stdout, shown
        assert not (d / "CANARY").exists() and not (ROOT / "CANARY").exists(), "code ran!"
        inputs = []
        for name in before:
            inputs += [name, name + ".b"] if files[name] == "<loop>" else [name]
        left = sorted(p.name for p in d.iterdir())
        assert left == sorted(inputs), f"files left behind: {left}; {shown}"
        assert sorted(p.name for p in self.base.iterdir()) == self.base_files, shown
        if res.rc not in (0, 1):
            assert len(res.lines) == 1, f"expected one stderr line: {shown}"
            assert res.lines[0].startswith("error: "), shown
            assert res.rc != 3 or res.lines[0].startswith("error: internal: "), shown
            assert len(res.lines[0]) <= 400, f"error line too long ({len(res.lines[0])}): {shown}"
        for text in (contains,) if isinstance(contains, str) else contains:
            assert text in res.stderr, f"{text!r} not in stderr: {shown}"
        return res


@pytest.fixture(scope="session")
def hostile(tmp_path_factory):
    base = tmp_path_factory.mktemp("hostile_base")
    for f in (ROOT / "robots").glob("*.toml"):
        shutil.copy(f, base / f.name)
    h = Hostile(base, tmp_path_factory.mktemp("hostile_cases"))
    yield h
    h.close()
