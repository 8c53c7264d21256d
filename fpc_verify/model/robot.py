"""Robot files (TOML) -> a validated :class:`Robot` spec.

Two forms give the same internal model (see ``docs/file-format.md``):

* ``form = "explicit"``: x(q), the upper triangle of H(q), g(q) or a potential U(q), diagonal
  viscous friction F and torque limits T, written as expressions;
* ``form = "dh"``: a standard or modified Denavit-Hartenberg table with each link's mass, centre of
  mass, inertia tensor and motor; H and g are derived (:mod:`fpc_verify.model.dh`);
* ``form = "urdf"``: a chain ``base_link`` -> ``tip_link`` of a URDF file
  (:mod:`fpc_verify.model.urdf`), derived the same way (:mod:`fpc_verify.model.chain`).

Joint variables are SI: radians for revolute, metres for prismatic joints.

Every expression goes through the whitelist parser :func:`fpc_verify.model.expr.parse_expr`.
Parameters
keep their symbols in H, x, g, ...; their exact SI values travel alongside in ``Robot.values``,
so identities can be checked for all parameter values or for the file's values.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field, replace
from pathlib import Path

import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.model.expr import parse_expr
from fpc_verify.model.tomlio import Table, read_toml
from fpc_verify.model.units import per_joint, unit_factor

RESERVED = {"pi", "t"}


@dataclass(frozen=True)
class Parameter:
    """A named robot constant: its symbol, exact SI value, the unit it was written in, a note."""

    symbol: sp.Symbol
    value: sp.Expr
    unit: str
    note: str = ""


@dataclass(frozen=True)
class Robot:
    """A validated robot: symbolic kinematics and dynamics in joint space, eq. (1).

    Attributes
    ----------
    q, qd
        Joint position and velocity symbols (velocity of ``q1`` is ``q1_dot``).
    x
        Task coordinates x(q) (m x 1), the direct kinematics K(q) of section 2.
    H, g, F
        Inertia matrix (n x n, symmetric), gravity vector (n x 1), diagonal viscous friction.
    T
        Torque limits T_i of Assumption 1, in N m (exact rationals).
    C_given
        A Coriolis matrix copied from a source, if the file has one: compared, never used.
    types
        ``"revolute"`` (q in rad) or ``"prismatic"`` (q in m), one per joint.
    pitch_cos2
        With a ZYX ``pitch`` task coordinate: cos(pitch)^2 as a function of q, zero at the
        representation singularity (pitch = +/-90 deg), which is refused like det J = 0.
    """

    name: str
    source: str
    form: str
    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    parameters: tuple[Parameter, ...]
    x: sp.Matrix
    H: sp.Matrix
    g: sp.Matrix
    F: sp.Matrix
    T: tuple[sp.Expr, ...]
    C_given: sp.Matrix | None = None
    task_names: tuple[str, ...] = ()
    notes: tuple[str, ...] = field(default=())
    types: tuple[str, ...] = ()
    pitch_cos2: sp.Expr | None = None

    @property
    def n(self) -> int:
        return len(self.q)

    @property
    def m(self) -> int:
        return self.x.shape[0]

    @property
    def values(self) -> dict[sp.Symbol, sp.Expr]:
        """Exact SI values of the parameters, for ``subs``."""
        return {p.symbol: p.value for p in self.parameters}

    def substituted(self) -> Robot:
        """The same robot with every parameter replaced by its exact value (no free parameters)."""
        vals = self.values
        parts = {k: getattr(self, k) for k in ("x", "H", "g", "F", "C_given", "pitch_cos2")}
        subbed = {k: None if v is None else v.xreplace(vals) for k, v in parts.items()}
        T = tuple(sp.sympify(t).xreplace(vals) for t in self.T)
        return replace(self, parameters=(), T=T, **subbed)


def _parameters(top: Table, taken: set[str]) -> list[Parameter]:
    tab = top.table("parameters", default={})
    params = []
    for name, spec in tab.data.items():
        key = tab.key(name)
        if not name.isidentifier() or name in RESERVED or name in taken:
            raise InputError(tab.source, key, "name is reserved or clashes with a joint name")
        if not isinstance(spec, dict):
            raise InputError(tab.source, key, 'expected a table like {value = 0.35, unit = "m"}')
        ptab = tab.table(name, keys={"value", "unit", "note"})
        value = parse_expr(ptab.number("value"), {}, tab.source, ptab.key("value"))
        factor = unit_factor(ptab.get("unit", None), tab.source, ptab.key("unit"))
        params.append(
            Parameter(
                sp.Symbol(name, real=True),
                value * factor,
                ptab.get("unit"),
                str(ptab.get("note", "")),
            )
        )
    return params


def _vector(tab: Table, key: str, length: int | None, symbols) -> sp.Matrix:
    items = tab.list(key, length)
    if not items:
        raise tab.error(key, "must not be empty")
    return sp.Matrix(
        [parse_expr(v, symbols, tab.source, f"{tab.key(key)}[{i}]") for i, v in enumerate(items)]
    )


def _square(tab: Table, key: str, n: int, symbols, symmetric: bool) -> sp.Matrix:
    """An n x n matrix given in full, or (when ``symmetric``) as its upper triangle rows."""
    rows = tab.list(key, n)
    M = sp.zeros(n, n)
    full = all(isinstance(r, list) and len(r) == n for r in rows)
    for i, row in enumerate(rows):
        first = 0 if (full or not symmetric) else i  # the column of row[0]
        if not isinstance(row, list) or len(row) != n - first:
            shape = "n entries" if not symmetric else f"{n - i} (upper triangle) or {n} entries"
            raise InputError(tab.source, f"{tab.key(key)}[{i}]", f"wrong shape: row needs {shape}")
        for k, v in enumerate(row):
            j = first + k
            M[i, j] = parse_expr(v, symbols, tab.source, f"{tab.key(key)}[{i}][{k}]")
            if symmetric and not full:
                M[j, i] = M[i, j]
    if symmetric and full:
        for i, j in itertools.combinations(range(n), 2):
            if sp.expand(M[i, j] - M[j, i]) != 0:
                raise InputError(
                    tab.source,
                    f"{tab.key(key)}[{i}][{j}]",
                    f"H not symmetric: H[{i}][{j}] != H[{j}][{i}]",
                )
    return M


def _limits(tab: Table, n: int, types) -> tuple[sp.Expr, ...]:
    """Torque (N m) or, for a prismatic joint, force (N) limits; ``unit`` one or one per joint."""
    lim = tab.table("torque_limits", keys={"values", "unit"})
    unit = lim.get("unit", None)
    if not isinstance(unit, list) and "prismatic" in types and "revolute" in types:
        raise lim.error("unit", 'mixed joints: give one unit per joint, e.g. ["N*m", "N"]')
    units, keys = per_joint(unit, n, tab.source, lim.key("unit"))
    factors = [unit_factor(u, tab.source, key) for u, key in zip(units, keys, strict=True)]
    vals = lim.numbers("values", n, positive=True)
    return tuple(sp.Rational(repr(v)) * f for v, f in zip(vals, factors, strict=True))


def _friction(tab: Table, n: int, symbols) -> sp.Matrix:
    if not tab.has("friction"):
        raise tab.error("friction", "missing field (diagonal viscous friction; use 0 for none)")
    return sp.diag(*_vector(tab, "friction", n, symbols))


def load_robot(path: str | Path) -> Robot:
    """Read and validate a robot file.

    Parameters
    ----------
    path
        A ``.toml`` robot file in the explicit, DH or URDF form.

    Returns
    -------
    Robot

    Raises
    ------
    InputError
        On any malformed, unknown or inconsistent field, naming file and key.
    """
    source = str(path)
    top = Table(read_toml(path), source)
    top.unknown_keys(
        {"robot", "joints", "parameters", "kinematics", "dynamics", "dh", "urdf", "notes"}
    )
    meta = top.table("robot", keys={"name", "form", "description"})
    form = meta.string("form", choices=("explicit", "dh", "urdf"))
    notes = top.get("notes", [])
    if not isinstance(notes, list) or not all(isinstance(s, str) for s in notes):
        raise top.error("notes", "expected a list of strings")
    urdf = None  # the [urdf] table and its chain's joints, for the URDF form
    if form == "urdf":
        from fpc_verify.model.urdf import urdf_joints

        urdf = urdf_joints(top, Path(path).parent)
        names, types = urdf[1].names, urdf[1].types
    else:
        joints = top.table("joints", keys={"names", "types"})
        names = joints.list("names")
        if not names:
            raise joints.error("names", "must not be empty")
        for i, nm in enumerate(names):
            if not isinstance(nm, str) or not nm.isidentifier() or nm in RESERVED:
                raise InputError(source, f"joints.names[{i}]", f"not a valid name: {nm!r}")
        if len(set(names)) != len(names):
            raise joints.error("names", "names repeat")
        types = joints.list("types", len(names), default=["revolute"] * len(names))
        for i, t in enumerate(types):
            if t not in ("revolute", "prismatic"):
                raise InputError(source, f"joints.types[{i}]", f"unknown joint type {t!r}")
    q = tuple(sp.Symbol(nm, real=True) for nm in names)
    qd = tuple(sp.Symbol(f"{nm}_dot", real=True) for nm in names)  # the velocity of q1: q1_dot
    params = _parameters(top, {s.name for s in q + qd})
    symbols = {p.symbol.name: p.symbol for p in params} | {s.name: s for s in q}
    n = len(q)
    C_given, pitch_cos2 = None, None

    if form == "explicit":
        kin = top.table("kinematics", keys={"x", "names"})
        x = _vector(kin, "x", None, symbols)
        task_names = kin.list("names", x.shape[0], default=[f"x{i + 1}" for i in range(len(x))])
        dyn = top.table("dynamics", keys={"H", "g", "U", "friction", "torque_limits", "C"})
        H = _square(dyn, "H", n, symbols, symmetric=True)
        if dyn.has("g") == dyn.has("U"):
            raise dyn.error("g", "give exactly one of g (vector) or U (potential energy)")
        if dyn.has("g"):
            g = _vector(dyn, "g", n, symbols)
        else:
            U = parse_expr(dyn.get("U"), symbols, source, dyn.key("U"))
            g = sp.Matrix([sp.diff(U, qi) for qi in q])
        F = _friction(dyn, n, symbols)
        T = _limits(dyn, n, types)
        if dyn.has("C"):
            C_given = _square(dyn, "C", n, symbols | {s.name: s for s in qd}, symmetric=False)
    else:  # a serial chain (DH or URDF): model/chain.py, loaded only for such robots
        from fpc_verify.model.chain import chain_parts

        parts = chain_parts(form, top, urdf, q, types, symbols, params)
        x, H, g, F, T, task_names, phases, pitch_cos2 = parts
        params += phases

    robot = Robot(
        name=meta.string("name"),
        source=source,
        form=form,
        q=q,
        qd=qd,
        parameters=tuple(params),
        x=x,
        H=H,
        g=g,
        F=F,
        T=T,
        C_given=C_given,
        task_names=tuple(task_names),
        notes=tuple(notes),
        types=tuple(types),
        pitch_cos2=pitch_cos2,
    )
    from fpc_verify.model.finite import check_substituted  # issue 14: finite with the values

    check_substituted(robot)
    return robot
