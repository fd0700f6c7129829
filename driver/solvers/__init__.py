"""Minimal solvers for the problems of Distortion Varieties, Tables 1-2, from exported templates.

    >>> from driver.solvers import load_solver
    >>> s = load_solver("E+flambda")
    >>> s.points, s.degree
    (7, 19)
    >>> sols = s.solve(x1, x2)        # (7, 2) arrays, or (B, 7, 2) for a batch

``x1`` are the left image points and ``x2`` the right ones, as in the descriptor "left + X +
right": a camera whose side carries f has K = diag(f, f, 1); an observed point x_d of a camera
with distortion λ stands for the undistorted (x_d, 1 + λ|x_d|^2); and x̃1^T F x̃2 = 0.  Each
solution is a dict with ``"F"`` (3 x 3, unit Frobenius norm), the unknowns by name (``"lam"`` for
one distortion, one-sided or shared; ``"lam1"`` / ``"lam2"`` left / right; ``"f"``) and
``"residual"``; only real solutions are returned unless ``return_complex=True``.

Every problem has the strategy ``"template"`` (the template of ``eliminationTemplate`` in
DistortionVarieties, exported to ``driver/data/templates/``, run by the numpy runtime
:mod:`driver.solvers.numeric`); some have ``"reduced"`` (the template of its reduced formulation,
``Formulation => "Reduced"``: the unknowns are the entries of x the linear conditions leave and
the parameters; :mod:`driver.solvers.reduced`, its roots polished on X_[u] by
:mod:`driver.solvers.polish`); some have ``"greedy"`` (the same formulation with a basis chosen by
greedy row removal, ``BasisSelection => "Greedy"``); E+fλ and f+E+λ have ``"pencil"`` (the
pencil formulation, ``Formulation => "Pencil"``, with a greedy basis: the reduced system's
relation λ c(z) + d(z) = 0 parametrized by its lines z = z* + s v(λ), two unknowns (s, λ), no
spurious solutions, the smallest templates: f+E+λ 16 x 39 with the 23 x 23 action matrix); f+E+λ
has also ``"paper"`` (Section 5's 103 x 126 template with its compiled kernel,
:func:`driver.minimal.solve_f_e_lambda`).  Each problem's default is :data:`DEFAULT_STRATEGY`'s,
the solver measured best (f+E+λ: "pencil").

The null-space formulation's templates take the basis of the action matrix either from the
template (its standard monomials) or per instance by QR with column pivoting among the
permissible monomials (:mod:`driver.solvers.pivoted`); ``basis_selection="auto"`` (the default)
pivots for templates of more than ``pivoted.PIVOTED_COLUMNS`` columns, where the standard basis
is ill-conditioned, and ``Solver.basis`` says which one runs.

The reduced and greedy templates run in a compiled kernel (:mod:`driver.solvers.kernel`, built
with the system's C compiler at first use) where one can be built, in numpy elsewhere;
``load_solver(..., backend="numpy")`` forces numpy, ``backend="c"`` the kernel, and
``Solver.runtime`` says which one runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

# one convergence policy for every solver: Section 5's thresholds and charts (chosen and
# explained in driver.minimal)
from ..minimal import BACKENDS, N_CHARTS, NEAR_REAL, RESIDUAL_TOL, UNREFINED_TOL
from . import kernel, numeric, pivoted, polish, reduced
from .recover import focal_length, split, unknown_name
from .template import TEMPLATES, ProblemTemplate, TemplateError, load_template, template_path

__all__ = ["BASIS_SELECTIONS", "DEFAULT_STRATEGY", "DESCRIPTORS", "FALLBACKS", "POLISHED_TOL", "STRATEGIES", "Solver",
           "SolverInputError", "TemplateError", "load_solver", "normalize"]

#: the thirteen minimal problems of Tables 1 and 2, as DistortionVarieties spells them
DESCRIPTORS = ("F+lambda", "lambda+F+lambda", "lambda1+F+lambda2", "E+lambda", "lambda+E+lambda", "E+flambda",
               "f+E+lambda", "lambdaf+E+flambda", "lambda1+E+lambda2", "f+E+flambda", "lambda+E+flambda",
               "lambda1f+E+flambda2", "lambda1+E+flambda2")
STRATEGIES = ("template", "reduced", "greedy", "pencil", "paper")
#: how the runtime of the null-space formulation picks the basis of the action matrix: the template's
#: standard monomials, per instance by column-pivoted QR (driver.solvers.pivoted), or "auto" (pivoted
#: for templates of more than pivoted.PIVOTED_COLUMNS columns)
BASIS_SELECTIONS = ("auto", "standard", "pivoted")
#: the default strategy where it is not "template": the solver measured best on the problem by our
#: rule (driver.mpreport.measured_best: of those whose misses are not significantly more than the
#: fewest (a binomial test at level MISS_TEST_LEVEL), the current default where its time is within
#: TIME_TOLERANCE (10 %) of the fastest's, else the fastest), in the full sweep of
#: tables/reproduced/dv-minimal-solvers.md, whose section "Default solvers" checks it; f+E+λ: the
#: pencil solver (16 x 39, |B| 23), with which Tables 5-10 are recomputed too
DEFAULT_STRATEGY = {"F+lambda": "greedy", "lambda+F+lambda": "reduced", "lambda1+F+lambda2": "greedy",
                    "E+lambda": "greedy", "lambda+E+lambda": "greedy", "E+flambda": "greedy",
                    "f+E+lambda": "pencil"}
#: a root of the reduced or pencil formulation, polished on X_[u] by Gauss-Newton (kernel.c's
#: polish_points, polish.py), whose residual exceeds this did not converge (our threshold, in place
#: of Section 5's RESIDUAL_TOL = 1e-8 for these solvers): converged, the polish leaves ~1e-16; f+E+λ
#: pencil's roots stopped between 5e-11 and 9e-9 had errors of 1e-6 to 6e-6 where Section 5's solver
#: found 1e-12 on the same scenes, and taken as converged they were neither retried in another chart
#: nor sent to the fallback (20 000 scenes, seed 21: 23 missed with 1e-8, 10 with 1e-11, 9 with
#: 1e-12 at twice the fallbacks; Section 5's solver 11)
POLISHED_TOL = 1e-11
#: "auto": an instance that a solver of the reduced or pencil formulation leaves unstable (some root
#: unconverged in every chart) or singular is solved again by the problem's null-space solver
#: (Section 5's for f+E+λ), whose failures are others (those formulations' charts fix one entry of
#: x and eliminate others, which some scenes make ill-conditioned in every rotation); "none": not
FALLBACKS = ("auto", "none")


class SolverInputError(ValueError):
    """Bad input to a solver: an unknown problem or strategy, or image points of the wrong shape."""


def normalize(descriptor: str) -> str:
    """The package's spelling of a descriptor: λ -> lambda, subscripts -> digits, no spaces."""
    if not isinstance(descriptor, str):
        raise SolverInputError(f"expected a descriptor string such as 'E+flambda', got {descriptor!r}")
    t = descriptor.replace(" ", "").replace("λ", "lambda").replace("₁", "1").replace("₂", "2")
    return t


@lru_cache(maxsize=16)
def _charts(size: int) -> tuple[np.ndarray | None, ...]:
    rng = np.random.default_rng(20161 + size)
    return (None,) + tuple(np.linalg.qr(rng.normal(size=(size, size)))[0] for _ in range(N_CHARTS - 1))


@dataclass
class Solver:
    """A minimal solver: ``points`` correspondences, ``degree`` complex solutions, ``unknowns``."""
    descriptor: str
    strategy: str
    template: ProblemTemplate
    backend: str = "auto"
    basis_selection: str = "auto"
    fallback: str = "auto"
    unknowns: tuple[str, ...] = field(init=False)
    compiled: tuple[kernel.Kernel, kernel.Tables] | None = field(default=None, init=False, repr=False)
    #: the compiled runtime's compact path for the real solutions (_solve_compact); False runs the
    #: full arrays of every root, as for return_complex (the tests compare the two)
    compact: bool = field(default=True, init=False, repr=False)
    _fallback_solver: "Solver | None" = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise SolverInputError(f"unknown backend {self.backend!r}; expected one of {', '.join(BACKENDS)}")
        if self.basis_selection not in BASIS_SELECTIONS:
            raise SolverInputError(f"unknown basis selection {self.basis_selection!r}; expected one of "
                                   f"{', '.join(BASIS_SELECTIONS)}")
        if self.fallback not in FALLBACKS:
            raise SolverInputError(f"unknown fallback {self.fallback!r}; expected one of {', '.join(FALLBACKS)}")
        if self.basis_selection == "pivoted" and (self.strategy == "paper" or self.template.reduced is not None):
            raise SolverInputError(f"{self.descriptor}: basis selection 'pivoted' is for the null-space formulation's "
                                   f"template (strategy 'template'), not strategy {self.strategy!r}")
        focal = ("f",) if self.template.model in ("G", "G'", "G''") else ()
        self.unknowns = tuple(unknown_name(p) for p in self.template.parameters) + focal
        if self.strategy == "paper":
            self.compiled = None       # Section 5's solver picks its own backend
            return
        try:
            self.compiled = kernel.runtime(self.template, self.backend)
        except kernel.KernelUnavailable as exc:
            raise SolverInputError(str(exc)) from exc

    @property
    def runtime(self) -> str:
        """The runtime that solves: "c" (a compiled kernel) or "numpy"."""
        if self.strategy == "paper":
            from ..minimal import _kernel
            return "numpy" if _kernel(self.backend) is None else "c"
        return "numpy" if self.compiled is None else "c"

    @property
    def basis(self) -> str:
        """The basis of the action matrix: "pivoted" (chosen per instance by column-pivoted QR) or
        "standard" (the template's)."""
        if self.strategy == "paper" or self.template.reduced is not None or self.basis_selection == "standard":
            return "standard"
        if self.basis_selection == "pivoted" or self.template.shape[1] > pivoted.PIVOTED_COLUMNS:
            return "pivoted"
        return "standard"

    @property
    def fallback_strategy(self) -> str | None:
        """The strategy that solves again what this solver leaves unstable or singular (FALLBACKS), or None."""
        if self.fallback == "none" or self.strategy == "paper" or self.template.reduced is None:
            return None
        if self.descriptor == "f+E+lambda":
            return "paper"
        return "template" if template_path(self.descriptor).exists() else None

    def fallback_solver(self) -> "Solver | None":
        """The solver of :attr:`fallback_strategy`, loaded at its first use."""
        if self.fallback_strategy is None:
            return None
        if self._fallback_solver is None:
            # the null-space templates have no compiled runtime: "c" means the paper's kernel, else auto
            backend = self.backend if self.fallback_strategy == "paper" or self.backend == "numpy" else "auto"
            self._fallback_solver = load_solver(self.descriptor, self.fallback_strategy, backend=backend)
        return self._fallback_solver

    @property
    def points(self) -> int:
        return self.template.points

    @property
    def degree(self) -> int:
        return self.template.degree

    @property
    def blocks(self) -> tuple[int, int, int]:
        """The template's column blocks |E|, |R|, |B| (eliminated, reduced, basis monomials)."""
        from ..feltemplate import load_template as load_paper_template   # cached there
        t = load_paper_template() if self.strategy == "paper" else self.template
        return (t.n_e, t.n_r, len(t.basis))

    @property
    def shape(self) -> tuple[int, int]:
        if self.strategy == "paper":
            e, r, b = self.blocks
            return (e + r, e + r + b)
        return self.template.shape

    def __repr__(self) -> str:
        return (f"Solver({self.descriptor!r}: {self.points} points, {self.degree} solutions, "
                f"template {self.shape[0]} x {self.shape[1]}, strategy {self.strategy!r}, basis {self.basis!r}, "
                f"runtime {self.runtime!r})")

    def _check(self, x1: Any, x2: Any) -> tuple[np.ndarray, np.ndarray, bool]:
        x1, x2 = np.asarray(x1, dtype=float), np.asarray(x2, dtype=float)
        k = self.points
        if x1.shape != x2.shape:
            raise SolverInputError(f"{self.descriptor}: x1 and x2 must have the same shape, got {x1.shape} and {x2.shape}")
        if x1.ndim not in (2, 3) or x1.shape[-1] != 2 or x1.shape[-2] != k:
            raise SolverInputError(f"{self.descriptor}: expected arrays of shape ({k}, 2) or (B, {k}, 2), got {x1.shape}")
        if not (np.all(np.isfinite(x1)) and np.all(np.isfinite(x2))):
            raise SolverInputError(f"{self.descriptor}: the image points contain NaN or infinite values")
        single = x1.ndim == 2
        return (x1[None], x2[None], True) if single else (x1, x2, False)

    def solve(self, x1: Any, x2: Any, return_complex: bool = False,
              imag_tol: float = 1e-8) -> list[dict[str, Any]] | list[list[dict[str, Any]]]:
        """The solutions of one instance ((k, 2) arrays: a list of dicts) or of a batch ((B, k, 2):
        a list per instance).  A degenerate instance gives an empty list (see :meth:`solve_batch`)."""
        a, b, single = self._check(x1, x2)
        sols = self.solve_batch(a, b, return_complex=return_complex, imag_tol=imag_tol)["solutions"]
        return sols[0] if single else sols

    def solve_batch(self, x1: Any, x2: Any, return_complex: bool = False, imag_tol: float = 1e-8,
                    charts: int = N_CHARTS) -> dict[str, Any]:
        """Like :meth:`solve` for (B, k, 2) arrays, with per-instance ``failed``, ``reason``,
        ``unstable`` (some root still unconverged after ``charts`` charts, or for the reduced and
        pencil formulations charts that disagree on the number of near-real roots, the one kept
        with fewer) and ``fallback`` (solved again by :attr:`fallback_strategy`'s solver, whose
        answer is given)."""
        x1, x2, _ = self._check(x1, x2)
        if not 1 <= charts <= N_CHARTS:
            raise SolverInputError(f"charts must be between 1 and {N_CHARTS}, got {charts}")
        if self.strategy == "paper":
            out = self._paper(x1, x2, return_complex, imag_tol, charts)
            return out | {"fallback": np.zeros(x1.shape[0], dtype=bool)}
        out = self._solve_own(x1, x2, return_complex, imag_tol, charts)
        out["fallback"] = np.zeros(x1.shape[0], dtype=bool)
        redo = np.flatnonzero(out["unstable"] | (out["failed"] & (np.array(out["reason"]) != "degenerate data")))
        fb = self.fallback_solver() if redo.size else None
        if fb is not None:
            again = fb.solve_batch(x1[redo], x2[redo], return_complex=return_complex, imag_tol=imag_tol, charts=charts)
            # its answer where it is stable, or where this solver had none
            take = ~again["failed"] & (~again["unstable"] | out["failed"][redo])
            for i, t in zip(redo[take].tolist(), np.flatnonzero(take).tolist()):
                out["solutions"][i] = again["solutions"][t]
                out["reason"][i] = None
            t = redo[take]
            out["failed"][t], out["unstable"][t], out["fallback"][t] = False, again["unstable"][take], True
        return out

    def _solve_own(self, x1: np.ndarray, x2: np.ndarray, return_complex: bool, imag_tol: float,
                   charts: int) -> dict[str, Any]:
        """solve_batch with this solver's template alone, in its charts."""
        tpl = self.template
        if self.compiled is not None and tpl.reduced is not None and self.compact and not return_complex:
            return self._solve_compact(x1, x2, imag_tol, charts)
        nb, size = x1.shape[0], len(tpl.basis)
        C = numeric.data_matrix(tpl, x1, x2)
        N0, rdiag = numeric.null_space(C)
        degenerate = numeric.degenerate(rdiag)
        m = np.full((nb, size, tpl.n), np.nan, dtype=complex)
        res = np.full((nb, size), np.inf)
        refined = np.zeros((nb, size), dtype=bool)
        tol = POLISHED_TOL if tpl.reduced is not None else RESIDUAL_TOL
        conv = lambda r, f: np.where(f, r <= tol, r <= UNREFINED_TOL)  # noqa: E731
        near = np.zeros(nb, dtype=int)          # the most near-real roots of a chart tried
        todo = np.flatnonzero(~degenerate)
        for c in range(charts):
            if todo.size == 0:
                break
            m2, r2, f2 = self._chart(c, x1[todo], x2[todo], C[todo], N0[todo], return_complex)
            near[todo] = np.maximum(near[todo], np.sum(f2, axis=1))
            better = np.sum(conv(r2, f2), axis=1) > np.sum(conv(res[todo], refined[todo]), axis=1)
            t = todo[better]
            m[t], res[t], refined[t] = m2[better], r2[better], f2[better]
            todo = todo[~np.all(conv(res[todo], refined[todo]), axis=1)]
        singular = ~degenerate & ~np.any(np.isfinite(res), axis=1)
        reason = ["degenerate data" if d else "singular elimination template" if s else None
                  for d, s in zip(degenerate, singular)]
        sols = self._solutions(m, res, refined, return_complex, imag_tol)
        unstable = ~degenerate & ~singular & ~np.all(conv(res, refined), axis=1)
        if tpl.reduced is not None:
            # charts that disagree on the number of near-real roots, the one kept with fewer: a
            # real pair may have turned complex there (complex roots are not polished), so the
            # fallback decides (f+E+λ pencil, 20 000 scenes each of seeds 22 and 23: misses 15 and
            # 12 -> 14 and 11, fewer real solutions than Section 5's solver 12 -> 9 (seed 22), at
            # 0.3 % more fallbacks)
            unstable |= ~degenerate & ~singular & (np.sum(refined, axis=1) < near)
        return {"solutions": sols, "failed": degenerate | singular, "reason": reason, "unstable": unstable}

    def _solve_compact(self, x1: np.ndarray, x2: np.ndarray, imag_tol: float, charts: int) -> dict[str, Any]:
        """_solve_own by the kernel's compact output (the real solutions of the reduced and pencil
        formulations): per chart only the roots computed, kept per instance from the chart with
        the most converged roots, the same rule and result as the full arrays."""
        tpl, (K, _) = self.template, self.compiled
        nb, size = x1.shape[0], len(tpl.basis)
        C = numeric.data_matrix(tpl, x1, x2)
        N0, rdiag = numeric.null_space(C)
        degenerate = numeric.degenerate(rdiag)
        kept = np.full(nb, -1)                  # the chart kept, -1 for none
        best = np.zeros(nb, dtype=np.int64)     # its converged roots (the clearly complex ones count)
        refined = np.zeros(nb, dtype=np.int64)  # its near-real roots
        near = np.zeros(nb, dtype=np.int64)     # the most near-real roots of a chart tried
        done = []
        todo = np.flatnonzero(~degenerate)
        for c in range(charts):
            if todo.size == 0:
                break
            inst, m, res, ref, failed = self._chart_compact(c, x1[todo], x2[todo], C[todo], N0, todo)
            conv = np.where(ref, res <= POLISHED_TOL, res <= UNREFINED_TOL)
            nt = todo.size
            loc = np.searchsorted(todo, inst)
            ngood = size - np.bincount(loc, minlength=nt) + np.bincount(loc, weights=conv, minlength=nt).astype(np.int64)
            ngood[failed] = 0
            nref = np.bincount(loc, weights=ref, minlength=nt).astype(np.int64)
            near[todo] = np.maximum(near[todo], nref)
            better = ngood > best[todo]
            t = todo[better]
            kept[t], best[t], refined[t] = c, ngood[better], nref[better]
            done.append((inst, m, res, ref))
            todo = todo[best[todo] < size]
        singular = ~degenerate & (kept < 0)
        reason = ["degenerate data" if d else "singular elimination template" if s else None
                  for d, s in zip(degenerate, singular)]
        unstable = ~degenerate & ~singular & (best < size)
        # charts that disagree on the number of near-real roots (see _solve_own)
        unstable |= ~degenerate & ~singular & (refined < near)
        parts = [(inst[s], m[s], res[s]) for c, (inst, m, res, ref) in enumerate(done)
                 for s in [ref & (kept[inst] == c) & np.all(np.isfinite(m), axis=-1)]]
        inst = np.concatenate([p[0] for p in parts]) if parts else np.zeros(0, dtype=np.int64)
        order = np.argsort(inst, kind="stable")
        m = np.concatenate([p[1] for p in parts])[order] if parts else np.zeros((0, tpl.n), dtype=complex)
        res = np.concatenate([p[2] for p in parts])[order] if parts else np.zeros(0)
        sols = self._solutions_compact(nb, inst[order], m, res, imag_tol)
        return {"solutions": sols, "failed": degenerate | singular, "reason": reason, "unstable": unstable}

    def _chart_compact(self, c: int, x1: np.ndarray, x2: np.ndarray, C: np.ndarray, N0: np.ndarray,
                       todo: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """_chart by the kernel's compact output for the instances todo: per root computed its
        instance (an index into N0), m, residual and refined flag, and per instance of todo whether
        it failed; the near-real roots polished in place on X_[u]."""
        tpl, (K, tb) = self.template, self.compiled
        M1, M2 = reduced.chart_maps(N_CHARTS)[c]
        Cr = C if c == 0 else numeric.data_matrix(tpl, x1 @ M1.T, x2 @ M2.T)
        inst, m, res, ref, failed = reduced.solve_chart_compact(tpl, Cr, NEAR_REAL, K, tb)
        inst = todo[inst]
        if c:
            m = m @ reduced.chart_coordinate_map(tpl, c, N_CHARTS)
        sel = np.flatnonzero(ref & np.all(np.isfinite(m), axis=-1))
        if sel.size == m.shape[0]:
            _, res = K.polish(kernel.polish_tables(tpl.reduced.model), N0, m, 3, inst=inst, inplace=True)
        elif sel.size:
            m[sel], res[sel] = K.polish(kernel.polish_tables(tpl.reduced.model), N0, m[sel], 3, inst=inst[sel])
        return inst, m, res, ref, failed

    def _solutions_compact(self, nb: int, inst: np.ndarray, m: np.ndarray, res: np.ndarray,
                           imag_tol: float) -> list[list[dict[str, Any]]]:
        """_solutions for the refined roots m (P, n) of the instances inst (sorted), by the
        kernel's finish_points (F, the parameters and f of the real ones)."""
        tpl, (K, _) = self.template, self.compiled
        out: list[list[dict[str, Any]]] = [[] for _ in range(nb)]
        r = K.finish(kernel.finish_tables(tpl), m, imag_tol)
        real = r["real"]
        names = [unknown_name(p) for p in tpl.parameters]
        cols = [r["params"][real, q].tolist() for q in range(len(names))]
        if "f" in self.unknowns:
            names = names + ["f"]
            f = r["f"][real] if tpl.model != "G" else focal_length(tpl.model, r["F"][real])
            cols.append(f.tolist())
        keys = ("F", *names, "real", "residual")
        Fl = list(r["F"][real])
        n = int(real.sum())
        for b, sol in zip(inst[real].tolist(), _records(keys, [Fl, *cols, [True] * n, res[real].tolist()])):
            out[b].append(sol)
        return out

    def _chart(self, c: int, x1: np.ndarray, x2: np.ndarray, C: np.ndarray, N0: np.ndarray,
               return_complex: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """m, residuals and the refined mask in chart c: the null space in another basis, or for
        the reduced formulation the images rotated (:mod:`driver.solvers.reduced`)."""
        tpl = self.template
        if tpl.reduced is None:
            chart = _charts(tpl.s + 1)[c]
            eigen = pivoted.eigen_stage if self.basis == "pivoted" else None
            return numeric.solve_chart(tpl, N0 if chart is None else N0 @ chart, NEAR_REAL, refine_all=return_complex,
                                       eigen=eigen)
        M1, M2 = reduced.chart_maps(N_CHARTS)[c]
        Cr = C if c == 0 else numeric.data_matrix(tpl, x1 @ M1.T, x2 @ M2.T)
        m, res, near = reduced.solve_chart(tpl, Cr, NEAR_REAL, refine_all=return_complex, compiled=self.compiled)
        if c:
            m = m @ reduced.chart_coordinate_map(tpl, c, N_CHARTS)
        # the near-real roots polished and judged on X_[u] itself, as the null-space solvers'
        # roots; the others by the template's equations
        if self.compiled is not None:
            m, r = kernel.polish(self.compiled[0], tpl.reduced.model, N0, m, near)
            res[near] = r[near]
            return m, res, near
        m = polish.polish(tpl.reduced.model, N0, m, near)
        res[near] = polish.residuals(tpl.reduced.model, m[near])
        return m, res, near

    def _solutions(self, m: np.ndarray, res: np.ndarray, refined: np.ndarray, return_complex: bool,
                   imag_tol: float) -> list[list[dict[str, Any]]]:
        tpl = self.template
        out: list[list[dict[str, Any]]] = [[] for _ in range(m.shape[0])]
        # only the finite refined roots, gathered first: the clearly complex ones are most of them
        bs, ks = np.nonzero(np.all(np.isfinite(m), axis=-1) & refined)
        mm = m[bs, ks]
        mm = mm / np.linalg.norm(mm, axis=-1, keepdims=True)
        phase = np.take_along_axis(mm, np.argmax(np.abs(mm), axis=-1)[:, None], axis=-1)
        mm = mm * (np.abs(phase) / phase)                  # a real solution becomes real
        real = np.max(np.abs(mm.imag), axis=-1, initial=0.0) < imag_tol
        keep = real | return_complex
        bs, ks, mm, rs = bs[keep], ks[keep], mm[keep], real[keep]
        Fs, lams = split(tpl, mm)
        Fs = Fs / np.linalg.norm(Fs, axis=(-2, -1), keepdims=True)
        names = [unknown_name(p) for p in tpl.parameters]
        # converted to Python numbers in bulk (a dict per solution is the cost)
        cols = [np.where(rs, lams[:, q].real, np.nan).tolist() if not return_complex else
                [float(v.real) if r else complex(v) for v, r in zip(lams[:, q].tolist(), rs.tolist())]
                for q in range(len(names))]
        if "f" in self.unknowns:
            names = names + ["f"]
            cols.append(np.where(rs, focal_length(tpl.model, Fs.real), np.nan).tolist())
        keys = ("F", *names, "real", "residual")
        Fl = list(np.ascontiguousarray(Fs.real)) if not return_complex else \
            [F.real if r else F for F, r in zip(Fs, rs.tolist())]
        for b, sol in zip(bs.tolist(), _records(keys, [Fl, *cols, rs.tolist(), res[bs, ks].tolist()])):
            out[b].append(sol)
        return out

    def _paper(self, x1: np.ndarray, x2: np.ndarray, return_complex: bool, imag_tol: float,
               charts: int) -> dict[str, Any]:
        from ..minimal import solve_batch
        r = solve_batch(x1, x2, return_complex=return_complex, imag_tol=imag_tol, charts=charts, backend=self.backend)
        return {k: r[k] for k in ("solutions", "failed", "reason", "unstable")}


def _records(keys: tuple[str, ...], columns: list[list]) -> list[dict[str, Any]]:
    """One dict per row of ``columns`` (one list per key): a dict display with the keys bound to
    names is ~2x faster than dict(zip(keys, row)), and there is one dict per solution."""
    rows = zip(*columns)
    if len(keys) == 4:
        k0, k1, k2, k3 = keys
        return [{k0: a, k1: b, k2: c, k3: d} for a, b, c, d in rows]
    if len(keys) == 5:
        k0, k1, k2, k3, k4 = keys
        return [{k0: a, k1: b, k2: c, k3: d, k4: e} for a, b, c, d, e in rows]
    if len(keys) == 6:
        k0, k1, k2, k3, k4, k5 = keys
        return [{k0: a, k1: b, k2: c, k3: d, k4: e, k5: f} for a, b, c, d, e, f in rows]
    return [dict(zip(keys, row)) for row in rows]


def load_solver(descriptor: str, strategy: str | None = None, template: str | None = None,
                backend: str = "auto", basis_selection: str = "auto", fallback: str = "auto") -> Solver:
    """The solver of one of :data:`DESCRIPTORS` (λ may be written λ).  ``strategy``: "template"
    (the null-space formulation's template), "reduced" (the reduced formulation's, where one is
    exported), "greedy" (the reduced formulation's with a greedy basis, where one is exported),
    "pencil" (the pencil formulation's, where one is exported) or "paper" (f+E+λ only); the default is :data:`DEFAULT_STRATEGY`'s, else "template".
    ``template``: another template file of the same problem (its formulation is the file's).
    ``backend``: "auto" (the compiled kernel where it runs: the reduced formulation's square
    templates and the paper's, built with the system's C compiler at first use; numpy
    elsewhere), "c" (the kernel, an error where it cannot run) or "numpy".  ``basis_selection``
    (strategy "template"): one of :data:`BASIS_SELECTIONS`.  ``fallback`` (strategies "reduced",
    "greedy", "pencil"): one of :data:`FALLBACKS`."""
    d = normalize(descriptor)
    if d not in DESCRIPTORS:
        raise SolverInputError(f"unknown minimal problem {descriptor!r}; expected one of {', '.join(DESCRIPTORS)}")
    strategy = strategy or DEFAULT_STRATEGY.get(d, "template")
    if strategy not in STRATEGIES:
        raise SolverInputError(f"unknown strategy {strategy!r}; expected one of {', '.join(STRATEGIES)}")
    if strategy == "paper" and d != "f+E+lambda":
        raise SolverInputError(f"strategy 'paper' exists for f+E+lambda only (Section 5), not {d}")
    if strategy in ("reduced", "greedy", "pencil") and template is None and not template_path(d, strategy).exists():
        basis = " --basis-selection Greedy" if strategy != "reduced" else ""
        form = "Pencil" if strategy == "pencil" else "Reduced"
        raise SolverInputError(f"{d} has no template for strategy {strategy!r} (python3 -m driver template "
                               f"--problem {d} --formulation {form} --multipliers Lift{basis} writes one)")
    # the paper's solver keeps its own template; the general one's file gives the problem's data
    path = template or str(template_path(d, "template" if strategy == "paper" else strategy))
    try:
        tpl = load_template(str(path))
    except TemplateError as exc:
        raise SolverInputError(f"{d}: {exc}") from exc
    if tpl.descriptor != d:
        raise SolverInputError(f"{path}: a template of {tpl.descriptor}, not of {d}")
    return Solver(d, strategy, tpl, backend, basis_selection, fallback)
