"""Smoke test of benchmarks/scaling.py with a budget too small for any stage: every stage of
the row must say it did not complete (never a hidden row), and the table is written."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parent.parent


def test_stages_over_budget_are_shown_not_hidden(tmp_path):
    out = tmp_path / "scaling.md"
    res = subprocess.run(
        [
            sys.executable,
            str(ROOT / "benchmarks" / "scaling.py"),
            "--robots",
            "scara",
            "--budget-scale",
            "1e-5",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    text = out.read_text()
    row = next(line for line in text.splitlines() if line.startswith("| scara |"))
    assert "(budget)" in row  # the model stage ran out of time ...
    assert row.count("not run") == 3  # ... so the later stages say they were not run
    assert "scara, model: did not complete within" in text
    assert "load average" in text
