"""Small inputs for the report tests, shaped like the public results of issues 4-6.

The certificate and proof-check dicts follow the ``to_dict()`` contracts of
``fpc_verify.certify.Certificate`` and ``fpc_verify.paper.proof.ProofReport``; the simulation
results
are the real :class:`fpc_verify.sim.simulate.SimulationResult` / ``Trajectory`` dataclasses filled
with short synthetic signals. They test the report's views, never the results themselves.
"""

from __future__ import annotations

import html.parser
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from fpc_verify.sim.simulate import SimulationResult, Trajectory

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = {
    "scara": ROOT / "robots" / "scara_experiment.toml",
    "anthropomorphic": ROOT / "robots" / "anthropomorphic3_simulation.toml",
}
# text a reader must see in each section, in both views
NASTY = r"50% of {x_1} & $5 #3 ~a^b \ c < d > e | f_2 \\"


def certificate_dict(verdict: str = "not certified", joints=("q1", "q2")) -> dict:
    """A certificate in the shape of ``Certificate.to_dict()``."""
    cond = lambda cid, title, lhs, rhs, status, ev: {  # noqa: E731
        "id": cid,
        "title": title,
        "lhs": lhs,
        "rhs": rhs,
        "margin": None if lhs is None else lhs - rhs,
        "margin_upper": None,
        "holds": status == "proved",
        "status": status,
        "evidence": ev,
        "result": "prop1",
    }
    return {
        "verdict": verdict,
        "proposition_1": verdict,
        "section_4": "certified",
        "reasons": [f"(25) refuted: beta_d = 1 < kappa / f_m; {NASTY}"]
        if verdict != "certified"
        else [],
        "statement": [
            "Proposition 1 is NOT CERTIFIED on W: not proved: (25)."
            if verdict != "certified"
            else "Proposition 1 is CERTIFIED on W.",
            "Section 4, (41): CERTIFIED on W.",
        ],
        "scenario": "fixture",
        "source": "robots/x.toml",
        "robot": "robots/y.toml",
        "workspace": {j: [0.5, 1.4] for j in joints},
        "environment": "plane",
        "sound": True,
        "constants": {
            "mu_m": {
                "sampled": 0.21,
                "lower": 0.2,
                "upper": 0.21,
                "status": "proved",
                "witness": {"boxes": 512, "anchor": [0.1, 0.2]},
                "side": "lower",
                "method": "arb Taylor-model subdivision (12 leaves)",
                "worst_q": [0.5, 1.0],
            },
            "k_c34": {
                "sampled": 1.5,
                "lower": 1.5,
                "upper": 1.61,
                "status": "not refuted",
                "witness": None,
                "side": "upper",
            },
            "B_J1": {
                "sampled": 0.5,
                "lower": 0.5,
                "upper": 0.51,
                "status": "proved",
                "witness": list(range(10)),
                "side": "upper",
            },
        },
        "quantities": {
            "beta_d": {"value": 1.0, "lower": 1.0, "upper": 1.0},
            "u_M": {"value": 18.4, "lower": 18.3, "upper": 18.5},
            "beta_F": None,
        },
        "attained": {"beta_d": 1.0, "u_M": 18.45, "beta_F": None},
        "kappa_min": 70.0,
        "eps": {
            "eps_1": {"value": 0.01, "lower": 0.009, "upper": 0.011},
            "eps_2": None,
            "eps_3": None,
            "eps_4": None,
            "eps_M": None,
            "eps_M_sdp": {"value": 0.002, "lower": 0.002, "upper": 0.003, "alpha": 0.5},
        },
        "u_M": {"value": 18.4, "lower": 18.3, "upper": 18.5},
        "lhs_41": None,
        "sdp": {"status": "proved", "eps_M_sdp": 0.002, "evidence": "leading minors > 0"},
        "equilibrium": {"status": "proved", "evidence": "Krawczyk box inside W"},
        "force_range": None,
        "conditions": [
            cond(
                "(25)", "beta_d > kappa / f_m", 1.0, 875.0, "refuted", "fails at the attained f_m"
            ),
            cond(
                "(41)",
                "||M_F + M_P + M_D + M_E|| < u_M",
                18.4,
                17.0,
                "proved",
                f"ball arithmetic; {NASTY}",
            ),
        ],
        "not_evaluated": ["(18): needs K_e (plane contact)"],
        "corrections": ["(33): the C_x cross term is +eps xdot^T C_x (s_F + s_P)"],
        "repairs": []
        if verdict == "certified"
        else [
            {
                "title": "b_j <= 0.19",
                "changes": {"B": [0.19, 0.19]},
                "overrides": ["gains.B=[0.19,0.19]"],
                "target": "overall",
                "verdict": "certified",
                "prop1": "certified",
                "sec4": "certified",
                "size": 0.9,
            }
        ],
    }


def proofs_dict(scenario: str = "fixture") -> dict:
    """A proof check in the shape of ``ProofReport.to_dict()``."""
    return {
        "steps": [
            {
                "id": "P7.a",
                "equation": "(Property 7)",
                "kind": "identity",
                "claim": "Eq(Hdot_x, C_x + C_x.T)",
                "status": "proved",
                "evidence": "exact: reduced to 0 modulo s^2 + c^2 - 1",
                "assumptions": ["det J != 0"],
                "corrects": None,
            },
            {
                "id": "P1.33",
                "equation": "(33)",
                "kind": "identity",
                "claim": "Vdot == printed",
                "status": "refuted",
                "evidence": f"counterexample at q = (0.1, 0.2); {NASTY}",
                "assumptions": [],
                "corrects": None,
            },
            {
                "id": "P1.33c",
                "equation": "(33)",
                "kind": "identity",
                "claim": "Vdot == corrected",
                "status": "proved",
                "evidence": "exact",
                "assumptions": [],
                "corrects": "P1.33",
            },
            {
                "id": "P1.34",
                "equation": "(34)",
                "kind": "inequality",
                "claim": "Vdot <= bound",
                "status": "not refuted",
                "evidence": "10000 samples",
                "assumptions": ["A2"],
                "corrects": None,
            },
        ],
        "assumption_checks": [
            {
                "assumption": "Assumption 2 (K_e diagonal PD)",
                "scenario": scenario,
                "holds": False,
                "evidence": "plane: K_e = k n n^T has rank 1",
            },
            {"assumption": "x(0) in W", "scenario": scenario, "holds": True, "evidence": "ok"},
            {"assumption": "A3", "scenario": scenario, "holds": None, "evidence": "undecided"},
        ],
        "robot_checks": {
            "robots/scara.toml on fixture": [
                {"id": "christoffel", "status": "proved", "evidence": "C = C_given exactly"}
            ]
        },
    }


def simulation_results(scenario, samples: int = 400) -> list[SimulationResult]:
    """Two runs (estimator, backward difference) of short synthetic signals."""
    n, m = scenario.robot.n, scenario.robot.m
    T = [float(t) for t in scenario.robot.T]
    out = []
    for k, controller in enumerate(("estimator", "backward-difference")):
        t = np.linspace(0.0, 2.0, samples)
        wave = np.sin(np.outer(t, np.arange(1, m + 1)) + k)[:, :m]
        rng = np.random.default_rng(k)
        tau = 0.5 * np.outer(np.cos(3 * t), T)[:, :n]
        traj = Trajectory(
            t=t,
            q=np.zeros((samples, n)),
            qd=np.zeros((samples, n)),
            x=np.array(scenario.targets.x_d) + 0.1 * wave,
            xdot=wave,
            f_e=wave,
            f_meas=wave,
            velocity=0.5 * wave,
            v_bd=0.5 * wave + 0.05 * rng.standard_normal((samples, m)),
            u=tau,
            tau=tau,
            energy=np.cumsum(np.abs(t)),
            V=np.exp(-t),
            contact=t > 0.8,
            q_final=np.zeros(n),
            energy_final=1.0,
        )
        out.append(
            SimulationResult(
                scenario=scenario.name,
                controller=controller,
                status="ok",
                status_detail="completed",
                t_end=2.0,
                l2_position_error=0.057 + k / 100,
                l2_force_error=1.488,
                l2_force_error_in_contact=1.4,
                max_energy=5.594,
                final_energy=5.0,
                contact_time=0.8 + k / 10,
                max_torque_ratio=0.5,
                max_demand_ratio=0.6,
                saturated=False,
                lyapunov_increase_fraction=0.1,
                lyapunov_pairs=100,
                final_q=(0.0,) * n,
                final_x=(0.0,) * m,
                final_f_e=(0.0,) * m,
                equilibrium=None,
                final_position_error=None,
                final_force_error=None,
                notes=("a note",),
                trajectory=traj,
            )
        )
    return out


class StrictHTMLChecker(html.parser.HTMLParser):
    """Balanced, properly nested tags (void elements excepted), unique ids, one <html>."""

    VOID = {
        "area",
        "base",
        "br",
        "col",
        "embed",
        "hr",
        "img",
        "input",
        "link",
        "meta",
        "source",
        "track",
        "wbr",
    }
    SELF_CLOSING_OK = {"rect", "line", "polyline", "path", "circle", "stop"}  # SVG

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack: list[str] = []
        self.errors: list[str] = []
        self.ids: set[str] = set()
        self.tags: list[str] = []
        self.doctype = False

    def handle_decl(self, decl):
        self.doctype = self.doctype or decl.lower() == "doctype html"

    def _id(self, attrs):
        for k, v in attrs:
            if k == "id":
                if v in self.ids:
                    self.errors.append(f"duplicate id {v!r}")
                self.ids.add(v)

    def handle_starttag(self, tag, attrs):
        self._id(attrs)
        self.tags.append(tag)
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        self._id(attrs)
        self.tags.append(tag)
        if tag not in self.VOID and tag not in self.SELF_CLOSING_OK:
            self.errors.append(f"<{tag}/> is not a void element")

    def handle_endtag(self, tag):
        if tag in self.VOID:
            self.errors.append(f"end tag for void element {tag}")
            return
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"</{tag}> closes {self.stack[-1] if self.stack else 'nothing'}")
            if tag in self.stack:
                while self.stack and self.stack.pop() != tag:
                    pass
            return
        self.stack.pop()

    def check(self, text: str) -> list[str]:
        self.feed(text)
        self.close()
        errs = list(self.errors)
        if self.stack:
            errs.append(f"unclosed: {self.stack}")
        if not self.doctype:
            errs.append("no <!DOCTYPE html>")
        if self.tags.count("html") != 1 or self.tags.count("body") != 1:
            errs.append("not exactly one <html> and one <body>")
        return errs


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def chromium_run(url: str, *extra: str, timeout: float = 90) -> subprocess.CompletedProcess:
    """Headless Chromium as the CI runs it (root: no sandbox), with a throwaway profile."""
    with tempfile.TemporaryDirectory(prefix="fpc-chromium-") as profile:
        cmd = [
            chromium(),
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={profile}",
            *extra,
            url,
        ]
        env = {**os.environ, "HOME": profile}
        return subprocess.run(
            cmd, capture_output=True, text=True, timeout=timeout, env=env, check=False
        )
