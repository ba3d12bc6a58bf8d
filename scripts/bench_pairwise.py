"""Times sesp.pairwise against a shapely-based pairwise Monte Carlo on the same shape,
in the same run, and prints samples per second, the ratio, and the 1 -> 2 thread
speed-up. Both estimate A_ex, and the two estimates are printed side by side.

    python scripts/bench_pairwise.py [--samples 4000000] [--ref-samples 40000]

The shapely reference does what a careful Python user would: the fixed particle
prepared once, placements drawn with numpy, the moving particle placed by one
vectorised coordinate transform, ``intersects`` vectorised. Its time is reported with
and without the placing step; the ratio uses the whole reference (placing is part of
the method), and the intersects-only ratio is shown too.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import subprocess
import sys
import time

import numpy as np
import shapely

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))

import sesp  # noqa: E402
from reference import placed_many  # noqa: E402

SHAPES = [(2, math.pi), (2, 0.0), (0.5, 0.0), (8, math.pi)]


def shapely_shape(s: sesp.Shape):
    """The same thick polyline as sesp's, buffered by shapely."""
    v = s.vertices
    line = shapely.LinearRing(v) if s.closed else shapely.LineString(v)
    return line.buffer(s.thickness / 2, quad_segs=16)


def child(samples: int) -> None:
    """Times sesp only, with RAYON_NUM_THREADS set by the parent (best of 3)."""
    for n, psi in SHAPES:
        s = sesp.Shape.sesp(n, psi, 0.1)
        best = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            r = sesp.pairwise(s, samples, seed=1, keep="none", progress=False)
            best = min(best, time.perf_counter() - t0)
        print(n, psi, best / samples, r.excluded_area, r.excluded_area_stderr)


def shapely_reference(s: sesp.Shape, samples: int, seed: int):
    """A_ex, its binomial error, and the seconds spent placing and intersecting."""
    rng = np.random.default_rng(seed)
    h = 2 * s.bounding_radius
    poses = np.column_stack(
        [
            rng.uniform(-h, h, samples),
            rng.uniform(-h, h, samples),
            rng.uniform(0, 2 * math.pi, samples),
        ]
    )
    ga = shapely_shape(s)
    shapely.prepare(ga)
    gb0 = shapely_shape(s)
    t0 = time.perf_counter()
    gb = placed_many(gb0, poses)
    t1 = time.perf_counter()
    hit = shapely.intersects(ga, gb)
    t2 = time.perf_counter()
    p = hit.mean()
    area = (2 * h) ** 2
    return area * p, area * math.sqrt(p * (1 - p) / samples), t1 - t0, t2 - t1


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--samples", type=int, default=4_000_000)
    ap.add_argument("--ref-samples", type=int, default=40_000)
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.samples)
        return
    per = {}
    for threads in (1, 2):
        env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
        out = subprocess.run(
            [sys.executable, __file__, "--child", "--samples", str(args.samples)],
            env=env,
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        for line in out.split("\n"):
            if line.strip():
                n, psi, t, a, e = (float(v) for v in line.split())
                per[(n, psi, threads)] = (t, a, e)
    print(
        f"# pairwise benchmark, {platform.processor() or platform.machine()}, "
        f"sesp {sesp.__version__}, shapely {shapely.__version__}; sesp {args.samples} samples "
        f"(keep='none'), shapely {args.ref_samples}"
    )
    print(
        "| n | psi | sesp 1 thread (samples/s) | 2 threads | speed-up 1->2 | "
        "shapely place+intersects (samples/s) | intersects only | sesp/shapely | "
        "sesp/intersects only | A_ex sesp | A_ex shapely |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for n, psi in SHAPES:
        s = sesp.Shape.sesp(n, psi, 0.1)
        a_sh, e_sh, t_place, t_hit = shapely_reference(s, args.ref_samples, 2)
        (t1, a1, e1), (t2, _, _) = per[(n, psi, 1)], per[(n, psi, 2)]
        ref = (t_place + t_hit) / args.ref_samples
        hit_only = t_hit / args.ref_samples
        print(
            f"| {n:g} | {psi / math.pi:g}π | {1 / t1:.3g} | {1 / t2:.3g} | {t1 / t2:.2f}x | "
            f"{1 / ref:.3g} | {1 / hit_only:.3g} | {ref / t1:.0f}x | {hit_only / t1:.0f}x | "
            f"{a1:.4f} ± {e1:.4f} | {a_sh:.3f} ± {e_sh:.3f} |"
        )


if __name__ == "__main__":
    main()
