"""The f+E+λ minimal problem as data (Distortion Varieties, Section 5): its coordinates, the
data matrix of seven correspondences, the elimination template exported by the M2 package
(``driver/data/f_e_lambda_template.json``; ``python3 -m driver template`` regenerates it) with the
index tables the backends scatter through, and the recovery of F, λ and f from a solution.

Coordinates m = (x11, x12, x13, y13, ..., x31, x32, x33, y33) of the paper, y_i3 = λ x_i3: the
correspondence xf <-> xd gives the linear equation c·m = 0 (a row of :func:`data_matrix`), and m
lies on G''_[v] (the template's ten generators, of degree 23).  The template is over the
monomials in (g1..g4) of the null-space coordinates m = g1 n1 + ... + g4 n4 + n5 (26): columns
E | R | B (excessive, reducible, the 23 standard monomials B), rows (generator, multiplier).
"""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

TEMPLATE = Path(__file__).resolve().parent / "data" / "f_e_lambda_template.json"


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


def monomials(nvars: int, degree: int) -> list[tuple[int, ...]]:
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
    gen_mons = [monomials(5, d) for d in degrees]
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


def split_m(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """F = (x_ij) and λ from m = (x11, x12, x13, y13, ...): y_i3 = λ x_i3, least squares over i."""
    m = m.reshape(m.shape[:-1] + (3, 4))
    X = m[..., :3]
    x3 = m[..., 2]
    y3 = m[..., 3]
    lam = np.sum(np.conj(x3) * y3, axis=-1) / np.sum(np.conj(x3) * x3, axis=-1)
    return X, lam
