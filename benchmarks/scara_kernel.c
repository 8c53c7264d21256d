/* Hand-written vectorised C kernel of the SCARA sampled-data loop (robots/scara_experiment.toml):
 * the baseline that benchmarks/simulate.py builds with the system compiler and times beside
 * the generated numba kernel (fpc_verify/sim/template.py).
 *
 * Same loop as the numba kernel, written by hand for the parallelogram SCARA of robots/scara.toml
 * (x, J, H, Christoffel C qd, F qd; g = 0): controller (7) with the estimator (9)-(10) or a
 * backward difference at each sample on quantised, noisy measurements; u = J^T u_x; actuator
 * saturation (2); `substeps` classical RK4 steps of the plant (1) with the plane contact per
 * sample; the same metrics (L2 errors, energy, contact, torque ratios, Lyapunov monitor (27)).
 * Same SIMD-friendly math (sincos, expm1, tanh polynomials), same splitmix64 + Box-Muller noise.
 *
 * Structure of arrays over V lanes: every quantity is a double[V], every step a loop over the
 * lanes with selects only, which the compiler turns into AVX2 code (cc -O3 -march=native).
 * Array arguments use the layouts of the numba kernel's run_batch (see template.py).
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#define V 32
#define N 2
#define M 2
#define LY (2 * N + 1)
#define LOOP for (int l = 0; l < V; l++)
/* min/max as selects (what the numba kernel does); fmin/fmax do not vectorise without -ffast-math */
#define MIN(a, b) ((b) < (a) ? (b) : (a))
#define MAX(a, b) ((b) > (a) ? (b) : (a))

enum { G_KP, G_KF, G_KD, G_A, G_B, G_MP, G_LP, G_MF, G_LF, G_MD, G_LD, G_ME, G_LE, G_LEN };
enum { E_XD, E_FD, E_PT, E_NRM, E_KE, E_XE, E_FB, E_KINV };
enum { S_TS, S_SUB, S_K, S_ENV, S_STIFF, S_DAMP, S_ENC, S_PNOISE, S_FNOISE, S_CTRL, S_SATP,
       S_SATF, S_SATD, S_SATE, S_STOPWS, S_SING, S_EPS, S_VMAX };
enum { O_POS, O_FON, O_FONDUR, O_FCON, O_CONDUR, O_EMAX, O_TCON, O_TAU, O_U, O_VINC, O_VPAIRS,
       O_STATUS, O_DONE, O_EFIN, O_LEN };
enum { ST_OK, ST_NAN, ST_WS, ST_SING, ST_FAST };

static const double TWO_OVER_PI = 6.36619772367581382433e-01;
static const double PIO2_1 = 1.57079632673412561417e00, PIO2_2 = 6.07710050630396597660e-11,
                    PIO2_3 = 2.02226624871116645580e-21;
static const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                    S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                    S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
static const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                    C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                    C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
static const double INV_LN2 = 1.44269504088896338700e00, LN2_HI = 6.93147180369123816490e-01,
                    LN2_LO = 1.90821492927058770002e-10;

static inline void sincos_v(const double *restrict x, double *restrict sn, double *restrict cs) {
    LOOP {
        double n = floor(x[l] * TWO_OVER_PI + 0.5);
        double r = ((x[l] - n * PIO2_1) - n * PIO2_2) - n * PIO2_3;
        double z = r * r;
        double s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
        double c = 1.0 - (0.5 * z - z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
        double q = n - 4.0 * floor(0.25 * n);
        double ms = -s, mc = -c;
        sn[l] = q == 0.0 ? s : (q == 1.0 ? c : (q == 2.0 ? ms : mc));
        cs[l] = q == 0.0 ? c : (q == 1.0 ? ms : (q == 2.0 ? mc : s));
    }
}

static inline double vexpm1(double y) {
    double k = floor(y * INV_LN2 + 0.5);
    double t = (y - k * LN2_HI) - k * LN2_LO;
    double p = t * (1.0 + t * (1.0 / 2.0 + t * (1.0 / 6.0 + t * (1.0 / 24.0 + t * (1.0 / 120.0
        + t * (1.0 / 720.0 + t * (1.0 / 5040.0 + t * (1.0 / 40320.0 + t * (1.0 / 362880.0
        + t * (1.0 / 3628800.0 + t * (1.0 / 39916800.0 + t * (1.0 / 479001600.0
        + t / 6227020800.0))))))))))));
    double f = 1.0, sq = 2.0;
    for (int i = 0; i < 6; i++) {
        double h = floor(0.5 * k);
        f *= k - 2.0 * h > 0.0 ? sq : 1.0;
        sq *= sq;
        k = h;
    }
    return (f - 1.0) + f * p;
}

static inline double vtanh(double x) {
    double a = MIN(2.0 * fabs(x), 40.0);
    double e = vexpm1(a);
    return copysign(e / (e + 2.0), x);
}

/* (44) and (45)-(46): every piece evaluated, then selected */
static inline double sat_h(double z, double L, double Mx) {
    (void)L;
    return Mx < -z ? -Mx : (Mx >= z ? z : Mx);
}

static inline double sat_s(double z, double L, double Mx) {
    double w = Mx - L;
    double p0 = -L + w * vtanh((z + L) / w), p2 = L + w * vtanh((z - L) / w);
    return L < -z ? p0 : (L >= z ? z : p2);
}

static inline double sigma(int kind, double z, double L, double Mx) {
    return kind == 0 ? sat_h(z, L, Mx) : sat_s(z, L, Mx);
}

static double sigma_integral(int kind, double y, double L, double Mx) {
    double a = fabs(y);
    if (kind == 0) return a <= Mx ? 0.5 * a * a : Mx * a - 0.5 * Mx * Mx;
    if (a <= L) return 0.5 * a * a;
    double w = Mx - L, r = (a - L) / w;
    double logcosh = r + log1p(exp(-2.0 * r)) - log(2.0);
    return 0.5 * L * L + L * (a - L) + w * w * logcosh;
}

static inline double uniform(uint64_t *st) {
    *st += 0x9E3779B97F4A7C15ULL;
    uint64_t z = *st;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z = z ^ (z >> 31);
    return ((double)(z >> 11) + 1.0) * 1.1102230246251565e-16;
}

static inline double randn(uint64_t *st) {
    double u1 = uniform(st), u2 = uniform(st);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

typedef struct {
    double L1, L2, rho1, rho2, rho3, rho4, fv1, fv2;
    double pt[M], nrm[M], stiff, damp, lam_max;
} Model;

/* x, J (row-major) at angles with sines sn, cosines cs */
static inline void kin(const Model *p, const double sn[N][V], const double cs[N][V],
                       double x[M][V], double J[M * N][V]) {
    LOOP {
        x[0][l] = p->L2 * cs[1][l] + p->L1 * sn[0][l];
        x[1][l] = p->L1 * cs[0][l] + p->L2 * sn[1][l];
        J[0][l] = p->L1 * cs[0][l];
        J[1][l] = -p->L2 * sn[1][l];
        J[2][l] = -p->L1 * sn[0][l];
        J[3][l] = p->L2 * cs[1][l];
    }
}

/* plane contact: f_e of (1) and the contact flag */
static inline void env_force(const Model *p, const double x[M][V], const double xd[M][V],
                             double fe[M][V], double con[V]) {
    const double n0 = p->nrm[0], n1 = p->nrm[1], p0 = p->pt[0], p1 = p->pt[1];
    const double k = p->stiff, c = p->damp, lmax = p->lam_max;
    LOOP {
        double pen = 0.0 - n0 * (x[0][l] - p0);
        pen -= n1 * (x[1][l] - p1);
        double vn = 0.0 - n0 * xd[0][l];
        vn -= n1 * xd[1][l];
        double lam = MIN(MAX(k * pen + c * vn, 0.0), lmax);
        int inside = pen > 0.0;
        double f0 = -lam * n0, f1 = -lam * n1; /* computed unconditionally: if-conversion */
        fe[0][l] = inside ? f0 : 0.0;
        fe[1][l] = inside ? f1 : 0.0;
        con[l] = inside ? 1.0 : 0.0;
    }
}

/* right-hand side of (1) plus the supplied power, at the stage state ys */
static inline void rhs(const Model *p, const double ys[LY][V], const double tau[N][V],
                       double k[LY][V]) {
    double sn[N][V], cs[N][V], x[M][V], J[M * N][V], xd[M][V], fe[M][V], con[V];
    for (int i = 0; i < N; i++) sincos_v(ys[i], sn[i], cs[i]);
    kin(p, sn, cs, x, J);
    LOOP {
        xd[0][l] = J[0][l] * ys[2][l] + J[1][l] * ys[3][l];
        xd[1][l] = J[2][l] * ys[2][l] + J[3][l] * ys[3][l];
    }
    env_force(p, x, xd, fe, con);
    LOOP {
        double s12 = cs[0][l] * sn[1][l] + cs[1][l] * sn[0][l];
        double c12 = cs[0][l] * cs[1][l] - sn[0][l] * sn[1][l];
        double h12 = -p->rho2 * s12 - p->rho3 * c12;
        double d = p->rho3 * s12 - p->rho2 * c12; /* dH12/dq1 = dH12/dq2 */
        double qd1 = ys[2][l], qd2 = ys[3][l];
        double r1 = tau[0][l] - (d * qd2 * qd2 + p->fv1 * qd1) - J[0][l] * fe[0][l] - J[2][l] * fe[1][l];
        double r2 = tau[1][l] - (d * qd1 * qd1 + p->fv2 * qd2) - J[1][l] * fe[0][l] - J[3][l] * fe[1][l];
        double det = p->rho1 * p->rho4 - h12 * h12;
        k[0][l] = qd1;
        k[1][l] = qd2;
        k[2][l] = (p->rho4 * r1 - h12 * r2) / det;
        k[3][l] = (p->rho1 * r2 - h12 * r1) / det;
        k[4][l] = qd1 * tau[0][l] + qd2 * tau[1][l];
    }
}

static void chunk(const Model *p, const double *G, const double *Q0, const uint64_t *seeds,
                  const double *E, const double *TQ, const double *S, double *OUT, double *FIN) {
    const double Ts = S[S_TS];
    const int nsub = (int)S[S_SUB], K = (int)S[S_K], ctrl = (int)S[S_CTRL];
    const int kp = (int)S[S_SATP], kf = (int)S[S_SATF], kd = (int)S[S_SATD], ke = (int)S[S_SATE];
    const double enc = S[S_ENC], pn = S[S_PNOISE], fn = S[S_FNOISE], eps = S[S_EPS];
    const int stopws = S[S_STOPWS] > 0.0;
    const double dt = Ts / nsub;
    double g[G_LEN][M][V], dec[M][V], kap[V], y[LY][V], ys[LY][V], kk[4][LY][V], tau[N][V];
    double thc[M][V], xpr[M][V], det0[V], vprev[V], onset[V], was[V], alive[V], st[V], done[V];
    double out[O_LEN][V], fin[LY][V], wv[N][V];
    uint64_t rng[V];
    memset(out, 0, sizeof out);
    memset(wv, 0, sizeof wv); /* J^-1 s of the monitor; kept when J is singular */
    memset(vprev, 0, sizeof vprev);
    memset(onset, 0, sizeof onset);
    memset(was, 0, sizeof was);
    memset(st, 0, sizeof st);
    memset(done, 0, sizeof done);
    LOOP {
        for (int r = 0; r < G_LEN; r++)
            for (int j = 0; j < M; j++) g[r][j][l] = G[(l * G_LEN + r) * M + j];
        kap[l] = MAX(g[G_KD][0][l], g[G_KD][1][l]);
        for (int j = 0; j < M; j++) {
            dec[j][l] = exp(-g[G_A][j][l] * Ts);
            thc[j][l] = 0.0;
        }
        for (int i = 0; i < N; i++) {
            y[i][l] = Q0[l * N + i];
            y[N + i][l] = 0.0;
        }
        y[2 * N][l] = 0.0;
        rng[l] = seeds[l];
        alive[l] = 1.0;
        out[O_TCON][l] = -1.0;
    }
    {
        double sn[N][V], cs[N][V], x[M][V], J[M * N][V];
        for (int i = 0; i < N; i++) sincos_v(y[i], sn[i], cs[i]);
        kin(p, sn, cs, x, J);
        LOOP det0[l] = fabs(J[0][l] * J[3][l] - J[2][l] * J[1][l]);
    }
    for (int k = 0; k < K; k++) {
        int any = 0;
        LOOP any += alive[l] > 0.0;
        if (!any) break;
        double qt[LY][V], sn[N][V], cs[N][V], xt[M][V], Jt[M * N][V], xdt[M][V], ft[M][V], ct[V];
        double nz[N + M][V], xm[M][V], Jm[M * N][V], fm[M][V], gx[M][V], ux[M][V], vel[M][V];
        double u[N][V], vv[V], sv[M][V], Ht[4][V];
        memcpy(qt, y, sizeof qt);
        for (int i = 0; i < N; i++) sincos_v(qt[i], sn[i], cs[i]);
        kin(p, sn, cs, xt, Jt);
        LOOP {
            double s12 = cs[0][l] * sn[1][l] + cs[1][l] * sn[0][l];
            double c12 = cs[0][l] * cs[1][l] - sn[0][l] * sn[1][l];
            Ht[0][l] = p->rho1;
            Ht[1][l] = Ht[2][l] = -p->rho2 * s12 - p->rho3 * c12;
            Ht[3][l] = p->rho4;
            xdt[0][l] = Jt[0][l] * qt[2][l] + Jt[1][l] * qt[3][l];
            xdt[1][l] = Jt[2][l] * qt[2][l] + Jt[3][l] * qt[3][l];
        }
        env_force(p, xt, xdt, ft, ct);
        memset(nz, 0, sizeof nz);
#ifndef NO_NOISE
        if (pn > 0.0 || fn > 0.0)
            LOOP {
                for (int i = 0; i < N; i++) nz[i][l] = pn > 0.0 ? pn * randn(&rng[l]) : 0.0;
                for (int j = 0; j < M; j++) nz[N + j][l] = fn > 0.0 ? fn * randn(&rng[l]) : 0.0;
            }
#endif
        for (int i = 0; i < N; i++) {
            double qmv[V];
            LOOP {
                double q = qt[i][l];
                double qm = enc <= 0.0 ? q : enc * floor(q / enc + 0.5);
                qmv[l] = pn > 0.0 ? qm + nz[i][l] : qm;
            }
            sincos_v(qmv, sn[i], cs[i]);
        }
        kin(p, sn, cs, xm, Jm);
        LOOP {
            for (int j = 0; j < M; j++) fm[j][l] = fn > 0.0 ? ft[j][l] + nz[N + j][l] : ft[j][l];
            double det = Jm[0][l] * Jm[3][l] - Jm[2][l] * Jm[1][l];
            gx[0][l] = gx[1][l] = 0.0; /* g = 0 for this robot: J^-T g = 0 */
            if (alive[l] > 0.0 && fabs(det) < S[S_SING] * det0[l]) {
                alive[l] = 0.0;
                st[l] = ST_SING;
                done[l] = k;
                for (int i = 0; i < LY; i++) fin[i][l] = qt[i][l];
            }
        }
        for (int j = 0; j < M; j++)
            LOOP {
                double xmj = xm[j][l], xb = xmj - E[E_XD * M + j], bj = g[G_B][j][l];
                if (k == 0) {
                    thc[j][l] -= bj * xb;
                    xpr[j][l] = xmj;
                }
                double vb = (xmj - xpr[j][l]) / Ts, th = thc[j][l];
                double est = th + bj * xb;
                double ve = ctrl == 0 ? est : vb;
                double f = fm[j][l], fb = f - E[E_FD * M + j];
                ux[j][l] = -sigma(kf, g[G_KF][j][l] * fb, g[G_LF][j][l], g[G_MF][j][l])
                           - sigma(kp, g[G_KP][j][l] * xb, g[G_LP][j][l], g[G_MP][j][l])
                           - sigma(kd, g[G_KD][j][l] * ve, g[G_LD][j][l], g[G_MD][j][l])
                           + gx[j][l] + sigma(ke, f, g[G_LE][j][l], g[G_ME][j][l]);
                thc[j][l] = dec[j][l] * th - (1.0 - dec[j][l]) * bj * xb;
                xpr[j][l] = xmj;
                vel[j][l] = ve;
            }
        for (int i = 0; i < N; i++) {
            double Ti = TQ[i];
            LOOP {
                double a = Jm[i][l] * ux[0][l] + Jm[N + i][l] * ux[1][l];
                u[i][l] = a;
                tau[i][l] = Ti * MIN(MAX(a / Ti, -1.0), 1.0);
            }
        }
        LOOP {
            double v = 0.0;
            for (int j = 0; j < M; j++) {
                double xb = xt[j][l] - E[E_XD * M + j], fb = ft[j][l] - E[E_FD * M + j];
                double kfj = g[G_KF][j][l], kpj = g[G_KP][j][l];
                double lf = g[G_LF][j][l], mf = g[G_MF][j][l], lp = g[G_LP][j][l], mp = g[G_MP][j][l];
#ifndef NO_MONITOR
                v += E[E_KINV * M + j] * sigma_integral(kf, kfj * fb, lf, mf) / kfj;
                v += sigma_integral(kp, kpj * xb, lp, mp) / kpj;
#endif
                v += 0.5 * kap[l] * vel[j][l] * vel[j][l] / g[G_B][j][l];
                sv[j][l] = sigma(kf, kfj * fb, lf, mf) + sigma(kp, kpj * xb, lp, mp);
            }
            double det = Jt[0][l] * Jt[3][l] - Jt[1][l] * Jt[2][l];
            if (det != 0.0) {
                wv[0][l] = (Jt[3][l] * sv[0][l] - Jt[1][l] * sv[1][l]) / det;
                wv[1][l] = (Jt[0][l] * sv[1][l] - Jt[2][l] * sv[0][l]) / det;
            }
            for (int i = 0; i < N; i++)
                for (int i2 = 0; i2 < N; i2++)
                    v += Ht[i * N + i2][l] * qt[N + i][l] * (0.5 * qt[N + i2][l] + eps * wv[i2][l]);
            vv[l] = v;
        }
        LOOP {
            if (alive[l] <= 0.0) continue;
            int contact = ct[l] > 0.0, on = onset[l] > 0.0;
            for (int i = 0; i < N; i++) {
                out[O_TAU][l] = MAX(out[O_TAU][l], fabs(tau[i][l]) / TQ[i]);
                out[O_U][l] = MAX(out[O_U][l], fabs(u[i][l]) / TQ[i]);
            }
            for (int j = 0; j < M; j++) {
                double xb = xt[j][l] - E[E_XD * M + j], fb = ft[j][l] - E[E_FD * M + j];
                out[O_POS][l] += xb * xb * Ts;
                if (contact || on) out[O_FON][l] += fb * fb * Ts;
                if (contact) out[O_FCON][l] += fb * fb * Ts;
            }
            if (contact) {
                out[O_CONDUR][l] += Ts;
                if (!on) {
                    on = 1;
                    onset[l] = 1.0;
                    out[O_TCON][l] = k * Ts;
                }
                if (was[l] > 0.0) {
                    out[O_VPAIRS][l] += 1.0;
                    if (vv[l] > vprev[l]) out[O_VINC][l] += 1.0;
                }
            }
            if (on) out[O_FONDUR][l] += Ts;
            was[l] = contact ? 1.0 : 0.0;
            vprev[l] = vv[l];
            out[O_EMAX][l] = MAX(out[O_EMAX][l], fabs(qt[2 * N][l]));
        }
        for (int s = 0; s < nsub; s++) {
            for (int stage = 0; stage < 4; stage++) {
                double c = stage == 3 ? dt : 0.5 * dt;
                for (int i = 0; i < LY; i++)
                    LOOP ys[i][l] = stage == 0 ? y[i][l] : y[i][l] + c * kk[stage - 1][i][l];
                rhs(p, (const double(*)[V])ys, (const double(*)[V])tau, kk[stage]);
            }
            for (int i = 0; i < LY; i++)
                LOOP y[i][l] += dt / 6.0 * (kk[0][i][l] + 2.0 * kk[1][i][l] + 2.0 * kk[2][i][l] + kk[3][i][l]);
        }
        LOOP {
            if (alive[l] <= 0.0) continue;
            done[l] = k + 1;
            int status = ST_OK;
            for (int i = 0; i < LY; i++)
                if (!isfinite(y[i][l])) status = ST_NAN;
            if (status == ST_OK)
                for (int i = 0; i < N; i++) {
                    if (fabs(y[N + i][l]) > S[S_VMAX]) status = ST_FAST;
                    if (stopws && (y[i][l] < TQ[N + i] || y[i][l] > TQ[2 * N + i])) status = ST_WS;
                }
            if (status != ST_OK) {
                alive[l] = 0.0;
                st[l] = status;
                for (int i = 0; i < LY; i++) fin[i][l] = y[i][l];
            } else {
                out[O_EMAX][l] = MAX(out[O_EMAX][l], fabs(y[2 * N][l]));
            }
        }
    }
    {
        double sn[N][V], cs[N][V], x[M][V], J[M * N][V], xd[M][V], fe[M][V], con[V];
        LOOP if (alive[l] > 0.0) for (int i = 0; i < LY; i++) fin[i][l] = y[i][l];
        for (int i = 0; i < N; i++) sincos_v(fin[i], sn[i], cs[i]);
        kin(p, sn, cs, x, J);
        LOOP {
            xd[0][l] = J[0][l] * fin[2][l] + J[1][l] * fin[3][l];
            xd[1][l] = J[2][l] * fin[2][l] + J[3][l] * fin[3][l];
        }
        env_force(p, x, xd, fe, con);
        LOOP {
            for (int o = 0; o < O_LEN; o++) OUT[l * O_LEN + o] = out[o][l];
            OUT[l * O_LEN + O_STATUS] = st[l];
            OUT[l * O_LEN + O_DONE] = done[l];
            OUT[l * O_LEN + O_EFIN] = fin[2 * N][l];
            for (int i = 0; i < 2 * N; i++) FIN[l * (2 * N + 2 * M) + i] = fin[i][l];
            for (int j = 0; j < M; j++) {
                FIN[l * (2 * N + 2 * M) + 2 * N + j] = x[j][l];
                FIN[l * (2 * N + 2 * M) + 2 * N + M + j] = fe[j][l];
            }
        }
    }
}

/* B runs (a multiple of V): G (B, 13, 2), Q0 (B, 2), seeds (B,), E (8, 2), TQ (3, 2), S (18,),
 * P: L1, L2, rho1..rho4, fv1, fv2 (SI); OUT (B, 14), FIN (B, 8). Returns 0, or -1 if B % V. */
int scara_run(int B, const double *G, const double *Q0, const uint64_t *seeds, const double *E,
              const double *TQ, const double *S, const double *P, double *OUT, double *FIN) {
    if (B % V) return -1;
    Model p = {P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[7]};
    p.lam_max = INFINITY;
    for (int j = 0; j < M; j++) {
        p.pt[j] = E[E_PT * M + j];
        p.nrm[j] = E[E_NRM * M + j];
        if (p.nrm[j] != 0.0) p.lam_max = MIN(p.lam_max, E[E_FB * M + j] / fabs(p.nrm[j]));
    }
    p.stiff = S[S_STIFF];
    p.damp = S[S_DAMP];
    for (int b = 0; b < B; b += V)
        chunk(&p, G + b * G_LEN * M, Q0 + b * N, seeds + b, E, TQ, S, OUT + b * O_LEN,
              FIN + b * (2 * N + 2 * M));
    return 0;
}

int scara_lanes(void) { return V; }
