"""The greedy-basis templates (strategy "greedy": ``BasisSelection => "Greedy"`` of
eliminationTemplate in the reduced formulation): their sizes against the standard-basis ones and
the public ones, the truth on seeded scenes and the errors (regeneration: test_reduced)."""

from __future__ import annotations

import json

import pytest

from driver.solvers import DESCRIPTORS, SolverInputError, load_solver
from driver.solvers.scenes import errors, problem_scenes
from driver.solvers.template import TemplateError, template_path

GREEDY = [d for d in DESCRIPTORS if template_path(d, "greedy").exists()]


def test_the_greedy_templates_are_smaller_than_the_standard_basis_ones():
    assert {"F+lambda", "E+lambda"} <= set(GREEDY)
    # the smallest public templates (Martyushev et al. 2022), in the same unknowns
    assert load_solver("F+lambda", strategy="greedy").shape == (7, 15)
    assert load_solver("E+lambda", strategy="greedy").shape == (14, 40)
    for d in GREEDY:
        a = load_solver(d, strategy="greedy").shape
        b = load_solver(d, strategy="reduced" if template_path(d, "reduced").exists() else "template").shape
        assert a[0] * a[1] < b[0] * b[1], d


@pytest.mark.parametrize("desc", GREEDY)
def test_the_true_solution_is_found_on_seeded_scenes(desc):
    s = load_solver(desc, strategy="greedy")
    assert s.template.formulation == "Reduced" and s.strategy == "greedy"
    basis = json.loads(template_path(desc, "greedy").read_text())["basis_selection"]
    assert basis == "Greedy"
    n = 40
    x1, x2, truth = problem_scenes(s.template, n, seed=7)
    out = s.solve_batch(x1, x2)
    found = sum((lambda e: e is not None and max(e.values()) < 1e-6)(
        errors(out["solutions"][b], {k: v[b] for k, v in truth.items()})) for b in range(n))
    assert found >= n - 1
    for sols in out["solutions"]:
        assert len(sols) <= s.degree and len(sols) % 2 == s.degree % 2


def test_an_mp_job_of_a_greedy_solver_reproduces_its_seed():
    from driver.mpjobs import run_mp_job, template_hash
    spec = {"kind": "mp", "problem": "F+lambda", "strategy": "greedy", "seed": 3, "count": 30,
            "template": template_hash("F+lambda", "greedy")}
    a, b = run_mp_job(spec), run_mp_job(spec)
    assert a["missed"] == b["missed"] <= 1 and a["log10_err"] == b["log10_err"] and a["shape"] == [7, 15]
    assert a["strategy"] == "greedy"


def test_a_problem_without_a_greedy_template_is_refused():
    missing = [d for d in DESCRIPTORS if d not in GREEDY]
    with pytest.raises(SolverInputError, match="has no template for strategy 'greedy'.*--basis-selection Greedy"):
        load_solver(missing[0], strategy="greedy")
    with pytest.raises(TemplateError, match="no template file for strategy 'paper'"):
        template_path("f+E+lambda", "paper")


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
