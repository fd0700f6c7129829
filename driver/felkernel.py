"""The compiled part of the f+E+λ solver: builds ``fel_kernel.c`` with the system's C compiler at
first use (cached by the source's hash) and calls it through ctypes.

``load()`` returns a :class:`Kernel`, or None where no C compiler is found or the build fails
(the solver then runs its numpy code, see ``driver.minimal``'s ``backend``); :func:`tables` lays a
template out for it (the generators' terms grouped for expansion, the template's square block in
block triangular order).  The build goes to
``$ALGVISION_CACHE`` (default ``$XDG_CACHE_HOME/algvision-driver``, else ``~/.cache/algvision-driver``)
under a name with the source's hash, written to a temporary file and renamed, so that parallel
workers never load a half-written library.  Compiled with ``-O3 -ffp-contract=off`` and without
``-march=native``, so that the same source gives the same floating point on every x86-64 machine;
``-fcx-limited-range`` makes complex products and quotients the textbook formulas (no rescaling
against overflow, no C99 Annex G infinity rules: the solver's values are far from both).
"""

from __future__ import annotations

import ctypes
import hashlib
import itertools
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from .feltemplate import Template, monomials

SOURCE = Path(__file__).resolve().parent / "fel_kernel.c"
FLAGS = ["-O3", "-ffp-contract=off", "-fcx-limited-range", "-fPIC", "-shared", "-std=gnu11"]

_i64 = ctypes.c_longlong
_ptr = ctypes.c_void_p


class KernelBuildError(RuntimeError):
    """The C kernel could not be built (no compiler, or the compiler failed)."""


def cache_dir() -> Path:
    root = os.environ.get("ALGVISION_CACHE")
    if root:
        return Path(root)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "algvision-driver"


def compiler() -> str | None:
    """The C compiler: $CC if set, else cc or gcc on the PATH."""
    cc = os.environ.get("CC")
    if cc:
        return shutil.which(cc)
    return shutil.which("cc") or shutil.which("gcc")


@dataclass(frozen=True)
class Lapack:
    """The LAPACK (and BLAS) that numpy's linalg uses: its shared library, the symbol names of the
    routines the kernel calls and the width of its integers (ILP64 libraries take 64-bit integers)."""
    path: str
    symbols: dict[str, str]
    int64: bool


#: (prefix, suffix, 64-bit integers) of the symbol naming schemes tried, in this order: numpy's
#: wheels (scipy-openblas64: scipy_dgetrf_64_), ILP64 OpenBLAS builds, then plain LP64 LAPACK
_SCHEMES = [("scipy_", "_64_", True), ("", "_64_", True), ("scipy_", "_", False), ("", "_", False)]
#: the LAPACK routines of struct lapack (driver/kernels.h, shared with driver/solvers/kernel.c), in its order
ROUTINES = ("getrf", "getrs", "geev", "gemm", "gebal", "gehrd", "hseqr", "hsein", "ormhr", "gebak")
#: the header both kernels include (part of the build's hash)
HEADER = Path(__file__).resolve().parent / "kernels.h"


def numpy_lapack() -> Lapack | None:
    """Find numpy's LAPACK among the libraries loaded into this process (Linux: /proc/self/maps);
    None where it is not found or lacks a routine the kernel needs."""
    import numpy.linalg  # noqa: F401  (loads numpy's LAPACK)
    try:
        maps = Path("/proc/self/maps").read_text().splitlines()
    except OSError:
        return None
    paths = []
    for line in maps:
        path = line.split()[-1] if len(line.split()) >= 6 else ""
        name = os.path.basename(path).lower()
        if path.startswith("/") and (".so" in name) and any(w in name for w in ("openblas", "lapack", "mkl_rt", "flexiblas")):
            if path not in paths:
                paths.append(path)
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for prefix, suffix, int64 in _SCHEMES:
            names = {r: f"{prefix}d{r}{suffix}" for r in ROUTINES}
            if all(hasattr(lib, n) for n in names.values()):
                return Lapack(path, names, int64)
    return None


def build(target_dir: Path | None = None, int64: bool = True, source: Path = SOURCE) -> Path:
    """The shared library of ``source`` (this kernel's, or another one calling LAPACK the same way,
    such as driver/solvers/kernel.c) for LAPACK integers of 64 bits (``int64``) or of 32, compiled
    if not already in the cache."""
    cc = compiler()
    if cc is None:
        raise KernelBuildError("no C compiler found (set CC, or install gcc)")
    flags = FLAGS + [f"-DLAPACK_INT={'long long' if int64 else 'int'}"]
    src = source.read_bytes() + HEADER.read_bytes()
    tag = hashlib.sha256(src + " ".join(flags).encode()).hexdigest()[:16]
    out_dir = target_dir or cache_dir()
    lib = out_dir / f"{source.stem}-{tag}.so"
    if lib.exists():
        return lib
    out_dir.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=out_dir, suffix=".so.part")
    os.close(fd)
    try:
        run = subprocess.run([cc, *flags, "-o", tmp, str(source), "-lm"], capture_output=True, text=True, timeout=120)
        if run.returncode != 0:
            raise KernelBuildError(f"{cc} failed on {source}:\n{run.stderr.strip()}")
        os.replace(tmp, lib)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return lib


def _p(a: np.ndarray | None) -> int | None:
    return None if a is None else a.ctypes.data


class _CTables(ctypes.Structure):
    _fields_ = [("nterm", _i64), ("fac", _ptr), ("coef", _ptr), ("term_gen", _ptr),
                ("gen_off", _ptr), ("ncoef", _i64), ("npair", _i64), ("pair", _ptr), ("ngroup", _i64),
                ("group", _ptr), ("inner_coef", _ptr), ("inner_pair", _ptr), ("mul11", _ptr), ("mul21", _ptr),
                ("mul22", _ptr), ("nfill", _i64),
                ("fill", _ptr), ("nrow", _i64), ("nsq", _i64), ("nb", _i64), ("ne", _i64),
                ("action_rows", _ptr), ("gamma_index", _ptr), ("row_pos", _ptr), ("col_pos", _ptr),
                ("nblk", _i64), ("blk_off", _ptr)]


class CLapack(ctypes.Structure):
    _fields_ = [(r, _ptr) for r in ROUTINES]


@dataclass(frozen=True)
class Tables:
    """The template's tables in the kernel's layout (see the comment at the top of fel_kernel.c)."""
    factors: np.ndarray   # (T, 4) int64
    coef: np.ndarray      # (T,)
    term_gen: np.ndarray  # (T,) int64
    gen_off: np.ndarray   # (10,) int64
    ncoef: int
    pair: np.ndarray        # (pairs, 2) int64: the products of two coordinates that occur
    group: np.ndarray       # (groups, 5) int64: generator, kind, outer, first inner term, count
    inner_coef: np.ndarray  # (inner terms,)
    inner_pair: np.ndarray  # (inner terms,) int64
    mul11: np.ndarray       # (5, 5) int64: the index (among the monomials of degree 2) of g_i g_j
    mul21: np.ndarray       # (15, 5) int64: of (monomial i of degree 2) * g_j, in degree 3
    mul22: np.ndarray       # (15, 15) int64: of (monomial i of degree 2) * (monomial j of degree 2)
    fill: np.ndarray      # (entries, 3) int64
    nrow: int
    nsq: int
    nb: int
    ne: int
    action_rows: np.ndarray  # (nb,) int64
    gamma_index: np.ndarray  # (5,) int64
    row_pos: np.ndarray      # (nrow,) int64: each template row's position in the block triangular order
    col_pos: np.ndarray      # (nsq,) int64: each column of E | R's position
    blk_off: np.ndarray      # (blocks + 1,) int64: the diagonal blocks' offsets

    def struct(self) -> _CTables:
        """The C struct (pointing into this object's arrays, which must outlive it)."""
        return _CTables(nterm=self.factors.shape[0], fac=_p(self.factors), coef=_p(self.coef),
                        term_gen=_p(self.term_gen), gen_off=_p(self.gen_off), ncoef=self.ncoef,
                        npair=self.pair.shape[0], pair=_p(self.pair), ngroup=self.group.shape[0], group=_p(self.group),
                        inner_coef=_p(self.inner_coef), inner_pair=_p(self.inner_pair), mul11=_p(self.mul11),
                        mul21=_p(self.mul21), mul22=_p(self.mul22), nfill=self.fill.shape[0], fill=_p(self.fill),
                        nrow=self.nrow, nsq=self.nsq, nb=self.nb, ne=self.ne, action_rows=_p(self.action_rows),
                        gamma_index=_p(self.gamma_index), row_pos=_p(self.row_pos), col_pos=_p(self.col_pos),
                        nblk=len(self.blk_off) - 1, blk_off=_p(self.blk_off))


class Kernel:
    def __init__(self, lib: ctypes.CDLL, lapack: Lapack) -> None:
        self.lapack = lapack
        self._lapack_lib = ctypes.CDLL(lapack.path)
        self._lapack = CLapack(*[ctypes.cast(getattr(self._lapack_lib, lapack.symbols[r]), _ptr) for r in ROUTINES])
        ref = ctypes.POINTER(_CTables)
        self._fill = lib.fel_fill
        self._fill.restype = None
        self._fill.argtypes = [_i64, _ptr, _ptr, _ptr, ref, _ptr, _ptr, _ptr, _ptr]
        self._solve = lib.fel_solve
        self._solve.restype = None
        self._solve.argtypes = [_i64, _ptr, _ptr, _ptr, ref, ctypes.POINTER(CLapack), ctypes.c_double, _i64, _i64,
                                _ptr, _ptr, _ptr, _ptr, _ptr]

    def fill(self, t: Tables, xf: np.ndarray, xd: np.ndarray, chart: np.ndarray | None
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Steps 1-3 for (k, 7, 2) inputs: the null-space bases N (k, 12, 5) (times ``chart``), the
        generators' coefficients (k, ncoef), the transposed square block of the template
        (k, nsq, nsq) and its block over B (k, nrow, nb)."""
        k = xf.shape[0]
        xf, xd = np.ascontiguousarray(xf, dtype=float), np.ascontiguousarray(xd, dtype=float)
        ch = None if chart is None else np.ascontiguousarray(chart, dtype=float)
        N, coef = np.empty((k, 12, 5)), np.empty((k, t.ncoef))
        AT, AB = np.empty((k, t.nsq, t.nsq)), np.empty((k, t.nrow, t.nb))
        self._fill(k, _p(xf), _p(xd), _p(ch), ctypes.byref(t.struct()), _p(N), _p(coef), _p(AT), _p(AB))
        return N, coef, AT, AB

    def solve(self, t: Tables, xf: np.ndarray, xd: np.ndarray, chart: np.ndarray | None, near_real: float,
              refine_all: bool = False, steps: int = 2) -> dict[str, np.ndarray]:
        """The whole eigenvalue stage and refinement per instance (fel_solve): gamma (k, nb, 4),
        m (k, nb, 12), residual (k, nb), refined (k, nb) and status (k: 0 ok, 1 singular template,
        2 eig did not converge)."""
        k = xf.shape[0]
        xf, xd = np.ascontiguousarray(xf, dtype=float), np.ascontiguousarray(xd, dtype=float)
        ch = None if chart is None else np.ascontiguousarray(chart, dtype=float)
        gamma, m = np.empty((k, t.nb, 4), dtype=complex), np.empty((k, t.nb, 12), dtype=complex)
        res, refined, status = np.empty((k, t.nb)), np.empty((k, t.nb), dtype=np.uint8), np.empty(k, dtype=np.int64)
        self._solve(k, _p(xf), _p(xd), _p(ch), ctypes.byref(t.struct()), ctypes.byref(self._lapack), near_real,
                    int(refine_all), steps, _p(gamma), _p(m), _p(res), _p(refined), _p(status))
        if np.any(status == 3):
            raise MemoryError(f"fel_solve: out of memory for a chunk of {k} instances")
        return {"gamma": gamma, "m": m, "residual": res, "refined": refined.astype(bool), "status": status}


def block_triangular(pattern: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def term_groups(tpl: Template) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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
def tables(tpl: Template) -> Tables:
    """The template's tables in the layout of fel_kernel.c (see its header)."""
    gen_of_term = np.repeat(np.arange(len(tpl.term_start)), np.diff(np.append(tpl.term_start, len(tpl.term_coef))))
    sizes = [len(m) for m in tpl.gen_monomials]
    pairs, groups, inner_coef, inner_pair = term_groups(tpl)

    def mul(d1: int, d2: int) -> np.ndarray:   # index of (monomial i of degree d1) * (monomial j of d2)
        def basis(d: int) -> list[tuple[int, ...]]:   # degree 1: the variables g1..g5 in their order
            return [tuple(int(q == v) for q in range(5)) for v in range(5)] if d == 1 else monomials(5, d)
        hi = {m: t for t, m in enumerate(monomials(5, d1 + d2))}
        return np.array([[hi[tuple(x + y for x, y in zip(a, b))] for b in basis(d2)] for a in basis(d1)])
    nsq = tpl.n_e + tpl.n_r
    if len(tpl.rows) != nsq:
        raise ValueError(f"the template's block over E | R must be square, got {len(tpl.rows)} x {nsq}")
    pattern = np.zeros((nsq, nsq), dtype=bool)
    inside = tpl.fill_index[:, 1] < nsq
    pattern[tpl.fill_index[inside, 0], tpl.fill_index[inside, 1]] = True
    row_pos, col_pos, blk_off = block_triangular(pattern)
    i64 = lambda a: np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
    return Tables(i64(tpl.term_factors), np.ascontiguousarray(tpl.term_coef, dtype=float), i64(gen_of_term),
                  i64(np.cumsum([0] + sizes[:-1])), int(sum(sizes)), i64(pairs), i64(groups),
                  np.ascontiguousarray(inner_coef, dtype=float), i64(inner_pair), i64(mul(1, 1)), i64(mul(2, 1)),
                  i64(mul(2, 2)),
                  i64(tpl.fill_index), len(tpl.rows), tpl.n_e + tpl.n_r, len(tpl.basis), tpl.n_e,
                  i64(tpl.action_rows), i64(tpl.gamma_index), i64(row_pos), i64(col_pos), i64(blk_off))


@lru_cache(maxsize=1)
def load() -> Kernel | None:
    """The kernel, or None where it cannot be built (see :func:`build`) or numpy's LAPACK is not
    found (:func:`numpy_lapack`)."""
    lapack = numpy_lapack()
    if lapack is None:
        return None
    try:
        return Kernel(ctypes.CDLL(str(build(int64=lapack.int64))), lapack)
    except (KernelBuildError, OSError, subprocess.SubprocessError):
        return None
