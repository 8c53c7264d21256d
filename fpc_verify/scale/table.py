"""The sweep table on disk: streamed, resumable, never half-written.

Each finished row is appended to a journal beside the table (``TABLE.journal.jsonl``, one JSON
object per line, flushed at once), and the table itself (``.parquet`` or ``.csv``) is rewritten
atomically (temporary file, then rename) as chunks complete. An interrupted sweep therefore
loses at most the chunks in flight; ``--resume`` reads the table and the journal. When the sweep
ends the journal is removed.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import time
from pathlib import Path

import pandas as pd

from fpc_verify.errors import InputError

SUFFIXES = (".parquet", ".csv")


def check_out(path: str | None) -> Path | None:
    if path is None:
        return None
    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise InputError("command line", "--out", f"expected a .parquet or .csv file, got {path!r}")
    if not (p.parent if str(p.parent) else Path(".")).is_dir():
        raise InputError("command line", "--out", f"directory {str(p.parent)!r} does not exist")
    return p


def journal_path(path: Path) -> Path:
    return path.with_name(path.name + ".journal.jsonl")


def _clean(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def frame(rows: list[dict], columns: list[str] | None = None) -> pd.DataFrame:
    """Rows (dicts) as a DataFrame sorted by point, with the given columns first."""
    df = pd.DataFrame(rows)
    if df.empty:
        return df
    if "point" in df:
        df = df.sort_values("point", kind="stable").reset_index(drop=True)
    if columns:
        first = [c for c in columns if c in df.columns]
        df = df[first + [c for c in df.columns if c not in first]]
    return df


def read_table(path: Path) -> list[dict]:
    """The rows already in ``path`` and its journal (for ``--resume``); later rows win."""
    rows: dict[int, dict] = {}
    if path.exists():
        try:
            df = pd.read_parquet(path) if path.suffix.lower() == ".parquet" else pd.read_csv(path)
        except Exception as exc:  # noqa: BLE001 - any unreadable table is bad input here
            raise InputError(str(path), "", f"cannot read the table to resume: {exc}") from None
        for r in df.to_dict("records"):
            r = {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in r.items()}
            rows[int(r["point"])] = r
    jp = journal_path(path)
    if jp.exists():
        for line in jp.read_text(encoding="utf-8").splitlines():
            try:
                r = json.loads(line)
            except json.JSONDecodeError:  # the last line of an interrupted write
                continue
            rows[int(r["point"])] = r
    return list(rows.values())


class TableWriter:
    """Append rows as they arrive; rewrite the table at most every ``interval`` seconds."""

    def __init__(self, path: Path | None, rows: list[dict], columns: list[str], interval=1.0):
        self.path, self.columns, self.interval = path, columns, interval
        self.rows = {int(r["point"]): r for r in rows}
        self._last = 0.0
        self._journal = None
        if path is not None:
            self._journal = open(journal_path(path), "a", encoding="utf-8")  # noqa: SIM115

    def add(self, row: dict) -> None:
        self.rows[int(row["point"])] = row
        if self._journal is not None:
            self._journal.write(json.dumps({k: _clean(v) for k, v in row.items()}) + "\n")
            self._journal.flush()
        if time.monotonic() - self._last >= self.interval:
            self.flush()

    def frame(self) -> pd.DataFrame:
        return frame(list(self.rows.values()), self.columns)

    def flush(self) -> None:
        self._last = time.monotonic()
        if self.path is None or not self.rows:
            return
        df = self.frame()
        fd, tmp = tempfile.mkstemp(dir=self.path.parent, suffix=self.path.suffix)
        os.close(fd)
        try:
            if self.path.suffix.lower() == ".parquet":
                df.to_parquet(tmp, index=False)
            else:
                df.to_csv(tmp, index=False)
            os.replace(tmp, self.path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)

    def close(self, complete: bool) -> None:
        """Final write; the journal is removed only when every point has its row."""
        self.flush()
        if self._journal is not None:
            self._journal.close()
            self._journal = None
            if complete:
                journal_path(self.path).unlink(missing_ok=True)


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` through a temporary file beside ``path``: no partial file on failure."""
    fd, tmp = tempfile.mkstemp(dir=path.parent if str(path.parent) else ".", suffix=path.suffix)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
