"""Interpolation over ZZ/p (driver/modp.py, driver/interp.py): the linear algebra, the graded
pieces against M2's exact Hilbert function and minimal generators, Example 14, bad input."""

from __future__ import annotations

import json
from math import comb

import numpy as np
import pytest

import jsonschema

from driver import interp, modp, rigidsamples
from driver.schemas import TABLE2_ROW, validate_result
from driver.interpjobs import cameras, run_interp_job
from tests.m2helpers import m2_run

P = 32003


def low_rank(rng: np.random.Generator, r: int, c: int, k: int) -> np.ndarray:
    return (rng.integers(0, P, (r, k)) @ rng.integers(0, P, (k, c))) % P


@pytest.mark.parametrize("shape", [(40, 30, 7), (300, 200, 150), (130, 400, 129), (257, 260, 260)])
def test_echelon_rank_and_kernel(shape):
    r, c, k = shape
    A = low_rank(np.random.default_rng(r), r, c, min(k, r, c))
    E = modp.echelon(A, P, block=64)
    assert E.rank == min(k, r, c) == modp.rank(A, P)
    assert np.array_equal(E.rows[:, E.pivots], np.eye(E.rank, dtype=np.int64))
    K = E.kernel()
    assert K.shape == (c - E.rank, c) and not np.any(A @ K.T % P)
    # the kernel vectors are independent (their free coordinates form an identity)
    assert modp.rank(K, P) == K.shape[0]


def test_modp_bad_prime():
    for p in (1, 2, 9, 1 << 23):
        with pytest.raises(ValueError, match="odd prime"):
            modp.echelon(np.eye(3, dtype=np.int64), p)


def test_exponents_and_veronese():
    assert len(interp.exponents(3, 4)) == comb(6, 2) and len(interp.exponents(6, 3)) == comb(8, 5)
    X = np.array([[2, 3, 5], [7, 1, 0]])
    V = interp.veronese(X, 2, P)
    assert [list(e) for e in interp.exponents(3, 2)][:3] == [[2, 0, 0], [1, 1, 0], [1, 0, 1]]
    assert V[0].tolist() == [4, 6, 10, 9, 15, 25] and V[1].tolist() == [49, 7, 0, 1, 0, 0]
    # the Khatri-Rao order: the last block varies fastest
    E = interp.evaluation_matrix([X, X], (1, 1), P)
    assert E[0].tolist() == [4, 6, 10, 6, 9, 15, 10, 15, 25]
    assert interp.multidegrees(3, 2) == [(0, 0, 2), (0, 1, 1), (0, 2, 0), (1, 0, 1), (1, 1, 0), (2, 0, 0)]


def test_sphere_pairs_are_at_distance_one():
    X, Y = rigidsamples._sphere_pairs(50, np.random.default_rng(0), P)
    q = Y[:, 3]
    inv = np.array([pow(int(x), P - 2, P) for x in q])
    diff = (Y[:, :3] * inv[:, None] - X[:, :3]) % P
    assert np.all((diff * diff).sum(axis=1) % P == 1)


@pytest.fixture(scope="module")
def n2():
    A, _ = cameras(2, 3, P)
    return A, interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3, 3, 3, 3), P, seed=3)


DEGREES = [(1, 1, 0, 0), (0, 0, 1, 1), (1, 0, 1, 0), (1, 1, 1, 1), (2, 1, 2, 1), (2, 2, 1, 1), (2, 2, 2, 2)]


def test_dimensions_agree_with_m2(n2):
    """dim J_d by interpolation equals #monomials - hilbertFunction(d, R/J_A) from M2's elimination."""
    _, I = n2
    code = ("A = randomCameras(2, RandomSeed => 3, CoefficientRing => kk); J = rigidMultiviewIdeal A; "
            "print toString apply(" + str([list(d) for d in DEGREES]).replace("[", "{").replace("]", "}")
            + ", d -> hilbertFunction(d, J))")
    rc, out = m2_run("RigidMultiview", "kk = ZZ/32003", code)
    assert rc == 0, out
    hf = json.loads(out.strip().splitlines()[-1].replace("{", "[").replace("}", "]"))
    assert [I.monomial_count(d) - h for d, h in zip(DEGREES, hf)] == [I.dim(d) for d in DEGREES]


def test_generators_n2(n2):
    """Proposition 1's degrees: one bilinear form per point, nine octics of degree (2,2,2,2),
    nothing else up to total degree 4; reproducible from the seed."""
    A, I = n2
    counts, skipped = interp.generator_counts(I, 4)
    assert counts == {(1, 1, 0, 0): 1, (0, 0, 1, 1): 1} and skipped == []
    assert I.generators((2, 2, 2, 2)) == 9 and I.generators((2, 1, 2, 1)) == 0
    again = interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3, 3, 3, 3), P, seed=3)
    assert np.array_equal(again.kernel((2, 1, 2, 1)), I.kernel((2, 1, 2, 1)))


def test_example14_low_degrees():
    """Sym_2(V_A): the seven generators (1,1) x 3, (3,0), (2,1), (1,2), (0,3) (total <= 3, which
    M2's elimination confirms in the reproduction); the first new generator of the unlabeled
    rigid variety, of degree (2,2); and the job's result."""
    out = run_interp_job({"kind": "rm_interp", "model": "unlabeled", "n": 2, "seed": 1, "field": P, "max_total": 4})
    assert out["sym2_degrees"] == {"11": 3, "03": 1, "12": 1, "21": 1, "30": 1} and out["sym2_gens"] == 7
    assert out["new_degrees"] == {"22": 1} and out["skipped"] == [] and out["m2_version"]
    validate_result("rm_interp", out)


def test_bad_input(n2):
    A, I = n2
    with pytest.raises(ValueError, match="4 entries"):
        I.dim((1, 1, 0))
    with pytest.raises(ValueError, match="negative"):
        I.generators((1, -1, 0, 0))
    with pytest.raises(ValueError, match="too small for the sampling"):
        interp.Interpolation(rigidsamples.rigid_sampler(A, 7), (3, 3, 3, 3), 7)
    with pytest.raises(ValueError, match="not 3 x 4"):
        rigidsamples.rigid_sampler([np.zeros((3, 3))], P)
    with pytest.raises(ValueError, match="rank 3"):
        rigidsamples.rigid_sampler([np.zeros((3, 4))], P)
    with pytest.raises(ValueError, match="two cameras"):
        rigidsamples.unlabeled_sampler(A + A[:1], P)
    capped = interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3, 3, 3, 3), P, max_entries=10_000)
    with pytest.raises(interp.TooLarge, match=r"multidegree \[2, 2, 2, 2\] needs a \d+ x 1296 evaluation matrix"):
        capped.dim((2, 2, 2, 2))
    counts, skipped = interp.generator_counts(capped, 8, min_total=8)
    assert skipped and all(s.rows * s.cols > 10_000 for s in skipped)
    # focal points not in general position: two cameras with one centre, four coplanar centres
    B = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]])
    with pytest.raises(ValueError, match="cameras 1, 2 coincide"):
        rigidsamples.rigid_sampler([B, 2 * B], P)
    # focal points e_0, e_1, e_2 and (1, 1, 0, 0) (collinear with e_0, e_1) or (1, 1, 1, 0) (coplanar)
    base = [np.array([[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]), np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
            np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]])]
    with pytest.raises(ValueError, match="cameras 1, 2, 4 are collinear"):
        rigidsamples.rigid_sampler(base + [np.array([[1, -1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])], P)
    with pytest.raises(ValueError, match="cameras 1, 2, 3, 4 are coplanar"):
        rigidsamples.rigid_sampler(base + [np.array([[1, -1, 0, 0], [0, 1, -1, 0], [0, 0, 0, 1]])], P)
    from driver.errors import DriverError
    with pytest.raises(DriverError, match="unknown model"):
        run_interp_job({"model": "labeled", "n": 2, "seed": 1, "field": P, "max_total": 2})
    with pytest.raises(DriverError, match="n = 2 cameras"):
        run_interp_job({"model": "unlabeled", "n": 3, "seed": 1, "field": P, "max_total": 2})


def test_modp_matmul_and_inverse_are_exact_for_large_primes():
    p = 4194301                     # the largest prime below 2^22 (modp.MAX_PRIME)
    rng = np.random.default_rng(5)
    A, B = rng.integers(0, p, (7, 900)), rng.integers(0, p, (900, 5))
    exact = [[sum(int(a) * int(b) for a, b in zip(row, col)) % p for col in B.T] for row in A]
    assert modp.matmul(A, B, p).astype(np.int64).tolist() == exact
    U = np.triu(rng.integers(0, p, (40, 40)), 1) + np.eye(40, dtype=np.int64)
    assert np.array_equal(modp.matmul(U, modp.inverse(U, p), p), np.eye(40))


@pytest.mark.parametrize("degree", [(2, 2, 2, 2), (2, 2, 2, 1), (3, 2, 2, 1), (3, 1, 3, 1)])
def test_shift_rank_randomized_equals_dense(n2, degree):
    """dim (R_1 J)_d by leading monomials + random combinations equals the rank of the whole
    spanning set, and the leading-monomial rows alone are a lower bound."""
    _, I = n2
    fast = I.shift_rank(degree)
    assert fast == I.shift_rank(degree, dense=True)
    assert fast <= I.dim(degree)


def test_shift_rank_n3_and_modulo():
    A, _ = cameras(3, 2, P)
    J = interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3,) * 6, P, seed=2)
    for d in [(1, 1, 1, 0, 0, 0), (1, 1, 1, 1, 1, 1), (2, 1, 1, 1, 1, 1), (2, 2, 0, 1, 1, 1)]:
        assert J.generators(d) == J.generators(d, dense=True)
    # the random part is exercised: fewer distinct leading monomials than dim J_d, and for the
    # trilinear degree (1,1,1,0,0,0) the rest of the rank is not zero (7 leading rows, rank 9)
    leads = {c for _, _, lead in J._spanning_sources((1, 1, 1, 0, 0, 0), None) for c in lead.tolist()}
    assert (len(leads), J.shift_rank((1, 1, 1, 0, 0, 0)), J.dim((1, 1, 1, 0, 0, 0))) == (7, 9, 10)
    sym2 = interp.Interpolation(rigidsamples.unlabeled_sampler(A[:2], P, rigid=False), (6, 6), P, seed=2)
    rigid = interp.Interpolation(rigidsamples.unlabeled_sampler(A[:2], P), (6, 6), P, seed=2)
    for d in [(2, 2), (3, 2), (2, 3)]:
        assert rigid.generators(d, sym2) == rigid.generators(d, sym2, dense=True)
    assert [rigid.generators(d, sym2) for d in [(2, 2), (3, 2), (2, 3)]] == [1, 4, 4]


def test_points_are_adaptive_and_kernels_forgotten(n2):
    """A piece uses margin points beyond its rank (far fewer than its monomials when the rank is
    small), the kernels of lower degrees can be dropped without changing any count, and the
    counts are reproducible from the seed."""
    A, I = n2
    d = (2, 2, 2, 2)
    K = I.kernel(d)
    hf = I.monomial_count(d) - K.shape[0]
    assert I.points_used(d) >= hf + I.margin and I.points_used(d) < I.monomial_count(d) + I.margin
    fresh = interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3, 3, 3, 3), P, seed=3)
    before = fresh.generators(d)
    fresh.forget_below(8)
    assert not any(sum(e) < 8 for e in fresh._kernels)
    assert fresh.generators(d) == before == 9


@pytest.fixture(scope="module")
def slot():
    """One job process for the module's jobs (as a local pool's slot keeps one across batches)."""
    from driver.runners import Slot
    s = Slot()
    yield s
    s.close()


def test_class_jobs_sum_to_table2_rows(slot):
    """The class jobs (kind rm_class, through run_batch as the executors run them) give Table 2's
    row n = 2 (11) in total degree <= 8 and the row n = 3 up to total degree 7 (6, 2, 1, 24; the
    reproduction does degree 8), the one-process job (model table2) gives the same n = 2 row, and
    the class results are reproducible."""
    from driver.interpjobs import class_specs, table2_row
    from driver.jobs import run_batch
    specs = class_specs(2, 1, P, range(2, 9)) + [s for s in class_specs(3, 1, P, range(2, 8)) if s["n"] == 3]
    outs = [o for s in specs for o in run_batch([s], runner=slot)]
    assert all(o["status"] == "done" for o in outs)
    res = [o["result"] for o in outs]
    for r in res:
        validate_result("rm_class", r)
    two, three = table2_row(2, res, range(2, 9)), table2_row(3, res, range(2, 8))
    assert (two["by_total_degree"], two["num_gens"]) == ({"2": 2, "8": 9}, 11)
    assert three["by_total_degree"] == {"2": 6, "3": 2, "6": 1, "7": 24} and three["num_gens"] == 33
    assert three["max_cameras_involved"] == 3 and three["involving_all"] == 2 + 1 + 24
    assert run_interp_job({"model": "table2", "n": 2, "seed": 1, "field": P, "max_total": 8})["num_gens"] == 11
    again = run_batch([specs[-1]], runner=slot)[0]["result"]
    assert {k: v for k, v in again.items() if k != "interp_seconds"} == \
        {k: v for k, v in res[-1].items() if k != "interp_seconds"}


def test_class_job_bad_input(slot):
    from driver.jobs import run_batch
    bad = run_batch([{"kind": "rm_class", "n": 2, "seed": 1, "field": P, "degree": [1, 1, 0]}], runner=slot)[0]
    assert bad["status"] == "failed" and "multidegree of 4 nonnegative integers" in bad["error"]
    neg = run_batch([{"kind": "rm_class", "n": 2, "seed": 1, "field": P, "degree": [1, -1, 0, 0]}], runner=slot)[0]
    assert neg["status"] == "failed" and "nonnegative" in neg["error"]
    small = run_batch([{"kind": "rm_class", "n": 2, "seed": 1, "field": 101, "degree": [1, 1, 0, 0]}], runner=slot)[0]
    assert small["status"] == "failed" and "too small for the sampling" in small["error"]


def test_support_classes_match_the_brute_force_orbits():
    """The classes by multisets of pairs equal the orbits of S_n x Z/2 on all multidegrees."""
    import itertools

    def brute(n, total):
        reps: dict = {}
        for d in interp.multidegrees(2 * n, total):
            a, b = d[:n], d[n:]
            if any(a[i] + b[i] == 0 for i in range(n)):
                continue
            rep = max(tuple(x[i] for i in perm) + tuple(y[i] for i in perm)
                      for perm in itertools.permutations(range(n)) for x, y in ((a, b), (b, a)))
            reps[rep] = reps.get(rep, 0) + 1
        return sorted(reps.items(), reverse=True)
    for n in (2, 3, 4):
        for t in range(1, 9):
            assert rigidsamples.support_orbits(n, t) == brute(n, t)
    assert all(rigidsamples.orbit_size(r) == o for r, o in rigidsamples.support_orbits(5, 8))
    assert [len(rigidsamples.support_orbits(7, t)) for t in (7, 8)] == [4, 11]


def test_leads_equal_the_eliminated_leading_monomials(n2):
    """The leading monomials found degree by degree (the full-rank check where it settles a
    piece) are those of the piece's own elimination, and a piece with a minimal generator (the
    bilinear form, the octics) is never settled by the check."""
    A, _ = n2
    J = interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3, 3, 3, 3), P, seed=3)
    ref = interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3, 3, 3, 3), P, seed=3)
    for d in [(1, 1, 0, 0), (1, 1, 1, 1), (2, 1, 2, 1), (2, 2, 2, 1), (2, 2, 2, 2), (3, 1, 2, 2)]:
        ref.kernel(d)
        assert np.array_equal(J.leads(d), np.sort(ref._lead_cols[d])), d
        assert J.dim(d) == ref.dim(d)
    assert not J.certified((1, 1, 0, 0)) and not J.certified((2, 2, 2, 2))
    assert J.certified((2, 1, 2, 1)) and J.certified((1, 0, 0, 0))
    assert J.pieces()["certified"] > 0 and J.pieces()["eliminated"] >= 2


def test_incremental_counts_equal_the_local_ones():
    """generators(d, incremental=True) equals the count without the check for every class of
    n = 2 up to total degree 8 (Table 2's row: 11) and n = 3 up to total degree 6."""
    for k, top in ((2, 8), (3, 6)):
        A, _ = cameras(k, 1, P)
        inc = interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3,) * (2 * k), P, seed=1)
        loc = interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3,) * (2 * k), P, seed=1)
        for t in range(2, top + 1):
            for d, _ in rigidsamples.support_orbits(k, t):
                assert inc.generators(d, incremental=True) == loc.generators(d), (k, d)


def test_classes_job_and_its_bad_input(slot):
    """Kind rm_classes: every class of one total degree in one process, the same counts as the
    rm_class jobs, reproducible; the assembled degree-9-style row; clear errors."""
    from driver.interpjobs import class_specs, grouped_class_specs, table2_row
    from driver.jobs import run_batch
    from driver.papers.rm import assemble_classes
    spec = grouped_class_specs(3, 1, P, [6])[0]
    assert spec == {"kind": "rm_classes", "n": 3, "seed": 1, "field": P, "total": 6}
    out = run_batch([spec], runner=slot)[0]
    assert out["status"] == "done", out
    res = out["result"]
    validate_result("rm_classes", res)
    singles = [run_batch([s], runner=slot)[0]["result"] for s in class_specs(3, 1, P, [6]) if s["n"] == 3]
    assert [(r["degree"], r["count"]) for r in res["classes"]] == [(r["degree"], r["count"]) for r in singles]
    assert sum(r["count"] * r["orbit"] for r in res["classes"]) == 1     # Table 2, n = 3, degree 6
    assert res["certified"] == sum(1 for r in res["classes"] if r["certified"]) > 0
    again = run_batch([spec], runner=slot)[0]["result"]
    assert again["classes"] == res["classes"]
    two = [(s, run_batch([s], runner=slot)[0]["result"]) for s in grouped_class_specs(2, 1, P, [6])]
    rows = assemble_classes({1: [(spec, res)] + two})
    jsonschema.validate(rows["n3"]["1"], TABLE2_ROW)
    assert rows["n3"]["1"]["by_total_degree"] == {"6": 1}
    assert rows["n3"]["1"]["certified"] == res["certified"] + sum(r["certified"] for _, r in two)
    assert table2_row(3, res["classes"], [6])["involving_all"] == 1
    few = run_batch([{"kind": "rm_classes", "n": 3, "seed": 1, "field": P, "total": 2}], runner=slot)[0]
    assert few["status"] == "failed" and "total degree >= n" in few["error"]
    small = run_batch([{"kind": "rm_classes", "n": 2, "seed": 1, "field": 101, "total": 4}], runner=slot)[0]
    assert small["status"] == "failed" and "too small for the sampling" in small["error"]


def test_leads_over_the_memory_cap_is_skipped():
    """A piece whose check matrix exceeds the cap is reported as skipped, not a crash."""
    from driver.interpjobs import class_count
    A, _ = cameras(2, 1, P)
    J = interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3, 3, 3, 3), P, seed=1, max_entries=20_000)
    row = class_count(J, (2, 2, 2, 2), incremental=True)
    assert "count" not in row and row["skipped"]["columns"] > 0


def test_counts_are_constant_on_orbits():
    """Spot check of the reduction to one class representative: for one generic camera set,
    every member of the orbit (cameras permuted, u and v swapped) of the n = 3 classes with
    generators in total degrees 3, 6 and 7 (Table 2: 2 x 1, 1, 6 x 3 + 6 x 1 = 24), and of a
    class without, has the same count."""
    A, _ = cameras(3, 1, P)
    J = interp.Interpolation(rigidsamples.rigid_sampler(A, P), (3,) * 6, P, seed=1)
    expected = {(1, 1, 1, 0, 0, 0): 1, (1, 1, 1, 1, 1, 1): 1, (2, 2, 0, 1, 1, 1): 3, (2, 1, 1, 1, 1, 1): 1,
                (2, 1, 1, 1, 1, 0): 0}
    for rep, count in expected.items():
        members = rigidsamples.orbit_members(rep)
        assert len(members) == rigidsamples.orbit_size(rep) and rigidsamples.orbit_representative(rep) == rep
        assert {d: J.generators(d, incremental=True) for d in members} == {d: count for d in members}, rep
