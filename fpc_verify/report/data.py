"""One plain dict with everything a report shows, gathered from the three results.

Inputs are the results of issue 4 (:func:`fpc_verify.paper.proof.check_all`), issue 5
(:func:`fpc_verify.certify.certify_scenario`) and issue 6
(:func:`fpc_verify.sim.simulate.simulate`),
as objects or their ``to_dict()``. A result that could not be computed is an
:class:`Unavailable`: its section then says so, with the reason; nothing is made up.
The dict holds only str, numbers, bools, None, lists and dicts; the HTML and LaTeX views are
templates over it (:mod:`fpc_verify.report.html`, :mod:`fpc_verify.report.latex`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

from fpc_verify.kernel.status import NOT_REFUTED, PROVED, REFUTED
from fpc_verify.report.mathview import model_view
from fpc_verify.report.plots import CONTROLLER_LABEL, figures
from fpc_verify.report.provenance import provenance, redact
from fpc_verify.report.results import Unavailable, as_dict, certificate_view, proofs_view

#: the first words of a report: a gain set outside Proposition 1 is not certified either
HEADLINES = {
    "certified": "CERTIFIED",
    "not certified": "NOT CERTIFIED",
    "not applicable": "NOT CERTIFIED: Proposition 1 not applicable",
}
SECTIONS = ("summary", "scenario", "model", "proofs", "certificate", "simulation", "provenance")


def _finite(v: Any) -> Any:
    """JSON-safe numbers: NaN/inf become None (shown as 'n/a')."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_finite(x) for x in v]
    if hasattr(v, "item") and not isinstance(v, str | bytes):  # numpy scalar
        return _finite(v.item())
    return v


# ----------------------------------------------------------------------------- scenario


def _deg(r: float) -> float:
    return math.degrees(r)


def scenario_view(sc) -> dict:
    g, env, tg = sc.gains, sc.environment, sc.targets
    rows = []
    for key in (
        "K_P",
        "K_F",
        "K_D",
        "A",
        "B",
        "M_P",
        "L_P",
        "M_F",
        "L_F",
        "M_D",
        "L_D",
        "M_E",
        "L_E",
    ):
        val = getattr(g, key)
        term = key[-1]
        if val is None:
            if key.startswith("L_") and g.saturation.get(term) == "sigma_h":
                rows.append({"name": key, "value": "= M (sigma_h (44))", "kind": ""})
            continue
        kind = g.saturation.get(term, "") if key[0] in "ML" and term in "PFDE" else ""
        rows.append({"name": key, "value": [float(v) for v in val], "kind": kind})
    if env.kind == "plane":
        envd = {
            "kind": "plane",
            "point": list(env.point),
            "normal": list(env.normal),
            "stiffness": env.stiffness,
            "damping": env.damping,
            "printed_K_e": None if env.printed_K_e is None else list(env.printed_K_e),
        }
    else:
        envd = {"kind": "spring", "K_e": list(env.K_e), "x_e": list(env.x_e)}
    envd["force_bound"] = None if env.force_bound is None else list(env.force_bound)
    joints = [s.name for s in sc.robot.q]
    notes = sc.raw.get("notes", [])
    return {
        "name": sc.name,
        "source": sc.source,
        "robot_source": sc.robot.source,
        "gains": rows,
        "saturation": dict(g.saturation),
        "environment": envd,
        "x_d": list(tg.x_d),
        "f_d": list(tg.f_d),
        "force_convention": tg.force_convention,
        "f_d_eq1": [float(v) for v in tg.f_d_eq1],
        "q0_deg": [_deg(v) for v in sc.q0],
        "workspace": [
            {"joint": j, "lo_deg": _deg(lo), "hi_deg": _deg(hi)}
            for j, (lo, hi) in zip(joints, sc.workspace, strict=True)
        ],
        "sample_time": sc.sample_time,
        "duration": sc.duration,
        "substeps": sc.substeps,
        "sensors": {
            "encoder_counts": sc.sensors.encoder_counts,
            "position_noise": sc.sensors.position_noise,
            "force_noise": sc.sensors.force_noise,
            "seed": sc.sensors.seed,
        },
        "notes": [str(n) for n in notes] if isinstance(notes, list) else [str(notes)],
    }


# ----------------------------------------------------------------------------- simulation

TABLE2 = (
    (
        "l2_position_error",
        "L2 norm of position error (whole run)",
        r"$\mathcal{L}_2$ norm of position error (whole run)",
        "m",
    ),
    (
        "l2_force_error",
        "L2 norm of force error (from contact onset)",
        r"$\mathcal{L}_2$ norm of force error (from contact onset)",
        "N",
    ),
    (
        "max_energy",
        "L-infinity norm of supplied energy",
        r"$\mathcal{L}_\infty$ norm of supplied energy",
        "J",
    ),
    ("contact_time", "contact onset", "contact onset", "s"),
    ("max_torque_ratio", "max |tau_i| / T_i", r"$\max_{t,i} |\tau_i| / T_i$", ""),
    ("saturated", "actuator saturated (2)", "actuator saturated (2)", ""),
    (
        "lyapunov_increase_fraction",
        "V (27) increased, fraction of in-contact steps",
        r"$V$ (27) increased, fraction of in-contact steps",
        "",
    ),
    (
        "final_position_error",
        "final position error vs equilibrium (17)",
        "final position error vs equilibrium (17)",
        "m",
    ),
    (
        "final_force_error",
        "final force error vs equilibrium (17)",
        "final force error vs equilibrium (17)",
        "N",
    ),
    ("status", "run status", "run status", ""),
)


def simulation_view(scenario, results: Any, certified: bool | None) -> dict:
    if results is None:
        return {
            "available": False,
            "skipped": True,
            "error": "simulation not run (skipped on request)",
        }
    if isinstance(results, Unavailable):
        return results.to_dict()
    runs = list(results.values()) if isinstance(results, dict) else list(results)
    dicts = [as_dict(r) for r in runs]
    table = []
    for key, label, label_tex, unit in TABLE2:
        table.append(
            {
                "key": key,
                "label": label,
                "label_tex": label_tex,
                "unit": unit,
                "values": [_finite(r.get(key)) for r in dicts],
            }
        )
    return {
        "available": True,
        "certified": certified,
        "controllers": [
            CONTROLLER_LABEL.get(r.get("controller"), r.get("controller")) for r in dicts
        ],
        "runs": [
            {
                "controller": r.get("controller"),
                "status": r.get("status"),
                "status_detail": r.get("status_detail"),
                "t_end": r.get("t_end"),
                "notes": list(r.get("notes", [])),
            }
            for r in dicts
        ],
        "table2": table,
        "notes": list(dict.fromkeys(n for r in dicts for n in r.get("notes", []))),
        "equilibrium": next(
            (
                r["equilibrium"]["note"]
                for r in dicts
                if r.get("equilibrium") and r["equilibrium"].get("note")
            ),
            None,
        ),
        "plots": figures(scenario, runs),
        "sample_time": scenario.sample_time,
        "duration": scenario.duration,
    }


# ----------------------------------------------------------------------------- assembly


def summary_view(data: dict) -> dict:
    """The top of the report: the verdict first, then one line per section."""
    c, p, s = data["certificate"], data["proofs"], data["simulation"]
    if c.get("available"):
        verdict, cls = c["verdict"], c["verdict_class"]
        headline = HEADLINES.get(verdict, verdict.upper())
        if not c.get("sound", True):
            headline += " (constants only sampled)"
    else:
        verdict, cls, headline = "unavailable", "warn", "NO CERTIFICATE"
    lines = []
    if c.get("available"):
        lines.append(
            f"Proposition 1 (stability): {c['proposition_1']}; section 4, (41) "
            f"(no torque saturation): {c['section_4']}."
        )
    else:
        lines.append(c["error"])
    if p.get("available"):
        k = p["counts"]
        lines.append(
            f"Proof check: {k.get(PROVED, 0)} steps proved, {k.get('cited', 0)} cited, "
            f"{k.get(REFUTED, 0)} refuted"
            f" ({len(p['refuted']) - len(p['uncorrected'])} with a correction), "
            f"{k.get(NOT_REFUTED, 0)} not refuted; assumptions for this scenario: "
            f"{p['assumption_counts']['holds']} hold, {p['assumption_counts']['fails']} "
            f"fail, {p['assumption_counts']['undecided']} undecided."
        )
    else:
        lines.append(p["error"])
    if s.get("available"):
        runs = "; ".join(
            f"{CONTROLLER_LABEL.get(r['controller'], r['controller'])}: {r['status']}"
            for r in s["runs"]
        )
        lines.append(f"Simulation: {runs}.")
    else:
        lines.append(s["error"])
    return {
        "verdict": verdict,
        "class": cls,
        "headline": headline,
        "lines": lines,
        "certified": verdict == "certified",
    }


def gather(
    scenario,
    certificate: Any,
    proofs: Any,
    simulations: Any,
    *,
    output: str | None = None,
    argv: Sequence[str] | None = None,
    options: Sequence[str] = (),
    summary: bool = False,
) -> dict:
    """The report data of ``scenario``.

    Parameters
    ----------
    certificate, proofs
        Results (objects or ``to_dict()``), or :class:`Unavailable`.
    simulations
        Simulation results with trajectories (a list, or controller -> result), None when the
        simulation was skipped, or :class:`Unavailable`.
    output, argv, options
        For the provenance: the output path and the command line as the user typed it
        (program first), or extra options of the equivalent ``fpc-verify report`` command.
    summary
        The short form (``report --summary``): verdict, statements, conditions, one plot and
        the refuted steps only (``data["mode"]`` is ``"summary"``, else ``"full"``).
    """
    cert = certificate_view(certificate)
    data: dict[str, Any] = {
        "title": f"fpc-verify report: {scenario.name}",
        "scenario": scenario_view(scenario),
        "model": model_view(scenario.robot),
        "proofs": proofs_view(proofs),
        "certificate": cert,
        "simulation": simulation_view(
            scenario, simulations, cert["verdict"] == "certified" if cert["available"] else None
        ),
        "provenance": provenance(scenario, output, argv, options),
    }
    data["mode"] = "summary" if summary else "full"
    if summary and data["simulation"].get("plots"):
        data["simulation"]["plots"] = data["simulation"]["plots"][:1]  # one plot
    data["summary"] = summary_view(data)
    # the paths the user gave (inputs, output, the words of their command) are kept verbatim
    allowed = [scenario.source, scenario.robot.source, *([str(output)] if output else [])]
    allowed += [str(w) for w in (argv or [])[1:] if "/" in str(w) or os.sep in str(w)]
    return redact(_finite(data), allowed)
