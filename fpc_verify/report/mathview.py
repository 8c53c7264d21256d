"""The robot model (1) as LaTeX and presentation MathML, from sympy's printers.

Small matrices are shown whole; a large one entry by entry, each sum broken into lines of a
few terms (LaTeX cannot break a formula by itself, MathML in a browser neither). Velocity
symbols ``q1_dot`` print as a dotted q with subscript 1.
"""

from __future__ import annotations

import sympy as sp
from sympy.printing.conventions import split_super_sub
from sympy.printing.mathml import mathml

from fpc_verify.model.symbolic import JointModel

WHOLE_MAX = 420  # LaTeX characters: above this a matrix is shown entry by entry
ROW_MAX = 140  # LaTeX characters of one matrix row shown whole
LINE_MAX = 95  # LaTeX characters of one line of a broken entry
COMBINING_DOT = "\u0307"


def _dotted(qsym: sp.Symbol, for_mathml: bool) -> sp.Symbol:
    name, sup, sub = split_super_sub(qsym.name)
    tail = "".join("_" + s for s in sub) + "".join("^" + s for s in sup)
    return sp.Symbol(f"{name}{COMBINING_DOT}{tail}" if for_mathml else f"{name}dot{tail}")


def renamer(robot, for_mathml: bool) -> dict:
    return {qd: _dotted(q, for_mathml) for q, qd in zip(robot.q, robot.qd, strict=True)}


def _ml(expr) -> str:
    return mathml(expr, printer="presentation")


def _terms(expr: sp.Expr, tex_names: dict, ml_names: dict) -> list[dict]:
    """The summands of ``expr`` as (sign, |term|) in LaTeX and MathML (same order in both)."""
    out = []
    for t in sp.Add.make_args(expr):
        neg = t.could_extract_minus_sign()
        a = -t if neg else t
        out.append(
            {
                "sign": "-" if neg else "+",
                "tex": sp.latex(a.xreplace(tex_names)),
                "ml": _ml(a.xreplace(ml_names)),
            }
        )
    return out


def _lines(expr: sp.Expr, tex_names: dict, ml_names: dict) -> list[list[dict]]:
    """``expr``'s terms grouped into lines of at most ``LINE_MAX`` LaTeX characters."""
    lines, cur, width = [], [], 0
    for t in _terms(expr, tex_names, ml_names):
        if cur and width + len(t["tex"]) > LINE_MAX:
            lines.append(cur)
            cur, width = [], 0
        cur.append(t)
        width += len(t["tex"]) + 3
    if cur:
        lines.append(cur)
    for k, line in enumerate(lines):
        for i, t in enumerate(line):
            t["lead"] = k == 0 and i == 0  # a leading "+" is not printed
    return lines


ARG_ML = {"q": _ml(sp.Symbol("q")), "qd": _ml(sp.Symbol("q" + COMBINING_DOT))}


def matrix_view(
    key: str,
    args: tuple[str, ...],
    symbol_tex: str,
    title: str,
    M: sp.Matrix,
    tex_names: dict,
    ml_names: dict,
    symmetric: bool = False,
) -> dict:
    """One matrix: whole (``tex``, ``ml``) when small, else ``entries`` with broken lines.

    ``args`` names the arguments shown on the left-hand side (``"q"``, ``"qd"``)."""
    Mt, Mm = M.xreplace(tex_names), M.xreplace(ml_names)
    tex = sp.latex(Mt)
    view = {
        "key": key,
        "args_ml": [ARG_ML[a] for a in args],
        "symbol_tex": symbol_tex,
        "title": title,
        "shape": list(M.shape),
        "tex": None,
        "ml": None,
        "entries": [],
        "rows": [],
    }
    row_width = max((sum(len(sp.latex(e)) for e in Mt.row(i)) for i in range(M.rows)), default=0)
    view["whole"] = len(tex) <= WHOLE_MAX and row_width <= ROW_MAX
    if view["whole"]:
        view["tex"], view["ml"] = tex, _ml(Mm)
        return view
    rows, cols = M.shape
    for i in range(rows):
        for j in range(cols):
            if symmetric and j < i:
                continue
            if M[i, j] == 0:
                continue
            idx = f"{i + 1}{j + 1}" if cols > 1 else f"{i + 1}"
            lines = _lines(M[i, j], tex_names, ml_names)
            view["entries"].append({"index": idx, "lines": lines})
            # the same lines flattened for one LaTeX align*: a label on each entry's first row
            view["rows"] += [
                {"label": idx if k == 0 else None, "terms": line} for k, line in enumerate(lines)
            ]
    view["zero_note"] = "entries not listed are 0" + (
        "; symmetric: lower triangle omitted" if symmetric else ""
    )
    return view


def model_view(robot) -> dict:
    """H, C (Christoffel), g, F, x(q), J of (1) and the parameter table, for the report."""
    jm = JointModel(robot)
    tn, mn = renamer(robot, False), renamer(robot, True)
    mats = [
        matrix_view("H", ("q",), "H(q)", "inertia matrix of (1)", robot.H, tn, mn, symmetric=True),
        matrix_view(
            "C",
            ("q", "qd"),
            r"C(q,\dot{q})",
            "Coriolis matrix of (1), from the "
            "Christoffel symbols of H (so that Hdot - 2C is skew-symmetric)",
            jm.C,
            tn,
            mn,
        ),
        matrix_view("g", ("q",), "g(q)", "gravity vector of (1)", robot.g, tn, mn),
        matrix_view("F", (), "F", "viscous friction of (1)", robot.F, tn, mn),
        matrix_view("x", ("q",), "x(q)", "direct kinematics (task coordinates)", robot.x, tn, mn),
        matrix_view("J", ("q",), "J(q)", "Jacobian dx/dq", jm.J, tn, mn),
    ]
    params = []
    for p in robot.parameters:
        params.append(
            {
                "tex": sp.latex(p.symbol),
                "ml": _ml(p.symbol),
                "name": p.symbol.name,
                "value": _value_text(p.value),
                "unit": p.unit,
                "note": p.note,
            }
        )
    task = robot.m == robot.n
    return {
        "name": robot.name,
        "source": robot.source,
        "form": robot.form,
        "n": robot.n,
        "m": robot.m,
        "joints": [s.name for s in robot.q],
        "task_names": list(robot.task_names),
        "torque_limits": [_value_text(t) for t in robot.T],
        "matrices": mats,
        "parameters": params,
        "notes": list(robot.notes),
        "has_C_given": robot.C_given is not None,
        "task_space": task,  # the templates say how (3) is built, or why it is not
    }


def _value_text(v) -> str:
    v = sp.nsimplify(v) if not isinstance(v, sp.Basic) else v
    if v.is_Integer:
        return str(int(v))
    if v.is_Rational:
        f = float(v)
        short = f"{f:.10g}"
        return short if sp.Rational(short) == v else f"{v} ≈ {f:.8g}"
    return f"{float(v):.10g}" if v.is_number else sp.sstr(v)
