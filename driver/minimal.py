"""The f+E+λ minimal solver (Distortion Varieties, Section 5), numpy, vectorized over batches.

Seven correspondences ``xf[k] <-> xd[k]``: ``xf`` in the camera with unknown focal length f
(undistorted), ``xd`` in the camera with focal length 1 and one-parameter division-model
distortion λ (distorted coordinates), so that ``(xf, 1)^T F (xd, 1 + λ|xd|^2) = 0`` with
``F = diag(1/f, 1/f, 1) E``.  In the paper's coordinates m = (x11, x12, x13, y13, ..., y33) with
y_i3 = λ x_i3, the constraint is the linear equation c·m = 0 of Section 5, and m lies on
G''_[v] (ten equations, degree 23).

The solver follows the off-line elimination template exported by the M2 package
(``driver/data/f_e_lambda_template.json``, ``python3 -m driver template`` regenerates it):

1. null space of the 7x12 data matrix (SVD), m = g1 n1 + ... + g4 n4 + n5 (26);
2. the ten generators in g (products of linear forms, einsum over the batch);
3. the template filled from their coefficients; its square block over the columns E | R
   solved against the B columns (batched LU) gives the normal forms of R in B;
4. the action matrix of the template's variable on the 23 standard monomials B;
5. its eigenvectors are B evaluated at the 23 solutions; g1..g4 read off them and refined
   by two Gauss-Newton steps on the ten equations;
6. m, F, λ and f (Lemma 5.1, formula (27)) for every solution.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

TEMPLATE = Path(__file__).resolve().parent / "data" / "f_e_lambda_template.json"


class SolverInputError(ValueError):
    """The input data of the f+E+λ solver have the wrong shape or are not finite."""


@dataclass(frozen=True)
class Template:
    generators: list[list[tuple[float, tuple[int, ...]]]]
    degrees: list[int]
    basis: list[tuple[int, ...]]
    action: int
    columns: list[tuple[int, ...]]  # E | R | B
    n_e: int
    n_r: int
    rows: list[tuple[int, tuple[int, ...]]]
    # precomputed scatter indices
    gen_monomials: list[list[tuple[int, ...]]]   # per generator: monomials in (g1..g4, 1) of degree d
    fill_index: np.ndarray  # (n_entries, 3): template row, template column, (generator, monomial) flat id
    action_rows: np.ndarray  # for each b in B: index into B if g_a b in B, else -1 - index in R
    gamma_index: list[int]   # positions of 1, g1..g4 in B


def _monomials(nvars: int, degree: int) -> list[tuple[int, ...]]:
    return [e for e in itertools.product(range(degree + 1), repeat=nvars) if sum(e) == degree]


@lru_cache(maxsize=4)
def load_template(path: str | None = None) -> Template:
    data = json.loads(Path(path or TEMPLATE).read_text())
    basis = [tuple(e) for e in data["basis"]]
    R = [tuple(e) for e in data["R"]]
    E = [tuple(e) for e in data["E"]]
    columns = E + R + basis
    col = {c: k for k, c in enumerate(columns)}
    degrees = data["degrees"]
    gens = [[(float(c), tuple(e)) for c, e in g] for g in data["generators"]]
    # monomials of degree d in the 5 homogeneous gammas (g1..g4, g5 = 1)
    gen_mons = [_monomials(5, d) for d in degrees]
    offsets = np.cumsum([0] + [len(m) for m in gen_mons])
    entries = []
    for r, (i, mult) in enumerate(data["rows"]):
        for k, e5 in enumerate(gen_mons[i]):
            mono = tuple(a + b for a, b in zip(mult, e5[:4]))
            entries.append((r, col[mono], offsets[i] + k))
    a = data["action"] - 1
    action_rows = []
    for b in basis:
        gb = tuple(x + (1 if j == a else 0) for j, x in enumerate(b))
        action_rows.append(basis.index(gb) if gb in basis else -1 - R.index(gb))
    unit = [tuple(1 if j == i else 0 for j in range(4)) for i in range(4)]
    gamma_index = [basis.index((0, 0, 0, 0))] + [basis.index(u) for u in unit]
    pairs = {(r, c) for r, c, _ in entries}
    if len(pairs) != len(entries):  # dehomogenizing a homogeneous degree-d monomial is injective
        raise ValueError(f"{path or TEMPLATE}: the template fills a matrix entry twice")
    return Template(gens, degrees, basis, data["action"], columns, len(E), len(R),
                    [(i, tuple(m)) for i, m in data["rows"]], gen_mons,
                    np.array(entries, dtype=np.int64), np.array(action_rows), gamma_index)


def data_matrix(xf: np.ndarray, xd: np.ndarray) -> np.ndarray:
    """The 7x12 matrices C of Section 5 (rows c^T for U_1 = xd distorted, U_2 = xf), batched."""
    u1, v1 = xd[..., 0], xd[..., 1]
    u2, v2 = xf[..., 0], xf[..., 1]
    n1 = u1 * u1 + v1 * v1
    one = np.ones_like(u1)
    return np.stack([u2 * u1, u2 * v1, u2, u2 * n1, v2 * u1, v2 * v1, v2, v2 * n1, u1, v1, one, n1], axis=-1)


@lru_cache(maxsize=8)
def _times_linear(k: int) -> np.ndarray:
    """The 0/1 tensor T[i, j, t]: monomial i of degree k times variable j is monomial t of degree
    k + 1 (monomials in 5 variables, in the order of :func:`_monomials`)."""
    lo, hi = _monomials(5, k), _monomials(5, k + 1)
    index = {m: t for t, m in enumerate(hi)}
    T = np.zeros((len(lo), 5, len(hi)))
    for i, m in enumerate(lo):
        for j in range(5):
            T[i, j, index[tuple(a + (1 if q == j else 0) for q, a in enumerate(m))]] = 1.0
    return T


@lru_cache(maxsize=8)
def _interpolation(degree: int) -> tuple[np.ndarray, np.ndarray]:
    """Fixed sample points P (k x 5) for homogeneous polynomials of ``degree`` in 5 variables and
    the inverse of their Vandermonde matrix: coefficients = Vinv @ values at P.  (Condition
    numbers 5e2, 3e2, 3e4 for degrees 2, 3, 4: the template stage loses a few digits, which the
    Gauss-Newton refinement on the exact equations wins back.)"""
    mons = _monomials(5, degree)
    rng = np.random.default_rng(12345 + degree)  # fixed: part of the solver, not of the data
    P = rng.normal(size=(len(mons), 5))
    V = np.prod(P[:, None, :] ** np.array(mons)[None, :, :], axis=-1)
    return P, np.linalg.inv(V)


def _generator_coefficients(tpl: Template, N: np.ndarray) -> np.ndarray:
    """Coefficients of the ten generators in (g1..g4, 1) for m = N g~, flat over all generators,
    by interpolation at fixed points (7x faster than :func:`_generator_coefficients_exact`)."""
    out = []
    for g, d in zip(tpl.generators, tpl.degrees):
        P, Vinv = _interpolation(d)
        m = np.einsum("bjk,pk->bpj", N, P)          # (B, points, 12)
        out.append(_values(g, m) @ Vinv.T)
    return np.concatenate(out, axis=-1)


def _values(g: list[tuple[float, tuple[int, ...]]], m: np.ndarray) -> np.ndarray:
    """A polynomial in the 12 coordinates of m (..., 12), vectorized."""
    v = np.zeros(m.shape[:-1], dtype=m.dtype)
    for c, e in g:
        term = np.full(m.shape[:-1], c, dtype=m.dtype)
        for j, k in enumerate(e):
            if k:
                term = term * m[..., j] ** k
        v = v + term
    return v


def _generator_coefficients_exact(tpl: Template, N: np.ndarray) -> np.ndarray:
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
                poly = np.einsum("bi,bj,ijt->bt", poly, N[:, j, :], _times_linear(k))
            coef = coef + c * poly
        out.append(coef)
    return np.concatenate(out, axis=-1)


def _values_and_gradients(tpl: Template, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ten generators and their gradients in m, at points m (..., 12)."""
    vals, grads = [], []
    for g in tpl.generators:
        gr = np.zeros(m.shape, dtype=m.dtype)
        for c, e in g:
            idx = [j for j, k in enumerate(e) if k]
            for j in idx:  # d/dm_j of c * prod m^e
                part = np.full(m.shape[:-1], c * e[j], dtype=m.dtype)
                for q in idx:
                    part = part * m[..., q] ** (e[q] - (1 if q == j else 0))
                gr[..., j] += part
        vals.append(_values(g, m))
        grads.append(gr)
    return np.stack(vals, axis=-1), np.stack(grads, axis=-2)      # (..., 10), (..., 10, 12)


def _refine(tpl: Template, N: np.ndarray, gamma: np.ndarray, steps: int = 2) -> np.ndarray:
    """Gauss-Newton steps on the ten equations in g1..g4 at every solution (batched): the
    eigenvectors give about eight digits, each step roughly squares the error.  The Jacobian is
    grad_m f . N[:, :4] (chain rule through m = N g~); a tiny Levenberg term keeps the 4x4
    systems solvable at degenerate roots."""
    Nc = N[:, None, :, :4].astype(complex)                        # (B, 1, 12, 4)
    for _ in range(steps):
        gt = np.concatenate([gamma, np.ones(gamma.shape[:-1] + (1,))], axis=-1)
        m = np.einsum("bjk,bsk->bsj", N.astype(complex), gt)      # (B, s, 12)
        f, gm = _values_and_gradients(tpl, m)
        J = gm @ Nc                                               # (B, s, 10, 4)
        JH = np.conj(np.swapaxes(J, -1, -2))
        H = JH @ J
        H = H + 1e-14 * np.trace(H, axis1=-2, axis2=-1).real[..., None, None] * np.eye(4)
        delta = np.linalg.solve(H, -(JH @ f[..., None]))[..., 0]
        gamma = gamma + np.where(np.isfinite(delta), delta, 0)
    return gamma


def _check_input(xf: Any, xd: Any) -> tuple[np.ndarray, np.ndarray, bool]:
    xf = np.asarray(xf, dtype=float)
    xd = np.asarray(xd, dtype=float)
    single = xf.ndim == 2
    if xf.shape != xd.shape:
        raise SolverInputError(f"xf and xd must have the same shape, got {xf.shape} and {xd.shape}")
    if xf.ndim not in (2, 3) or xf.shape[-1] != 2:
        raise SolverInputError(f"expected arrays of shape (7, 2) or (B, 7, 2), got {xf.shape}")
    if xf.shape[-2] != 7:
        raise SolverInputError(f"the f+E+λ problem needs exactly 7 correspondences, got {xf.shape[-2]}")
    if not (np.all(np.isfinite(xf)) and np.all(np.isfinite(xd))):
        raise SolverInputError("the image points contain NaN or infinite values")
    if single:
        xf, xd = xf[None], xd[None]
    return xf, xd, single


def focal_from_F(F: np.ndarray) -> np.ndarray:
    """f from formula (27) of Lemma 5.1 (NaN where f^2 <= 0 or undefined), batched over F[..., 3, 3]."""
    x = lambda i, j: F[..., i - 1, j - 1]  # noqa: E731
    num = (x(2, 3) * x(3, 1) ** 2 + x(2, 3) * x(3, 2) ** 2 - 2 * x(2, 1) * x(3, 1) * x(3, 3)
           - 2 * x(2, 2) * x(3, 2) * x(3, 3) - x(2, 3) * x(3, 3) ** 2)
    den = (2 * x(1, 1) * x(1, 3) * x(2, 1) + 2 * x(1, 2) * x(1, 3) * x(2, 2) - x(1, 1) ** 2 * x(2, 3)
           - x(1, 2) ** 2 * x(2, 3) + x(1, 3) ** 2 * x(2, 3) + x(2, 1) ** 2 * x(2, 3) + x(2, 2) ** 2 * x(2, 3)
           + x(2, 3) ** 3)
    with np.errstate(divide="ignore", invalid="ignore"):
        f2 = num / den
    return np.where(np.isfinite(f2) & (f2 > 0), np.sqrt(np.abs(f2)), np.nan)


def solve_complex(xf: np.ndarray, xd: np.ndarray, template: str | None = None) -> dict[str, np.ndarray]:
    """All 23 complex solutions per instance: m (B, 23, 12), gamma (B, 23, 4), and a residual
    per solution (the largest |generator| at the normalized m).  Inputs (B, 7, 2)."""
    tpl = load_template(template)
    C = data_matrix(xf, xd)                                     # (B, 7, 12)
    _, s, vt = np.linalg.svd(C)                                 # full_matrices: vt (B, 12, 12)
    N = np.swapaxes(vt[:, 7:, :], 1, 2)                         # (B, 12, 5): n1..n5
    coef = _generator_coefficients(tpl, N)                      # (B, total monomials)
    nrow, ncol = len(tpl.rows), len(tpl.columns)
    A = np.zeros((C.shape[0], nrow, ncol))
    r, c, k = tpl.fill_index.T
    A[:, r, c] = coef[:, k]       # each (row, column) pair occurs once (see load_template)
    # the block over E | R is square and invertible (the template has rank A_E = |E| and
    # n_e + |R| rows): A_ER (E, R)^T + A_B B = 0 gives the normal forms of R in B
    ne, nr = tpl.n_e, tpl.n_r
    Z = np.linalg.solve(A[:, :, :ne + nr], A[:, :, ne + nr:])   # (B, ne + nr, 23)
    NF = -Z[:, ne:, :]                                           # (B, |R|, 23)
    nb = len(tpl.basis)
    M = np.zeros((C.shape[0], nb, nb))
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
    gamma = _refine(tpl, N, gamma)
    gt = np.concatenate([gamma, np.ones(gamma.shape[:-1] + (1,))], axis=-1)
    m = np.einsum("bjk,bsk->bsj", N.astype(complex), gt)       # (B, 23, 12)
    return {"m": m, "gamma": gamma, "singular_values": s}


def _split(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """F = (x_ij) and λ from m = (x11, x12, x13, y13, ...): y_i3 = λ x_i3, least squares over i."""
    m = m.reshape(m.shape[:-1] + (3, 4))
    X = m[..., :3]
    x3 = m[..., 2]
    y3 = m[..., 3]
    lam = np.sum(np.conj(x3) * y3, axis=-1) / np.sum(np.conj(x3) * x3, axis=-1)
    return X, lam


def solve_f_e_lambda(xf: Any, xd: Any, return_complex: bool = False, imag_tol: float = 1e-8,
                     template: str | None = None) -> list[list[dict[str, Any]]] | list[dict[str, Any]]:
    """Solve the f+E+λ minimal problem.

    ``xf``, ``xd``: arrays of shape (7, 2) or (B, 7, 2).  Returns per instance the list of real
    solutions (all 23 with ``return_complex=True``), each a dict with ``F`` (3x3, scaled to unit
    Frobenius norm), ``f`` (formula (27); NaN where f^2 <= 0) and ``lam``; for a single instance
    the list itself.  An instance whose data are degenerate (the 7x12 matrix has rank < 7) or
    whose eliminated template is singular gives an empty list and is flagged in ``failed``
    of :func:`solve_batch`; it never stops the batch.
    """
    xf_, xd_, single = _check_input(xf, xd)
    res = solve_batch(xf_, xd_, return_complex=return_complex, imag_tol=imag_tol, template=template)
    return res["solutions"][0] if single else res["solutions"]


def solve_batch(xf: np.ndarray, xd: np.ndarray, return_complex: bool = False, imag_tol: float = 1e-8,
                template: str | None = None) -> dict[str, Any]:
    """Like :func:`solve_f_e_lambda` for (B, 7, 2) arrays, with per-instance flags:
    ``failed`` (bool array) and ``reason`` (list of str or None)."""
    xf, xd, _ = _check_input(xf, xd)
    nb = xf.shape[0]
    C = data_matrix(xf, xd)
    s = np.linalg.svd(C, compute_uv=False)
    degenerate = s[:, 6] <= 1e-10 * s[:, 0]
    sols: list[list[dict[str, Any]]] = [[] for _ in range(nb)]
    failed = degenerate.copy()
    reason: list[str | None] = ["degenerate data (rank of the 7x12 matrix < 7)" if d else None for d in degenerate]
    ok = np.flatnonzero(~degenerate)
    if ok.size:
        try:
            out = solve_complex(xf[ok], xd[ok], template)
            for j, b in enumerate(ok):
                _collect(sols, b, out, j, return_complex, imag_tol)
        except np.linalg.LinAlgError:  # a singular template in the batch: find it instance by instance
            for b in ok:
                try:
                    _collect(sols, b, solve_complex(xf[b:b + 1], xd[b:b + 1], template), 0,
                             return_complex, imag_tol)
                except np.linalg.LinAlgError:
                    failed[b] = True
                    reason[b] = "singular elimination template"
    return {"solutions": sols, "failed": failed, "reason": reason}


def _collect(sols, b, out, j, return_complex, imag_tol) -> None:
    m = out["m"][j]                       # (23, 12)
    scale = np.linalg.norm(m, axis=-1, keepdims=True)
    m = m / scale
    X, lam = _split(m)
    for k in range(m.shape[0]):
        Xk = X[k]
        # fix the complex phase so that a real solution is real
        phase = Xk.flat[np.argmax(np.abs(Xk))]
        Xk = Xk * (abs(phase) / phase)
        real = np.max(np.abs(Xk.imag)) < imag_tol and abs(lam[k].imag) < imag_tol
        if not (real or return_complex):
            continue
        F = Xk.real if real else Xk
        F = F / np.linalg.norm(F)
        sols[b].append({"F": F, "lam": lam[k].real if real else lam[k],
                        "f": float(focal_from_F(F)) if real else np.nan, "real": bool(real)})
