"""The compiled kernel of the f+E+λ solver (driver/fel_kernel.c via driver/felkernel.py) against
the numpy code, its build, and its errors."""

from __future__ import annotations

import numpy as np
import pytest

from driver import felkernel, felnumpy
from driver import minimal as mm
from driver.minimal import SolverInputError, load_template, solve_batch
from driver.scenes import paper_scenes


@pytest.fixture(scope="module")
def kernel():
    k = mm._kernel("c")
    assert k is not None
    return k


def test_numpy_lapack_is_found_with_its_integer_width():
    lapack = felkernel.numpy_lapack()
    assert lapack is not None and set(lapack.symbols) == set(felkernel.ROUTINES)
    # numpy's wheels use 64-bit LAPACK integers and name their symbols ..._64_
    assert lapack.int64 == lapack.symbols["getrf"].endswith("_64_")


def test_null_space_coefficients_and_template_fill(kernel):
    """Steps 1-3 in C: N is an orthonormal basis of the data's null space, the coefficients are
    the exact expansion of the generators at m = N g~ (to rounding), and the two blocks are the
    template filled from them, as the numpy code fills it."""
    tpl = load_template()
    tables = felkernel.tables(tpl)
    xf, xd, _ = paper_scenes(5, 2)
    N, coef, AT, AB = kernel.fill(tables, xf, xd, None)
    C = mm.data_matrix(xf, xd)
    assert np.abs(C @ N).max() <= 1e-12 * np.abs(C).max()
    assert np.allclose(np.swapaxes(N, 1, 2) @ N, np.eye(5), atol=1e-14)
    exact = felnumpy.generator_coefficients_exact(tpl, N)
    assert np.abs(coef - exact).max() <= 1e-14 * np.abs(exact).max()
    A = np.zeros((5, len(tpl.rows) * len(tpl.columns)))
    A[:, tpl.flat_fill] = coef[:, tpl.fill_index[:, 2]]
    A = A.reshape(5, len(tpl.rows), len(tpl.columns))
    nsq = tpl.n_e + tpl.n_r
    assert np.array_equal(AT, np.swapaxes(A[:, :, :nsq], 1, 2)) and np.array_equal(AB, A[:, :, nsq:])
    # a chart multiplies the basis from the right
    chart = mm._charts()[1]
    assert np.allclose(kernel.fill(tables, xf, xd, chart)[0], N @ chart, atol=1e-14)


def test_block_triangular_form_of_the_template():
    """The square block of the shipped template is block upper triangular after the computed
    permutations, with a nonzero diagonal; its blocks have 88, 12 and 3 columns, and the 8
    columns R all lie in the first one."""
    tpl = load_template()
    t = felkernel.tables(tpl)
    nsq = tpl.n_e + tpl.n_r
    pat = np.zeros((nsq, nsq), dtype=bool)
    inside = tpl.fill_index[:, 1] < nsq
    pat[tpl.fill_index[inside, 0], tpl.fill_index[inside, 1]] = True
    assert sorted(t.row_pos) == list(range(nsq)) and sorted(t.col_pos) == list(range(nsq))
    P = np.zeros_like(pat)
    P[np.ix_(t.row_pos, t.col_pos)] = pat
    block = np.searchsorted(t.blk_off, np.arange(nsq), side="right") - 1
    r, c = np.nonzero(P)
    assert np.all(block[c] >= block[r]) and P.diagonal().all()
    assert np.diff(t.blk_off).tolist() == [88, 12, 3]
    assert np.all(t.col_pos[tpl.n_e:] < 88)


def test_block_triangular_on_small_patterns():
    # a 2x2-block lower triangular pattern, rows and columns shuffled: two irreducible blocks
    pat = np.array([[1, 1, 0, 0], [1, 1, 0, 0], [1, 0, 1, 1], [0, 1, 1, 1]], dtype=bool)
    rng = np.random.default_rng(3)
    rp, cp = rng.permutation(4), rng.permutation(4)
    shuffled = pat[np.ix_(rp, cp)]
    row_pos, col_pos, off = felkernel.block_triangular(shuffled)
    P = np.zeros_like(shuffled)
    P[np.ix_(row_pos, col_pos)] = shuffled
    assert off.tolist() == [0, 2, 4] and np.all(P[2:, :2] == 0) and P.diagonal().all()
    # a full pattern is one block; a structurally singular one is refused
    assert felkernel.block_triangular(np.ones((3, 3), dtype=bool))[2].tolist() == [0, 3]
    with pytest.raises(ValueError, match="structurally singular"):
        felkernel.block_triangular(np.array([[1, 1], [0, 0]], dtype=bool))


def test_backends_agree_on_the_real_solutions():
    """On 200 noise-free scenes the kernel and the numpy code return the same number of real
    solutions for at least 99% of the instances, and where they do, the same λ (sorted) to 1e-8
    relative for 99% of the solutions.  (They differ in the null-space basis and in exact vs
    interpolated coefficients, so an ill-conditioned instance may differ.)"""
    xf, xd, _ = paper_scenes(200, 5)
    c, n = solve_batch(xf, xd, backend="c"), solve_batch(xf, xd, backend="numpy")
    assert c["backend"] == "c" and n["backend"] == "numpy"
    same = [len(a) == len(b) for a, b in zip(c["solutions"], n["solutions"])]
    assert np.mean(same) >= 0.99
    diff = []
    for a, b, s in zip(c["solutions"], n["solutions"], same):
        if s:
            la, lb = np.sort([q["lam"] for q in a]), np.sort([q["lam"] for q in b])
            diff.extend(np.abs(la - lb) / np.maximum(1, np.abs(lb)))
    assert np.quantile(diff, 0.99) <= 1e-8


def test_kernel_is_reproducible(kernel):
    xf, xd, _ = paper_scenes(40, 9)
    tables = felkernel.tables(load_template())
    a, b = kernel.solve(tables, xf, xd, None, mm.NEAR_REAL), kernel.solve(tables, xf, xd, None, mm.NEAR_REAL)
    assert all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)
    assert np.all(a["status"] == 0)
    # chunks are independent: solving the second half alone gives the same numbers
    half = kernel.solve(tables, xf[20:], xd[20:], None, mm.NEAR_REAL)
    assert np.array_equal(half["m"], a["m"][20:])


def test_kernel_flags_a_singular_template(kernel):
    """Data of rank < 7 (all seven points of the focal-length camera at the origin) give a
    template whose square block is singular: status 1, NaN points, infinite residuals; the
    other instances of the batch are solved."""
    xf, xd, _ = paper_scenes(3, 4)
    xf[1] = 0.0
    out = kernel.solve(felkernel.tables(load_template()), xf, xd, None, mm.NEAR_REAL)
    assert out["status"].tolist() == [0, 1, 0]
    assert np.all(np.isnan(out["m"][1])) and np.all(np.isinf(out["residual"][1]))
    assert np.all(np.isfinite(out["residual"][[0, 2]]).any(axis=1))


def test_unknown_backend_missing_compiler_and_missing_lapack(monkeypatch, tmp_path):
    xf, xd, _ = paper_scenes(2, 1)
    with pytest.raises(SolverInputError, match="unknown backend 'fortran'"):
        solve_batch(xf, xd, backend="fortran")
    monkeypatch.setenv("CC", "/nonexistent/cc")
    monkeypatch.setenv("ALGVISION_CACHE", str(tmp_path))
    monkeypatch.setattr(felkernel, "load", lambda: None)
    with pytest.raises(SolverInputError, match="backend 'c': the C kernel cannot be built: no C compiler"):
        solve_batch(xf, xd, backend="c")
    out = solve_batch(xf, xd)   # auto falls back to numpy, and says so
    assert out["backend"] == "numpy" and not out["failed"].any()
    monkeypatch.setattr(felkernel, "numpy_lapack", lambda: None)
    with pytest.raises(SolverInputError, match="numpy's LAPACK was not found"):
        solve_batch(xf, xd, backend="c")


def test_build_is_cached_and_compiler_errors_are_reported(monkeypatch, tmp_path):
    lib = felkernel.build(tmp_path)
    assert lib.exists() and felkernel.build(tmp_path) == lib
    assert not list(tmp_path.glob("*.part"))
    monkeypatch.setenv("CC", "false")   # a "compiler" that fails
    with pytest.raises(felkernel.KernelBuildError, match="failed"):
        felkernel.build(tmp_path / "other")


def test_fel_job_records_its_backend():
    from driver.jobs import run_batch
    [c] = run_batch([{"kind": "fel", "scenario": "noise-free", "seed": 3, "count": 20}])
    [n] = run_batch([{"kind": "fel", "scenario": "noise-free", "seed": 3, "count": 20, "backend": "numpy"}])
    assert c["result"]["backend"] == "c" and n["result"]["backend"] == "numpy"
    # a bad backend is a malformed spec, refused before any worker runs it
    from driver.errors import DriverError
    with pytest.raises(DriverError, match="unknown backend 'gpu'"):
        run_batch([{"kind": "fel", "scenario": "noise-free", "seed": 3, "count": 2, "backend": "gpu"}])


def test_term_groups_rebuild_every_generator():
    """The kernel's grouping of the terms (outer factor times a sum of products of two
    coordinates) gives back each generator's terms exactly, with fewer multiplications than the
    term-by-term expansion."""
    from collections import Counter
    tpl = load_template()
    pairs, groups, inner_coef, inner_pair = felkernel.term_groups(tpl)
    rebuilt = [Counter() for _ in tpl.generators]
    for g, kind, outer, first, count in groups.tolist():
        out = [] if kind == 0 else [outer] if kind == 1 else list(pairs[outer])
        for e in range(first, first + count):
            rebuilt[g][tuple(sorted(out + list(pairs[inner_pair[e]])))] += inner_coef[e]
    for terms, r in zip(tpl.generators, rebuilt):
        want = Counter({tuple(j for j, k in enumerate(e) for _ in range(k)): c for c, e in terms})
        assert r == want
    assert len(groups) < len(tpl.term_coef) and np.all(groups[:, 1] == np.array(tpl.degrees)[groups[:, 0]] - 2)


def test_kernel_built_but_not_loadable_and_unsupported_templates(monkeypatch):
    import dataclasses
    from types import SimpleNamespace
    xf, xd, _ = paper_scenes(2, 1)
    monkeypatch.setattr(felkernel, "load", lambda: None)   # a compiler and LAPACK, but no kernel
    with pytest.raises(SolverInputError, match="built but cannot be loaded"):
        solve_batch(xf, xd, backend="c")
    tpl = load_template()
    with pytest.raises(ValueError, match="must be square, got 102 x 103"):
        felkernel.tables(dataclasses.replace(tpl, rows=tpl.rows[:-1]))
    quintic = SimpleNamespace(generators=[[(1.0, (5,) + (0,) * 11)]], degrees=[5])
    with pytest.raises(ValueError, match="degree 2, 3 or 4, not 5"):
        felkernel.term_groups(quintic)
