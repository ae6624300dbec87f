"""An independent check of the exact front: a pixel-based morphological reference (test only).

Free probe centres are sampled exactly on a fine pixel grid (outside every particle grown by r,
inside the faces moved in by r, away from the rim corners by r), the component connected to the
sky is labelled (scipy.ndimage.label), and the air is its dilation by the probe disk (an exact
Euclidean distance transform). The air area below the rim must agree with the closed-form area of
the exact construction to within 0.5 %.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

from drysusp import front as fr

GAMMA = 0.07275


def random_packing(seed: int, n: int, w: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    pos: list[tuple[float, float]] = []
    rad: list[float] = []
    tries = 0
    while len(pos) < n and tries < 50000:
        tries += 1
        r = float(np.exp(rng.uniform(np.log(6e-6), np.log(25e-6))))
        c = (r + rng.random() * (w - 2 * r), r + rng.random() * (0.8 * h - 2 * r))
        if all(math.hypot(c[0] - q[0], c[1] - q[1]) >= r + rq + 1e-6 for q, rq in zip(pos, rad)):
            pos.append(c)
            rad.append(r)
    return np.array(pos), np.array(rad)


def pixel_air_area(
    pos: np.ndarray, rad: np.ndarray, w: float, h: float, r: float, step: float
) -> float:
    """Air area below the rim (m^2 per m) by erosion / sky component / dilation on pixels."""
    pad = r + 4 * step
    top = max(h, float((pos[:, 1] + rad).max()) if len(rad) else h) + 2 * r + 4 * step
    xs = np.arange(-pad, w + pad, step) + step / 2
    ys = np.arange(-pad, top, step) + step / 2
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    free = np.ones(X.shape, dtype=bool)
    # Mold: faces and bottom grown by r, rim corners grown to disks of radius r.
    free &= Y >= r
    below_rim = Y <= h
    free &= ~(below_rim & ((X < r) | (X > w - r)))
    free &= ~((X < 0) | (X > w))
    free &= (X**2 + (Y - h) ** 2) >= r * r
    free &= ((X - w) ** 2 + (Y - h) ** 2) >= r * r
    solid = np.zeros(X.shape, dtype=bool)
    for (cx, cy), rr in zip(pos, rad):
        reach = rr + r
        i0, i1 = np.searchsorted(xs, [cx - reach, cx + reach])
        j0, j1 = np.searchsorted(ys, [cy - reach, cy + reach])
        sub_x, sub_y = X[j0:j1, i0:i1], Y[j0:j1, i0:i1]
        d2 = (sub_x - cx) ** 2 + (sub_y - cy) ** 2
        free[j0:j1, i0:i1] &= d2 >= reach * reach
        solid[j0:j1, i0:i1] |= d2 <= rr * rr
    labels, _ = ndimage.label(free)
    sky = labels[-1][labels[-1] > 0]
    component = np.isin(labels, np.unique(sky))
    distance = ndimage.distance_transform_edt(~component) * step
    air = distance <= r
    inside = (X >= 0) & (X <= w) & (Y >= 0) & (Y <= h) & ~solid
    return float((air & inside).sum()) * step * step


@pytest.mark.parametrize("seed, pressure", [(1, 4e3), (2, 8e3), (3, 1.6e4), (4, 2.4e4)])
def test_exact_air_area_matches_the_pixel_reference(seed, pressure):
    w, h = 0.4e-3, 0.2e-3
    pos, rad = random_packing(seed, 45, w, h)
    exact = fr.compute(positions=pos, radii=rad, width=w, height=h, pressure=pressure)
    r = 2 * GAMMA / pressure
    step = min(r, float(rad.min())) / 40
    reference = pixel_air_area(pos, rad, w, h, r, step)
    assert exact.air_area > 0
    assert exact.air_area == pytest.approx(reference, rel=5e-3), (exact.air_area, reference)
