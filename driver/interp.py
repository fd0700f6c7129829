"""Multigraded interpolation over ZZ/p: the ideal of a variety known through sampled points,
one multidegree at a time.

The ring has blocks of variables; block b has s_b variables, all of degree e_b (a unit vector of
Z^k).  For a multidegree d, the monomials of degree d are the products of one monomial of
degree d_b from each block, and the evaluation matrix E_d (points x monomials) is the row-wise
Kronecker (Khatri-Rao) product of the blocks' Veronese matrices.  Then

* dim J_d = #monomials - rank E_d, when the points are Zariski dense (a parametrization at
  random parameters) and ``margin`` of them beyond the rank add nothing to it: generic points
  impose independent conditions up to HF(d) = rank, so the rank is probabilistic (it stops
  short of HF(d) only if ``margin`` random points fall into a proper subvariety).  The points
  are taken adaptively (512, doubled while the rank keeps up): the pieces have far smaller rank
  than size (n = 4, d = (1,...,1): rank 925 of 6561 monomials), so the elimination runs on a
  matrix barely taller than its rank;
* the number of minimal generators in degree d is dim J_d - dim (R_1 J)_d, where
  (R_1 J)_d = sum over blocks b and variables x of b of x * J_(d - e_b), spanned by the shifted
  kernel vectors of the pieces below d.

The rank of that spanning set (for n = 4 and d = (1,...,1): 48 000 rows over 6561 monomials, eight
minutes by dense elimination) is found in two parts (``shift_rank``).  The kernel of each piece
is in reduced echelon form for the lex order, so every basis vector f has a leading monomial
LM(f) and is zero beyond it; x * f has leading monomial x * LM(f) (lex is a monomial order).
Shifted vectors with distinct leading monomials are independent and triangular: one per leading
monomial gives L independent rows T.  The rest of the rank, rank(S) - L <= dim J_d - L (a few
here: 9 for that piece), is the rank of S modulo T, found from r = dim J_d - L + margin random
combinations of all the rows of S: reduced by T (triangular, block by block), their rank is
rank(S mod T) unless a random r x rank matrix over ZZ/p loses rank, probability about p^-margin.
The random combinations are formed block of rows by block of rows (R_s K_s for each shifted
kernel), never S itself.  For that piece: 0.6 s instead of 493 s.

Many classes at once (``leads``, ``generators(..., incremental=True)``): the leading monomials of
every piece are found degree by degree, and a piece whose evaluation matrix has full rank on the
monomials that are not shifted leading monomials from below is settled without elimination (no
new leading monomial, hence no minimal generator; the argument is in ``leads``).  For n = 5 in
total degree 9 every one of the 116 classes is settled so, in about 6 minutes for all of them.

This is evidence, not proof: one random point set over one prime, and only the degrees examined.
Why by hand: no package computes graded pieces of an ideal from points (M2's ``points`` works
with the ideal of finitely many points, not with a variety sampled through a parametrization).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from functools import lru_cache
from math import comb, factorial, prod
from typing import Callable, Sequence

import numpy as np

from . import modp

#: the smallest prime accepted for sampling (with p = 32003 the default margin of 20 extra points
#: has never shown a rank drop here; below ~1000 the parametrizations hit degenerate points)
MIN_PRIME = 1009

#: the first number of points tried per multidegree (doubled while the rank keeps up)
START_POINTS = 512

#: a sampler returns ``count`` points as one (count, s_b) array per block, entries in [0, p)
Sampler = Callable[[int, np.random.Generator], list[np.ndarray]]


@lru_cache(maxsize=None)
def exponents(s: int, k: int) -> tuple[tuple[int, ...], ...]:
    """The exponent vectors of the monomials of degree k in s variables (lex, x_0 first)."""
    if s == 1:
        return ((k,),)
    return tuple((a,) + rest for a in range(k, -1, -1) for rest in exponents(s - 1, k - a))


def veronese(X: np.ndarray, k: int, p: int) -> np.ndarray:
    """The values of the degree-k monomials at the rows of X (count x s), modulo p."""
    X = np.asarray(X, dtype=np.int64) % p
    powers = [np.ones_like(X)]
    for _ in range(k):
        powers.append(powers[-1] * X % p)
    cols = []
    for e in exponents(X.shape[1], k):
        c = np.ones(X.shape[0], dtype=np.int64)
        for i, a in enumerate(e):
            if a:
                c = c * powers[a][:, i] % p
        cols.append(c)
    return np.stack(cols, axis=1)


def evaluation_matrix(points: Sequence[np.ndarray], d: Sequence[int], p: int) -> np.ndarray:
    """E_d: the rows are the points, the columns the monomials of degree d in the block order
    (the last block varies fastest)."""
    E = np.ones((points[0].shape[0], 1), dtype=np.int64)
    for X, k in zip(points, d):
        V = veronese(X, k, p)
        E = (E[:, :, None] * V[:, None, :] % p).reshape(E.shape[0], -1)
    return E


@dataclass
class Interpolation:
    """The graded pieces of the ideal of the variety sampled by ``sample``.

    ``block_sizes``: variables per block; ``p``: the prime; ``margin``: extra points beyond the
    number of monomials; ``max_entries``: the largest evaluation matrix (points x monomials)
    computed, beyond which a degree is refused (``TooLarge``) instead of exhausting memory.
    """

    sample: Sampler
    block_sizes: tuple[int, ...]
    p: int
    seed: int = 1
    margin: int = 20
    max_entries: int = 60_000_000
    _kernels: dict[tuple[int, ...], np.ndarray] = field(default_factory=dict, repr=False)
    _lead_cols: dict[tuple[int, ...], np.ndarray] = field(default_factory=dict, repr=False)
    _orders: dict[tuple[int, ...], np.ndarray] = field(default_factory=dict, repr=False)
    _points_used: dict[tuple[int, ...], int] = field(default_factory=dict, repr=False)
    _hf: dict[tuple[int, ...], int] = field(default_factory=dict, repr=False)
    _pool: list[np.ndarray] | None = field(default=None, repr=False)
    _leads: dict[tuple[int, ...], np.ndarray] = field(default_factory=dict, repr=False)
    _certified: set[tuple[int, ...]] = field(default_factory=set, repr=False)

    def __post_init__(self) -> None:
        modp._check_prime(self.p)
        if self.p < MIN_PRIME:
            raise ValueError(f"interp: the prime {self.p} is too small for the sampling: random points over "
                             f"ZZ/p find the rank only with probability about 1 - (degree)/p; expected p >= {MIN_PRIME}")
        if self.margin < 1:
            raise ValueError(f"interp: the margin of extra points must be positive, got {self.margin}")
        self._rng = np.random.default_rng(self.seed)

    def monomial_count(self, d: Sequence[int]) -> int:
        return prod(comb(k + s - 1, s - 1) for k, s in zip(d, self.block_sizes))

    def _check_degree(self, d: Sequence[int]) -> tuple[int, ...]:
        d = tuple(int(x) for x in d)
        if len(d) != len(self.block_sizes):
            raise ValueError(f"interp: expected a multidegree with {len(self.block_sizes)} entries, got {list(d)}")
        if any(x < 0 for x in d):
            raise ValueError(f"interp: the multidegree {list(d)} has negative entries")
        return d

    def points(self, count: int) -> list[np.ndarray]:
        """The first ``count`` points of one growing sample (every degree uses the same points)."""
        have = 0 if self._pool is None else self._pool[0].shape[0]
        if count > have:
            new = self.sample(count - have + 256, self._rng)
            self._pool = new if self._pool is None else [np.concatenate([a, b]) for a, b in zip(self._pool, new)]
        assert self._pool is not None
        return [a[:count] for a in self._pool]

    def monomials(self, d: Sequence[int]) -> list[tuple[int, ...]]:
        """The exponent vectors (all variables, block after block) of the columns of E_d."""
        return [sum(c, ()) for c in itertools.product(*(exponents(s, k) for s, k in zip(self.block_sizes, d)))]

    def kernel(self, d: Sequence[int]) -> np.ndarray:
        """A basis of J_d: rows of coefficients over the monomials of degree d.  The elimination
        runs with the columns in increasing lex order, so that the free columns are the leading
        monomials of J_d (used by ``shift_rank``): a kernel vector of the reduced echelon form is nonzero
        only at its free column and at pivots to the left of it."""
        d = self._check_degree(d)
        if d not in self._kernels:
            m = self.monomial_count(d)
            ech = self._echelon(d)
            order = self._lex_order(d)
            Kp = ech.kernel()
            # stored compactly (a degree-8 kernel of n = 5 is 5600 x 6561): entries are < p
            K = np.zeros(Kp.shape, dtype=np.uint16 if self.p < 1 << 16 else np.int32)
            K[:, order] = Kp
            # the kernel vector of a free column is zero beyond it (reduced echelon form)
            lead = order[np.setdiff1d(np.arange(m), ech.pivots)]
            self._kernels[d] = K
            self._lead_cols[d] = lead
        return self._kernels[d]

    def _lex_order(self, d: tuple[int, ...]) -> np.ndarray:
        """The columns of E_d (monomials of degree d) in increasing lex order."""
        if d not in self._orders:
            mons = self.monomials(d)
            self._orders[d] = np.array(sorted(range(len(mons)), key=mons.__getitem__), dtype=np.int64)
        return self._orders[d]

    def _echelon(self, d: tuple[int, ...]) -> modp.Echelon:
        """The reduced echelon form of E_d with its columns in lex order."""
        m = self.monomial_count(d)
        order = self._lex_order(d)
        # Points until margin of them add nothing: rank E_N = min(N, HF(d)) for generic
        # points, and a rank that stops growing before HF(d) needs margin points in a proper
        # subvariety.  First guess: twice the largest HF(d - e_b) known (HF grows by less
        # than that factor here), else START_POINTS; doubled while the rank keeps up; at most
        # #monomials + margin points.
        below = [self._hf[e] for e in (tuple(x - (i == b) for i, x in enumerate(d)) for b in range(len(d)))
                 if e in self._hf]
        count = min(m, self._hf[d] if d in self._hf else 2 * max(below) if below else START_POINTS) + self.margin
        while True:
            if count * m > self.max_entries:
                raise TooLarge(d, count, m)
            ech = modp.echelon(evaluation_matrix(self.points(count), d, self.p)[:, order], self.p)
            if ech.rank <= count - self.margin:
                break
            count = min(2 * count, m + self.margin)
        self._points_used[d] = count
        self._hf[d] = ech.rank
        return ech

    def points_used(self, d: Sequence[int]) -> int | None:
        """How many sampled points the rank of E_d was found from (None if not computed)."""
        return self._points_used.get(self._check_degree(d))

    def forget_below(self, total: int) -> None:
        """Drop the kernels of total degree below ``total`` (the generators in degree t need the
        pieces of degree t - 1 only), so that a sweep by increasing degree keeps two degrees."""
        for cache in (self._kernels, self._lead_cols):
            for d in [d for d in cache if sum(d) < total]:
                del cache[d]

    def _sub_evaluation(self, d: tuple[int, ...], cols: np.ndarray, count: int) -> np.ndarray:
        """The columns ``cols`` of E_d at the first ``count`` points, without forming E_d."""
        shape = [comb(k + s - 1, s - 1) for k, s in zip(d, self.block_sizes)]
        E = np.ones((count, len(cols)), dtype=np.int64)
        for X, k, ib in zip(self.points(count), d, np.unravel_index(cols, shape)):
            E = E * veronese(X, k, self.p)[:, ib] % self.p
        return E

    def leads(self, d: Sequence[int]) -> np.ndarray:
        """The leading monomials (lex) of J_d, as columns of E_d, found degree by degree.

        Lambda = the union over blocks b and variables x of b of x * LM(J_(d - e_b)) lies in
        LM(J_d) (LM(x f) = x LM(f)).  If the evaluation matrix restricted to the other columns C
        has full column rank |C|, no nonzero polynomial supported on C vanishes at the sampled
        points, so none lies in J_d (which vanishes on them): the coefficients at Lambda
        determine an element of J_d, dim J_d <= |Lambda|, hence LM(J_d) = Lambda, dim J_d =
        |Lambda|, and (R_1 J)_d, which holds elements with every leading monomial of Lambda, is
        all of J_d: no minimal generator in degree d.  That check is exact, whatever the points
        (a rank at points of V can only underestimate HF(d)), given the leading monomials below;
        it is a |C| + margin by |C| rank instead of the (HF + margin) x #monomials elimination
        (n = 5, d = (1,...,1,0): 1511 x 1491 instead of 1511 x 19683).  Where it fails (a new
        leading monomial: a minimal generator or a new Groebner basis element), the piece is
        eliminated as in ``kernel``.  Needs the leading monomials of every piece below d, so it
        pays when many classes share them (one job per number of cameras and total degree:
        ``rm_classes``); ``certified`` tells which pieces the check settled."""
        d = self._check_degree(d)
        if d in self._leads:
            return self._leads[d]
        # the pieces below first, by increasing total degree (no deep recursion)
        todo, seen = [d], {d}
        for e in todo:
            for b in range(len(e)):
                if e[b]:
                    below = tuple(x - (i == b) for i, x in enumerate(e))
                    if below not in self._leads and below not in seen:
                        seen.add(below)
                        todo.append(below)
        for e in sorted(todo, key=sum):
            self._leads[e] = self._new_leads(e)
        return self._leads[d]

    def _new_leads(self, d: tuple[int, ...]) -> np.ndarray:
        m = self.monomial_count(d)
        shifted = [np.zeros(0, dtype=np.int64)]
        for b in range(len(d)):
            if d[b] == 0:
                continue
            below = tuple(x - (i == b) for i, x in enumerate(d))
            lb = self._leads[below]
            if lb.size:
                shifted += [self._shift_columns(d, b, j)[lb] for j in range(self.block_sizes[b])]
        lam = np.unique(np.concatenate(shifted))
        C = np.setdiff1d(np.arange(m), lam, assume_unique=True)
        count = C.size + self.margin
        if count * C.size > self.max_entries:
            raise TooLarge(d, count, C.size)
        if C.size == 0 or modp.rank(self._sub_evaluation(d, C, count), self.p) == C.size:
            self._hf[d] = int(C.size)
            self._certified.add(d)
            return lam
        ech = self._echelon(d)
        return np.sort(self._lex_order(d)[np.setdiff1d(np.arange(m), ech.pivots)])

    def pieces(self) -> dict[str, int]:
        """How many pieces ``leads`` has settled: by the full-rank check, and by elimination."""
        return {"certified": len(self._certified), "eliminated": len(self._leads) - len(self._certified)}

    def certified(self, d: Sequence[int]) -> bool:
        """Whether ``leads`` settled d by the full-rank check (no elimination of the piece)."""
        return self._check_degree(d) in self._certified

    def lex_rank(self, d: Sequence[int]) -> np.ndarray:
        """The position of each column of E_d (monomial of degree d) in the lex order."""
        order = self._lex_order(self._check_degree(d))
        r = np.empty(len(order), dtype=np.int64)
        r[order] = np.arange(len(order))
        return r

    def dim(self, d: Sequence[int]) -> int:
        """dim J_d (from the rank alone when the kernel has not been needed)."""
        d = self._check_degree(d)
        if d not in self._hf:
            self._echelon(d)
        return self.monomial_count(d) - self._hf[d]

    def _shift_columns(self, d: tuple[int, ...], b: int, j: int) -> np.ndarray:
        """The column of x * m in E_d for each column m of E_(d - e_b), x the j-th variable of block b."""
        below = tuple(x - (i == b) for i, x in enumerate(d))
        s = self.block_sizes[b]
        shape_below = [comb(k + t - 1, t - 1) for k, t in zip(below, self.block_sizes)]
        shape = [comb(k + t - 1, t - 1) for k, t in zip(d, self.block_sizes)]
        index = {e: i for i, e in enumerate(exponents(s, d[b]))}
        idx = np.array(np.unravel_index(np.arange(prod(shape_below)), shape_below))
        step = np.array([index[tuple(a + (t == j) for t, a in enumerate(e))] for e in exponents(s, below[b])])
        idx[b] = step[idx[b]]
        return np.ravel_multi_index(tuple(idx), shape)

    def _spanning_sources(self, d: tuple[int, ...], modulo: "Interpolation | None"
                          ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """The spanning set of (R_1 J)_d (+ I_d) as sources (K, columns, lead columns): the rows of
        K placed at ``columns`` of E_d, their leading monomials at ``lead columns``."""
        sources = []
        if modulo is not None:
            K = modulo.kernel(d)
            sources.append((K, np.arange(K.shape[1]), modulo._lead_cols[d]))
        for b in range(len(d)):
            if d[b] == 0:
                continue
            below = tuple(x - (i == b) for i, x in enumerate(d))
            K = self.kernel(below)
            if K.shape[0] == 0:
                continue
            for j in range(self.block_sizes[b]):
                cols = self._shift_columns(d, b, j)
                sources.append((K, cols, cols[self._lead_cols[below]]))
        return sources

    def shift_rank(self, d: Sequence[int], modulo: "Interpolation | None" = None, dense: bool = False) -> int:
        """dim (R_1 J)_d (+ I_d with ``modulo``): the leading-monomial rows plus a randomized rank
        of the rest (module docstring); ``dense=True``: the rank of the whole spanning set by
        elimination (the reference the tests compare with)."""
        d = self._check_degree(d)
        m = self.monomial_count(d)
        sources = self._spanning_sources(d, modulo)
        if not sources:
            return 0
        if dense:
            S = np.zeros((sum(K.shape[0] for K, _, _ in sources), m), dtype=np.int64)
            row = 0
            for K, cols, _ in sources:
                S[row:row + K.shape[0], cols] = K
                row += K.shape[0]
            return modp.rank(S, self.p)
        p = self.p
        lex = self.lex_rank(d)
        # one row per distinct leading monomial: (lex rank of the lead, source, row)
        taken: dict[int, tuple[int, int]] = {}
        for s_i, (_, _, leads) in enumerate(sources):
            for r_i, c in enumerate(leads.tolist()):
                taken.setdefault(c, (s_i, r_i))
        L = len(taken)
        top = self.dim(d)          # the rank is at most dim J_d (I_d and (R_1 J)_d lie in J_d)
        if L >= top:
            return L
        r = top - L + self.margin
        rng = np.random.default_rng((self.seed, *d))
        W = np.zeros((r, m), dtype=np.float64)
        for K, cols, _ in sources:
            W[:, cols] += modp.matmul(rng.integers(0, p, (r, K.shape[0])), K, p)
        W = np.mod(W, p)
        # reduce W by the triangular rows, largest leading monomial first, 256 at a time
        leads = sorted(taken, key=lambda c: -lex[c])
        for k0 in range(0, L, 256):
            block = leads[k0:k0 + 256]
            T = np.zeros((len(block), m), dtype=np.float64)
            for t_i, c in enumerate(block):
                s_i, r_i = taken[c]
                K, cols, _ = sources[s_i]
                T[t_i, cols] = K[r_i]
            # T[:, block] is unit upper triangular: row t is 1 at its lead block[t] and zero at
            # every larger monomial, which includes block[:t]
            C = modp.matmul(W[:, block], modp.inverse(T[:, block], p), p)
            W = np.mod(W - modp.matmul(C, T, p), p)
        return L + modp.rank(np.round(W).astype(np.int64), p)

    def generators(self, d: Sequence[int], modulo: "Interpolation | None" = None, dense: bool = False,
                   incremental: bool = False) -> int:
        """The number of minimal generators of J in degree d: dim J_d - dim (R_1 J)_d; with
        ``modulo`` an interpolation of a smaller ideal I (same blocks), the generators of J
        beyond I: dim J_d - dim (I_d + (R_1 J)_d).  ``incremental=True``: first the check of
        ``leads`` (0 when it settles d), else as without it."""
        d = self._check_degree(d)
        if modulo is not None and modulo.block_sizes != self.block_sizes:
            raise ValueError("interp: the ideal taken modulo must live in the same ring (blocks)")
        if incremental and modulo is None and not dense:
            self.leads(d)
            if d in self._certified:
                return 0
        top = self.dim(d)
        if top == 0:
            return 0
        return top - self.shift_rank(d, modulo, dense)


class TooLarge(Exception):
    """A multidegree whose evaluation matrix exceeds the memory cap."""

    def __init__(self, d: tuple[int, ...], rows: int, cols: int) -> None:
        super().__init__(f"interp: multidegree {list(d)} needs a {rows} x {cols} evaluation matrix "
                         f"({rows * cols * 8 / 1e9:.1f} GB), over the cap")
        self.degree, self.rows, self.cols = d, rows, cols


def multidegrees(k: int, total: int) -> list[tuple[int, ...]]:
    """All multidegrees in N^k of total degree ``total``."""
    return [tuple(b - a - 1 for a, b in zip((-1,) + c, c + (total + k - 1,)))
            for c in itertools.combinations(range(total + k - 1), k - 1)]


def generator_counts(interp: Interpolation, max_total: int, min_total: int = 1,
                     modulo: Interpolation | None = None) -> tuple[dict[tuple[int, ...], int], list[TooLarge]]:
    """The nonzero numbers of minimal generators per multidegree, total degree min..max (of
    the generators beyond the ideal ``modulo``, when given), and the multidegrees skipped
    because their matrices exceed the memory cap."""
    k = len(interp.block_sizes)
    counts: dict[tuple[int, ...], int] = {}
    skipped: list[TooLarge] = []
    for t in range(min_total, max_total + 1):
        interp.forget_below(t - 1)
        if modulo is not None:
            modulo.forget_below(t)
        for d in multidegrees(k, t):
            try:
                g = interp.generators(d, modulo)
            except TooLarge as exc:
                skipped.append(exc)
                continue
            if g:
                counts[d] = g
    return counts, skipped
