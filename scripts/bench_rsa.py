"""Times sesp.disperse against a shapely + STRtree random sequential addition in the
same run (time per attempt and the ratio), then shows the cost per attempt against N
up to 1e5 particles and the time of the issue's run (3000 SeSPs, 1e5 failures).

    python scripts/bench_rsa.py [--attempts 20000]

The reference does what a careful Python user would: the proposal placed by a numpy
transform of the base outline into a shapely Polygon, candidates from an STRtree of the
placed particles and their periodic images (rebuilt when 64 new ones are pending, the
pending ones checked directly), then ``intersects``.
"""

from __future__ import annotations

import argparse
import math
import platform
import time

import numpy as np
import shapely

import sesp


class ShapelyRSA:
    """Random sequential addition with shapely polygons and an STRtree."""

    def __init__(self, shape: sesp.Shape, box: float, seed: int):
        v = shape.vertices
        if len(v) == 1:
            line = shapely.Point(v[0])
        else:
            line = shapely.LinearRing(v) if shape.closed else shapely.LineString(v)
        poly = line.buffer(shape.thickness / 2, quad_segs=16)
        self.shell = np.asarray(poly.exterior.coords)
        self.holes = [np.asarray(r.coords) for r in poly.interiors]
        self.reach = shape.bounding_radius
        self.box = box
        self.rng = np.random.default_rng(seed)
        self.placed: list = []
        self.pending: list = []
        self.tree = None
        self.n = 0

    def polygon(self, x, y, a):
        c, s = math.cos(a), math.sin(a)
        rot = np.array([[c, s], [-s, c]])
        return shapely.Polygon(self.shell @ rot + (x, y), [h @ rot + (x, y) for h in self.holes])

    def images(self, x, y):
        L, r = self.box, self.reach
        xs = [0.0] + ([L] if x < r else []) + ([-L] if x > L - r else [])
        ys = [0.0] + ([L] if y < r else []) + ([-L] if y > L - r else [])
        return [(x + dx, y + dy) for dx in xs for dy in ys]

    def attempt(self) -> bool:
        x, y = self.rng.uniform(0, self.box, 2)
        a = self.rng.uniform(0, 2 * math.pi)
        p = self.polygon(x, y, a)
        shapely.prepare(p)
        if self.tree is not None:
            for k in self.tree.query(p):
                if p.intersects(self.placed[k]):
                    return False
        for q in self.pending:
            if p.intersects(q):
                return False
        for ix, iy in self.images(x, y):
            self.pending.append(p if (ix, iy) == (x, y) else self.polygon(ix, iy, a))
        self.n += 1
        if len(self.pending) >= 64:
            self.placed.extend(self.pending)
            self.pending = []
            self.tree = shapely.STRtree(self.placed)
        return True


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--attempts", type=int, default=20_000)
    args = ap.parse_args()
    print(
        f"# RSA benchmark, {platform.processor() or platform.machine()}, sesp "
        f"{sesp.__version__}, shapely {shapely.__version__}, sesp on one thread (RSA is serial)"
    )
    print("\n## Per attempt against shapely + STRtree (same box, same attempt budget)\n")
    print(
        "| shape | box | attempts | sesp placed | sesp µs/attempt | shapely placed | "
        "shapely µs/attempt | ratio |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for label, shape, box in [
        ("n=2, ψ=π", sesp.Shape.sesp(2, math.pi, 0.1), 40.0),
        ("n=0.5, ψ=0", sesp.Shape.sesp(0.5, 0, 0.1), 40.0),
        ("disk r=0.5", sesp.Shape.disk(0.5), 40.0),
    ]:
        k = args.attempts
        best = math.inf
        for _ in range(3):
            c = sesp.disperse(
                shape, box, max_attempts=k, max_failures=10**12, seed=1, progress=False
            )
            best = min(best, c.provenance["seconds"])
        ref = ShapelyRSA(shape, box, seed=1)
        t0 = time.perf_counter()
        for _ in range(k):
            ref.attempt()
        t_ref = time.perf_counter() - t0
        print(
            f"| {label} | {box:g} | {k} | {c.n} | {best / k * 1e6:.2f} | {ref.n} | "
            f"{t_ref / k * 1e6:.1f} | {t_ref / best:.0f}x |"
        )

    print("\n## Cost per attempt against N (n=2, ψ=π, thickness 0.1, up to φ = 0.15)\n")
    print("| box | N | attempts | seconds | µs/attempt |")
    print("|---|---|---|---|---|")
    s = sesp.Shape.sesp(2, math.pi, 0.1)
    for box in (25, 80, 250, 470):
        c = sesp.disperse(s, box, target_fraction=0.15, max_failures=10**12, seed=2, progress=False)
        t = c.provenance["seconds"]
        print(f"| {box} | {c.n} | {c.attempts:,} | {t:.2f} | {t / c.attempts * 1e6:.2f} |")

    print("\n## The issue's run: 3000 SeSPs (n=2, ψ=π) to saturation at 1e5 failures\n")
    box = math.sqrt(3000 * s.area / 0.176)
    c = sesp.disperse(s, box, max_failures=1e5, seed=3, progress=False)
    t = c.provenance["seconds"]
    print(
        f"box {box:.1f}: N = {c.n}, φ = {c.packing_fraction:.4f}, {c.attempts:,} attempts, "
        f"{t:.2f} s ({t / c.attempts * 1e6:.2f} µs/attempt)"
    )


if __name__ == "__main__":
    main()
