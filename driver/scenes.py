"""Synthetic two-view scenes for the f+E+λ solver (first version; Section 5.2's generator with
its open choices documented is issue 5's next step).

Here: seven points in camera-2 coordinates, x, y uniform in [-1, 1], depth uniform in [2, 4];
camera 1 differs by a random rotation (uniform on SO(3), from a normalized Gaussian
quaternion) and a Gaussian translation; focal length f uniform in [0.5, 2.5] for camera 1;
camera 2 has focal length 1 and division-model distortion λ uniform in [-0.7, -0.05].
"""

from __future__ import annotations

import numpy as np


def rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    a, b, c, d = q.T
    return np.stack([
        np.stack([a*a+b*b-c*c-d*d, 2*(b*c-a*d), 2*(b*d+a*c)], -1),
        np.stack([2*(b*c+a*d), a*a-b*b+c*c-d*d, 2*(c*d-a*b)], -1),
        np.stack([2*(b*d-a*c), 2*(c*d+a*b), a*a-b*b-c*c+d*d], -1)], 1)


def distort(xu: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Distorted points xd with xu = xd / (1 + λ |xd|^2) (division model), batched."""
    ru = np.linalg.norm(xu, axis=-1)
    lam = lam[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        rd = np.where(np.abs(lam * ru) > 1e-15, (1 - np.sqrt(1 - 4 * lam * ru**2)) / (2 * lam * ru), ru)
        scale = np.where(ru > 0, rd / ru, 1.0)
    return xu * scale[..., None]


def synthetic_scenes(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    rng = np.random.default_rng(seed)
    f = rng.uniform(0.5, 2.5, n)
    lam = rng.uniform(-0.7, -0.05, n)
    R = rotations(rng, n)
    t = rng.normal(size=(n, 3))
    X2 = np.concatenate([rng.uniform(-1, 1, (n, 7, 2)), rng.uniform(2, 4, (n, 7, 1))], axis=-1)
    X1 = np.einsum("nij,nkj->nki", R, X2) + t[:, None, :]
    xf = f[:, None, None] * X1[..., :2] / X1[..., 2:]
    xd = distort(X2[..., :2] / X2[..., 2:], lam)
    return xf, xd, {"f": f, "lam": lam, "R": R, "t": t}
