"""Text-output helpers shared by the CLIs: short paths, and lines that never cut a verdict.

A line of a table is a *fixed* part (ids, statuses, verdicts, numbers) and a *free* part
(evidence in words). Only the free part may be shortened, and only to the width left after the
fixed part; when the fixed part alone is wider than the terminal, the line is longer than the
terminal rather than cut. File paths are shown relative to the current directory (or as the
file name when that is shorter); the JSON outputs keep the full paths.
"""

from __future__ import annotations

import os
import re
import textwrap

#: An absolute or relative path to a file with an extension (what robot and scenario sources are).
_PATH = re.compile(r"(?<![\w.])(?:/|\.{1,2}/|[\w.-]+/)[\w./+-]*[\w-]\.\w{1,5}(?![\w/])")

#: Evidence is never cut shorter than this, even on a narrow terminal.
MIN_FREE = 24


def short_path(path: str) -> str:
    """``path`` relative to the current directory when it lies below it, else its file name."""
    try:
        rel = os.path.relpath(path)
    except ValueError:  # another drive (Windows)
        rel = path
    if not rel.startswith(".."):
        return rel
    return os.path.basename(path) or path


def shorten_paths(text: str) -> str:
    """Every file path inside ``text`` replaced by :func:`short_path` of it."""
    return _PATH.sub(lambda m: short_path(m.group(0)), text)


def cut(text: str, width: int) -> str:
    """Free text on one line of at most ``width`` characters (``...`` marks a cut)."""
    text = " ".join(shorten_paths(text).split())
    width = max(width, MIN_FREE)
    return text if len(text) <= width else text[: width - 3] + "..."


def line(fixed: str, free: str, width: int) -> str:
    """``fixed`` whole (paths shortened), then ``free`` cut to what is left of ``width``."""
    fixed = shorten_paths(fixed)
    return fixed + cut(free, width - len(fixed)) if free else fixed.rstrip()


def wrap(text: str, width: int, indent: int, lines: int | None = None) -> list[str]:
    """``text`` wrapped at ``width``, indented; with ``lines``, at most that many (free text)."""
    parts = textwrap.wrap(
        " ".join(shorten_paths(text).split()),
        width=max(width - indent, MIN_FREE),
        break_long_words=False,
        break_on_hyphens=False,
    )
    if lines is not None and len(parts) > lines:
        parts = parts[:lines]
        parts[-1] = parts[-1][: max(MIN_FREE, width - indent) - 3] + "..."
    return [" " * indent + p for p in parts]
