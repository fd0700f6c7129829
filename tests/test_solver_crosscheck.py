"""The f+E+λ solver against an independent exact solve in Macaulay2 (issue: cross-check).

For a scene of Section 5.2 with its image coordinates rounded to 4 decimals (rational data), M2
intersects G''_[v] (the ten generators of DistortionVarieties) with the seven linear conditions
C m = 0 over QQ, in the chart x33 = 1, eliminates everything but y33 = λ x33 = λ, and finds the
roots of that univariate polynomial (degree 23) to 100 bits.  The numpy solver, on the same
rounded data, must return 23 complex solutions whose λ match those roots one to one.  Since the
eliminant has degree 23, λ separates the solutions and every coordinate of m is a polynomial in
λ over QQ (shape lemma): the real roots are exactly the real solutions, so their numbers agree.
"""

from __future__ import annotations

import json
import re
from fractions import Fraction

import numpy as np
import pytest

from driver.minimal import solve_f_e_lambda
from driver.scenes import paper_scenes
from tests.m2helpers import m2_run

ELIMINATE = '''debug DistortionVarieties;
S = fELambdaRing QQ; G = fELambdaGenerators();
C = matrix apply({pts}, correspondenceRow);
I = ideal G + ideal(sub(C, S) * transpose vars S);
T = QQ[drop(gens S, {{10, 10}})];
J = sub(I, apply(gens S, v -> v => if v == S_10 then 1_T else sub(v, T)));
p = (eliminate(drop(gens T, {{10, 10}}), J))_0;
U = QQ[z]; pz = (map(U, T, apply(gens T, v -> if v == T_10 then U_0 else 0_U))) p;
print("DEGREE " | toString first degree pz);
print("ROOTS " | toString apply(roots(pz, Precision => 100), r -> {{toExternalString realPart r, toExternalString imaginaryPart r}}))'''


def exact_lambdas(xf: np.ndarray, xd: np.ndarray) -> tuple[int, np.ndarray]:
    pts = [[Fraction(str(v)) for v in (xd[k, 0], xd[k, 1], xf[k, 0], xf[k, 1])] for k in range(7)]
    m2pts = "{" + ",".join("{" + ",".join(f"{q.numerator}/{q.denominator}" for q in p) + "}" for p in pts) + "}"
    rc, out = m2_run("DistortionVarieties", "kk = QQ", ELIMINATE.format(pts=m2pts), timeout=600)
    assert rc == 0, out
    lines = {ln.split(" ", 1)[0]: ln.split(" ", 1)[1] for ln in out.splitlines() if ln.startswith(("DEGREE", "ROOTS"))}
    text = re.sub(r"p\d+", "", lines["ROOTS"]).replace("{", "[").replace("}", "]")
    roots = np.array([complex(float(a), float(b)) for a, b in json.loads(re.sub(r"(-?\.?\d[\d.]*(?:e-?\d+)?)", r'"\1"', text))])
    return int(lines["DEGREE"]), roots


@pytest.mark.parametrize("seed", [3, 11])
def test_all_23_solutions_match_an_exact_solve(seed):
    xf, xd, _ = paper_scenes(1, seed)
    xf, xd = np.round(xf[0], 4), np.round(xd[0], 4)
    degree, exact = exact_lambdas(xf, xd)
    assert degree == 23 and len(exact) == 23
    ours = np.array([s["lam"] for s in solve_f_e_lambda(xf, xd, return_complex=True)], dtype=complex)
    assert len(ours) == 23
    # one to one: each exact root has its own nearest solver root; typically 1e-14 apart, the
    # worst-conditioned root of seed 3 about 1e-8 (measured), so the bounds are 1e-10 for the
    # median and 1e-6 (the accuracy the experiments count as "found") for every root
    nearest = [int(np.argmin(np.abs(ours - r))) for r in exact]
    assert sorted(nearest) == list(range(23))
    err = np.abs(ours[nearest] - exact) / np.maximum(np.abs(exact), 1.0)
    assert np.median(err) < 1e-10 and err.max() < 1e-6, err
    real_exact = int(np.sum(np.abs(exact.imag) < 1e-20 * np.maximum(np.abs(exact), 1.0)))
    assert len(solve_f_e_lambda(xf, xd)) == real_exact
