"""Synthetic two-view scenes for the f+E+λ solver, after Section 5.2 of Distortion Varieties.

What the paper states, and is fixed here:

* 3D points uniform in the cube [-10, 10]^3, a new scene (points and cameras) for every instance;
  a scene with a point behind a camera is redrawn ("feasible poses").
* The left camera has focal length f uniform in [0.5, 2.5], the right one focal length 1; image
  coordinates are in units of the focal length of the camera with f = 1 (no principal point
  offset, square pixels).
* The right image is distorted by the division model x_u = x_d / (1 + λ |x_d|^2), λ uniform in
  [-0.7, 0].
* Noise scenario: Gaussian noise of σ = 2 pixels on both coordinates of both images (on the
  distorted coordinates in the right image).
* Close-to-sideways motion: both cameras first point in the same direction and are translated
  laterally; then each projection matrix is perturbed by a rotation of 0.01 degrees.

What the paper leaves open is a :class:`SceneModel` (every fel job records the one it used):

* ``points`` -- the number of scene points (the paper: 100) that must all lie in front of both
  cameras for a pose to count as feasible; the 7 correspondences are 7 of them.  With 7, only
  the sample itself is checked, and poses that would put some of the 100 points behind a camera
  are kept.
* ``spread`` -- where each camera looks: its optical axis passes through a point uniform in
  [-spread, spread]^3, drawn per camera (0: exactly the centre of the scene).  The paper: "the
  orientations and positions of the cameras were selected at random so as to look at the scene
  from a random distance, varying from 20 to 40 from the center of the scene".
* ``distance`` and ``distance_from`` -- the camera centre is at a distance uniform in
  ``distance`` from the look-at point ("look-at") or from the centre of the scene ("centre"),
  in a direction uniform on the sphere; the roll about the axis is uniform.
* ``pixels_per_unit`` -- the pixel scale of the noise (a focal length of 1000 px for the camera
  with f = 1).
* Sideways pair: ``baseline`` (the range of the lateral translation's length, in a uniform
  direction perpendicular to the common axis; the paper gives none), ``perturbation_deg`` and
  ``perturbation``: "right" multiplies P = [R | -R c] on the right by diag(Q, 1), as the paper
  words it (rotation R Q, centre Q^T c: the axis tilts and the centre moves), "left" rotates the
  camera about its own centre (P -> Q P: the axis tilts, the centre stays), Q a rotation by
  ``perturbation_deg`` about a uniform axis, one per camera.  The first camera is placed as in
  the general scenario (``spread``, ``distance``).

Our reading (the default, :data:`DEFAULT_SCENE`, named "random-point"): the paper's 100 points,
all in front of both cameras; each camera looks at its own random point of the scene cube (spread
10) from 20-40 units away from that point; 1000 px per unit; for the sideways pair a lateral
baseline of length uniform in [2, 10], perturbed on the right.  This is our reading of the
paper's words, not a choice the paper states, selected by measurement: at 20 000 noise-free
scenes the total variation distance (TVD) of our histogram of positive focal lengths to Table 6
was 0.011 with the cameras aimed at random points against 0.116 with the cameras aimed exactly at
the centre (sampling noise alone: 0.008 on average), and with noise (Table 8) 0.014 against
0.112; checking all 100 points instead of the 7 of the sample lowered the TVD to Tables 5 and 6
further (0.0046 and 0.0077 at 100 000 scenes, against 0.0074 and 0.0091 at 500 000 with 7).  The report
(tables/reproduced/dv-solver.md, "Scene readings side by side") shows every named reading against
Tables 5-10 at the profile's number of scenes with the sampling floor, and the noise scenario at
several pixel scales.  The other named readings (:data:`SCENE_MODELS`): "random-point-from-centre"
(the 20-40 units measured from the centre of the scene, the paper's words taken literally),
"random-point-7" (only the sample checked) and "centre" (spread 0, 7 points: the generator before
this model, kept as it was).  The sideways scenario's parameters are examined by a sweep
(tables/reproduced/dv-sideways-sweep.md).  The roll of the second sideways camera equals the
first's: another roll about the common axis rotates the right image about its principal point, a
symmetry of the problem (measured: no change).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Any

import numpy as np


class SceneModelError(ValueError):
    """A scene model parameter is unknown or out of range."""


@dataclass(frozen=True)
class SceneModel:
    """The open choices of Section 5.2's scene generator (see the module docstring)."""
    spread: float = 10.0
    distance: tuple[float, float] = (20.0, 40.0)
    distance_from: str = "look-at"
    pixels_per_unit: float = 1000.0
    baseline: tuple[float, float] = (2.0, 10.0)
    perturbation_deg: float = 0.01
    perturbation: str = "right"
    points: int = 100

    def __post_init__(self) -> None:
        def interval(name: str, v: Any) -> tuple[float, float]:
            try:
                lo, hi = (float(x) for x in v)
            except (TypeError, ValueError):
                raise SceneModelError(f"scene model: {name} must be a pair [low, high], got {v!r}") from None
            if not (np.isfinite(lo) and np.isfinite(hi) and 0 <= lo <= hi):
                raise SceneModelError(f"scene model: {name} must satisfy 0 <= low <= high (finite), got {v!r}")
            return lo, hi
        for name in ("distance", "baseline"):
            object.__setattr__(self, name, interval(name, getattr(self, name)))
        for name in ("spread", "pixels_per_unit", "perturbation_deg"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0:
                raise SceneModelError(f"scene model: {name} must be a finite number >= 0, got {v!r}")
            object.__setattr__(self, name, float(v))
        if isinstance(self.points, bool) or not isinstance(self.points, int) or self.points < 7:
            raise SceneModelError(f"scene model: points must be an integer >= 7 (the sample is 7 of them), "
                                  f"got {self.points!r}")
        if self.pixels_per_unit == 0:
            raise SceneModelError("scene model: pixels_per_unit must be positive")
        if self.distance_from not in ("look-at", "centre"):
            raise SceneModelError(f"scene model: distance_from must be 'look-at' or 'centre', "
                                  f"got {self.distance_from!r}")
        if self.perturbation not in ("right", "left"):
            raise SceneModelError(f"scene model: perturbation must be 'right' or 'left', got {self.perturbation!r}")
        # a camera inside the cube would see points behind it in almost every scene
        if self.distance_from == "centre" and self.distance[0] <= np.sqrt(3) * 10:
            raise SceneModelError("scene model: with distance_from 'centre' the distance must exceed the cube's "
                                  f"half-diagonal 17.32, got {list(self.distance)}")
        if self.distance[1] == 0:
            raise SceneModelError("scene model: the distance must be positive")

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}


#: the named readings: our reading of the paper (the default) and the camera aimed at the centre
SCENE_MODELS: dict[str, SceneModel] = {
    "random-point": SceneModel(),
    "random-point-from-centre": SceneModel(distance_from="centre"),
    "random-point-7": SceneModel(points=7),
    "centre": SceneModel(spread=0.0, points=7),
}
DEFAULT_SCENE = "random-point"


def scene_model(spec: Any = None) -> tuple[str, SceneModel]:
    """A scene model from a job's ``"scene"`` field: None (the default), a name of
    :data:`SCENE_MODELS`, or a dict of parameters with an optional ``"base"`` name whose model
    they modify.  Returns (label, model); the label is the name, or "custom" for a dict."""
    if spec is None:
        return DEFAULT_SCENE, SCENE_MODELS[DEFAULT_SCENE]
    if isinstance(spec, str):
        if spec not in SCENE_MODELS:
            raise SceneModelError(f"unknown scene model {spec!r}; expected one of {', '.join(SCENE_MODELS)} "
                                  "or a dict of parameters")
        return spec, SCENE_MODELS[spec]
    if not isinstance(spec, dict):
        raise SceneModelError(f"scene model must be a name or a dict of parameters, got {spec!r}")
    params = dict(spec)
    base = params.pop("base", DEFAULT_SCENE)
    _, model = scene_model(base)
    known = {f.name for f in fields(SceneModel)}
    unknown = sorted(set(params) - known)
    if unknown:
        raise SceneModelError(f"unknown scene model parameter(s) {', '.join(unknown)}; "
                              f"expected base, {', '.join(sorted(known))}")
    return "custom", replace(model, **params)


def rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    """Rotations uniform on SO(3) (normalized Gaussian quaternions)."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    a, b, c, d = q.T
    return np.stack([
        np.stack([a*a+b*b-c*c-d*d, 2*(b*c-a*d), 2*(b*d+a*c)], -1),
        np.stack([2*(b*c+a*d), a*a-b*b+c*c-d*d, 2*(c*d-a*b)], -1),
        np.stack([2*(b*d-a*c), 2*(c*d+a*b), a*a-b*b-c*c+d*d], -1)], 1)


def _unit(rng: np.random.Generator, n: int) -> np.ndarray:
    d = rng.normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def look_at(rng: np.random.Generator, n: int, model: SceneModel | None = None) -> tuple[np.ndarray, np.ndarray]:
    """World-to-camera rotations R (rows: the camera axes) and centres c of ``n`` cameras placed
    by ``model`` (default: :data:`DEFAULT_SCENE`): the optical axis through a look-at point
    uniform in [-spread, spread]^3, the centre at a distance uniform in ``model.distance`` from
    that point or from the origin, in a uniform direction, with a uniform roll."""
    model = model or SCENE_MODELS[DEFAULT_SCENE]
    d = _unit(rng, n)
    dist = rng.uniform(*model.distance, (n, 1))
    target = rng.uniform(-model.spread, model.spread, (n, 3)) if model.spread > 0 else np.zeros((n, 3))
    centre = (target if model.distance_from == "look-at" else 0.0) + d * dist
    z = target - centre                               # optical axis towards the look-at point
    z /= np.linalg.norm(z, axis=1, keepdims=True)
    helper = rng.normal(size=(n, 3))                  # a random roll
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    R = np.stack([x, y, z], axis=1)
    return R, centre


def distort(xu: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Distorted points xd with xu = xd / (1 + λ |xd|^2) (division model), batched over scenes."""
    ru = np.linalg.norm(xu, axis=-1)
    lam = np.asarray(lam)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        rd = np.where(np.abs(lam * ru) > 1e-15, (1 - np.sqrt(1 - 4 * lam * ru**2)) / (2 * lam * ru), ru)
        scale = np.where(ru > 0, rd / ru, 1.0)
    return xu * scale[..., None]


def project(R: np.ndarray, centre: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Camera coordinates of world points X (n, k, 3) and their depths."""
    Xc = np.einsum("nij,nkj->nki", R, X - centre[:, None, :])
    return Xc, Xc[..., 2]


def small_rotations(rng: np.random.Generator, n: int, degrees: float) -> np.ndarray:
    """Rotations by ``degrees`` about uniform axes (Rodrigues)."""
    k = _unit(rng, n)
    a = np.deg2rad(degrees)
    K = np.zeros((n, 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K -= np.swapaxes(K, 1, 2)
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def sideways_pair(rng: np.random.Generator, m: int, model: SceneModel | None = None) -> tuple[np.ndarray, ...]:
    """Two cameras with parallel optical axes and a lateral baseline, each then perturbed by a
    rotation of ``model.perturbation_deg`` degrees: R1, c1, R2, c2."""
    model = model or SCENE_MODELS[DEFAULT_SCENE]
    R1, c1 = look_at(rng, m, model)
    direction = rng.normal(size=(m, 3))
    direction -= np.sum(direction * R1[:, 2], axis=1, keepdims=True) * R1[:, 2]  # perpendicular to the axis
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    c2 = c1 + direction * rng.uniform(*model.baseline, (m, 1))
    R2 = R1.copy()   # the same roll (see the module docstring)
    out = []
    for R, c in ((R1, c1), (R2, c2)):
        Q = small_rotations(rng, m, model.perturbation_deg)
        if model.perturbation == "right":   # P [Q 0; 0 1] = [R Q | -R c]: rotation R Q, centre Q^T c
            out += [R @ Q, np.einsum("nji,nj->ni", Q, c)]
        else:                               # Q P = [Q R | -Q R c]: rotation Q R, centre c
            out += [Q @ R, c]
    return tuple(out)


MOTIONS = ("general", "sideways")


#: the Levi-Civita symbol: [t]_x = -LEVI . t, the cross-product matrix
LEVI = np.zeros((3, 3, 3))
for _i, _j, _k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    LEVI[_i, _j, _k], LEVI[_i, _k, _j] = 1.0, -1.0


def fundamental(R1: np.ndarray, c1: np.ndarray, f1: np.ndarray, R2: np.ndarray, c2: np.ndarray,
                f2: np.ndarray) -> np.ndarray:
    """F = K1^-T [t]_x R K2^-1 (unit norm) of camera pairs (R_i world-to-camera, centres c_i,
    K_i = diag(f_i, f_i, 1)), with x~1^T F x~2 = 0: R = R1 R2^T and t = R1 (c2 - c1) take camera-2
    coordinates to camera 1's; K^-1 is diag(1/f, 1/f, 1) up to scale."""
    t = np.einsum("nij,nj->ni", R1, c2 - c1)
    E = -np.einsum("ijk,nk->nij", LEVI, t) @ np.einsum("nij,nkj->nik", R1, R2)
    F = E * np.stack([1 / f1, 1 / f1, np.ones_like(f1)], -1)[:, :, None] \
        * np.stack([1 / f2, 1 / f2, np.ones_like(f2)], -1)[:, None, :]
    return F / np.linalg.norm(F, axis=(1, 2), keepdims=True)


def paper_scenes(n: int, seed: int, motion: str = "general",
                 model: SceneModel | None = None) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """``n`` noise-free scenes: xf (n, 7, 2) in the camera with focal length f, xd (n, 7, 2)
    distorted in the camera with focal length 1, and the ground truth (f, λ, F normalized).
    ``motion``: "general" or "sideways"; ``model``: the open choices (default "random-point")."""
    if motion not in MOTIONS:
        raise ValueError(f"unknown camera motion {motion!r}; expected 'general' or 'sideways'")
    model = model or SCENE_MODELS[DEFAULT_SCENE]
    rng = np.random.default_rng(seed)
    out_f, out_d, fs, lams, Fs = [], [], [], [], []
    drawn = 0
    while len(fs) < n:
        if drawn > 1000 * n + 100000:    # a model whose poses are almost never feasible
            raise SceneModelError(f"scene model: only {len(fs)} of {drawn} drawn scenes have every point in front "
                                  f"of both cameras; the cameras are too close to the scene ({model.as_dict()})")
        m = n - len(fs)
        drawn += m
        X = rng.uniform(-10, 10, (m, model.points, 3))
        if motion == "general":
            R1, c1 = look_at(rng, m, model)
            R2, c2 = look_at(rng, m, model)
        else:
            R1, c1, R2, c2 = sideways_pair(rng, m, model)
        f = rng.uniform(0.5, 2.5, m)
        lam = rng.uniform(-0.7, 0.0, m)
        X1, z1 = project(R1, c1, X)
        X2, z2 = project(R2, c2, X)
        ok = np.all(z1 > 0, axis=1) & np.all(z2 > 0, axis=1)   # every point of the scene in front
        X1, X2 = X1[:, :7], X2[:, :7]                            # the sample: 7 of them
        with np.errstate(divide="ignore", invalid="ignore"):   # rows behind a camera are dropped
            xf = f[:, None, None] * X1[..., :2] / X1[..., 2:]
            xd = distort(X2[..., :2] / X2[..., 2:], lam)
        # F with (xf, 1)^T F (xu, 1) = 0
        F = fundamental(R1, c1, f, R2, c2, np.ones(m))
        for arr, val in ((out_f, xf), (out_d, xd), (fs, f), (lams, lam), (Fs, F)):
            arr.extend(val[ok])
    return (np.array(out_f[:n]), np.array(out_d[:n]),
            {"f": np.array(fs[:n]), "lam": np.array(lams[:n]), "F": np.array(Fs[:n])})


PIXELS_PER_UNIT = SCENE_MODELS[DEFAULT_SCENE].pixels_per_unit


def noisy_scenes(n: int, seed: int, sigma_px: float = 2.0,
                 model: SceneModel | None = None) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """Section 5.2's scenes with Gaussian image noise of ``sigma_px`` pixels at
    ``model.pixels_per_unit`` (the geometry equals that of the noise-free scenes of ``seed``)."""
    model = model or SCENE_MODELS[DEFAULT_SCENE]
    xf, xd, truth = paper_scenes(n, seed, "general", model)
    rng = np.random.default_rng([seed, 2])  # a stream of its own: the scenes equal the noise-free ones
    s = sigma_px / model.pixels_per_unit
    return xf + rng.normal(scale=s, size=xf.shape), xd + rng.normal(scale=s, size=xd.shape), truth
