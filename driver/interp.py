"""Multigraded interpolation over ZZ/p: the ideal of a variety known through sampled points,
one multidegree at a time.

The ring has blocks of variables; block b has s_b variables, all of degree e_b (a unit vector of
Z^k).  For a multidegree d, the monomials of degree d are the products of one monomial of
degree d_b from each block, and the evaluation matrix E_d (points x monomials) is the row-wise
Kronecker (Khatri-Rao) product of the blocks' Veronese matrices.  Then

* dim J_d = #monomials - rank E_d, when the points are Zariski dense (a parametrization at
  random parameters) and there are at least #monomials + ``margin`` of them: the rank is
  probabilistic (a rank drop needs every maximal minor to vanish at the sampled points);
* the number of minimal generators in degree d is dim J_d - dim (R_1 J)_d, where
  (R_1 J)_d = sum over blocks b and variables x of b of x * J_(d - e_b), spanned by the shifted
  kernel vectors of the pieces below d.

This is evidence, not proof: one random point set over one prime, and only the degrees examined.
Why by hand: no package computes graded pieces of an ideal from points (M2's ``points`` works
with the ideal of finitely many points, not with a variety sampled through a parametrization).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from functools import lru_cache
from math import comb, prod
from typing import Callable, Sequence

import numpy as np

from . import modp

#: the smallest prime accepted for sampling (with p = 32003 the default margin of 20 extra points
#: has never shown a rank drop here; below ~1000 the parametrizations hit degenerate points)
MIN_PRIME = 1009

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
    _leading: dict[tuple[int, ...], set[tuple[int, ...]]] = field(default_factory=dict, repr=False)
    _pool: list[np.ndarray] | None = field(default=None, repr=False)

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
        monomials of J_d (``leading``): a kernel vector of the reduced echelon form is nonzero
        only at its free column and at pivots to the left of it."""
        d = self._check_degree(d)
        if d not in self._kernels:
            m = self.monomial_count(d)
            count = m + self.margin
            if count * m > self.max_entries:
                raise TooLarge(d, count, m)
            mons = self.monomials(d)
            order = np.array(sorted(range(m), key=mons.__getitem__), dtype=np.int64)
            E = evaluation_matrix(self.points(count), d, self.p)
            Kp = modp.echelon(E[:, order], self.p).kernel()
            K = np.zeros_like(Kp)
            K[:, order] = Kp
            self._kernels[d] = K
            self._leading[d] = {mons[order[int(np.flatnonzero(row)[-1])]] for row in Kp}
        return self._kernels[d]

    def leading(self, d: Sequence[int]) -> set[tuple[int, ...]]:
        """The leading monomials of J_d in the lex order (exponent vectors over all variables)."""
        d = self._check_degree(d)
        self.kernel(d)
        return self._leading[d]

    def dim(self, d: Sequence[int]) -> int:
        """dim J_d."""
        return int(self.kernel(d).shape[0])

    def _shifted(self, d: tuple[int, ...], b: int) -> np.ndarray:
        """x * J_(d - e_b) for the variables x of block b, as rows over the monomials of degree d."""
        below = tuple(x - (i == b) for i, x in enumerate(d))
        K = self.kernel(below)
        if K.shape[0] == 0:
            return np.zeros((0, self.monomial_count(d)), dtype=np.int64)
        s = self.block_sizes[b]
        shape_below = [comb(k + t - 1, t - 1) for k, t in zip(below, self.block_sizes)]
        shape = [comb(k + t - 1, t - 1) for k, t in zip(d, self.block_sizes)]
        index = {e: i for i, e in enumerate(exponents(s, d[b]))}
        idx = np.array(np.unravel_index(np.arange(K.shape[1]), shape_below))
        out = []
        for j in range(s):
            step = np.array([index[tuple(a + (t == j) for t, a in enumerate(e))]
                             for e in exponents(s, below[b])])
            moved = idx.copy()
            moved[b] = step[idx[b]]
            cols = np.ravel_multi_index(tuple(moved), shape)
            S = np.zeros((K.shape[0], prod(shape)), dtype=np.int64)
            S[:, cols] = K
            out.append(S)
        return np.concatenate(out, axis=0)

    def generators(self, d: Sequence[int], modulo: "Interpolation | None" = None) -> int:
        """The number of minimal generators of J in degree d: dim J_d - dim (R_1 J)_d; with
        ``modulo`` an interpolation of a smaller ideal I (same blocks), the generators of J
        beyond I: dim J_d - dim (I_d + (R_1 J)_d)."""
        d = self._check_degree(d)
        if modulo is not None and modulo.block_sizes != self.block_sizes:
            raise ValueError("interp: the ideal taken modulo must live in the same ring (blocks)")
        top = self.dim(d)
        if top == 0:
            return 0
        # Shortcut: the leading monomials x * LM(f) of the rows are leading monomials of (R_1 J)_d,
        # so dim (R_1 J)_d >= their number; when that number is dim J_d there is no generator.
        leads: set[tuple[int, ...]] = set(modulo.leading(d)) if modulo is not None else set()
        offsets = np.cumsum((0,) + self.block_sizes)
        for b in range(len(d)):
            if d[b] > 0:
                below = tuple(x - (i == b) for i, x in enumerate(d))
                for lm in self.leading(below):
                    for j in range(offsets[b], offsets[b + 1]):
                        leads.add(lm[:j] + (lm[j] + 1,) + lm[j + 1:])
        if len(leads) == top:
            return 0
        parts = [self._shifted(d, b) for b in range(len(d)) if d[b] > 0]
        if modulo is not None:
            parts.append(modulo.kernel(d))
        parts = [P for P in parts if P.shape[0]]
        if not parts:
            return top
        return top - modp.rank(np.concatenate(parts, axis=0), self.p)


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


def support_classes(n: int, total: int) -> list[tuple[tuple[int, ...], int]]:
    """Multidegrees (a_1..a_n | b_1..b_n) of total degree ``total`` that involve every camera
    (a_i + b_i > 0), up to permuting the cameras and swapping u and v: (representative, orbit
    size), the representative the lexicographically largest member.

    Why these suffice: a multidegree not involving camera i only involves the variables of the
    other cameras, and J_A restricted to them is J of the other cameras (the projection of the
    rigid multiview variety forgetting camera i is the rigid multiview variety of the others), so
    its generators are those of fewer cameras.  For generic cameras the counts are constant on
    the orbits of S_n (relabelling cameras) x Z/2 (swapping X and Y, which fixes the constraint),
    so one representative per orbit is computed."""
    reps: dict[tuple[int, ...], int] = {}
    for d in multidegrees(2 * n, total):
        a, b = d[:n], d[n:]
        if any(a[i] + b[i] == 0 for i in range(n)):
            continue
        rep = max(tuple(x[i] for i in perm) + tuple(y[i] for i in perm)
                  for perm in itertools.permutations(range(n)) for x, y in ((a, b), (b, a)))
        reps[rep] = reps.get(rep, 0) + 1
    return sorted(reps.items(), reverse=True)


# -- samplers -------------------------------------------------------------------------------

def _sphere_pairs(count: int, rng: np.random.Generator, p: int) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (X, Y) in affine 3-space (homogenized) with |X - Y|^2 = 1 over ZZ/p, through the
    rational parametrization w = (2s, 2t, s^2 + t^2 - 1) / (s^2 + t^2 + 1) of the unit sphere;
    Y is scaled by q = s^2 + t^2 + 1 (no division).  Parameters with q = 0 are redrawn."""
    X = np.concatenate([rng.integers(0, p, (count, 3)), np.ones((count, 1), dtype=np.int64)], axis=1)
    s, t = rng.integers(0, p, count), rng.integers(0, p, count)
    q = (s * s + t * t + 1) % p
    while np.any(q == 0):
        bad = q == 0
        s[bad], t[bad] = rng.integers(0, p, int(bad.sum())), rng.integers(0, p, int(bad.sum()))
        q = (s * s + t * t + 1) % p
    w = np.stack([2 * s, 2 * t, s * s + t * t - 1], axis=1) % p
    Y = np.concatenate([(q[:, None] * X[:, :3] + w) % p, q[:, None]], axis=1)
    return X, Y


def _check_cameras(cameras: Sequence[np.ndarray], p: int) -> list[np.ndarray]:
    out = []
    for i, A in enumerate(cameras):
        A = np.asarray(A, dtype=np.int64) % p
        if A.shape != (3, 4):
            raise ValueError(f"interp: camera {i + 1} is not 3 x 4: shape {A.shape}")
        if modp.rank(A, p) != 3:
            raise ValueError(f"interp: camera {i + 1} does not have rank 3 modulo {p}")
        out.append(A)
    return out


def rigid_sampler(cameras: Sequence[np.ndarray], p: int, rigid: bool = True) -> Sampler:
    """Points (u_1..u_n, v_1..v_n) of the rigid multiview variety (|X - Y| = 1), or of
    V_A x V_A with ``rigid=False`` (X and Y independent)."""
    A = _check_cameras(cameras, p)

    def sample(count: int, rng: np.random.Generator) -> list[np.ndarray]:
        if rigid:
            X, Y = _sphere_pairs(count, rng, p)
        else:
            X, _ = _sphere_pairs(count, rng, p)
            Y, _ = _sphere_pairs(count, rng, p)
        return [X @ a.T % p for a in A] + [Y @ a.T % p for a in A]
    return sample


#: the coordinates a_00, a_11, a_22, a_01, a_02, a_12 of Sym_2(P^2) (Example 14)
SYM2_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def sym2(u: np.ndarray, v: np.ndarray, p: int) -> np.ndarray:
    """Example 14's quotient map (u, v) -> a: a_jj = 2 u_j v_j, a_jk = u_k v_j + u_j v_k."""
    return np.stack([(u[:, j] * v[:, k] + u[:, k] * v[:, j]) % p for j, k in SYM2_PAIRS], axis=1)


def unlabeled_sampler(cameras: Sequence[np.ndarray], p: int, rigid: bool = True) -> Sampler:
    """Points (a, b) of the unlabeled rigid multiview variety of Example 14 (two cameras, two
    points), or of Sym_2(V_A) with ``rigid=False``."""
    if len(cameras) != 2:
        raise ValueError(f"interp: Example 14 has two cameras, got {len(cameras)}")
    base = rigid_sampler(cameras, p, rigid)

    def sample(count: int, rng: np.random.Generator) -> list[np.ndarray]:
        u1, u2, v1, v2 = base(count, rng)
        return [sym2(u1, v1, p), sym2(u2, v2, p)]
    return sample


def generator_counts(interp: Interpolation, max_total: int, min_total: int = 1,
                     modulo: Interpolation | None = None) -> tuple[dict[tuple[int, ...], int], list[TooLarge]]:
    """The nonzero numbers of minimal generators per multidegree, total degree min..max (of
    the generators beyond the ideal ``modulo``, when given), and the multidegrees skipped
    because their matrices exceed the memory cap."""
    k = len(interp.block_sizes)
    counts: dict[tuple[int, ...], int] = {}
    skipped: list[TooLarge] = []
    for t in range(min_total, max_total + 1):
        for d in multidegrees(k, t):
            try:
                g = interp.generators(d, modulo)
            except TooLarge as exc:
                skipped.append(exc)
                continue
            if g:
                counts[d] = g
    return counts, skipped
