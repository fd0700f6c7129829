"""Synthetic two-view scenes for the f+E+λ solver, after Section 5.2 of Distortion Varieties.

The paper's description, and the choices it leaves open (documented here, used everywhere):

* 3D points uniform in the cube [-10, 10]^3; each scene draws its own 7 points (the paper
  places 100 points per scene; a minimal sample is 7 of them).
* Each camera looks at the centre of the scene from a random distance uniform in [20, 40]:
  the camera centre is that distance away in a direction uniform on the sphere, its optical
  axis points at the origin, and the rotation about the axis (roll) is uniform.
* The left camera has focal length f uniform in [0.5, 2.5], the right one focal length 1.
  Image coordinates are in units of the focal length of the camera with f = 1 (no principal
  point offset, square pixels).
* The right image is distorted by the division model x_u = x_d / (1 + λ |x_d|^2) with λ
  uniform in [-0.7, 0].
* Noise (the σ = 2 pixel scenario): the paper does not state the pixel scale; we take 1000
  pixels per unit of image coordinates (a 1000 px focal length for the camera with f = 1), and
  add independent Gaussian noise of σ = 2 px to both coordinates of both images (to the
  distorted coordinates in the right image).

* Close-to-sideways motion (Tables 9, 10): the first camera looks at the origin as above; the
  second has the same orientation and its centre is moved within the image plane (a lateral
  translation of length uniform in [2, 10] in a uniform direction perpendicular to the optical
  axis: the paper gives no length); then each projection matrix P = [R | -R c] is multiplied on
  the right by the rotation diag(Q, 1) with Q a rotation by 0.01 degrees about a uniform axis,
  which tilts the optical axis and moves the centre, as the paper describes.

Scenes whose points fall behind a camera are redrawn.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    """Rotations uniform on SO(3) (normalized Gaussian quaternions)."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    a, b, c, d = q.T
    return np.stack([
        np.stack([a*a+b*b-c*c-d*d, 2*(b*c-a*d), 2*(b*d+a*c)], -1),
        np.stack([2*(b*c+a*d), a*a-b*b+c*c-d*d, 2*(c*d-a*b)], -1),
        np.stack([2*(b*d-a*c), 2*(c*d+a*b), a*a-b*b-c*c+d*d], -1)], 1)


def look_at(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """World-to-camera rotations R and centres c of cameras looking at the origin from a distance
    uniform in [20, 40], with a uniform direction and roll."""
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    centre = d * rng.uniform(20, 40, (n, 1))
    z = -d                                            # optical axis towards the origin
    helper = rng.normal(size=(n, 3))                  # a random roll
    x = np.cross(helper, z)
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    y = np.cross(z, x)
    R = np.stack([x, y, z], axis=1)                   # rows: camera axes in world coordinates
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
    k = rng.normal(size=(n, 3))
    k /= np.linalg.norm(k, axis=1, keepdims=True)
    a = np.deg2rad(degrees)
    K = np.zeros((n, 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K -= np.swapaxes(K, 1, 2)
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def sideways_pair(rng: np.random.Generator, m: int) -> tuple[np.ndarray, ...]:
    """Two cameras with parallel optical axes and a lateral baseline, then perturbed by 0.01°."""
    R1, c1 = look_at(rng, m)
    direction = rng.normal(size=(m, 3))
    direction -= np.sum(direction * R1[:, 2], axis=1, keepdims=True) * R1[:, 2]  # perpendicular to the axis
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    c2 = c1 + direction * rng.uniform(2, 10, (m, 1))
    R2 = R1.copy()
    # P [Q 0; 0 1] = [R Q | -R c]: rotation R Q, centre Q^T c
    out = []
    for R, c in ((R1, c1), (R2, c2)):
        Q = small_rotations(rng, m, 0.01)
        out += [R @ Q, np.einsum("nji,nj->ni", Q, c)]
    return tuple(out)


def paper_scenes(n: int, seed: int, motion: str = "general") -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """``n`` noise-free scenes: xf (n, 7, 2) in the camera with focal length f, xd (n, 7, 2)
    distorted in the camera with focal length 1, and the ground truth (f, λ, F normalized).
    ``motion``: "general" or "sideways" (see the module notes)."""
    if motion not in ("general", "sideways"):
        raise ValueError(f"unknown camera motion {motion!r}; expected 'general' or 'sideways'")
    rng = np.random.default_rng(seed)
    out_f, out_d, fs, lams, Fs = [], [], [], [], []
    while len(fs) < n:
        m = n - len(fs)
        X = rng.uniform(-10, 10, (m, 7, 3))
        if motion == "general":
            R1, c1 = look_at(rng, m)
            R2, c2 = look_at(rng, m)
        else:
            R1, c1, R2, c2 = sideways_pair(rng, m)
        f = rng.uniform(0.5, 2.5, m)
        lam = rng.uniform(-0.7, 0.0, m)
        X1, z1 = project(R1, c1, X)
        X2, z2 = project(R2, c2, X)
        ok = np.all(z1 > 0, axis=1) & np.all(z2 > 0, axis=1)
        xf = f[:, None, None] * X1[..., :2] / X1[..., 2:]
        xd = distort(X2[..., :2] / X2[..., 2:], lam)
        # F with (xf, 1)^T F (xu, 1) = 0: camera-2 coordinates to camera-1 coordinates
        Rrel = np.einsum("nij,nkj->nik", R1, R2)                     # R1 R2^T
        t = np.einsum("nij,nj->ni", R1, c2 - c1)                      # R1 (c2 - c1)
        tx = np.zeros((m, 3, 3))
        tx[:, 0, 1], tx[:, 0, 2], tx[:, 1, 2] = -t[:, 2], t[:, 1], -t[:, 0]
        tx -= np.swapaxes(tx, 1, 2)
        K = np.zeros((m, 3, 3))
        K[:, 0, 0] = K[:, 1, 1] = 1 / f
        K[:, 2, 2] = 1
        F = K @ tx @ Rrel
        F /= np.linalg.norm(F, axis=(1, 2), keepdims=True)
        for arr, val in ((out_f, xf), (out_d, xd), (fs, f), (lams, lam), (Fs, F)):
            arr.extend(val[ok])
    return (np.array(out_f[:n]), np.array(out_d[:n]),
            {"f": np.array(fs[:n]), "lam": np.array(lams[:n]), "F": np.array(Fs[:n])})


PIXELS_PER_UNIT = 1000.0


def noisy_scenes(n: int, seed: int, sigma_px: float = 2.0) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
    """Section 5.2's scenes with Gaussian image noise of ``sigma_px`` pixels (see the module notes)."""
    xf, xd, truth = paper_scenes(n, seed)
    rng = np.random.default_rng([seed, 2])  # a stream of its own: the scenes equal the noise-free ones
    s = sigma_px / PIXELS_PER_UNIT
    return xf + rng.normal(scale=s, size=xf.shape), xd + rng.normal(scale=s, size=xd.shape), truth
