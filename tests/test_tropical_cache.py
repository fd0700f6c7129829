"""The cached fans of Table 4 (tables/reproduced/dv-tropical-fans.json, written by
`make reproduce-tables`): checked without gfan's traversal.  Each fan must be consistent with its
own summary and with the Table 4 cells of dv-computed.json, sampled maximal cones must lie in the
tropical variety with the cached multiplicity (recomputed from in_w(I) by gfan), and F's fan
must be what the traversal gives today."""

from __future__ import annotations

import json
from collections import Counter

import numpy as np
import pytest

from driver import REPO_ROOT
from driver.papers.dv import DV_TROPICAL_MODELS, TROPICAL_FANS
from driver.jobs import run_batch
from m2helpers import m2_run

REPRODUCED = REPO_ROOT / "tables" / "reproduced"


@pytest.fixture(scope="module")
def cache() -> dict:
    path = REPRODUCED / TROPICAL_FANS
    assert path.exists(), f"{path} is missing; `make reproduce-tables` writes it"
    return json.loads(path.read_text())


def test_cache_holds_every_model_with_provenance(cache):
    assert set(cache["fans"]) == set(DV_TROPICAL_MODELS)
    for key in ("command", "date", "m2_version", "gfan_version", "git_commit"):
        assert cache["provenance"][key], key
    for model, fan in cache["fans"].items():
        assert fan["gfan_version"].startswith("gfan") and fan["m2_version"], model
        assert fan["recompute"].startswith("python3 -m driver job ") and f'"model":"{model}"' in fan["recompute"]


def test_cached_fans_match_their_summary_and_table4(cache):
    """Number of maximal cones, multiplicity distribution, lineality and the dimension of every
    maximal cone, from the cones themselves; the summary is the one reported in Table 4."""
    table4 = json.loads((REPRODUCED / "dv-computed.json").read_text())["computed"].get("table4", {})
    for model, fan in cache["fans"].items():
        assert len(fan["maximal_cones"]) == fan["f_vector"][-1] == len(fan["cone_multiplicities"]), model
        assert dict(Counter(str(m) for m in fan["cone_multiplicities"])) == fan["multiplicities"], model
        rays, lin = np.array(fan["rays"]), np.array(fan["lineality_space"]).reshape(-1, len(fan["rays"][0]))
        # gfan's dimensions count the all-ones lineality, Table 4's (R^n / R1) do not
        assert len(lin) == fan["lineality"] + 1 == np.linalg.matrix_rank(lin), model
        assert len(rays) == fan["f_vector"][0], model
        for cone in fan["maximal_cones"]:
            assert np.linalg.matrix_rank(np.vstack([rays[cone], lin])) == fan["dim"] + 1, (model, cone)
        # the same report writes both files, from the same jobs
        for col in ("dim", "lineality", "f_vector", "multiplicities"):
            assert table4[model][col] == fan[col], (model, col)


def test_sampled_cones_lie_in_the_tropical_variety_with_their_multiplicity(cache):
    """Three random maximal cones per model (seed 0): for w = the sum of the cone's rays,
    in_w(I) has no monomial, its homogeneity space has dimension dim I (w is in the relative
    interior of a maximal cone), and gfan's multiplicity of in_w(I) is the cached one."""
    rng = np.random.default_rng(0)
    samples = []
    for model, fan in sorted(cache["fans"].items()):
        for j in rng.choice(len(fan["maximal_cones"]), size=3, replace=False):
            w = np.sum([fan["rays"][i] for i in fan["maximal_cones"][j]], axis=0)
            samples.append((model, [int(x) for x in w], fan["cone_multiplicities"][j]))
    # in_w(I) from the initial forms of a Groebner basis for the weight order refining w
    # (max convention, as gfan's fans), computed by M2 itself; the multiplicity by gfan
    preamble = ("debug DistortionVarieties; "
                "initialIdealOf = (I, w) -> (R := ring I; v := w - toList(#w : min w); "
                "S := newRing(R, MonomialOrder => {Weights => v, GRevLex => numgens R}); "
                "ideal apply(flatten entries gens gb sub(I, S), g -> (ts := terms g; "
                "d := max apply(ts, t -> sum(first exponents t, v, times)); "
                "sum select(ts, t -> sum(first exponents t, v, times) == d))))")
    code = ";\n".join(
        f'I = twoViewModel "{m}"; w = {{{", ".join(map(str, w))}}}; K = initialIdealOf(I, w); '
        f'stderr << "SAMPLE {m} " << (saturate(K, product gens ring K) != 1) << " " '
        f'<< homogeneityDimension(I, w - toList(#w : min w)) - dim I << " " '
        f'<< value first lines runGfan("t", "_tropicalmultiplicity", '
        f'runGfan("t", "_initialforms --ideal --pair", gfanIdealString I | gfanVectorString w | newline)) << endl'
        for m, w, _ in samples)
    rc, out = m2_run("DistortionVarieties", preamble, code, timeout=600)
    assert rc == 0, out
    got = [line.split()[1:] for line in out.splitlines() if line.startswith("SAMPLE")]
    assert got == [[m, "true", "0", str(mult)] for m, _, mult in samples], out


def test_fan_of_F_is_the_cached_one(cache):
    """The traversal is deterministic given its starting cone: F's fan recomputed now is the
    cached one, ray for ray and cone for cone."""
    done = run_batch([{"kind": "dv_tropical", "model": "F", "symmetry": True, "seed": 0}])[0]
    assert done["status"] == "done", done
    for key in ("rays", "lineality_space", "maximal_cones", "cone_multiplicities", "f_vector"):
        assert done["result"][key] == cache["fans"]["F"][key], key
