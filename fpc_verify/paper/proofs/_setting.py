"""The abstract setting of the robot-independent proof steps: task dimension m, componentwise.

Two contexts expose the same names, so a step's formula is written once:

* :class:`Display` holds matrix symbols (``H_x``, ``xdot``, ``s_F(K_F*fbar)`` ...) and prints the
  claim generically, for any m;
* :class:`Model` (m = 2 or 3) holds explicit matrices of symbols, used for the exact checks:
  ``H_x`` symmetric, ``C_x = Hdot_x/2 + S_x`` with ``S_x`` skew (the complete solution of Property
  7's ``Hdot_x = C_x + C_x^T``), ``F_x`` symmetric, diagonal gains, and the saturations as function
  classes ``sigma_Fj`` with derivative classes ``dsigma_Fj`` and primitives ``Int_sigma_Fj(k, u) =
  int_0^u sigma_Fj(k r) dr``.

For witnesses only, the saturation classes evaluate as concrete generalized saturations in ball
arithmetic: sigma_F, sigma_P = sigma_s (45)-(46) with L = 9/10, M = 1; sigma_D = sigma_h (44),
M = 1. :meth:`Model.sample` draws points that satisfy the hypotheses of the proof (Properties 4-6,
the matrix-norm form of Property 5, slopes <= 1), so a violated inequality at a sampled point is a
counterexample to the implication, not to a careless sample.
"""

from __future__ import annotations

import random
from fractions import Fraction

import flint
import sympy as sp

from fpc_verify.kernel.enclosure1d import dsigma_h_arb, dsigma_s_arb, sigma_h_arb, sigma_s_arb
from fpc_verify.kernel.identities import arb_compile

HALF = sp.Rational(1, 2)
L_S, M_S = sp.Rational(9, 10), sp.Integer(1)  # the witness sigma_s: L = 9/10, M = 1
M_H = sp.Integer(1)  # the witness sigma_h: M = 1


# -- concrete saturations in ball arithmetic (witnesses only) -----------------------------------


def _clip(y: flint.arb, lo, hi):
    """y intersected with [lo, hi] as a ball, or None when empty (lo/hi None = unbounded)."""
    a = y.lower() if lo is None else y.lower().max(flint.arb(lo))
    b = y.upper() if hi is None else y.upper().min(flint.arb(hi))
    if a > b:
        return None
    return a.union(b)


def _pieces(y: flint.arb, pieces) -> flint.arb:
    out = None
    for lo, hi, f in pieces:
        z = _clip(y, lo, hi)
        if z is not None:
            v = f(z)
            out = v if out is None else out.union(v)
    return out


def prim_sigma_s_arb(y, L=Fraction(9, 10), M=Fraction(1)):
    """int_0^y sigma_s: y^2/2 inside, L^2/2 + L(|y|-L) + (M-L)^2 log cosh((|y|-L)/(M-L)) outside."""
    L, M = flint.fmpq(L.numerator, L.denominator), flint.fmpq(M.numerator, M.denominator)

    def out(z):
        a = abs(z) - L
        return L * L / 2 + L * a + (M - L) ** 2 * (a / (M - L)).cosh().log()

    return _pieces(y, [(None, -L, out), (-L, L, lambda z: z * z / 2), (L, None, out)])


def prim_sigma_h_arb(y, M=1):
    out = lambda z: M * abs(z) - flint.arb(M) ** 2 / 2  # noqa: E731
    return _pieces(y, [(None, -M, out), (-M, M, lambda z: z * z / 2), (M, None, out)])


_CONCRETE = {
    "sigma_s": (sigma_s_arb, dsigma_s_arb, prim_sigma_s_arb),
    "sigma_h": (sigma_h_arb, dsigma_h_arb, prim_sigma_h_arb),
}


def saturation_classes(name: str, kind: str):
    """sympy function classes (sigma, dsigma, Int_sigma) for one saturation component.

    ``diff(sigma(k*u), u) = k*dsigma(k*u)``; ``Int_sigma(k, u) = int_0^u sigma(k r) dr`` with
    ``d/du Int_sigma(k, u) = sigma(k*u)``. The gain k is never differentiated (it is constant).
    """
    s_f, ds_f, p_f = _CONCRETE[kind]
    d = type(
        f"d{name}",
        (sp.Function,),
        {
            "nargs": 1,
            "is_real": True,
            "arb_eval": staticmethod(ds_f),
            "_sympystr": lambda self, p: f"{name}'({p.doprint(self.args[0])})",
        },
    )
    s = type(
        name,
        (sp.Function,),
        {
            "nargs": 1,
            "is_real": True,
            "arb_eval": staticmethod(s_f),
            "fdiff": lambda self, argindex=1: d(self.args[0]),
        },
    )

    def pdiff(self, argindex=2):
        if argindex != 2:
            raise NotImplementedError("gains are constant")
        return s(self.args[0] * self.args[1])

    def pstr(self, p):
        k, u = (p.doprint(a) for a in self.args)
        return f"Int_0^{u} {name}({k}*r) dr"

    prim = type(
        f"Int_{name}",
        (sp.Function,),
        {
            "nargs": 2,
            "is_real": True,
            "fdiff": pdiff,
            "arb_eval": staticmethod(lambda k, u: p_f(k * u) / k),
            "_sympystr": pstr,
        },
    )
    return s, d, prim


# -- display helpers ------------------------------------------------------------------------------


class Norm(sp.Function):
    """||v|| for display."""

    is_real = True
    is_nonnegative = True

    def _sympystr(self, printer):
        return f"||{printer.doprint(self.args[0])}||"


class Form(sp.Function):
    """A 1 x 1 matrix expression used as a scalar, for display."""

    is_real = True

    def _sympystr(self, printer):
        return printer.doprint(self.args[0])


def pos(name: str) -> sp.Symbol:
    return sp.Symbol(name, positive=True)


class Common:
    """Scalars shared by both contexts (Properties 4-6, (8), (18)-(26), (28))."""

    explicit = False

    def det(self, M):
        """det M, left unevaluated for display."""
        return M.det() if self.explicit else sp.Determinant(sp.ImmutableMatrix(M))

    def __init__(self):
        for name in (
            "eps",
            "kappa",
            "alpha",
            "mu_m",
            "mu_M",
            "f_m",
            "f_M",
            "k_c",
            "beta_F",
            "beta_P",
            "beta_d",
            "B_FP",
        ):
            setattr(self, name, pos(name))
        self.beta_M = pos("beta_M")  # (26); the explicit Model uses its definition
        self.t = sp.Symbol("t", real=True)


class Display(Common):
    """Matrix symbols for printing claims (any m)."""

    def __init__(self):
        super().__init__()
        m = self.m = sp.Symbol("m", integer=True, positive=True)
        V = lambda n: sp.MatrixSymbol(n, m, 1)  # noqa: E731
        S = lambda n: sp.MatrixSymbol(n, m, m)  # noqa: E731
        for attr, name in (
            ("xb", "xbar"),
            ("xd", "xdot"),
            ("xdd", "xddot"),
            ("th", "theta"),
            ("thc", "theta_c"),
            ("fb", "fbar"),
            ("x", "x"),
            ("x_d", "x_d"),
            ("x_e", "x_e"),
            ("f_d", "f_d"),
            ("f_e", "f_e"),
            ("g_x", "g_x"),
            ("u_x", "u_x"),
            ("f_x", "f_x"),
            ("sF", "s_F(K_F*fbar)"),
            ("sP", "s_P(K_P*xbar)"),
            ("sD", "s_D(K_D*theta)"),
            ("sPf", "s_P(K_P*fbar)"),
            ("se", "s_e(K_e*(x - x_e))"),
            ("u_FPD", "u_FPD"),
        ):
            setattr(self, attr, V(name))
        for attr, name in (
            ("KF", "K_F"),
            ("KP", "K_P"),
            ("KD", "K_D"),
            ("A", "A"),
            ("B", "B"),
            ("Ke", "K_e"),
            ("dsF", "s_F'(K_F*fbar)"),
            ("dsP", "s_P'(K_P*xbar)"),
            ("dse", "s_e'(K_e*(x - x_e))"),
            ("Hx", "H_x"),
            ("Hxd", "Hdot_x"),
            ("Cx", "C_x"),
            ("Fx", "F_x"),
        ):
            setattr(self, attr, S(name))
        self.Binv, self.Keinv = self.B.I, self.Ke.I
        self.I = sp.Identity(m)
        self.fbd, self.thd, self.xbd = V("fbar_dot"), V("theta_dot"), V("xbar_dot")
        self.c0, self.xbs = V("c_0"), V("xbar*")
        self.s = V("s_F + s_P")
        self.P, self.Pstar, self.Vc = sp.Symbol("P(xbar)"), sp.Symbol("P(xbar*)"), sp.Symbol("V_c")
        self.IF = sp.Symbol("Int_0^fbar s_F(K_F r)^T K_e^-1 dr")
        self.IP = sp.Symbol("Int_0^xbar s_P(K_P r)^T dr")

    def sc(self, M):
        return Form(M)

    def norm(self, v):
        return Norm(v)

    def ddt(self, name: str, expr=None):
        return sp.Symbol(f"d{name}/dt")


class Model(Common):
    """Explicit componentwise matrices for task dimension ``m`` (2 or 3)."""

    explicit = True

    def __init__(self, m: int):
        super().__init__()
        self.beta_M = self.k_c * self.B_FP + self.mu_M * (self.beta_F + self.beta_P)  # (26)
        self.m = m
        r = range(1, m + 1)
        vec = lambda n: sp.Matrix([sp.Symbol(f"{n}{j}", real=True) for j in r])  # noqa: E731
        posvec = lambda n: [pos(f"{n}{j}") for j in r]  # noqa: E731
        for attr in ("xb", "xd", "xdd", "th", "thc", "fb", "x", "x_d", "x_e", "f_d", "f_e", "g_x"):
            setattr(self, attr, vec(attr + "_"))
        self.kF, self.kP, self.kD = posvec("k_F"), posvec("k_P"), posvec("k_D")
        self.a, self.b, self.ke = posvec("a"), posvec("b"), posvec("k_e")
        self.KF, self.KP, self.KD = sp.diag(*self.kF), sp.diag(*self.kP), sp.diag(*self.kD)
        self.A, self.B, self.Ke = sp.diag(*self.a), sp.diag(*self.b), sp.diag(*self.ke)
        self.Binv, self.Keinv = (
            sp.diag(*[1 / v for v in self.b]),
            sp.diag(*[1 / v for v in self.ke]),
        )
        self.I = sp.eye(m)
        sat = {
            t: [saturation_classes(f"sigma_{t}{j}", kind) for j in r]
            for t, kind in (("F", "sigma_s"), ("P", "sigma_s"), ("D", "sigma_h"), ("e", "sigma_s"))
        }
        self.sat = sat
        self.sF = sp.Matrix([sat["F"][j][0](self.kF[j] * self.fb[j]) for j in range(m)])
        self.sPf = sp.Matrix(
            [sat["P"][j][0](self.kP[j] * self.fb[j]) for j in range(m)]
        )  # (33) typo
        self.sP = sp.Matrix([sat["P"][j][0](self.kP[j] * self.xb[j]) for j in range(m)])
        self.sD = sp.Matrix([sat["D"][j][0](self.kD[j] * self.th[j]) for j in range(m)])
        ex = self.Ke * (self.x - self.x_e)
        self.se = sp.Matrix([sat["e"][j][0](ex[j]) for j in range(m)])
        self.dse = sp.diag(*[sat["e"][j][1](ex[j]) for j in range(m)])
        self.dsF = sp.diag(*[sat["F"][j][1](self.kF[j] * self.fb[j]) for j in range(m)])
        self.dsP = sp.diag(*[sat["P"][j][1](self.kP[j] * self.xb[j]) for j in range(m)])
        self.IF = sum(sat["F"][j][2](self.kF[j], self.fb[j]) / self.ke[j] for j in range(m))
        self.IP = sum(sat["P"][j][2](self.kP[j], self.xb[j]) for j in range(m))
        self.Hx = self._sym("h")
        self.Hxd = self._sym("hd")
        self.Sx = self._skew("sx")
        self.Cx = self.Hxd / 2 + self.Sx  # every C_x with Hdot_x = C_x + C_x^T (Property 7)
        self.Fx = self._sym("fx")
        self.u_x = -self.sF - self.sP - self.sD + self.g_x + self.f_e  # (7)
        self.fbd, self.thd, self.xbd = (
            self.Ke * self.xd,
            -self.A * self.th + self.B * self.xd,
            self.xd,
        )
        self.s = self.sF + self.sP
        # the physical manifold of (4): fbar = K_e xbar + c_0, c_0 = K_e (x_d - x_e) - f_d
        self.c0, self.xbs = vec("c0_"), vec("xbs_")
        self.P = self.on_manifold(self.IF) + self.IP
        self.Pstar = self.P.xreplace(dict(zip(self.xb, self.xbs, strict=True)))

    def on_manifold(self, e):
        """Replace the free fbar by K_e xbar + c_0 (what (4) makes of it)."""
        sub = {self.fb[j]: self.ke[j] * self.xb[j] + self.c0[j] for j in range(self.m)}
        return (
            e.xreplace(sub)
            if not isinstance(e, sp.MatrixBase)
            else e.applyfunc(lambda v: v.xreplace(sub))
        )

    def _sym(self, n):
        m = self.m
        return sp.Matrix(
            m, m, lambda i, j: sp.Symbol(f"{n}{min(i, j) + 1}{max(i, j) + 1}", real=True)
        )

    def _skew(self, n):
        m = self.m
        return sp.Matrix(
            m,
            m,
            lambda i, j: (
                0
                if i == j
                else (1 if i < j else -1)
                * sp.Symbol(f"{n}{min(i, j) + 1}{max(i, j) + 1}", real=True)
            ),
        )

    # -- helpers used by the step formulas -----------------------------------------------------
    def sc(self, M):
        return M[0, 0]

    def norm(self, v):
        return sp.sqrt(sum(e**2 for e in v))

    def inv(self, M):
        return M.adjugate() / M.det()

    def states(self):
        """Closed-loop rates (11)-(13) of the paper's state, acceleration left as xddot."""
        rates = {}
        kx = self.Ke * self.xd
        thd = -self.A * self.th + self.B * self.xd
        for j in range(self.m):
            rates[self.xb[j]] = self.xd[j]  # (12)
            rates[self.fb[j]] = kx[j]  # (11)
            rates[self.th[j]] = thd[j]  # (13)
            rates[self.xd[j]] = self.xdd[j]
        for i in range(self.m):
            for j in range(i, self.m):
                rates[self.Hx[i, j]] = self.Hxd[i, j]
        return rates

    def ddt(self, name: str, expr, rates=None):
        """Total time derivative along ``rates`` (default: :meth:`states`)."""
        rates = self.states() if rates is None else rates
        if isinstance(expr, sp.MatrixBase):
            return expr.applyfunc(lambda e: self.ddt(name, e, rates))
        return sum((sp.diff(expr, s) * v for s, v in rates.items()), sp.Integer(0))

    def xdd_closed_loop(self):
        """xddot solved from (14): H_x xddot = -s_F - s_P - s_D - C_x xdot - F_x xdot."""
        rhs = -self.sF - self.sP - self.sD - self.Cx * self.xd - self.Fx * self.xd
        return self.inv(self.Hx) * rhs

    # -- witness points satisfying the hypotheses ------------------------------------------------
    def sample(self, rng: random.Random, eps_below_epsM: bool = False) -> dict:
        """A point satisfying Properties 4-6, Property 5' (||C_x(v)|| <= k_c ||v||) and (8).

        Plain fractions (fast); B_FP = 2 sqrt(m) stays an exact sympy number.
        """
        m, F = self.m, Fraction
        q = lambda lo, hi: F(rng.randint(lo * 8, hi * 8), 8)  # noqa: E731
        v: dict = {}
        for s in (*self.kF, *self.kP, *self.kD, *self.a, *self.b, *self.ke):
            v[s] = q(1, 4) or F(1, 8)
        for vecname in (
            "xb",
            "xd",
            "th",
            "thc",
            "fb",
            "x",
            "x_d",
            "x_e",
            "f_d",
            "f_e",
            "g_x",
            "xdd",
        ):
            scale = rng.choice((1, 1, 3))
            for s in getattr(self, vecname):
                v[s] = q(-scale, scale)

        def mat(fill):
            return [[fill(i, j) for j in range(m)] for i in range(m)]

        def psd(sym, lo):
            Q = mat(lambda i, j: q(-1, 1))
            P = [
                [lo * (i == j) + sum(Q[i][k] * Q[j][k] for k in range(m)) for j in range(m)]
                for i in range(m)
            ]
            for i in range(m):
                for j in range(i, m):
                    v[sym[i, j]] = P[i][j]
            return lo, lo + sum(Q[i][k] ** 2 for i in range(m) for k in range(m))

        v[self.mu_m], v[self.mu_M] = psd(self.Hx, q(1, 3) or F(1, 8))
        v[self.f_m], v[self.f_M] = psd(self.Fx, q(1, 3) or F(1, 8))
        # C_x(v) = sum_k v_k (D_k/2 + S_k): Hdot_x and S_x linear in xdot, as Property 5 requires
        Hd, Sx, frob = mat(lambda i, j: F(0)), mat(lambda i, j: F(0)), F(0)
        for k in range(m):
            D0 = mat(lambda i, j: q(-1, 1))
            S0 = mat(lambda i, j: q(-1, 1))
            D = mat(lambda i, j, D0=D0: D0[i][j] + D0[j][i])
            Sk = mat(lambda i, j, S0=S0: S0[i][j] - S0[j][i])
            xk = v[self.xd[k]]
            for i in range(m):
                for j in range(m):
                    Hd[i][j] += xk * D[i][j]
                    Sx[i][j] += xk * Sk[i][j]
                    frob += (D[i][j] / 2 + Sk[i][j]) ** 2
        for i in range(m):
            for j in range(i, m):
                v[self.Hxd[i, j]] = Hd[i][j]
                if i < j:
                    v[self.Sx[i, j]] = Sx[i][j]
        v[self.k_c] = (frob + 1) / 2  # >= sqrt(sum ||D_k/2 + S_k||_F^2) >= sup ||C_x(v)|| / ||v||
        v[self.beta_F] = max(
            v[a] * v[b] for a, b in zip(self.kF, self.ke, strict=True)
        )  # (23), slope 1
        v[self.beta_P] = max(v[a] for a in self.kP)  # (24)
        v[self.kappa] = max(v[a] for a in self.kD)  # (8) for sigma_h with slope 1
        v[self.B_FP] = 2 * sp.sqrt(m)  # sqrt(sum M_F^2) + sqrt(sum M_P^2), M = 1
        v[self.alpha] = q(1, 7) / 8 + F(1, 64)
        v[self.eps] = F(rng.randint(1, 63), 64)
        if eps_below_epsM:  # make (25) hold: beta_d > kappa / f_m
            for a_, b_ in zip(self.a, self.b, strict=True):
                v[a_] = v[b_] * (2 + int(4 * v[self.kappa] / v[self.f_m]))
        v[self.beta_d] = min(v[a] / v[b] for a, b in zip(self.a, self.b, strict=True))  # (25)
        if eps_below_epsM:
            v[self.eps] = F(eps_lower_bound(self, v)) * F(rng.randint(1, 15), 16)
        return v


def eps_M_expr(c: Common):
    """eps_M of (18) with eps_1 of (19) times sqrt(alpha) (the (67) form used after (32))."""
    e1 = sp.sqrt(c.alpha * c.mu_m / (c.mu_M**2 * (c.beta_F + c.beta_P)))
    e2 = c.beta_d / c.kappa
    e3 = (c.beta_d * c.f_m - c.kappa) / (c.beta_d * c.beta_M)
    e4 = c.f_m / (c.beta_M + c.f_M**2)
    return e1, e2, e3, e4


_EPS_FUNCS: dict = {}


def eps_lower_bound(c: Model, values: dict) -> sp.Rational:
    """A rational strictly below eps_M at ``values`` (ball arithmetic lower bound)."""
    from fpc_verify.kernel.identities import to_arb

    if c.m not in _EPS_FUNCS:
        exprs = eps_M_expr(c)
        syms = sorted(set().union(*(e.free_symbols for e in exprs)), key=sp.default_sort_key)
        _EPS_FUNCS[c.m] = (syms, [arb_compile(e, syms) for e in exprs])
    syms, fs = _EPS_FUNCS[c.m]
    balls = [to_arb(values[s]) for s in syms]
    lows = []
    for f in fs:
        lo = f(*balls).lower()
        lows.append(Fraction(lo.mid().str(30, radius=False)) * Fraction(99, 100))
    return max(min(lows), Fraction(1, 10**9))
