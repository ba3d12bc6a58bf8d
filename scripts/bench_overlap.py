"""Times sesp.overlaps against shapely's prepared ``intersects`` on the same near-contact
poses, in the same run, and prints the ratios (one core and two threads).

    python scripts/bench_overlap.py [--pairs 20000]

Shapely is given its best case: the fixed particle prepared once, the moving one
placed with a vectorised coordinate transform (not timed), ``intersects`` vectorised.
A second shapely column also times that placement, which a shapely user starting from
poses, as sesp.overlaps does, has to pay: it is the end-to-end comparison.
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


def shapely_shape(s: sesp.Shape):
    """The same thick polyline as sesp's, buffered by shapely."""
    v = s.vertices
    line = shapely.LinearRing(v) if s.closed else shapely.LineString(v)
    return line.buffer(s.thickness / 2, quad_segs=16)


def near_contact(s, count, rng):
    reach = 2 * s.bounding_radius
    out = []
    while sum(len(o) for o in out) < count:
        m = 20 * count
        p = np.column_stack(
            [
                rng.uniform(-reach, reach, m),
                rng.uniform(-reach, reach, m),
                rng.uniform(0, 2 * math.pi, m),
            ]
        )
        d = sesp.distance(s, (0, 0, 0), s, p)
        out.append(p[np.abs(d) < 0.05])
    return np.concatenate(out)[:count]


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


#: poses placed at a time for shapely: every placed polygon is a full copy (1 100-3 100
#: vertices here), so 200 000 of the n = 2 ring at once hold ~10 GB of coordinates, and
#: the script stopped there without a message (likely out of memory)
CHUNK = 20_000


def shapely_time(ga, gb0, poses) -> tuple[float, float]:
    """Seconds for shapely's prepared ``intersects`` of ``ga`` with ``gb0`` at every pose,
    and for placing ``gb0`` at every pose, in chunks of :data:`CHUNK` placed polygons
    (best of 3 per chunk, summed)."""
    test = place = 0.0
    for k in range(0, len(poses), CHUNK):
        chunk = poses[k : k + CHUNK]
        place += best_of(lambda chunk=chunk: placed_many(gb0, chunk), repeat=3)
        gb = placed_many(gb0, chunk)
        test += best_of(lambda gb=gb: shapely.intersects(ga, gb), repeat=3)
        del gb
    return test, place


def one_core() -> None:
    """Pins this process to one core: unpinned, the single rayon worker and the waiting
    caller wander between the two cores and one-thread timings varied by up to 50 %
    between runs (47-76 ns for the same n = 2 ring test). Shapely is timed pinned too."""
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})


def run_threads(pairs: int) -> None:
    """Child process: time sesp only, with RAYON_NUM_THREADS set by the parent."""
    if os.environ.get("RAYON_NUM_THREADS") == "1":
        one_core()
    rng = np.random.default_rng(0)
    for n, psi in [(0.5, 0.0), (2, 0.0), (2, math.pi), (8, math.pi)]:
        s = sesp.Shape.sesp(n, psi, 0.1)
        poses = near_contact(s, pairs, rng)
        t = best_of(lambda s=s, poses=poses: sesp.overlaps(s, (0, 0, 0), s, poses))
        print(f"{n} {psi} {t / pairs}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pairs", type=int, default=20000)
    ap.add_argument("--child", type=int, default=0, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        run_threads(args.pairs)
        return
    per = {}
    for threads in (1, 2):
        env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
        out = subprocess.run(
            [sys.executable, __file__, "--child", str(threads), "--pairs", str(args.pairs)],
            env=env,
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        for line in out.split("\n"):
            if line.strip():
                n, psi, t = line.split()
                per[(float(n), float(psi), threads)] = float(t)
    one_core()
    rng = np.random.default_rng(0)
    print(
        f"# overlap benchmark, {platform.processor() or platform.machine()}, "
        f"sesp {sesp.__version__}, shapely {shapely.__version__}, {args.pairs} near-contact pairs"
    )
    print(
        "| n | psi | sesp 1 thread (us/test) | sesp 2 threads | speed-up 1->2 | "
        "shapely prepared (us/test) | sesp/shapely (1 thread) | "
        "shapely place + test (us/test) | sesp/shapely end to end |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for n, psi in [(0.5, 0.0), (2, 0.0), (2, math.pi), (8, math.pi)]:
        s = sesp.Shape.sesp(n, psi, 0.1)
        poses = near_contact(s, args.pairs, rng)
        ga = shapely_shape(s)
        shapely.prepare(ga)
        t_sh, t_place = (t / args.pairs for t in shapely_time(ga, shapely_shape(s), poses))
        t1, t2 = per[(float(n), float(psi), 1)], per[(float(n), float(psi), 2)]
        print(
            f"| {n:g} | {psi / math.pi:g}π | {t1 * 1e6:.3f} | {t2 * 1e6:.3f} | {t1 / t2:.2f}x | "
            f"{t_sh * 1e6:.2f} | {t_sh / t1:.0f}x | {(t_sh + t_place) * 1e6:.2f} | "
            f"{(t_sh + t_place) / t1:.0f}x |"
        )


if __name__ == "__main__":
    main()
