"""The minimal solvers of driver.solvers: the contract, the truth found on seeded scenes, the
recovery of f, and each documented error."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from driver.minimal import focal_from_F
from driver.solvers import DESCRIPTORS, SolverInputError, load_solver
from driver.solvers.recover import focal_length
from driver.solvers.scenes import errors, problem_scenes
from driver.solvers.template import TEMPLATES, template_path

ROOT = Path(__file__).resolve().parent.parent
PAPER = {r["key"]: r["cells"] for t in ("dv-table1.json", "dv-table2.json")
         for r in json.loads((ROOT / "tables" / "paper" / t).read_text())["rows"]}
AVAILABLE = [d for d in DESCRIPTORS if template_path(d).exists()]
#: the quick ones, solved on more scenes
QUICK = ["F+lambda", "E+lambda", "E+flambda", "f+E+lambda", "lambda+F+lambda"]


def test_every_template_is_exported_for_the_quick_problems():
    assert set(QUICK) <= set(AVAILABLE)


@pytest.mark.parametrize("desc", AVAILABLE)
def test_points_and_degree_are_those_of_the_paper(desc):
    s = load_solver(desc, strategy="template")
    assert (s.points, s.degree) == (PAPER[desc]["dim_Xu"], PAPER[desc]["deg_Xu"])


@pytest.mark.parametrize("desc", QUICK)
def test_the_true_solution_is_found_on_seeded_scenes(desc):
    s = load_solver(desc, strategy="template")
    x1, x2, truth = problem_scenes(s.template, 40, seed=7)
    out = s.solve_batch(x1, x2)
    found = 0
    for b in range(40):
        e = errors(out["solutions"][b], {k: v[b] for k, v in truth.items()})
        found += e is not None and max(e.values()) < 1e-6
    assert found >= 39
    assert not out["failed"].any()
    for sols in out["solutions"]:            # real solutions, F of unit norm, on the epipolar constraint
        assert len(sols) <= s.degree and len(sols) % 2 == s.degree % 2
        for sol in sols:
            assert set(sol) == {"F", *s.unknowns, "real", "residual"}
            assert np.isclose(np.linalg.norm(sol["F"]), 1.0)


def test_the_epipolar_constraint_holds_with_the_contract_conventions():
    s = load_solver("lambda1+F+lambda2", strategy="template") if "lambda1+F+lambda2" in AVAILABLE \
        else load_solver("E+flambda")
    x1, x2, truth = problem_scenes(s.template, 3, seed=3)
    for b, sols in enumerate(s.solve(x1, x2)):
        for sol in sols:
            def lift(x, lam):
                return np.column_stack([x, 1 + lam * np.sum(x * x, axis=1)])
            l1 = sol.get("lam1", sol.get("lam", 0.0)) if s.template.left else 0.0
            l2 = sol.get("lam2", sol.get("lam", 0.0)) if s.template.right else 0.0
            a, c = lift(x1[b], l1), lift(x2[b], l2)
            r = np.einsum("ki,ij,kj->k", a, sol["F"], c) / np.linalg.norm(a, axis=1) / np.linalg.norm(c, axis=1)
            if sol["residual"] <= 1e-8:        # converged: a wrong side or sign would leave O(1)
                assert np.max(np.abs(r)) < 1e-7


def test_single_instances_and_batches():
    s = load_solver("F+lambda")
    x1, x2, truth = problem_scenes(s.template, 2, seed=1)
    one = s.solve(x1[0], x2[0])
    both = s.solve(x1, x2)
    assert isinstance(one, list) and isinstance(both[0], list) and len(both) == 2
    assert np.allclose(sorted(sol["lam"] for sol in one), sorted(sol["lam"] for sol in both[0]), rtol=1e-9)
    again = s.solve(x1, x2)                  # deterministic
    assert all(np.array_equal(a["F"], b["F"]) for a, b in zip(again[1], both[1]))


def test_the_paper_strategy_of_f_e_lambda_agrees_with_the_general_template():
    paper, general = load_solver("f+E+λ", "paper"), load_solver("f+E+lambda", strategy="template")
    assert paper.strategy == "paper" and paper.shape == (103, 126) and general.shape == (97, 120)
    assert paper.blocks == (95, 8, 23) and general.blocks == (89, 8, 23)   # |E|, |R|, |B|
    x1, x2, truth = problem_scenes(general.template, 10, seed=5)
    a, b = paper.solve(x1, x2), general.solve(x1, x2)
    for sa, sb in zip(a, b):
        la, lb = sorted(s["lam"] for s in sa), sorted(s["lam"] for s in sb)
        assert len(la) == len(lb) and np.allclose(la, lb, atol=1e-7)
        assert set(sa[0]) >= {"F", "lam", "f"}


def test_focal_length_of_one_side_is_formula_27():
    rng = np.random.default_rng(1)
    F = rng.normal(size=(50, 3, 3))
    u, sv, vt = np.linalg.svd(F)
    E = u @ np.diag([1.0, 1.0, 0.0]) @ vt                       # essential
    f = rng.uniform(0.5, 2.5, 50)
    K = np.zeros((50, 3, 3))
    K[:, 0, 0] = K[:, 1, 1] = 1 / f
    K[:, 2, 2] = 1
    Fl = K @ E                                                   # G'': f on the left
    assert np.allclose(focal_length("G''", Fl), f) and np.allclose(focal_from_F(Fl), f)
    assert np.allclose(focal_length("G'", E @ K), f)             # G': on the right
    assert np.allclose(focal_length("G", K @ E @ K), f, rtol=1e-6)  # G: the same f on both
    assert np.all(np.isnan(focal_length("E", E)))


@pytest.mark.parametrize("call, message", [
    (lambda: load_solver("E+mu"), "unknown minimal problem"),
    (lambda: load_solver(7), "descriptor string"),
    (lambda: load_solver("E+lambda", strategy="fast"), "unknown strategy"),
    (lambda: load_solver("E+lambda", strategy="paper"), "f\\+E\\+lambda only"),
    (lambda: load_solver("E+lambda", template="/nonexistent.json"), "no template file"),
    (lambda: load_solver("E+lambda", template=str(template_path("F+lambda"))), "a template of F\\+lambda"),
    (lambda: load_solver("F+lambda").solve(np.zeros((7, 2)), np.zeros((7, 2))), "shape \\(8, 2\\)"),
    (lambda: load_solver("F+lambda").solve(np.zeros((8, 2)), np.zeros((2, 8, 2))), "the same shape"),
    (lambda: load_solver("F+lambda").solve(np.full((8, 2), np.nan), np.zeros((8, 2))), "NaN"),
    (lambda: load_solver("F+lambda").solve_batch(np.ones((1, 8, 2)), np.ones((1, 8, 2)), charts=9), "charts"),
])
def test_errors_name_the_problem(call, message):
    with pytest.raises(SolverInputError, match=message):
        call()


def test_a_bad_template_file_is_refused(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"descriptor": "E+lambda"}')
    with pytest.raises(SolverInputError, match="not a problem template"):
        load_solver("E+lambda", template=str(bad))


def test_degenerate_data_give_no_solution_and_a_reason():
    s = load_solver("F+lambda")
    x = np.zeros((1, 8, 2))
    out = s.solve_batch(x, x)
    assert out["solutions"] == [[]] and out["failed"].tolist() == [True] and out["reason"] == ["degenerate data"]


def test_templates_carry_their_provenance():
    for d in AVAILABLE:
        data = json.loads(template_path(d).read_text())
        assert data["provenance"]["command"].startswith("python3 -m driver template --problem")
        assert data["descriptor"] == d and data["shape"][0] >= len(data["E"]) + len(data["R"])
    assert TEMPLATES.is_dir()


def test_the_template_command_regenerates_a_committed_template(tmp_path, capsys):
    from driver.cli import main
    out = tmp_path / "F_lambda.json"
    old = json.loads(template_path("F+lambda").read_text())
    assert main(["template", "--problem", "F+λ", "--out", str(out),
                 "--multipliers", old["provenance"]["multipliers"], "--strategy", old["provenance"]["strategy"]]) == 0
    assert "template 26 x 34" in capsys.readouterr().out
    new = json.loads(out.read_text())
    assert new["provenance"]["command"] == old["provenance"]["command"]
    for key in ("basis", "E", "R", "rows", "generators", "data_rows", "coordinates", "shape", "action"):
        assert new[key] == old[key], key


@pytest.mark.parametrize("argv, message", [
    (["template", "--problem", "F+mu"], "unknown minimal problem"),
    (["template", "--problem", "F+lambda", "--action", "9"], "ActionVariable an integer from 1 to 3"),
])
def test_the_template_command_names_bad_input(argv, message, tmp_path, capsys):
    from driver.cli import main
    assert main(argv + ["--out", str(tmp_path / "t.json")]) == 1
    err = capsys.readouterr().err
    assert message in err and "back trace" not in err and not (tmp_path / "t.json").exists()


def test_an_mp_job_counts_what_it_solved_and_reproduces_its_seed():
    from driver.mpjobs import run_mp_job
    spec = {"kind": "mp", "problem": "F+lambda", "seed": 3, "count": 30}
    a, b = run_mp_job(spec), run_mp_job(spec)
    for key in ("missed", "failed", "real_roots", "log10_err", "shape", "degree", "points"):
        assert a[key] == b[key], key
    assert a["shape"] == [26, 34] and (a["points"], a["degree"]) == (8, 8)
    assert sum(a["real_roots"].values()) == 30 and a["missed"] <= 1
    assert set(a["log10_err"]) == {"F", "lam"} and sum(a["log10_err"]["lam"].values()) == 30
    assert a["us_per_instance"] > 0 and a["us_floor"] > 0
    from driver.schemas import COMPUTED_SCHEMAS, validate_result
    validate_result("mp", a)
    import jsonschema
    jsonschema.validate({"solvers": {"F+lambda/template": [a]}}, COMPUTED_SCHEMAS["mp"])
    with pytest.raises(jsonschema.ValidationError):
        validate_result("mp", {k: v for k, v in a.items() if k != "missed"})


@pytest.mark.parametrize("spec, message", [
    ({"kind": "mp", "problem": "F+mu", "seed": 1, "count": 3}, "unknown minimal problem"),
    ({"kind": "mp", "problem": "F+lambda", "seed": 1, "count": 0}, "count must be positive"),
    ({"kind": "mp", "problem": "F+lambda", "seed": 1, "count": 3, "strategy": "x"}, "unknown strategy"),
    ({"kind": "mp", "problem": "F+lambda", "seed": 1, "count": 3, "scenes": 3}, "unknown field"),
    ({"kind": "mp", "problem": "F+lambda", "seed": "1", "count": 3}, "must be int"),
    ({"kind": "mp", "problem": "F+lambda", "seed": 1, "count": 3, "template": "0123"}, "not the one the spec names"),
    ({"kind": "mp", "problem": "f+E+lambda", "seed": 1, "count": 3, "strategy": "paper", "template": "0123"},
     "not 'paper'"),
])
def test_bad_mp_specs_are_refused(spec, message):
    from driver.errors import DriverError
    from driver.jobs import validate
    with pytest.raises(DriverError, match=message):
        validate(spec)


def test_a_template_solvers_jobs_name_their_template():
    from driver.mpjobs import template_hash
    from driver.papers.mp import mp_jobs
    jobs = [j for j in mp_jobs("quick") if j["kind"] == "mp"]             # not the felsolver jobs
    f = next(j for j in jobs if j["problem"] == "F+lambda")
    assert f["template"] == template_hash("F+lambda") and len(f["template"]) == 16
    assert "template" not in next(j for j in jobs if j["strategy"] == "paper")
    full = [j["seed"] for j in mp_jobs("full") if j["kind"] == "mp"]
    assert full[:len(jobs)] == [1] * len(jobs)                             # seed by seed


def test_the_minimal_sweep_writes_its_table(tmp_path):
    from driver.reproduce import reproduce
    out = tmp_path / "out"
    reproduce("dv", "quick", out, 600.0, "test", part="minimal", store_path=tmp_path / "s.sqlite",
              progress=False, only=("problem=F+lambda",), log=lambda *a: None)
    text = (out / "dv-minimal-solvers.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| F+lambda | template"))
    assert "| 8 ✓ | 8 ✓ | 26 × 34, \\|B\\| 8 | 7 × 15 (std 11 × 19) |" in row
    assert "| E+lambda | template |" in text and "not computed" in text     # selected out: not computed
    assert "**F+lambda/template** (1000 scenes)" in text


def test_the_public_column_names_the_spurious_eigenvalues_of_a_redundant_template():
    import json
    from driver.mpreport import LITERATURE, _public
    lit = json.loads(LITERATURE.read_text())["rows"]
    assert _public(lit["lambda+F+lambda"], 16) == "19 × 39, 20 eigenvalues: 4 spurious (std 31 × 47)"
    assert _public(lit["E+flambda"], 19) == "22 × 41 (std 37 × 56)"
    assert _public(lit["f+E+flambda"], 37) == "none found"


def test_a_redundant_template_is_solved_by_least_squares():
    s = load_solver("lambda+E+lambda", strategy="template")
    assert s.shape[0] > s.template.n_e + s.template.n_r          # kept redundant (Strategy None)
    x1, x2, truth = problem_scenes(s.template, 4, seed=2)
    out = s.solve_batch(x1, x2)
    for b in range(4):
        e = errors(out["solutions"][b], {k: v[b] for k, v in truth.items()})
        assert e is not None and max(e.values()) < 1e-6


@pytest.mark.parametrize("desc", [d for d in AVAILABLE if d not in QUICK])
def test_every_other_solver_recovers_seeded_scenes(desc):
    s = load_solver(desc, strategy="template")
    k = 1 if s.shape[1] > 2000 else 3                 # lambdaf+E+flambda: 15 s per instance
    x1, x2, truth = problem_scenes(s.template, k, seed=4)
    out = s.solve_batch(x1, x2)
    for b in range(k):
        e = errors(out["solutions"][b], {k: v[b] for k, v in truth.items()})
        assert e is not None and max(e.values()) < 1e-6, (b, e)


def test_repeated_points_are_a_flagged_instance_not_a_crash():
    s = load_solver("E+flambda")
    x1, x2, _ = problem_scenes(s.template, 2, seed=1)
    x1[0, 1], x2[0, 1] = x1[0, 0], x2[0, 0]          # the first instance repeats a point
    out = s.solve_batch(x1, x2)
    assert out["failed"].tolist() == [True, False] and out["reason"][0] == "degenerate data"
    assert out["solutions"][0] == [] and out["solutions"][1]


def _terms_at(tpl, m):
    """Reference: every generator at m (..., n), term by term from the template's terms in m."""
    out = []
    for _, (factors, coef, owner) in tpl.terms.items():
        vals = np.prod(m[..., factors], axis=-1) * coef
        out.append(np.stack([vals[..., owner == o].sum(axis=-1) for o in np.unique(owner)], axis=-1))
    return np.concatenate(out, axis=-1)


@pytest.mark.parametrize("desc", ["E+flambda", "lambda+F+lambda"])
def test_generator_polynomials_jacobian_and_residuals_agree_with_the_terms_in_m(desc):
    from driver.solvers import numeric
    tpl = load_solver(desc, strategy="template").template
    rng = np.random.default_rng(3)
    N = rng.normal(size=(2, tpl.n, tpl.s + 1))
    g = rng.normal(size=(2, 5, tpl.s)) + 1j * rng.normal(size=(2, 5, tpl.s))
    gt = np.concatenate([g, np.ones((2, 5, 1))], axis=-1)
    m = np.swapaxes(N @ np.swapaxes(gt, 1, 2), 1, 2)
    polys = numeric.generator_polynomials(tpl, N)
    mons = numeric.monomial_values(gt, max(tpl.terms))
    values = np.concatenate([mons[d] @ np.swapaxes(P, 1, 2) for d, P in zip(tpl.terms, polys)], axis=-1)
    assert np.allclose(values, _terms_at(tpl, m), rtol=1e-12, atol=1e-12)
    # the Jacobian in g against central differences of the terms in m
    J = np.concatenate([(mons[d - 1] @ D).reshape(2, 5, -1, tpl.s)
                        for d, D in zip(tpl.terms, numeric.jacobian_tables(tpl, polys))], axis=-2)
    h = 1e-6
    for k in range(tpl.s):
        e = np.zeros(tpl.s + 1)
        e[k] = h
        fd = (_terms_at(tpl, np.swapaxes(N @ np.swapaxes(gt + e, 1, 2), 1, 2))
              - _terms_at(tpl, np.swapaxes(N @ np.swapaxes(gt - e, 1, 2), 1, 2))) / (2 * h)
        assert np.allclose(J[..., k], fd, rtol=1e-6, atol=1e-6)
    # residuals: the largest |generator| at m / |m|, each per the sum of its |coefficients|
    scale = np.concatenate([np.array([np.abs(c[o == u]).sum() for u in np.unique(o)])
                            for _, (_, c, o) in tpl.terms.items()])
    want = np.max(np.abs(_terms_at(tpl, m / np.linalg.norm(m, axis=-1, keepdims=True))) / scale, axis=-1)
    assert np.allclose(numeric.residuals(tpl, N, polys, g), want, rtol=1e-10)


def test_refinement_converges_quadratically_from_a_perturbed_root():
    from driver.solvers import numeric
    s = load_solver("E+flambda", "template")
    tpl = s.template
    x1, x2, _ = problem_scenes(tpl, 4, 11)
    N, _ = numeric.null_space(numeric.data_matrix(tpl, x1, x2))
    polys = numeric.generator_polynomials(tpl, N)
    gamma = numeric.eigen_stage(tpl, N, polys)
    res0 = np.where(np.all(gamma.imag == 0, axis=-1), numeric.residuals(tpl, N, polys, gamma), np.inf)
    best = np.argmin(res0, axis=1)                                     # the best real root of each
    root = numeric.refine(tpl, polys, np.take_along_axis(gamma, best[:, None, None], axis=1), steps=3).real
    start = root + 1e-5 * np.random.default_rng(0).normal(size=root.shape)
    one, two = (numeric.refine(tpl, polys, start, steps=k) for k in (1, 2))
    e0, e1, e2 = (np.max(np.abs(x - root)) for x in (start, one, two))
    assert e1 < 1e-7 and e2 < 1e-11 and e2 < e1 < e0


def test_a_polished_root_counts_as_converged_only_within_polished_tol(monkeypatch):
    import driver.solvers as S
    assert S.POLISHED_TOL < S.RESIDUAL_TOL
    s = load_solver("E+flambda", "pencil", fallback="none")
    x1, x2, _ = problem_scenes(s.template, 5, seed=3)
    assert not s.solve_batch(x1, x2)["unstable"].any()
    monkeypatch.setattr(S, "POLISHED_TOL", 0.0)       # no polished root converges now
    assert s.solve_batch(x1, x2)["unstable"].all()
    out = load_solver("E+flambda", "pencil").solve_batch(x1, x2)
    assert out["fallback"].all() and not out["unstable"].any()
    # the null-space solvers keep Section 5's threshold
    assert not load_solver("E+flambda", "template").solve_batch(x1, x2)["unstable"].any()


def _solver(*args, compact: bool = True, **kw):
    """load_solver with the compiled runtime's compact path on or off (Solver.compact)."""
    s = load_solver(*args, **kw)
    s.compact = compact
    return s


@pytest.mark.parametrize("compact", [True, False])
def test_what_a_reduced_solver_leaves_unstable_its_fallback_solves(monkeypatch, compact):
    import driver.solvers as S
    s = _solver("f+E+lambda", "pencil", compact=compact)
    assert s.fallback_strategy == "paper" and load_solver("E+lambda", "greedy").fallback_strategy == "template"
    assert load_solver("E+lambda", "template").fallback_strategy is None
    assert load_solver("f+E+lambda", "paper").fallback_strategy is None
    assert load_solver("E+lambda", "greedy", fallback="none").fallback_strategy is None
    # a problem whose null-space template is missing (as lambda1f+E+flambda2's) has no fallback
    greedy = load_solver("E+lambda", "greedy")
    monkeypatch.setattr(S, "template_path", lambda d, st="template": Path("/nonexistent") / d)
    assert greedy.fallback_strategy is None and greedy.fallback_solver() is None
    monkeypatch.undo()
    x1, x2, truth = problem_scenes(s.template, 6, seed=2)
    own = s.solve_batch(x1, x2)
    assert not own["fallback"].any() and not own["unstable"].any()
    # the near-real roots of instances 1 and 4 unconverged in every chart: those two are solved again
    orig, orig_compact = S.Solver._chart, S.Solver._chart_compact

    def spoiled(self, c, a, b, C, N0, rc):
        m, res, near = orig(self, c, a, b, C, N0, rc)
        hit = np.array([any(np.array_equal(p, x1[i]) for i in (1, 4)) for p in a])
        res[hit[:, None] & near] = 1.0          # their near-real roots: unstable, not singular
        return m, res, near

    def spoiled_compact(self, c, a, b, C, N0, todo):
        inst, m, res, ref, failed = orig_compact(self, c, a, b, C, N0, todo)
        res[np.isin(inst, [1, 4]) & ref] = 1.0
        return inst, m, res, ref, failed
    monkeypatch.setattr(S.Solver, "_chart", spoiled)
    monkeypatch.setattr(S.Solver, "_chart_compact", spoiled_compact)
    out = s.solve_batch(x1, x2)
    paper = load_solver("f+E+lambda", "paper").solve_batch(x1[[1, 4]], x2[[1, 4]])
    assert out["fallback"].tolist() == [False, True, False, False, True, False] and not out["unstable"].any()
    for i, j in ((1, 0), (4, 1)):
        assert [sol["lam"] for sol in out["solutions"][i]] == [sol["lam"] for sol in paper["solutions"][j]]
    for i in (0, 2, 3, 5):
        assert [sol["lam"] for sol in out["solutions"][i]] == [sol["lam"] for sol in own["solutions"][i]]
    alone = _solver("f+E+lambda", "pencil", fallback="none", compact=compact).solve_batch(x1, x2)
    assert alone["unstable"].tolist() == [False, True, False, False, True, False] and not alone["fallback"].any()


def test_the_fallback_finds_scenes_the_pencil_solver_cannot():
    # scenes of seed 9 where every chart of the pencil formulation leaves a root unconverged and
    # misses the truth (found in 3000 scenes); Section 5's solver finds them
    s = load_solver("f+E+lambda", "pencil")
    x1, x2, truth = problem_scenes(s.template, 3000, seed=9)
    hard = [497, 546, 731, 1791]
    t = {k: v[hard] for k, v in truth.items()}
    alone = load_solver("f+E+lambda", "pencil", fallback="none").solve_batch(x1[hard], x2[hard])
    out = s.solve_batch(x1[hard], x2[hard])
    assert alone["unstable"].all() and out["fallback"].all()
    for b in range(len(hard)):
        one = {k: v[b] for k, v in t.items()}
        e = errors(out["solutions"][b], one)
        assert e is not None and max(e.values()) < 1e-6
        e0 = errors(alone["solutions"][b], one)
        assert e0 is None or max(e0.values()) > 1e-6


@pytest.mark.parametrize("compact", [True, False])
def test_charts_that_disagree_on_the_near_real_roots_leave_the_instance_to_the_fallback(monkeypatch, compact):
    import driver.solvers as S
    s = _solver("f+E+lambda", "pencil", fallback="none", compact=compact)
    x1, x2, truth = problem_scenes(s.template, 3, seed=2)
    assert not s.solve_batch(x1, x2)["unstable"].any()
    orig, orig_compact = S.Solver._chart, S.Solver._chart_compact

    def lose_a_pair_compact(self, c, a, b, C, N0, todo):
        # the same on the compact output: a root made clearly complex is one left out, or (as
        # here) one of residual 0 that is not refined
        inst, m, res, ref, failed = orig_compact(self, c, a, b, C, N0, todo)
        k = np.flatnonzero((inst == 1) & ref)
        if c == 0:
            res[k[0]] = 1.0
        else:
            ref[k[:2]], res[k[:2]], m[k[:2]] = False, 0.0, np.nan
        return inst, m, res, ref, failed

    def lose_a_pair(self, c, a, b, C, N0, rc):
        # instance 1: chart 0 leaves a near-real root unconverged, the later charts converge
        # everywhere with two near-real roots fewer (a real pair turned complex, unjudged)
        m, res, near = orig(self, c, a, b, C, N0, rc)
        for i in np.flatnonzero([np.array_equal(p, x1[1]) for p in a]):
            k = np.flatnonzero(near[i])
            if c == 0:
                res[i, k[0]] = 1.0
            else:
                near[i, k[:2]], res[i, k[:2]], m[i, k[:2]] = False, 0.0, np.nan
        return m, res, near
    monkeypatch.setattr(S.Solver, "_chart", lose_a_pair)
    monkeypatch.setattr(S.Solver, "_chart_compact", lose_a_pair_compact)
    assert s.solve_batch(x1, x2)["unstable"].tolist() == [False, True, False]
    out = _solver("f+E+lambda", "pencil", compact=compact).solve_batch(x1, x2)
    assert out["fallback"].tolist() == [False, True, False] and not out["unstable"].any()
    monkeypatch.undo()
    # a real scene (seed 22, found in 20 000): chart 0 finds the truth with two roots unconverged,
    # the last chart converges everywhere with two near-real roots fewer and without the truth
    x1, x2, truth = problem_scenes(s.template, 20000, seed=22)
    t = {k: v[6264] for k, v in truth.items()}
    alone = s.solve_batch(x1[6264:6265], x2[6264:6265])
    out = _solver("f+E+lambda", "pencil", compact=compact).solve_batch(x1[6264:6265], x2[6264:6265])
    assert alone["unstable"].tolist() == [True] and out["fallback"].tolist() == [True]
    e0, e = errors(alone["solutions"][0], t), errors(out["solutions"][0], t)
    assert max(e0.values()) > 1e-3 and max(e.values()) < 1e-6


def test_a_bad_fallback_is_refused():
    with pytest.raises(SolverInputError, match="unknown fallback"):
        load_solver("E+lambda", "greedy", fallback="yes")


@pytest.mark.parametrize("compact", [True, False])
def test_a_template_singular_in_every_chart_falls_back_but_degenerate_data_do_not(monkeypatch, compact):
    import driver.solvers as S
    s = _solver("E+flambda", "pencil", backend="c", compact=compact)   # the fallback: numpy's null-space solver
    assert s.fallback_strategy == "template"
    x1, x2, truth = problem_scenes(s.template, 3, seed=4)
    x1[2], x2[2] = 0.0, 0.0                                      # degenerate data
    orig, orig_compact = S.Solver._chart, S.Solver._chart_compact

    def singular_compact(self, c, a, b, C, N0, todo):
        inst, m, res, ref, failed = orig_compact(self, c, a, b, C, N0, todo)
        failed[todo == 0] = True                                 # instance 0: its template singular
        keep = inst != 0
        return inst[keep], m[keep], res[keep], ref[keep], failed

    def singular(self, c, a, b, C, N0, rc):
        m, res, near = orig(self, c, a, b, C, N0, rc)
        if self.strategy == "pencil":                            # not the fallback's own charts
            res[np.array([np.array_equal(p, x1[0]) for p in a])] = np.inf
        return m, res, near
    monkeypatch.setattr(S.Solver, "_chart", singular)
    monkeypatch.setattr(S.Solver, "_chart_compact", singular_compact)
    out = s.solve_batch(x1, x2)
    assert out["fallback"].tolist() == [True, False, False] and out["failed"].tolist() == [False, False, True]
    assert out["reason"] == [None, None, "degenerate data"]
    e = errors(out["solutions"][0], {k: v[0] for k, v in truth.items()})
    assert max(e.values()) < 1e-6
    alone = _solver("E+flambda", "pencil", fallback="none", compact=compact).solve_batch(x1, x2)
    assert alone["reason"] == ["singular elimination template", None, "degenerate data"]


@pytest.mark.parametrize("descriptor,strategy", [("f+E+lambda", "pencil"), ("f+E+lambda", "reduced"),
                                                 ("E+flambda", "greedy"), ("lambda+F+lambda", "reduced"),
                                                 ("E+lambda", "greedy")])
def test_the_compact_path_gives_what_the_full_arrays_give(descriptor, strategy):
    # the compiled runtime's compact output (the roots computed only, polished in place, F and
    # the unknowns by finish_points) against the full arrays of every root and numpy's recovery
    s = _solver(descriptor, strategy, backend="c")
    x1, x2, truth = problem_scenes(s.template, 300, seed=12)
    a = s.solve_batch(x1, x2)
    s.compact = False
    b = s.solve_batch(x1, x2)
    for k in ("failed", "unstable", "fallback"):
        assert a[k].tolist() == b[k].tolist()
    assert a["reason"] == b["reason"]
    assert sum(map(len, a["solutions"])) > 300
    for u, v in zip(a["solutions"], b["solutions"]):
        assert len(u) == len(v)
        for p, q in zip(u, v):
            assert p.keys() == q.keys() and p["real"] is True
            for k in p:
                np.testing.assert_allclose(p[k], q[k], rtol=1e-7, atol=1e-12)


def test_finish_points_recovers_F_the_distortion_and_f_as_numpy_does():
    from driver.solvers import kernel
    from driver.solvers.recover import split
    for d in ("f+E+lambda", "E+flambda", "lambda1+F+lambda2"):
        s = load_solver(d, backend="c")
        K, _ = s.compiled
        rng = np.random.default_rng(3)
        m = rng.normal(size=(50, s.template.n)) * np.exp(1j * rng.uniform(0, 6.3, size=(50, 1)))  # real up to phase
        m[-1] += 1e-3j * rng.normal(size=s.template.n)                                         # not real
        r = K.finish(kernel.finish_tables(s.template), m, 1e-8)
        assert r["real"].tolist() == [True] * 49 + [False]
        u = m / np.linalg.norm(m, axis=-1, keepdims=True)
        u = u * np.conj(u[np.arange(50), np.argmax(np.abs(u), axis=-1)])[:, None]
        u = u / np.abs(u[np.arange(50), np.argmax(np.abs(u), axis=-1)])[:, None]
        X, lam = split(s.template, u[:49].real)
        F = X / np.linalg.norm(X, axis=(-2, -1), keepdims=True)
        np.testing.assert_allclose(r["F"][:49], F, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(r["params"][:49], lam, rtol=1e-10)
        if "f" in s.unknowns:
            np.testing.assert_allclose(r["f"][:49], focal_length(s.template.model, F), rtol=1e-9)
        else:
            assert np.isnan(r["f"]).all()


def test_polish_refuses_indices_outside_its_bases():
    from driver.solvers import kernel
    s = load_solver("f+E+lambda", "pencil", backend="c")
    K, _ = s.compiled
    pt = kernel.polish_tables(s.template.reduced.model)
    N = np.linalg.qr(np.random.default_rng(1).normal(size=(2, s.template.n, 5)))[0]
    m = np.ones((3, s.template.n), dtype=complex)
    with pytest.raises(ValueError, match="inst must give"):
        K.polish(pt, N, m, 3, inst=np.array([0, 1, 2]))
    with pytest.raises(ValueError, match="3 points but 2"):
        K.polish(pt, N, m, 3)


def test_the_bench_times_f_E_lambda_solvers_in_turns_against_the_papers():
    from driver.bench import fel_in_turns
    lines: list[str] = []
    out = fel_in_turns(lines.append, ["paper", "pencil"], rounds=2, scenes=20)
    assert set(out) == {"paper", "pencil"} and out["paper"]["vs_paper"] == 1.0
    assert out["pencil"]["us"] > 0 and out["pencil"]["vs_paper"] == out["pencil"]["us"] / out["paper"]["us"]
    assert len(lines) == 1 and "2 rounds of 20 scenes" in lines[0] and "pencil" in lines[0]
