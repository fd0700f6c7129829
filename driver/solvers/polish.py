"""Polishing roots on the problem itself: Gauss-Newton on the generators of X_[u] at m = N g~
(N an orthonormal basis of the null space of the data matrix), evaluated term by term at the
point (no expansion), and the residual of the null-space runtime (:func:`numeric.residuals`:
the largest generator at m / |m| over the sum of its |coefficients|).

A template of the reduced formulation solves a system whose conditioning depends on its pivot
block and its chart; its roots are polished and judged here, on the same equations and with
the same thresholds as every other solver of the package.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

Terms = dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]]


@dataclass(frozen=True, eq=False)
class PolishTables:
    """Generators of X_[u] in m as data for pointwise evaluation: per degree the factors (T, d),
    the owner's scatter (T, G) and per factor position q the scatter (T, G n) of d term / d m_(f_q)
    into (generator, coordinate), each with the coefficients; and each generator's sum of |coefficients|."""
    n: int
    ngen: int
    degrees: tuple[tuple[np.ndarray, sparse.csr_matrix, tuple[sparse.csr_matrix, ...]], ...]
    scales: np.ndarray


def tables(terms: Terms, n: int) -> PolishTables:
    ngen = 1 + max(int(o.max()) for _, (_, _, o) in terms.items())
    out = []
    scales = np.zeros(ngen)
    for deg, (factors, coef, owner) in terms.items():
        T = len(coef)
        own = sparse.csr_matrix((coef, (np.arange(T), owner)), shape=(T, ngen))
        scat = tuple(sparse.csr_matrix((coef, (np.arange(T), owner * n + factors[:, q])), shape=(T, ngen * n))
                     for q in range(deg))
        out.append((factors, own, scat))
        np.add.at(scales, owner, np.abs(coef))
    return PolishTables(n=n, ngen=ngen, degrees=tuple(out), scales=scales)


def values_and_gradients(tb: PolishTables, m: np.ndarray, gradients: bool = True
                         ) -> tuple[np.ndarray, np.ndarray | None]:
    """The generators at the points m (P, n): (P, G), and their gradients in m (P, G, n)."""
    n, ngen = tb.n, tb.ngen
    P = m.shape[0]
    vals = np.zeros((P, ngen), dtype=m.dtype)
    grad = np.zeros((P, ngen * n), dtype=m.dtype) if gradients else None
    for factors, own, scat in tb.degrees:
        F = m.T[factors]                                     # (T, d, P)
        d = F.shape[1]
        # prefix and suffix products: the term without its factor q is pre[q] * suf[q + 1]
        pre = [np.ones_like(F[:, 0])]
        for q in range(d):
            pre.append(pre[-1] * F[:, q])
        vals += (own.T @ pre[d]).T
        if gradients:
            suf = np.ones_like(F[:, 0])
            for q in range(d - 1, -1, -1):
                grad += (scat[q].T @ (pre[q] * suf)).T
                suf = suf * F[:, q]
    return vals, (grad.reshape(P, ngen, n) if gradients else None)


def residuals(tb: PolishTables, m: np.ndarray) -> np.ndarray:
    """Per point m (..., n): max over the generators of |g(m / |m|)| / sum |coefficients of g|;
    infinite where m is not finite."""
    shape = m.shape[:-1]
    flat = m.reshape(-1, m.shape[-1])
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        u = flat / np.linalg.norm(flat, axis=-1, keepdims=True)
        ok = np.all(np.isfinite(u), axis=-1)
        r = np.full(flat.shape[0], np.inf)
        if ok.any():
            v, _ = values_and_gradients(tb, u[ok], gradients=False)
            r[ok] = np.max(np.abs(v) / tb.scales, axis=-1)
    r = np.where(np.isfinite(r), r, np.inf)
    return r.reshape(shape)


def gauss_newton_step(J: np.ndarray, f: np.ndarray) -> np.ndarray:
    """The Gauss-Newton step of residuals f (..., G) with Jacobian J (..., G, s): the normal
    equations, regularized by 1e-14 of their trace; 0 where the step is not finite."""
    JH = np.conj(np.swapaxes(J, -1, -2))
    H = JH @ J
    H = H + 1e-14 * np.trace(H, axis1=-2, axis2=-1).real[..., None, None] * np.eye(H.shape[-1])
    with np.errstate(invalid="ignore", over="ignore"):
        delta = np.linalg.solve(H, -(JH @ f[..., None]))[..., 0]
    return np.where(np.isfinite(delta), delta, 0)


def polish(tb: PolishTables, N: np.ndarray, m: np.ndarray, mask: np.ndarray, steps: int = 3) -> np.ndarray:
    """Gauss-Newton steps at the points m (B, r, n) where ``mask`` (B, r): unknowns g~ with m = N g~
    (N (B, n, s+1) orthonormal), the generators and the chart <g~_0, g~> = 1 (g~_0 the start,
    scaled), in real arithmetic where the point is real."""
    out = m.copy()
    b, k = np.nonzero(mask & np.all(np.isfinite(m), axis=-1))
    if b.size == 0:
        return out
    Nb = N[b]                                                          # (P, n, s+1)
    g = np.einsum("pns,pn->ps", Nb, m[b, k])                           # N orthonormal: g~ = N^T m
    real = np.all(g.imag == 0, axis=-1) if np.iscomplexobj(g) else np.ones(len(b), dtype=bool)
    for part, dtype in ((real, float), (~real, complex)):
        if not part.any():
            continue
        gp = g[part].real if dtype is float else g[part].astype(complex)
        Np = Nb[part]
        g0 = np.conj(gp) / np.sum(np.abs(gp) ** 2, axis=-1, keepdims=True)
        for _ in range(steps):
            mp = np.einsum("pns,ps->pn", Np, gp)
            v, G = values_and_gradients(tb, mp)
            J = G @ Np                                                 # (P, G, s+1)
            f = np.concatenate([v, (np.sum(g0 * gp, axis=-1) - 1)[:, None]], axis=-1)
            gp = gp + gauss_newton_step(np.concatenate([J, g0[:, None, :]], axis=1), f)
        g[part] = gp
    out[b, k] = np.einsum("pns,ps->pn", Nb, g)
    return out
