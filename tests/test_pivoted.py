"""The basis chosen by column-pivoted QR (driver.solvers.pivoted) for the null-space templates."""

from __future__ import annotations

import numpy as np
import pytest

from driver.solvers import SolverInputError, load_solver, pivoted
from driver.solvers.scenes import errors, problem_scenes


def _found(s, n, seed):
    x1, x2, truth = problem_scenes(s.template, n, seed=seed)
    out = s.solve_batch(x1, x2)
    hits = 0
    for b in range(n):
        e = errors(out["solutions"][b], {k: v[b] for k, v in truth.items()})
        hits += e is not None and max(e.values()) < 1e-6
    return hits, out


def test_the_permissible_split_covers_the_columns_and_is_closed_under_the_action():
    tpl = load_solver("f+E+flambda", strategy="template").template
    pm = pivoted.permissible(tpl)
    assert (pm.n_e, pm.n_r, pm.n_p) == (33, 83, 209)
    assert sorted(pm.order.tolist()) == list(range(tpl.shape[1]))
    cols = [tpl.columns[j] for j in pm.order]
    E, R, P = cols[:pm.n_e], cols[pm.n_e:pm.n_e + pm.n_r], cols[pm.n_e + pm.n_r:]
    a = tpl.action - 1
    up = [tuple(x + (i == a) for i, x in enumerate(m)) for m in P]
    assert set(up) <= set(P) | set(R) and set(R) <= set(up)          # R' = g_a P minus P
    for q, m in enumerate(up):
        assert (P if pm.action_in_p[q] else R)[pm.action_pos[q]] == m
    s = tpl.s
    assert [P[q] for q in pm.gamma_pos] == [tuple(int(i == k) for i in range(s)) for k in range(-1, s)]
    assert not any(tuple(x + (i == a) for i, x in enumerate(m)) in set(cols) for m in E)


def test_the_pivoted_basis_recovers_seeded_scenes_and_agrees_with_the_standard_one():
    piv = load_solver("f+E+flambda", basis_selection="pivoted")
    std = load_solver("f+E+flambda", basis_selection="standard")
    assert (piv.basis, std.basis) == ("pivoted", "standard")
    hits, out = _found(piv, 12, seed=3)
    assert hits >= 11 and not out["failed"].any()
    x1, x2, _ = problem_scenes(piv.template, 3, seed=5)
    for a, b in zip(piv.solve_batch(x1, x2)["solutions"], std.solve_batch(x1, x2)["solutions"]):
        Fa = [s["F"] * np.sign(s["F"].flat[np.argmax(np.abs(s["F"]))]) for s in a]
        Fb = [s["F"] * np.sign(s["F"].flat[np.argmax(np.abs(s["F"]))]) for s in b]
        assert len(Fa) == len(Fb)                       # the same real solutions
        for F in Fa:
            assert min(np.linalg.norm(F - G) for G in Fb) < 1e-8


def test_auto_pivots_only_large_null_space_templates():
    assert load_solver("lambda1+E+flambda2").basis == "pivoted"        # 666 columns
    assert load_solver("F+lambda", "template").basis == "standard"     # 34
    assert load_solver("F+lambda", "template", basis_selection="pivoted").basis == "pivoted"
    assert load_solver("F+lambda", strategy="greedy").basis == "standard"
    assert "basis 'pivoted'" in repr(load_solver("F+lambda", "template", basis_selection="pivoted"))


def test_a_small_template_with_the_pivoted_basis_finds_its_roots():
    hits, _ = _found(load_solver("F+lambda", "template", basis_selection="pivoted"), 30, seed=8)
    assert hits >= 29


@pytest.mark.parametrize("kwargs, message", [
    ({"basis_selection": "qr"}, "unknown basis selection 'qr'"),
    ({"strategy": "reduced", "basis_selection": "pivoted"}, "null-space formulation"),
    ({"strategy": "paper", "basis_selection": "pivoted"}, "null-space formulation"),
])
def test_bad_basis_selections_are_refused(kwargs, message):
    desc = "f+E+lambda" if kwargs.get("strategy") == "paper" else "E+lambda"
    with pytest.raises(SolverInputError, match=message):
        load_solver(desc, **kwargs)


def test_a_rank_deficient_permissible_block_is_a_singular_template():
    with pytest.raises(np.linalg.LinAlgError, match="rank"):
        pivoted._combinations(np.zeros((6, 6)), 2)
    S = np.random.default_rng(1).normal(size=(6, 6))
    basis, X = pivoted._combinations(np.triu(S), 2)      # rank 6 >= 4: fine
    assert X.shape == (6, 2) and np.allclose(X[basis], np.eye(2))
