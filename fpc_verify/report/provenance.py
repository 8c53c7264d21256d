"""Provenance of a report: tool version, input hashes, date, the reproducing command, and the
guarantee that no path of this machine leaks into the report except the inputs the user gave.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import os
import re
import shlex
import site
import sys
import sysconfig
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from fpc_verify import __version__
from fpc_verify.model.tomlio import read_toml

REDACTED = "<path>"


def sha256_of(path: str | Path) -> str | None:
    """Hex sha256 of the file's bytes, or None if it cannot be read."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def report_date() -> str:
    """UTC date of the report; ``SOURCE_DATE_EPOCH`` (reproducible builds) wins if set."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch and epoch.isdigit():
        when = _dt.datetime.fromtimestamp(int(epoch), tz=_dt.UTC)
    else:
        when = _dt.datetime.now(tz=_dt.UTC)
    return when.strftime("%Y-%m-%d %H:%M:%S UTC")


def _leaves(d: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(d, dict):
        out = {}
        for k, v in d.items():
            out |= _leaves(v, f"{prefix}{k}.")
        return out
    return {prefix[:-1]: d}


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    return repr(v)


def overrides(scenario) -> list[str]:
    """``key=value`` assignments that turn the scenario file into the scenario used.

    Found by comparing the file with ``scenario.raw`` (which has ``--set`` / ``--workspace``
    applied), so the reproducing command is right however the scenario was changed.
    """
    try:
        on_disk = _leaves(read_toml(scenario.source))
    except Exception:  # noqa: BLE001 - a vanished file: nothing to compare, say nothing
        return []
    used = _leaves(scenario.raw)
    out = []
    for key, val in used.items():
        if key not in on_disk or on_disk[key] != val:
            out.append(f"{key}={_toml_value(val)}")
    # a key removed by an override of its table (e.g. --workspace): restate that table
    for key in on_disk:
        if key not in used:
            table = key.rsplit(".", 1)[0]
            out.append(f"{table}={_toml_value(_table(scenario.raw, table))}")
    return sorted(set(out))


def _table(d: dict, dotted: str) -> Any:
    for part in dotted.split("."):
        d = d.get(part, {}) if isinstance(d, dict) else {}
    return d


def reproducing_command(
    scenario, output: str | None, argv: Sequence[str] | None, options: Sequence[str] = ()
) -> str:
    """The shell command that reproduces the report.

    ``argv`` (program name first, as the user typed it) wins; the program's directory is
    dropped so no install path appears. Otherwise the equivalent ``fpc-verify report`` command
    is built: the scenario path as given, every override as ``--set``, then ``options``.
    """
    if argv:
        words = [os.path.basename(str(argv[0])), *map(str, argv[1:])]
        return shlex.join(words)
    words = ["fpc-verify", "report", scenario.source]
    if output is not None:
        words += ["-o", str(output)]
    for item in overrides(scenario):
        words += ["--set", item]
    words += list(options)
    return shlex.join(words)


def dependency_versions() -> dict[str, str]:
    """Versions of the libraries a result depends on (those importable here)."""
    from importlib import metadata

    out = {"python": ".".join(map(str, sys.version_info[:3]))}
    for dist in ("sympy", "numpy", "scipy", "python-flint", "cvxpy", "clarabel", "numba", "jinja2"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            continue
    return out


def provenance(
    scenario, output: str | None, argv: Sequence[str] | None, options: Sequence[str] = ()
) -> dict:
    """The provenance block of the report data (see :func:`reproducing_command`)."""
    inputs = [
        {"role": "scenario", "path": scenario.source, "sha256": sha256_of(scenario.source)},
        {
            "role": "robot",
            "path": scenario.robot.source,
            "sha256": sha256_of(scenario.robot.source),
        },
    ]
    return {
        "tool": "fpc-verify",
        "version": __version__,
        "date": report_date(),
        "inputs": inputs,
        "overrides": overrides(scenario),
        "command": reproducing_command(scenario, output, argv, options),
        "dependencies": dependency_versions(),
    }


# ----------------------------------------------------------------------------- path hygiene


def machine_paths() -> list[str]:
    """Absolute paths of this machine that must never appear in a report."""
    import fpc_verify

    cands = [
        tempfile.gettempdir(),
        os.path.expanduser("~"),
        os.getcwd(),
        str(Path(fpc_verify.__file__).resolve().parent.parent),
        sys.prefix,
        sys.exec_prefix,
        sys.base_prefix,
        *site.getsitepackages(),
        site.getusersitepackages(),
        *(sysconfig.get_paths().values()),
    ]
    out = []
    for c in cands:
        if not c or not os.path.isabs(c) or c == os.sep:
            continue
        for p in {c, str(Path(c).resolve())}:
            if p not in out and p != os.sep:
                out.append(p)
    # longest first, so /usr/lib/python3/site-packages goes before /usr
    return sorted(out, key=len, reverse=True)


def redact(data: Any, allowed: Sequence[str], forbidden: Sequence[str] | None = None) -> Any:
    """A copy of ``data`` with every machine path replaced by ``<path>``.

    Strings in ``allowed`` (the input paths exactly as the user gave them) are kept verbatim,
    even when they are absolute.
    """
    forbidden = machine_paths() if forbidden is None else list(forbidden)
    if not forbidden:
        return data
    # a prefix counts only as a whole path component: not inside a word or a longer path
    pattern = re.compile(
        r"(?<![\w./-])(?:"
        + "|".join(re.escape(p) for p in forbidden)
        + r")(?:/[^\s'\"<>(),;:]*|(?![\w.-]))"
    )
    keep = sorted({a for a in allowed if a}, key=len, reverse=True)

    def clean(s: str) -> str:
        parts = [s]
        for a in keep:  # split around allowed paths, clean only the rest
            parts = [q for p in parts for q in _split_keep(p, a)]
        return "".join(p if p in keep else pattern.sub(REDACTED, p) for p in parts)

    def walk(o: Any) -> Any:
        if isinstance(o, str):
            return clean(o)
        if isinstance(o, dict):
            return {k: walk(v) for k, v in o.items()}
        if isinstance(o, list | tuple):
            return [walk(v) for v in o]
        return o

    return walk(data)


def _split_keep(s: str, sep: str) -> list[str]:
    if s == sep or sep not in s:
        return [s]
    pieces = s.split(sep)
    out = []
    for i, p in enumerate(pieces):
        if i:
            out.append(sep)
        if p:
            out.append(p)
    return out
