"""The closed-loop sampled-data kernel: template source compiled once per robot.

This file is plain Python so that it can be read and linted; :mod:`fpc_verify.sim.codegen` copies
its text into a generated module in the user's cache directory, replacing the *robot section*
below with code printed from sympy: the robot's run constants, H(q), C(q, qdot) qdot + F qdot +
g(q), x(q), J(q), g(q), and the saturations (44)-(46) from their one definition in
:mod:`fpc_verify.model.saturation`; ``jit`` / ``ijit`` / ``pjit`` / ``prange`` become numba's
``njit(cache=True)`` (inlined for ``ijit``, parallel for ``pjit``) and ``prange``.

Layout: structure of arrays over ``V`` *lanes*. A chunk of V runs of a batch advances in
lockstep; every quantity is a row ``w[ROW, 0:V]`` of one work array, and every step of the loop
is a short loop over the lanes with straight-line arithmetic (branches only as selects), which
LLVM turns into SIMD code. A lane whose run stopped keeps computing (its results are no longer
stored). Nothing is shared between lanes, each lane does exactly the same operations in the same
order wherever it sits, and the arithmetic is strict IEEE (no fastmath: every operation
correctly rounded, so a SIMD loop body and its scalar remainder give the same bits): a run's
result does not depend on its lane, its chunk, the batch size or the thread count. The last
chunk of a batch (and a single run) has fewer lanes ``nl``; every lane loop runs to ``nl``.

Math functions in the lane loops are the SIMD-friendly ones below (``sincos``, ``vexpm1``,
``vtanh``; error bounds in ``docs/simulation.md``); the noise generator and the Lyapunov
monitor's integral call libm once per sample, outside the RK4 hot path.

Array layouts (built by :mod:`fpc_verify.sim.simulate`):

* ``G`` (B, 13, M): gain rows, indices ``G_*`` below.
* ``E`` (10 + M, M): x_d, f_d (f_e convention of (1)), plane point, plane normal, spring K_e,
  spring x_e, force bound M_e of (5) (inf: none), diagonal K_e^-1 used by the monitor V (27)
  (per controller axis); then the controller-frame targets z_d = R x_d and f_dz = R f_d, and the
  M rows of R (the identity in the world frame; rows t, n of the wall frame, z = R x).
* ``TQ`` (3, N): torque limits T of (2), workspace lower and upper bounds (rad).
* ``S`` (S_LEN,): scalars, indices ``S_*`` below.
* ``OUT`` (B, O_LEN): accumulated metrics, ``O_*``; ``FIN`` (B, 2N + 2M): final q, qdot, x, f_e.
* ``REC`` (B, K, R_LEN) or (B, 0, R_LEN): one row per sample when recording.
"""

import math

import numpy as np

# >>> robot section (codegen replaces everything down to the closing marker)
N = 2
M = 2
NP = 0
NC = 1
V = 4


def jit(f):
    return f


def pjit(f):
    return f


def ijit(f):
    return f


prange = range


def robot_consts(p, w, l):
    """Run constants w[W_C:, l] (parameter-only subexpressions of the model) from lane l's
    parameter vector p, once per run."""
    raise NotImplementedError("template only: use fpc_verify.sim.codegen.load_kernel")


def robot_plant(w, nl):
    """Per lane: H into w[W_H:] (row-major), C qd + F qd + g into w[W_HV:], x into w[W_X:],
    J into w[W_J:], from the stage state w[W_YS:] and its sines and cosines w[W_SN:], w[W_CS:]."""
    raise NotImplementedError("template only: use fpc_verify.sim.codegen.load_kernel")


def robot_kin_grav(w, nl):
    """Per lane: x into w[W_X:], J into w[W_J:], g(q) of (1) into w[W_GQ:] (inputs as above)."""
    raise NotImplementedError("template only: use fpc_verify.sim.codegen.load_kernel")


def sat_h(z, L, Mx):
    """sigma_h (44), printed from fpc_verify.model.saturation.sigma_expr."""
    raise NotImplementedError("template only: use fpc_verify.sim.codegen.load_kernel")


def sat_s(z, L, Mx):
    """sigma_s (45)-(46), printed from fpc_verify.model.saturation.sigma_expr."""
    raise NotImplementedError("template only: use fpc_verify.sim.codegen.load_kernel")


# <<< robot section

G_KP, G_KF, G_KD, G_A, G_B = 0, 1, 2, 3, 4
G_MP, G_LP, G_MF, G_LF, G_MD, G_LD, G_ME, G_LE = 5, 6, 7, 8, 9, 10, 11, 12
G_LEN = 13
E_XD, E_FD, E_PT, E_NRM, E_KE, E_XE, E_FB, E_KINV = 0, 1, 2, 3, 4, 5, 6, 7
E_ZD, E_FZD, E_R = 8, 9, 10  # controller-frame targets z_d, f_dz, then the M rows of R
E_LEN = E_R + M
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
S_FRAME = 18  # 0: world frame (7) on x; 1: wall frame, (7), (9), (10) on z = R x
S_LEN = 19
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

# rows of the work array w (W_LEN, V)
L_Y = 2 * N + 1
W_Y = 0  # the integrated state (q, qdot, energy)
W_YS = W_Y + L_Y  # the state of the current RK4 stage
W_K1 = W_YS + L_Y  # the four RK4 slopes
W_SN = W_K1 + 4 * L_Y  # sin, cos of the stage's angles
W_CS = W_SN + N
W_H = W_CS + N
W_HV = W_H + N * N
W_X = W_HV + N
W_J = W_X + M
W_XD = W_J + M * N
W_FE = W_XD + M
W_CON = W_FE + M  # 1.0 in contact
W_R = W_CON + 1
W_QDD = W_R + N
W_TAU = W_QDD + N
W_GQ = W_TAU + N
W_GE = W_GQ + N  # elimination scratch (N, N + 1) for N > 3
W_C = W_GE + N * (N + 1)  # run constants (robot_consts)
# per-sample quantities of the controller and the metrics
W_QT = W_C + NC  # true q, qdot, energy at t_k
W_XT = W_QT + L_Y  # true x, J, H at t_k
W_JT = W_XT + M
W_HT = W_JT + M * N
W_FT = W_HT + N * N  # true f_e at t_k
W_FM = W_FT + M  # measured force
W_XM = W_FM + M  # x, J at the measured q
W_JM = W_XM + M
W_GX = W_JM + M * N
W_UX = W_GX + M
W_VEL = W_UX + M
W_VBD = W_VEL + M
W_THC = W_VBD + M
W_XPR = W_THC + M
W_SV = W_XPR + M
W_WV = W_SV + M
W_U = W_WV + N
W_CT = W_U + N  # contact at t_k
W_VN = W_CT + 1  # V of (27) at t_k
W_NZ = W_VN + 1  # noise draws (N + M)
W_G = W_NZ + N + M  # the lane's gains (13 * M)
W_DEC = W_G + G_LEN * M  # e^{-A T_s}
W_KAP = W_DEC + M  # kappa of (8)
W_DET0 = W_KAP + 1
W_VPR = W_DET0 + 1  # V at the previous sample
W_ONS = W_VPR + 1  # contact onset seen
W_WAS = W_ONS + 1  # in contact at the previous sample
W_ALIVE = W_WAS + 1
W_ST = W_ALIVE + 1  # status
W_DONE = W_ST + 1
W_OUT = W_DONE + 1  # O_LEN accumulators
W_FIN = W_OUT + O_LEN  # the state where the run stopped (q, qdot, energy)
W_ZM = W_FIN + L_Y  # controller frame: measured z = R x, measured force R f
W_FZ = W_ZM + M
W_ZT = W_FZ + M  # controller frame: true z, true force (the monitor's)
W_FZT = W_ZT + M
W_UZ = W_FZT + M  # u_z of (7) in the wall frame, before u_x = R^T u_z
W_E = W_UZ + M  # a copy of E (E_LEN, M), the same in every lane
W_E_XD, W_E_FD, W_E_PT, W_E_NRM = W_E, W_E + M, W_E + 2 * M, W_E + 3 * M
W_E_KE, W_E_XE, W_E_FB, W_E_KINV = W_E + 4 * M, W_E + 5 * M, W_E + 6 * M, W_E + 7 * M
W_E_ZD, W_E_FZD, W_E_R = W_E + 8 * M, W_E + 9 * M, W_E + 10 * M
W_LEN = W_E + E_LEN * M

GOLDEN = np.uint64(0x9E3779B97F4A7C15)
MIX1 = np.uint64(0xBF58476D1CE4E5B9)
MIX2 = np.uint64(0x94D049BB133111EB)

# sin/cos: Cody-Waite reduction by pi/2 in three parts (fdlibm's constants; the first two have
# 33 significant bits, so n * PIO2_1 and n * PIO2_2 are exact for |n| < 2^20), then fdlibm's
# minimax polynomials on |r| <= pi/4
TWO_OVER_PI = 6.36619772367581382433e-01
PIO2_1 = 1.57079632673412561417e00
PIO2_2 = 6.07710050630396597660e-11
PIO2_3 = 2.02226624871116645580e-21
S1, S2, S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
S4, S5, S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
C1, C2, C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
C4, C5, C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
# expm1: reduction by ln 2 (fdlibm's split: LN2_HI has 32 significant bits), Taylor to t^13
INV_LN2 = 1.44269504088896338700e00
LN2_HI = 6.93147180369123816490e-01
LN2_LO = 1.90821492927058770002e-10


@ijit
def sincos(x):
    """(sin x, cos x) without libm: branch-free, so lane loops vectorise. Accurate to a few
    ulp for |x| < 2^20 pi/2 (docs/simulation.md); angles here are a few radians."""
    n = math.floor(x * TWO_OVER_PI + 0.5)
    r = ((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3
    z = r * r
    s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))))
    c = 1.0 - (0.5 * z - z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))))
    qd = n - 4.0 * math.floor(0.25 * n)  # n mod 4 in floating point (no int64 in SIMD)
    sn = s if qd == 0.0 else (c if qd == 1.0 else (-s if qd == 2.0 else -c))
    cs = c if qd == 0.0 else (-s if qd == 1.0 else (-c if qd == 2.0 else s))
    return sn, cs


@ijit
def vexpm1(y):
    """e^y - 1 for 0 <= y <= 40 without libm: y = k ln 2 + t, |t| <= ln 2 / 2, Taylor to t^13
    (truncation < 1e-17 relative), 2^k by exact squarings (no table, no bit casts, no
    integers: everything stays in SIMD doubles)."""
    k = math.floor(y * INV_LN2 + 0.5)
    t = (y - k * LN2_HI) - k * LN2_LO
    p = t * (
        1.0
        + t
        * (
            1.0 / 2.0
            + t
            * (
                1.0 / 6.0
                + t
                * (
                    1.0 / 24.0
                    + t
                    * (
                        1.0 / 120.0
                        + t
                        * (
                            1.0 / 720.0
                            + t
                            * (
                                1.0 / 5040.0
                                + t
                                * (
                                    1.0 / 40320.0
                                    + t
                                    * (
                                        1.0 / 362880.0
                                        + t
                                        * (
                                            1.0 / 3628800.0
                                            + t
                                            * (
                                                1.0 / 39916800.0
                                                + t * (1.0 / 479001600.0 + t / 6227020800.0)
                                            )
                                        )
                                    )
                                )
                            )
                        )
                    )
                )
            )
        )
    )
    # 2^k, 0 <= k <= 58, from the bits of k taken in floating point (exact)
    f = 1.0
    sq = 2.0
    for _ in range(6):
        h = math.floor(0.5 * k)
        f *= sq if k - 2.0 * h > 0.0 else 1.0
        sq *= sq
        k = h
    return (f - 1.0) + f * p


@ijit
def vtanh(x):
    """tanh x = e/(e + 2), e = expm1(2|x|), sign restored; |x| >= 20 gives +-1 (as libm)."""
    a = min(2.0 * abs(x), 40.0)
    e = vexpm1(a)
    return math.copysign(e / (e + 2.0), x)


@jit
def uniform(st, l):
    """splitmix64 step of lane l -> a double in (0, 1]; seeded, reproducible, per lane."""
    st[l] = st[l] + GOLDEN
    z = st[l]
    z = (z ^ (z >> np.uint64(30))) * MIX1
    z = (z ^ (z >> np.uint64(27))) * MIX2
    z = z ^ (z >> np.uint64(31))
    return (float(z >> np.uint64(11)) + 1.0) * 1.1102230246251565e-16


@jit
def randn(st, l):
    """Standard normal by Box-Muller (libm: once per sample, not in the RK4 loop)."""
    u1 = uniform(st, l)
    u2 = uniform(st, l)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@ijit
def sigma(kind, z, L, Mx):
    """sigma_h (44) when kind == 0, else sigma_s (45)-(46)."""
    return sat_h(z, L, Mx) if kind == 0 else sat_s(z, L, Mx)


@jit
def sigma_integral(kind, y, L, Mx):
    """int_0^y sigma(s) ds, closed form, for the monitor V (27) (not in the RK4 loop)."""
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
def trig(w, nl):
    """Sines and cosines of the stage angles w[W_YS:] into w[W_SN:], w[W_CS:]."""
    for i in range(N):
        for l in range(nl):
            s, c = sincos(w[W_YS + i, l])
            w[W_SN + i, l] = s
            w[W_CS + i, l] = c


@ijit
def solve_rows(w, a0, b0, x0, transpose, nl):
    """Per lane: solve A x = b (A^T x = b if transpose), A the N x N rows w[a0:] (row-major),
    b = w[b0:], x into w[x0:]; returns nothing, det A into w[W_GE, :] (0: singular, x unset).

    Closed forms for N = 2, 3 (N is a compile-time constant, so the other branches vanish);
    Gaussian elimination with partial pivoting otherwise (not vectorised: pivoting branches).
    """
    if N == 2:
        for l in range(nl):
            a, d = w[a0, l], w[a0 + 3, l]
            bb = w[a0 + 2, l] if transpose else w[a0 + 1, l]
            c = w[a0 + 1, l] if transpose else w[a0 + 2, l]
            det = a * d - bb * c
            b1, b2 = w[b0, l], w[b0 + 1, l]
            ok = det != 0.0
            w[x0, l] = (d * b1 - bb * b2) / det if ok else w[x0, l]
            w[x0 + 1, l] = (a * b2 - c * b1) / det if ok else w[x0 + 1, l]
            w[W_GE, l] = det
        return
    if N == 3:
        for l in range(nl):
            h00 = w[a0, l]
            h11 = w[a0 + 4, l]
            h22 = w[a0 + 8, l]
            h01 = w[a0 + 3, l] if transpose else w[a0 + 1, l]
            h02 = w[a0 + 6, l] if transpose else w[a0 + 2, l]
            h10 = w[a0 + 1, l] if transpose else w[a0 + 3, l]
            h12 = w[a0 + 7, l] if transpose else w[a0 + 5, l]
            h20 = w[a0 + 2, l] if transpose else w[a0 + 6, l]
            h21 = w[a0 + 5, l] if transpose else w[a0 + 7, l]
            c00 = h11 * h22 - h12 * h21
            c01 = h12 * h20 - h10 * h22
            c02 = h10 * h21 - h11 * h20
            det = h00 * c00 + h01 * c01 + h02 * c02
            r0, r1, r2 = w[b0, l], w[b0 + 1, l], w[b0 + 2, l]
            ok = det != 0.0
            x1 = (c00 * r0 + (h02 * h21 - h01 * h22) * r1 + (h01 * h12 - h02 * h11) * r2) / det
            x2 = (c01 * r0 + (h00 * h22 - h02 * h20) * r1 + (h02 * h10 - h00 * h12) * r2) / det
            x3 = (c02 * r0 + (h01 * h20 - h00 * h21) * r1 + (h00 * h11 - h01 * h10) * r2) / det
            w[x0, l] = x1 if ok else w[x0, l]
            w[x0 + 1, l] = x2 if ok else w[x0 + 1, l]
            w[x0 + 2, l] = x3 if ok else w[x0 + 2, l]
            w[W_GE, l] = det
        return
    n1 = N + 1
    g = W_GE + 1  # row W_GE holds det; the (N, N + 1) scratch follows it
    for l in range(nl):
        for i in range(N):
            for j in range(N):
                w[g + i * n1 + j, l] = w[a0 + j * N + i, l] if transpose else w[a0 + i * N + j, l]
            w[g + i * n1 + N, l] = w[b0 + i, l]
        det = 1.0
        for c in range(N):
            p = c
            for r in range(c + 1, N):
                if abs(w[g + r * n1 + c, l]) > abs(w[g + p * n1 + c, l]):
                    p = r
            if p != c:
                for k in range(n1):
                    a = w[g + c * n1 + k, l]
                    w[g + c * n1 + k, l] = w[g + p * n1 + k, l]
                    w[g + p * n1 + k, l] = a
                det = -det
            piv = w[g + c * n1 + c, l]
            det *= piv
            if piv == 0.0:
                break
            for r in range(c + 1, N):
                f = w[g + r * n1 + c, l] / piv
                for k in range(c, n1):
                    w[g + r * n1 + k, l] -= f * w[g + c * n1 + k, l]
        w[W_GE, l] = det
        if det != 0.0:
            for i in range(N - 1, -1, -1):
                a = w[g + i * n1 + N, l]
                for k in range(i + 1, N):
                    a -= w[g + i * n1 + k, l] * w[x0 + k, l]
                w[x0 + i, l] = a / w[g + i * n1 + i, l]


@ijit
def env_force(w, env, stiff, damp, lam_max, nl):
    """Per lane: f_e of (1) (force the robot exerts on the environment) at x = w[W_X:], xdot =
    w[W_XD:], into w[W_FE:]; w[W_CON] = 1.0 in contact.

    Plane: penetration d = -n.(x - p) > 0 gives a push k d + c ddot >= 0 along the outward
    normal n on the robot, so f_e = -(k d + c ddot) n; its magnitude is cut at ``lam_max`` so
    that every component stays within the bound M_e of (5). Spring: (4), cut componentwise at
    M_e.
    """
    if env == 0:
        for l in range(nl):
            pen = 0.0
            vn = 0.0
            for j in range(M):
                nj = w[W_E_NRM + j, 0]
                pen -= nj * (w[W_X + j, l] - w[W_E_PT + j, 0])
                vn -= nj * w[W_XD + j, l]
            inside = pen > 0.0
            lam = min(max(stiff * pen + damp * vn, 0.0), lam_max)
            for j in range(M):
                w[W_FE + j, l] = -lam * w[W_E_NRM + j, 0] if inside else 0.0
            w[W_CON, l] = 1.0 if inside else 0.0
        return
    for l in range(nl):
        for j in range(M):
            fb = w[W_E_FB + j, 0]
            f = w[W_E_KE + j, 0] * (w[W_X + j, l] - w[W_E_XE + j, 0])
            w[W_FE + j, l] = min(max(f, -fb), fb)
        w[W_CON, l] = 1.0


@ijit
def rhs(w, ko, env, stiff, damp, lam_max, nl):
    """Plant (1) with the environment at the stage state w[W_YS:], plus the supplied power
    qdot^T tau as state 2N; the derivative goes to rows w[ko:ko + 2N + 1]."""
    trig(w, nl)
    robot_plant(w, nl)
    for j in range(M):
        for l in range(nl):
            a = 0.0
            for i in range(N):
                a += w[W_J + j * N + i, l] * w[W_YS + N + i, l]
            w[W_XD + j, l] = a
    env_force(w, env, stiff, damp, lam_max, nl)
    for l in range(nl):
        p = 0.0
        for i in range(N):
            a = w[W_TAU + i, l] - w[W_HV + i, l]
            for j in range(M):
                a -= w[W_J + j * N + i, l] * w[W_FE + j, l]
            w[W_R + i, l] = a
            p += w[W_YS + N + i, l] * w[W_TAU + i, l]
        w[ko + 2 * N, l] = p
    solve_rows(w, W_H, W_R, W_QDD, False, nl)
    for i in range(N):
        for l in range(nl):
            w[ko + i, l] = w[W_YS + N + i, l]
            w[ko + N + i, l] = w[W_QDD + i, l]


@ijit
def rk4(w, dt, env, stiff, damp, lam_max, nl):
    """One classical RK4 step of length dt of the state w[W_Y:], torque w[W_TAU:] held.

    The four stages share one call site of ``rhs`` (one inlined copy: compile time).
    """
    for stage in range(4):
        c = dt if stage == 3 else 0.5 * dt
        ko = W_K1 + (stage - 1) * L_Y  # the previous stage's slope
        if stage == 0:
            for i in range(L_Y):
                for l in range(nl):
                    w[W_YS + i, l] = w[W_Y + i, l]
        else:
            for i in range(L_Y):
                for l in range(nl):
                    w[W_YS + i, l] = w[W_Y + i, l] + c * w[ko + i, l]
        rhs(w, W_K1 + stage * L_Y, env, stiff, damp, lam_max, nl)
    for i in range(L_Y):
        for l in range(nl):
            w[W_Y + i, l] += (
                dt
                / 6.0
                * (
                    w[W_K1 + i, l]
                    + 2.0 * w[W_K1 + L_Y + i, l]
                    + 2.0 * w[W_K1 + 2 * L_Y + i, l]
                    + w[W_K1 + 3 * L_Y + i, l]
                )
            )


@ijit
def rotate(w, src, dst, transpose, nl):
    """Per lane: w[dst:dst + M] = R w[src:src + M] (R^T if ``transpose``), R = the rows E_R of E
    (the wall frame's rows t, n). Only called in the wall frame: the world-frame loop never
    multiplies by the identity, so its arithmetic is exactly that of the paper's (7)."""
    for i in range(M):
        for l in range(nl):
            a = 0.0
            for k in range(M):
                r = w[W_E_R + k * M + i, 0] if transpose else w[W_E_R + i * M + k, 0]
                a += r * w[src + k, l]
            w[dst + i, l] = a


@ijit
def copy_rows(w, src, dst, nl):
    """Per lane: w[dst:dst + M] = w[src:src + M]."""
    for i in range(M):
        for l in range(nl):
            w[dst + i, l] = w[src + i, l]


@ijit
def kin_at_stage(w, nl):
    """x, J, g at the angles in w[W_YS:W_YS + N] (into w[W_X:], w[W_J:], w[W_GQ:])."""
    trig(w, nl)
    robot_kin_grav(w, nl)


@jit
def run_chunk(G, Q0, QD0, TH0, P, SEEDS, E, TQ, S, OUT, FIN, REC, b0, nl):
    """Runs b0 .. b0 + nl - 1 of a batch in lockstep (one lane each): from q(0) = Q0[b],
    qdot(0) = QD0[b], the estimate (10) at theta(0) = TH0[b], robot parameters P[b], noise
    seed SEEDS[b]; metrics into OUT[b] and FIN[b], samples into REC[b] if it has rows."""
    Ts = S[S_TS]
    nsub = int(S[S_SUB])
    K = int(S[S_K])
    ctrl = int(S[S_CTRL])
    kp, kf, kd, ke = int(S[S_SATP]), int(S[S_SATF]), int(S[S_SATD]), int(S[S_SATE])
    enc, pn, fn = S[S_ENC], S[S_PNOISE], S[S_FNOISE]
    env, stiff, damp = int(S[S_ENV]), S[S_STIFF], S[S_DAMP]
    eps, vmax, stopws, sing = S[S_EPS], S[S_VMAX], S[S_STOPWS] > 0.0, S[S_SING]
    wall = S[S_FRAME] > 0.0
    lam_max = np.inf
    for j in range(M):
        if E[E_NRM, j] != 0.0:
            lam_max = min(lam_max, E[E_FB, j] / abs(E[E_NRM, j]))
    has_rec = REC.shape[1] > 0
    nrec = REC.shape[0]
    w = np.zeros((W_LEN, V))
    st = np.zeros(V, dtype=np.uint64)
    for r_ in range(E_LEN):
        for j in range(M):
            w[W_E + r_ * M + j, 0] = E[r_, j]
    for l in range(nl):
        b = b0 + l
        st[l] = SEEDS[b]
        robot_consts(P[b], w, l)
        for r_ in range(G_LEN):
            for j in range(M):
                w[W_G + r_ * M + j, l] = G[b, r_, j]
        kap = G[b, G_KD, 0]
        for j in range(M):
            kap = max(kap, G[b, G_KD, j])  # kappa of (8), slope-1 saturations (section 5)
            w[W_DEC + j, l] = math.exp(-G[b, G_A, j] * Ts)
            w[W_THC + j, l] = TH0[b, j]
        w[W_KAP, l] = kap
        for i in range(N):
            w[W_Y + i, l] = Q0[b, i]
            w[W_Y + N + i, l] = QD0[b, i]
            w[W_YS + i, l] = Q0[b, i]
        w[W_ALIVE, l] = 1.0
        w[W_OUT + O_TCON, l] = -1.0
    kin_at_stage(w, nl)
    solve_rows(w, W_J, W_GQ, W_WV, False, nl)
    for l in range(nl):
        w[W_DET0, l] = abs(w[W_GE, l])
    for k in range(K):
        alive = 0
        for l in range(nl):
            alive += 1 if w[W_ALIVE, l] > 0.0 else 0
        if alive == 0:
            break
        # --- the true state at t_k: H, x, J, xdot, f_e (the metrics' and the contact's)
        for i in range(L_Y):
            for l in range(nl):
                w[W_QT + i, l] = w[W_Y + i, l]
                w[W_YS + i, l] = w[W_Y + i, l]
        trig(w, nl)
        robot_plant(w, nl)
        for j in range(M):
            for l in range(nl):
                a = 0.0
                for i in range(N):
                    a += w[W_J + j * N + i, l] * w[W_QT + N + i, l]
                w[W_XD + j, l] = a
                w[W_XT + j, l] = w[W_X + j, l]
        for r_ in range(M * N):
            for l in range(nl):
                w[W_JT + r_, l] = w[W_J + r_, l]
        for r_ in range(N * N):
            for l in range(nl):
                w[W_HT + r_, l] = w[W_H + r_, l]
        env_force(w, env, stiff, damp, lam_max, nl)
        for l in range(nl):
            w[W_CT, l] = w[W_CON, l]
            for j in range(M):
                w[W_FT + j, l] = w[W_FE + j, l]
        # --- sensing: encoder quantisation, then additive white noise (section 5)
        if pn > 0.0 or fn > 0.0:
            for l in range(nl):
                for i in range(N):
                    w[W_NZ + i, l] = pn * randn(st, l) if pn > 0.0 else 0.0
                for j in range(M):
                    w[W_NZ + N + j, l] = fn * randn(st, l) if fn > 0.0 else 0.0
        for i in range(N):
            for l in range(nl):
                q = w[W_QT + i, l]
                qm = q if enc <= 0.0 else enc * math.floor(q / enc + 0.5)
                w[W_YS + i, l] = qm + w[W_NZ + i, l] if pn > 0.0 else qm
        kin_at_stage(w, nl)
        for j in range(M):
            for l in range(nl):
                w[W_XM + j, l] = w[W_X + j, l]
                w[W_FM + j, l] = w[W_FT + j, l] + w[W_NZ + N + j, l] if fn > 0.0 else w[W_FT + j, l]
        for r_ in range(M * N):
            for l in range(nl):
                w[W_JM + r_, l] = w[W_J + r_, l]
        # --- controller (7) at t_k on the measurements, in its frame: z = R x, R f (wall) or
        # x, f themselves (world: copies, so the world-frame arithmetic is the paper's (7))
        solve_rows(w, W_JM, W_GQ, W_GX, True, nl)  # g_x = J^-T g (3)
        for l in range(nl):
            if w[W_ALIVE, l] > 0.0 and abs(w[W_GE, l]) < sing * w[W_DET0, l]:
                w[W_ALIVE, l] = 0.0
                w[W_ST, l] = ST_SING
                w[W_DONE, l] = k
                for i in range(L_Y):
                    w[W_FIN + i, l] = w[W_QT + i, l]
        if wall:
            rotate(w, W_XM, W_ZM, False, nl)
            rotate(w, W_FM, W_FZ, False, nl)
        else:
            copy_rows(w, W_XM, W_ZM, nl)
            copy_rows(w, W_FM, W_FZ, nl)
        uo = W_UZ if wall else W_UX  # the wall frame's u_z becomes u_x = R^T u_z below
        for j in range(M):
            for l in range(nl):
                xm = w[W_ZM + j, l]
                xb = xm - w[W_E_ZD + j, 0]
                bj = w[W_G + G_B * M + j, l]
                if k == 0:
                    w[W_THC + j, l] -= bj * xb  # theta_c(0) = theta(0) - B x_bar(0) by (10)
                    w[W_XPR + j, l] = xm
                vbd = (xm - w[W_XPR + j, l]) / Ts  # backward difference (section 5)
                thc = w[W_THC + j, l]
                est = thc + bj * xb  # (10)
                vel = est if ctrl == 0 else vbd
                fm = w[W_FZ + j, l]
                fb = fm - w[W_E_FZD + j, 0]
                gr = W_G + j
                gx = 0.0 if wall else w[W_GX + j, l]  # wall frame: g_x added after R^T
                w[uo + j, l] = (
                    -sigma(kf, w[gr + G_KF * M, l] * fb, w[gr + G_LF * M, l], w[gr + G_MF * M, l])
                    - sigma(kp, w[gr + G_KP * M, l] * xb, w[gr + G_LP * M, l], w[gr + G_MP * M, l])
                    - sigma(kd, w[gr + G_KD * M, l] * vel, w[gr + G_LD * M, l], w[gr + G_MD * M, l])
                    + gx
                    + sigma(ke, fm, w[gr + G_LE * M, l], w[gr + G_ME * M, l])
                )
                # (9) discretised exactly for x_bar held over the sample (zero-order hold)
                dec = w[W_DEC + j, l]
                w[W_THC + j, l] = dec * thc - (1.0 - dec) * bj * xb
                w[W_XPR + j, l] = xm
                w[W_VEL + j, l] = vel
                w[W_VBD + j, l] = vbd
        if wall:  # u_x = R^T u_z + g_x
            rotate(w, W_UZ, W_UX, True, nl)
            for j in range(M):
                for l in range(nl):
                    w[W_UX + j, l] += w[W_GX + j, l]
        for i in range(N):
            Ti = TQ[T_T, i]
            for l in range(nl):
                a = 0.0
                for j in range(M):
                    a += w[W_JM + j * N + i, l] * w[W_UX + j, l]
                w[W_U + i, l] = a  # u = J^T u_x (Assumption 4)
                w[W_TAU + i, l] = Ti * min(max(a / Ti, -1.0), 1.0)  # (2)
        # --- metrics at t_k on the true state: V of (27) and its parts (in the controller's
        # frame: its gains are per axis of that frame)
        if wall:
            rotate(w, W_XT, W_ZT, False, nl)
            rotate(w, W_FT, W_FZT, False, nl)
        else:
            copy_rows(w, W_XT, W_ZT, nl)
            copy_rows(w, W_FT, W_FZT, nl)
        for l in range(nl):
            vv = 0.0
            for j in range(M):
                xb = w[W_ZT + j, l] - w[W_E_ZD + j, 0]
                fb = w[W_FZT + j, l] - w[W_E_FZD + j, 0]
                gr = W_G + j
                kfj, kpj = w[gr + G_KF * M, l], w[gr + G_KP * M, l]
                lf, mf = w[gr + G_LF * M, l], w[gr + G_MF * M, l]
                lp, mp = w[gr + G_LP * M, l], w[gr + G_MP * M, l]
                vel = w[W_VEL + j, l]
                vv += w[W_E_KINV + j, 0] * sigma_integral(kf, kfj * fb, lf, mf) / kfj
                vv += sigma_integral(kp, kpj * xb, lp, mp) / kpj
                vv += 0.5 * w[W_KAP, l] * vel * vel / w[gr + G_B * M, l]
                w[W_SV + j, l] = sigma(kf, kfj * fb, lf, mf) + sigma(kp, kpj * xb, lp, mp)
            w[W_VN, l] = vv
        # wv = J^-1 (s_F + s_P): eps xdot^T H_x s = eps qd^T H wv (s rotated back to x)
        if wall:
            copy_rows(w, W_SV, W_UZ, nl)
            rotate(w, W_UZ, W_SV, True, nl)
        solve_rows(w, W_JT, W_SV, W_WV, False, nl)
        for l in range(nl):
            vv = w[W_VN, l]
            for i in range(N):
                for i2 in range(N):
                    vv += (
                        w[W_HT + i * N + i2, l]
                        * w[W_QT + N + i, l]
                        * (0.5 * w[W_QT + N + i2, l] + eps * w[W_WV + i2, l])
                    )
            w[W_VN, l] = vv
        for l in range(nl):
            if w[W_ALIVE, l] <= 0.0:
                continue
            o = W_OUT
            contact = w[W_CT, l] > 0.0
            onset = w[W_ONS, l] > 0.0
            for i in range(N):
                Ti = TQ[T_T, i]
                w[o + O_TAU, l] = max(w[o + O_TAU, l], abs(w[W_TAU + i, l]) / Ti)
                w[o + O_U, l] = max(w[o + O_U, l], abs(w[W_U + i, l]) / Ti)
            for j in range(M):
                xb = w[W_XT + j, l] - w[W_E_XD + j, 0]
                fb = w[W_FT + j, l] - w[W_E_FD + j, 0]
                w[o + O_POS, l] += xb * xb * Ts
                if contact or onset:
                    w[o + O_FON, l] += fb * fb * Ts
                if contact:
                    w[o + O_FCON, l] += fb * fb * Ts
            vv = w[W_VN, l]
            if contact:
                w[o + O_CONDUR, l] += Ts
                if not onset:
                    onset = True
                    w[W_ONS, l] = 1.0
                    w[o + O_TCON, l] = k * Ts
                if w[W_WAS, l] > 0.0:
                    w[o + O_VPAIRS, l] += 1.0
                    if vv > w[W_VPR, l]:
                        w[o + O_VINC, l] += 1.0
            if onset:
                w[o + O_FONDUR, l] += Ts
            w[W_WAS, l] = 1.0 if contact else 0.0
            w[W_VPR, l] = vv
            w[o + O_EMAX, l] = max(w[o + O_EMAX, l], abs(w[W_QT + 2 * N, l]))
            b = b0 + l
            if has_rec and b < nrec:
                r = REC[b, k]
                r[R_T] = k * Ts
                r[R_E] = w[W_QT + 2 * N, l]
                r[R_V] = vv
                r[R_C] = w[W_CT, l]
                for i in range(N):
                    r[R_Q + i] = w[W_QT + i, l]
                    r[R_QD + i] = w[W_QT + N + i, l]
                    r[R_U + i] = w[W_U + i, l]
                    r[R_TAU + i] = w[W_TAU + i, l]
                for j in range(M):
                    r[R_X + j] = w[W_XT + j, l]
                    r[R_XD + j] = w[W_XD + j, l]
                    r[R_FE + j] = w[W_FT + j, l]
                    r[R_FM + j] = w[W_FM + j, l]
                    r[R_VEL + j] = w[W_VEL + j, l]
                    r[R_VBD + j] = w[W_VBD + j, l]
        # --- plant over [t_k, t_k+1]: nsub RK4 steps with tau held
        for _ in range(nsub):
            rk4(w, Ts / nsub, env, stiff, damp, lam_max, nl)
        for l in range(nl):
            if w[W_ALIVE, l] <= 0.0:
                continue
            w[W_DONE, l] = k + 1
            status = ST_OK
            for i in range(L_Y):
                if not math.isfinite(w[W_Y + i, l]):
                    status = ST_NAN
            if status == ST_OK:
                for i in range(N):
                    if abs(w[W_Y + N + i, l]) > vmax:
                        status = ST_FAST
                    if stopws and (w[W_Y + i, l] < TQ[T_LO, i] or w[W_Y + i, l] > TQ[T_HI, i]):
                        status = ST_WS
            if status != ST_OK:
                w[W_ALIVE, l] = 0.0
                w[W_ST, l] = status
                for i in range(L_Y):
                    w[W_FIN + i, l] = w[W_Y + i, l]
            else:
                w[W_OUT + O_EMAX, l] = max(w[W_OUT + O_EMAX, l], abs(w[W_Y + 2 * N, l]))
    # --- final q, qdot, x, f_e where each run stopped
    for l in range(nl):
        if w[W_ALIVE, l] > 0.0:
            for i in range(L_Y):
                w[W_FIN + i, l] = w[W_Y + i, l]
        for i in range(2 * N):
            w[W_YS + i, l] = w[W_FIN + i, l]
    kin_at_stage(w, nl)
    for j in range(M):
        for l in range(nl):
            a = 0.0
            for i in range(N):
                a += w[W_J + j * N + i, l] * w[W_FIN + N + i, l]
            w[W_XD + j, l] = a
    env_force(w, env, stiff, damp, lam_max, nl)
    for l in range(nl):
        b = b0 + l
        for o in range(O_LEN):
            OUT[b, o] = w[W_OUT + o, l]
        OUT[b, O_STATUS] = w[W_ST, l]
        OUT[b, O_DONE] = w[W_DONE, l]
        OUT[b, O_EFIN] = w[W_FIN + 2 * N, l]
        for i in range(N):
            FIN[b, i] = w[W_FIN + i, l]
            FIN[b, N + i] = w[W_FIN + N + i, l]
        for j in range(M):
            FIN[b, 2 * N + j] = w[W_X + j, l]
            FIN[b, 2 * N + M + j] = w[W_FE + j, l]


@pjit
def run_batch(G, Q0, QD0, TH0, P, SEEDS, E, TQ, S, OUT, FIN, REC):
    """B runs in chunks of up to V lanes over parallel threads: G (B, 13, M),
    Q0 (B, N), QD0 (B, N), TH0 (B, M), P (B, max(NP, 1)), SEEDS (B,), OUT (B, O_LEN),
    FIN (B, 2N + 2M), REC (B' <= B, K, R_LEN) or (B', 0, R_LEN). The only entry point, so that
    one compilation serves single runs and batches alike."""
    B = G.shape[0]
    for c in prange((B + V - 1) // V):
        run_chunk(G, Q0, QD0, TH0, P, SEEDS, E, TQ, S, OUT, FIN, REC, c * V, min(V, B - c * V))


@jit
def kinematics(P, Q, X, JJ):
    """x(q) and J(q) of the B rows of Q with parameters P (B, max(NP, 1)), for checks."""
    w = np.zeros((W_LEN, V))
    B = Q.shape[0]
    for c in range(0, B, V):
        nl = min(V, B - c)
        for l in range(nl):
            b = c + l
            robot_consts(P[b], w, l)
            for i in range(N):
                w[W_YS + i, l] = Q[b, i]
        kin_at_stage(w, nl)
        for l in range(nl):
            for j in range(M):
                X[c + l, j] = w[W_X + j, l]
                for i in range(N):
                    JJ[c + l, j, i] = w[W_J + j * N + i, l]
