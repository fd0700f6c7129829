"""The f+E+λ solver (contract: driver.minimal.solve_f_e_lambda) on Section 5.2's scenes."""

from __future__ import annotations

import numpy as np
import pytest

from driver.minimal import SolverInputError, focal_from_F, load_template, solve_batch, solve_f_e_lambda
from driver.scenes import paper_scenes


def scene(seed: int):
    """One noise-free scene of Section 5.2 (driver/scenes.py): xf, xd, f, λ and F."""
    xf, xd, t = paper_scenes(1, seed)
    return xf[0], xd[0], t["f"][0], t["lam"][0], t["F"][0]


def test_template_shape():
    tpl = load_template()
    assert len(tpl.basis) == 23 and len(tpl.rows) == 103 and len(tpl.columns) == 126
    assert tpl.n_e + tpl.n_r == 103


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_ground_truth_is_found(backend):
    hits = 0
    for seed in range(8):
        xf, xd, f, lam, F = scene(seed)
        h = np.c_[xd, 1 + lam * (xd**2).sum(1)]
        assert np.abs(np.einsum("ki,ij,kj->k", np.c_[xf, np.ones(7)], F, h)).max() < 1e-12
        sols = solve_f_e_lambda(xf, xd, backend=backend)
        best = min(sols, key=lambda s: abs(s["lam"] - lam))
        ferr = min(np.linalg.norm(best["F"] - F), np.linalg.norm(best["F"] + F))
        if abs(best["lam"] - lam) < 1e-9 * abs(lam) and ferr < 1e-9 and abs(best["f"] - f) < 1e-9 * f:
            hits += 1
    assert hits >= 7


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_23_complex_solutions_and_real_ones_satisfy_the_constraints(backend):
    xf, xd, *_ = scene(3)
    sols = solve_f_e_lambda(xf, xd, return_complex=True, backend=backend)
    assert len(sols) == 23
    real = [s for s in sols if s["real"]]
    assert 1 <= len(real) <= 23 and len(real) % 2 == 1  # 23 is odd: an odd number of real roots
    for s in real:
        # residual of the epipolar constraints, relative to the size of the lifted points
        h = np.c_[xd, 1 + s["lam"] * (xd**2).sum(1)]
        h /= np.linalg.norm(h, axis=1, keepdims=True)
        assert np.abs(np.einsum("ki,ij,kj->k", np.c_[xf, np.ones(7)], s["F"], h)).max() < 1e-8


def test_focal_length_formula():
    for seed in range(3):
        _, _, f, _, F = scene(seed)
        assert focal_from_F(F) == pytest.approx(f, rel=1e-10)
    assert np.isnan(focal_from_F(np.diag([1.0, 1.0, 0.0])))


def test_batch_matches_single_instances_and_flags_degenerate_data():
    data = [scene(s) for s in range(4)]
    xf = np.stack([d[0] for d in data])
    xd = np.stack([d[1] for d in data])
    xd[2] = xd[2][0]          # all seven distorted points equal: rank-deficient data
    xf[2] = xf[2][0]
    out = solve_batch(xf, xd)
    assert list(out["failed"]) == [False, False, True, False]
    assert "degenerate" in out["reason"][2] and out["solutions"][2] == []
    single = solve_f_e_lambda(xf[1], xd[1])
    assert len(single) == len(out["solutions"][1])
    assert np.allclose(sorted(s["lam"] for s in single), sorted(s["lam"] for s in out["solutions"][1]))


@pytest.mark.parametrize("xf,xd,msg", [
    (np.zeros((6, 2)), np.zeros((6, 2)), "exactly 7"),
    (np.zeros((8, 2)), np.zeros((8, 2)), "exactly 7"),
    (np.zeros((7, 3)), np.zeros((7, 3)), "shape"),
    (np.zeros((7, 2)), np.zeros((2, 7, 2)), "same shape"),
    (np.full((7, 2), np.nan), np.zeros((7, 2)), "NaN"),
    (np.zeros(7), np.zeros(7), "shape"),
])
def test_bad_input(xf, xd, msg):
    with pytest.raises(SolverInputError, match=msg):
        solve_f_e_lambda(xf, xd)


def test_contract_import():
    from driver.minimal import solve_f_e_lambda as s
    assert callable(s)


def test_interpolated_coefficients_match_the_exact_expansion():
    from driver.felnumpy import generator_coefficients, generator_coefficients_exact
    N = np.random.default_rng(5).normal(size=(3, 12, 5))
    tpl = load_template()
    a, b = generator_coefficients(tpl, N), generator_coefficients_exact(tpl, N)
    assert np.allclose(a, b, rtol=1e-8, atol=1e-8 * np.abs(b).max())


def test_vectorized_generator_values_and_jacobian():
    """The gathered evaluation of the ten generators against the term-by-term one, and the
    Newton step's Jacobian (from the interpolated coefficients) against finite differences."""
    from driver.felnumpy import generator_coefficients, generator_values, jacobian_map, values
    tpl = load_template()
    rng = np.random.default_rng(2)
    m = rng.normal(size=(3, 5, 12)) + 1j * rng.normal(size=(3, 5, 12))
    want = np.stack([values(g, m) for g in tpl.generators], axis=-1)
    assert np.allclose(generator_values(tpl, m), want, rtol=1e-13, atol=1e-13)
    assert np.allclose(generator_values(tpl, m, 4), want[..., 5:], rtol=1e-13, atol=1e-13)
    N = rng.normal(size=(1, 12, 5))
    coef = generator_coefficients(tpl, N)
    target, index, factor, build = jacobian_map(tuple(tpl.degrees))
    D = np.zeros((1, 40 * (len(build) + 1)))
    D[:, target] = coef[:, index] * factor
    g = rng.normal(size=4)
    mons = [1.0]
    for a, q in build:
        mons.append(mons[a] * np.append(g, 1.0)[q])
    J = (D.reshape(40, -1) @ np.array(mons)).reshape(10, 4)
    f = lambda x: generator_values(tpl, (N[0] @ np.append(x, 1.0))[None])[0]  # noqa: E731
    fd = np.stack([(f(g + 1e-6 * e) - f(g - 1e-6 * e)) / 2e-6 for e in np.eye(4)], axis=-1)
    assert np.allclose(J, fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_other_charts_recover_the_instances_the_first_one_misses(backend):
    """On 600 noise-free scenes (seed 11) the first chart alone leaves instances with an
    unconverged solution, and some miss the true root; the retries in other charts leave no
    unstable instance and find the true F (to 1e-6) in at least 99.5% of them."""
    xf, xd, t = paper_scenes(600, 11)

    def missed(out):
        return np.array([min((min(np.linalg.norm(q["F"] - F), np.linalg.norm(q["F"] + F)) for q in sols),
                             default=np.inf) > 1e-6 for sols, F in zip(out["solutions"], t["F"])])
    one, all_ = solve_batch(xf, xd, charts=1, backend=backend), solve_batch(xf, xd, backend=backend)
    assert one["backend"] == all_["backend"] == backend
    assert one["unstable"].sum() > 0 and missed(one).sum() > 0
    assert np.all(missed(one) <= one["unstable"])   # every miss of the first chart is flagged
    assert all_["unstable"].sum() <= 1 and missed(all_).mean() <= 0.005
    for sols, unstable in zip(all_["solutions"], all_["unstable"]):   # stable: every solution converged
        assert unstable or all(q["residual"] <= 1e-8 for q in sols)
    with pytest.raises(SolverInputError, match="charts must be between 1 and 4"):
        solve_batch(xf[:2], xd[:2], charts=0)


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_refining_only_the_near_real_roots_keeps_every_real_solution(backend):
    """The default path refines only the near-real roots (NEAR_REAL), sorted by their number per
    instance and in real arithmetic where they are real; the real solutions it returns are those
    of refining all 23 roots (return_complex=True): the same number per instance, λ equal to
    1e-12 (relative to max(1, |λ|)) for 99% of them and to 1e-4 for all (300 scenes, seed 21: the
    largest difference, 6e-6, is a root with |λ| = 100 where rounding in the two Newton steps of
    an ill-conditioned Jacobian differs between real and complex arithmetic)."""
    xf, xd, _ = paper_scenes(300, 21)
    few, every = solve_batch(xf, xd, backend=backend), solve_batch(xf, xd, return_complex=True, backend=backend)
    assert np.array_equal(few["unstable"], every["unstable"])
    counts, diff = [], []
    for a, b in zip(few["solutions"], every["solutions"]):
        la = np.sort([q["lam"] for q in a])
        lb = np.sort([q["lam"].real for q in b if q["real"]])
        assert len(la) == len(lb)
        diff.extend(np.abs(la - lb) / np.maximum(1, np.abs(lb)))
        assert all(q["real"] and q["residual"] <= 1e-8 for q in a)
        counts.append(len(a))
    assert np.quantile(diff, 0.99) <= 1e-12 and max(diff) <= 1e-4
    assert 9 <= np.mean(counts) <= 14   # about 11 real roots of 23 on noise-free scenes


def test_real_arithmetic_refinement_matches_the_complex_one():
    from driver.felnumpy import eigen_stage, refine
    tpl = load_template()
    xf, xd, _ = paper_scenes(8, 4)
    N, coef, gamma = eigen_stage(tpl, xf, xd, None)
    real = np.all(gamma.imag == 0, axis=-1)
    b, s = np.nonzero(real)
    g = gamma[b, s][:, None, :]
    as_real = refine(tpl, N[b], coef[b], g.real.astype(complex))          # all real: float path
    as_complex = refine(tpl, N[b], coef[b], g + 1e-300j)                 # forced complex path
    assert as_real.dtype == float and as_complex.dtype == complex
    d = np.abs(as_real - as_complex.real).max(axis=-1)[:, 0] / (1 + np.abs(as_real).max(axis=-1)[:, 0])
    assert np.median(d) <= 1e-13 and np.abs(as_complex.imag).max() <= 1e-12


def test_unrefined_roots_count_as_converged_only_within_their_tolerance():
    from driver.minimal import RESIDUAL_TOL, UNREFINED_TOL, _converged
    res = np.array([[RESIDUAL_TOL / 2, RESIDUAL_TOL * 2, UNREFINED_TOL / 2, UNREFINED_TOL * 2, np.inf]])
    refined = np.array([[True, True, False, False, False]])
    assert _converged(res, refined).tolist() == [[True, False, True, False, False]]


def test_fel_numpy_job_and_its_failures():
    from driver.jobs import run_batch
    [o] = run_batch([{"kind": "fel", "scenario": "noise-free", "seed": 3, "count": 50}])
    assert o["status"] == "done" and o["m2_version"] is None
    r = o["result"]
    assert sum(r["real_roots"].values()) == 50 and sum(r["positive_f"].values()) == 50
    assert r["unstable"] == 0 and r["no_close_root"] == 0
    assert all(int(k) % 2 == 1 for k in r["real_roots"])  # 23 roots: an odd number of real ones
    [again] = run_batch([{"kind": "fel", "scenario": "noise-free", "seed": 3, "count": 50}])
    assert again["result"] == r  # same spec and seed, same result
    from driver.errors import DriverError
    with pytest.raises(DriverError, match="unknown or not yet implemented scenario"):   # refused by validation
        run_batch([{"kind": "fel", "scenario": "underwater", "seed": 1, "count": 5}])
    # a scene model that cannot be met fails its own job, with the reason
    [far] = run_batch([{"kind": "fel", "scenario": "noise-free", "seed": 1, "count": 5,
                        "scene": {"spread": 0.0, "distance": [1.0, 2.0]}}])
    assert far["status"] == "failed" and "too close to the scene" in far["error"]


def test_percent_tolerance():
    from driver.paperdata import Cell
    from driver.report import Verdict, percent_tolerance
    c = Cell("T", "r", "c", "l", 21.0, "x/y", kind="percent", extra={"printed": "21.0", "n_paper": 500000})
    tol = percent_tolerance(c, 20000)
    assert tol == pytest.approx(100 * 3 * np.sqrt(0.21 * 0.79 * (1 / 20000 + 1 / 500000)) + 0.05)
    assert Verdict(c, [21.5], None, None, 20000).status == "✓"
    assert Verdict(c, [23.0], None, None, 20000).status == "✗"


def test_noisy_scenes_share_the_noise_free_geometry():
    from driver.scenes import noisy_scenes, paper_scenes
    a = paper_scenes(5, 7)
    b = noisy_scenes(5, 7)
    assert np.allclose(a[2]["lam"], b[2]["lam"]) and not np.allclose(a[0], b[0])
    assert 0 < np.abs(a[0] - b[0]).max() < 0.05   # 2 px at 1000 px per unit


def test_sideways_scenes_have_nearly_parallel_axes():
    from driver.scenes import paper_scenes
    xf, xd, t = paper_scenes(20, 4, "sideways")
    h = np.concatenate([xd, (1 + t["lam"][:, None] * (xd**2).sum(-1))[..., None]], -1)
    res = np.einsum("nki,nij,nkj->nk", np.concatenate([xf, np.ones(xf.shape[:2] + (1,))], -1), t["F"], h)
    assert np.abs(res).max() < 1e-10
    with pytest.raises(ValueError, match="unknown camera motion"):
        paper_scenes(2, 1, "forwards")


def test_arrays_of_the_real_solutions_match_the_dicts():
    """solve_batch(as_arrays=True), the sweeps' form: λ and f of the real solutions per instance
    (NaN elsewhere) are those of the list of dicts, a degenerate instance all NaN."""
    xf, xd, _ = paper_scenes(30, 8)
    xf[4] = xf[4][0]
    xd[4] = xd[4][0]
    dicts, arrays = solve_batch(xf, xd), solve_batch(xf, xd, as_arrays=True)
    assert arrays["failed"][4] and np.all(np.isnan(arrays["lam"][4]))
    for sols, lam, f in zip(dicts["solutions"], arrays["lam"], arrays["f"]):
        assert np.array_equal(np.sort([q["lam"] for q in sols]), np.sort(lam[np.isfinite(lam)]))
        fs = np.array([q["f"] for q in sols])
        assert np.array_equal(np.sort(fs[np.isfinite(fs)]), np.sort(f[np.isfinite(f)]))
