"""A serial kinematic chain -> x(q), H(q), g(q) by Lagrange sums; shared by the DH and URDF forms.

Each joint i is ``pre_i * M_i(q_i + offset_i) * post_i`` with fixed homogeneous transforms
``pre_i``, ``post_i`` and the motion ``M_i``: a rotation about the unit ``axis`` (revolute) or a
translation along it (prismatic), in the frame reached by ``pre_i``. Frame i is the product of
the base transform and joints 1..i. A rigid body is fixed to frame i by a transform ``X``; its
centre of mass ``com`` and inertia tensor about the centre of mass are given in the body frame.

* H(q) = sum_b m_b J_vb^T J_vb + J_wb^T R_b I_b R_b^T J_wb + diag(G_i^2 I_m,i)  (kinetic energy,
  the last term the rotor inertia reflected through gear ratio G_i),
* g(q) = dU/dq with U = -sum_b m_b g0 . p_cb                       (potential energy),

with p_cb the world position of body b's centre of mass and J_vb, J_wb its linear and angular
Jacobians. Everything stays exact (rational arithmetic on trigonometric polynomials in Fourier
form, :mod:`fpc_verify.model.fourier`), so two files that describe the same robot in different
forms give the same model.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from fpc_verify.errors import InputError
from fpc_verify.model.fourier import Basis, Trig, TrigMatrix

AXES = {"x": 0, "y": 1, "z": 2}
ORIENTATION = ("roll", "pitch", "yaw")
TASK_NAMES = (*AXES, *ORIENTATION)


@dataclass(frozen=True)
class ChainJoint:
    """One joint: ``pre * motion(q + offset) * post``; ``axis`` a unit vector in ``pre``'s frame."""

    kind: str  # "revolute" or "prismatic"
    pre: sp.Matrix
    axis: sp.Matrix
    post: sp.Matrix
    offset: sp.Expr = sp.Integer(0)


@dataclass(frozen=True)
class Body:
    """A rigid body fixed to frame ``frame`` (0-based joint index) by the transform ``X``."""

    frame: int
    X: sp.Matrix
    mass: sp.Expr
    com: sp.Matrix
    inertia: sp.Matrix


def hom(R: sp.Matrix, p: sp.Matrix) -> sp.Matrix:
    """The 4x4 homogeneous transform of rotation R and translation p."""
    return sp.Matrix(sp.BlockMatrix([[R, p], [sp.zeros(1, 3), sp.ones(1, 1)]]))


def rot_x(t) -> sp.Matrix:
    return sp.Matrix([[1, 0, 0], [0, sp.cos(t), -sp.sin(t)], [0, sp.sin(t), sp.cos(t)]])


def rot_y(t) -> sp.Matrix:
    return sp.Matrix([[sp.cos(t), 0, sp.sin(t)], [0, 1, 0], [-sp.sin(t), 0, sp.cos(t)]])


def rot_z(t) -> sp.Matrix:
    return sp.Matrix([[sp.cos(t), -sp.sin(t), 0], [sp.sin(t), sp.cos(t), 0], [0, 0, 1]])


def rpy_matrix(roll, pitch, yaw) -> sp.Matrix:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    return rot_z(yaw) * rot_y(pitch) * rot_x(roll)


def trans(p) -> sp.Matrix:
    return hom(sp.eye(3), sp.Matrix(p))


def rotation_about(axis: sp.Matrix, t) -> sp.Matrix:
    """Rotation by t about a unit axis (Rodrigues); the plain Rx/Ry/Rz for a coordinate axis."""
    for k, rot in enumerate((rot_x, rot_y, rot_z)):
        e = sp.zeros(3, 1)
        e[k] = 1
        if axis == e:
            return rot(t)
        if axis == -e:
            return rot(-t)
    ux, uy, uz = axis
    K = sp.Matrix([[0, -uz, uy], [uz, 0, -ux], [-uy, ux, 0]])
    return sp.eye(3) + sp.sin(t) * K + (1 - sp.cos(t)) * K * K


def motion(joint: ChainJoint, qi) -> sp.Matrix:
    t = qi + joint.offset
    if joint.kind == "revolute":
        return hom(rotation_about(joint.axis, t), sp.zeros(3, 1))
    return trans(joint.axis * t)


def zyx_angles(R: sp.Matrix) -> dict[str, sp.Expr]:
    """ZYX (yaw-pitch-roll) angles of R = Rz(yaw) Ry(pitch) Rx(roll), for |pitch| < pi/2.

    At pitch = +/-pi/2 (``R[2, 0] = -/+1``) the representation is singular: roll and yaw are
    not determined and the task Jacobian is unbounded (see :func:`pitch_cosine_squared`).
    """
    return {
        "roll": sp.atan2(R[2, 1], R[2, 2]),
        "pitch": sp.atan2(-R[2, 0], sp.sqrt(R[2, 1] ** 2 + R[2, 2] ** 2)),
        "yaw": sp.atan2(R[1, 0], R[0, 0]),
    }


def chain_model(
    joints: list[ChainJoint],
    q: tuple[sp.Symbol, ...],
    bodies: list[Body],
    g0: sp.Matrix,
    task: list[str],
    base: sp.Matrix | None = None,
    tool: sp.Matrix | None = None,
    rotor: list[sp.Expr] | None = None,
    taken: set[str] = frozenset(),
):
    """x(q), H(q), g(q), the tip's rotation and the constant angles of a serial chain.

    Computed in exact Fourier form (:mod:`fpc_verify.model.fourier`): every product of sines
    and cosines is linearised as it is formed, constant angles (a URDF's ``rpy``, a DH offset)
    stay inside the arguments exactly as written, and each entry comes back to sympy once as a
    flat sum of ``c * cos(k . q + phi)`` / ``c * sin(k . q + phi)``.

    A constant angle that is not a rational multiple of pi (e.g. rpy = 1.57079632679, a joint
    locked at 0.3 rad) becomes a parameter ``angle_c<k>`` with that exact value, so that the exact
    identity checks see it as an angle (sin^2 + cos^2 = 1) and not as an opaque number.

    Parameters
    ----------
    joints, q
        The joints in order from the base and their variables (SI: rad, m).
    bodies
        Rigid bodies, each fixed to one moving frame.
    g0
        Gravity acceleration in the world frame.
    task
        Task coordinates: ``x``, ``y``, ``z`` of the tool point, ``roll``, ``pitch``, ``yaw``.
    base, tool
        World <- frame 0 and last frame -> tool frame (identity by default).
    rotor
        Reflected rotor inertias G_i^2 I_m,i added to H's diagonal.
    taken
        Symbol names already in use (the ``angle_c<k>`` names avoid them).

    Returns
    -------
    x, H, g, R_tip, phases
        ``phases``: ``(symbol, exact value)`` of each constant angle made a parameter.
    """
    n = len(q)
    base = sp.eye(4) if base is None else base
    tool = sp.eye(4) if tool is None else tool
    moves = [motion(j, qi) for j, qi in zip(joints, q, strict=True)]
    rotor = [sp.Integer(0)] * n if rotor is None else list(rotor)
    given = [base, tool, g0, sp.Matrix(rotor), *moves]
    for j in joints:
        given += [j.pre, j.post, j.axis]
    for b in bodies:
        given += [b.X, b.com, b.inertia, sp.Matrix([b.mass])]
    basis = Basis.for_expressions((e for M in given for e in M), angles=q)
    conv = lambda M: TrigMatrix.convert(basis, M)  # noqa: E731
    zero = Trig(basis)

    T = conv(base)
    axes, frames = [], []
    for joint, M in zip(joints, moves, strict=True):
        Tj = T * conv(joint.pre)
        axes.append(Tj.block(0, 3, 0, 3) * conv(joint.axis))
        T = Tj * conv(M) * conv(joint.post)
        frames.append(T)
    H = [[zero for _ in range(n)] for _ in range(n)]
    U = zero
    g0_t = conv(g0)
    for b in bodies:
        Tb = frames[b.frame] * conv(b.X)
        p_c = (Tb * conv(sp.Matrix([*b.com, 1]))).block(0, 3, 0, 1)
        Jv = TrigMatrix([[p_c[k, 0].diff(qj) for qj in q] for k in range(3)])
        Jw = TrigMatrix(
            [
                [
                    axes[j][k, 0] if j <= b.frame and joints[j].kind == "revolute" else zero
                    for j in range(n)
                ]
                for k in range(3)
            ]
        )
        Rw = Tb.block(0, 3, 0, 3).T() * Jw  # body-frame angular-velocity Jacobian
        IRw = conv(b.inertia) * Rw
        m = basis.domain.from_sympy(b.mass)
        for i in range(n):
            for j in range(i, n):
                acc = H[i][j]
                for k in range(3):
                    acc = acc + (Jv[k, i] * Jv[k, j]).scale(m) + Rw[k, i] * IRw[k, j]
                H[i][j] = acc
        for k in range(3):
            U = U - (g0_t[k, 0] * p_c[k, 0]).scale(m)
    rot = [basis.convert(r) for r in rotor]
    T_tip = T * conv(tool)
    names, phases = _phase_names(basis.angles, taken)
    Hm = sp.zeros(n, n)
    for i in range(n):
        Hm[i, i] = (H[i][i] + rot[i]).as_expr(names)
        for j in range(i + 1, n):
            Hm[i, j] = Hm[j, i] = H[i][j].as_expr(names)
    R_tip = T_tip.block(0, 3, 0, 3).as_matrix(names)
    coords = {a: T_tip[k, 3].as_expr(names) for a, k in AXES.items()}
    if any(a in ORIENTATION for a in task):
        coords |= zyx_angles(R_tip)
    x = sp.Matrix([coords[a] for a in task])
    g = sp.Matrix([U.diff(qi).as_expr(names) for qi in q])
    return x, Hm, g, R_tip, phases


def _phase_names(angles: list[sp.Expr], taken) -> tuple[list[sp.Expr], list]:
    """Generators as they appear in the model: a number that is not a rational multiple of pi
    becomes a symbol ``angle_c<k>`` (its value returned beside it); symbols and pi-multiples
    stay."""
    names, phases, k = [], [], 0
    for a in angles:
        if a.free_symbols or (a / sp.pi).is_Rational:
            names.append(a)
            continue
        k += 1
        name = f"angle_c{k}"
        while name in taken:
            name += "_"
        sym = sp.Symbol(name, real=True)
        names.append(sym)
        phases.append((sym, a))
    return names, phases


def pitch_cosine_squared(R_tip: sp.Matrix) -> sp.Expr:
    """cos(pitch)^2 = 1 - R[2, 0]^2: zero exactly at the ZYX representation singularity."""
    basis = Basis.for_expressions([R_tip[2, 0]])
    r = basis.convert(R_tip[2, 0])
    return (Trig.constant(basis, 1) - r * r).as_expr()


def _psd(M: sp.Matrix) -> bool:
    """Exact positive semidefiniteness of a symmetric 3x3 number matrix: all principal minors."""
    idx = ((0,), (1,), (2,), (0, 1), (0, 2), (1, 2), (0, 1, 2))
    return all(bool(M.extract(list(s), list(s)).det() >= 0) for s in idx)


def check_inertia(mass, inertia: sp.Matrix, values, source: str, mass_key: str, key: str) -> None:
    """A link's mass and inertia tensor about its centre of mass must be physical.

    mass >= 0; a massless link has zero inertia; the tensor is symmetric, positive semidefinite
    and its principal moments satisfy the triangle inequality I_1 + I_2 >= I_3. The last holds
    exactly when tr(I)/2 * E - I (the centre-of-mass second-moment matrix) is also semidefinite,
    so both are exact principal-minor checks. Values with free symbols are left to later checks.
    """
    if sp.expand(inertia - inertia.T) != sp.zeros(3, 3):
        raise InputError(source, key, "inertia tensor not symmetric")
    m = sp.sympify(mass).xreplace(values)
    if m.is_number:
        if m < 0:
            raise InputError(
                source,
                mass_key,
                f"non-positive mass: {float(m):g} (only 0, with a zero tensor: a massless link)",
            )
    I_v = inertia.xreplace(values)
    if not all(e.is_number for e in I_v):
        return
    if m.is_number and m == 0 and I_v != sp.zeros(3, 3):
        raise InputError(source, key, "a massless link (mass 0) must have zero inertia")
    if not _psd(I_v):
        raise InputError(source, key, "inertia tensor not positive semidefinite")
    if not _psd(I_v.trace() / 2 * sp.eye(3) - I_v):
        raise InputError(
            source, key, "inertia tensor violates the triangle inequality I1 + I2 >= I3"
        )


def check_rotation(R: sp.Matrix, source: str, key: str) -> None:
    if sp.simplify(R.T * R - sp.eye(3)) != sp.zeros(3, 3) or sp.simplify(R.det() - 1) != 0:
        raise InputError(source, key, "not a rotation matrix (R^T R = I, det R = 1)")


def refuse_pitch_singularity(robot, box, source: str) -> None:
    """Refuse a workspace box unless cos(pitch) != 0 on it is proved (pitch = +/-90 deg).

    The decision is :func:`fpc_verify.paper.pitch.prove_pitch_regular` (ball arithmetic of the
    kernel): a box is accepted only when cos(pitch)^2 > 0 is *proved* on it; otherwise the
    one-line error says whether the box provably contains the singularity (an exact zero) or
    whether positivity could merely not be proved.
    """
    if robot.pitch_cos2 is None:
        return
    from fpc_verify.kernel.status import PROVED
    from fpc_verify.paper.pitch import prove_pitch_regular

    status, evidence = prove_pitch_regular(robot, box)
    if status != PROVED:
        raise InputError(
            source,
            "workspace",
            f"the box may reach pitch = +/-90 deg, the ZYX representation singularity where roll "
            f"and yaw are undefined and J is unbounded: {evidence}; shrink the workspace box or "
            "drop pitch from the task",
        )


def chain_parts(form: str, top, urdf, q, types, symbols, parameters):
    """x, H, g, F, T, task names, the chain's constant angles (as parameters) and cos^2(pitch)
    (or None) of a robot file in the DH or URDF form; ``urdf`` is (its table, its joints),
    ``parameters`` the file's :class:`~fpc_verify.model.robot.Parameter` list."""
    from fpc_verify.model.robot import Parameter

    values = {p.symbol: p.value for p in parameters}

    if form == "dh":
        from fpc_verify.model.dh import dh_model

        x, H, g, F, T, names, R_tip, phases = dh_model(top.table("dh"), q, types, symbols, values)
    else:
        from fpc_verify.model.urdf import urdf_model

        x, H, g, F, T, names, R_tip, phases = urdf_model(*urdf, q, symbols, values)
    # constant angles of the chain (not rational multiples of pi) as exact parameters
    params = [Parameter(s, v, "rad", "constant angle of the chain") for s, v in phases]
    pitch_cos2 = pitch_cosine_squared(R_tip) if "pitch" in names else None
    return x, H, g, F, T, names, params, pitch_cos2
