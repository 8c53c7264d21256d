"""Inline SVG view of a plot spec (:mod:`fpc_verify.report.plots`): geometry only.

The markup itself is in ``templates/report.html.j2`` (macro ``svg_plot``); this module turns
data coordinates into SVG user units (y grows downwards) and formats the polyline points.
"""

from __future__ import annotations

from fpc_verify.report.plots import geometry

WIDTH, HEIGHT = 880.0, 300.0


def svg_plot(spec: dict, width: float = WIDTH, height: float = HEIGHT) -> dict:
    """The SVG geometry of ``spec``: frame, ticks, reference lines, and per series a
    ``points`` attribute string ``"x,y x,y ..."``."""
    g = geometry(spec, width, height, flip=True)
    for s in g["series"]:
        s["points"] = " ".join(f"{x:g},{y:g}" for x, y in s["points"])
    g["id"] = spec["id"]
    g["clip_id"] = f"clip-{spec['id']}"
    return g
