"""The f+E+λ minimal solver (Distortion Varieties, Section 5), batched: a compiled kernel
(``driver/fel_kernel.c``) with the numpy code of this module as its fallback.

Seven correspondences ``xf[k] <-> xd[k]``: ``xf`` in the camera with unknown focal length f
(undistorted), ``xd`` in the camera with focal length 1 and one-parameter division-model
distortion λ (distorted coordinates), so that ``(xf, 1)^T F (xd, 1 + λ|xd|^2) = 0`` with
``F = diag(1/f, 1/f, 1) E``.  In the paper's coordinates m = (x11, x12, x13, y13, ..., y33) with
y_i3 = λ x_i3, the constraint is the linear equation c·m = 0 of Section 5, and m lies on
G''_[v] (ten equations, degree 23).

The solver follows the off-line elimination template exported by the M2 package
(``driver/data/f_e_lambda_template.json``, ``python3 -m driver template`` regenerates it):

1. null space of the 7x12 data matrix (SVD; Householder QR in the kernel), m = g1 n1 + ... + g4 n4 + n5 (26);
2. the ten generators in g (products of linear forms, einsum over the batch);
3. the template filled from their coefficients; its square block over the columns E | R
   solved against the B columns (batched LU) gives the normal forms of R in B;
4. the action matrix of the template's variable on the 23 standard monomials B;
5. its eigenvectors are B evaluated at the 23 solutions; g1..g4 read off them, and the
   near-real ones (NEAR_REAL; all 23 with ``return_complex``) refined by two Gauss-Newton steps
   on the ten equations;
6. m, F, λ and f (Lemma 5.1, formula (27)) for every solution.

Stability: the square block of the template is badly conditioned (condition numbers around
1e10, up to 1e18), and in about 2% of the instances the true root is lost in the chart
gamma5 = 1 of (26).  Each such instance shows it: some of its 23 refined solutions keep a
residual above RESIDUAL_TOL.  Those instances are solved again with the null-space basis
rotated by fixed random orthogonal matrices (other affine charts), keeping the chart with the
most converged solutions (:func:`solve_batch`, ``charts``); this leaves about 0.05% of the
instances without the true root, and the rest flagged ``unstable``.

Speed (``backend``, see BACKENDS): the C kernel solves each instance in one pass: the null space
by Householder QR, the generators' coefficients by grouped products of linear forms
(:func:`_term_groups`), the template's square block in block triangular order (diagonal blocks
of 88, 12 and 3: :func:`_block_triangular`) by numpy's own LAPACK, the 23x23 eig (dgeev), and
the Newton steps with the exact Jacobian, in real arithmetic at real roots.  The eig is then
about half of the time and the LU of the 88 block a fifth.  The numpy code solves chunks of
CHUNK instances (the intermediate arrays stay in cache): the generators and the Newton step's
Jacobian by gathers over their terms and matrix products on monomial vectors, the near-real
roots refined on the instances sorted by their number of such roots.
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


@dataclass(frozen=True, eq=False)  # hashed by identity (load_template caches it)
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
    # the generators' terms, flat and ordered by generator: each term c * m_a m_b m_c m_d with
    # the variable indices padded by 12 (the coordinate m_12 = 1 appended to m)
    term_factors: np.ndarray     # (terms, 4) indices into (m, 1)
    term_coef: np.ndarray        # (terms,)
    term_start: np.ndarray       # (10,) first term of each generator (for np.add.reduceat)
    flat_fill: np.ndarray        # template row * columns + column, per entry of fill_index
    # the same term tables for the generators of each degree alone: degree => (factors, coef, starts)
    terms_by_degree: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]]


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
    width = max(degrees)

    def term_table(gs: list[list[tuple[float, tuple[int, ...]]]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        factors, coefs, starts = [], [], []
        for g in gs:
            starts.append(len(coefs))
            for c, e in g:
                f = [j for j, k in enumerate(e) for _ in range(k)]
                factors.append(f + [12] * (width - len(f)))
                coefs.append(c)
        return np.array(factors, dtype=np.int64), np.array(coefs), np.array(starts, dtype=np.int64)
    factors, coefs, starts = term_table(gens)
    by_degree = {d: term_table([g for g, dg in zip(gens, degrees) if dg == d]) for d in sorted(set(degrees))}
    fill = np.array(entries, dtype=np.int64)
    return Template(gens, degrees, basis, data["action"], columns, len(E), len(R),
                    [(i, tuple(m)) for i, m in data["rows"]], gen_mons,
                    fill, np.array(action_rows), gamma_index, factors, coefs, starts,
                    fill[:, 0] * len(columns) + fill[:, 1], by_degree)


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
    for d in sorted(set(tpl.degrees)):               # the generators of degree d at d's points
        P, Vinv = _interpolation(d)
        vals = _generator_values(tpl, np.swapaxes(N @ P.T, 1, 2), d)           # (B, points, k)
        out.append(np.swapaxes(vals, 1, 2) @ Vinv.T)                           # (B, k, monomials)
    if list(tpl.degrees) != sorted(tpl.degrees):
        raise ValueError("the template's generators must be ordered by degree")
    return np.concatenate([o.reshape(o.shape[0], -1) for o in out], axis=-1)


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


def _generator_values(tpl: Template, m: np.ndarray, degree: int | None = None) -> np.ndarray:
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
def _jacobian_map(degrees: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For the generators' coefficients in (g1..g4, g5 = 1) (flat, as from
    :func:`_generator_coefficients`): the scatter (flat target in a (40, L) matrix, coefficient
    index, factor) that gives d f_i / d g_k = sum over the L monomials of degree <= 3 in
    (g1..g5) of D[(i, k), monomial] * monomial, and for the monomials after 1, in order, the
    (earlier monomial, variable) whose product they are."""
    lower = [e for d in range(max(degrees)) for e in _monomials(5, d)]
    where = {e: j for j, e in enumerate(lower)}
    # each monomial of degree >= 1 as (a lower monomial) * g_q: the monomials are built by
    # multiplications (a complex power per entry costs far more)
    build = [(where[tuple(x - (j == q) for j, x in enumerate(e))], q)
             for e in lower[1:] for q in [next(j for j, x in enumerate(e) if x)]]
    target, index, factor = [], [], []
    offset = 0
    for i, d in enumerate(degrees):
        for t, e in enumerate(_monomials(5, d)):
            for k in range(4):
                if e[k]:
                    target.append((4 * i + k) * len(lower) + where[tuple(x - (j == k) for j, x in enumerate(e))])
                    index.append(offset + t)
                    factor.append(e[k])
        offset += len(_monomials(5, d))
    return np.array(target), np.array(index), np.array(factor, dtype=float), np.array(build)


def _refine(tpl: Template, N: np.ndarray, coef: np.ndarray, gamma: np.ndarray, steps: int = 2) -> np.ndarray:
    """Gauss-Newton steps on the ten equations in g1..g4 at every solution (batched): the
    eigenvectors give about eight digits, each step roughly squares the error.  The equations
    are evaluated exactly at m = N g~ (:func:`_generator_values`); their Jacobian comes from the
    generators' coefficients in g (``coef``, interpolated, accurate to about 1e-12, which only
    perturbs the Newton direction).  A tiny Levenberg term keeps the 4x4 systems solvable at
    degenerate roots.  (A chord method, keeping the first step's Jacobian for a third step, is
    6% faster but misses the true λ to 1e-6 in 0.165% of 20000 noise-free scenes against 0.105%.)"""
    target, index, factor, build = _jacobian_map(tuple(tpl.degrees))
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
        f = _generator_values(tpl, m)                            # (B, s, 10)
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


#: the solver's backends: "c" runs steps 1-3 and the Newton refinement in the compiled kernel
#: (driver/fel_kernel.c, built at first use), "numpy" in numpy; "auto" is "c" where a C compiler
#: is found and "numpy" elsewhere.  Both use numpy's LAPACK for the template's LU solve and the
#: eig.  They differ in three choices, each exact up to rounding: the null-space basis (Householder
#: QR in C, SVD in numpy: another orthonormal basis of the same space), the generators'
#: coefficients (expanded exactly in C, interpolated in numpy) and the Newton step's Jacobian
#: (the exact gradient in C, from the interpolated coefficients in numpy).
BACKENDS = ("auto", "c", "numpy")


def _kernel(backend: str) -> Any:
    """The compiled kernel for ``backend`` (None for numpy)."""
    from . import felkernel
    if backend not in BACKENDS:
        raise SolverInputError(f"unknown backend {backend!r}; expected one of {', '.join(BACKENDS)}")
    if backend == "numpy":
        return None
    kernel = felkernel.load()
    if kernel is None and backend == "c":
        lapack = felkernel.numpy_lapack()
        if lapack is None:
            raise SolverInputError("backend 'c': numpy's LAPACK was not found among the loaded libraries "
                                   "(the kernel calls it); use backend 'numpy'")
        try:
            felkernel.build(int64=lapack.int64)
        except felkernel.KernelBuildError as e:
            raise SolverInputError(f"backend 'c': the C kernel cannot be built: {e}") from e
        raise SolverInputError("backend 'c': the C kernel was built but cannot be loaded")
    return kernel


def _block_triangular(pattern: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For the nonzero pattern (n x n, bool) of a structurally nonsingular matrix: positions of the
    rows and of the columns, and block offsets, that make it block upper triangular with
    irreducible diagonal blocks (Dulmage-Mendelsohn): a perfect matching puts a nonzero on the
    diagonal, the strong components of the column graph (c -> c' when the row matched to c has
    an entry in column c') are the blocks, in a topological order of their condensation."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components, maximum_bipartite_matching
    n = pattern.shape[0]
    col_of_row = maximum_bipartite_matching(csr_matrix(pattern), perm_type="column")
    if np.any(col_of_row < 0):
        raise ValueError("the template's square block is structurally singular")
    row_of = np.argsort(col_of_row)                      # the row matched to each column
    graph = csr_matrix(pattern[row_of])                  # row c: the columns c points to
    ncomp, label = connected_components(graph, directed=True, connection="strong")
    # the condensation's edges, then Kahn's order (a block before every block it points to)
    src, dst = np.nonzero(pattern[row_of])
    edges = {(a, b) for a, b in zip(label[src].tolist(), label[dst].tolist()) if a != b}
    indegree = np.bincount([b for _, b in edges], minlength=ncomp)
    out: list[list[int]] = [[] for _ in range(ncomp)]
    for a, b in edges:
        out[a].append(b)
    ready, order = [q for q in range(ncomp) if indegree[q] == 0], []
    while ready:
        q = ready.pop()
        order.append(q)
        for b in out[q]:
            indegree[b] -= 1
            if indegree[b] == 0:
                ready.append(b)
    col_pos, row_pos, offsets = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64), [0]
    for q in order:
        comp = np.flatnonzero(label == q)
        col_pos[comp] = row_pos[row_of[comp]] = offsets[-1] + np.arange(len(comp))
        offsets.append(offsets[-1] + len(comp))
    return row_pos, col_pos, np.array(offsets, dtype=np.int64)


def _term_groups(tpl: Template) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The generators' terms grouped for the kernel's expansion into coefficients: a generator of
    degree 2 is one group of products of two coordinates; one of degree 3 or 4 is a sum of
    groups (outer factor) * (sum of coef * a product of two coordinates), the outer factor a
    coordinate (degree 3) or a product of two (degree 4), chosen greedily to cover the most
    terms.  (The degree-4 generators are sums of a few such products: 2.5 times fewer
    multiplications than expanding term by term.)  Returns the distinct pairs (a, b), the groups
    (generator, kind = degree - 2, outer, first inner term, count), and the inner terms'
    coefficients and pairs."""
    pairs: dict[tuple[int, int], int] = {}

    def pair(a: int, b: int) -> int:
        return pairs.setdefault((min(a, b), max(a, b)), len(pairs))
    groups, inner_coef, inner_pair = [], [], []
    for g, (terms, d) in enumerate(zip(tpl.generators, tpl.degrees)):
        if d not in (2, 3, 4):
            raise ValueError(f"the kernel expands generators of degree 2, 3 or 4, not {d}")
        left = [(c, [j for j, k in enumerate(e) for _ in range(k)]) for c, e in terms]
        while left:
            if d == 2:
                outer, chosen = None, left
            else:   # the outer factor (a coordinate, or a sorted pair) shared by the most terms
                def outers(f: list[int]) -> set[tuple[int, ...]]:
                    return set(itertools.combinations(sorted(f), d - 2))
                count: dict[tuple[int, ...], int] = {}
                for _, f in left:
                    for o in outers(f):
                        count[o] = count.get(o, 0) + 1
                outer = max(sorted(count), key=lambda o: count[o])
                chosen = [t for t in left if outer in outers(t[1])]
            groups.append((g, d - 2, -1 if outer is None else outer[0] if d == 3 else pair(*outer),
                           len(inner_coef), len(chosen)))
            for c, f in chosen:
                rest = list(f)
                for o in outer or ():
                    rest.remove(o)
                inner_coef.append(c)
                inner_pair.append(pair(*rest))
            left = [t for t in left if not any(t is u for u in chosen)]
    return (np.array(sorted(pairs, key=pairs.get), dtype=np.int64), np.array(groups, dtype=np.int64),
            np.array(inner_coef), np.array(inner_pair, dtype=np.int64))


@lru_cache(maxsize=4)
def _kernel_tables(tpl: Template) -> Any:
    """The template's tables in the layout of fel_kernel.c (see its header)."""
    from .felkernel import Tables
    gen_of_term = np.repeat(np.arange(len(tpl.term_start)), np.diff(np.append(tpl.term_start, len(tpl.term_coef))))
    sizes = [len(m) for m in tpl.gen_monomials]
    pairs, groups, inner_coef, inner_pair = _term_groups(tpl)

    def mul(d1: int, d2: int) -> np.ndarray:   # index of (monomial i of degree d1) * (monomial j of d2)
        def basis(d: int) -> list[tuple[int, ...]]:   # degree 1: the variables g1..g5 in their order
            return [tuple(int(q == v) for q in range(5)) for v in range(5)] if d == 1 else _monomials(5, d)
        hi = {m: t for t, m in enumerate(_monomials(5, d1 + d2))}
        return np.array([[hi[tuple(x + y for x, y in zip(a, b))] for b in basis(d2)] for a in basis(d1)])
    nsq = tpl.n_e + tpl.n_r
    if len(tpl.rows) != nsq:
        raise ValueError(f"the template's block over E | R must be square, got {len(tpl.rows)} x {nsq}")
    pattern = np.zeros((nsq, nsq), dtype=bool)
    inside = tpl.fill_index[:, 1] < nsq
    pattern[tpl.fill_index[inside, 0], tpl.fill_index[inside, 1]] = True
    row_pos, col_pos, blk_off = _block_triangular(pattern)
    i64 = lambda a: np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
    return Tables(i64(tpl.term_factors), np.ascontiguousarray(tpl.term_coef, dtype=float), i64(gen_of_term),
                  i64(np.cumsum([0] + sizes[:-1])), int(sum(sizes)), i64(pairs), i64(groups),
                  np.ascontiguousarray(inner_coef, dtype=float), i64(inner_pair), i64(mul(1, 1)), i64(mul(2, 1)),
                  i64(mul(2, 2)),
                  i64(tpl.fill_index), len(tpl.rows), tpl.n_e + tpl.n_r, len(tpl.basis), tpl.n_e,
                  i64(tpl.action_rows), i64(tpl.gamma_index), i64(row_pos), i64(col_pos), i64(blk_off))


def _fill_numpy(tpl: Template, xf: np.ndarray, xd: np.ndarray, chart: np.ndarray | None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Steps 1-3 in numpy: N (B, 12, 5) from the SVD, the generators' coefficients (interpolated),
    the transposed square block of the template (B, |E|+|R|, |E|+|R|) and its block over B."""
    C = data_matrix(xf, xd)                                     # (B, 7, 12)
    _, _, vt = np.linalg.svd(C)                                 # full_matrices: vt (B, 12, 12)
    N = np.swapaxes(vt[:, 7:, :], 1, 2)                         # (B, 12, 5): n1..n5
    if chart is not None:
        N = N @ chart
    coef = _generator_coefficients(tpl, N)                      # (B, total monomials)
    nrow, ncol = len(tpl.rows), len(tpl.columns)
    A = np.zeros((C.shape[0], nrow * ncol))
    A[:, tpl.flat_fill] = coef[:, tpl.fill_index[:, 2]]  # each entry occurs once (see load_template)
    A = A.reshape(-1, nrow, ncol)
    nsq = tpl.n_e + tpl.n_r
    return N, coef, np.swapaxes(A[:, :, :nsq], 1, 2), A[:, :, nsq:]


def _eigen_stage(tpl: Template, xf: np.ndarray, xd: np.ndarray,
                 chart: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steps 1-5 up to the eigenvectors, in numpy: N (B, 12, 5), the generators' coefficients and
    the 23 unrefined roots gamma (B, 23, 4).  Raises LinAlgError when the template of some
    instance is singular.  (The C kernel's fel_solve does the same per instance.)"""
    N, coef, AT, AB = _fill_numpy(tpl, xf, xd, chart)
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


def _points_and_residuals(tpl: Template, N: np.ndarray, gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """m = N (gamma, 1) (B, 23, 12) and the residual of every root: the largest |generator| at
    the normalized m (infinite where m is not finite)."""
    gt = np.concatenate([gamma, np.ones(gamma.shape[:-1] + (1,))], axis=-1)
    m = np.swapaxes(N.astype(complex) @ np.swapaxes(gt, 1, 2), 1, 2)   # (B, 23, 12)
    mn = m / np.linalg.norm(m, axis=-1, keepdims=True)
    residual = np.abs(_generator_values(tpl, mn)).max(axis=-1)
    return m, np.where(np.isfinite(residual), residual, np.inf)


def solve_complex(xf: np.ndarray, xd: np.ndarray, template: str | None = None,
                  chart: np.ndarray | None = None, backend: str = "auto") -> dict[str, np.ndarray]:
    """All 23 complex solutions per instance, each refined: m (B, 23, 12), gamma (B, 23, 4), and
    a residual per solution (the largest |generator| at the normalized m).  Inputs (B, 7, 2).
    ``chart`` (5x5 orthogonal, optional) replaces the null-space basis n1..n5 by (n1..n5) chart,
    i.e. the affine chart gamma5 = 1 of (26) by another one (see :func:`solve_batch`'s retries).
    ``backend`` as in :func:`solve_batch`."""
    tpl = load_template(template)
    kernel = _kernel(backend)
    if kernel is not None:
        out = kernel.solve(_kernel_tables(tpl), xf, xd, chart, NEAR_REAL, refine_all=True)
        if np.any(out["status"] != 0):
            raise np.linalg.LinAlgError("singular elimination template (or eig failed) in some instance")
        gamma, m, residual = out["gamma"], out["m"], out["residual"]
    else:
        N, coef, gamma = _eigen_stage(tpl, xf, xd, chart)
        gamma = _refine(tpl, N, coef, gamma)
        m, residual = _points_and_residuals(tpl, N, gamma)
    s = np.linalg.svd(data_matrix(xf, xd), compute_uv=False)
    return {"m": m, "gamma": gamma, "singular_values": s, "residual": residual}


def _split(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """F = (x_ij) and λ from m = (x11, x12, x13, y13, ...): y_i3 = λ x_i3, least squares over i."""
    m = m.reshape(m.shape[:-1] + (3, 4))
    X = m[..., :3]
    x3 = m[..., 2]
    y3 = m[..., 3]
    lam = np.sum(np.conj(x3) * y3, axis=-1) / np.sum(np.conj(x3) * x3, axis=-1)
    return X, lam


def solve_f_e_lambda(xf: Any, xd: Any, return_complex: bool = False, imag_tol: float = 1e-8,
                     template: str | None = None, backend: str = "auto") -> list[list[dict[str, Any]]] | list[dict[str, Any]]:
    """Solve the f+E+λ minimal problem.

    ``xf``, ``xd``: arrays of shape (7, 2) or (B, 7, 2).  Returns per instance the list of real
    solutions (all 23 with ``return_complex=True``), each a dict with ``F`` (3x3, scaled to unit
    Frobenius norm), ``f`` (formula (27); NaN where f^2 <= 0), ``lam``, ``real`` and ``residual``
    (the largest |generator| at the normalized solution; above RESIDUAL_TOL it did not converge);
    for a single instance the list itself.  An instance whose data are degenerate (the 7x12
    matrix has rank < 7) or whose eliminated template is singular gives an empty list and is
    flagged in ``failed`` of :func:`solve_batch`; it never stops the batch.  Instances with an
    unconverged solution are solved again in other affine charts (see :func:`solve_batch`).
    """
    xf_, xd_, single = _check_input(xf, xd)
    res = solve_batch(xf_, xd_, return_complex=return_complex, imag_tol=imag_tol, template=template, backend=backend)
    return res["solutions"][0] if single else res["solutions"]


#: a solution whose largest |generator| at the normalized m exceeds this did not converge
RESIDUAL_TOL = 1e-8
#: charts tried in turn on instances with an unconverged solution: the identity (the chart
#: gamma5 = 1 of (26)) and fixed random rotations of the null-space basis (part of the solver,
#: not of the data).  An ill-conditioned template in one chart is rarely so in another: on
#: 2000 noise-free scenes the first chart misses the true root in 1.8% of the instances, and
#: every one of them has a solution with residual > 1e-8 (10% of all instances do).
N_CHARTS = 4


@lru_cache(maxsize=1)
def _charts() -> tuple[np.ndarray | None, ...]:
    rng = np.random.default_rng(20161)
    return (None,) + tuple(np.linalg.qr(rng.normal(size=(5, 5)))[0] for _ in range(N_CHARTS - 1))


#: instances solved together: the intermediate arrays of a chunk stay in the CPU caches (on
#: this machine chunks of 16-64 instances are about 2.5x faster per instance than one of 2000)
CHUNK = 32
#: a root of the eigenvalue stage is refined by Newton's method when each of g1..g4 has
#: |Im g| <= NEAR_REAL (1 + |g|).  LAPACK's eig of the real action matrix returns the real
#: eigenvalues with exactly real eigenvectors, so the real roots are all among them (on 2000
#: noise-free scenes every root that is real after refinement had imaginary part 0 before); the
#: margin keeps two close real roots that the eigenvalue stage turned into a complex pair.  Only
#: real solutions are returned unless return_complex=True, which refines all 23.
NEAR_REAL = 1e-2
#: an unrefined root whose residual exceeds this counts as unconverged, like a refined one above
#: RESIDUAL_TOL: the eigenvalue stage went wrong there, and the instance is solved in another chart
UNREFINED_TOL = 1e-4


def _solve_some(xf: np.ndarray, xd: np.ndarray, template: str | None, chart: np.ndarray | None,
                refine_all: bool = False, backend: str = "auto") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """m (k, 23, 12), residuals (k, 23) and the mask of refined roots (k, 23) for k instances in
    one chart; an instance whose eliminated template is singular gets NaN and infinite
    residuals.  The eigenvalue stage runs in chunks of CHUNK; then the Newton refinement of the
    near-real roots (all roots with ``refine_all``) runs on the instances sorted by their number
    of such roots, in chunks of CHUNK, each with the near-real roots of an instance first, so that
    a chunk refines only as many roots per instance as its largest count (about 11.3 of 23 on
    average instead of 23).  With the C kernel (``backend``) every step runs per instance in one
    pass (fel_kernel.c's fel_solve), with the same rules."""
    tpl = load_template(template)
    kernel = _kernel(backend)
    if kernel is not None:
        out = kernel.solve(_kernel_tables(tpl), xf, xd, chart, NEAR_REAL, refine_all=refine_all)
        return out["m"], out["residual"], out["refined"]
    k, nb = xf.shape[0], len(tpl.basis)
    N = np.zeros((k, 12, 5))
    coef = None
    gamma = np.full((k, nb, 4), np.nan, dtype=complex)
    ok = np.ones(k, dtype=bool)
    for i in range(0, k, CHUNK):
        sl = slice(i, min(i + CHUNK, k))
        try:
            parts = [_eigen_stage(tpl, xf[sl], xd[sl], chart)]
            rows = [np.arange(sl.start, sl.stop)]
        except np.linalg.LinAlgError:  # a singular template in the chunk: find it instance by instance
            parts, rows = [], []
            for b in range(sl.start, sl.stop):
                try:
                    parts.append(_eigen_stage(tpl, xf[b:b + 1], xd[b:b + 1], chart))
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
            near = np.all(np.abs(gamma.imag) <= NEAR_REAL * (1 + np.abs(gamma)), axis=-1)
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
            gamma[idx[:, None], cols] = _refine(tpl, N[idx], coef[idx], gamma[idx[:, None], cols])
            refined[idx[:, None], cols] = True
    m = np.full((k, nb, 12), np.nan, dtype=complex)
    res = np.full((k, nb), np.inf)
    for i in range(0, k, CHUNK):
        sl = slice(i, min(i + CHUNK, k))
        m[sl], res[sl] = _points_and_residuals(tpl, N[sl], gamma[sl])
    m[~ok], res[~ok] = np.nan, np.inf
    return m, res, refined


def _converged(res: np.ndarray, refined: np.ndarray) -> np.ndarray:
    """Per root: converged (a refined root within RESIDUAL_TOL, an unrefined one within UNREFINED_TOL)."""
    return np.where(refined, res <= RESIDUAL_TOL, res <= UNREFINED_TOL)


def solve_batch(xf: np.ndarray, xd: np.ndarray, return_complex: bool = False, imag_tol: float = 1e-8,
                template: str | None = None, charts: int = N_CHARTS, backend: str = "auto",
                as_arrays: bool = False) -> dict[str, Any]:
    """Like :func:`solve_f_e_lambda` for (B, 7, 2) arrays, with per-instance flags:
    ``failed`` (bool array: degenerate data or a singular template in every chart), ``reason``
    (list of str or None), ``residual`` (the largest residual of the instance's refined
    solutions) and ``unstable`` (bool array: after ``charts`` charts some refined solution still
    has residual > RESIDUAL_TOL, or some unrefined root > UNREFINED_TOL).  Instances with an
    unconverged root are solved again in the next chart, and the chart with the most converged
    roots is kept.  ``backend``: one of BACKENDS ("auto": the compiled kernel where it can be
    built, else numpy); the one that ran is ``backend`` of the result.  ``as_arrays``: instead of
    the list of dicts, ``lam`` and ``f`` (B, 23): λ and f of each real solution, NaN elsewhere (f
    also where f^2 <= 0), for the sweeps that only count and compare them."""
    xf, xd, _ = _check_input(xf, xd)
    ran = "numpy" if _kernel(backend) is None else "c"  # an unknown or unavailable backend fails here
    if not 1 <= charts <= N_CHARTS:
        raise SolverInputError(f"charts must be between 1 and {N_CHARTS}, got {charts}")
    nb = xf.shape[0]
    C = data_matrix(xf, xd)
    s = np.linalg.svd(C, compute_uv=False)
    degenerate = s[:, 6] <= 1e-10 * s[:, 0]
    sols: list[list[dict[str, Any]]] = [[] for _ in range(nb)]
    reason: list[str | None] = ["degenerate data (rank of the 7x12 matrix < 7)" if d else None for d in degenerate]
    ok = np.flatnonzero(~degenerate)
    nbasis = len(load_template(template).basis)
    m = np.full((nb, nbasis, 12), np.nan, dtype=complex)
    res = np.full((nb, nbasis), np.inf)
    refined = np.zeros((nb, nbasis), dtype=bool)
    todo = ok
    # the worst residual of an instance over its refined roots (infinite if none is refined)
    worst_of = lambda r, f: np.where(f.any(axis=1), np.max(np.where(f, r, 0.0), axis=1), np.inf)  # noqa: E731
    for chart in _charts()[:charts]:
        if todo.size == 0:
            break
        m2, r2, f2 = _solve_some(xf[todo], xd[todo], template, chart, refine_all=return_complex, backend=backend)
        good_old = np.sum(_converged(res[todo], refined[todo]), axis=1)
        good_new = np.sum(_converged(r2, f2), axis=1)
        better = (good_new > good_old) | ((good_new == good_old) & (worst_of(r2, f2) < worst_of(res[todo], refined[todo])))
        better &= np.any(np.isfinite(r2), axis=1)
        t = todo[better]
        m[t], res[t], refined[t] = m2[better], r2[better], f2[better]
        todo = todo[~np.all(_converged(res[todo], refined[todo]), axis=1)]
    singular = ~degenerate & ~np.any(np.isfinite(res), axis=1)
    for b in np.flatnonzero(singular):
        reason[b] = "singular elimination template"
    solved = np.flatnonzero(~degenerate & ~singular)
    arrays: dict[str, np.ndarray] = {}
    if as_arrays:
        a = _solution_arrays(m[solved], refined[solved], imag_tol)
        for key in ("lam", "f"):
            arrays[key] = np.full((nb, nbasis), np.nan)
            arrays[key][solved] = np.where(a["real"], a[key].real, np.nan)
    else:
        _collect_all(sols, solved, m[solved], res[solved], return_complex, imag_tol, refined[solved])
    unstable = ~degenerate & ~singular & ~np.all(_converged(res, refined), axis=1)
    return {"solutions": sols, "failed": degenerate | singular, "reason": reason,
            "residual": worst_of(res, refined), "unstable": unstable, "backend": ran, **arrays}


def _solution_arrays(m: np.ndarray, refined: np.ndarray, imag_tol: float) -> dict[str, np.ndarray]:
    """For m (k, 23, 12) and the refined roots: per root whether it is finite and refined, whether
    real, F real (unit Frobenius norm) and complex, λ and f (27); vectorized over the instances
    and their roots."""
    finite = np.all(np.isfinite(m), axis=-1) & refined
    m = np.where(finite[..., None], m, 1.0)
    m = m / np.linalg.norm(m, axis=-1, keepdims=True)
    X, lam = _split(m)                                            # (k, 23, 3, 3), (k, 23)
    flat = X.reshape(X.shape[:-2] + (9,))
    # fix the complex phase so that a real solution is real
    phase = np.take_along_axis(flat, np.argmax(np.abs(flat), axis=-1)[..., None], axis=-1)
    X = X * (np.abs(phase) / phase)[..., None]
    real = finite & (np.max(np.abs(X.imag), axis=(-2, -1)) < imag_tol) & (np.abs(lam.imag) < imag_tol)
    Freal = X.real / np.linalg.norm(X.real, axis=(-2, -1), keepdims=True)
    return {"finite": finite, "real": real, "F": Freal, "Fc": X / np.linalg.norm(X, axis=(-2, -1), keepdims=True),
            "lam": lam, "f": focal_from_F(Freal)}


def _collect_all(sols, idx, m, residual, return_complex, imag_tol, refined) -> None:
    """The solutions of the instances ``idx`` (m (k, 23, 12), residuals (k, 23)) as dicts: the real
    ones among the refined roots, or all."""
    a = _solution_arrays(m, refined, imag_tol)
    real, lam, f, Freal, Fc = a["real"], a["lam"], a["f"], a["F"], a["Fc"]
    keep = a["finite"] & (real | return_complex)
    for j, b in enumerate(idx):
        for k in np.flatnonzero(keep[j]):
            r = bool(real[j, k])
            sols[b].append({"F": Freal[j, k] if r else Fc[j, k], "lam": lam[j, k].real if r else lam[j, k],
                            "f": float(f[j, k]) if r else np.nan, "real": r, "residual": float(residual[j, k])})
