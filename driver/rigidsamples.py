"""The rigid multiview variety for the interpolation of driver/interp.py: multidegrees up to the
symmetries of J_A, and samplers of its points over ZZ/p.

The samplers are numpy batches of what RigidMultiview's rigidSample draws point by point (the same
parametrization of the unit sphere), because the interpolation needs thousands of points per
multidegree; the cameras come from M2 (driver/m2/cameras.m2, randomCameras), and the check of
camera arrays given from Python is the definition of generalPositionFailure.  The orbits are those
of RigidMultiview's fullSupportOrbits (S_n x Z/2), not the paper's coarser classes.
"""

from __future__ import annotations

import itertools
from math import factorial
from typing import Sequence

import numpy as np

from . import modp
from .interp import Sampler


def support_orbits(n: int, total: int) -> list[tuple[tuple[int, ...], int]]:
    """Multidegrees (a_1..a_n | b_1..b_n) of total degree ``total`` that involve every camera
    (a_i + b_i > 0), up to permuting the cameras and swapping u and v: (representative, orbit
    size), the representative the lexicographically largest member.

    Why these suffice: a multidegree not involving camera i only involves the variables of the
    other cameras, and J_A restricted to them is J of the other cameras (the projection of the
    rigid multiview variety forgetting camera i is the rigid multiview variety of the others), so
    its generators are those of fewer cameras.  For generic cameras the counts are constant on
    the orbits of S_n (relabelling cameras) x Z/2 (swapping X and Y, which fixes the constraint),
    so one representative per orbit is computed.

    Enumerated as multisets of n pairs (a_i, b_i) != (0, 0) (cameras unordered): sorting the
    pairs decreasingly gives the lex-largest arrangement, the larger of it and that of the
    swapped pairs is the representative, and the orbit has n! / prod(multiplicities!) members,
    twice as many when swapping gives a different multiset.  (Permuting all 2n-tuples costs
    (2n)-compositions x n! x 2: 2 * 10^9 steps for n = 7.)"""
    pairs = [(x, y) for x in range(total + 1) for y in range(total + 1 - x) if 0 < x + y <= total - (n - 1)]
    out: list[tuple[tuple[int, ...], int]] = []
    seen: set[tuple[int, ...]] = set()
    for combo in itertools.combinations_with_replacement(pairs, n):
        if sum(x + y for x, y in combo) != total:
            continue
        rep = orbit_representative(tuple(x for x, _ in combo) + tuple(y for _, y in combo))
        if rep not in seen:
            seen.add(rep)
            out.append((rep, orbit_size(rep)))
    return sorted(out, reverse=True)


def orbit_representative(d: Sequence[int]) -> tuple[int, ...]:
    """The lexicographically largest member of the orbit of d = (a_1..a_n | b_1..b_n) under
    S_n x Z/2: the pairs (a_i, b_i), or the swapped pairs, sorted decreasingly."""
    n = len(d) // 2
    pairs = [(d[i], d[n + i]) for i in range(n)]
    arrange = lambda ps: tuple(x for x, _ in ps) + tuple(y for _, y in ps)
    return max(arrange(sorted(pairs, reverse=True)), arrange(sorted(((y, x) for x, y in pairs), reverse=True)))


def orbit_members(d: Sequence[int]) -> list[tuple[int, ...]]:
    """The orbit of d = (a_1..a_n | b_1..b_n) under S_n x Z/2 (for spot checks: n! x 2 steps)."""
    n = len(d) // 2
    pairs = [(d[i], d[n + i]) for i in range(n)]
    out = set()
    for perm in itertools.permutations(pairs):
        for ps in (perm, [(y, x) for x, y in perm]):
            out.add(tuple(x for x, _ in ps) + tuple(y for _, y in ps))
    return sorted(out, reverse=True)


def orbit_size(d: Sequence[int]) -> int:
    """The number of multidegrees in the orbit of d = (a_1..a_n | b_1..b_n) under S_n x Z/2."""
    n = len(d) // 2
    combo = [(d[i], d[n + i]) for i in range(n)]
    orbit = factorial(n)
    for c in set(combo):
        orbit //= factorial(combo.count(c))
    return orbit * (1 if sorted(combo) == sorted((y, x) for x, y in combo) else 2)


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
    """3 x 4 cameras of rank 3 modulo p whose focal points are in general position (distinct,
    no three collinear, no four coplanar), as the counts of the paper assume."""
    out = []
    for i, A in enumerate(cameras):
        A = np.asarray(A, dtype=np.int64) % p
        if A.shape != (3, 4):
            raise ValueError(f"interp: camera {i + 1} is not 3 x 4: shape {A.shape}")
        if modp.rank(A, p) != 3:
            raise ValueError(f"interp: camera {i + 1} does not have rank 3 modulo {p}")
        out.append(A)
    focal = [modp.echelon(A, p).kernel()[0] for A in out]
    for k, what in ((2, "coincide"), (3, "are collinear"), (4, "are coplanar")):
        for sub in itertools.combinations(range(len(out)), k):
            if modp.rank(np.stack([focal[i] for i in sub]), p) < k:
                names = ", ".join(str(i + 1) for i in sub)
                raise ValueError(f"interp: the focal points of cameras {names} {what} modulo {p}; "
                                 "expected cameras in general position")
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
