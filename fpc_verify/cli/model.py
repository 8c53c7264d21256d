"""``fpc-verify model ROBOT``: print a robot's joint- and task-space model, (1) and (3)."""

from __future__ import annotations

import argparse
import json

import numpy as np
import sympy as sp

from fpc_verify.cli._json import dumps
from fpc_verify.errors import InputError
from fpc_verify.limits import clip, exceeded, limit
from fpc_verify.model.finite import check_finite_at
from fpc_verify.model.robot import Robot, load_robot
from fpc_verify.model.symbolic import JointModel, NumericModel, TaskModel

NAME = "model"
HELP = "print the symbolic model (1), (3) of a robot file, or its numeric value at --q/--qd"
KEYS = ("H", "C", "g", "F", "x", "J", "detJ", "H_x", "C_x", "F_x", "g_x")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("robot", help="robot file (TOML)")
    p.add_argument("--q", help="joint positions, comma separated (radians unless --deg)")
    p.add_argument("--qd", help="joint velocities, comma separated (rad/s unless --deg: deg/s)")
    p.add_argument(
        "--deg", action="store_true", help="--q, --qd of revolute joints in degrees (prismatic: m)"
    )
    p.add_argument("--latex", action="store_true", help="symbolic output as LaTeX")
    p.add_argument(
        "--json", action="store_true", help="one JSON object with the keys " + ",".join(KEYS)
    )


def _vector(text: str, n: int, flag: str) -> np.ndarray:
    if len(text) > limit("max_option_chars"):
        raise exceeded(
            "command line", flag, f"value has {len(text)} characters", "max_option_chars"
        )
    parts = text.split(",")
    if len(parts) != n:
        raise InputError(
            "command line", flag, f"wrong shape: expected {n} values, got {len(parts)}"
        )
    try:
        vals = [float(v) for v in parts]
    except ValueError:
        raise InputError(
            "command line", flag, f"expected {n} comma-separated numbers, got {clip(text)!r}"
        ) from None
    if not all(np.isfinite(vals)):
        raise InputError("command line", flag, "values must be finite")
    if max(abs(v) for v in vals) > limit("max_magnitude"):
        raise exceeded("command line", flag, "a value is too large", "max_magnitude")
    return np.array(vals)


def _check_finite(robot: Robot, values: dict[str, object], q: np.ndarray, deg: bool) -> None:
    """No NaN/inf in the output: name the entry and the configuration instead (exit 2)."""
    for k, v in values.items():
        if v is None:
            continue
        arr = np.asarray(v, dtype=float)
        if not np.all(np.isfinite(arr)):
            idx = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
            where = k + "".join(f"[{i}]" for i in idx)
            shown = np.degrees(q) if deg else q
            qs = ", ".join(f"{x:.6g}" for x in shown)
            raise InputError(
                robot.source,
                "model",
                f"{where} is not finite at q = ({qs}) {'deg' if deg else 'rad'}",
            )


def numeric_model(robot: Robot, q: np.ndarray, qd: np.ndarray) -> dict[str, object]:
    """The numeric model at (q, qd), SI units, radians: the ``--json`` object."""
    num = NumericModel(robot)
    det = float(num.detJ(q))
    out = {
        "H": num.H(q),
        "C": num.C(q, qd),
        "g": num.g(q),
        "F": num.F(q),
        "x": num.x(q),
        "J": num.J(q),
        "detJ": det,
    }
    if abs(det) < 1e-12:
        for k in ("H_x", "C_x", "F_x", "g_x"):
            out[k] = None  # (3) is not defined at a singular configuration
    else:
        out |= {"H_x": num.H_x(q), "C_x": num.C_x(q, qd), "F_x": num.F_x(q), "g_x": num.g_x(q)}
    return {
        k: (np.asarray(v).tolist() if v is not None and not isinstance(v, float) else v)
        for k, v in out.items()
    }


def symbolic_model(robot: Robot) -> dict[str, sp.Basic]:
    jm = JointModel(robot)
    out = {"H": robot.H, "C": jm.C, "g": robot.g, "F": robot.F, "x": robot.x, "J": jm.J}
    if robot.m == robot.n:
        tm = TaskModel(jm)
        out |= {
            "detJ": tm.detJ,
            "adjJ": tm.adjJ,
            "H_x": sp.MatMul(sp.Pow(sp.Symbol("detJ"), -2), tm.H_x_num, evaluate=False),
            "F_x": sp.MatMul(sp.Pow(sp.Symbol("detJ"), -2), tm.F_x_num, evaluate=False),
            "g_x": sp.MatMul(sp.Pow(sp.Symbol("detJ"), -1), tm.g_x_num, evaluate=False),
        }
    return out


def _latex_names(robot: Robot) -> dict[sp.Symbol, str]:
    names = {}
    for q, qd in zip(robot.q, robot.qd, strict=True):
        base = sp.latex(q)
        names[qd] = rf"\dot{{{base}}}"
    return names


def run(args: argparse.Namespace) -> int:
    robot = load_robot(args.robot)
    if args.q is None:
        if args.qd is not None:
            raise InputError("command line", "--qd", "needs --q")
        model = symbolic_model(robot)
        if args.json:
            print(json.dumps({k: str(v) for k, v in model.items()}, indent=1))
            return 0
        names = _latex_names(robot)
        print(f"# {robot.name}  ({robot.source}, {robot.form} form)")
        for k, v in model.items():
            if args.latex:
                print(f"{k} = {sp.latex(v, symbol_names=names)}")
            else:
                print(f"{k} = {sp.sstr(v)}")
        if "detJ" in model:
            print("C_x = (J^-T C - H_x Jdot) J^-1  (3), J^-1 = adjJ / detJ; valid where detJ != 0")
        for p in robot.parameters:
            print(f"  {p.symbol} = {sp.sstr(p.value)} [{p.unit}] {p.note}")
        return 0
    # --deg converts revolute joints only: a prismatic joint's variable is always metres (SI)
    factor = np.array([np.pi / 180 if args.deg and t == "revolute" else 1.0 for t in robot.types])
    q = _vector(args.q, robot.n, "--q") * factor
    qd = np.zeros(robot.n) if args.qd is None else _vector(args.qd, robot.n, "--qd") * factor
    if robot.m != robot.n:
        TaskModel(JointModel(robot))  # raises the clear InputError
    check_finite_at(robot, q[None], unit="deg" if args.deg else "rad")  # before compiling
    with np.errstate(all="ignore"):
        values = numeric_model(robot, q, qd)
    _check_finite(robot, values, q, args.deg)
    if args.json:
        print(dumps(values))
        return 0
    np.set_printoptions(precision=6, suppress=False)
    for k in KEYS:
        v = values[k]
        shown = "undefined (det J = 0: singular configuration)" if v is None else np.array(v)
        print(
            f"{k} =\n{shown}"
            if isinstance(shown, np.ndarray) and shown.ndim > 0
            else f"{k} = {shown}"
        )
    return 0
