"""The numpy runtime of any exported template (:mod:`driver.solvers.template`), batched.

For a batch of instances in one affine chart: the data matrix and its null space (SVD), the
generators' coefficients in g~ = (g_1..g_s, 1) expanded exactly (products of linear forms, one
sparse multiplication per factor), the template filled from them, its square block E | R solved
for the normal forms of R (batched LU), the action matrix of g_a on B, its eigenvectors, and
Gauss-Newton steps on the generators at the near-real roots with the exact Jacobian.  The f+E+λ
module ``driver.felnumpy`` is the same for one template, tuned; this one is general.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import scipy.sparse as sp

from .template import ProblemTemplate, monomials

#: elements of the largest intermediate array of one chunk (the chunk of instances shrinks for
#: large templates so that it stays within a few tens of MB)
CHUNK_ELEMENTS = 4_000_000
#: at most this many instances per chunk
CHUNK = 32


def data_matrix(tpl: ProblemTemplate, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """(B, k, n): one row c per correspondence, c·m = 0; x1 the left image points (u2, v2), x2 the
    right ones (u1, v1)."""
    z = np.stack([x2[..., 0], x2[..., 1], x1[..., 0], x1[..., 1]], axis=-1)          # (B, k, 4)
    mons = np.prod(z[..., None, :] ** tpl.data_monomials, axis=-1)                     # (B, k, M)
    return mons @ tpl.data_coef


def null_space(C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(B, n, n - k): an orthonormal basis n_1..n_(s+1) of the null space of each C (B, k, n), and
    the singular values of C (B, k)."""
    _, sv, vt = np.linalg.svd(C)
    return np.swapaxes(vt[:, C.shape[1]:, :], 1, 2), sv


@lru_cache(maxsize=64)
def times_linear(nvars: int, k: int) -> sp.csr_matrix:
    """The 0/1 matrix that maps (monomial i of degree k) x (variable j), flat i * nvars + j, to the
    monomial of degree k + 1 that is their product (orders of :func:`monomials`)."""
    lo, hi = monomials(nvars, k), monomials(nvars, k + 1)
    index = {m: t for t, m in enumerate(hi)}
    rows = np.arange(len(lo) * nvars)
    cols = [index[tuple(a + (q == j) for q, a in enumerate(m))] for m in lo for j in range(nvars)]
    return sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(lo) * nvars, len(hi)))


def generator_coefficients(tpl: ProblemTemplate, N: np.ndarray) -> np.ndarray:
    """The generators' coefficients in g~ for m = N g~ (B, n, s+1), flat as the template's fill
    indexes them: each term c m_a m_b ... is the product of the linear forms N_a, N_b, ...,
    expanded one factor at a time (exact, no interpolation)."""
    nb, _, v = N.shape
    out = []
    for deg, (factors, coef, owner) in tpl.terms.items():
        starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
        poly = np.ones((nb, len(coef), 1))
        for q in range(deg):
            L = N[:, factors[:, q], :]                                       # (B, T, v)
            prod = (poly[..., :, None] * L[..., None, :]).reshape(nb * len(coef), -1)
            poly = np.asarray(prod @ times_linear(v, q)).reshape(nb, len(coef), -1)
        per_gen = np.add.reduceat(poly * coef[None, :, None], starts, axis=1)   # (B, G_d, M_d)
        out.append(per_gen.reshape(nb, -1))
    return np.concatenate(out, axis=-1)


def generator_values(tpl: ProblemTemplate, m: np.ndarray) -> np.ndarray:
    """All generators at m (..., n): (..., G)."""
    out = []
    for _, (factors, coef, owner) in tpl.terms.items():
        starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
        t = np.prod(m[..., factors], axis=-1) * coef                        # (..., T)
        out.append(np.add.reduceat(t, starts, axis=-1))
    return np.concatenate(out, axis=-1)


@lru_cache(maxsize=32)
def _gradient_map(tpl: ProblemTemplate) -> tuple[sp.csr_matrix, ...]:
    """Per degree: the 0/1 matrix from (term, factor position) to (generator, coordinate)."""
    maps, base = [], 0
    for deg, (factors, _, owner) in tpl.terms.items():
        ng = int(owner.max()) + 1 - base
        rows = np.arange(factors.size)
        cols = ((owner - base)[:, None] * tpl.n + factors).ravel()
        maps.append(sp.csr_matrix((np.ones(factors.size), (rows, cols)), shape=(factors.size, ng * tpl.n)))
        base += ng
    return tuple(maps)


def generator_jacobian(tpl: ProblemTemplate, m: np.ndarray) -> np.ndarray:
    """d generator / d m at m (..., n): (..., G, n), from the terms (product rule)."""
    lead = m.shape[:-1]
    out = []
    for (deg, (factors, coef, owner)), S in zip(tpl.terms.items(), _gradient_map(tpl)):
        vals = m[..., factors]                                              # (..., T, d)
        part = np.empty_like(vals)
        for q in range(deg):   # the product of the other factors
            part[..., q] = np.prod(np.delete(vals, q, axis=-1), axis=-1) if deg > 1 else 1.0
        part *= coef[:, None]
        flat = part.reshape(-1, factors.size)
        jac = np.asarray(flat @ S).reshape(lead + (-1, tpl.n))
        out.append(jac)
    return np.concatenate(out, axis=-2)


def residuals(tpl: ProblemTemplate, m: np.ndarray) -> np.ndarray:
    """Per point: the largest |generator| at m / |m|, each generator divided by the sum of its
    coefficients' absolute values (its largest value on the unit ball); infinite where m is not
    finite."""
    scale = np.concatenate([np.add.reduceat(np.abs(c), np.flatnonzero(np.r_[True, o[1:] != o[:-1]]))
                            for _, (_, c, o) in tpl.terms.items()])
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        mn = m / np.linalg.norm(m, axis=-1, keepdims=True)
        r = np.max(np.abs(generator_values(tpl, mn)) / scale, axis=-1)
    return np.where(np.isfinite(r), r, np.inf)


def normal_forms(tpl: ProblemTemplate, A: np.ndarray) -> np.ndarray:
    """The normal forms of R in B (B, |R|, |B|) from the filled templates A (B, rows, E | R | B).

    A square block over E | R: A_ER (E, R)^T + A_B B = 0, so the normal forms are the last |R|
    rows of -A_ER^-1 A_B, i.e. -W^T A_B with A_ER^T W = (0; I_R) (one LU).  More rows than
    |E| + |R| (a redundant template): the rows Y orthogonal to the columns of A_E leave
    Y A_R R + Y A_B B = 0, solved for R by least squares, read off the triangular factor of A's QR."""
    nb = A.shape[0]
    ne, nr = tpl.n_e, tpl.n_r
    if A.shape[1] == ne + nr:
        unit = np.zeros((ne + nr, nr))
        unit[ne:] = np.eye(nr)
        W = np.linalg.solve(np.swapaxes(A[:, :, :ne + nr], 1, 2), np.broadcast_to(unit, (nb,) + unit.shape))
        return -(np.swapaxes(W, 1, 2) @ A[:, :, ne + nr:])
    # the triangular factor of A = Q [R11 R12 R13; 0 R22 R23; 0 0 R33] (columns E | R | B): the
    # least-squares solution of Y A_R R = -Y A_B B, Y the rows orthogonal to A_E, is -R22^-1 R23
    Rf = np.linalg.qr(A, mode="r")
    return -np.linalg.solve(Rf[:, ne:ne + nr, ne:ne + nr], Rf[:, ne:ne + nr, ne + nr:])


def eigen_stage(tpl: ProblemTemplate, N: np.ndarray) -> np.ndarray:
    """The roots gamma (B, |B|, s) of the instances with null-space bases N (B, n, s+1).  Raises
    LinAlgError when the block E | R of some instance's template is singular."""
    nb = N.shape[0]
    coef = generator_coefficients(tpl, N)
    nrow, ncol = tpl.shape
    A = np.zeros((nb, nrow * ncol))
    A[:, tpl.fill_index[:, 0] * ncol + tpl.fill_index[:, 1]] = coef[:, tpl.fill_index[:, 2]]
    A = A.reshape(nb, nrow, ncol)
    NF = normal_forms(tpl, A)
    size = len(tpl.basis)
    M = np.zeros((nb, size, size))
    for j, t in enumerate(tpl.action_rows):
        if t >= 0:
            M[:, j, t] = 1.0
        else:
            M[:, j, :] = NF[:, -1 - t, :]
    _, V = np.linalg.eig(M)                  # g_a B(p) = M B(p): B at a root is an eigenvector
    V = np.swapaxes(V, 1, 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        return V[:, :, tpl.gamma_index[1:]] / V[:, :, tpl.gamma_index[0]][..., None]


def refine(tpl: ProblemTemplate, N: np.ndarray, gamma: np.ndarray, steps: int = 2) -> np.ndarray:
    """Gauss-Newton steps on all generators in g_1..g_s at the roots gamma (B, r, s), in real
    arithmetic when every root of the batch is real (eig returns real roots exactly real)."""
    dtype = float if np.all(gamma.imag == 0) else complex
    gamma = gamma.real if dtype is float else gamma
    s = tpl.s
    Nc = N.astype(dtype)
    for _ in range(steps):
        gt = np.concatenate([gamma, np.ones(gamma.shape[:-1] + (1,), dtype=dtype)], axis=-1)
        m = np.swapaxes(Nc @ np.swapaxes(gt, 1, 2), 1, 2)                   # (B, r, n)
        f = generator_values(tpl, m)                                       # (B, r, G)
        J = generator_jacobian(tpl, m) @ Nc[:, None, :, :s]                 # (B, r, G, s)
        JH = np.conj(np.swapaxes(J, -1, -2))
        H = JH @ J
        H = H + 1e-14 * np.trace(H, axis1=-2, axis2=-1).real[..., None, None] * np.eye(s)
        with np.errstate(invalid="ignore", over="ignore"):
            delta = np.linalg.solve(H, -(JH @ f[..., None]))[..., 0]
        gamma = gamma + np.where(np.isfinite(delta), delta, 0)
    return gamma


def chunk_size(tpl: ProblemTemplate) -> int:
    nrow, ncol = tpl.shape
    biggest = max([nrow * ncol] + [len(c) * len(monomials(tpl.s + 1, d)) * (tpl.s + 1)
                                   for d, (_, c, _) in tpl.terms.items()])
    return max(1, min(CHUNK, CHUNK_ELEMENTS // biggest))


def solve_chart(tpl: ProblemTemplate, N: np.ndarray, near_real: float, refine_all: bool = False
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """m (B, |B|, n), residuals (B, |B|) and the mask of refined roots for instances with null-space
    bases N (B, n, s+1) (already in the chart wanted).  An instance whose template is singular
    gets NaN and infinite residuals.  Roots with |Im g| <= near_real (1 + |g|) (all with
    ``refine_all``) are refined."""
    nb, size = N.shape[0], len(tpl.basis)
    gamma = np.full((nb, size, tpl.s), np.nan, dtype=complex)
    ok = np.ones(nb, dtype=bool)
    step = chunk_size(tpl)
    for i in range(0, nb, step):
        sl = slice(i, min(i + step, nb))
        try:
            gamma[sl] = eigen_stage(tpl, N[sl])
        except np.linalg.LinAlgError:        # a singular template in the chunk: one by one
            for b in range(sl.start, sl.stop):
                try:
                    gamma[b:b + 1] = eigen_stage(tpl, N[b:b + 1])
                except np.linalg.LinAlgError:
                    ok[b] = False
    with np.errstate(invalid="ignore"):
        near = np.all(np.abs(gamma.imag) <= near_real * (1 + np.abs(gamma)), axis=-1)
    near = (near | refine_all) & ok[:, None] & np.all(np.isfinite(gamma), axis=-1)
    count = near.sum(axis=1)
    order = np.argsort(count, kind="stable")
    first = np.argsort(~near, axis=1, kind="stable")     # each instance's near-real roots first
    refined = np.zeros((nb, size), dtype=bool)
    for i in range(0, nb, step):
        idx = order[i:i + step]
        r = int(count[idx].max()) if idx.size else 0
        if r == 0:
            continue
        cols = first[idx, :r]
        gamma[idx[:, None], cols] = refine(tpl, N[idx], gamma[idx[:, None], cols])
        refined[idx[:, None], cols] = near[idx[:, None], cols]
    gt = np.concatenate([gamma, np.ones(gamma.shape[:-1] + (1,))], axis=-1)
    m = np.swapaxes(N.astype(complex) @ np.swapaxes(gt, 1, 2), 1, 2)
    res = residuals(tpl, m)
    m[~ok], res[~ok] = np.nan, np.inf
    return m, res, refined
