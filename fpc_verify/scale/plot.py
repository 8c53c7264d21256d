"""The gain map: a heat map of the smallest relative margin over two swept fields.

Colour is ``min_margin`` (the tightest condition the verdict rests on, (lhs - rhs) / max(|lhs|,
|rhs|), > 0 when it holds); certified points are marked with a white dot, error points with a
black cross, and points that fail in simulation (``sweep --falsify``) with a red triangle. When
more than two fields are swept, each cell shows the best point over the other fields (the
largest smallest margin), so a cell is marked certified when some point in it certifies.
"""

from __future__ import annotations

import io
import math
from html import escape
from pathlib import Path

import numpy as np
import pandas as pd

from fpc_verify.errors import InputError

SUFFIXES = (".png", ".svg", ".html")


def check_plot(path: str | None) -> Path | None:
    if path is None:
        return None
    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise InputError(
            "command line", "--plot", f"expected a .png, .svg or .html file, got {path!r}"
        )
    if not (p.parent if str(p.parent) else Path(".")).is_dir():
        raise InputError("command line", "--plot", f"directory {str(p.parent)!r} does not exist")
    return p


def _cells(df: pd.DataFrame, fx: str, fy: str):
    xs = sorted(df[fx].dropna().unique())
    ys = sorted(df[fy].dropna().unique())
    Z = np.full((len(ys), len(xs)), np.nan)
    cert = np.zeros_like(Z, dtype=bool)
    err = np.zeros_like(Z, dtype=bool)
    fail = np.zeros_like(Z, dtype=bool)
    ix = {v: i for i, v in enumerate(xs)}
    iy = {v: i for i, v in enumerate(ys)}
    for _, r in df.iterrows():
        i, j = iy[r[fy]], ix[r[fx]]
        if r.get("status") == "error":
            err[i, j] = err[i, j] or not cert[i, j]
            continue
        mm = r.get("min_margin")
        if mm is not None and not (isinstance(mm, float) and math.isnan(mm)):
            Z[i, j] = mm if math.isnan(Z[i, j]) else max(Z[i, j], mm)
        if r.get("verdict") == "certified":
            cert[i, j], err[i, j] = True, False
        if str(r.get("falsified", "")).startswith("refuted"):
            fail[i, j] = True
    return xs, ys, Z, cert, err, fail


def _edges(v: list[float]) -> tuple[np.ndarray, bool]:
    a = np.asarray(v, dtype=float)
    log = len(a) > 2 and a[0] > 0 and np.allclose(np.diff(np.log(a)), np.log(a[1] / a[0]))
    if len(a) == 1:
        return np.array([a[0] - 0.5, a[0] + 0.5]) if not a[0] > 0 else a[0] * np.array(
            [0.9, 1.1]
        ), log
    b = np.log(a) if log else a
    mid = 0.5 * (b[1:] + b[:-1])
    e = np.concatenate([[2 * b[0] - mid[0]], mid, [2 * b[-1] - mid[-1]]])
    return (np.exp(e) if log else e), log


def figure(df: pd.DataFrame, fx: str, fy: str, title: str = ""):
    """The matplotlib figure of the map (numeric fields; a grid or a random design)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    for f in (fx, fy):
        if f not in df.columns:
            raise InputError("command line", "--plot-fields", f"{f} is not a swept field")
        if not pd.api.types.is_numeric_dtype(df[f]):
            raise InputError("command line", "--plot-fields", f"{f} is not numeric")
    fig, ax = plt.subplots(figsize=(7.5, 6))
    vals = pd.to_numeric(df.get("min_margin"), errors="coerce")
    lim = float(np.nanmax(np.abs(vals))) if vals.notna().any() else 1.0
    lim = lim if lim > 0 else 1.0
    norm = TwoSlopeNorm(vmin=-lim, vcenter=0.0, vmax=lim)
    cmap = plt.get_cmap("RdYlGn").with_extremes(bad="lightgrey")
    xs, ys, Z, cert, err, fail = _cells(df, fx, fy)
    is_grid = len(xs) * len(ys) <= 4 * len(df)
    if is_grid:
        ex, lx = _edges(xs)
        ey, ly = _edges(ys)
        mesh = ax.pcolormesh(ex, ey, np.ma.masked_invalid(Z), cmap=cmap, norm=norm)
        X, Y = np.meshgrid(xs, ys)
        ax.set_xscale("log" if lx else "linear")
        ax.set_yscale("log" if ly else "linear")
    else:  # a random design: one marker per point
        mesh = ax.scatter(df[fx], df[fy], c=vals, cmap=cmap, norm=norm, s=40, edgecolors="none")
        X, Y = df[fx].to_numpy(), df[fy].to_numpy()
        cert = (df["verdict"] == "certified").to_numpy()
        err = (df["status"] == "error").to_numpy()
        fail = df.get("falsified", pd.Series([""] * len(df))).astype(str).str.startswith("refuted")
        fail = fail.to_numpy()
    fig.colorbar(mesh, ax=ax, label="smallest relative margin (lhs - rhs) / max(|lhs|, |rhs|)")
    if cert.any():
        ax.plot(X[cert], Y[cert], "o", ms=5, mfc="white", mec="black", label="certified", ls="")
    if err.any():
        ax.plot(X[err], Y[err], "x", ms=6, color="black", label="error (see table)", ls="")
    if fail.any():
        ax.plot(X[fail], Y[fail], "^", ms=6, color="red", label="refuted (by simulation)", ls="")
    ax.set_xlabel(fx)
    ax.set_ylabel(fy)
    n_c = int((df["verdict"] == "certified").sum())
    ax.set_title(
        f"{title}\n{n_c} of {len(df)} points certified (Proposition 1 and (41)); grey: no margin",
        fontsize=9,
    )
    if cert.any() or err.any() or fail.any():
        ax.legend(loc="upper right", fontsize=8, framealpha=0.8)
    fig.tight_layout()
    return fig


def write_map(df: pd.DataFrame, path: Path, fx: str, fy: str, title: str = "") -> None:
    """Write the map as .png, .svg, or .html (an inline SVG page), atomically."""
    import matplotlib.pyplot as plt

    from fpc_verify.scale.table import atomic_write

    fig = figure(df, fx, fy, title)
    suffix = path.suffix.lower()
    buf = io.BytesIO()
    fig.savefig(buf, format="png" if suffix == ".png" else "svg", dpi=110)
    plt.close(fig)
    data = buf.getvalue()
    if suffix == ".html":
        svg = data.decode("utf-8")
        svg = svg[svg.index("<svg") :]
        data = (
            "<!DOCTYPE html>\n<html><head><meta charset='utf-8'>"
            f"<title>{escape(title or 'gain map')}</title></head><body>\n"
            f"<h1>Gain map: {escape(fx)} x {escape(fy)}</h1>\n{svg}\n"
            f"<p>{escape(title)}. Colour: the smallest relative margin of the conditions the "
            "verdict rests on (&gt; 0: holds). White dots: certified (Proposition 1 and (41), "
            "sound). Crosses: the check failed (error).</p>\n</body></html>\n"
        ).encode()
    atomic_write(path, data)
