"""The parts of the scenario loader that only some inputs need.

``--set section.key=value`` overrides, ``--workspace`` strings, integer options (``--samples``),
the blame of an error on the command-line option it came from, and wall-frame gains written by
axis name. Imported by
:func:`fpc_verify.model.scenario.load_scenario` only when such an input is given, so that the
loader a recheck of a plain certificate runs stays small.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from fpc_verify.errors import InputError
from fpc_verify.limits import clip, exceeded, limit
from fpc_verify.model.tomlio import _loads, check_number


def check_count(value: int, source: str, field: str, name: str, lo: int = 1) -> int:
    """An integer option such as ``--samples``: ``lo <= value <= limit``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(source, field, f"expected an integer, got {type(value).__name__}")
    if value < lo:
        raise InputError(source, field, f"must be an integer >= {lo}, got {value}")
    if value > limit(name):
        raise exceeded(source, field, f"{value} is too large", name)
    return value


def parse_value(text: str, source: str, field: str) -> Any:
    """A TOML value written on the command line (``[0.1, 0.1]``, ``2.5``, ``"deg"``).

    A bare word that is not valid TOML is taken as a string, so ``--set env.type=plane`` works.
    The same limits as for a file apply (``max_option_chars``, digits, nesting).
    """
    if len(text) > limit("max_option_chars"):
        raise exceeded(source, field, f"value has {len(text)} characters", "max_option_chars")
    if "\n" in text or "\r" in text:
        raise InputError(source, field, f"not a TOML value: {clip(text)!r}")
    try:
        return _loads(f"v = {text}", source, field)["v"]
    except InputError as exc:
        if "limit " in exc.problem:
            raise
        if text.replace("_", "").replace("-", "").isalnum():
            return text
        raise InputError(source, field, f"not a TOML value: {clip(text)!r}") from None


def _set_override(data: dict, assignment: str) -> str:
    """Apply one ``--set section.key=value``; returns the dotted key."""
    if len(assignment) > limit("max_option_chars"):
        raise exceeded(
            "command line", "--set", f"value has {len(assignment)} characters", "max_option_chars"
        )
    key, sep, text = assignment.partition("=")
    key = key.strip()
    if not sep or not key:
        raise InputError(
            "command line", "--set", f"expected section.key=value, got {clip(assignment)!r}"
        )
    parts = key.split(".")
    if not all(p.strip() for p in parts) or len(parts) > limit("max_nesting"):
        raise InputError("command line", "--set", f"not a dotted key: {clip(key)!r}")
    where = f"--set {clip(key, 60)}"
    node = data
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise InputError("command line", where, f"{clip(p, 40)!r} is not a table")
    node[parts[-1]] = parse_value(text.strip(), "command line", where)
    return key


_WS = re.compile(r"^\s*([A-Za-z_][A-Za-z_0-9]*)\s*=\s*([-+0-9.eE]+)\s*:\s*([-+0-9.eE]+)\s*$")


def _ws_number(text: str, item: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(
            "command line", "--workspace", f"not a number: {clip(text, 40)!r} in {clip(item)!r}"
        ) from None
    return check_number(v, "command line", "--workspace")


def parse_workspace(text: str, joints: list[str], types=None) -> dict[str, Any]:
    """``"q1=20:70,q2=-80:-30"`` (degrees; metres for prismatic joints) -> a ``[workspace]``."""
    if len(text) > limit("max_option_chars"):
        raise exceeded(
            "command line", "--workspace", f"value has {len(text)} characters", "max_option_chars"
        )
    box = {}
    for item in text.split(","):
        m = _WS.match(item)
        if not m:
            raise InputError(
                "command line", "--workspace", f"expected name=lo:hi, got {clip(item.strip())!r}"
            )
        name, lo, hi = m.group(1), _ws_number(m.group(2), item), _ws_number(m.group(3), item)
        if name not in joints:
            raise InputError("command line", "--workspace", f"unknown joint {clip(name, 40)!r}")
        if name in box:
            raise InputError("command line", "--workspace", f"joint {name} given twice")
        if not lo < hi:
            raise InputError(
                "command line",
                "--workspace",
                f"{name}: empty range: lower {lo:g} must be below upper {hi:g}",
            )
        box[name] = [lo, hi]
    missing = [j for j in joints if j not in box]
    if missing:
        raise InputError(
            "command line", "--workspace", f"no range for joint(s) {', '.join(missing)}"
        )
    if types is None or "prismatic" not in types:
        return {"unit": "deg", **box}
    return {"unit": ["deg" if t == "revolute" else "m" for t in types], **box}


def validate_with_options(
    data: dict, source: str, path: Path, overrides: list[str], workspace: str | None
):
    """:func:`fpc_verify.model.scenario.load_scenario` with ``--set`` overrides and/or a
    ``--workspace``: an error in a value that came from one of them blames that option."""
    from fpc_verify.model.scenario import _validate

    keys = [_set_override(data, item) for item in overrides]
    try:
        return _validate(data, source, path, workspace)
    except InputError as exc:
        raise _from_command_line(exc, source, keys, workspace is not None) from None


def _from_command_line(
    exc: InputError, source: str, keys: list[str], workspace: bool
) -> InputError:
    """Blame ``--set KEY`` (or ``--workspace``) for an error in a value that came from it."""
    if exc.source != source:
        return exc
    if workspace and (exc.field == "workspace" or exc.field.startswith("workspace.")):
        return InputError("command line", "--workspace", f"{exc.field}: {exc.problem}")
    for key in keys:
        if exc.field == key or exc.field.startswith((key + ".", key + "[")):
            return InputError("command line", f"--set {clip(exc.field, 60)}", exc.problem)
    for key in keys:  # a check on a whole table (e.g. steps = duration / sample_time)
        if exc.field and key.startswith(exc.field + "."):
            return InputError("command line", f"--set {clip(key, 60)}", exc.problem)
    return exc
