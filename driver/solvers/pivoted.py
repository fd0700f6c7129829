"""Basis selection by QR with column pivoting, for templates of the null-space formulation
(Byröd, Josephson and Åström, "Fast and stable polynomial equation solving and its application to
computer vision", IJCV 2009), batched.

The template's columns split into the permissible monomials P (those whose product with the
action variable g_a is again a column), the reducible ones R' = g_a P minus P, and the
excessive ones E' (all others).  Per instance, one QR of the template with its columns in the
order E' | R' | P eliminates E' and R'; what is left on P has rank |P| - |B|, and a QR with
column pivoting of it picks the |B| basis monomials among P as the best-conditioned
complement of the pivot columns, instead of the standard monomials of a Gröbner basis over a
prime field that the exported basis is.  Then every monomial of P, and through the eliminated
rows every one of R', is a linear combination of the basis; the action matrix of g_a follows
(g_a b is in P or R' for b in P), its eigenvectors are the basis at the roots, and 1, g_1..g_s
(all in P) are read off the combinations.  The roots are refined and judged as the standard
basis's (:mod:`driver.solvers.numeric`).

Why: the standard basis of a large template is ill-conditioned in floating point; the choice
among a larger set, per instance, is the published remedy (measurements: README, "Basis
selection by column-pivoted QR").
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg

from . import numeric
from .template import ProblemTemplate

#: the basis "auto" selects the pivoted basis for null-space templates with more columns than
#: this, the standard one below (our threshold: it helped λ1+E+fλ2's 666 columns much, the
#: templates of up to 361 columns little or not at all)
PIVOTED_COLUMNS = 500


@dataclass(frozen=True, eq=False)
class Permissible:
    """The column split E' | R' | P of a template, as indices into its columns E | R | B."""
    order: np.ndarray           # E', then R', then P
    n_e: int
    n_r: int
    n_p: int
    action_in_p: np.ndarray     # per monomial q of P: is g_a q in P (else in R')
    action_pos: np.ndarray      # its position in P or in R'
    gamma_pos: np.ndarray       # positions of 1, g_1, ..., g_s in P


@lru_cache(maxsize=32)
def permissible(tpl: ProblemTemplate) -> Permissible:
    """The permissible monomials of a template of the null-space formulation."""
    if tpl.reduced is not None:
        raise ValueError(f"{tpl.descriptor}: the pivoted basis is for templates of the null-space formulation")
    cols = tpl.columns
    idx = {c: j for j, c in enumerate(cols)}
    a = tpl.action - 1

    def times_a(m: tuple[int, ...]) -> tuple[int, ...]:
        return tuple(x + (i == a) for i, x in enumerate(m))
    P = [j for j, c in enumerate(cols) if times_a(c) in idx]
    in_p = set(P)
    Rp = sorted({idx[times_a(cols[j])] for j in P} - in_p)
    in_r = set(Rp)
    Ep = [j for j in range(len(cols)) if j not in in_p and j not in in_r]
    pos_p = {j: q for q, j in enumerate(P)}
    pos_r = {j: q for q, j in enumerate(Rp)}
    targets = [idx[times_a(cols[j])] for j in P]
    s = tpl.s
    gamma = [pos_p[idx[tuple(int(i == k) for i in range(s))]] for k in range(-1, s)]
    return Permissible(order=np.array(Ep + Rp + P, dtype=np.int64), n_e=len(Ep), n_r=len(Rp), n_p=len(P),
                       action_in_p=np.array([t in pos_p for t in targets]),
                       action_pos=np.array([pos_p.get(t, pos_r.get(t, -1)) for t in targets], dtype=np.int64),
                       gamma_pos=np.array(gamma, dtype=np.int64))


def _combinations(S: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """For S (|P| x |P|) of rank |P| - size: the basis (positions in P, chosen by the column
    pivoting) and X (|P| x size) with p = X b for the monomials p of P and b of the basis."""
    T, piv = scipy.linalg.qr(S, mode="r", pivoting=True, check_finite=False)
    r = S.shape[1] - size
    d = np.abs(np.diag(T)[:r])
    if not (np.all(np.isfinite(T)) and d.size and d.min() > 0.0):
        raise np.linalg.LinAlgError("the permissible block has rank below |P| - |B|")
    X = np.zeros((S.shape[1], size))
    X[piv[r:]] = np.eye(size)
    X[piv[:r]] = -scipy.linalg.solve_triangular(T[:r, :r], T[:r, r:], check_finite=False)
    return piv[r:], X


def eigen_stage(tpl: ProblemTemplate, N: np.ndarray, polys: list[np.ndarray]) -> np.ndarray:
    """The roots gamma (B, |B|, s), as :func:`driver.solvers.numeric.eigen_stage` but with the basis
    chosen per instance by column pivoting.  Raises LinAlgError where some instance's template is
    singular (numeric.chunked then solves the chunk one by one)."""
    pm = permissible(tpl)
    A = numeric.filled(tpl, polys)[:, :, pm.order]
    nb, size = A.shape[0], len(tpl.basis)
    ne, nr, npp = pm.n_e, pm.n_r, pm.n_p
    Rf = np.linalg.qr(A, mode="r")                         # (B, min(rows, cols), cols)
    S = np.zeros((nb, npp, npp))
    lower = Rf[:, ne + nr:, ne + nr:]
    S[:, :lower.shape[1]] = lower[:, :npp]
    M = np.empty((nb, size, size))
    XP = np.empty((nb, npp, size))
    XR = np.empty((nb, nr, size))
    for b in range(nb):
        basis, X = _combinations(S[b], size)
        XP[b] = X
        XR[b] = -np.linalg.solve(Rf[b, ne:ne + nr, ne:ne + nr], Rf[b, ne:ne + nr, ne + nr:] @ X)
        inp, pos = pm.action_in_p[basis], pm.action_pos[basis]
        M[b] = np.where(inp[:, None], X[np.where(inp, pos, 0)], XR[b][np.where(inp, 0, pos)])
    if not np.all(np.isfinite(M)):
        raise np.linalg.LinAlgError("a singular elimination block")
    _, V = np.linalg.eig(M)                                # M b(root) = g_a(root) b(root)
    G = XP[:, pm.gamma_pos, :] @ V                         # 1, g_1..g_s at each root
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.swapaxes(G[:, 1:, :] / G[:, :1, :], 1, 2)
