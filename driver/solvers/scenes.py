"""Noise-free two-view scenes for any minimal problem of DV Tables 1-2, with the ground truth.

The geometry is Section 5.2's generator (:mod:`driver.scenes`, default scene model "random-point":
points uniform in [-10, 10]^3, all in front of both cameras, each camera 20-40 units from its own
random look-at point).  What the descriptor "left + X + right" adds is ours, the paper states it
for f+E+λ only: a camera with f on its side has a focal length uniform in [0.5, 2.5] (one f,
shared, when both sides carry it), every other camera focal length 1 (for F too: F is then
K^-T E with the other camera's K unknown to the solver, which is all F needs); each distortion
parameter is uniform in [-0.7, 0] (a shared λ once for both cameras), and a distorted camera's
image is distorted by the division model.  x1 is the left image, x2 the right one, and
x̃1^T F x̃2 = 0 for the undistorted lifts.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..scenes import SCENE_MODELS, DEFAULT_SCENE, SceneModel, SceneModelError, distort, fundamental, look_at, project
from .recover import unknown_name
from .template import ProblemTemplate


def problem_scenes(tpl: ProblemTemplate, n: int, seed: int, model: SceneModel | None = None
                   ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """``n`` scenes: x1, x2 (n, k, 2) and the truth {"F": (n, 3, 3) unit norm, each unknown: (n,)}."""
    model = model or SCENE_MODELS[DEFAULT_SCENE]
    k = tpl.points
    if model.points < k:
        raise SceneModelError(f"scene model: points must be at least {k} for {tpl.descriptor}")
    rng = np.random.default_rng([seed, 23])
    left_f, right_f = tpl.model in ("G", "G''"), tpl.model in ("G", "G'")
    x1s, x2s, truth = [], [], {"F": []} | {unknown_name(p): [] for p in tpl.parameters}
    if left_f or right_f:
        truth["f"] = []
    drawn = 0
    while len(x1s) < n:
        m = n - len(x1s)
        drawn += m
        if drawn > 1000 * n + 100000:
            raise SceneModelError("scene model: almost no drawn scene has every point in front of both cameras")
        X = rng.uniform(-10, 10, (m, model.points, 3))
        R1, c1 = look_at(rng, m, model)
        R2, c2 = look_at(rng, m, model)
        f = rng.uniform(0.5, 2.5, m)
        lam = {p: rng.uniform(-0.7, 0.0, m) for p in tpl.parameters}
        P1, z1 = project(R1, c1, X)
        P2, z2 = project(R2, c2, X)
        ok = np.all(z1 > 0, axis=1) & np.all(z2 > 0, axis=1)
        P1, P2 = P1[:, :k], P2[:, :k]
        f1 = f if left_f else np.ones(m)
        f2 = f if right_f else np.ones(m)
        with np.errstate(divide="ignore", invalid="ignore"):
            u1 = f1[:, None, None] * P1[..., :2] / P1[..., 2:]
            u2 = f2[:, None, None] * P2[..., :2] / P2[..., 2:]
            # one parameter per side in Tables 1-2: the side's distortion, if it has one
            for side, pts in ((tpl.left, "u1"), (tpl.right, "u2")):
                for p in side:
                    if pts == "u1":
                        u1 = distort(u1, lam[p])
                    else:
                        u2 = distort(u2, lam[p])
        F = fundamental(R1, c1, f1, R2, c2, f2)
        x1s.extend(u1[ok])
        x2s.extend(u2[ok])
        truth["F"].extend(F[ok])
        for p in tpl.parameters:
            truth[unknown_name(p)].extend(lam[p][ok])
        if "f" in truth:
            truth["f"].extend(f[ok])
    return (np.array(x1s[:n]), np.array(x2s[:n]), {key: np.array(v[:n]) for key, v in truth.items()})


def errors(sols: list[dict[str, Any]], truth: dict[str, Any]) -> dict[str, float] | None:
    """The relative errors of the real solution nearest to the truth (F up to sign), per unknown,
    or None when there is no real solution."""
    best, best_err = None, np.inf
    for s in sols:
        e = min(np.linalg.norm(s["F"] - truth["F"]), np.linalg.norm(s["F"] + truth["F"]))
        if e < best_err:
            best, best_err = s, e
    if best is None:
        return None
    out = {"F": float(best_err)}
    for key, v in truth.items():
        if key != "F":
            out[key] = float(abs(best[key] - v) / max(abs(v), 1e-300))
    return out
