"""Section 5's experiments by any f+E+λ solver (kind felsolver, driver/felsolver.py): the fel job's
scenes and histograms, the paper strategy equal to the fel job, the pencil solver's tables close to
it on the same scenes, the spec errors, and the report's section."""

from __future__ import annotations

import pytest

from driver.errors import DriverError
from driver.felsolver import run_felsolver_job
from driver.feljobs import run_fel_job
from driver.jobs import validate
from driver.schemas import validate_result


def _job(strategy, scenario="noise-free", seed=3, count=60):
    return {"kind": "felsolver", "strategy": strategy, "scenario": scenario, "seed": seed, "count": count}


@pytest.mark.parametrize("scenario", ["noise-free", "sideways"])
def test_the_paper_strategy_is_the_fel_job_on_the_same_scenes(scenario):
    ours = run_felsolver_job(_job("paper", scenario))
    fel = run_fel_job({"kind": "fel", "scenario": scenario, "seed": 3, "count": 60})
    for key in ("real_roots", "positive_f", "no_close_root", "failed", "log10_err_lam"):
        assert ours[key] == fel[key], key
    validate_result("felsolver", ours)
    assert ours["fallback"] == 0 and ours["us_per_instance"] > 0


def test_the_pencil_solver_finds_the_paper_solvers_roots_and_reproduces():
    a, b = run_felsolver_job(_job("pencil", count=100)), run_felsolver_job(_job("pencil", count=100))
    for key in ("real_roots", "positive_f", "no_close_root", "fallback", "log10_err_lam"):
        assert a[key] == b[key], key
    p = run_felsolver_job(_job("paper", count=100))
    # per count of real solutions at most a scene or two apart (a near-double root judged differently)
    keys = set(a["real_roots"]) | set(p["real_roots"])
    assert sum(abs(a["real_roots"].get(k, 0) - p["real_roots"].get(k, 0)) for k in keys) <= 4
    assert a["no_close_root"] <= p["no_close_root"] + 1


@pytest.mark.parametrize("spec, message", [
    (_job("fast"), "unknown strategy"),
    (_job("pencil", scenario="blur"), "unknown scenario"),
    (_job("pencil", count=0), "count must be positive"),
    ({**_job("pencil"), "scene": "centre"}, "unknown field"),
    ({**_job("pencil"), "seed": "1"}, "must be int"),
])
def test_bad_felsolver_specs_are_refused(spec, message):
    with pytest.raises(DriverError, match=message):
        validate(spec)


def test_the_minimal_sweep_reports_the_tables_by_each_solver(tmp_path):
    from driver.mpreport import scenario_section
    from driver.papers.mp import MP_SPECS, SCENARIO_STRATEGIES, mp_jobs
    jobs = [j for j in mp_jobs("quick") if j["kind"] == "felsolver"]
    assert len(jobs) == MP_SPECS["quick"]["scenario_jobs"] * 3 * len(SCENARIO_STRATEGIES)
    for j in jobs:
        validate(j)
    res = {f"noise-free/{st}": [run_felsolver_job(_job(st, count=40))] for st in ("paper", "pencil")}
    text = "\n".join(scenario_section(res))
    assert "| Table5 | paper | 40 |" in text and "| Table6 | pencil | 40 |" in text
    assert "Table7" not in text                        # no noise jobs: no rows


def test_the_measured_best_solver_is_the_fastest_without_significantly_more_misses():
    from driver.mpreport import defaults_section, measured_best
    row = lambda missed, us: {"missed": missed, "n": 10000, "us_per_instance": us}  # noqa: E731
    rows = {"E+lambda/template": row(1, 599), "E+lambda/reduced": row(6, 220), "E+lambda/greedy": row(2, 217),
            "F+lambda/template": row(1, 114), "F+lambda/greedy": row(16, 42)}
    assert measured_best(rows, "E+lambda") == "greedy"           # 2 and 6 against 1: noise
    assert measured_best(rows, "F+lambda") == "template"         # 16 against 1: not noise
    assert measured_best(rows, "E+flambda") is None
    # a default within TIME_TOLERANCE of the fastest stays; one slower than that does not
    assert measured_best(rows, "E+lambda", "reduced") == "reduced"   # 220 against 217
    assert measured_best(rows, "E+lambda", "template") == "greedy"   # 599
    assert measured_best(rows, "F+lambda", "greedy") == "template"   # not among the good ones
    table = "\n".join(defaults_section(rows))
    assert "| E+lambda | greedy | greedy | ✓ |" in table and "| F+lambda | greedy | template | ✗ |" in table


def test_the_issues_targets_are_checked_against_the_sweep():
    from driver.mpreport import targets_section
    row = lambda missed, shape, us=100.0, basis=23, degree=23, lam=-12.9: {  # noqa: E731
        "missed": missed, "n": 10000, "shape": shape, "basis": basis, "degree": degree, "us_per_instance": us,
        "median_log10_err": {"F": -13.0, "lam": lam}}
    rows = {"F+lambda/template": row(1, [26, 34]), "F+lambda/greedy": row(2, [7, 15]),
            "lambda+F+lambda/greedy": row(2, [32, 48]), "lambdaf+E+flambda/template": row(300, [8646, 2850]),
            "f+E+lambda/paper": row(10, [103, 126], us=250.0),
            "f+E+lambda/pencil": row(8, [16, 39], us=90.0), "f+E+lambda/greedy": row(80, [48, 71], us=180.0, lam=-9.5)}
    lit = {"F+lambda": {"template": [7, 15]}, "lambda+F+lambda": {"template": [19, 39]},
           "lambdaf+E+flambda": {"template": [138, 210]}}
    text = "\n".join(targets_section(rows, lit, {"noise-free/paper": {"us_per_instance": 250.0},
                                                  "noise-free/pencil": {"us_per_instance": 120.0}}))
    assert "| F+lambda | 99.99 % (template, 10000 scenes) | ✓ | 7 × 15 | 7 × 15 | ✓ |" in text
    assert "| lambda+F+lambda | 99.98 % (greedy, 10000 scenes) | ✓ | 32 × 48 | 19 × 39 | ✗ |" in text
    assert "| lambdaf+E+flambda | 97.00 % (template, 10000 scenes) | ✗ |" in text
    assert "| lambda1f+E+flambda2 | no solver | ✗ |" in text
    assert "| f+E+lambda | 99.92 % (pencil, 10000 scenes) | ✓ | 16 × 39 |" in text
    assert "| pencil | 16 × 39, \\|B\\| 23 | ✓ | 0.36 ✓ | -12.9 ✓ | 0.08 % ✓ |" in text
    assert "| greedy | 48 × 71, \\|B\\| 23 | ✗ | 0.72 ✗ | -9.5 ✗ | 0.80 % ✗ |" in text
    assert "takes 0.48 times Section 5's solver's time ✗" in text
