"""Independent reference geometry for the tests: shapely's buffered line strings of a
densely sampled exact curve. Nothing here calls sesp."""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely import affinity

QUAD_SEGS = 16


def exact_curve(n: float, psi: float, samples: int = 20000) -> tuple[np.ndarray, bool]:
    """Dense points of |x|^n + |y|^n = 1 at polar angles psi/2 .. 2pi - psi/2.

    Samples are uniform in the polar angle (good for the flat sides of large n) merged
    with samples uniform in the paper's parametric angle (good near the cusps of n < 1),
    sorted by polar angle.
    """
    lo, hi = psi / 2, 2 * math.pi - psi / 2
    phi = np.linspace(lo, hi, samples)
    c, s = np.abs(np.cos(phi)), np.abs(np.sin(phi))
    r = (c**n + s**n) ** (-1.0 / n)
    theta = np.linspace(0, 2 * math.pi, samples, endpoint=False)
    ct, st = np.cos(theta), np.sin(theta)
    xp = np.sign(ct) * np.abs(ct) ** (2 / n)
    yp = np.sign(st) * np.abs(st) ** (2 / n)
    php = np.mod(np.arctan2(yp, xp), 2 * math.pi)
    keep = (php > lo) & (php < hi)
    all_phi = np.concatenate([phi, php[keep]])
    pts = np.concatenate(
        [np.column_stack([r * np.cos(phi), r * np.sin(phi)]), np.column_stack([xp[keep], yp[keep]])]
    )
    order = np.argsort(all_phi, kind="stable")
    return pts[order], psi == 0.0


def thick(n: float, psi: float, t: float, samples: int = 20000, quad_segs: int = QUAD_SEGS):
    pts, closed = exact_curve(n, psi, samples)
    line = shapely.LinearRing(pts[:-1]) if closed else shapely.LineString(pts)
    return line.buffer(t / 2, quad_segs=quad_segs)


def placed(geom, pose):
    x, y, a = pose
    g = affinity.rotate(geom, a, origin=(0, 0), use_radians=True)
    return affinity.translate(g, x, y)


def placed_many(geom, poses):
    """``geom`` placed at each of the (N, 3) ``poses``, as a shapely array (vectorised)."""
    k = shapely.get_num_coordinates(geom)
    geoms = np.full(len(poses), geom, dtype=object)

    def move(coords):
        xy = coords.reshape(len(poses), k, 2)
        c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
        x = c * xy[:, :, 0] - s * xy[:, :, 1] + poses[:, 0:1]
        y = s * xy[:, :, 0] + c * xy[:, :, 1] + poses[:, 1:2]
        return np.stack([x, y], axis=-1).reshape(-1, 2)

    return shapely.transform(geoms, move)
