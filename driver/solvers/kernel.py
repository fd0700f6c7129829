"""The compiled runtime of the reduced formulation (``kernel.c``): built at first use with the
system's C compiler, cached and linked against numpy's LAPACK exactly as the f+E+λ kernel
(:mod:`driver.felkernel`'s ``build`` and ``numpy_lapack``), called through ctypes.

:func:`tables` lays a template out for it: the expansion of the generators into the template's
coefficients as a flat list of products of the pivot solve's entries (every choice of one entry
of each factor's linear form, collapsed to the monomials of y and merged, so that the kernel only
multiplies and adds), the fill, and the square block's block triangular order.  For the pencil
formulation x holds every coordinate's linear form in the pencil's monomials W instead (each
coordinate a "pivot" over W), and the same kernel runs it.
:func:`polish_tables` does the same for the generators of X_[u] that the roots are polished on.
"""

from __future__ import annotations

import ctypes
import itertools
import subprocess
from collections import defaultdict
from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path

import numpy as np

from .. import felkernel
from . import reduced
from .polish import PolishTables
from .template import ProblemTemplate, monomials

SOURCE = Path(__file__).resolve().parent / "kernel.c"

_i64 = ctypes.c_longlong
_ptr = ctypes.c_void_p


class _RTables(ctypes.Structure):
    _fields_ = [("nx", _i64), ("nprod", _i64), ("npre", _i64), ("dpre", _i64), ("pre", _ptr), ("ppre", _ptr),
                ("plast", _ptr), ("pcoef", _ptr), ("toff", _ptr),
                ("ncoef", _i64), ("nfill", _i64), ("fill", _ptr), ("nrow", _i64), ("nsq", _i64), ("nb", _i64),
                ("ne", _i64), ("s", _i64), ("action_rows", _ptr), ("gamma_index", _ptr), ("row_pos", _ptr),
                ("col_pos", _ptr), ("nblk", _i64), ("blk_off", _ptr), ("ngen", _i64), ("nymon", _i64), ("ymon", _ptr),
                ("n", _i64), ("npiv", _i64), ("nw", _i64), ("pivots", _ptr), ("free", _ptr), ("vexp", _ptr),
                ("chains", _i64)]


class _FTables(ctypes.Structure):
    _fields_ = [("n", _i64), ("k", _i64), ("nw", _i64), ("np", _i64), ("nv", _i64), ("pivots", _ptr), ("free", _ptr),
                ("pencil", _i64), ("nW", _i64), ("nrel", _i64), ("drel", _i64), ("rel_idx", _ptr), ("rel_coef", _ptr),
                ("rel_tgt", _ptr), ("nvmap", _i64), ("vmap", _ptr), ("pivot_cond", ctypes.c_double),
                ("pencil_cond", ctypes.c_double)]


class _PTables(ctypes.Structure):
    _fields_ = [("n", _i64), ("ngen", _i64), ("nterm", _i64), ("dmax", _i64), ("fac", _ptr), ("coef", _ptr),
                ("gen_off", _ptr), ("scale", _ptr)]


def _p(a: np.ndarray) -> int:
    return a.ctypes.data


def _i(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.int64)


@dataclass(frozen=True, eq=False)
class Tables:
    """A template in kernel.c's layout (struct rtables); the arrays must outlive the struct."""
    nx: int
    pre: np.ndarray         # (Q, dmax - 1) the distinct first dmax - 1 factors of the products
    ppre: np.ndarray        # (P,) each product's prefix in pre
    plast: np.ndarray       # (P,) and its last factor
    pcoef: np.ndarray       # (P,)
    toff: np.ndarray        # (ncoef + 1,) the products of coefficient g U + u: toff[g U + u] .. toff[g U + u + 1] - 1
    ncoef: int
    fill: np.ndarray        # (entries, 3)
    nsq: int
    nb: int
    ne: int
    s: int
    action_rows: np.ndarray
    gamma_index: np.ndarray
    row_pos: np.ndarray
    col_pos: np.ndarray
    blk_off: np.ndarray
    ngen: int
    ymon: np.ndarray        # (U, s) the monomials of y of the generators' coefficients
    n: int
    pivots: np.ndarray
    free: np.ndarray
    vexp: np.ndarray        # (|m_W|, s) the y-exponents of the free coordinates
    chains: int = 1         # the eigenvectors from the action matrix's chains (0: by inverse iteration)

    @cached_property
    def cstruct(self) -> _RTables:
        """The struct, made once (building its 32 fields took ~3 % of f+E+λ pencil's time)."""
        return _RTables(self.nx, self.plast.shape[0], self.pre.shape[0], self.pre.shape[1], _p(self.pre), _p(self.ppre),
                        _p(self.plast), _p(self.pcoef), _p(self.toff),
                        self.ncoef, self.fill.shape[0], _p(self.fill), self.nsq, self.nsq, self.nb, self.ne, self.s,
                        _p(self.action_rows), _p(self.gamma_index), _p(self.row_pos), _p(self.col_pos),
                        len(self.blk_off) - 1, _p(self.blk_off), self.ngen, self.ymon.shape[0], _p(self.ymon),
                        self.n, len(self.pivots), len(self.free), _p(self.pivots), _p(self.free), _p(self.vexp),
                        self.chains)


def products(tpl: ProblemTemplate) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The generators' coefficients in y as sums of products of x = (R_(q, j) row by row, 1): per
    product its factors (P, dmax; padded with the index of the 1), coefficient and target g U + u.
    A pivot coordinate's linear form is sum_j R_(q, j) v_j, any other extended coordinate is one
    variable of v; each choice of one variable per factor gives a monomial of v, hence of y."""
    red = tpl.reduced
    n, nw = tpl.n, len(red.free)
    vexp = [tuple(int(a) for a in e) for e in red.v_exponents]
    uidx = {tuple(int(a) for a in m): u for u, m in enumerate(red.ymonomials)}
    U = len(red.ymonomials)
    if tpl.pencil is not None:
        # every coordinate is a linear form in W, row by row in x (pencil_supports: its terms);
        # the parameter and the 1 are single variables of W
        sup, nW = pencil_supports(tpl), tpl.pencil.n_w
        one = n * nW
        unit = {n: vexp.index((0, 1)), n + 1: vexp.index((0, 0))}       # λ = W (0, 1), 1 = W (0, 0)

        def options(f: int) -> list[tuple[int, int | None]]:
            return [(w, f * nW + w) for w in sup[f]] if f < n else [(unit[f], None)]
    else:
        one = len(red.pivots) * nw
        piv = {int(c): q for q, c in enumerate(red.pivots)}
        free = {int(c): t for t, c in enumerate(red.free)}

        def options(f: int) -> list[tuple[int, int | None]]:
            if f in piv:
                return [(j, piv[f] * nw + j) for j in range(nw)]
            return [(free[f], None)] if f < n else [(nw + f - n, None)]
    acc: dict[tuple[int, tuple[int, ...]], float] = defaultdict(float)
    for _, (factors, coef, owner) in tpl.terms.items():
        for fs, c, g in zip(factors.tolist(), coef.tolist(), owner.tolist()):
            for choice in itertools.product(*[options(f) for f in fs]):
                e = tuple(map(sum, zip(*[vexp[j] for j, _ in choice])))
                acc[(g * U + uidx[e], tuple(sorted(x for _, x in choice if x is not None)))] += c
    keep = [(t, xs, c) for (t, xs), c in sorted(acc.items()) if c != 0.0]
    dmax = max([1] + [len(xs) for _, xs, _ in keep])
    idx = np.full((len(keep), dmax), one, dtype=np.int64)
    for p, (_, xs, _) in enumerate(keep):
        idx[p, :len(xs)] = xs
    return idx, np.array([c for _, _, c in keep]), np.array([t for t, _, _ in keep], dtype=np.int64)


def pencil_supports(tpl: ProblemTemplate) -> list[list[int]]:
    """Per coordinate of m the variables of W (the pencil's monomials in (s, λ)) its linear form
    can have: those of its own variable of v if it is free, of every free one if it is a pivot."""
    red, of = tpl.reduced, tpl.pencil.w_support
    everything = sorted(set().union(*of[:len(red.free)]))
    pos = {int(c): t for t, c in enumerate(red.free)}
    return [sorted(of[pos[f]]) if f in pos else everything for f in range(tpl.n)]


def lu_blocks(pattern: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row and column positions and block offsets for the LU of the square block with nonzero
    pattern ``pattern``: its block triangular form (felkernel.block_triangular) where that at least
    halves the LU's flops (sum of n_i^3 <= n^3 / 2), else one block in the template's order.  The
    block form forces the pivots of its small blocks; where it saves little, partial pivoting over
    the whole block is the stabler choice (lambda+E+lambda reduced: 87 + six 1 x 1 blocks, 21 of
    400 scenes with an unstable solution against 3 with one LU)."""
    row_pos, col_pos, blk_off = felkernel.block_triangular(pattern)
    n = pattern.shape[0]
    if 2 * int(np.sum(np.diff(blk_off) ** 3)) <= n ** 3:
        return row_pos, col_pos, blk_off
    return np.arange(n, dtype=np.int64), np.arange(n, dtype=np.int64), np.array([0, n], dtype=np.int64)


@lru_cache(maxsize=32)
def tables(tpl: ProblemTemplate) -> Tables | None:
    """The kernel's tables of a reduced template; None for a template that is not square (more
    rows than |E| + |R|: the numpy runtime's least-squares path)."""
    nsq = tpl.n_e + tpl.n_r
    if tpl.reduced is None or tpl.shape[0] != nsq:
        return None
    idx, coef, tgt = products(tpl)
    pattern = np.zeros((nsq, nsq), dtype=bool)
    inside = tpl.fill_index[:, 1] < nsq
    pattern[tpl.fill_index[inside, 0], tpl.fill_index[inside, 1]] = True
    row_pos, col_pos, blk_off = lu_blocks(pattern)
    red = tpl.reduced
    if tpl.pencil is not None:
        # m at a root is L'_k . W(s, λ) for every coordinate k: all of them "pivots" over W (the
        # free coordinates' slots are written first and then overwritten)
        nW = tpl.pencil.n_w
        pivots, free, vexp = np.arange(tpl.n), np.zeros(nW, dtype=np.int64), red.v_exponents
    else:
        pivots, free, vexp = red.pivots, red.free, red.v_exponents[:len(red.free)]
    nx = len(pivots) * len(free) + 1
    if idx.shape[1] < 2:                      # a prefix of at least one factor (the 1 at x[nx - 1])
        idx = np.concatenate([np.full((idx.shape[0], 1), nx - 1, dtype=np.int64), idx], axis=1)
    pre, ppre = np.unique(idx[:, :-1], axis=0, return_inverse=True)
    # by coefficient (the kernel sums each in registers), within one by prefix
    ppre = ppre.reshape(-1)
    order = np.lexsort((idx[:, -1], ppre, tgt))
    idx, coef, tgt, ppre = idx[order], coef[order], tgt[order], ppre[order]
    ncoef = len(tpl.degrees) * len(tpl.reduced.ymonomials)
    toff = np.searchsorted(tgt, np.arange(ncoef + 1))
    return Tables(nx=nx, pre=_i(pre), ppre=_i(ppre), plast=_i(idx[:, -1]), pcoef=np.ascontiguousarray(coef),
                  toff=_i(toff), ncoef=ncoef, fill=_i(tpl.fill_index),
                  nsq=nsq, nb=len(tpl.basis), ne=tpl.n_e, s=tpl.s, action_rows=_i(tpl.action_rows),
                  gamma_index=_i(tpl.gamma_index), row_pos=_i(row_pos), col_pos=_i(col_pos), blk_off=_i(blk_off),
                  ngen=len(tpl.degrees), ymon=_i(red.ymonomials), n=tpl.n, pivots=_i(pivots), free=_i(free),
                  vexp=_i(vexp))


@dataclass(frozen=True, eq=False)
class FTables:
    """reduced.py's linear_forms and pencil_forms in kernel.c's layout (struct ftables): what
    tpl_solve's x is made of, from the data matrices."""
    n: int
    k: int
    nw: int
    npar: int
    pivots: np.ndarray
    free: np.ndarray
    nW: int                 # |W| for the pencil formulation, else 0
    rel_idx: np.ndarray     # (T, d) the relation's products: flat indices into L ((n + p + 1) x |v|)
    rel_coef: np.ndarray
    rel_tgt: np.ndarray     # 0..2: c's coefficient of λ, λ z_1, λ z_2; 3..5: d's of 1, z_1, z_2
    vmap: np.ndarray        # PencilTables.vmap

    def struct(self) -> _FTables:
        # not cached: the thresholds are read at each call (tests change them)
        nv = self.nw + self.npar + 1
        d = self.rel_idx.shape[1]
        return _FTables(self.n, self.k, self.nw, self.npar, nv, _p(self.pivots), _p(self.free), int(self.nW > 0),
                        self.nW, self.rel_idx.shape[0], d, _p(self.rel_idx), _p(self.rel_coef), _p(self.rel_tgt),
                        self.vmap.shape[0], _p(self.vmap), reduced.PIVOT_COND, reduced.PENCIL_COND)


@lru_cache(maxsize=32)
def form_tables(tpl: ProblemTemplate) -> FTables:
    """The forms' tables of a template of the reduced or pencil formulation.  A linear form's entry
    L[f, j] can be nonzero only at j < |m_W| for a pivot f, at f's own variable for a free
    coordinate and at λ's or the 1's for the extended ones: the relation's products run over those."""
    red, pen = tpl.reduced, tpl.pencil
    n, nw, npar = tpl.n, len(red.free), len(tpl.parameters)
    nv = nw + npar + 1
    pos = {int(c): t for t, c in enumerate(red.free)}
    piv = {int(c) for c in red.pivots}

    def support(f: int) -> list[int]:
        return list(range(nw)) if f in piv else [pos[f]] if f < n else [nw + f - n]
    idx, coef, tgt = [], [], []
    if pen is not None:
        (deg, (factors, cf, _)), = pen.relation.items()
        where = {m: i for i, m in enumerate(monomials(nv, deg))}
        target = {int(u): t for t, u in enumerate(list(pen.c_index) + list(pen.d_index))}
        for fs, c in zip(factors.tolist(), cf.tolist()):
            for js in itertools.product(*[support(f) for f in fs]):
                e = tuple(sum(j == v for j in js) for v in range(nv))
                us = np.flatnonzero(pen.relation_collapse[where[e]])
                for u in us.tolist():
                    if u in target:
                        idx.append([f * nv + j for f, j in zip(fs, js)])
                        coef.append(c * float(pen.relation_collapse[where[e], u]))
                        tgt.append(target[u])
    rel_idx = np.array(idx, dtype=np.int64).reshape(len(idx), -1) if idx else np.zeros((0, 1))
    return FTables(n=n, k=len(red.pivots), nw=nw, npar=npar, pivots=_i(red.pivots), free=_i(red.free),
                   nW=0 if pen is None else pen.n_w, rel_idx=_i(rel_idx),
                   rel_coef=np.ascontiguousarray(coef, dtype=float), rel_tgt=_i(tgt),
                   vmap=_i(np.zeros((0, 3)) if pen is None else pen.vmap))


@dataclass(frozen=True, eq=False)
class PTables:
    """Generators of X_[u] in m in kernel.c's layout (struct ptables): the terms by generator."""
    n: int
    ngen: int
    fac: np.ndarray         # (T, dmax), the index n meaning the factor 1
    coef: np.ndarray
    gen_off: np.ndarray     # (ngen + 1,) generator g's terms: gen_off[g] .. gen_off[g + 1] - 1
    scale: np.ndarray

    @cached_property
    def cstruct(self) -> _PTables:
        return _PTables(self.n, self.ngen, self.fac.shape[0], self.fac.shape[1], _p(self.fac), _p(self.coef),
                        _p(self.gen_off), _p(self.scale))


@lru_cache(maxsize=32)
def polish_tables(tb: PolishTables) -> PTables:
    """The generators of X_[u] of :mod:`driver.solvers.polish` as one padded list of terms, by generator."""
    facs, coefs, owners = [], [], []
    for factors, own, _ in tb.degrees:
        o = own.tocoo()
        order = np.argsort(o.row, kind="stable")
        facs.append(factors[o.row[order]])
        coefs.append(o.data[order])
        owners.append(o.col[order])
    dmax = max(f.shape[1] for f in facs)
    fac = np.concatenate([np.pad(f, ((0, 0), (0, dmax - f.shape[1])), constant_values=tb.n) for f in facs])
    coef, owner = np.concatenate(coefs), np.concatenate(owners)
    order = np.argsort(owner, kind="stable")
    gen_off = np.searchsorted(owner[order], np.arange(tb.ngen + 1))
    return PTables(tb.n, tb.ngen, _i(fac[order]), np.ascontiguousarray(coef[order], dtype=float), _i(gen_off),
                   np.ascontiguousarray(tb.scales, dtype=float))


class Kernel:
    """kernel.c loaded, with numpy's LAPACK (struct lapack of driver/kernels.h)."""

    def __init__(self, lib: ctypes.CDLL, lapack: felkernel.Lapack) -> None:
        self._lapack_lib = ctypes.CDLL(lapack.path)
        self._lapack = felkernel.CLapack(*[ctypes.cast(getattr(self._lapack_lib, lapack.symbols[r]), _ptr)
                                           for r in felkernel.ROUTINES])
        self._solve = lib.tpl_solve
        self._solve.restype = None
        self._solve.argtypes = [_i64, _ptr, ctypes.POINTER(_RTables), ctypes.POINTER(felkernel.CLapack), ctypes.c_double,
                                _i64, _ptr, _ptr, _ptr, _ptr, _ptr, _ptr, _ptr, _ptr]
        self._eigenvalues = lib.tpl_hessenberg_eigenvalues
        self._eigenvalues.restype = _i64
        self._eigenvalues.argtypes = [_i64, _ptr, _ptr, _ptr]
        self._forms = lib.tpl_forms
        self._forms.restype = None
        self._forms.argtypes = [_i64, _ptr, ctypes.POINTER(_FTables), _ptr, _ptr]
        self._polish = lib.polish_points
        self._polish.restype = None
        self._polish.argtypes = [_i64, _i64, ctypes.POINTER(_PTables), _ptr, _ptr, _ptr, _i64, _ptr]
        self._finish = lib.finish_points
        self._finish.restype = None
        self._finish.argtypes = [_i64, _i64, _ptr, _ptr, _ptr, _ptr, _i64, _i64, ctypes.c_double, _ptr, _ptr, _ptr, _ptr]

    def solve(self, t: Tables, x: np.ndarray, near_real: float, refine_all: bool = False) -> dict[str, np.ndarray]:
        """For x (B, nx): the roots "y" (B, |B|, s), "m" (B, |B|, n), which are near-real
        ("refined": to be polished; all finite ones with ``refine_all``), the others' residuals of
        the template's equations ("residual", infinite for the refined ones), and "status" per
        instance (0 ok, 1 singular template, 2 eig did not converge; y NaN unless 0).  Without
        ``refine_all`` only the near-real eigenvalues' eigenvectors are computed: the clearly
        complex roots are NaN with residual 0 (not judged)."""
        nb = x.shape[0]
        x = np.ascontiguousarray(x, dtype=float)
        cf, y = np.empty((nb, t.ncoef)), np.empty((nb, t.nb, t.s), dtype=complex)
        m, res = np.empty((nb, t.nb, t.n), dtype=complex), np.empty((nb, t.nb))
        ref, status = np.empty((nb, t.nb), dtype=np.uint8), np.empty(nb, dtype=np.int64)
        self._solve(nb, _p(x), ctypes.byref(t.cstruct), ctypes.byref(self._lapack), near_real, int(refine_all),
                    _p(cf), _p(y), _p(m), _p(res), _p(ref), _p(status), None, None)
        if np.any(status == 3):
            raise MemoryError(f"tpl_solve: out of memory for a template of {t.nsq} rows")
        return {"y": y, "m": m, "residual": res, "refined": ref.astype(bool), "status": status, "coefficients": cf}

    def solve_compact(self, t: Tables, x: np.ndarray, near_real: float) -> dict[str, np.ndarray]:
        """:meth:`solve` without ``refine_all``, the roots computed only (the clearly complex ones
        left out): "root" (P,) instance * |B| + index, "m" (P, n), "residual" (P,), "refined" (P,),
        and "status" per instance (no roots for an instance whose status is not 0)."""
        nb = x.shape[0]
        x = np.ascontiguousarray(x, dtype=float)
        m, res = np.empty((nb * t.nb, t.n), dtype=complex), np.empty(nb * t.nb)
        ref, status = np.empty(nb * t.nb, dtype=np.uint8), np.empty(nb, dtype=np.int64)
        root, count = np.empty(nb * t.nb, dtype=np.int64), np.zeros(1, dtype=np.int64)
        self._solve(nb, _p(x), ctypes.byref(t.cstruct), ctypes.byref(self._lapack), near_real, 0,
                    None, None, _p(m), _p(res), _p(ref), _p(status), _p(root), _p(count))
        if np.any(status == 3):
            raise MemoryError(f"tpl_solve: out of memory for a template of {t.nsq} rows")
        P = int(count[0])
        return {"root": root[:P], "m": m[:P], "residual": res[:P], "refined": ref[:P].astype(bool), "status": status}

    def forms(self, t: FTables, C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For data matrices C (B, k, n): tpl_solve's x (B, nx) and which instances have them (the
        others' pivot block or pencil system is singular for the solver, or C is not finite)."""
        C = np.ascontiguousarray(C, dtype=float)
        nx = t.n * t.nW + 1 if t.nW else t.k * t.nw + 1
        x, ok = np.empty((C.shape[0], nx)), np.empty(C.shape[0], dtype=np.uint8)
        self._forms(C.shape[0], _p(C), ctypes.byref(t.struct()), _p(x), _p(ok))
        return x, ok.astype(bool)

    def hessenberg_eigenvalues(self, H: np.ndarray) -> tuple[np.ndarray, int]:
        """The eigenvalues of an upper Hessenberg matrix H by the kernel's own double-shift QR
        (the status 1: no convergence, where the kernel asks dhseqr instead); for the tests."""
        n = H.shape[0]
        A = np.asfortranarray(H, dtype=float).copy(order="F")
        wr, wi = np.empty(n), np.empty(n)
        status = int(self._eigenvalues(n, _p(A), _p(wr), _p(wi)))
        return wr + 1j * wi, status

    def polish(self, t: PTables, N: np.ndarray, m: np.ndarray, steps: int, inst: np.ndarray | None = None,
               inplace: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Gauss-Newton steps at the points m (P, n) with null-space bases N (P, n, q), or with
        ``inst`` (P,) N[inst[p]] for point p: the polished points (m itself with ``inplace``, m
        complex and C-contiguous) and their residuals (P,)."""
        N = np.ascontiguousarray(N, dtype=float)
        if not (inplace and m.dtype == complex and m.flags.c_contiguous):
            m = np.ascontiguousarray(m, dtype=complex).copy()
        if inst is not None:
            inst = _i(inst)
            if inst.shape != (m.shape[0],) or (inst.size and not 0 <= inst.min() <= inst.max() < N.shape[0]):
                raise ValueError("polish: inst must give each point's null-space basis, an index into N")
        elif N.shape[0] != m.shape[0]:
            raise ValueError(f"polish: {m.shape[0]} points but {N.shape[0]} null-space bases")
        res = np.empty(m.shape[0])
        self._polish(m.shape[0], N.shape[2], ctypes.byref(t.cstruct), _p(N), None if inst is None else _p(inst),
                     _p(m), steps, _p(res))
        return m, res

    def finish(self, t: "STables", m: np.ndarray, imag_tol: float) -> dict[str, np.ndarray]:
        """kernel.c's finish_points at the points m (P, n): which are real ("real"), and for those
        "F" (P, 3, 3), the parameters "params" (P, p) and "f" (P,; NaN without f or where f^2 <= 0,
        and for the model G, whose f recover.focal_length gives)."""
        m = np.ascontiguousarray(m, dtype=complex)
        P = m.shape[0]
        real, F = np.zeros(P, dtype=np.uint8), np.full((P, 3, 3), np.nan)
        params, f = np.full((P, t.npar), np.nan), np.full(P, np.nan)
        self._finish(P, m.shape[1], _p(m), _p(t.xpos), _p(t.par), _p(t.base), t.npar, t.focal, imag_tol,
                     _p(real), _p(F), _p(params), _p(f))
        return {"real": real.astype(bool), "F": F, "params": params, "f": f}


class KernelUnavailable(RuntimeError):
    """backend "c" asked for where the kernel cannot run."""


def runtime(tpl: ProblemTemplate, backend: str) -> tuple[Kernel, Tables] | None:
    """The kernel and the template's tables for ``backend`` (one of driver.minimal.BACKENDS, checked
    by Solver), or None for the numpy runtime ("numpy"; "auto" where the kernel cannot be built
    or the template is not a square one of the reduced formulation).  Raises KernelUnavailable for
    "c" in those cases."""
    if backend == "numpy":
        return None
    tb = tables(tpl) if tpl.reduced is not None else None
    K = load() if tb is not None else None
    if backend == "c" and tb is None:
        raise KernelUnavailable(f"{tpl.descriptor}: backend 'c' runs square templates of the reduced formulation; "
                                f"this one is {'not square' if tpl.reduced else 'of the null-space formulation'} "
                                "(use backend 'numpy' or 'auto')")
    if backend == "c" and K is None:
        lapack = felkernel.numpy_lapack()
        if lapack is None:
            raise KernelUnavailable("backend 'c': numpy's LAPACK was not found among the loaded libraries "
                                    "(the kernel calls it); use backend 'numpy' or 'auto'")
        try:
            felkernel.build(int64=lapack.int64, source=SOURCE)
        except felkernel.KernelBuildError as e:
            raise KernelUnavailable(f"backend 'c': the C kernel cannot be built: {e}") from e
        raise KernelUnavailable("backend 'c': the C kernel was built but cannot be loaded")
    return None if K is None else (K, tb)


def polish(K: Kernel, tb: PolishTables, N: np.ndarray, m: np.ndarray, mask: np.ndarray, steps: int = 3
           ) -> tuple[np.ndarray, np.ndarray]:
    """driver.solvers.polish's polish and residuals in one compiled pass: the points m (B, r, n)
    where ``mask`` and finite, polished with their null-space bases N (B, n, s+1); returns m and
    the residuals (B, r), infinite outside the mask."""
    out, res = m.copy(), np.full(mask.shape, np.inf)
    b, k = np.nonzero(mask & np.all(np.isfinite(m), axis=-1))
    if b.size:
        out[b, k], res[b, k] = K.polish(polish_tables(tb), N, m[b, k], steps, inst=b, inplace=True)
    return out, res


@dataclass(frozen=True, eq=False)
class STables:
    """From a point m to F and the parameters (kernel.c's finish_points): per coordinate (i, j, e)
    its position 3 i + j in x if e = 0 (else -1), its parameter q if e is the q-th unit vector
    (else -1) and then the coordinate of (i, j, 0); focal 1 / 2 for f on the left / right side."""
    xpos: np.ndarray
    par: np.ndarray
    base: np.ndarray
    npar: int
    focal: int


@lru_cache(maxsize=32)
def finish_tables(tpl: ProblemTemplate) -> STables:
    where = {(i, j): k for k, (i, j, e) in enumerate(tpl.coordinates) if not any(e)}
    xpos, par, base = [], [], []
    for i, j, e in tpl.coordinates:
        unit = sum(e) == 1 and max(e) == 1
        xpos.append(3 * i + j if not any(e) else -1)
        par.append(list(e).index(1) if unit else -1)
        base.append(where[(i, j)] if unit else 0)
    focal = {"G''": 1, "G'": 2}.get(tpl.model, 0)
    return STables(_i(xpos), _i(par), _i(base), len(tpl.parameters), focal)


@lru_cache(maxsize=1)
def load() -> Kernel | None:
    """The kernel, or None where it cannot be built or numpy's LAPACK is not found."""
    lapack = felkernel.numpy_lapack()
    if lapack is None:
        return None
    try:
        return Kernel(ctypes.CDLL(str(felkernel.build(int64=lapack.int64, source=SOURCE))), lapack)
    except (felkernel.KernelBuildError, OSError, subprocess.SubprocessError):
        return None
