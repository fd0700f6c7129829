"""The numpy backend of the f+E+λ solver (the compiled kernel's fallback, and its reference):
the eigenvalue stage and the Newton refinement for a batch of instances in one affine chart.

:func:`solve_chart` solves chunks of CHUNK instances (the intermediate arrays stay in cache): the
null space by SVD, the generators' coefficients by interpolation at fixed points, the template's
square block by a batched LU solve, the action matrix's eig, then the near-real roots refined on
the instances sorted by their number of such roots.  The generators and the Newton step's Jacobian
are evaluated by gathers over their terms and matrix products on monomial vectors.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .feltemplate import Template, data_matrix, monomials

#: instances solved together: the intermediate arrays of a chunk stay in the CPU caches (on
#: this machine chunks of 16-64 instances are about 2.5x faster per instance than one of 2000)
CHUNK = 32


@lru_cache(maxsize=8)
def times_linear(k: int) -> np.ndarray:
    """The 0/1 tensor T[i, j, t]: monomial i of degree k times variable j is monomial t of degree
    k + 1 (monomials in 5 variables, in the order of :func:`_monomials`)."""
    lo, hi = monomials(5, k), monomials(5, k + 1)
    index = {m: t for t, m in enumerate(hi)}
    T = np.zeros((len(lo), 5, len(hi)))
    for i, m in enumerate(lo):
        for j in range(5):
            T[i, j, index[tuple(a + (1 if q == j else 0) for q, a in enumerate(m))]] = 1.0
    return T


@lru_cache(maxsize=8)
def interpolation(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Fixed sample points P (k x 5) for homogeneous polynomials of ``degree`` in 5 variables and
    the inverse of their Vandermonde matrix: coefficients = Vinv @ values at P.  (Condition
    numbers 5e2, 3e2, 3e4 for degrees 2, 3, 4: the template stage loses a few digits, which the
    Gauss-Newton refinement on the exact equations wins back.)"""
    mons = monomials(5, degree)
    rng = np.random.default_rng(12345 + degree)  # fixed: part of the solver, not of the data
    P = rng.normal(size=(len(mons), 5))
    V = np.prod(P[:, None, :] ** np.array(mons)[None, :, :], axis=-1)
    return P, np.linalg.inv(V)


def generator_coefficients(tpl: Template, N: np.ndarray) -> np.ndarray:
    """Coefficients of the ten generators in (g1..g4, 1) for m = N g~, flat over all generators,
    by interpolation at fixed points (7x faster than :func:`generator_coefficients_exact`)."""
    out = []
    for d in sorted(set(tpl.degrees)):               # the generators of degree d at d's points
        P, Vinv = interpolation(d)
        vals = generator_values(tpl, np.swapaxes(N @ P.T, 1, 2), d)           # (B, points, k)
        out.append(np.swapaxes(vals, 1, 2) @ Vinv.T)                           # (B, k, monomials)
    if list(tpl.degrees) != sorted(tpl.degrees):
        raise ValueError("the template's generators must be ordered by degree")
    return np.concatenate([o.reshape(o.shape[0], -1) for o in out], axis=-1)


def values(g: list[tuple[float, tuple[int, ...]]], m: np.ndarray) -> np.ndarray:
    """A polynomial in the 12 coordinates of m (..., 12), vectorized."""
    v = np.zeros(m.shape[:-1], dtype=m.dtype)
    for c, e in g:
        term = np.full(m.shape[:-1], c, dtype=m.dtype)
        for j, k in enumerate(e):
            if k:
                term = term * m[..., j] ** k
        v = v + term
    return v


def generator_coefficients_exact(tpl: Template, N: np.ndarray) -> np.ndarray:
    """Coefficients of the ten generators in (g1..g4, 1) for m = N g~, flat over all generators.
    Each term c * m_j1 ... m_jd is a product of d linear forms (rows of N), expanded exactly by
    repeated multiplication with a linear form (no interpolation, so no conditioning loss)."""
    out = []
    for g, d in zip(tpl.generators, tpl.degrees):
        coef = 0.0
        for c, e in g:
            factors = [j for j, k in enumerate(e) for _ in range(k)]
            poly = np.ones((N.shape[0], 1))
            for k, j in enumerate(factors):
                poly = np.einsum("bi,bj,ijt->bt", poly, N[:, j, :], times_linear(k))
            coef = coef + c * poly
        out.append(coef)
    return np.concatenate(out, axis=-1)


def generator_values(tpl: Template, m: np.ndarray, degree: int | None = None) -> np.ndarray:
    """The ten generators (or those of one degree) at points m (..., 12), all terms at once:
    (..., 10).  (Written out because the generators are sums of a few products of coordinates:
    one gather per factor and a segmented sum beat evaluating term by term by an order of
    magnitude.)"""
    f, coef, start = ((tpl.term_factors, tpl.term_coef, tpl.term_start) if degree is None
                      else tpl.terms_by_degree[degree])
    # coordinates first, so that each gather copies whole rows
    ext = np.empty((13, int(np.prod(m.shape[:-1]))), dtype=m.dtype)
    ext[:12] = m.reshape(-1, 12).T
    ext[12] = 1
    terms = ext[f[:, 0]] * coef[:, None]
    for q in range(1, f.shape[1]):
        terms *= ext[f[:, q]]
    return np.add.reduceat(terms, start, axis=0).T.reshape(m.shape[:-1] + (len(start),))


@lru_cache(maxsize=4)
def jacobian_map(degrees: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For the generators' coefficients in (g1..g4, g5 = 1) (flat, as from
    :func:`generator_coefficients`): the scatter (flat target in a (40, L) matrix, coefficient
    index, factor) that gives d f_i / d g_k = sum over the L monomials of degree <= 3 in
    (g1..g5) of D[(i, k), monomial] * monomial, and for the monomials after 1, in order, the
    (earlier monomial, variable) whose product they are."""
    lower = [e for d in range(max(degrees)) for e in monomials(5, d)]
    where = {e: j for j, e in enumerate(lower)}
    # each monomial of degree >= 1 as (a lower monomial) * g_q: the monomials are built by
    # multiplications (a complex power per entry costs far more)
    build = [(where[tuple(x - (j == q) for j, x in enumerate(e))], q)
             for e in lower[1:] for q in [next(j for j, x in enumerate(e) if x)]]
    target, index, factor = [], [], []
    offset = 0
    for i, d in enumerate(degrees):
        for t, e in enumerate(monomials(5, d)):
            for k in range(4):
                if e[k]:
                    target.append((4 * i + k) * len(lower) + where[tuple(x - (j == k) for j, x in enumerate(e))])
                    index.append(offset + t)
                    factor.append(e[k])
        offset += len(monomials(5, d))
    return np.array(target), np.array(index), np.array(factor, dtype=float), np.array(build)


def refine(tpl: Template, N: np.ndarray, coef: np.ndarray, gamma: np.ndarray, steps: int = 2) -> np.ndarray:
    """Gauss-Newton steps on the ten equations in g1..g4 at every solution (batched): the
    eigenvectors give about eight digits, each step roughly squares the error.  The equations
    are evaluated exactly at m = N g~ (:func:`generator_values`); their Jacobian comes from the
    generators' coefficients in g (``coef``, interpolated, accurate to about 1e-12, which only
    perturbs the Newton direction).  A tiny Levenberg term keeps the 4x4 systems solvable at
    degenerate roots.  (A chord method, keeping the first step's Jacobian for a third step, is
    6% faster but misses the true λ to 1e-6 in 0.165% of 20000 noise-free scenes against 0.105%.)"""
    target, index, factor, build = jacobian_map(tuple(tpl.degrees))
    nb, nl = coef.shape[0], len(build) + 1
    D = np.zeros((nb, 40 * nl))
    D[:, target] = coef[:, index] * factor
    # real roots (eig gives them exactly real) stay real under the steps: real arithmetic, about
    # twice as fast, when every root of the batch is real
    dtype = float if np.all(gamma.imag == 0) else complex
    gamma = gamma.real if dtype is float else gamma
    DT = np.swapaxes(D.reshape(nb, 40, nl), 1, 2).astype(dtype)     # (B, L, 40)
    Nc = N.astype(dtype)
    for _ in range(steps):
        gt = np.concatenate([gamma, np.ones(gamma.shape[:-1] + (1,))], axis=-1)
        m = np.swapaxes(Nc @ np.swapaxes(gt, 1, 2), 1, 2)        # (B, s, 12)
        f = generator_values(tpl, m)                            # (B, s, 10)
        mons = np.empty(gt.shape[:-1] + (nl,), dtype=dtype)      # (B, s, L)
        mons[..., 0] = 1
        for j, (a, q) in enumerate(build, start=1):
            mons[..., j] = mons[..., a] * gt[..., q]
        J = (mons @ DT).reshape(f.shape + (4,))                   # (B, s, 10, 4)
        JH = np.conj(np.swapaxes(J, -1, -2))
        H = JH @ J                                                # (B, s, 4, 4)
        H = H + 1e-14 * np.trace(H, axis1=-2, axis2=-1).real[..., None, None] * np.eye(4)
        delta = np.linalg.solve(H, -(JH @ f[..., None]))[..., 0]
        gamma = gamma + np.where(np.isfinite(delta), delta, 0)
    return gamma


def fill(tpl: Template, xf: np.ndarray, xd: np.ndarray, chart: np.ndarray | None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Steps 1-3 in numpy: N (B, 12, 5) from the SVD, the generators' coefficients (interpolated),
    the transposed square block of the template (B, |E|+|R|, |E|+|R|) and its block over B."""
    C = data_matrix(xf, xd)                                     # (B, 7, 12)
    _, _, vt = np.linalg.svd(C)                                 # full_matrices: vt (B, 12, 12)
    N = np.swapaxes(vt[:, 7:, :], 1, 2)                         # (B, 12, 5): n1..n5
    if chart is not None:
        N = N @ chart
    coef = generator_coefficients(tpl, N)                      # (B, total monomials)
    nrow, ncol = len(tpl.rows), len(tpl.columns)
    A = np.zeros((C.shape[0], nrow * ncol))
    A[:, tpl.flat_fill] = coef[:, tpl.fill_index[:, 2]]  # each entry occurs once (see load_template)
    A = A.reshape(-1, nrow, ncol)
    nsq = tpl.n_e + tpl.n_r
    return N, coef, np.swapaxes(A[:, :, :nsq], 1, 2), A[:, :, nsq:]


def eigen_stage(tpl: Template, xf: np.ndarray, xd: np.ndarray,
                 chart: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steps 1-5 up to the eigenvectors, in numpy: N (B, 12, 5), the generators' coefficients and
    the 23 unrefined roots gamma (B, 23, 4).  Raises LinAlgError when the template of some
    instance is singular.  (The C kernel's fel_solve does the same per instance.)"""
    N, coef, AT, AB = fill(tpl, xf, xd, chart)
    # the block over E | R is square and invertible (the template has rank A_E = |E| and
    # n_e + |R| rows): A_ER (E, R)^T + A_B B = 0 gives the normal forms of R in B, the last |R|
    # rows of -A_ER^-1 A_B.  Only those rows are needed, so the transposed system is solved
    # for the |R| = 8 unit vectors instead of the 23 columns of A_B: W = A_ER^-T e_R,
    # NF = -W^T A_B (a quarter fewer flops than the solve with 23 right-hand sides)
    ne, nr = tpl.n_e, tpl.n_r
    unit = np.zeros((ne + nr, nr))
    unit[ne:, :] = np.eye(nr)
    W = np.linalg.solve(AT, np.broadcast_to(unit, (AT.shape[0],) + unit.shape))
    NF = -(np.swapaxes(W, 1, 2) @ AB)                           # (B, |R|, 23)
    nb = len(tpl.basis)
    M = np.zeros((AT.shape[0], nb, nb))
    for j, t in enumerate(tpl.action_rows):
        if t >= 0:
            M[:, j, t] = 1.0
        else:
            M[:, j, :] = NF[:, -1 - t, :]
    # g_a * B(p) = M B(p): B(p) is a right eigenvector of M
    w, V = np.linalg.eig(M)                                     # V[:, :, s]: eigenvector s
    V = np.swapaxes(V, 1, 2)                                    # (B, 23, 23): solutions x basis
    one = V[:, :, tpl.gamma_index[0]]
    gamma = V[:, :, tpl.gamma_index[1:]] / one[..., None]       # (B, 23, 4)
    return N, coef, gamma


def points_and_residuals(tpl: Template, N: np.ndarray, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """m = N (gamma, 1) (B, 23, 12) and the residual of every root: the largest |generator| at
    the normalized m (infinite where m is not finite)."""
    gt = np.concatenate([gamma, np.ones(gamma.shape[:-1] + (1,))], axis=-1)
    m = np.swapaxes(N.astype(complex) @ np.swapaxes(gt, 1, 2), 1, 2)   # (B, 23, 12)
    mn = m / np.linalg.norm(m, axis=-1, keepdims=True)
    residual = np.abs(generator_values(tpl, mn)).max(axis=-1)
    return m, np.where(np.isfinite(residual), residual, np.inf)


def solve_chart(tpl: Template, xf: np.ndarray, xd: np.ndarray, chart: np.ndarray | None, near_real: float,
                refine_all: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """m (k, 23, 12), residuals (k, 23) and the mask of refined roots (k, 23) for k instances in
    one chart (None: gamma5 = 1 of (26); else a 5x5 orthogonal matrix applied to n1..n5); an
    instance whose eliminated template is singular gets NaN and infinite residuals.  The
    eigenvalue stage runs in chunks of CHUNK; then the Newton refinement of the roots with
    |Im g| <= near_real (1 + |g|) (all roots with ``refine_all``) runs on the instances sorted
    by their number of such roots, in chunks of CHUNK, each with the near-real roots of an
    instance first, so that a chunk refines only as many roots per instance as its largest count
    (about 11.3 of 23 on average instead of 23).  The C kernel's fel_solve follows the same rules
    per instance."""
    k, nb = xf.shape[0], len(tpl.basis)
    N = np.zeros((k, 12, 5))
    coef = None
    gamma = np.full((k, nb, 4), np.nan, dtype=complex)
    ok = np.ones(k, dtype=bool)
    for i in range(0, k, CHUNK):
        sl = slice(i, min(i + CHUNK, k))
        try:
            parts = [eigen_stage(tpl, xf[sl], xd[sl], chart)]
            rows = [np.arange(sl.start, sl.stop)]
        except np.linalg.LinAlgError:  # a singular template in the chunk: find it instance by instance
            parts, rows = [], []
            for b in range(sl.start, sl.stop):
                try:
                    parts.append(eigen_stage(tpl, xf[b:b + 1], xd[b:b + 1], chart))
                    rows.append(np.array([b]))
                except np.linalg.LinAlgError:
                    ok[b] = False
        for (Nb, cb, gb), r in zip(parts, rows):
            if coef is None:
                coef = np.zeros((k, cb.shape[1]))
            N[r], coef[r], gamma[r] = Nb, cb, gb
    refined = np.zeros((k, nb), dtype=bool)
    if coef is not None:
        with np.errstate(invalid="ignore"):
            near = np.all(np.abs(gamma.imag) <= near_real * (1 + np.abs(gamma)), axis=-1)
        near = (near | refine_all) & ok[:, None]
        count = near.sum(axis=1)
        order = np.argsort(count, kind="stable")
        first = np.argsort(~near, axis=1, kind="stable")        # each instance's near-real roots first
        for i in range(0, k, CHUNK):
            idx = order[i:i + CHUNK]
            s = int(count[idx].max())
            if s == 0:
                continue
            cols = first[idx, :s]
            gamma[idx[:, None], cols] = refine(tpl, N[idx], coef[idx], gamma[idx[:, None], cols])
            refined[idx[:, None], cols] = True
    m = np.full((k, nb, 12), np.nan, dtype=complex)
    res = np.full((k, nb), np.inf)
    for i in range(0, k, CHUNK):
        sl = slice(i, min(i + CHUNK, k))
        m[sl], res[sl] = points_and_residuals(tpl, N[sl], gamma[sl])
    m[~ok], res[~ok] = np.nan, np.inf
    return m, res, refined
