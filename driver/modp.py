"""Dense linear algebra over ZZ/p on float64 BLAS: reduced row echelon form, rank, kernel.

Why by hand: python-flint's ``nmod_mat`` computes a 6561 x 6561 rank in about 30 s here, but
moving the matrix in and out of it (Python lists of ints) costs another 12 s and 8 s;
M2's FFPACK rank is as fast, but building the evaluation matrices in M2 took minutes
(interpreted loops).  numpy has no modular elimination.  This is the blocked right-looking
elimination of the textbooks with exact float64 products: entries are kept in [0, p); each
panel of ``block`` columns is factored recursively (pivots of the left half, the right half
reduced by one product, then its pivots), the pivot block is inverted through Schur
complements, and the trailing columns are updated by one matrix product.  Products are exact
while ``block * (p - 1)**2 < 2**53`` (p < 2**22 for the default block of 256).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the largest prime modulus for which the default block's float64 products are exact
MAX_PRIME = 1 << 22


def _check_prime(p: int) -> None:
    if p < 3 or p >= MAX_PRIME or any(p % q == 0 for q in range(2, int(p ** 0.5) + 1)):
        raise ValueError(f"modp: expected an odd prime p < {MAX_PRIME}, got {p}")


@dataclass(frozen=True)
class Echelon:
    """The reduced row echelon form R (rank x columns, R[:, pivots] = identity) of a matrix."""

    rows: np.ndarray
    pivots: np.ndarray
    columns: int
    p: int

    @property
    def rank(self) -> int:
        return len(self.pivots)

    def kernel(self) -> np.ndarray:
        """A basis of {x : A x = 0} as the rows of a (columns - rank) x columns int64 matrix."""
        free = np.setdiff1d(np.arange(self.columns), self.pivots)
        K = np.zeros((len(free), self.columns), dtype=np.int64)
        K[np.arange(len(free)), free] = 1
        if self.rank:
            K[:, self.pivots] = np.mod(-self.rows[:, free].T, self.p).astype(np.int64)
        return K


def _unblocked_pivots(P: np.ndarray, p: int) -> tuple[list[int], list[int]]:
    """Greedy pivots (rows, columns) of a small matrix by Gaussian elimination on a copy.  In
    the order found, the pivot submatrix has nonzero leading principal minors (they are
    products of the pivots), which _inverse relies on."""
    P = P.copy()
    rows: list[int] = []
    cols: list[int] = []
    alive = np.ones(P.shape[0], dtype=bool)
    for c in range(P.shape[1]):
        cand = np.flatnonzero(alive & (P[:, c] != 0))
        if len(cand) == 0:
            continue
        r = int(cand[0])
        prow = np.mod(P[r] * pow(int(P[r, c]), p - 2, p), p)
        others = cand[1:]
        if len(others):
            P[others] = np.mod(P[others] - np.outer(P[others, c], prow), p)
        alive[r] = False
        rows.append(r)
        cols.append(c)
    return rows, cols


def _panel_pivots(panel: np.ndarray, p: int) -> tuple[list[int], list[int]]:
    """Greedy pivots (rows, columns) of a tall panel, recursively (as in recursive LU): the
    pivots of the left half, the right half reduced by them with one product, then the pivots
    of the reduced right half; unblocked below 16 columns.  The pivot submatrix, in the order
    found, has nonzero leading principal minors (its Schur complements are the reduced halves)."""
    w = panel.shape[1]
    if w <= 16:
        return _unblocked_pivots(panel, p)
    h = w // 2
    rows_l, cols_l = _panel_pivots(panel[:, :h], p)
    right = panel[:, h:].copy()
    if rows_l:
        W = _solve_small(panel[np.ix_(rows_l, cols_l)], panel[rows_l][:, h:], p)
        others = np.setdiff1d(np.arange(panel.shape[0]), rows_l)
        right[others] = np.mod(right[others] - panel[np.ix_(others, cols_l)] @ W, p)
        right[rows_l] = 0.0
    rows_r, cols_r = _panel_pivots(right, p)
    return rows_l + rows_r, cols_l + [h + c for c in cols_r]


def _inverse(S: np.ndarray, p: int) -> np.ndarray:
    """S^-1 mod p for a k x k S whose leading principal minors are nonzero (pivots in the order
    found): block inversion through the Schur complement, so the work is matrix products;
    Gauss-Jordan without row exchanges below 16 x 16."""
    k = S.shape[0]
    if k <= 16:
        M = np.concatenate([S, np.eye(k)], axis=1)
        for c in range(k):
            M[c] = np.mod(M[c] * pow(int(M[c, c]), p - 2, p), p)
            col = M[:, c].copy()
            col[c] = 0.0
            M -= np.outer(col, M[c])
            np.mod(M, p, out=M)
        return M[:, k:]
    h = k // 2
    A, B, C, D = S[:h, :h], S[:h, h:], S[h:, :h], S[h:, h:]
    Ai = _inverse(A, p)
    CAi = np.mod(C @ Ai, p)
    AiB = np.mod(Ai @ B, p)
    Xi = _inverse(np.mod(D - CAi @ B, p), p)
    AiBXi = np.mod(AiB @ Xi, p)
    top = np.concatenate([np.mod(Ai + AiBXi @ CAi, p), np.mod(-AiBXi, p)], axis=1)
    bottom = np.concatenate([np.mod(-(Xi @ CAi), p), Xi], axis=1)
    return np.concatenate([top, bottom], axis=0)


def _solve_small(S: np.ndarray, B: np.ndarray, p: int) -> np.ndarray:
    """S^-1 B mod p for the pivot submatrix S (rows and columns in the order found)."""
    return np.mod(_inverse(S, p) @ B, p)


def echelon(A: np.ndarray, p: int, block: int = 256) -> Echelon:
    """The reduced row echelon form of an integer matrix modulo the prime p."""
    _check_prime(p)
    if block * (p - 1) ** 2 >= 1 << 53:
        raise ValueError(f"modp: block {block} too large for exact products modulo {p}")
    A = np.mod(np.asarray(A, dtype=np.int64), p).astype(np.float64)
    nrows, ncols = A.shape
    pivot_rows = np.zeros((0, ncols), dtype=np.float64)   # normalized, mutually reduced
    pivots: list[int] = []
    rest = A                                              # rows not yet used as pivots
    for c0 in range(0, ncols, block):
        if rest.shape[0] == 0:
            break
        c1 = min(c0 + block, ncols)
        prow, pcol = _panel_pivots(rest[:, c0:c1], p)
        if not prow:
            continue
        pc = [c0 + c for c in pcol]
        # W = S^-1 rest[pivot rows]: the new pivot rows, W[:, pc] = identity
        W = _solve_small(rest[prow][:, pc], rest[prow], p)
        keep = np.setdiff1d(np.arange(rest.shape[0]), prow)
        rest = rest[keep]
        if rest.shape[0]:
            rest = np.mod(rest - np.mod(rest[:, pc], p) @ W, p)
        if pivot_rows.shape[0]:
            pivot_rows = np.mod(pivot_rows - pivot_rows[:, pc] @ W, p)
        pivot_rows = np.concatenate([pivot_rows, W], axis=0)
        pivots.extend(pc)
    order = np.argsort(pivots)
    return Echelon(np.round(pivot_rows[order]).astype(np.int64), np.array(pivots, dtype=np.int64)[order],
                   ncols, p)


def matmul(A: np.ndarray, B: np.ndarray, p: int) -> np.ndarray:
    """A B mod p (entries in [0, p)) as float64, exact: the inner dimension is cut into pieces
    whose float64 products stay below 2**53."""
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    step = max(1, ((1 << 53) - 1) // max(1, (p - 1) ** 2))
    out = np.zeros((A.shape[0], B.shape[1]), dtype=np.float64)
    for i in range(0, A.shape[1], step):
        out = np.mod(out + np.mod(A[:, i:i + step] @ B[i:i + step], p), p)
    return out


def inverse(S: np.ndarray, p: int) -> np.ndarray:
    """S^-1 mod p for a square S whose leading principal minors are nonzero modulo p (e.g. a
    triangular matrix with nonzero diagonal), as float64."""
    _check_prime(p)
    return _inverse(np.mod(np.asarray(S, dtype=np.int64), p).astype(np.float64), p)


def rank(A: np.ndarray, p: int) -> int:
    """The rank of an integer matrix modulo p (eliminating along the shorter side)."""
    A = np.asarray(A)
    if A.size == 0:
        return 0
    return echelon(A.T if A.shape[0] < A.shape[1] else A, p).rank
