"""Scenario files (TOML): a robot, a gain set, an environment, targets, a workspace, sampling.

See ``docs/file-format.md`` for every field, its meaning and unit. :func:`load_scenario` applies
``--set section.key=value`` overrides and a ``--workspace`` string before validating, so an
override is checked exactly like a value in the file.

Force convention. Eq. (1) has ``tau - J^T f_e``: f_e is the force the robot exerts on the
environment. A force sensor at the wrist reads the force the environment exerts on the robot,
which is -f_e. The file states which one f_d is (``targets.force_convention``); the spec keeps
both, and :attr:`Targets.f_d_eq1` is the one the controller (7) and the analysis use.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fpc_verify.errors import InputError
from fpc_verify.limits import clip, exceeded, limit
from fpc_verify.model.finite import box_points, check_finite_at
from fpc_verify.model.robot import Robot, load_robot
from fpc_verify.model.tomlio import Table, read_toml
from fpc_verify.model.units import joint_factors, unit_factor

SATURATIONS = ("sigma_h", "sigma_s")
FORCE_CONVENTIONS = ("sensor", "eq1")
#: "world": the paper's (7) in task coordinates x; "wall": (7) in z = R x, R with rows (t, n)
#: of the plane (t = (-n_2, n_1)), gains given per wall-frame axis (Proposition 1'').
FRAMES = ("world", "wall")
GAIN_KEYS = ("K_P", "K_F", "K_D", "A", "B", "M_P", "M_F", "M_D", "M_E", "L_P", "L_F", "L_D", "L_E")


@dataclass(frozen=True)
class Gains:
    """Controller (7), (9)-(10) gains: diagonal entries, one per task coordinate.

    ``saturation`` maps each term (``"P"``, ``"F"``, ``"D"``, ``"E"``) to the generalized
    saturation it uses, (44)-(49); ``L`` is the linear range of a ``sigma_s`` term (``None`` for
    ``sigma_h``, whose linear range is M).
    """

    K_P: tuple[float, ...]
    K_F: tuple[float, ...]
    K_D: tuple[float, ...]
    A: tuple[float, ...]
    B: tuple[float, ...]
    M_P: tuple[float, ...]
    M_F: tuple[float, ...]
    M_D: tuple[float, ...]
    M_E: tuple[float, ...]
    L_P: tuple[float, ...] | None
    L_F: tuple[float, ...] | None
    L_D: tuple[float, ...] | None
    L_E: tuple[float, ...] | None
    saturation: dict[str, str]


@dataclass(frozen=True)
class Environment:
    """Either a unilateral plane contact or the spring (4).

    Plane: contact when ``n . (x - point) < 0`` with ``n`` the outward unit normal (pointing to
    free space); the environment pushes back with ``stiffness * depth`` (+ damping) along n.
    Spring (4): f_e = K_e (x - x_e) with diagonal K_e, acting everywhere.
    ``force_bound`` is M_e of (5), the bound of the environment's force, if any.
    """

    kind: str
    point: tuple[float, ...] | None = None
    normal: tuple[float, ...] | None = None
    stiffness: float | None = None
    damping: float = 0.0
    K_e: tuple[float, ...] | None = None
    x_e: tuple[float, ...] | None = None
    force_bound: tuple[float, ...] | None = None
    #: a diagonal K_e as a source printed it (plane only): compared with the plane's, never used
    printed_K_e: tuple[float, ...] | None = None

    def stiffness_matrix(self) -> list[list[float]]:
        """K_e in (4) (:func:`fpc_verify.model.plane.stiffness_matrix`: a recheck asks only for a
        plane's, to refute Assumption 2)."""
        from fpc_verify.model.plane import stiffness_matrix

        return stiffness_matrix(self)


@dataclass(frozen=True)
class Targets:
    x_d: tuple[float, ...]
    f_d: tuple[float, ...]
    force_convention: str

    @property
    def f_d_eq1(self) -> tuple[float, ...]:
        """f_d as the force the robot exerts on the environment, the f_e of (1), (4), (7)."""
        return self.f_d if self.force_convention == "eq1" else tuple(-f for f in self.f_d)


@dataclass(frozen=True)
class Sensors:
    encoder_counts: float | None  # counts per revolution; None: no quantisation
    position_noise: float  # rad, standard deviation
    force_noise: float  # N, standard deviation
    seed: int


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. Angles in radians, everything in SI."""

    name: str
    source: str
    robot: Robot
    gains: Gains
    environment: Environment
    targets: Targets
    q0: tuple[float, ...]
    workspace: tuple[tuple[float, float], ...]
    sample_time: float
    duration: float
    substeps: int
    sensors: Sensors
    raw: dict[str, Any]
    #: the controller's frame, :data:`FRAMES`; with "wall" the gains are per (t, n) axis
    frame: str = "world"

    @property
    def m(self) -> int:
        return self.robot.m


def _diag(tab: Table, name: str, m: int, positive=True, default=None):
    if default is not None and not tab.has(name):
        return default
    return tuple(tab.numbers(name, m, positive=positive, nonneg=not positive))


def _gains(tab: Table, m: int) -> Gains:
    tab.unknown_keys({*GAIN_KEYS, "saturation"})
    sat = tab.table("saturation", default={}, keys={"P", "F", "D", "E"})
    kinds = {
        t: sat.string(t, default=d, choices=SATURATIONS)
        for t, d in (("P", "sigma_s"), ("F", "sigma_s"), ("D", "sigma_h"), ("E", "sigma_s"))
    }
    vals = {k: _diag(tab, k, m) for k in GAIN_KEYS if not k.startswith("L_")}
    for t in "PFDE":
        key = f"L_{t}"
        if kinds[t] == "sigma_h" and tab.has(key):
            raise tab.error(key, f"given, but term {t} uses sigma_h (44), whose linear range is M")
        vals[key] = _diag(tab, key, m) if kinds[t] == "sigma_s" else None
        # no L for sigma_h; for sigma_s, L and M both have m entries
        for j, (lj, Mj) in enumerate(zip(vals[key] or (), vals[f"M_{t}"], strict=False)):
            if not lj < Mj:
                raise InputError(
                    tab.source,
                    f"{tab.key(key)}[{j}]",
                    f"sigma_s (45)-(46) needs 0 < L < M, got L = {lj:g}, M = {Mj:g}",
                )
    return Gains(**vals, saturation=kinds)


def _environment(tab: Table, m: int) -> Environment:
    if tab.string("type", choices=("plane", "spring")) == "plane":
        from fpc_verify.model.plane import plane_environment

        return plane_environment(tab, m)
    tab.unknown_keys({"type", "K_e", "x_e", "force_bound"})
    return Environment(
        "spring",
        K_e=tuple(tab.numbers("K_e", m, positive=True)),
        x_e=tuple(tab.numbers("x_e", m)),
        force_bound=_diag(tab, "force_bound", m, default=()) or None,
    )


def load_scenario(
    path: str | Path, overrides: list[str] = (), workspace: str | None = None
) -> Scenario:
    """Read, override and validate a scenario file.

    Parameters
    ----------
    path
        Scenario TOML; its ``scenario.robot`` is resolved relative to the scenario file.
    overrides
        ``section.key=value`` strings (TOML values), applied before validation.
    workspace
        ``"q1=20:70,q2=-80:-30"`` in degrees, replacing ``[workspace]``.
    """
    data = read_toml(path)  # a new dict: overrides may change it
    if not overrides and workspace is None:
        return _validate(data, str(path), Path(path), None)
    from fpc_verify.model.scenario_input import validate_with_options

    return validate_with_options(data, str(path), Path(path), overrides, workspace)


def _validate(data: dict, source: str, path: Path, workspace: str | None) -> Scenario:
    top = Table(data, source)
    top.unknown_keys(
        {
            "scenario",
            "gains",
            "environment",
            "targets",
            "initial",
            "workspace",
            "simulation",
            "sensors",
            "notes",
            "controller",
        }
    )
    meta = top.table("scenario", keys={"name", "robot", "description"})
    robot_path = path.parent / meta.string("robot")
    robot = load_robot(robot_path)
    m = robot.m
    joints = [s.name for s in robot.q]
    if workspace is not None:
        from fpc_verify.model.scenario_input import parse_workspace

        data["workspace"] = parse_workspace(workspace, joints, robot.types)
        top = Table(data, source)

    ctl = top.table("controller", default={}, keys={"frame"})
    frame = ctl.string("frame", default="world", choices=FRAMES)
    if frame == "wall":  # gains by axis name, a plane, m = 2: model/plane.py
        from fpc_verify.model.plane import wall_gains_and_environment

        gains, env = wall_gains_and_environment(top, ctl, m)
    else:
        gains = _gains(top.table("gains"), m)
        env = _environment(top.table("environment"), m)

    tg = top.table("targets", keys={"x_d", "f_d", "force_convention"})
    targets = Targets(
        tuple(tg.numbers("x_d", m)),
        tuple(tg.numbers("f_d", m)),
        tg.string("force_convention", choices=FORCE_CONVENTIONS),
    )

    ini = top.table("initial", keys={"q", "unit"})
    # per joint: an angle unit for revolute, a length unit for prismatic joints (model/units.py)
    facs = joint_factors(ini.get("unit"), robot.types, joints, source, ini.key("unit"))
    q0 = tuple(v * float(f) for v, f in zip(ini.numbers("q", robot.n), facs, strict=True))

    ws = top.table("workspace", keys={"unit", *joints})
    wfacs = joint_factors(ws.get("unit"), robot.types, joints, source, ws.key("unit"))
    box = []
    for j, wf in zip(joints, wfacs, strict=True):
        lo, hi = ws.numbers(j, 2)
        if not lo < hi:
            raise ws.error(j, f"empty range: lower {lo:g} must be below upper {hi:g}")
        box.append((lo * float(wf), hi * float(wf)))
    if robot.pitch_cos2 is not None:  # ZYX task angles: pitch = +/-90 deg (serial chains only)
        from fpc_verify.model.chain import refuse_pitch_singularity

        refuse_pitch_singularity(robot, box, source)

    sim = top.table("simulation", keys={"sample_time", "duration", "substeps", "unit"})
    tfac = float(unit_factor(sim.get("unit", "s"), source, sim.key("unit")))
    sample_time = sim.number("sample_time", positive=True) * tfac
    duration = sim.number("duration", positive=True) * tfac
    substeps = sim.get("substeps", 4)
    if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
        raise sim.error("substeps", f"must be a positive integer, got {clip(repr(substeps))}")
    if substeps > limit("max_substeps"):
        raise exceeded(source, sim.key("substeps"), f"{substeps} substeps", "max_substeps")
    steps = duration / sample_time
    if not steps <= limit("max_steps"):  # also catches inf from a tiny sample_time
        raise exceeded(
            source,
            "simulation",
            f"duration / sample_time = {steps:.3g} steps",
            "max_steps",
        )

    sen = top.table("sensors", default={})
    sen.unknown_keys({"encoder_counts_per_rev", "position_noise_rad", "force_noise_N", "seed"})
    counts = sen.get("encoder_counts_per_rev", None)
    if counts is not None:
        counts = sen.number("encoder_counts_per_rev", positive=True)
        if counts < 1:
            raise sen.error("encoder_counts_per_rev", f"must be at least 1, got {counts:g}")
    seed = sen.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise sen.error("seed", "must be an integer in [0, 2^63)")
    sensors = Sensors(
        counts,
        sen.number("position_noise_rad", 0.0, nonneg=True),
        sen.number("force_noise_N", 0.0, nonneg=True),
        seed,
    )
    # The model must be finite and real where the tool evaluates it: on the box and at q(0)
    # (the points in radians, an error shows them in degrees).
    check_finite_at(robot, box_points(box, [q0]), unit="deg")

    return Scenario(
        name=meta.string("name"),
        source=source,
        robot=robot,
        gains=gains,
        environment=env,
        targets=targets,
        q0=q0,
        workspace=tuple(box),
        sample_time=sample_time,
        duration=duration,
        substeps=substeps,
        sensors=sensors,
        raw=data,
        frame=frame,
    )
