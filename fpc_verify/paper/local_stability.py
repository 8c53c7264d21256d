"""World-frame gains on a plane: what can still be said, locally, about the contact equilibrium.

With the paper's controller (7) in world axes and a plane K_e = k n n^T, neither Proposition 1'
nor 1'' applies: the static field N(x) = -s_F(K_F fbar(x)) - s_P(K_P xbar(x)) is not a gradient
when its Jacobian DN = -K_F K_e - K_P (linear zones) is not symmetric, i.e. its curl
DN_12 - DN_21 = k n_1 n_2 (k_F2 - k_F1) is nonzero. What remains checkable is the equilibrium in
contact and the linearised loop there:

1. x* solves (K_F K_e + K_P) x* = K_F (K_e p + f_d) + K_P x_d, valid while every saturation is in
   its linear zone and the contact is active, both checked in ball arithmetic;
2. q* with x(q*) = x* is enclosed by the Krawczyk test inside the workspace;
3. the Jacobian of the loop (1), (7), (13) at (q*, 0, 0) in joint space is derived symbolically
   (sympy, no hand-typed blocks) and enclosed over the Krawczyk box (ball arithmetic);
4. a quadratic Lyapunov function P proposed by an SDP (:mod:`fpc_verify.search.local_lyapunov`)
   is checked here: P > 0 and -(M^T P + P M) > 0 for every M in the enclosure, by Cholesky in
   ball arithmetic. Then Lyapunov's indirect method gives local exponential stability (cited);
5. otherwise, a right-half-plane root of the characteristic polynomial certified by a Routh
   table in ball arithmetic (for every M in the enclosure) refutes local stability; the caller
   adds a diverging simulated run from 1 mm off the equilibrium as the concrete witness.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import sympy as sp
from flint import arb, arb_mat, ctx, fmpq

from fpc_verify.kernel.arb import ball, compile_arb, hi_float, lo_float, mid_float
from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.paper.env_range import BoxKinematics
from fpc_verify.paper.equilibrium import krawczyk

PREC = 192
THEOREM = "Lyapunov's indirect method (Khalil, Nonlinear Systems, Thm 4.7)"


@dataclass(frozen=True)
class LocalStability:
    """The local verdict for world-frame gains on a plane (all numbers outward-rounded)."""

    status: str
    statement: str
    evidence: str
    curl: tuple[float, float] | None = None
    x_star: tuple[tuple[float, float], ...] | None = None
    q_star: tuple[tuple[float, float], ...] | None = None
    eigenvalues: tuple[str, ...] = ()
    cites: str | None = None
    uses: tuple[str, ...] = ()
    witness: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = {
            "status": self.status,
            "statement": self.statement,
            "evidence": self.evidence,
            "curl": None if self.curl is None else list(self.curl),
            "x_star": None if self.x_star is None else [list(v) for v in self.x_star],
            "q_star": None if self.q_star is None else [list(v) for v in self.q_star],
            "eigenvalues": list(self.eigenvalues),
            "witness": self.witness,
        }
        if self.cites:
            out["cites"], out["uses"] = self.cites, list(self.uses)
        return out


def _enc(a: arb) -> tuple[float, float]:
    return (float(lo_float(a)), float(hi_float(a)))


def _diag(v) -> list[list[arb]]:
    n = len(v)
    return [[ball(v[i]) if i == j else arb(0) for j in range(n)] for i in range(n)]


def _mat(rows) -> arb_mat:
    return arb_mat([[x for x in r] for r in rows])


def _L(L, j):
    return None if L is None else L[j]  # a sigma_h term has no L


def _linear_zone(kind: str, L, M) -> arb:
    return ball(L if kind == "sigma_s" else M)


def contact_equilibrium(sc) -> tuple[list[arb], list[arb], list[str]]:
    """x*, f* (balls) of the linear-zone contact equilibrium, and the conditions that fail.

    An empty list of failures means: in contact strictly, every saturation strictly inside its
    linear zone, so the loop is the linear one in a neighbourhood of (x*, 0, 0).
    """
    g, env, m = sc.gains, sc.environment, sc.m
    n = [ball(v) for v in env.normal]
    p = [ball(v) for v in env.point]
    k = ball(env.stiffness)
    Ke = _mat([[k * n[i] * n[j] for j in range(m)] for i in range(m)])
    KF, KP = _mat(_diag(g.K_F)), _mat(_diag(g.K_P))
    f_d = arb_mat([[ball(v)] for v in sc.targets.f_d_eq1])
    x_d = arb_mat([[ball(v)] for v in sc.targets.x_d])
    P = arb_mat([[v] for v in p])
    rhs = KF * (Ke * P + f_d) + KP * x_d
    X = (KF * Ke + KP).solve(rhs)
    x = [X[j, 0] for j in range(m)]
    f = [(Ke * (X - P))[j, 0] for j in range(m)]
    fails = []
    depth = -sum(((x[j] - p[j]) * n[j] for j in range(m)), arb(0))
    if not depth > 0:
        fails.append(f"contact not certainly active (depth {depth.str(5)} m)")
    sat = g.saturation
    for j in range(m):
        checks = (
            ("F", ball(g.K_F[j]) * (f[j] - ball(sc.targets.f_d_eq1[j])), _L(g.L_F, j), g.M_F[j]),
            ("P", ball(g.K_P[j]) * (x[j] - ball(sc.targets.x_d[j])), _L(g.L_P, j), g.M_P[j]),
            ("E", f[j], _L(g.L_E, j), g.M_E[j]),
        )
        for name, arg, L, M in checks:
            if not abs(arg) < _linear_zone(sat[name], L, M):
                fails.append(f"s_{name}{j + 1} not certainly in its linear zone")
    return x, f, fails


def curl_at_equilibrium(sc) -> arb:
    """DN_12 - DN_21 with DN = -K_F K_e - K_P (planar tasks; linear zones)."""
    g, env = sc.gains, sc.environment
    n = [ball(v) for v in env.normal]
    k = ball(env.stiffness)
    return k * n[0] * n[1] * (ball(g.K_F[1]) - ball(g.K_F[0]))


def linearised_loop(sc):
    """Symbols and the symbolic Jacobian blocks of the joint-space loop at an equilibrium.

    r(q, qd, theta) = J^T (-K_F (K_e (x - p) - f_d) - K_P (x - x_d) - K_D theta) - C qd - F qd is
    H qddot of (1) with (7) in the linear zones (gravity compensated, measured force = f_e);
    dtheta/dt = -A theta + B J qd. At an equilibrium r = 0, so d(H^-1 r) = H^-1 dr.
    """
    robot = sc.robot.substituted()
    from fpc_verify.model.symbolic import JointModel

    jm = JointModel(robot)
    q, qd = list(jm.q), list(jm.qd)
    m = len(jm.x)
    th = [sp.Symbol(f"theta{j + 1}", real=True) for j in range(m)]
    gains = {
        k: [sp.Symbol(f"{k}{j + 1}", real=True) for j in range(m)]
        for k in ("kF", "kP", "kD", "a", "b", "n", "p", "fd", "xd")
    }
    kst = sp.Symbol("k_wall", real=True)
    G = gains
    nv = sp.Matrix(G["n"])
    Ke = kst * nv * nv.T
    x = jm.x
    fe = Ke * (x - sp.Matrix(G["p"]))
    u = (
        -sp.diag(*G["kF"]) * (fe - sp.Matrix(G["fd"]))
        - sp.diag(*G["kP"]) * (x - sp.Matrix(G["xd"]))
        - sp.diag(*G["kD"]) * sp.Matrix(th)
    )
    qdv = sp.Matrix(qd)
    r = jm.J.T * u - jm.C * qdv - jm.F * qdv
    blocks = {
        "r_q": r.jacobian(q).xreplace({v: 0 for v in (*qd, *th)}),
        "r_qd": r.jacobian(qd).xreplace({v: 0 for v in (*qd, *th)}),
        "r_th": r.jacobian(th),
        "H": jm.H,
        "J": jm.J,
    }
    params = [*q, kst, *(s for k in G for s in G[k])]
    return blocks, params, G, kst


def jacobian_enclosure(sc, Q: list[arb]) -> arb_mat:
    """The (2n + m) x (2n + m) Jacobian of the loop at (q*, 0, 0), enclosed for q* in Q."""
    blocks, params, G, kst = linearised_loop(sc)
    g, env, m, n = sc.gains, sc.environment, sc.m, sc.robot.n
    values = {
        "kF": g.K_F,
        "kP": g.K_P,
        "kD": g.K_D,
        "a": g.A,
        "b": g.B,
        "n": env.normal,
        "p": env.point,
        "fd": sc.targets.f_d_eq1,
        "xd": sc.targets.x_d,
    }
    args = [*Q, ball(env.stiffness), *(ball(v) for k in G for v in values[k])]
    names = ("r_q", "r_qd", "r_th", "H", "J")
    flat = [e for nm in names for e in blocks[nm]]
    vals = compile_arb(flat, params)(*args)
    out, i = {}, 0
    for nm in names:
        rows, cols = blocks[nm].shape
        out[nm] = arb_mat([[vals[i + r * cols + c] for c in range(cols)] for r in range(rows)])
        i += rows * cols
    Hinv = out["H"].inv()
    dim = 2 * n + m
    M = arb_mat(dim, dim)
    A_q, A_qd, A_th = Hinv * out["r_q"], Hinv * out["r_qd"], Hinv * out["r_th"]
    BJ = arb_mat(_diag(g.B)) * out["J"]
    for i in range(n):
        M[i, n + i] = arb(1)
        for j in range(n):
            M[n + i, j] = A_q[i, j]
            M[n + i, n + j] = A_qd[i, j]
        for j in range(m):
            M[n + i, 2 * n + j] = A_th[i, j]
    for i in range(m):
        for j in range(n):
            M[2 * n + i, n + j] = BJ[i, j]
        M[2 * n + i, 2 * n + i] = -ball(g.A[i])
    return M


def positive_definite(S: arb_mat) -> bool:
    """Sylvester's criterion in ball arithmetic (:func:`fpc_verify.kernel.single_matrix.pd_proved`):
    every symmetric matrix in the balls of ``S`` is then positive definite."""
    from fpc_verify.kernel.single_matrix import pd_proved

    n = S.nrows()
    return pd_proved([[S[i, j] for j in range(n)] for i in range(n)])


def _exact(v) -> arb:
    """A float or a Fraction as an exact arb (a float is a binary rational)."""
    if isinstance(v, Fraction):
        return arb(fmpq(v.numerator, v.denominator))
    return arb(float(v))


def lyapunov_holds(M: arb_mat, P: list[list[float | Fraction]]) -> bool:
    """P > 0 and -(M^T P + P M) > 0 for every M in the enclosure (P exact: floats or
    Fractions, symmetric), by Sylvester's criterion in ball arithmetic."""
    n = len(P)
    if any(len(row) != n for row in P) or M.nrows() != n or M.ncols() != n:
        return False
    if any(P[i][j] != P[j][i] for i in range(n) for j in range(n)):
        return False
    Pa = arb_mat([[_exact(v) for v in row] for row in P])
    return positive_definite(Pa) and positive_definite(-(M.transpose() * Pa + Pa * M))


def eigen_enclosures(M: arb_mat) -> list[tuple[arb, arb]] | None:
    """(Re, Im) enclosures of the eigenvalues of every matrix in the ball matrix ``M`` (Rump's
    method in arb, simple eigenvalues certified), or None when arb cannot certify them."""
    from flint import acb_mat

    try:
        ev = acb_mat(M).eig(algorithm="rump")
    except (ValueError, ZeroDivisionError):
        return None
    out = [(e.real, e.imag) for e in ev]
    if not all(r.is_finite() and i.is_finite() for r, i in out):
        return None
    return out


def right_half_plane_roots(M: arb_mat) -> int | None:
    """Sign changes of the Routh table's first column of det(sI - M), in ball arithmetic.

    Returns the number of roots with positive real part, valid for every matrix in the
    enclosure, or None when a sign is not certain (a zero or an undecided entry).
    """
    c = M.charpoly().coeffs()[::-1]  # leading coefficient first
    rows = [c[0::2], c[1::2]]
    width = len(rows[0])
    rows[1] = rows[1] + [arb(0)] * (width - len(rows[1]))
    for _ in range(len(c) - 2):
        a, b = rows[-2], rows[-1]
        if not (b[0] > 0 or b[0] < 0):
            return None
        nxt = [(b[0] * a[i + 1] - a[0] * b[i + 1]) / b[0] for i in range(width - 1)] + [arb(0)]
        rows.append(nxt)
    first = [r[0] for r in rows if len(r)]
    signs = []
    for v in first:
        if v > 0:
            signs.append(1)
        elif v < 0:
            signs.append(-1)
        else:
            return None
    return sum(1 for s, t in zip(signs, signs[1:], strict=False) if s != t)


def locate_q_star(sc, x: list[arb], q0) -> tuple[list[float], float] | None:
    """Newton (floats, untrusted) then Krawczyk (ball arithmetic) for x(q*) = x* near q0."""
    import numpy as np

    from fpc_verify.paper.equilibrium import _FloatKinematics, _newton

    x_mid = np.array([float(v.mid()) for v in x])
    q = _newton(_FloatKinematics(sc.robot), x_mid, np.asarray(q0, dtype=float))
    if q is None:
        return None
    kin = BoxKinematics(sc.robot)
    for r in (1e-9, 1e-7, 1e-5):
        if krawczyk(kin, x, list(q), r):
            return list(q), r
    return None


def _fmt_eig(re: arb, im: arb) -> str:
    r = f"{mid_float(re):.6g}"
    if im.contains(0):
        return r  # real (the enclosure of its imaginary part contains 0)
    return f"{r} {'-' if im < 0 else '+'} {abs(mid_float(im)):.6g}i"


def eigen_text(M: arb_mat) -> tuple[str, ...]:
    """Eigenvalues of every matrix in the enclosure (display of :func:`eigen_enclosures`)."""
    ev = eigen_enclosures(M)
    return () if ev is None else tuple(_fmt_eig(r, i) for r, i in ev)


def _numbers_of(M: arb_mat, prefix: str) -> dict:
    return {
        f"{prefix}[{i + 1},{j + 1}]": list(_enc(M[i, j]))
        for i in range(M.nrows())
        for j in range(M.ncols())
    }


def _analyse(sc, guesses, propose_P):
    """The steps of the local statement; (status, evidence parts, numbers, eig, witness)."""
    parts, numbers = [], {}
    x, f, fails = contact_equilibrium(sc)
    for j, v in enumerate(x):
        numbers[f"x*_{j + 1}"] = list(_enc(v))
    if fails:
        parts.append(("equilibrium in contact, linear zones", NOT_REFUTED, "; ".join(fails)))
        return NOT_REFUTED, parts, numbers, (), None
    parts.append(
        (
            "equilibrium in contact, linear zones",
            PROVED,
            "x* solves (K_F K_e + K_P) x = K_F (K_e p + f_d) + K_P x_d in ball arithmetic; "
            "contact strictly active, every saturation strictly inside its linear zone",
        )
    )
    found = None
    for g in guesses:
        found = locate_q_star(sc, x, g)
        if found is not None:
            break
    if found is None:
        parts.append(("q* (Krawczyk)", NOT_REFUTED, "q* not enclosed by Krawczyk"))
        return NOT_REFUTED, parts, numbers, (), None
    q_t, rad = found
    for j, v in enumerate(q_t):
        numbers[f"q*_{j + 1}"] = float(v)
    numbers["q*_radius"] = float(rad)
    W = sc.workspace
    if not all(lo < v - rad and v + rad < hi for v, (lo, hi) in zip(q_t, W, strict=True)):
        parts.append(("q* (Krawczyk)", NOT_REFUTED, "q* is not inside the workspace W"))
        return NOT_REFUTED, parts, numbers, (), None
    parts.append(("q* (Krawczyk)", PROVED, f"x(q) = x* has exactly one q in a {rad:g} rad box"))
    M = jacobian_enclosure(sc, [arb(v, rad) for v in q_t])
    numbers.update(_numbers_of(M, "M"))
    parts.append(
        (
            "Jacobian enclosure",
            PROVED,
            f"the {M.nrows()} x {M.ncols()} Jacobian of (1), (7), (13) at (q*, 0, 0), derived "
            "by sympy and enclosed over the Krawczyk box in ball arithmetic",
        )
    )
    ev = eigen_enclosures(M)
    eig = () if ev is None else tuple(_fmt_eig(r, i) for r, i in ev)
    if ev is not None:
        numbers["max_Re_eig"] = list(_enc(max((r for r, _ in ev), key=lambda r: r.mid())))
    P = propose_P([[float(M[i, j].mid()) for j in range(M.ncols())] for i in range(M.nrows())])
    if P is not None and lyapunov_holds(M, P):
        for i in range(len(P)):
            for j in range(i, len(P)):
                numbers[f"P[{i + 1},{j + 1}]"] = float(P[i][j])
        parts.append(
            (
                "Lyapunov matrix inequality",
                PROVED,
                "P > 0 and -(M^T P + P M) > 0 for every M in the enclosure (Sylvester's "
                "criterion in ball arithmetic; P proposed by an SDP, checked exactly)",
            )
        )
        return CITED, parts, numbers, eig, None
    rhp = right_half_plane_roots(M)
    unstable = [(r, i) for r, i in (ev or []) if r > 0]
    if unstable or rhp:
        if rhp is not None:
            numbers["rhp_roots"] = float(rhp)
        why = []
        if unstable:
            r, i = unstable[0]
            numbers["unstable_eig_re"] = list(_enc(r))
            numbers["unstable_eig_im"] = list(_enc(i))
            why.append(
                f"eigenvalue {_fmt_eig(r, i)} has positive real part, Re in "
                f"[{lo_float(r):.10g}, {hi_float(r):.10g}], for every M in the enclosure "
                "(Rump's method in arb)"
            )
        if rhp:
            why.append(f"Routh table of det(sI - M) in ball arithmetic: {rhp} root(s) with Re > 0")
        parts.append(("right-half-plane eigenvalue", PROVED, "; ".join(why)))
        return REFUTED, parts, numbers, eig, unstable[0] if unstable else None
    parts.append(
        (
            "Lyapunov matrix inequality",
            NOT_REFUTED,
            "no Lyapunov matrix certified and no right-half-plane eigenvalue certified",
        )
    )
    return NOT_REFUTED, parts, numbers, eig, None


def _guesses(sc, q0=None):
    centre = [0.5 * (lo + hi) for lo, hi in sc.workspace]
    return [g for g in (q0, sc.q0, centre) if g is not None]


def local_verdict(sc, q0, propose_P) -> LocalStability:
    """Local stability of the contact equilibrium for world-frame gains on a plane.

    Parameters
    ----------
    sc
        A scenario with ``environment.kind == "plane"`` and a planar or spatial task.
    q0
        A joint configuration near the equilibrium (radians) to start Newton from (then q(0)
        and the centre of W are tried).
    propose_P
        ``M_mid (list of float rows) -> P (list of float rows) | None``: the untrusted proposer
        of a Lyapunov matrix (:func:`fpc_verify.search.local_lyapunov.propose_lyapunov`).
    """
    statement = "the contact equilibrium of the world-frame loop is locally exponentially stable"
    with ctx.workprec(PREC):
        curl = curl_at_equilibrium(sc) if sc.m == 2 else None
        status, parts, numbers, eig, _ = _analyse(sc, _guesses(sc, q0), propose_P)
    x = tuple(tuple(numbers[f"x*_{j + 1}"]) for j in range(sc.m))
    q_star = None
    if "q*_radius" in numbers:
        r = numbers["q*_radius"]
        q_star = tuple(
            (numbers[f"q*_{j + 1}"] - r, numbers[f"q*_{j + 1}"] + r) for j in range(sc.robot.n)
        )
    text = "; ".join(f"{name}: {st}: {why}" for name, st, why in parts)
    if status == REFUTED:
        text += f" => the equilibrium is unstable ({THEOREM}, instability part)"
    return LocalStability(
        status,
        statement,
        text,
        curl=None if curl is None else _enc(curl),
        x_star=x,
        q_star=q_star,
        eigenvalues=eig,
        cites=THEOREM if status in (CITED, REFUTED) else None,
        uses=tuple(name for name, st, _ in parts if st == PROVED),
        witness={"numbers": numbers},
    )


# -- the ``statements`` entry "local" ------------------------------------------------------------

TITLE = "Local stability of the contact equilibrium (world-frame gains on a plane)"
ASSUMED = (
    "local only: trajectories starting close enough to (q*, 0, 0); not the run from q(0)",
    "continuous-time control (the sampled loop is not covered)",
    "exact force measurement; gravity compensated exactly",
    "frictionless, undamped contact",
    "exact model (the robot file's parameters)",
)


def stiffness_curl(sc) -> arb | None:
    """curl S = dS_2/dx_1 - dS_1/dx_2 at x* with DS = K_F K_e + K_P (planar tasks, linear
    zones): k n_1 n_2 (k_F2 - k_F1). Nonzero: S is not a gradient, so no storage U(x) of the
    family of Propositions 1', 1'' exists for these world-frame gains."""
    return curl_at_equilibrium(sc) if sc.m == 2 else None


def _entry(verdict, status, statement, reasons, evidence, numbers) -> dict:
    return {
        "id": "local",
        "title": TITLE,
        "verdict": verdict,
        "status": status,
        "statement": statement,
        "reasons": list(reasons),
        "evidence": list(evidence),
        "assumptions": list(ASSUMED),
        "numbers": numbers,
    }


def _simulated(sc, numbers: dict) -> list[str]:
    """The diverging runs (evidence printed beside the refutation, never its basis)."""
    from fpc_verify.search.local_lyapunov import diverging_run

    q_star = [numbers[f"q*_{j + 1}"] for j in range(sc.robot.n)]
    out = []
    for off in (1e-3, 1e-5, 1e-7):
        run = diverging_run(sc, q_star, offset=off)
        key = f"{off:g}"
        numbers[f"sim_growth_{key}m"] = run["growth"]
        numbers[f"sim_final_deviation_{key}m"] = run["final_deviation_m"]
        out.append(
            f"simulated (evidence, not the basis): from {off:g} m off x* along the wall, "
            f"|x - x*| reaches {run['max_deviation_m']:.3g} m ({run['growth']:.3g}x) by "
            f"t = {run['t_max_s']:g} s; over the last 10 % of the {run['duration_s']:g} s run "
            f"it still reaches {run['final_deviation_m']:.3g} m (noise and quantisation off)"
        )
    return out


def local_statement(scenario, cert=None, *, q_guess=None, simulate: bool = True) -> dict:
    """The ``statements`` entry "local" for a plane scenario with world-frame gains.

    Encloses the in-contact equilibrium and the loop's Jacobian there (ball arithmetic,
    Krawczyk); a quadratic Lyapunov function (SDP proposes P, the kernel checks P > 0 and
    A^T P + P A < 0 for every A in the enclosure) gives ``certified`` for the LOCAL statement
    (status ``cited``: Lyapunov's indirect method applied to ``proved`` steps); an eigenvalue of
    the enclosure with certainly positive real part gives ``refuted``, with a simulated run from
    1 mm off x* (and closer starts) printed as evidence. ``numbers`` holds x*, q*, the enclosure
    M[i,j], P[i,j] (floats, exact) and the curl of S, so :func:`recheck_local` re-verifies it
    without a solver. ``cert`` is accepted for the interface; no workspace constant is needed.
    """
    sc = scenario
    env = sc.environment
    if env.kind != "plane" or sc.frame != "world":
        why = (
            f"the environment is a {env.kind}, not a plane"
            if env.kind != "plane"
            else "the controller runs in the wall frame: Proposition 1'' is the statement"
        )
        return _entry("not applicable", NOT_REFUTED, "", [why], [], {})
    from fpc_verify.search.local_lyapunov import propose_lyapunov

    with ctx.workprec(PREC):
        curl = stiffness_curl(sc)
        status, parts, numbers, eig, _ = _analyse(sc, _guesses(sc, q_guess), propose_lyapunov)
    reasons = []
    if curl is not None:
        numbers["curl_S"] = list(_enc(curl))
        c = f"{mid_float(curl):.6g}"
        reasons.append(
            f"not covered by Propositions 1' and 1'': with world-frame gains the stiffness field "
            f"S = s_F(K_F fbar) + s_P(K_P xbar) has curl dS_2/dx_1 - dS_1/dx_2 = {c} at x* "
            "(k n_1 n_2 (k_F2 - k_F1)), so S is not a gradient and no storage function of that "
            "family exists"
            if not curl.contains(0)
            else f"the curl of S at x* is {c} (contains 0): S may be a gradient here"
        )
    x = ", ".join(f"{0.5 * (a + b):.6g}" for a, b in (numbers[f"x*_{j + 1}"] for j in range(sc.m)))
    local = (
        f"LOCAL statement (not end-to-end): the contact equilibrium x* = ({x}) m of the "
        "world-frame loop (1), (7), (13) is locally exponentially stable"
    )
    evidence = [f"{name}: {st}: {why}" for name, st, why in parts]
    if eig:
        evidence.append("eigenvalues of the enclosure: " + ", ".join(eig))
    if status == CITED:
        evidence.append(f"conclusion: cited: {THEOREM}, applied to the proved steps above")
        reasons.append(
            "certified locally only: it does not say that the run from q(0) reaches x*, how "
            "large the region of attraction is, or that no actuator saturates on the way"
        )
        return _entry("certified", CITED, local, reasons, evidence, numbers)
    if status == REFUTED:
        evidence.append(
            f"conclusion: refuted: a Jacobian eigenvalue with positive real part makes x* "
            f"unstable ({THEOREM}, instability part)"
        )
        if simulate:
            evidence += _simulated(sc, numbers)
        reasons.append("the contact equilibrium is unstable: " + parts[-1][2])
        return _entry("not certified", REFUTED, local, reasons, evidence, numbers)
    reasons.append("neither proved nor refuted: " + parts[-1][2])
    return _entry("not certified", NOT_REFUTED, local, reasons, evidence, numbers)


def recheck_local(scenario, entry: dict) -> tuple[bool, str]:
    """Re-verify a saved "local" entry without a solver or a simulation: recompute x*, the
    Krawczyk test at the saved q* box, the Jacobian enclosure over it, then check the saved P
    (cited) or the positive real part of an eigenvalue (refuted). (ok, why)."""
    st, num = entry.get("status"), entry.get("numbers") or {}
    if st not in (CITED, REFUTED):
        return True, f"nothing to re-verify for status {st!r}"
    n = scenario.robot.n
    try:
        q_t = [float(num[f"q*_{j + 1}"]) for j in range(n)]
        rad = float(num["q*_radius"])
    except (KeyError, TypeError, ValueError):
        return False, "the entry has no q* box"
    with ctx.workprec(PREC):
        x, _, fails = contact_equilibrium(scenario)
        if fails:
            return False, "the equilibrium is not in contact / linear zones: " + "; ".join(fails)
        if not krawczyk(BoxKinematics(scenario.robot), x, q_t, rad):
            return False, "Krawczyk fails at the saved q* box"
        M = jacobian_enclosure(scenario, [arb(v, rad) for v in q_t])
        dim = M.nrows()
        if st == CITED:
            try:
                P = [
                    [float(num[f"P[{min(i, j) + 1},{max(i, j) + 1}]"]) for j in range(dim)]
                    for i in range(dim)
                ]
            except (KeyError, TypeError, ValueError):
                return False, "the entry has no Lyapunov matrix P"
            ok = lyapunov_holds(M, P)
            return ok, "P > 0 and -(M^T P + P M) > 0 re-verified" if ok else "P fails"
        ev = eigen_enclosures(M) or []
        if any(r > 0 for r, _ in ev) or (right_half_plane_roots(M) or 0) > 0:
            return True, "an eigenvalue with positive real part re-verified"
        return False, "no eigenvalue with certainly positive real part"
