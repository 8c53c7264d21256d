"""Sampled estimates of the workspace constants: dense sampling, then local refinement.

An estimate is never a bound: it is the worst value found, used to propose the bound that
:mod:`.interval` then proves, and reported next to it. Points are a scrambled Sobol set over the
box plus its corners (extremes of these smooth functions often sit on the boundary); the best
few are refined with L-BFGS-B inside the box. Velocity constants sample (q, v) jointly, v on the
unit sphere.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fpc_verify.model.symbolic import NumericModel

VELOCITY = ("k_c", "k_c34")


@dataclass(frozen=True)
class Estimate:
    """The worst sampled value of one constant and where it was found."""

    name: str
    value: float
    q: tuple[float, ...]
    v: tuple[float, ...] | None  # unit task velocity, for k_c and k_c34
    count: int  # points evaluated (samples + refinement)


def values(nm: NumericModel, name: str, Z: np.ndarray) -> np.ndarray:
    """See :func:`_values`; floating-point warnings near singular points are expected."""
    with np.errstate(all="ignore"):
        return _values(nm, name, Z)


def _values(nm: NumericModel, name: str, Z: np.ndarray) -> np.ndarray:
    """The function whose extreme over the box is ``name``, at points Z (batch, dims).

    Z holds q (n columns) and, for k_c / k_c34, a task velocity v (n more, any length; it is
    normalised here).
    """
    n = nm.robot.n
    Q = Z[:, :n]
    if name == "detJ_min":
        return np.abs(nm.detJ(Q))
    if name in ("mu_m", "mu_M"):
        ev = np.linalg.eigvalsh(nm.H_x(Q))
        return ev[:, 0] if name == "mu_m" else ev[:, -1]
    if name in ("f_m", "f_M"):
        ev = np.linalg.eigvalsh(nm.F_x(Q))
        return ev[:, 0] if name == "f_m" else ev[:, -1]
    if name.startswith("B_g"):
        return np.abs(nm.g(Q)[:, int(name[3:]) - 1])
    if name.startswith("B_J"):
        return np.linalg.norm(nm.J(Q)[:, :, int(name[3:]) - 1], axis=1)
    if name == "k_F":
        return np.sqrt(np.maximum(np.linalg.eigvalsh(frobenius_gram(nm, Q))[:, -1], 0.0))
    if name in VELOCITY:
        V = Z[:, n:]
        nv = np.linalg.norm(V, axis=1)
        V = V / np.where(nv > 0, nv, 1.0)[:, None]
        qd = np.linalg.solve(nm.J(Q), V[..., None])[..., 0]
        Cx = nm.C_x(Q, qd)
        if name == "k_c":
            out = np.linalg.norm(np.einsum("nij,nj->ni", Cx, V), axis=1)
        else:
            out = np.linalg.norm(Cx, ord=2, axis=(1, 2))
        return np.where(nv > 1e-12, out, 0.0)
    raise KeyError(name)


def frobenius_gram(nm: NumericModel, Q: np.ndarray) -> np.ndarray:
    """G_kl(q) = <T_k, T_l>_F with T_k = C_x(q, e_k): ||C_x(q, v)||_F^2 = v^T G v."""
    n = nm.robot.n
    J = nm.J(Q)
    T = []
    for k in range(n):
        e = np.zeros(Q.shape)
        e[:, k] = 1.0
        qd = np.linalg.solve(J, e[..., None])[..., 0]
        T.append(nm.C_x(Q, qd))
    T = np.array(T)
    return np.einsum("knij,lnij->nkl", T, T)


def points(box, samples: int, velocity: bool, seed: int = 0) -> np.ndarray:
    """Sobol points over the box (plus its corners), with unit velocities appended if asked."""
    lo = np.array([b[0] for b in box], float)
    hi = np.array([b[1] for b in box], float)
    n = len(box)
    dims = 2 * n if velocity else n
    from scipy.stats import qmc  # imported here: a cached run never samples

    sob = qmc.Sobol(dims, scramble=True, seed=seed)
    U = sob.random_base2(max(1, int(np.ceil(np.log2(max(2, int(samples)))))))
    Q = lo + U[:, :n] * (hi - lo)
    corners = np.array(np.meshgrid(*[[a, b] for a, b in box], indexing="ij")).reshape(n, -1).T
    if not velocity:
        return np.vstack([corners, Q])
    # Velocities: Gaussian from the remaining uniform coordinates (Box-Muller-free: inverse cdf).
    from scipy.special import ndtri

    V = ndtri(np.clip(U[:, n:], 1e-12, 1 - 1e-12))
    rng = np.random.default_rng(seed)
    Vc = rng.normal(size=(len(corners) * 16, n))
    Cq = np.repeat(corners, 16, axis=0)
    return np.vstack([np.hstack([Cq, Vc]), np.hstack([Q, V])])


def estimate(
    nm: NumericModel,
    name: str,
    box,
    samples: int = 20000,
    seed: int = 0,
    refine: int = 6,
    extra: np.ndarray | None = None,
) -> Estimate:
    """Worst value of ``name`` over ``box``: sampling, then L-BFGS-B from the best ``refine``.

    ``extra`` adds points to start from (e.g. a counterexample found by the prover).
    """
    velocity = name in VELOCITY
    lower = name in ("detJ_min", "mu_m", "f_m")
    sgn = 1.0 if lower else -1.0  # minimise sgn * value
    Z = points(box, samples, velocity, seed)
    if extra is not None:
        Z = np.vstack([Z, np.atleast_2d(extra)])
    vals = sgn * values(nm, name, Z)
    vals = np.where(np.isfinite(vals), vals, np.inf)
    count = len(Z)
    order = np.argsort(vals)
    n = nm.robot.n
    bounds = [tuple(b) for b in box] + ([(-2.0, 2.0)] * n if velocity else [])
    best_z, best_v = Z[order[0]].copy(), vals[order[0]]
    starts = [Z[i] for i in order[:refine]]
    if extra is not None:
        starts += list(np.atleast_2d(extra))

    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    d = len(bounds)
    steps = 1e-7 * np.maximum(1.0, hi - lo)

    def f(x):
        return float(sgn * values(nm, name, x[None, :])[0])

    def f_grad(x):
        # Central differences, all 2d + 1 points in one vectorised call.
        E = np.eye(d) * steps
        P = np.vstack([x, np.clip(x + E, lo, hi), np.clip(x - E, lo, hi)])
        y = sgn * values(nm, name, P)
        span = np.clip(x + steps, lo, hi) - np.clip(x - steps, lo, hi)
        with np.errstate(all="ignore"):
            g = (y[1 : d + 1] - y[d + 1 :]) / np.where(span > 0, span, 1.0)
        return float(y[0]), np.where(np.isfinite(g), g, 0.0)

    from scipy.optimize import minimize  # imported here: a cached run never samples

    nonlocal_count = [0]
    for z0 in starts:
        z0 = _normalise(z0, n, velocity)
        try:
            res = minimize(
                f_grad,
                z0,
                method="L-BFGS-B",
                jac=True,
                bounds=bounds,
                options={"maxiter": 100, "ftol": 1e-15, "gtol": 1e-12},
            )
        except (ValueError, np.linalg.LinAlgError):
            continue
        nonlocal_count[0] += int(res.nfev) * (2 * d + 1)
        x = np.clip(res.x, lo, hi)
        fx = f(x)
        if np.isfinite(fx) and fx < best_v:
            best_z, best_v = x, fx
    count += nonlocal_count[0]
    best_z = _normalise(best_z, n, velocity)
    q = tuple(float(x) for x in best_z[:n])
    v = tuple(float(x) for x in best_z[n:]) if velocity else None
    return Estimate(name, float(sgn * best_v), q, v, count)


def _normalise(z, n, velocity):
    z = np.array(z, float)
    if velocity:
        nv = np.linalg.norm(z[n:])
        if nv > 0:
            z[n:] = z[n:] / nv
    return z
