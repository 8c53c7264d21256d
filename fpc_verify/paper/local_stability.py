"""World-frame gains on a plane: what can still be said, locally, about the contact equilibrium.

With the paper's controller (7) in world axes and a plane K_e = k n n^T, neither Proposition 1'
nor 1'' covers the gains: the stiffness field S = s_F(K_F fbar) + s_P(K_P xbar) has Jacobian
DS = K_F K_e + K_P (linear zones), not symmetric when the normal is off the world axes and
k_F1 != k_F2; its curl dS_2/dx_1 - dS_1/dx_2 = k n_1 n_2 (k_F2 - k_F1) (Table 4: -1440) is the
"not covered" reason. What remains checkable, and the status each step earns:

1. ``proved``: x* solves (K_F K_e + K_P) x* = K_F (K_e p + f_d) + K_P x_d in ball arithmetic,
   with the contact strictly active and every saturation strictly in its linear zone (so the
   loop equals the smooth linear-zone loop near x*); otherwise nothing is claimed;
2. ``proved``: q* is the only q with x(q) = x* in a small box (Krawczyk), inside W;
3. ``proved``: the Jacobian M of (1), (7), (13) at (q*, 0, 0), derived by sympy (exact algebra)
   and enclosed over the Krawczyk box (ball arithmetic) (:mod:`.local_model`);
4. ``proved``: P > 0 and -(M^T P + P M) > 0 for every M in the enclosure (:mod:`.local_checks`;
   P proposed by an SDP in :mod:`fpc_verify.search.local_lyapunov`, checked as exact floats);
   the conclusion, local exponential stability, is ``cited`` (Lyapunov's indirect method on
   steps 1-4), and the verdict ``certified`` is for this LOCAL statement only;
5. ``refuted``: an eigenvalue enclosure (Rump's method on the ball matrix) with real part
   certainly > 0, cross-checked by a Routh table with certain signs: the equilibrium is
   unstable (the instability part of the same theorem). The simulated runs from 1 mm (and
   closer) off x* are printed as evidence; the refutation rests on the enclosure.

The result is the ``statements`` entry "local" (:func:`local_statement`); its numbers hold the
enclosure and P, so :func:`recheck_local` re-verifies it without a solver or a simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from flint import arb, arb_mat, ctx

from fpc_verify.kernel.arb import hi_float, lo_float, mid_float
from fpc_verify.kernel.status import CITED, NOT_REFUTED, PROVED, REFUTED
from fpc_verify.paper.env_range import BoxKinematics
from fpc_verify.paper.equilibrium import krawczyk
from fpc_verify.paper.local_checks import (  # noqa: F401 (the public API of the local statement)
    _fmt_eig,
    eigen_enclosures,
    eigen_text,
    lyapunov_holds,
    positive_definite,
    right_half_plane_roots,
)
from fpc_verify.paper.local_model import (  # noqa: F401
    _enc,
    contact_equilibrium,
    curl_at_equilibrium,
    jacobian_enclosure,
    linearised_loop,
    locate_q_star,
    stiffness_asymmetry,
    tight_q_star,
)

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
    Q, why = _jacobian_box(sc, x, q_t, rad, numbers)
    parts.append(
        ("q* (Krawczyk)", PROVED, f"x(q) = x* has exactly one q in a {rad:g} rad box" + why)
    )
    M = jacobian_enclosure(sc, Q)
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
                "P > 0 and -(M^T P + P M) > 0 for every M in the enclosure (LDL^T pivots "
                "in ball arithmetic; P proposed by an SDP, checked exactly)",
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


def _jacobian_box(sc, x, q_t, rad, numbers: dict):
    """The box the Jacobian is enclosed over: the tight one of :func:`tight_q_star` if found."""
    tight = tight_q_star(sc, x, q_t)
    if tight is None:
        return [arb(v, rad) for v in q_t], ""
    c, r = tight
    numbers["q*_tight_radius"] = float(r)
    return [arb(v, r) for v in c], f"; refined in ball arithmetic to a {r:g} rad box (Krawczyk)"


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
        what = f"has curl dS_2/dx_1 - dS_1/dx_2 = {c} at x* (k n_1 n_2 (k_F2 - k_F1))"
        zero = curl.contains(0)
    else:
        with ctx.workprec(PREC):
            asym = stiffness_asymmetry(sc)
        numbers["asymmetry_DS"] = list(_enc(asym))
        what = f"has a non-symmetric Jacobian at x*: max |DS_ij - DS_ji| = {mid_float(asym):.6g}"
        zero = asym.contains(0)
    reasons.append(
        "not covered by Propositions 1' and 1'': with world-frame gains the stiffness field "
        f"S = s_F(K_F fbar) + s_P(K_P xbar) {what}, so S is not a gradient and no storage "
        "function of that family exists"
        if not zero
        else "the stiffness field S is symmetric at x* here (curl 0): it may be a gradient"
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
        Q = [arb(v, rad) for v in q_t]
        if "q*_tight_radius" in num:
            tight = tight_q_star(scenario, x, q_t)  # deterministic: the same box as saved
            if tight is None or tight[1] > float(num["q*_tight_radius"]):
                return False, "the tight q* box is not re-verified"
            Q = [arb(v, tight[1]) for v in tight[0]]
        M = jacobian_enclosure(scenario, Q)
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
