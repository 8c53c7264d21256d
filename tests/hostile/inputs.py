"""Builders of hostile robot and scenario files: the bundled SCARA files with one field changed."""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCARA = (ROOT / "robots" / "scara.toml").read_text()
SCENARIO = (ROOT / "robots" / "scara_experiment.toml").read_text()
#: a scenario's robot line pointing at the shared copy in the session's base directory
ROBOT_LINE = 'robot = "scara.toml"'


def toml_str(text: str) -> str:
    """A TOML basic string (JSON's escapes are TOML's)."""
    return json.dumps(text)


def robot(*pairs: str) -> str:
    """The SCARA robot file with ``old, new`` replacements (each ``old`` must occur)."""
    text = SCARA
    for old, new in zip(pairs[::2], pairs[1::2], strict=True):
        assert old in text, f"fixture bug: {old!r}"
        text = text.replace(old, new, 1)
    return text


def robot_h00(expr: str) -> str:
    """The SCARA robot with ``H[0][0]`` (``rho1``) replaced by ``expr``."""
    return robot('H = [["rho1",', f"H = [[{toml_str(expr)},")


def scenario(*pairs: str, robot_path: str | None = "{base}/scara.toml") -> str:
    """The SCARA experiment scenario with replacements; its robot is the shared copy (or
    ``robot_path``, e.g. a file of the case's own)."""
    text = SCENARIO
    for old, new in zip(pairs[::2], pairs[1::2], strict=True):
        assert old in text, f"fixture bug: {old!r}"
        text = text.replace(old, new, 1)
    if robot_path is not None:
        text = text.replace(ROBOT_LINE, f"robot = {toml_str(robot_path)}", 1)
    return text


def nested(depth: int, inner: str = "1") -> str:
    return "[" * depth + inner + "]" * depth
