"""The scene model of Section 5.2's experiments (driver/scenes.py) and the fel jobs that record it."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from driver import REPO_ROOT
from driver.errors import DriverError
from driver.scenes import (DEFAULT_SCENE, SCENE_MODELS, SceneModel, SceneModelError, look_at, noisy_scenes,
                           paper_scenes, scene_model, sideways_pair)


@pytest.mark.parametrize("spec, message", [
    ({"spread": -1}, "spread must be a finite number >= 0"),
    ({"spread": "wide"}, "spread must be a finite number >= 0"),
    ({"spread": float("nan")}, "spread must be a finite number >= 0"),
    ({"distance": 30}, "distance must be a pair"),
    ({"distance": [40, 20]}, "distance must satisfy 0 <= low <= high"),
    ({"distance": [0, 0]}, "the distance must be positive"),
    ({"baseline": [-1, 2]}, "baseline must satisfy"),
    ({"distance_from": "camera"}, "distance_from must be 'look-at' or 'centre'"),
    ({"distance_from": "centre", "distance": [10, 40]}, "must exceed the cube's half-diagonal"),
    ({"perturbation": "both"}, "perturbation must be 'right' or 'left'"),
    ({"pixels_per_unit": 0}, "pixels_per_unit must be positive"),
    ({"points": 6}, "points must be an integer >= 7"),
    ({"points": 10.0}, "points must be an integer >= 7"),
    ({"spred": 3}, "unknown scene model parameter(s) spred"),
    ({"base": "nowhere"}, "unknown scene model 'nowhere'"),
    ("sideways", "unknown scene model 'sideways'"),
    (7, "scene model must be a name or a dict"),
])
def test_bad_scene_models_are_refused_with_the_reason(spec, message):
    with pytest.raises(SceneModelError, match=message.replace("(", r"\(").replace(")", r"\)")):
        scene_model(spec)


def test_named_models_and_overrides():
    assert scene_model(None) == (DEFAULT_SCENE, SCENE_MODELS["random-point"])
    assert SCENE_MODELS["centre"].spread == 0 and SCENE_MODELS["random-point"].spread == 10
    assert SCENE_MODELS["random-point-from-centre"].distance_from == "centre"
    name, m = scene_model({"base": "centre", "baseline": [1, 3]})
    assert name == "custom" and m.spread == 0 and m.baseline == (1.0, 3.0)
    assert m.as_dict()["baseline"] == [1.0, 3.0] and json.loads(json.dumps(m.as_dict())) == m.as_dict()


def _axis_hits_cube(R: np.ndarray, c: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Whether some point c + t z (t in [lo, hi]) of each camera's axis lies in [-10, 10]^3."""
    t = np.linspace(lo, hi, 2001)
    pts = c[:, None, :] + t[None, :, None] * R[:, None, 2, :]
    return np.min(np.max(np.abs(pts), axis=2), axis=1) <= 10 + 1e-9


def test_cameras_look_where_the_model_says():
    rng = np.random.default_rng(3)
    R, c = look_at(rng, 500, SCENE_MODELS["centre"])
    assert np.allclose(np.einsum("nij,nkj->nik", R, R), np.eye(3))      # rotations
    assert np.allclose(np.linalg.det(R), 1)
    d = np.linalg.norm(c, axis=1)
    assert np.all((d >= 20) & (d <= 40)) and np.allclose(R[:, 2], -c / d[:, None])   # at the centre
    R, c = look_at(rng, 500, SCENE_MODELS["random-point"])
    assert _axis_hits_cube(R, c, 20, 40).all()          # through a point of the cube 20-40 units away
    off = np.linalg.norm(np.cross(R[:, 2], -c), axis=1)  # distance of the axis from the centre
    assert off.max() > 5
    R, c = look_at(rng, 500, SCENE_MODELS["random-point-from-centre"])
    d = np.linalg.norm(c, axis=1)
    assert np.all((d >= 20) & (d <= 40)) and _axis_hits_cube(R, c, 0, 60).all()


@pytest.mark.parametrize("how", ["right", "left"])
def test_sideways_pair_is_perturbed_as_the_model_says(how):
    model = SceneModel(perturbation=how, baseline=(3.0, 4.0))
    R1, c1, R2, c2 = sideways_pair(np.random.default_rng(5), 300, model)
    cos = np.clip(np.sum(R1[:, 2] * R2[:, 2], axis=1), -1, 1)
    angle = np.degrees(np.arccos(cos))
    assert np.all(angle <= 0.02 + 1e-9) and np.all(angle > 0)            # nearly parallel axes
    base = np.linalg.norm(c2 - c1, axis=1)
    if how == "left":    # rotated about their own centres: the baseline is the lateral one exactly
        assert np.all((base >= 3 - 1e-12) & (base <= 4 + 1e-12))
    else:                # rotated about the world origin: the centres move by about |c| 0.01°
        assert np.all((base >= 3 - 0.05) & (base <= 4 + 0.05))


def test_centre_reading_is_the_former_generator():
    """The "centre" reading draws the same random stream as the generator before the scene model
    (cameras aimed at the centre): a stored seed keeps its scenes, to rounding.  Pinned values of
    seed 1, computed by that generator (commit 85a632a)."""
    xf, xd, t = paper_scenes(2, 1, model=SCENE_MODELS["centre"])
    assert xf.shape == xd.shape == (2, 7, 2)
    assert np.allclose(xf[0, 0], [-0.35164332767964374, 0.2986850317890223], rtol=1e-12, atol=0)
    assert np.allclose(xd[1, 6], [-0.2592364387511668, -0.15833342491475977], rtol=1e-12, atol=0)
    assert np.allclose(t["lam"], [-0.07369889646267858, -0.40409816513819385], rtol=1e-15, atol=0)
    again = paper_scenes(2, 1, model=SCENE_MODELS["centre"])
    assert np.array_equal(xf, again[0]) and np.array_equal(t["F"], again[2]["F"])
    other = paper_scenes(2, 1)
    assert not np.allclose(xf, other[0])                      # the default reading differs
    assert np.allclose(np.einsum("nki,nij,nkj->nk", np.dstack([xf, np.ones((2, 7))]), t["F"],
                                 np.dstack([xd, 1 + t["lam"][:, None] * np.sum(xd**2, axis=2)])), 0, atol=1e-9)


def test_feasibility_is_checked_on_every_scene_point():
    """With the paper's 100 points a pose must keep all of them in front of both cameras; the
    sample is 7 of them, so the scenes differ from those checked on 7 points only."""
    a = paper_scenes(50, 6, model=SceneModel(points=100))
    b = paper_scenes(50, 6, model=SceneModel(points=7))
    assert a[0].shape == b[0].shape == (50, 7, 2) and not np.allclose(a[0], b[0])
    # cameras inside the cube almost never see all 100 points: a clear error, not an endless redraw
    with pytest.raises(SceneModelError, match="too close to the scene"):
        paper_scenes(5, 2, model=SceneModel(spread=0.0, distance=(1.0, 2.0)))


def test_noise_follows_the_pixel_scale():
    model = SceneModel(pixels_per_unit=250.0)
    xf0, xd0, _ = paper_scenes(400, 2, model=model)
    xf, xd, _ = noisy_scenes(400, 2, sigma_px=2.0, model=model)
    assert np.std(xf - xf0) == pytest.approx(2 / 250, rel=0.05)
    assert np.std(xd - xd0) == pytest.approx(2 / 250, rel=0.05)


def test_fel_job_records_its_scene_model_and_reproduces():
    from driver.feljobs import run_fel_job
    spec = {"kind": "fel", "scenario": "sideways", "seed": 3, "count": 40,
            "scene": {"base": "centre", "perturbation": "left"}}
    a, b = run_fel_job(spec), run_fel_job(dict(spec))
    assert a == b                                              # seeded: the same histograms
    assert a["scene_name"] == "custom"
    assert a["scene_model"] == SceneModel(spread=0.0, points=7, perturbation="left").as_dict()
    assert sum(a["real_roots"].values()) == 40 and all(int(k) % 2 for k in a["real_roots"])
    default = run_fel_job({"kind": "fel", "scenario": "noise-free", "seed": 3, "count": 40})
    assert default["scene_name"] == DEFAULT_SCENE and default["scene_model"]["spread"] == 10


def test_aggregate_refuses_mixed_scene_models():
    from driver.feljobs import aggregate
    r = {"count": 1, "real_roots": {"9": 1}, "positive_f": {"4": 1}, "log10_err_lam": {}, "log10_err_f": {},
         "failed": 0, "no_close_root": 0}
    assert aggregate([dict(r, scene_model={"spread": 0.0})])["scene_model"] == {"spread": 0.0}
    with pytest.raises(DriverError, match="different scene models"):
        aggregate([dict(r, scene_model={"spread": 0.0}), dict(r, scene_model={"spread": 10.0})])


@pytest.mark.parametrize("spec, message", [
    ({"scene": {"spread": -2}}, "fel job: scene model: spread must be"),
    ({"scene": "nowhere"}, "fel job: unknown scene model 'nowhere'"),
    ({"scnee": "centre"}, "fel job: unknown field(s) scnee"),
    ({"backend": "gpu"}, "fel job: unknown backend 'gpu'"),
])
def test_job_command_refuses_a_bad_fel_spec(spec, message):
    full = {"kind": "fel", "scenario": "noise-free", "seed": 1, "count": 5, **spec}
    p = subprocess.run([sys.executable, "-m", "driver", "job", json.dumps(full)], cwd=REPO_ROOT,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 1 and message in p.stderr and "Traceback" not in p.stderr, p.stderr


def test_the_error_histograms_bin_by_decade_fractions_and_keep_exact_and_missing_apart():
    from driver.histograms import EXACT, NO_SOLUTION, counts, log10_bins
    e = np.array([0.0, 1e-12, 2e-12, 9.9e-12, 0.3, np.inf, np.nan])
    assert log10_bins(e, 2) == {f"{EXACT}": 1, "-12": 2, "-11.5": 1, "-1": 1, f"{NO_SOLUTION}": 2}
    assert log10_bins(e, 10) == {f"{EXACT}": 1, "-12": 1, "-11.7": 1, "-11.1": 1, "-0.6": 1, f"{NO_SOLUTION}": 2}
    assert counts(np.array([3, 1, 3])) == {"1": 1, "3": 2}


def test_the_fundamental_matrix_of_two_poses_satisfies_the_epipolar_constraint():
    from driver.scenes import fundamental, look_at, project
    rng = np.random.default_rng(4)
    R1, c1 = look_at(rng, 5)
    R2, c2 = look_at(rng, 5)
    f1, f2 = rng.uniform(0.5, 2.5, 5), rng.uniform(0.5, 2.5, 5)
    X = rng.uniform(-10, 10, (5, 6, 3))
    x = []
    for R, c, f in ((R1, c1, f1), (R2, c2, f2)):
        Xc, _ = project(R, c, X)
        x.append(np.concatenate([f[:, None, None] * Xc[..., :2] / Xc[..., 2:], np.ones((5, 6, 1))], -1))
    F = fundamental(R1, c1, f1, R2, c2, f2)
    assert np.allclose(np.linalg.norm(F, axis=(1, 2)), 1)
    assert np.abs(np.einsum("bki,bij,bkj->bk", x[0], F, x[1])).max() < 1e-12
    assert np.allclose(np.linalg.det(F), 0, atol=1e-12)
