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


def thick_polyline(vertices, t: float, closed: bool = False, quad_segs: int = 1024):
    """The union of disks of diameter ``t`` along the polyline (closed: back to its first
    vertex): shapely's union of each segment's stadium, an independent union for
    fold-backs and spikes. (Not the buffer of the whole line: GEOS's buffer of a line
    that runs back over itself lost a leg's width, 0.311 for 0.352.)"""
    v = [tuple(p) for p in np.asarray(vertices, dtype=float)]
    if closed:
        v = v + v[:1]
    parts = [shapely.Point(p).buffer(t / 2, quad_segs=quad_segs) for p in v]
    parts += [
        shapely.LineString([a, b]).buffer(t / 2, quad_segs=quad_segs)
        for a, b in zip(v, v[1:], strict=False)
        if a != b
    ]
    return shapely.union_all(parts)


def moments(geom) -> tuple[float, np.ndarray, float]:
    """Area, centroid and polar moment about the centroid (unit density) of a shapely
    (multi)polygon, from its rings by Green's theorem (exteriors counter-clockwise,
    holes clockwise)."""
    polys = list(geom.geoms) if hasattr(geom, "geoms") else [geom]
    a = mx = my = j = 0.0
    for p in polys:
        p = shapely.geometry.polygon.orient(p, 1.0)
        for ring in [p.exterior, *p.interiors]:
            xy = np.asarray(ring.coords)
            x0, y0, x1, y1 = xy[:-1, 0], xy[:-1, 1], xy[1:, 0], xy[1:, 1]
            cross = x0 * y1 - x1 * y0
            a += cross.sum() / 2
            mx += ((x0 + x1) * cross).sum() / 6
            my += ((y0 + y1) * cross).sum() / 6
            j += ((x0**2 + x0 * x1 + x1**2 + y0**2 + y0 * y1 + y1**2) * cross).sum() / 12
    c = np.array([mx / a, my / a])
    return a, c, j - a * float(c @ c)
