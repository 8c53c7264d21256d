"""Reading input files safely: regular files only, a size limit, UTF-8, bounded nesting.

Every file the tool reads (robot, scenario, certificate) goes through :func:`read_text_limited`:
it ``stat``s the path first (a symlink loop or a missing file is one error line), refuses
anything but a regular file (a FIFO would block, ``/dev/zero`` never ends), opens with
``O_NONBLOCK`` (a file swapped for a FIFO between ``stat`` and ``open`` cannot block either)
and reads at most ``limit + 1`` bytes, so a file that grows while being read is still refused.
"""

from __future__ import annotations

import errno
import json
import os
import re
import stat
from pathlib import Path
from typing import Any

from fpc_verify.errors import InputError
from fpc_verify.limits import exceeded, limit


def read_bytes_limited(
    path: str | Path, limit_name: str = "max_toml_bytes", what: str = ""
) -> bytes:
    """The bytes of a regular file of at most ``limit(limit_name)`` bytes.

    Parameters
    ----------
    path
        The file.
    limit_name
        ``"max_toml_bytes"`` (robot, scenario) or ``"max_certificate_bytes"``.
    what
        Field named in the error line (usually empty: the whole file is at fault).

    Raises
    ------
    InputError
        Missing, not a regular file, unreadable, or too large.
    """
    src = str(path)
    size_limit = int(limit(limit_name))
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise InputError(src, what, "no such file") from None
    except OSError as exc:
        raise InputError(src, what, f"cannot read: {_reason(exc)}") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(src, what, "cannot read: is a directory")
    if not stat.S_ISREG(st.st_mode):
        raise InputError(src, what, "cannot read: not a regular file (FIFO, device or socket)")
    if st.st_size > size_limit:
        raise exceeded(src, what, f"file has {st.st_size} bytes", limit_name)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise InputError(src, what, f"cannot read: {_reason(exc)}") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):  # replaced between stat and open
            raise InputError(src, what, "cannot read: not a regular file")
        with os.fdopen(fd, "rb", closefd=True) as fh:
            fd = -1
            data = fh.read(size_limit + 1)
    except OSError as exc:
        raise InputError(src, what, f"cannot read: {_reason(exc)}") from None
    finally:
        if fd >= 0:
            os.close(fd)
    if len(data) > size_limit:
        raise exceeded(src, what, "file is larger than allowed", limit_name)
    return data


def read_text_limited(path: str | Path, limit_name: str = "max_toml_bytes", what: str = "") -> str:
    """The text of a regular UTF-8 file of at most ``limit(limit_name)`` bytes
    (:func:`read_bytes_limited`, then UTF-8 without NUL bytes)."""
    src = str(path)
    data = read_bytes_limited(path, limit_name, what)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(src, what, f"not UTF-8 text (byte {exc.start})") from None
    if "\x00" in text:
        raise InputError(src, what, "not a text file (contains NUL bytes)")
    return text


def _reason(exc: OSError) -> str:
    if exc.errno == errno.ELOOP:
        return "too many levels of symbolic links"
    return exc.strerror or exc.__class__.__name__


def check_digit_runs(text: str, source: str) -> None:
    """No run of digits longer than ``max_literal_digits`` anywhere in a file's text.

    Run before a TOML/JSON parser converts a literal to ``int`` (Python refuses more than 4300
    digits with a ValueError; below that, a huge int would overflow ``float()`` later).
    """
    n = int(limit("max_literal_digits"))
    for m in re.finditer(rf"\d[\d_]{{{n},}}", text):
        digits = m.group(0).replace("_", "")
        if len(digits) > n:
            line = text.count("\n", 0, m.start()) + 1
            raise exceeded(
                source, f"line {line}", f"a number with {len(digits)} digits", "max_literal_digits"
            )


def nesting_depth(value: Any) -> int:
    """Depth of nested lists/dicts, computed without recursion."""
    depth, stack = 0, [(value, 1)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, dict | list):
            depth = max(depth, d)
            if d > limit("max_nesting") + 1:
                return d
            stack.extend((c, d + 1) for c in (v.values() if isinstance(v, dict) else v))
    return depth


def check_nesting(value: Any, source: str, field: str = "") -> None:
    d = nesting_depth(value)
    if d > limit("max_nesting"):
        raise exceeded(source, field, f"nested {d} levels deep", "max_nesting")


def _bracket_depth(text: str) -> int:
    """Upper bound of the nesting of ``[``/``{`` (brackets inside strings count too: a bound)."""
    depth = best = 0
    for ch in text:
        if ch in "[{":
            depth += 1
            best = max(best, depth)
        elif ch in "]}":
            depth = max(depth - 1, 0)
    return best


def check_bracket_depth(text: str, source: str, field: str = "") -> None:
    """Refuse text whose brackets nest beyond ``max_nesting`` before a recursive parser sees it.

    Brackets inside strings count as well, so a valid file is refused only if its strings hold
    more than ``max_nesting`` unclosed brackets (expressions use parentheses, never brackets).
    """
    if len(text) > 0 and _bracket_depth(text) > limit("max_nesting"):
        raise exceeded(source, field, "brackets nest too deep", "max_nesting")


def _reject_constant(name: str):
    raise ValueError(f"{name} is not a number in JSON")


def read_json_limited(
    path: str | Path, limit_name: str = "max_certificate_bytes", what: str = "", nan: bool = False
) -> Any:
    """Parse a JSON file with the limits above: size, regular file, UTF-8, digits, nesting.

    ``NaN``/``Infinity`` (which Python's ``json`` accepts) are refused: JSON has no such values;
    with ``nan`` they are read as floats, for a caller that names the field holding one.
    """
    src = str(path)
    text = read_text_limited(path, limit_name, what)
    check_digit_runs(text, src)
    check_bracket_depth(text, src, what)
    try:
        doc = json.loads(text, parse_constant=None if nan else _reject_constant)
    except (ValueError, RecursionError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else exc.__class__.__name__
        raise InputError(src, what, f"malformed JSON: {msg[:120]}") from None
    return doc
