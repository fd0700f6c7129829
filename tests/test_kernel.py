"""The compiled runtime of the reduced formulation (driver/solvers/kernel.c): its expansion of the
generators, its roots and polishing against the numpy runtime's, its near-real eigenvectors
against all of them, the solvers' answers with either backend, and the backend errors."""

from __future__ import annotations

import numpy as np
import pytest

from driver import felkernel
from driver.solvers import DESCRIPTORS, SolverInputError, kernel, load_solver, numeric, polish, reduced
from driver.solvers.scenes import problem_scenes
from driver.solvers.template import template_path

SOLVERS = [(d, st) for st in ("reduced", "greedy") for d in DESCRIPTORS if template_path(d, st).exists()]


@pytest.fixture(scope="module")
def K():
    k = kernel.load()
    if k is None:
        pytest.skip("no C compiler or numpy LAPACK here")
    return k


def _inputs(s, n, seed):
    tpl = s.template
    x1, x2, truth = problem_scenes(tpl, n, seed)
    C = numeric.data_matrix(tpl, x1, x2)
    L, bad = reduced.linear_forms(tpl, C)
    red = tpl.reduced
    X = np.concatenate([L[:, red.pivots, :len(red.free)].reshape(n, -1), np.ones((n, 1))], axis=1)
    return C, L, X


@pytest.mark.parametrize("desc, strategy", SOLVERS)
def test_the_kernel_expands_the_generators_and_finds_the_roots_of_the_numpy_runtime(K, desc, strategy):
    s = load_solver(desc, strategy, backend="numpy")
    tpl, tb = s.template, kernel.tables(s.template)
    if tb is None:
        pytest.skip("not a square template")
    C, L, X = _inputs(s, 20, seed=3)
    out = K.solve(tb, X, 1e-2, refine_all=True)
    P = reduced.polynomials(tpl, L)
    assert np.allclose(out["coefficients"], P.reshape(20, -1), rtol=1e-12, atol=1e-13 * np.abs(P).max())
    assert np.all(out["status"] == 0)
    y_np = numeric.eigen_stage(tpl, L, [P])
    # the true root, unpolished, as accurate as numpy's (the greedy templates' other, complex roots
    # are ill-conditioned and differ between the two LU orders: they are not compared)
    truth = _truth_m(s, 20, seed=3)
    e_c, e_np = _root_error(out["m"], truth), _root_error(reduced.coordinates(tpl, L, y_np), truth)
    assert np.median(e_c) < 1e-6 and np.sum(e_c > 1e-3) <= np.sum(e_np > 1e-3) + 1
    # m at the roots is the numpy runtime's coordinates of the same y
    m_np = reduced.coordinates(tpl, L, out["y"])
    assert np.allclose(out["m"], m_np, rtol=1e-10, atol=1e-12)


def _truth_m(s, n, seed):
    _, _, truth = problem_scenes(s.template, n, seed)
    par = [truth[k] for k in s.unknowns if k != "f"]
    return np.array([[np.prod([par[q][b] ** e[q] for q in range(len(e))]) * truth["F"][b, i, j]
                      for i, j, e in s.template.coordinates] for b in range(n)])


def _root_error(m, truth):
    """Per instance the angle between the truth and the root nearest it."""
    u = m / np.linalg.norm(m, axis=-1, keepdims=True)
    t = truth / np.linalg.norm(truth, axis=-1, keepdims=True)
    cos = np.nanmax(np.abs(np.einsum("brn,bn->br", np.conj(u), t)), axis=1)
    return np.arccos(np.minimum(cos, 1.0))


FORMS = SOLVERS + [(d, "pencil") for d in DESCRIPTORS if template_path(d, "pencil").exists()]


@pytest.mark.parametrize("desc, strategy", FORMS)
def test_the_kernels_forms_are_the_numpy_runtimes(K, desc, strategy):
    s = load_solver(desc, strategy, backend="numpy")
    tpl, n = s.template, 30
    x1, x2, _ = problem_scenes(tpl, n, seed=6)
    C = numeric.data_matrix(tpl, x1, x2)
    L, bad = reduced.linear_forms(tpl, C)
    if tpl.pencil is not None:
        L, bad = reduced.pencil_forms(tpl, L, bad)
        rows = L[:, :tpl.n, :]
    else:
        rows = L[:, tpl.reduced.pivots, :len(tpl.reduced.free)]
    X, ok = K.forms(kernel.form_tables(tpl), C)
    assert ok.tolist() == (~bad).tolist() == [True] * n
    X0 = np.concatenate([rows.reshape(n, -1), np.ones((n, 1))], axis=1)
    assert np.allclose(X, X0, rtol=1e-9, atol=1e-11 * np.abs(X0).max())


def test_the_kernels_forms_flag_singular_instances_only(K, monkeypatch):
    s = load_solver("f+E+lambda", "pencil")
    tpl = s.template
    x1, x2, _ = problem_scenes(tpl, 4, seed=1)
    C = numeric.data_matrix(tpl, x1, x2)
    C[1][:, tpl.reduced.pivots] = 0.0                 # a singular pivot block
    C[2, 0, 0] = np.nan                               # data that are not finite
    ft = kernel.form_tables(tpl)
    X, ok = K.forms(ft, C)
    assert ok.tolist() == [True, False, False, True] and np.isfinite(X[[0, 3]]).all()
    assert np.allclose(X[[0, 3]], K.forms(ft, C[[0, 3]])[0], rtol=0, atol=0)
    monkeypatch.setattr(reduced, "PENCIL_COND", 1.0)  # every pencil's lines "parallel"
    assert not K.forms(ft, C)[1].any()
    monkeypatch.setattr(reduced, "PIVOT_COND", 1.0)   # every pivot block "singular"
    g = load_solver("F+lambda", "greedy").template
    assert not K.forms(kernel.form_tables(g), numeric.data_matrix(g, *problem_scenes(g, 2, 1)[:2]))[1].any()


def test_only_the_near_real_eigenvectors_are_computed_and_they_are_as_accurate_as_dgeevs(K):
    s = load_solver("f+E+lambda", "greedy")
    tpl, tb, n = s.template, kernel.tables(s.template), 60
    C, _, X = _inputs(s, n, seed=5)
    near = K.solve(tb, X, 1e-2)
    full = K.solve(tb, X, 1e-2, refine_all=True)
    skipped = ~near["refined"] & (near["residual"] == 0)
    assert skipped.any() and np.all(np.isnan(near["y"][skipped]))
    for b in range(n):      # the same near-real roots as dgeev's eigenvalues
        mine = near["y"][b][near["refined"][b]]
        assert len(mine) == int(np.sum(np.all(np.abs(full["y"][b].imag) <= 1e-2 * (1 + np.abs(full["y"][b])), axis=-1)))
    # each near-real root (the kernel's eigenvalues, the chains' eigenvectors) and dgeev's nearest
    # one against the root polished from it on X_[u], where that converged: as accurate (dgeev's
    # iteration is not the truth: the kernel's differs from it most where both are off)
    N0, _ = numeric.null_space(C)
    ref, res = kernel.polish(K, tpl.reduced.model, N0, near["m"], near["refined"])
    ok = near["refined"] & (res <= 1e-11)
    unit = lambda m: m / np.linalg.norm(m, axis=-1, keepdims=True)  # noqa: E731
    err_mine, err_dgeev = [], []
    for b in range(n):
        r = unit(ref[b][ok[b]])
        for m, out in ((near["m"][b][ok[b]], err_mine), (full["m"][b], err_dgeev)):
            u = unit(m)                                            # the sine of the angle to r
            sin = np.linalg.norm(u[:, None, :] - (u @ np.conj(r).T)[:, :, None] * r[None], axis=-1)
            out += list(np.nanmin(sin, axis=0))
    err_mine, err_dgeev = np.array(err_mine), np.array(err_dgeev)
    assert len(err_mine) > 300 and np.median(err_mine) < 1e-9
    assert np.sum(err_mine > 1e-6) <= np.sum(err_dgeev > 1e-6) + 3
    assert np.quantile(err_mine, 0.9) < 3 * np.quantile(err_dgeev, 0.9)


def test_the_compiled_polishing_is_the_numpy_one(K):
    s = load_solver("E+lambda", "greedy", backend="numpy")
    tpl = s.template
    x1, x2, truth = problem_scenes(tpl, 3, seed=4)
    C = numeric.data_matrix(tpl, x1, x2)
    N, _ = numeric.null_space(C)
    rng = np.random.default_rng(1)
    F, lam = truth["F"], truth["lam"]
    m = np.array([[lam[b] ** e[0] * F[b, i, j] for i, j, e in tpl.coordinates] for b in range(3)])
    start = (m + 1e-5 * rng.normal(size=m.shape))[:, None, :].astype(complex)
    start = np.concatenate([start, start + 1e-6j], axis=1)            # a real and a complex point each
    mask = np.ones((3, 2), dtype=bool)
    a = polish.polish(tpl.reduced.model, N, start, mask, steps=2)
    b, r = kernel.polish(K, tpl.reduced.model, N, start, mask, steps=2)
    assert np.allclose(a, b, rtol=1e-9, atol=1e-12)
    assert np.allclose(r, polish.residuals(tpl.reduced.model, a), rtol=1e-6, atol=1e-15)
    assert np.all(b[:, 0].imag == 0) and np.all(r[:, 0] < 1e-12)


@pytest.mark.parametrize("desc, strategy", [("F+lambda", "greedy"), ("E+flambda", "greedy"), ("f+E+lambda", "reduced")])
def test_both_backends_find_the_same_real_solutions(desc, strategy):
    c, n = load_solver(desc, strategy, backend="c"), load_solver(desc, strategy, backend="numpy")
    assert c.runtime == "c" and n.runtime == "numpy"
    x1, x2, _ = problem_scenes(c.template, 20, seed=9)
    a, b = c.solve(x1, x2), n.solve(x1, x2)
    name = c.unknowns[0]
    agree = sum(len(sa) == len(sb) and np.allclose(sorted(q[name] for q in sa), sorted(q[name] for q in sb),
                                                   rtol=1e-8, atol=1e-10) for sa, sb in zip(a, b))
    assert agree >= 19


def test_the_compiled_solver_is_reproducible_and_returns_complex_roots_on_request():
    s = load_solver("E+lambda", "greedy", backend="c")
    x1, x2, _ = problem_scenes(s.template, 10, seed=2)
    a, b = s.solve(x1, x2), s.solve(x1, x2)
    assert [[q["lam"] for q in x] for x in a] == [[q["lam"] for q in x] for x in b]
    full = s.solve(x1[0], x2[0], return_complex=True)
    assert len(full) == s.degree and sum(q["real"] for q in full) == len(a[0])


def test_backend_errors_are_named(monkeypatch, tmp_path):
    with pytest.raises(SolverInputError, match="unknown backend 'fortran'"):
        load_solver("F+lambda", "greedy", backend="fortran")
    with pytest.raises(SolverInputError, match="backend 'c' runs square templates of the reduced formulation"):
        load_solver("E+lambda", "template", backend="c")
    assert load_solver("E+lambda", "template").runtime == "numpy"
    monkeypatch.setenv("CC", "/nonexistent/cc")
    monkeypatch.setenv("ALGVISION_CACHE", str(tmp_path))
    monkeypatch.setattr(kernel, "load", lambda: None)
    with pytest.raises(SolverInputError, match="backend 'c': the C kernel cannot be built: no C compiler"):
        load_solver("F+lambda", "greedy", backend="c")
    s = load_solver("F+lambda", "greedy")          # auto falls back to numpy, and says so
    assert s.runtime == "numpy" and "runtime 'numpy'" in repr(s)
    x1, x2, _ = problem_scenes(s.template, 3, seed=1)
    assert not s.solve_batch(x1, x2)["failed"].any()
    monkeypatch.setattr(felkernel, "numpy_lapack", lambda: None)
    with pytest.raises(SolverInputError, match="numpy's LAPACK was not found"):
        load_solver("F+lambda", "greedy", backend="c")


def test_an_mp_job_records_its_runtime():
    from driver.mpjobs import run_mp_job
    r = run_mp_job({"kind": "mp", "problem": "F+lambda", "strategy": "greedy", "seed": 1, "count": 5})
    assert r["runtime"] == "c" and r["missed"] == 0


def test_the_block_form_of_the_lu_is_kept_only_where_it_saves_half_the_flops():
    # one 8 x 8 block and two 1 x 1 blocks (upper triangular couplings): 8^3 + 2 > 10^3 / 2
    big = np.triu(np.ones((10, 10), dtype=bool))
    big[:8, :8] = True
    row, col, off = kernel.lu_blocks(big)
    assert off.tolist() == [0, 10] and row.tolist() == col.tolist() == list(range(10))
    # five 2 x 2 blocks: 5 * 8 <= 500, the block form, each block irreducible
    small = np.triu(np.ones((10, 10), dtype=bool))
    for i in range(0, 10, 2):
        small[i + 1, i] = True
    row, col, off = kernel.lu_blocks(small)
    assert np.diff(off).tolist() == [2] * 5
    assert sorted(row.tolist()) == sorted(col.tolist()) == list(range(10))
    # the solvers: lambda+E+lambda reduced (87 + six 1 x 1 blocks before) is one LU now; f+E+lambda
    # greedy keeps its 15 blocks
    assert len(load_solver("lambda+E+lambda", "reduced").compiled[1].blk_off) == 2
    assert len(load_solver("f+E+lambda", "greedy").compiled[1].blk_off) == 16


def _hessenberg(rng, n):
    return np.triu(rng.normal(size=(n, n)), -1)


@pytest.mark.parametrize("n", [1, 2, 3, 8, 23, 52])
def test_the_kernels_double_shift_qr_finds_numpys_eigenvalues(K, n):
    rng = np.random.default_rng(n)
    for _ in range(20):
        H = _hessenberg(rng, n)
        w, status = K.hessenberg_eigenvalues(H)
        assert status == 0
        ref = np.linalg.eigvals(H)
        # each eigenvalue matched to numpy's (a complex pair: the one with positive part first)
        d = np.abs(w[:, None] - ref[None, :]).min(axis=1)
        assert np.all(d <= 1e-8 * (1 + np.abs(ref).max()))
        pairs = np.flatnonzero(w.imag > 0)
        assert np.allclose(w[pairs + 1], np.conj(w[pairs]))


def test_the_kernels_double_shift_qr_on_structured_matrices(K):
    # a split matrix (zero subdiagonal), repeated and isolated eigenvalues, a rotation, a companion
    split = np.triu(np.arange(1.0, 37.0).reshape(6, 6), -1)
    split[3, 2] = 0.0
    rot = np.array([[0.0, -1.0], [1.0, 0.0]])
    comp = np.zeros((10, 10))
    comp[1:, :-1] = np.eye(9)
    comp[:, -1] = -np.polynomial.polynomial.polyfromroots(np.arange(1.0, 11.0))[:-1]
    for H, tol in [(split, 1e-9), (np.diag([2.0, 2.0, 2.0, -1.0]), 0.0), (rot, 1e-15), (comp, 1e-4)]:
        w, status = K.hessenberg_eigenvalues(H)
        assert status == 0
        ref = np.linalg.eigvals(H)
        assert np.all(np.abs(w[:, None] - ref[None, :]).min(axis=1) <= tol * (1 + np.abs(ref).max()))
    w, _ = K.hessenberg_eigenvalues(rot)
    assert np.allclose(sorted(w.imag), [-1.0, 1.0]) and w[0].imag > 0


def test_inverse_iteration_gives_the_chains_eigenvectors(K):
    # kernel.c's inverse iteration on the Hessenberg matrix (where a chain vector is not finite, or
    # the action rows make no chains) against the chains' vectors, on the same near-real roots
    import dataclasses
    s = load_solver("f+E+lambda", "pencil")
    tpl, tb = s.template, kernel.tables(s.template)
    x1, x2, truth = problem_scenes(tpl, 40, 6)
    C = numeric.data_matrix(tpl, x1, x2)
    X, ok = K.forms(kernel.form_tables(tpl), C)
    assert ok.all()
    a = K.solve(tb, X, 1e-2)
    b = K.solve(dataclasses.replace(tb, chains=0), X, 1e-2)
    assert a["refined"].tolist() == b["refined"].tolist() and a["refined"].sum() > 200
    assert not np.array_equal(a["m"][a["refined"]], b["m"][b["refined"]])     # another computation
    N0, _ = numeric.null_space(C)
    ma, ra = kernel.polish(K, tpl.reduced.model, N0, a["m"], a["refined"])
    mb, rb = kernel.polish(K, tpl.reduced.model, N0, b["m"], b["refined"])
    both = a["refined"] & (ra <= 1e-11) & (rb <= 1e-11)
    assert both.sum() >= 0.95 * a["refined"].sum()
    unit = lambda m: m / np.linalg.norm(m, axis=-1, keepdims=True) * np.sign(m[..., :1].real)  # noqa: E731
    assert np.allclose(unit(ma[both]), unit(mb[both]), atol=1e-9)
    # unpolished, both as close to the polished roots
    ea = np.linalg.norm(unit(a["m"][both]) - unit(ma[both]), axis=-1)
    eb = np.linalg.norm(unit(b["m"][both]) - unit(mb[both]), axis=-1)
    assert np.median(ea) < 1e-8 and np.median(eb) < 1e-8
