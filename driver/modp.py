"""Dense linear algebra over ZZ/p on float64 BLAS: reduced row echelon form, rank, kernel.

Why by hand: python-flint's ``nmod_mat`` computes a 6561 x 6561 rank in about 30 s here, but
moving the matrix in and out of it (Python lists of ints) costs another 12 s and 8 s;
M2's FFPACK rank is as fast, but building the evaluation matrices in M2 took minutes
(interpreted loops).  numpy has no modular elimination.  This is the blocked right-looking
elimination of the textbooks with exact float64 products: entries are kept in [0, p), a
panel of ``block`` columns is eliminated unblocked, and the trailing columns are updated by
one matrix product, exact while ``block * (p - 1)**2 < 2**53`` (p < 2**22 for the default
block of 128; measured here: 3136 x 3136 in 7 s, block 256 took 15 s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the largest prime modulus for which the default block's float64 products are exact
MAX_PRIME = 1 << 22


def _check_prime(p: int) -> None:
    if p < 3 or p >= MAX_PRIME or any(p % q == 0 for q in range(2, int(p ** 0.5) + 1)):
        raise ValueError(f"modp: expected an odd prime p < {MAX_PRIME}, got {p}")


def _inverse_mod(a: np.ndarray, p: int) -> np.ndarray:
    """Entrywise inverses mod p (Fermat), of integers in (0, p)."""
    return np.array([pow(int(x), p - 2, p) for x in a], dtype=np.float64)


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
    """Greedy pivots (rows, columns) of a small matrix by Gaussian elimination on a copy."""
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
    """Pivots (rows, columns) of a tall panel: eliminate a few candidate rows at a time (those
    with a nonzero residual in a column without pivot), then reduce the whole panel by them
    with one product.  For a dense panel one round finds all pivots, so the unblocked work is
    (2 block) x block instead of rows x block."""
    R = panel.copy()
    width = R.shape[1]
    rows: list[int] = []
    cols: list[int] = []
    alive = np.ones(R.shape[0], dtype=bool)
    while len(cols) < width:
        free = np.setdiff1d(np.arange(width), cols)
        cand = np.flatnonzero(alive & np.any(R[:, free] != 0, axis=1))[: 2 * width]
        if len(cand) == 0:
            break
        r_loc, c_loc = _unblocked_pivots(R[np.ix_(cand, free)], p)
        new_rows = [int(cand[r]) for r in r_loc]
        new_cols = [int(free[c]) for c in c_loc]
        W = _solve_small(R[np.ix_(new_rows, new_cols)], R[new_rows], p)
        alive[new_rows] = False
        rest = np.flatnonzero(alive)
        R[rest] = np.mod(R[rest] - R[np.ix_(rest, new_cols)] @ W, p)
        rows.extend(new_rows)
        cols.extend(new_cols)
    return rows, cols


def _solve_small(S: np.ndarray, B: np.ndarray, p: int) -> np.ndarray:
    """S^-1 B mod p for an invertible k x k S (k <= block): Gauss-Jordan on [S | I], then one
    product."""
    k = S.shape[0]
    M = np.concatenate([S, np.eye(k)], axis=1)
    for c in range(k):
        r = c + int(np.flatnonzero(M[c:, c] != 0)[0])
        if r != c:
            M[[c, r]] = M[[r, c]]
        M[c] = np.mod(M[c] * pow(int(M[c, c]), p - 2, p), p)
        col = M[:, c].copy()
        col[c] = 0
        nz = np.flatnonzero(col)
        if len(nz):
            M[nz] = np.mod(M[nz] - np.outer(col[nz], M[c]), p)
    return np.mod(M[:, k:] @ B, p)


def echelon(A: np.ndarray, p: int, block: int = 128) -> Echelon:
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


def rank(A: np.ndarray, p: int) -> int:
    """The rank of an integer matrix modulo p (eliminating along the shorter side)."""
    A = np.asarray(A)
    if A.size == 0:
        return 0
    return echelon(A.T if A.shape[0] < A.shape[1] else A, p).rank
