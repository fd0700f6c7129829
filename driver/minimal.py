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
by Householder QR, the generators' coefficients by grouped products of linear forms, the
template's square block in block triangular order (diagonal blocks of 88, 12 and 3) by numpy's
own LAPACK, the 23x23 eig (dgeev), and the Newton steps with the exact Jacobian, in real
arithmetic at real roots.  The eig is then about half of the time and the LU of the 88 block a
fifth.

The modules: ``feltemplate`` (the problem and its template as data), ``felnumpy`` (the numpy
backend), ``felkernel`` and ``fel_kernel.c`` (the compiled one and its tables); this module holds
the policy: input checks, the choice of backend, the retries in other charts, the solutions.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from . import felnumpy
from .feltemplate import TEMPLATE, Template, data_matrix, focal_from_F, load_template, split_m

__all__ = ["BACKENDS", "N_CHARTS", "RESIDUAL_TOL", "SolverInputError", "TEMPLATE", "Template", "data_matrix",
           "focal_from_F", "load_template", "solve_batch", "solve_f_e_lambda"]


class SolverInputError(ValueError):
    """The input data of the f+E+λ solver have the wrong shape or are not finite."""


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


def solve_chart(xf: np.ndarray, xd: np.ndarray, template: str | None, chart: np.ndarray | None,
                refine_all: bool = False, backend: str = "auto") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """m (k, 23, 12), residuals (k, 23) and the mask of refined roots (k, 23) for k instances in
    one chart, by ``backend`` (see :func:`driver.felnumpy.solve_chart` for the rules both follow)."""
    from . import felkernel
    tpl = load_template(template)
    kernel = _kernel(backend)
    if kernel is None:
        return felnumpy.solve_chart(tpl, xf, xd, chart, NEAR_REAL, refine_all=refine_all)
    out = kernel.solve(felkernel.tables(tpl), xf, xd, chart, NEAR_REAL, refine_all=refine_all)
    return out["m"], out["residual"], out["refined"]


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
        m2, r2, f2 = solve_chart(xf[todo], xd[todo], template, chart, refine_all=return_complex, backend=backend)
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
    X, lam = split_m(m)                                            # (k, 23, 3, 3), (k, 23)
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
