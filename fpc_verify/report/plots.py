"""Line plots of a simulation, as data: the paper's Figs. 3-6 (section 5) and 9-12 (section 6).

A plot spec holds everything in data coordinates (series of (t, y) points, decimated so the
envelope of a noisy signal survives, axis ranges and ticks); :func:`geometry` maps it onto a
drawing area. The SVG (HTML) and PDF-literal (LaTeX) views only draw what ``geometry`` gives.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

#: colours of task / joint components 1, 2, 3, ... (colour-blind safe, Okabe-Ito).
PALETTE = (
    (0.0, 0.447, 0.698),
    (0.835, 0.369, 0.0),
    (0.0, 0.62, 0.451),
    (0.8, 0.475, 0.655),
    (0.337, 0.706, 0.914),
    (0.902, 0.624, 0.0),
)
GREY = (0.45, 0.45, 0.45)
MAX_POINTS = 700
CONTROLLER_LABEL = {
    "estimator": "velocity estimator (9)-(10)",
    "backward-difference": "backward difference",
}
CONTROLLER_TEX = {
    "estimator": r"velocity estimator (9)--(10)",
    "backward-difference": r"backward difference",
}


def hex_colour(rgb: Sequence[float]) -> str:
    return "#" + "".join(f"{round(255 * c):02x}" for c in rgb)


def decimate(t: np.ndarray, y: np.ndarray, max_points: int = MAX_POINTS) -> list[list[float]]:
    """At most ``max_points`` (t, y) points keeping each bucket's min and max, in time order."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(t) & np.isfinite(y)
    t, y = t[ok], y[ok]
    if len(t) <= max_points:
        return [[float(a), float(b)] for a, b in zip(t, y, strict=True)]
    buckets = max_points // 2 - 1
    edges = np.linspace(0, len(t), buckets + 1).astype(int)
    idx = [0]
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        if hi <= lo:
            continue
        seg = y[lo:hi]
        a, b = lo + int(np.argmin(seg)), lo + int(np.argmax(seg))
        idx += sorted({a, b} - {0, len(t) - 1})
    idx.append(len(t) - 1)  # the ends always survive, so the plot spans the whole run
    return [[float(t[i]), float(y[i])] for i in idx]


def nice_ticks(lo: float, hi: float, count: int = 5) -> tuple[float, float, list[float]]:
    """A padded range [lo', hi'] covering [lo, hi] and round tick values inside it."""
    if not (math.isfinite(lo) and math.isfinite(hi)):
        lo, hi = -1.0, 1.0
    if hi - lo < 1e-12 * max(1.0, abs(lo), abs(hi)):
        pad = max(abs(lo) * 0.1, 1e-3)
        lo, hi = lo - pad, hi + pad
    raw = (hi - lo) / max(count - 1, 1)
    mag = 10 ** math.floor(math.log10(raw))
    step = next(s * mag for s in (1, 2, 2.5, 5, 10) if s * mag >= raw)
    lo2, hi2 = math.floor(lo / step) * step, math.ceil(hi / step) * step
    ticks = [lo2 + k * step for k in range(int(round((hi2 - lo2) / step)) + 1)]
    return lo2, hi2, [0.0 if abs(v) < step * 1e-9 else v for v in ticks]


def tick_label(v: float, ticks: Sequence[float]) -> str:
    """``v`` with as many decimals as the tick step needs (2.5 needs one, 0.05 two)."""
    step = abs(ticks[1] - ticks[0]) if len(ticks) > 1 else 0.0
    if not 1e-4 <= step < 1e5:
        return f"{v:.3g}"
    digits = max(0, -math.floor(math.log10(step) + 1e-9))
    if abs(round(step * 10**digits) / 10**digits - step) > 1e-9 * step:
        digits += 1
    return f"{v:.{digits}f}"


def series(
    label: str,
    label_tex: str,
    colour,
    t,
    y,
    dashed: bool = False,
    width: float = 1.2,
    opacity: float = 1.0,
) -> dict:
    return {
        "label": label,
        "label_tex": label_tex,
        "colour": hex_colour(colour),
        "rgb": [round(c, 3) for c in colour],
        "dashed": dashed,
        "width": width,
        "opacity": opacity,
        "points": decimate(t, y),
    }


def data_range(lines: list[dict], hlines: Sequence[dict] = ()) -> tuple[float, float]:
    ys = [p[1] for s in lines for p in s["points"]] + [h["y"] for h in hlines]
    return (min(ys), max(ys)) if ys else (-1.0, 1.0)


def plot(
    pid: str,
    title: str,
    title_tex: str,
    ylabel: str,
    ylabel_tex: str,
    caption: tuple[str, str],
    lines: list[dict],
    hlines: Sequence[dict] = (),
    vlines: Sequence[dict] = (),
    xrange: tuple[float, float] | None = None,
    yrange: tuple[float, float] | None = None,
) -> dict:
    """A plot spec with axis ranges covering every series and reference line (or the ranges
    given). ``caption`` is (plain text, LaTeX)."""
    ymin, ymax = yrange or data_range(lines, hlines)
    pad = 0.03 * (ymax - ymin)  # keep lines (e.g. a torque limit) off the frame
    ymin, ymax = ymin - pad, ymax + pad
    xs = [p[0] for s in lines for p in s["points"]]
    xmin, xmax = xrange or ((min(xs), max(xs)) if xs else (0.0, 1.0))
    y0, y1, yt = nice_ticks(ymin, ymax, 7)
    x0, x1, xt = nice_ticks(xmin, xmax, 8)
    x0 = max(x0, xmin)  # time starts at 0: no padding before it
    xt = [v for v in xt if x0 - 1e-12 <= v <= x1 + 1e-12]
    return {
        "id": pid,
        "title": title,
        "title_tex": title_tex,
        "caption": caption[0],
        "caption_tex": caption[1],
        "xlabel": "t [s]",
        "xlabel_tex": r"$t$ [s]",
        "ylabel": ylabel,
        "ylabel_tex": ylabel_tex,
        "x": {
            "min": x0,
            "max": x1,
            "ticks": [{"value": v, "label": tick_label(v, xt)} for v in xt],
        },
        "y": {
            "min": y0,
            "max": y1,
            "ticks": [{"value": v, "label": tick_label(v, yt)} for v in yt],
        },
        "series": lines,
        "hlines": list(hlines),
        "vlines": list(vlines),
    }


def geometry(
    spec: dict,
    width: float,
    height: float,
    left: float = 62,
    right: float = 12,
    top: float = 10,
    bottom: float = 34,
    flip: bool = True,
) -> dict:
    """Map ``spec`` onto a ``width`` x ``height`` area (SVG: ``flip``, y grows downwards;
    PDF: not flipped). Points are rounded to 0.01 units."""
    pw, ph = width - left - right, height - top - bottom
    xa, ya = spec["x"], spec["y"]
    sx = pw / (xa["max"] - xa["min"])
    sy = ph / (ya["max"] - ya["min"])

    def X(v):
        return round(left + (v - xa["min"]) * sx, 2)

    def Y(v):
        d = (v - ya["min"]) * sy
        return round(top + ph - d, 2) if flip else round(bottom + d, 2)

    frame = {"x": left, "y": top if flip else bottom, "w": round(pw, 2), "h": round(ph, 2)}
    return {
        "width": width,
        "height": height,
        "frame": frame,
        "left": left,
        "right": width - right,
        "top": Y(ya["max"]),
        "bottom": Y(ya["min"]),
        "xticks": [{"pos": X(t["value"]), "label": t["label"]} for t in xa["ticks"]],
        "yticks": [{"pos": Y(t["value"]), "label": t["label"]} for t in ya["ticks"]],
        "series": [
            {
                **{k: v for k, v in s.items() if k != "points"},
                "points": [[X(a), Y(b)] for a, b in s["points"]],
            }
            for s in spec["series"]
        ],
        "hlines": [{**h, "pos": Y(h["y"])} for h in spec["hlines"]],
        "vlines": [
            {**v, "pos": X(v["x"])} for v in spec["vlines"] if xa["min"] <= v["x"] <= xa["max"]
        ],
    }


# ----------------------------------------------------------------------------- the figures


def _runs(results: Sequence) -> list:
    return [r for r in results if getattr(r, "trajectory", None) is not None]


def figures(scenario, results: Sequence) -> list[dict]:
    """Position error, force error, velocity estimate vs backward difference, torques with
    limits, for every run in ``results`` (estimator solid, backward difference dashed)."""
    runs = _runs(results)
    if not runs:
        return []
    m, n = scenario.robot.m, scenario.robot.n
    x_d = np.asarray(scenario.targets.x_d, dtype=float)
    f_d = np.asarray(scenario.targets.f_d_eq1, dtype=float)
    names = list(scenario.robot.task_names) or [str(j + 1) for j in range(m)]
    vl = [
        {
            "x": r.contact_time,
            "label": f"contact ({CONTROLLER_LABEL.get(r.controller)})",
            "dashed": r.controller != "estimator",
        }
        for r in runs
        if r.contact_time is not None
    ]

    def per_component(fn, sym, sym_tex, count, comp_names=None):
        out = []
        for r in runs:
            tr, bd = r.trajectory, r.controller != "estimator"
            suffix, suffix_tex = (" (backward diff.)", r" (backward diff.)") if bd else ("", "")
            for j in range(count):
                cn = comp_names[j] if comp_names else str(j + 1)
                out.append(
                    series(
                        f"{sym}{_sub(j + 1)}{suffix}",
                        f"${sym_tex}_{{{j + 1}}}${suffix_tex}",
                        PALETTE[j % 6],
                        tr.t,
                        fn(tr)[:, j],
                        dashed=bd,
                    )
                )
                out[-1]["component"] = cn
        return out

    t_end = max(float(r.trajectory.t[-1]) for r in runs)
    span = (0.0, t_end)
    figs = [
        plot(
            "fig-position",
            "Position error x̄ = x − x_d",
            r"Position error $\bar{x} = x - x_d$",
            "x̄ [m]",
            r"$\bar{x}$ [m]",
            (
                "Components of the position error (cf. the paper's Figs. 3 and 9).",
                r"Components of the position error (cf.\ the paper's Figs.~3 and~9).",
            ),
            per_component(lambda tr: tr.x - x_d, "x̄", r"\bar{x}", m, names),
            vlines=vl,
            xrange=span,
        ),
        plot(
            "fig-force",
            "Force error f̄ = f_e − f_d",
            r"Force error $\bar{f} = f_e - f_d$",
            "f̄ [N]",
            r"$\bar{f}$ [N]",
            (
                "Components of the force error, f_e in the convention of (1) (cf. Figs. 4 and 11).",
                r"Components of the force error, $f_e$ in the convention of (1) "
                r"(cf.\ Figs.~4 and~11).",
            ),
            per_component(lambda tr: tr.f_e - f_d, "f̄", r"\bar{f}", m, names),
            vlines=vl,
            xrange=span,
        ),
    ]
    est = next((r for r in runs if r.controller == "estimator"), None)
    if est is not None:
        figs += velocity_figures(est, m, span)
    T = [float(t) for t in scenario.robot.T]
    hl = [
        {
            "y": s * T[i],
            "rgb": list(PALETTE[i % 6]),
            "colour": hex_colour(PALETTE[i % 6]),
            "label": f"±T{_sub(i + 1)} = {T[i]:g} N m",
            "label_tex": rf"$\pm T_{{{i + 1}}} = {T[i]:g}$ N\,m",
        }
        for i in range(n)
        for s in (1, -1)
    ]
    figs.append(
        plot(
            "fig-torque",
            "Control torques τ with limits ±T",
            r"Control torques $\tau$ with limits "
            r"$\pm T$",
            "τ [N m]",
            r"$\tau$ [N\,m]",
            (
                "Joint torques after the actuator saturation (2); dotted: the limits T_i of "
                "Assumption 1 (cf. Figs. 6 and 12).",
                r"Joint torques after the actuator saturation (2); dotted: the limits $T_i$ of "
                r"Assumption~1 (cf.\ Figs.~6 and~12).",
            ),
            per_component(lambda tr: tr.tau, "τ", r"\tau", n),
            hlines=hl,
            vlines=vl,
            xrange=span,
        )
    )
    return figs


def velocity_figures(est, m: int, span: tuple[float, float]) -> list[dict]:
    """The estimate theta of (9)-(10) and the backward difference of the same measurements,
    on one y scale so their noise can be compared (cf. Figs. 5 and 10)."""
    tr = est.trajectory
    theta = [
        series(
            f"ϑ{_sub(j + 1)}", rf"$\vartheta_{{{j + 1}}}$", PALETTE[j % 6], tr.t, tr.velocity[:, j]
        )
        for j in range(m)
    ]
    bd = [
        series(
            f"backward difference {j + 1}",
            rf"backward difference ${j + 1}$",
            PALETTE[j % 6],
            tr.t,
            tr.v_bd[:, j],
            width=0.8,
        )
        for j in range(m)
    ]
    lo = min(data_range(theta)[0], data_range(bd)[0])
    hi = max(data_range(theta)[1], data_range(bd)[1])
    return [
        plot(
            "fig-velocity",
            "Velocity estimate ϑ of (9)-(10)",
            r"Velocity estimate $\vartheta$ of (9)--(10)",
            "ϑ [m/s]",
            r"$\vartheta$ [m/s]",
            (
                "Estimated task velocity of the observer (9)-(10) in the run with the estimator "
                "(cf. Figs. 5 and 10); same scale as the next figure.",
                r"Estimated task velocity of the observer (9)--(10) in the run with the estimator "
                r"(cf.\ Figs.~5 and~10); same scale as the next figure.",
            ),
            theta,
            xrange=span,
            yrange=(lo, hi),
        ),
        plot(
            "fig-backward-difference",
            "Backward-difference velocity of the same measurements",
            r"Backward-difference velocity of the same measurements",
            "velocity [m/s]",
            r"velocity [m/s]",
            (
                "(x_k − x_{k−1}) / T_s from the quantised, noisy position measurements of the same "
                "run: the velocity a controller without the estimator would use.",
                r"$(x_k - x_{k-1})/T_s$ from the quantised, noisy position measurements of the "
                r"same run: the velocity a controller without the estimator would use.",
            ),
            bd,
            xrange=span,
            yrange=(lo, hi),
        ),
    ]


_SUBSCRIPTS = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")


def _sub(k: int) -> str:
    return str(k).translate(_SUBSCRIPTS)


def lyapunov_figure(trace, span: tuple[float, float] | None = None) -> dict:
    """V(t) of the certificate's statement (Proposition 1' or 1'') along a run, with the level
    l* (its rigorous lower bound) that V(0) must stay below: the sublevel set {V < l*} keeps q
    inside the workspace box. ``trace`` is a :class:`fpc_verify.sim.lyapunov.LyapunovTrace`.
    V is non-increasing for the continuous-time loop only; the sampled loop can raise it
    between samples (the caption names the size)."""
    sid = trace.statement_id
    lines = [
        series(f"V (Proposition {sid})", rf"$V$ (Proposition {sid})", PALETTE[0], trace.t, trace.V)
    ]
    hl = []
    if trace.level_lower is not None:
        hl.append(
            {
                "y": trace.level_lower,
                "rgb": list(GREY),
                "colour": hex_colour(GREY),
                "label": f"l* ≥ {trace.level_lower:.4g} J",
                "label_tex": rf"$l^* \geq {trace.level_lower:.4g}$ J",
            }
        )
    inc = trace.max_increase
    text = (
        f"The Lyapunov function V of Proposition {sid} (kinetic energy + U(z) - U* + W(θ)) "
        f"along the run, and the level l* it must stay below. V is non-increasing for the "
        f"continuous-time loop; the sampled loop raised it by at most {inc:.3g} between samples."
    )
    tex = (
        rf"The Lyapunov function $V$ of Proposition {sid} (kinetic energy $+ U(z) - U^* + "
        rf"W(\vartheta)$) along the run, and the level $l^*$ it must stay below. $V$ is "
        rf"non-increasing for the continuous-time loop; the sampled loop raised it by at most "
        rf"${inc:.3g}$ between samples."
    )
    return plot(
        "fig-lyapunov",
        f"Lyapunov function V of Proposition {sid} and the level l*",
        rf"Lyapunov function $V$ of Proposition {sid} and the level $l^*$",
        "V [J]",
        r"$V$ [J]",
        (text, tex),
        lines,
        hlines=hl,
        xrange=span,
    )
