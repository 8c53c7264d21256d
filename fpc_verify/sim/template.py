"""The closed-loop sampled-data kernel: template source compiled once per robot.

This file is plain Python so that it can be read and linted; :mod:`fpc_verify.sim.codegen` copies
its text into a generated module in the user's cache directory, replacing the *robot section*
below with the robot's H(q), C(q, qdot) qdot + F qdot + g(q), x(q), J(q) and g(q) printed from
sympy, and ``jit`` / ``pjit`` / ``prange`` with numba's ``njit(cache=True)``,
``njit(cache=True, parallel=True)`` and ``prange``. The whole loop — controller (7) with the
estimator (9)-(10) or a backward difference at each sample, RK4 substeps of the plant (1),
contact, actuator saturation (2), sensing, noise and metrics — then runs inside compiled code.

Array layouts (built by :mod:`fpc_verify.sim.simulate`):

* ``G`` (13, M): gain rows, indices ``G_*`` below; one row set per run of a batch.
* ``E`` (8, M): x_d, f_d (f_e convention of (1)), plane point, plane normal, spring K_e,
  spring x_e, force bound M_e of (5) (inf: none), diagonal K_e^-1 used by the monitor V (27).
* ``TQ`` (3, N): torque limits T of (2), workspace lower and upper bounds (rad).
* ``S`` (S_LEN,): scalars, indices ``S_*`` below.
* ``OUT`` (O_LEN,): accumulated metrics, ``O_*``; ``FIN`` (2N + 2M,): final q, qdot, x, f_e.
* ``rec`` (K, R_LEN) or (0, R_LEN): one row per sample when recording (``REC[b]``).
"""

import math

import numpy as np

# >>> robot section (codegen replaces everything down to the closing marker)
N = 2
M = 2
NP = 0
NC = 1


def jit(f):
    return f


def pjit(f):
    return f


def ijit(f):
    return f


prange = range


def robot_consts(p, w):
    """Run constants w[W_C:] (parameter-only subexpressions of the model) from the parameter
    vector p, once per run."""
    raise NotImplementedError("template only: use fpc_verify.sim.codegen.load_kernel")


def robot_plant(w):
    """The plant's H, C qd + F qd + g, x and J, on the work array ``w``:
    reads the stage state w[W_YS:], sin/cos of its angles w[W_SN:], w[W_CS:]; writes H into
    w[W_H:] (row-major), C qd + F qd + g into w[W_HV:], x into w[W_X:], J into w[W_J:]."""
    raise NotImplementedError("template only: use fpc_verify.sim.codegen.load_kernel")


def robot_kin(w, q, x, J):
    """x(q) and the analytical Jacobian J(q) (run constants read from w)."""
    raise NotImplementedError("template only: use fpc_verify.sim.codegen.load_kernel")


def robot_grav(w, q, g):
    """g(q) of (1) (run constants read from w)."""
    raise NotImplementedError("template only: use fpc_verify.sim.codegen.load_kernel")


# <<< robot section

G_KP, G_KF, G_KD, G_A, G_B = 0, 1, 2, 3, 4
G_MP, G_LP, G_MF, G_LF, G_MD, G_LD, G_ME, G_LE = 5, 6, 7, 8, 9, 10, 11, 12
E_XD, E_FD, E_PT, E_NRM, E_KE, E_XE, E_FB, E_KINV = 0, 1, 2, 3, 4, 5, 6, 7
T_T, T_LO, T_HI = 0, 1, 2
S_TS, S_SUB, S_K, S_ENV, S_STIFF, S_DAMP, S_ENC, S_PNOISE, S_FNOISE = 0, 1, 2, 3, 4, 5, 6, 7, 8
S_CTRL, S_SATP, S_SATF, S_SATD, S_SATE, S_STOPWS, S_SING, S_EPS, S_VMAX = (
    9,
    10,
    11,
    12,
    13,
    14,
    15,
    16,
    17,
)
S_LEN = 18
O_POS, O_FON, O_FONDUR, O_FCON, O_CONDUR, O_EMAX, O_TCON, O_TAU, O_U = 0, 1, 2, 3, 4, 5, 6, 7, 8
O_VINC, O_VPAIRS, O_STATUS, O_DONE, O_EFIN = 9, 10, 11, 12, 13
O_LEN = 14
# status codes (names in fpc_verify.sim.simulate.STATUS)
ST_OK, ST_NAN, ST_WS, ST_SING, ST_FAST = 0, 1, 2, 3, 4
# record columns
R_T = 0
R_Q = 1
R_QD = R_Q + N
R_X = R_QD + N
R_XD = R_X + M
R_FE = R_XD + M
R_FM = R_FE + M
R_VEL = R_FM + M
R_VBD = R_VEL + M
R_U = R_VBD + M
R_TAU = R_U + N
R_E = R_TAU + N
R_V = R_E + 1
R_C = R_V + 1
R_LEN = R_C + 1

# work array of the RK4 hot path: every helper there takes only ``w`` (plus scalars), because
# each array argument of an inlined call costs a reference-count increment and decrement
L_Y = 2 * N + 1
W_Y = 0  # the integrated state (q, qdot, energy)
W_YS = W_Y + L_Y  # the state of the current RK4 stage
W_K1 = W_YS + L_Y
W_K2 = W_K1 + L_Y
W_K3 = W_K2 + L_Y
W_K4 = W_K3 + L_Y
W_SN0 = W_K4 + L_Y  # sin, cos of the step's base angles
W_CS0 = W_SN0 + N
W_SN = W_CS0 + N  # sin, cos of the stage's angles
W_CS = W_SN + N
W_H = W_CS + N
W_HV = W_H + N * N
W_X = W_HV + N
W_J = W_X + M
W_XD = W_J + M * N
W_FE = W_XD + M
W_R = W_FE + M
W_QDD = W_R + N
W_TAU = W_QDD + N
W_E = W_TAU + N  # copy of E (8, M), row-major
W_S = W_E + 8 * M  # copy of S
W_GE = W_S + S_LEN  # Gaussian elimination scratch (N, N + 1) for N > 3
W_C = W_GE + N * (N + 1)  # run constants (robot_consts)
W_LEN = W_C + NC

GOLDEN = np.uint64(0x9E3779B97F4A7C15)
MIX1 = np.uint64(0xBF58476D1CE4E5B9)
MIX2 = np.uint64(0x94D049BB133111EB)


@jit
def uniform(st):
    """splitmix64 step -> a double in (0, 1]; seeded, reproducible, no shared state."""
    st[0] = st[0] + GOLDEN
    z = st[0]
    z = (z ^ (z >> np.uint64(30))) * MIX1
    z = (z ^ (z >> np.uint64(27))) * MIX2
    z = z ^ (z >> np.uint64(31))
    return (float(z >> np.uint64(11)) + 1.0) * 1.1102230246251565e-16


@jit
def randn(st):
    """Standard normal by Box-Muller."""
    u1 = uniform(st)
    u2 = uniform(st)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@jit
def sigma(kind, z, L, Mx):
    """sigma_h (44) when kind == 0, else sigma_s (45)-(46)."""
    if kind == 0:
        return min(max(z, -Mx), Mx)
    if abs(z) <= L:
        return z
    s = 1.0 if z > 0.0 else -1.0
    return s * L + (Mx - L) * math.tanh((z - s * L) / (Mx - L))


@jit
def sigma_integral(kind, y, L, Mx):
    """int_0^y sigma(s) ds, closed form, for the monitor V (27)."""
    a = abs(y)
    if kind == 0:
        return 0.5 * a * a if a <= Mx else Mx * a - 0.5 * Mx * Mx
    if a <= L:
        return 0.5 * a * a
    w = Mx - L
    r = (a - L) / w
    logcosh = r + math.log1p(math.exp(-2.0 * r)) - math.log(2.0)
    return 0.5 * L * L + L * (a - L) + w * w * logcosh


@ijit
def solve(A, b, W, out, transpose):
    """Solve A out = b (or A^T out = b), A of size N; returns det(A) (0: singular, out unset).

    Closed forms for N = 2, 3 (N is a compile-time constant, so the other branches vanish);
    Gaussian elimination with partial pivoting otherwise.
    """
    if N == 2:
        a, bb = A[0, 0], (A[1, 0] if transpose else A[0, 1])
        c, d = (A[0, 1] if transpose else A[1, 0]), A[1, 1]
        det = a * d - bb * c
        if det != 0.0:
            out[0] = (d * b[0] - bb * b[1]) / det
            out[1] = (a * b[1] - c * b[0]) / det
        return det
    if N == 3:
        for i in range(3):
            for j in range(3):
                W[i, j] = A[j, i] if transpose else A[i, j]
        c00 = W[1, 1] * W[2, 2] - W[1, 2] * W[2, 1]
        c01 = W[1, 2] * W[2, 0] - W[1, 0] * W[2, 2]
        c02 = W[1, 0] * W[2, 1] - W[1, 1] * W[2, 0]
        det = W[0, 0] * c00 + W[0, 1] * c01 + W[0, 2] * c02
        if det != 0.0:
            c10 = W[0, 2] * W[2, 1] - W[0, 1] * W[2, 2]
            c11 = W[0, 0] * W[2, 2] - W[0, 2] * W[2, 0]
            c12 = W[0, 1] * W[2, 0] - W[0, 0] * W[2, 1]
            c20 = W[0, 1] * W[1, 2] - W[0, 2] * W[1, 1]
            c21 = W[0, 2] * W[1, 0] - W[0, 0] * W[1, 2]
            c22 = W[0, 0] * W[1, 1] - W[0, 1] * W[1, 0]
            # inverse = adj / det, adj = cofactor^T
            out[0] = (c00 * b[0] + c10 * b[1] + c20 * b[2]) / det
            out[1] = (c01 * b[0] + c11 * b[1] + c21 * b[2]) / det
            out[2] = (c02 * b[0] + c12 * b[1] + c22 * b[2]) / det
        return det
    n = N
    for i in range(n):
        for j in range(n):
            W[i, j] = A[j, i] if transpose else A[i, j]
        W[i, n] = b[i]
    det = 1.0
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(W[r, c]) > abs(W[p, c]):
                p = r
        if p != c:
            for k in range(n + 1):
                W[c, k], W[p, k] = W[p, k], W[c, k]
            det = -det
        piv = W[c, c]
        det *= piv
        if piv == 0.0:
            return 0.0
        for r in range(c + 1, n):
            f = W[r, c] / piv
            for k in range(c, n + 1):
                W[r, k] -= f * W[c, k]
    for i in range(n - 1, -1, -1):
        s = W[i, n]
        for k in range(i + 1, n):
            s -= W[i, k] * out[k]
        out[i] = s / W[i, i]
    return det


@ijit
def env_force(w):
    """f_e of (1) (force the robot exerts on the environment) at x = w[W_X:], xdot = w[W_XD:],
    into w[W_FE:]; returns 1.0 in contact.

    Plane: penetration d = -n.(x - p) > 0 gives a push k d + c ddot >= 0 along the outward
    normal n on the robot, so f_e = -(k d + c ddot) n; its magnitude is cut so that every
    component stays within the bound M_e of (5). Spring: (4), cut componentwise at M_e.
    """
    if int(w[W_S + S_ENV]) == 0:
        pen = 0.0
        vn = 0.0
        for j in range(M):
            nj = w[W_E + E_NRM * M + j]
            pen -= nj * (w[W_X + j] - w[W_E + E_PT * M + j])
            vn -= nj * w[W_XD + j]
        if pen <= 0.0:
            for j in range(M):
                w[W_FE + j] = 0.0
            return 0.0
        lam = max(w[W_S + S_STIFF] * pen + w[W_S + S_DAMP] * vn, 0.0)
        for j in range(M):
            nj = w[W_E + E_NRM * M + j]
            if nj != 0.0:
                lam = min(lam, w[W_E + E_FB * M + j] / abs(nj))
        for j in range(M):
            w[W_FE + j] = -lam * w[W_E + E_NRM * M + j]
        return 1.0
    for j in range(M):
        fb = w[W_E + E_FB * M + j]
        f = w[W_E + E_KE * M + j] * (w[W_X + j] - w[W_E + E_XE * M + j])
        w[W_FE + j] = min(max(f, -fb), fb)
    return 1.0


@ijit
def solve_plant(w):
    """qdd = H^-1 r on the work array (closed forms for N = 2, 3; elimination otherwise)."""
    if N == 2:
        a, b, c, d = w[W_H], w[W_H + 1], w[W_H + 2], w[W_H + 3]
        det = a * d - b * c
        w[W_QDD] = (d * w[W_R] - b * w[W_R + 1]) / det
        w[W_QDD + 1] = (a * w[W_R + 1] - c * w[W_R]) / det
        return
    if N == 3:
        h00, h01, h02 = w[W_H], w[W_H + 1], w[W_H + 2]
        h10, h11, h12 = w[W_H + 3], w[W_H + 4], w[W_H + 5]
        h20, h21, h22 = w[W_H + 6], w[W_H + 7], w[W_H + 8]
        c00 = h11 * h22 - h12 * h21
        c01 = h12 * h20 - h10 * h22
        c02 = h10 * h21 - h11 * h20
        det = h00 * c00 + h01 * c01 + h02 * c02
        r0, r1, r2 = w[W_R], w[W_R + 1], w[W_R + 2]
        w[W_QDD] = (c00 * r0 + (h02 * h21 - h01 * h22) * r1 + (h01 * h12 - h02 * h11) * r2) / det
        w[W_QDD + 1] = (
            c01 * r0 + (h00 * h22 - h02 * h20) * r1 + (h02 * h10 - h00 * h12) * r2
        ) / det
        w[W_QDD + 2] = (
            c02 * r0 + (h01 * h20 - h00 * h21) * r1 + (h00 * h11 - h01 * h10) * r2
        ) / det
        return
    n1 = N + 1
    for i in range(N):
        for j in range(N):
            w[W_GE + i * n1 + j] = w[W_H + i * N + j]
        w[W_GE + i * n1 + N] = w[W_R + i]
    for c in range(N):
        p = c
        for r in range(c + 1, N):
            if abs(w[W_GE + r * n1 + c]) > abs(w[W_GE + p * n1 + c]):
                p = r
        if p != c:
            for k in range(n1):
                a = w[W_GE + c * n1 + k]
                w[W_GE + c * n1 + k] = w[W_GE + p * n1 + k]
                w[W_GE + p * n1 + k] = a
        piv = w[W_GE + c * n1 + c]
        for r in range(c + 1, N):
            f = w[W_GE + r * n1 + c] / piv
            for k in range(c, n1):
                w[W_GE + r * n1 + k] -= f * w[W_GE + c * n1 + k]
    for i in range(N - 1, -1, -1):
        a = w[W_GE + i * n1 + N]
        for k in range(i + 1, N):
            a -= w[W_GE + i * n1 + k] * w[W_QDD + k]
        w[W_QDD + i] = a / w[W_GE + i * n1 + i]


@ijit
def rhs(w, ko):
    """Plant (1) with the environment at the stage state w[W_YS:], plus the supplied power
    qdot^T tau as state 2N; the derivative goes to w[ko:ko + 2N + 1]."""
    robot_plant(w)
    for j in range(M):
        a = 0.0
        for i in range(N):
            a += w[W_J + j * N + i] * w[W_YS + N + i]
        w[W_XD + j] = a
    env_force(w)
    p = 0.0
    for i in range(N):
        a = w[W_TAU + i] - w[W_HV + i]
        for j in range(M):
            a -= w[W_J + j * N + i] * w[W_FE + j]
        w[W_R + i] = a
        p += w[W_YS + N + i] * w[W_TAU + i]
    solve_plant(w)
    for i in range(N):
        w[ko + i] = w[W_YS + N + i]
        w[ko + N + i] = w[W_QDD + i]
    w[ko + 2 * N] = p


@ijit
def shifted_trig(w):
    """sin/cos of the stage angles w[W_YS:] from those of the base w[W_Y:] by angle addition.

    The stage offset d is tiny (|d| < 0.1 is checked, else libm is called), so sin d and cos d
    come from their Taylor series to d^11 / d^12 (truncation below 1e-22): one libm pair per
    RK4 step instead of four, the same values to rounding.
    """
    for i in range(N):
        d = w[W_YS + i] - w[W_Y + i]
        if abs(d) < 0.1:
            d2 = d * d
            sd = d * (
                1.0
                - d2
                / 6.0
                * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0 * (1.0 - d2 / 110.0))))
            )
            cd = 1.0 - d2 / 2.0 * (
                1.0
                - d2
                / 12.0
                * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0 * (1.0 - d2 / 90.0 * (1.0 - d2 / 132.0))))
            )
            w[W_SN + i] = w[W_SN0 + i] * cd + w[W_CS0 + i] * sd
            w[W_CS + i] = w[W_CS0 + i] * cd - w[W_SN0 + i] * sd
        else:
            w[W_SN + i] = math.sin(w[W_YS + i])
            w[W_CS + i] = math.cos(w[W_YS + i])


@ijit
def rk4(w, dt):
    """One classical RK4 step of length dt of the state w[W_Y:], torque w[W_TAU:] held.

    The four stages share one call site of ``rhs`` (one inlined copy: compile time).
    """
    for i in range(N):
        a = math.sin(w[W_Y + i])
        b = math.cos(w[W_Y + i])
        w[W_SN0 + i] = a
        w[W_CS0 + i] = b
        w[W_SN + i] = a
        w[W_CS + i] = b
    for i in range(L_Y):
        w[W_YS + i] = w[W_Y + i]
    for stage in range(4):
        if stage > 0:
            c = dt if stage == 3 else 0.5 * dt
            ko = W_K1 + (stage - 1) * L_Y  # the previous stage's slope
            for i in range(L_Y):
                w[W_YS + i] = w[W_Y + i] + c * w[ko + i]
            shifted_trig(w)
        rhs(w, W_K1 + stage * L_Y)
    for i in range(L_Y):
        w[W_Y + i] += dt / 6.0 * (w[W_K1 + i] + 2.0 * w[W_K2 + i] + 2.0 * w[W_K3 + i] + w[W_K4 + i])


@jit
def run_one(G, q0, qd0, th0, P, seed, E, TQ, S, OUT, FIN, rec):
    """One closed-loop run from q(0) = q0, qdot(0) = qd0 with the estimate (10) starting at
    theta(0) = th0 and robot parameters P; metrics into OUT and FIN, samples into rec if it
    has rows."""
    Ts = S[S_TS]
    nsub = int(S[S_SUB])
    K = int(S[S_K])
    ctrl = int(S[S_CTRL])
    kp, kf, kd, ke = int(S[S_SATP]), int(S[S_SATF]), int(S[S_SATD]), int(S[S_SATE])
    enc, pn, fn = S[S_ENC], S[S_PNOISE], S[S_FNOISE]
    w = np.zeros(W_LEN)
    for r_ in range(8):
        for j in range(M):
            w[W_E + r_ * M + j] = E[r_, j]
    for i in range(S_LEN):
        w[W_S + i] = S[i]
    ys = np.zeros(L_Y)  # per-sample copy of the state
    q, qd = np.zeros(N), np.zeros(N)
    Hm = np.zeros((N, N))
    Jm = np.zeros((M, N))
    Jq = np.zeros((M, N))
    W = np.zeros((max(N, M), max(N, M) + 1))
    qm, gq, u, tau = np.zeros(N), np.zeros(N), np.zeros(N), np.zeros(N)
    xm, xprev, xt, xdt, fe, fm = (
        np.zeros(M),
        np.zeros(M),
        np.zeros(M),
        np.zeros(M),
        np.zeros(M),
        np.zeros(M),
    )
    thc, vel, vbd, gx, ux, s, wv = (
        np.zeros(M),
        np.zeros(M),
        np.zeros(M),
        np.zeros(M),
        np.zeros(M),
        np.zeros(M),
        np.zeros(M),
    )
    st = np.zeros(1, dtype=np.uint64)
    st[0] = seed
    robot_consts(P, w)
    for i in range(N):
        w[W_Y + i] = q0[i]
        w[W_Y + N + i] = qd0[i]
    robot_kin(w, q0, xt, Jq)
    det0 = abs(solve(Jq, gq, W, wv, False))
    decay = np.exp(-G[G_A] * Ts)
    kappa = np.max(G[G_KD])  # kappa of (8) for slope-1 saturations (section 5: max_j k_Dj)
    for o in range(O_LEN):
        OUT[o] = 0.0
    OUT[O_TCON] = -1.0
    status = ST_OK
    onset = False
    was_contact = False
    Vprev = 0.0
    done = 0
    for k in range(K):
        for i in range(L_Y):
            ys[i] = w[W_Y + i]
            w[W_YS + i] = ys[i]
        for i in range(N):
            q[i] = ys[i]
            qd[i] = ys[N + i]
            w[W_SN + i] = math.sin(q[i])
            w[W_CS + i] = math.cos(q[i])
        robot_plant(w)  # H, x, J of the true state at t_k (the metrics' and contact's)
        for j in range(M):
            xt[j] = w[W_X + j]
            for i in range(N):
                Jq[j, i] = w[W_J + j * N + i]
        for i in range(N):
            for l in range(N):
                Hm[i, l] = w[W_H + i * N + l]
        # --- sensing: encoder quantisation, then additive white noise (section 5)
        for i in range(N):
            qm[i] = q[i] if enc <= 0.0 else enc * math.floor(q[i] / enc + 0.5)
            if pn > 0.0:
                qm[i] += pn * randn(st)
        for j in range(M):
            a = 0.0
            for i in range(N):
                a += Jq[j, i] * qd[i]
            xdt[j] = a
            w[W_X + j] = xt[j]
            w[W_XD + j] = a
        contact = env_force(w)
        for j in range(M):
            fe[j] = w[W_FE + j]
            fm[j] = fe[j] + (fn * randn(st) if fn > 0.0 else 0.0)
        robot_kin(w, qm, xm, Jm)
        robot_grav(w, qm, gq)
        # --- controller (7) at t_k on the measurements
        det = solve(Jm, gq, W, gx, True)  # g_x = J^-T g (3)
        if abs(det) < S[S_SING] * det0:
            status = ST_SING
            break
        for j in range(M):
            xb = xm[j] - E[E_XD, j]
            if k == 0:
                thc[j] = th0[j] - G[G_B, j] * xb  # theta_c(0) from theta(0) = th0 by (10)
                xprev[j] = xm[j]
            vbd[j] = (xm[j] - xprev[j]) / Ts  # backward difference (section 5)
            est = thc[j] + G[G_B, j] * xb  # (10)
            vel[j] = est if ctrl == 0 else vbd[j]
            fb = fm[j] - E[E_FD, j]
            ux[j] = (
                -sigma(kf, G[G_KF, j] * fb, G[G_LF, j], G[G_MF, j])
                - sigma(kp, G[G_KP, j] * xb, G[G_LP, j], G[G_MP, j])
                - sigma(kd, G[G_KD, j] * vel[j], G[G_LD, j], G[G_MD, j])
                + gx[j]
                + sigma(ke, fm[j], G[G_LE, j], G[G_ME, j])
            )
            # (9) discretised exactly for x_bar held over the sample (zero-order hold)
            thc[j] = decay[j] * thc[j] - (1.0 - decay[j]) * G[G_B, j] * xb
            xprev[j] = xm[j]
        for i in range(N):
            a = 0.0
            for j in range(M):
                a += Jm[j, i] * ux[j]
            u[i] = a  # u = J^T u_x (Assumption 4)
            Ti = TQ[T_T, i]
            tau[i] = Ti * min(max(a / Ti, -1.0), 1.0)  # (2)
            w[W_TAU + i] = tau[i]
            OUT[O_TAU] = max(OUT[O_TAU], abs(tau[i]) / Ti)
            OUT[O_U] = max(OUT[O_U], abs(a) / Ti)
        # --- metrics at t_k on the true state
        V = 0.0
        for j in range(M):
            xb = xt[j] - E[E_XD, j]
            fb = fe[j] - E[E_FD, j]
            OUT[O_POS] += xb * xb * Ts
            if contact > 0.0 or onset:
                OUT[O_FON] += fb * fb * Ts
            if contact > 0.0:
                OUT[O_FCON] += fb * fb * Ts
            kfj, kpj = G[G_KF, j], G[G_KP, j]
            V += E[E_KINV, j] * sigma_integral(kf, kfj * fb, G[G_LF, j], G[G_MF, j]) / kfj
            V += sigma_integral(kp, kpj * xb, G[G_LP, j], G[G_MP, j]) / kpj
            V += 0.5 * kappa * vel[j] * vel[j] / G[G_B, j]
            s[j] = sigma(kf, kfj * fb, G[G_LF, j], G[G_MF, j]) + sigma(
                kp, kpj * xb, G[G_LP, j], G[G_MP, j]
            )
        solve(Jq, s, W, wv, False)  # wv = J^-1 (s_F + s_P): eps xdot^T H_x s = eps qd^T H wv
        for i in range(N):
            for l in range(N):
                V += Hm[i, l] * qd[i] * (0.5 * qd[l] + S[S_EPS] * wv[l])
        if contact > 0.0:
            OUT[O_CONDUR] += Ts
            if not onset:
                onset = True
                OUT[O_TCON] = k * Ts
            if was_contact:
                OUT[O_VPAIRS] += 1.0
                if V > Vprev:
                    OUT[O_VINC] += 1.0
        if onset:
            OUT[O_FONDUR] += Ts
        was_contact = contact > 0.0
        Vprev = V
        OUT[O_EMAX] = max(OUT[O_EMAX], abs(ys[2 * N]))
        if rec.shape[0] > 0:
            r = rec[k]
            r[R_T] = k * Ts
            r[R_E] = ys[2 * N]
            r[R_V] = V
            r[R_C] = contact
            for i in range(N):
                r[R_Q + i] = q[i]
                r[R_QD + i] = qd[i]
                r[R_U + i] = u[i]
                r[R_TAU + i] = tau[i]
            for j in range(M):
                r[R_X + j] = xt[j]
                r[R_XD + j] = xdt[j]
                r[R_FE + j] = fe[j]
                r[R_FM + j] = fm[j]
                r[R_VEL + j] = vel[j]
                r[R_VBD + j] = vbd[j]
        # --- plant over [t_k, t_k+1]: nsub RK4 steps with tau held
        for _ in range(nsub):
            rk4(w, Ts / nsub)
        done = k + 1
        bad = False
        for i in range(L_Y):
            if not math.isfinite(w[W_Y + i]):
                bad = True
        if bad:
            status = ST_NAN
            break
        for i in range(N):
            if abs(w[W_Y + N + i]) > S[S_VMAX]:
                status = ST_FAST
            if S[S_STOPWS] > 0.0 and (w[W_Y + i] < TQ[T_LO, i] or w[W_Y + i] > TQ[T_HI, i]):
                status = ST_WS
        if status != ST_OK:
            break
        OUT[O_EMAX] = max(OUT[O_EMAX], abs(w[W_Y + 2 * N]))
    OUT[O_STATUS] = status
    OUT[O_DONE] = done
    OUT[O_EFIN] = w[W_Y + 2 * N]
    for i in range(N):
        q[i] = w[W_Y + i]
        qd[i] = w[W_Y + N + i]
    robot_kin(w, q, xt, Jq)
    for j in range(M):
        a = 0.0
        for i in range(N):
            a += Jq[j, i] * qd[i]
        w[W_X + j] = xt[j]
        w[W_XD + j] = a
    env_force(w)
    for i in range(N):
        FIN[i] = q[i]
        FIN[N + i] = qd[i]
    for j in range(M):
        FIN[2 * N + j] = xt[j]
        FIN[2 * N + M + j] = w[W_FE + j]


@pjit
def run_batch(G, Q0, QD0, TH0, P, SEEDS, E, TQ, S, OUT, FIN, REC):
    """B runs in parallel threads: G (B, 13, M), Q0 (B, N), QD0 (B, N), TH0 (B, M),
    P (B, max(NP, 1)), SEEDS (B,), OUT (B, O_LEN), FIN (B, 2N + 2M), REC (B, K, R_LEN) or
    (B, 0, R_LEN). The only entry point, so that one compilation serves single runs (B = 1)
    and batches alike. Runs share nothing, so a run's result does not depend on the thread
    count or its position in the batch."""
    for b in prange(G.shape[0]):
        run_one(G[b], Q0[b], QD0[b], TH0[b], P[b], SEEDS[b], E, TQ, S, OUT[b], FIN[b], REC[b])
