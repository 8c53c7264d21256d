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
from functools import partial
from pathlib import Path
from typing import Any

from fpc_verify.errors import InputError
from fpc_verify.limits import clip, exceeded, limit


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
    flags = getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        with open(path, "rb", opener=lambda p, f: os.open(p, f | flags)) as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):  # replaced between stat and open
                raise InputError(src, what, "cannot read: not a regular file")
            data = fh.read(size_limit + 1)
    except OSError as exc:
        raise InputError(src, what, f"cannot read: {_reason(exc)}") from None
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


def check_nesting(value: Any, source: str, field: str = "") -> None:
    """Parsed data nested at most ``max_nesting`` lists/dicts deep (computed without recursion;
    a deeper value is reported as nested at most ``max_nesting + 2`` levels deep)."""
    depth, stack = 0, [(value, 1)]
    while stack and depth <= limit("max_nesting") + 1:
        v, d = stack.pop()
        if isinstance(v, dict | list):
            depth = max(depth, d)
            stack.extend((c, d + 1) for c in (v.values() if isinstance(v, dict) else v))
    if depth > limit("max_nesting"):
        raise exceeded(source, field, f"nested {depth} levels deep", "max_nesting")


def parse_limited(text: str, source: str, field: str, kind: str, loads) -> Any:
    """``loads(text)`` (TOML or JSON, ``kind``) once the digit runs and the bracket depth are
    within limits; a parse error is one line ``malformed KIND: ...``."""
    # No run of digits longer than max_literal_digits before the parser converts a literal to
    # int (Python refuses more than 4300 digits with a ValueError; below that, a huge int would
    # overflow float() later).
    n = int(limit("max_literal_digits"))
    for m in re.finditer(rf"\d[\d_]{{{n},}}", text):
        digits = m.group(0).replace("_", "")
        if len(digits) > n:
            line = text.count("\n", 0, m.start()) + 1
            raise exceeded(
                source, f"line {line}", f"a number with {len(digits)} digits", "max_literal_digits"
            )
    # Brackets nested beyond max_nesting are refused before a recursive parser sees them.
    # Brackets inside strings count as well, so a valid file is refused only if its strings hold
    # more than max_nesting unclosed brackets (expressions use parentheses, never brackets).
    depth = 0
    for ch in text:
        if ch in "[{":
            depth += 1
            if depth > limit("max_nesting"):
                raise exceeded(source, field, "brackets nest too deep", "max_nesting")
        elif ch in "]}":
            depth = max(depth - 1, 0)
    try:
        return loads(text)
    except (ValueError, RecursionError, OverflowError) as exc:  # also: a literal too large
        raise InputError(source, field, f"malformed {kind}: {clip(str(exc), 120)}") from None


def _reject_constant(name: str):
    raise ValueError(f"{name} is not a number in JSON")


def read_json_limited(
    path: str | Path, limit_name: str = "max_certificate_bytes", what: str = "", nan: bool = False
) -> Any:
    """Parse a JSON file with the limits above: size, regular file, UTF-8, digits, nesting.

    ``NaN``/``Infinity`` (which Python's ``json`` accepts) are refused: JSON has no such values;
    with ``nan`` they are read as floats, for a caller that names the field holding one.
    """
    text = read_text_limited(path, limit_name, what)
    constant = None if nan else _reject_constant
    return parse_limited(
        text, str(path), what, "JSON", partial(json.loads, parse_constant=constant)
    )
