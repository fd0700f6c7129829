"""The numpy runtime of a template in the reduced formulation (``Formulation => "Reduced"`` of
eliminationTemplate; :class:`driver.solvers.template.ReducedTables`), batched.

The k conditions C m = 0 are solved for the pivot coordinates, m_S = R m_W with R = -C_S^-1 C_W
(one batched solve); with v = (m_W, λ, 1) every extended coordinate (m, λ, 1) is a linear form
in v, so the generators are expanded in v exactly as in the null-space runtime
(:func:`numeric.generator_polynomials`), then collapsed to polynomials in the unknowns y (each
monomial of v is one of y).  The template is filled, reduced and its action matrix's
eigenvectors give y at the roots, hence m; :mod:`driver.solvers.polish` refines the near-real
ones on X_[u] itself.  Charts are rotations of the two images about their centres: they keep the distortion
model (|x|^2 and K = diag(f, f, 1) are invariant) and so the template's structure, and change
its numbers.  :func:`solve_chart` runs the compiled kernel (:mod:`driver.solvers.kernel`) instead
where the solver has one: the same steps per instance, the linear and pencil forms included,
with the eigenvectors of the near-real roots only.  The pencil formulation (:func:`pencil_forms`)
is the same with one more step: the relation's pencil turns the forms in v into forms in the
monomials W of (s, λ), and v, y become W, (s, λ) throughout.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from . import kernel, numeric
from .template import ProblemTemplate

#: a pivot block C_S with condition number (1-norm) above this is singular for the solver
PIVOT_COND = 1e12
#: the pencil's 2 x 2 system for its centre (c = d = 0) with condition number (1-norm) above this
#: is singular for the solver (its lines nearly parallel, the centre far out); our threshold
PENCIL_COND = 1e8


def linear_forms(tpl: ProblemTemplate, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The extended coordinates (m, λ, 1) as linear forms in v = (m_W, λ, 1): (B, n + p + 1, |v|),
    and the mask of instances whose pivot block is singular (their forms are NaN)."""
    red = tpl.reduced
    nb, n = C.shape[0], tpl.n
    nw, npar = len(red.free), len(tpl.parameters)
    Cs, Cw = C[:, :, red.pivots], C[:, :, red.free]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        # one batched inverse gives R and the condition number in the 1-norm (a third of the
        # time of numpy's cond, an SVD per instance, and a solve)
        Cs = np.where(np.all(np.isfinite(Cs), axis=(1, 2))[:, None, None], Cs, 0.0)
        try:
            inv = np.linalg.inv(Cs)
        except np.linalg.LinAlgError:             # an exactly singular block: one by one
            inv = np.stack([_inverse(c) for c in Cs])
        cond = np.abs(Cs).sum(axis=1).max(axis=-1) * np.abs(inv).sum(axis=1).max(axis=-1)
        bad = ~(cond < PIVOT_COND)
        Rm = -(np.where(bad[:, None, None], 0.0, inv) @ Cw)
    L = np.zeros((nb, n + npar + 1, nw + npar + 1))
    L[:, red.free, np.arange(nw)] = 1.0
    L[:, red.pivots, :nw] = Rm
    L[:, n + np.arange(npar + 1), nw + np.arange(npar + 1)] = 1.0
    L[bad] = np.nan
    return L, bad


def pencil_forms(tpl: ProblemTemplate, L: np.ndarray, bad: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pencil formulation (:class:`driver.solvers.template.PencilTables`): from the linear forms L
    in v (:func:`linear_forms`), the relation λ c(z) + d(z) = 0, the pencil's centre z* (c = d = 0)
    and direction, and the same coordinates as linear forms in the monomials W of (s, λ),
    (B, n + p + 1, |W|); an instance whose lines c = 0 and d = 0 are (nearly) parallel is masked
    (its forms are NaN)."""
    pen = tpl.pencil
    nb = L.shape[0]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        Lz = np.where(bad[:, None, None], 0.0, L)
        rel = numeric.expand(pen.relation, Lz)[0][:, 0, :] @ pen.relation_collapse        # (B, U_r)
        c, d = rel[:, pen.c_index], rel[:, pen.d_index]
        M = np.stack([c[:, 1:], d[:, 1:]], axis=1)                                      # (B, 2, 2)
        scale = np.abs(M).max(axis=(1, 2), initial=0.0)[:, None]
        scale = np.where(scale > 0, scale, 1.0)
        c, d, M = c / scale, d / scale, M / scale[:, :, None]
        det = M[:, 0, 0] * M[:, 1, 1] - M[:, 0, 1] * M[:, 1, 0]
        # the 2 x 2 inverse by its adjugate; cond_1(M) = |M|_1 |adj M|_1 / |det|
        adj = np.stack([np.stack([M[:, 1, 1], -M[:, 0, 1]], -1), np.stack([-M[:, 1, 0], M[:, 0, 0]], -1)], 1)
        cond = np.abs(M).sum(axis=1).max(axis=-1) * np.abs(adj).sum(axis=1).max(axis=-1) / np.abs(det)
        bad = bad | ~(cond < PENCIL_COND)
        zs = -(adj @ np.stack([c[:, 0], d[:, 0]], -1)[..., None])[..., 0] / det[:, None]  # (B, 2)
        vals = np.stack([np.ones(nb), zs[:, 0], zs[:, 1], -d[:, 2], d[:, 1], -c[:, 2], c[:, 1]], axis=-1)
        V = np.zeros((nb, L.shape[2], pen.n_w))
        V[:, pen.vmap[:, 0], pen.vmap[:, 1]] = vals[:, pen.vmap[:, 2]]
        Lp = np.where(bad[:, None, None], 0.0, L) @ V
    Lp[bad] = np.nan
    return Lp, bad


def _inverse(c: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.inv(c)
    except np.linalg.LinAlgError:
        return np.full_like(c, np.inf)


def polynomials(tpl: ProblemTemplate, L: np.ndarray) -> np.ndarray:
    """The generators' coefficients over the monomials of y (B, G, U)."""
    red = tpl.reduced
    out = np.zeros((L.shape[0], len(tpl.degrees), len(red.ymonomials)))
    for (deg, (gens, C)), P in zip(red.collapse.items(), numeric.generator_polynomials(tpl, L)):
        out[:, gens, :] = P @ C
    return out


@lru_cache(maxsize=32)
def _powers(tpl: ProblemTemplate) -> tuple[np.ndarray, int]:
    Y = tpl.reduced.ymonomials
    return Y, int(Y.max(initial=0))


def monomials_at(tpl: ProblemTemplate, y: np.ndarray) -> np.ndarray:
    """The monomials of y at the points y (..., s): (..., U)."""
    Y, top = _powers(tpl)
    pw = y[..., :, None] ** np.arange(top + 1)                          # (..., s, top + 1)
    return np.prod(pw[..., np.arange(y.shape[-1])[None, :], Y], axis=-1)


def residuals(tpl: ProblemTemplate, P: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per root y (B, r, s): the largest relative value of a generator, |sum c_u y^u| / sum |c_u y^u|;
    infinite where y is not finite."""
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        vals = monomials_at(tpl, y)
        Pt = np.swapaxes(P, 1, 2)
        r = np.max(np.abs(vals @ Pt) / (np.abs(vals) @ np.abs(Pt) + 1e-300), axis=-1)
    return np.where(np.isfinite(r), r, np.inf)


def coordinates(tpl: ProblemTemplate, L: np.ndarray, y: np.ndarray) -> np.ndarray:
    """m (B, r, n) at the roots y (B, r, s): v = y^(exponents of v), m = L v."""
    with np.errstate(invalid="ignore", over="ignore"):
        v = np.prod(y[..., None, :] ** tpl.reduced.v_exponents, axis=-1)  # (B, r, |v|)
        return np.swapaxes(L[:, :tpl.n, :].astype(complex) @ np.swapaxes(v, 1, 2), 1, 2)


def _solve_chunk(tpl: ProblemTemplate, L: np.ndarray, near_real: float, refine_all: bool
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    P = polynomials(tpl, L)
    y = numeric.eigen_stage(tpl, L, [P])
    with np.errstate(invalid="ignore"):
        near = np.all(np.abs(y.imag) <= near_real * (1 + np.abs(y)), axis=-1)
    near = (near | refine_all) & np.all(np.isfinite(y), axis=-1)
    return y, near, residuals(tpl, P, y)


def solve_chart(tpl: ProblemTemplate, C: np.ndarray, near_real: float, refine_all: bool = False,
                compiled: "tuple[kernel.Kernel, kernel.Tables] | None" = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """m (B, |B|, n), residuals (B, |B|) of the template's equations and the mask of the roots to
    refine, the near-real ones (all with ``refine_all``), for data matrices C (B, k, n) (in the
    chart wanted), unrefined: :func:`driver.solvers.polish.polish` refines them on X_[u]; a
    singular pivot block or template gives NaN and infinite residuals.  ``compiled``: the kernel
    and its tables (:func:`driver.solvers.kernel.runtime`) to run instead of numpy; the residuals
    of the roots to refine are then left infinite (they are judged after the polishing)."""
    if compiled is not None:
        return _solve_compiled(tpl, C, near_real, refine_all, *compiled)
    L, bad = linear_forms(tpl, C)
    if tpl.pencil is not None:
        L, bad = pencil_forms(tpl, L, bad)
    y, refined, res, ok = numeric.chunked(lambda X: _solve_chunk(tpl, X, near_real, refine_all), L, ~bad,
                                          numeric.chunk_size(tpl), len(tpl.basis), tpl.s)
    m = coordinates(tpl, np.where(ok[:, None, None], L, 0.0), y)
    m[~ok] = np.nan
    return m, res, refined


def _solve_compiled(tpl: ProblemTemplate, C: np.ndarray, near_real: float, refine_all: bool,
                    K: "kernel.Kernel", tb: "kernel.Tables") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    # the forms too in the kernel (kernel.c's tpl_forms: linear_forms and pencil_forms in one pass)
    nb, size = C.shape[0], len(tpl.basis)
    m = np.full((nb, size, tpl.n), np.nan, dtype=complex)
    res = np.full((nb, size), np.inf)
    refined = np.zeros((nb, size), dtype=bool)
    X, ok = K.forms(kernel.form_tables(tpl), C)
    good = np.flatnonzero(ok)
    if good.size:
        out = K.solve(tb, X[good], near_real, refine_all)
        done = out["status"] == 0
        t = good[done]
        m[t], res[t], refined[t] = out["m"][done], out["residual"][done], out["refined"][done]
    return m, res, refined


def solve_chart_compact(tpl: ProblemTemplate, C: np.ndarray, near_real: float, K: "kernel.Kernel",
                        tb: "kernel.Tables") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`solve_chart` by the kernel with its compact output: the roots computed only, as
    (instance, m, residual, refined) per root, and which instances failed (their pivot block, pencil
    or template singular for the solver: no roots).  The roots left out are the clearly complex
    ones, those of residual 0 in :func:`solve_chart`."""
    X, ok = K.forms(kernel.form_tables(tpl), C)
    good = np.flatnonzero(ok)
    failed = ~ok
    if good.size == 0:
        return (np.zeros(0, dtype=np.int64), np.zeros((0, tpl.n), dtype=complex), np.zeros(0), np.zeros(0, dtype=bool),
                failed)
    out = K.solve_compact(tb, X[good], near_real)
    failed[good[out["status"] != 0]] = True
    inst = good[out["root"] // len(tpl.basis)]
    return inst, out["m"], out["residual"], out["refined"], failed


@lru_cache(maxsize=16)
def chart_maps(charts: int) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """Per chart the rotations (R1, R2) of the left and right image points (the first: none).
    (Scaling the images would change λ's spread but not keep a calibrated side calibrated.)"""
    rng = np.random.default_rng(20263)
    out = [(np.eye(2), np.eye(2))]
    for _ in range(charts - 1):
        a, b = rng.uniform(0, 2 * np.pi, size=2)
        out.append(tuple(np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]]) for t in (a, b)))
    return tuple(out)


@lru_cache(maxsize=64)
def chart_coordinate_map(tpl: ProblemTemplate, chart: int, charts: int) -> np.ndarray:
    """:func:`coordinate_map` of chart ``chart`` of :func:`chart_maps` (``charts``), transposed, once."""
    M1, M2 = chart_maps(charts)[chart]
    return np.ascontiguousarray(coordinate_map(tpl, M1, M2).T)


def coordinate_map(tpl: ProblemTemplate, M1: np.ndarray, M2: np.ndarray) -> np.ndarray:
    """T (n, n) with m = T m' when m' are the coordinates for the points mapped by M1 (left) and
    M2 (right), each s R: x~' = A x~ with A = diag(s R, 1) (λ' = λ / s^2 keeps 1 + λ|x|^2), so
    x = A1^T x' A2 and m_(ij,e) = s^(2|e|) (A1^T m'_e A2)_ij, slice by slice in λ^e."""
    A1, A2 = np.eye(3), np.eye(3)
    A1[:2, :2], A2[:2, :2] = M1, M2
    s2 = abs(np.linalg.det(M1)) ** 0.5 * abs(np.linalg.det(M2)) ** 0.5    # = s^2 for s R on both sides
    where = {c: k for k, c in enumerate(tpl.coordinates)}
    T = np.zeros((tpl.n, tpl.n))
    for k, (i, j, e) in enumerate(tpl.coordinates):
        for i2 in range(3):
            for j2 in range(3):
                w = A1[i2, i] * A2[j2, j] * s2 ** sum(e)
                if abs(w) > 1e-15:
                    T[k, where[(i2, j2, e)]] += w       # the slice of e is closed under the maps
    return T
