"""README's two opening commands are the ones CI and users run: keep them true."""

from __future__ import annotations

import re

from .conftest import ROOT


def _commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    return re.findall(r"```sh\n(.+?)\n```", text)[:2]


def test_readme_opens_with_two_commands():
    main_job, tests = _commands()
    assert main_job.startswith("pip install . && ")
    assert "pytest" in tests and tests.startswith("pip install '.[test]'")


def test_ci_runs_exactly_the_readme_test_command():
    _, tests = _commands()
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert tests in ci
