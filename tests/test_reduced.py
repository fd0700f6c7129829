"""The reduced formulation's solvers (driver.solvers.reduced, polish), with the standard basis
(strategy "reduced") and the greedy one ("greedy"): the truth found on seeded scenes, the sizes,
agreement with the null-space solvers, the charts, the polishing, regeneration, and the errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from driver.solvers import DESCRIPTORS, SolverInputError, load_solver, numeric, polish, reduced
from driver.solvers.scenes import errors, problem_scenes
from driver.solvers.template import TemplateError, load_template, template_path

REDUCED = [d for d in DESCRIPTORS if template_path(d, "reduced").exists()]
SMALL = [d for d in REDUCED if load_template(str(template_path(d, "reduced"))).shape[1] <= 100]
GREEDY = [d for d in DESCRIPTORS if template_path(d, "greedy").exists()]


def test_the_small_problems_have_reduced_templates_smaller_than_their_null_space_ones():
    assert {"F+lambda", "E+lambda", "lambda+F+lambda"} <= set(SMALL)
    for d in REDUCED:
        a = load_solver(d, strategy="reduced").shape
        b = load_solver(d, strategy="template").shape
        assert a[0] * a[1] < b[0] * b[1], d
    assert load_solver("F+lambda", strategy="reduced").shape == (11, 19)
    assert load_solver("E+lambda", strategy="reduced").shape == (34, 60)


@pytest.mark.parametrize("desc, strategy", [(d, "reduced") for d in REDUCED] + [(d, "greedy") for d in GREEDY])
def test_the_true_solution_is_found_on_seeded_scenes(desc, strategy):
    s = load_solver(desc, strategy=strategy)
    assert s.template.formulation == "Reduced" and s.strategy == strategy
    n = 40 if desc in SMALL or strategy == "greedy" else 10
    x1, x2, truth = problem_scenes(s.template, n, seed=7)
    out = s.solve_batch(x1, x2)
    found = sum((lambda e: e is not None and max(e.values()) < 1e-6)(
        errors(out["solutions"][b], {k: v[b] for k, v in truth.items()})) for b in range(n))
    assert found >= n - 1
    for sols in out["solutions"]:
        assert len(sols) <= s.degree and len(sols) % 2 == s.degree % 2
        for sol in sols:
            assert set(sol) == {"F", *s.unknowns, "real", "residual"}


def test_the_greedy_templates_are_smaller_than_the_standard_basis_ones():
    """BasisSelection => "Greedy": F+lambda and E+lambda at the smallest public sizes (Martyushev
    et al. 2022), in the same unknowns; every greedy template smaller than its problem's others."""
    assert {"F+lambda", "E+lambda"} <= set(GREEDY)
    assert load_solver("F+lambda", strategy="greedy").shape == (7, 15)
    assert load_solver("E+lambda", strategy="greedy").shape == (14, 40)
    for d in GREEDY:
        assert json.loads(template_path(d, "greedy").read_text())["basis_selection"] == "Greedy"
        a = load_solver(d, strategy="greedy").shape
        b = load_solver(d, strategy="reduced" if d in REDUCED else "template").shape
        assert a[0] * a[1] < b[0] * b[1], d


def test_reduced_and_null_space_solvers_find_the_same_real_solutions():
    x1, x2, _ = problem_scenes(load_solver("F+lambda").template, 5, seed=11)
    a = load_solver("F+lambda", strategy="reduced").solve(x1, x2)
    b = load_solver("F+lambda", strategy="template").solve(x1, x2)
    for sa, sb in zip(a, b):
        assert len(sa) == len(sb)
        assert np.allclose(sorted(s["lam"] for s in sa), sorted(s["lam"] for s in sb), rtol=1e-8, atol=1e-10)


def test_a_rotated_chart_gives_the_same_solutions():
    s = load_solver("E+lambda", strategy="reduced")
    tpl = s.template
    x1, x2, truth = problem_scenes(tpl, 6, seed=5)
    C = numeric.data_matrix(tpl, x1, x2)
    N0, _ = numeric.null_space(C)
    m0, r0, f0 = s._chart(0, x1, x2, C, N0, False)
    m2, r2, f2 = s._chart(2, x1, x2, C, N0, False)
    for b in range(6):
        good0 = m0[b][f0[b] & (r0[b] < 1e-10)]
        good2 = m2[b][f2[b] & (r2[b] < 1e-10)]
        u0 = good0 / np.linalg.norm(good0, axis=1, keepdims=True)
        u2 = good2 / np.linalg.norm(good2, axis=1, keepdims=True)
        # every root of the rotated chart is one of the first chart's, up to a phase
        overlap = np.abs(np.conj(u2) @ u0.T)
        assert np.all(overlap.max(axis=1) > 1 - 1e-8)


def test_the_coordinate_map_of_a_chart_maps_the_truth():
    tpl = load_solver("lambda+F+lambda", strategy="reduced").template
    x1, x2, truth = problem_scenes(tpl, 1, seed=2)
    M1, M2 = reduced.chart_maps(4)[1]
    A1, A2 = np.eye(3), np.eye(3)
    A1[:2, :2], A2[:2, :2] = M1, M2
    F, lam = truth["F"][0], truth["lam"][0]
    Fp = np.linalg.inv(A1).T @ F @ np.linalg.inv(A2)
    m = np.array([lam ** e[0] * F[i, j] for i, j, e in tpl.coordinates])
    mp = np.array([lam ** e[0] * Fp[i, j] for i, j, e in tpl.coordinates])
    assert np.allclose(reduced.coordinate_map(tpl, M1, M2) @ mp, m)
    Cr = numeric.data_matrix(tpl, x1 @ M1.T, x2 @ M2.T)[0]
    assert np.abs(Cr @ mp).max() < 1e-12 * np.abs(Cr).max() * np.abs(mp).max()


def test_polishing_converges_quadratically_and_judges_as_the_null_space_residual():
    tpl = load_solver("E+lambda", strategy="reduced").template
    ns = load_solver("E+lambda", strategy="template").template
    x1, x2, truth = problem_scenes(tpl, 1, seed=4)
    C = numeric.data_matrix(tpl, x1, x2)
    N, _ = numeric.null_space(C)
    F, lam = truth["F"][0], truth["lam"][0]
    m = np.array([lam ** e[0] * F[i, j] for i, j, e in tpl.coordinates])
    g = N[0].T @ m
    rng = np.random.default_rng(0)
    start = N[0] @ (g + 2e-5 * rng.normal(size=g.shape))
    err = []
    point = start[None, None, :]
    for _ in range(3):
        u = point[0, 0] / np.linalg.norm(point[0, 0])
        err.append(min(np.linalg.norm(u - m / np.linalg.norm(m)), np.linalg.norm(u + m / np.linalg.norm(m))))
        point = polish.polish(tpl.reduced.model, N, point, np.ones((1, 1), dtype=bool), steps=1)
    assert err[1] < 1e-6 and err[2] < 1e-12
    # the same residual as the null-space runtime's (its generators are X_[u]'s too)
    gt = N[0].T @ start
    gam = (gt[:-1] / gt[-1])[None, None, :].astype(complex)
    r_ns = numeric.residuals(ns, N, numeric.generator_polynomials(ns, N), gam)
    r_pol = polish.residuals(tpl.reduced.model, start[None, None, :])
    assert r_pol[0, 0] > 1e-7 and np.isclose(r_ns[0, 0], r_pol[0, 0], rtol=1e-6)


def test_a_problem_without_a_reduced_or_greedy_template_is_refused():
    missing = [d for d in DESCRIPTORS if d not in REDUCED]
    with pytest.raises(SolverInputError, match="has no template for strategy 'reduced'"):
        load_solver(missing[0], strategy="reduced")
    missing = [d for d in DESCRIPTORS if d not in GREEDY]
    with pytest.raises(SolverInputError, match="has no template for strategy 'greedy'.*--basis-selection Greedy"):
        load_solver(missing[0], strategy="greedy")
    with pytest.raises(TemplateError, match="no template file for strategy 'paper'"):
        template_path("f+E+lambda", "paper")


def test_the_data_matrix_and_its_null_space_and_the_pivot_block_check():
    tpl = load_solver("f+E+lambda", strategy="greedy").template
    x1, x2, truth = problem_scenes(tpl, 3, seed=4)
    C = numeric.data_matrix(tpl, x1, x2)
    # the data matrix by its definition: the monomials of (u2, v2, u1, v1) times the coefficients
    z = np.stack([x2[..., 0], x2[..., 1], x1[..., 0], x1[..., 1]], axis=-1)
    assert np.allclose(C, np.prod(z[..., None, :] ** tpl.data_monomials, axis=-1) @ tpl.data_coef, rtol=1e-14)
    N, rdiag = numeric.null_space(C)
    assert N.shape == (3, tpl.n, tpl.n - tpl.points)
    assert np.allclose(np.swapaxes(N, 1, 2) @ N, np.eye(tpl.n - tpl.points), atol=1e-14)
    assert np.abs(C @ N).max() < 1e-13 and not numeric.degenerate(rdiag).any()
    C2 = C.copy()
    C2[1, 2] = C2[1, 0]                           # a repeated correspondence
    assert numeric.degenerate(numeric.null_space(C2)[1]).tolist() == [False, True, False]
    # an exactly singular pivot block (the batched inverse fails) marks its instance only
    C3 = C.copy()
    C3[2][:, tpl.reduced.pivots] = 0.0
    L, bad = reduced.linear_forms(tpl, C3)
    assert bad.tolist() == [False, False, True] and np.isnan(L[2]).all() and np.isfinite(L[:2]).all()
    L0, _ = reduced.linear_forms(tpl, C[:2])
    assert np.allclose(L[:2], L0, rtol=1e-12, atol=1e-14)


def test_degenerate_data_is_flagged_not_a_crash():
    s = load_solver("F+lambda", strategy="reduced")
    x = np.zeros((1, 8, 2))
    out = s.solve_batch(x, x)
    assert out["solutions"] == [[]] and out["failed"].tolist() == [True]
    x1, x2, _ = problem_scenes(s.template, 2, seed=1)
    x1[1, 3] = x1[1, 2]
    x2[1, 3] = x2[1, 2]                      # a repeated correspondence: rank-deficient data
    out = s.solve_batch(x1, x2)
    assert out["failed"].tolist() == [False, True] and out["reason"][1] == "degenerate data"


@pytest.mark.parametrize("strategy, argv, shape", [
    ("reduced", ["--action", "1"], "11 x 19"),
    ("greedy", ["--basis-selection", "Greedy"], "7 x 15"),
])
def test_the_template_command_regenerates_the_committed_template(strategy, argv, shape, tmp_path, capsys):
    from driver.cli import main
    old = json.loads(template_path("F+lambda", strategy).read_text())
    out = tmp_path / "F_lambda.json"
    assert main(["template", "--problem", "F+lambda", "--formulation", "Reduced", "--multipliers", "Lift",
                 "--out", str(out)] + argv) == 0
    assert f"template {shape}" in capsys.readouterr().out
    new = json.loads(out.read_text())
    assert new["provenance"]["command"] == old["provenance"]["command"]
    assert all(a in new["provenance"]["command"] for a in argv)
    for key in ("basis", "E", "R", "rows", "generators", "pivots", "free", "variables", "chart",
                "nullspace_generators", "shape", "action"):
        assert new[key] == old[key], key
    assert new["basis_selection"] == old.get("basis_selection", "Standard") == strategy.replace("reduced", "Standard").title()


def test_the_template_command_tries_every_action_variable(tmp_path, capsys):
    from driver.cli import main
    out = tmp_path / "F_lambda.json"
    assert main(["template", "--problem", "F+lambda", "--formulation", "Reduced", "--multipliers", "Lift",
                 "--basis-selection", "Greedy", "--action", "best", "--out", str(out)]) == 0
    assert "template 7 x 15" in capsys.readouterr().out and json.loads(out.read_text())["action"] == 2
    for bad in ("0", "first"):
        with pytest.raises(SystemExit):
            main(["template", "--problem", "F+lambda", "--action", bad, "--out", str(out)])
        assert "expected a positive integer or 'best'" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["--chart", "0,0"], "expected Chart one of the entries left"),
    (["--chart", "3,1"], "not in a 3 x 3 matrix"),
])
def test_the_template_command_names_a_bad_chart(argv, message, tmp_path, capsys):
    from driver.cli import main
    argv = ["template", "--problem", "F+lambda", "--formulation", "Reduced", "--out", str(tmp_path / "t.json")] + argv
    try:
        code = main(argv)
    except SystemExit as exc:                 # argparse's refusal
        code = exc.code
    assert code in (1, 2)
    err = capsys.readouterr().err
    assert message in err and "back trace" not in err and not (tmp_path / "t.json").exists()


@pytest.mark.parametrize("strategy, shape", [("reduced", [11, 19]), ("greedy", [7, 15])])
def test_an_mp_job_of_a_reduced_solver_reproduces_its_seed(strategy, shape):
    from driver.mpjobs import run_mp_job, template_hash
    spec = {"kind": "mp", "problem": "F+lambda", "strategy": strategy, "seed": 3, "count": 30,
            "template": template_hash("F+lambda", strategy)}
    a, b = run_mp_job(spec), run_mp_job(spec)
    assert a["missed"] == b["missed"] <= 1 and a["log10_err"] == b["log10_err"] and a["shape"] == shape
    assert a["strategy"] == strategy


def test_each_problem_defaults_to_the_solver_measured_best():
    assert load_solver("lambda+E+lambda").strategy == "greedy" and load_solver("lambda+F+lambda").strategy == "reduced"
    assert load_solver("E+lambda").strategy == "greedy" and load_solver("f+E+lambda").strategy == "pencil"
    assert load_solver("F+lambda").strategy == "greedy" and load_solver("E+flambda").strategy == "greedy"
    assert load_solver("lambda1+F+lambda2").strategy == "greedy" and load_solver("f+E+flambda").strategy == "template"


def test_the_reduced_polynomials_vanish_at_the_truth():
    """The expansion in v and its collapse to y: the template's equations at the true y are 0."""
    s = load_solver("lambda+F+lambda", strategy="reduced")
    tpl, red = s.template, s.template.reduced
    x1, x2, truth = problem_scenes(tpl, 3, seed=9)
    L, bad = reduced.linear_forms(tpl, numeric.data_matrix(tpl, x1, x2))
    P = reduced.polynomials(tpl, L)
    for b in range(3):
        F = truth["F"][b] / truth["F"][b][red.chart]
        y = np.array([F[v[1], v[2]] if v[0] == "x" else truth[s.unknowns[v[1]]][b] for v in red.variables])
        assert not bad[b] and reduced.residuals(tpl, P[b:b + 1], y[None, None].astype(complex))[0, 0] < 1e-12


@pytest.mark.parametrize("desc, strategy", [(d, st) for st in ("reduced", "greedy", "pencil") for d in DESCRIPTORS
                                            if template_path(d, st).exists()])
def test_the_columns_the_template_dropped_lie_in_the_span_of_its_e_columns(desc, strategy):
    """eliminationTemplate keeps a column basis of A_E only; filling skips the entries of the
    dropped columns.  That is sound when, on real data too, every dropped column lies in the span
    of the kept E columns (then the elimination that kills A_E kills them)."""
    from driver.solvers.template import _reduced_support
    tpl = load_solver(desc, strategy=strategy).template
    d = json.loads(template_path(desc, strategy).read_text())
    red = tpl.reduced
    E = [tuple(c) for c in d["E"]]
    cols = set(E) | {tuple(c) for c in d["R"] + d["basis"]}
    vsets = None
    if tpl.pencil is not None:                 # each variable of v is a linear form in W
        vsets = [{tuple(red.v_exponents[w]) for w in ws} for ws in tpl.pencil.w_support]
    support = _reduced_support(d, red, tpl.terms, vsets)
    dropped = sorted({tuple(a + b for a, b in zip(mult, red.ymonomials[u])) for i, mult in d["rows"]
                      for u in support[i]} - cols)
    where = {c: j for j, c in enumerate(E + dropped)}
    x1, x2, _ = problem_scenes(tpl, 3, seed=13)
    L, bad = reduced.linear_forms(tpl, numeric.data_matrix(tpl, x1, x2))
    if tpl.pencil is not None:
        L, _ = reduced.pencil_forms(tpl, L, bad)
    P = reduced.polynomials(tpl, L)
    for b in range(3):
        A = np.zeros((len(d["rows"]), len(E) + len(dropped)))
        for r, (i, mult) in enumerate(d["rows"]):
            for u in support[i]:
                c = tuple(a + b2 for a, b2 in zip(mult, red.ymonomials[u]))
                if c in where:
                    A[r, where[c]] = P[b, i, u]
        AE, AD = A[:, :len(E)], A[:, len(E):]
        AE = AE / np.linalg.norm(AE, axis=0)
        for j in range(AD.shape[1]):
            col = AD[:, j] / np.linalg.norm(AD[:, j])
            resid = col - AE @ np.linalg.lstsq(AE, col, rcond=None)[0]
            assert np.linalg.norm(resid) < 1e-8, (b, dropped[j], np.linalg.norm(resid))


@pytest.mark.parametrize("argv, message", [
    (["--basis-selection", "Greedy"], "has no default file; give --out"),
    (["--basis-selection", "Greedy", "--trials", "-1"], "must be at least 0"),
    (["--basis-selection", "Best"], "invalid choice"),
])
def test_the_template_command_names_bad_basis_options(argv, message, capsys):
    from driver.cli import main
    try:
        code = main(["template", "--problem", "F+lambda"] + argv)
    except SystemExit as exc:                 # argparse's refusal
        code = exc.code
    assert code in (1, 2)
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
