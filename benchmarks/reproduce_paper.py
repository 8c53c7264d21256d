"""Run the paper's two scenarios with both controllers and print the Table 2 analogue (markdown).

``python benchmarks/reproduce_paper.py`` prints the tables that ``docs/simulation.md`` quotes.
Nothing is tuned: the scenario files are used as they are (their assumptions are named in
them and in docs/simulation.md); differences from the paper are printed, not removed.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from fpc_verify.model.scenario import load_scenario  # noqa: E402
from fpc_verify.sim.simulate import CONTROLLERS, simulate  # noqa: E402

# Table 2 and section 5.2 of the paper: (velocity estimator, numerical differentiation)
PAPER = {
    "l2_position_error": (0.057, 0.051),
    "l2_force_error": (1.488, 1.507),
    "max_energy": (5.594, 6.087),
    "contact_time": (1.185, 0.775),
}
ROWS = [
    ("l2_position_error", "L2-norm of position error", "m"),
    ("l2_force_error", "L2-norm of force error (from contact onset)", "N"),
    ("max_energy", "L-inf-norm of supplied energy", "J"),
    ("contact_time", "contact onset", "s"),
    ("max_torque_ratio", "max abs(tau_i)/T_i", ""),
    ("lyapunov_increase_fraction", "V (27) increased (fraction of in-contact steps)", ""),
    ("final_position_error", "final position error vs equilibrium (17)", "m"),
    ("final_force_error", "final force error vs equilibrium (17)", "N"),
]


def _f(v):
    return "n/a" if v is None else f"{v:.4g}"


def table(path: Path, paper: bool) -> str:
    sc = load_scenario(path)
    res = {c: simulate(sc, c, record=False) for c in CONTROLLERS}
    head = "| index | estimator (9)-(10) | backward difference |"
    sep = "|---|---|---|"
    if paper:
        head = "| index | estimator (9)-(10) | paper | backward difference | paper |"
        sep = "|---|---|---|---|---|"
    lines = [
        f"**{sc.name}** (`{path.relative_to(ROOT)}`, {sc.duration:g} s, "
        f"T_s = {sc.sample_time * 1e3:g} ms, {sc.substeps} RK4 substeps)",
        "",
        head,
        sep,
    ]
    for key, label, unit in ROWS:
        vals = [getattr(res[c], key) for c in CONTROLLERS]
        u = f" [{unit}]" if unit else ""
        if paper:
            p = PAPER.get(key, (None, None))
            cells = [_f(vals[0]), _f(p[0]), _f(vals[1]), _f(p[1])]
        else:
            cells = [_f(v) for v in vals]
        lines.append(f"| {label}{u} | " + " | ".join(cells) + " |")
    status = ", ".join(f"{c}: {res[c].status}" for c in CONTROLLERS)
    sat = ", ".join(f"{c}: {'yes' if res[c].saturated else 'no'}" for c in CONTROLLERS)
    eq = res[CONTROLLERS[0]].equilibrium
    lines += [
        "",
        f"Status: {status}. Actuator saturated: {sat}. Equilibrium (17): "
        f"{eq.note if eq else 'n/a'}.",
    ]
    return "\n".join(lines)


def main() -> int:
    print(table(ROOT / "robots" / "anthropomorphic3_simulation.toml", paper=True))
    print()
    print(table(ROOT / "robots" / "scara_experiment.toml", paper=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
