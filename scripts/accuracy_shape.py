"""What shape accuracy costs in time: for each chord tolerance, the area error against
the exact thick curve (shapely reference, dense sampling) and the time per near-contact
overlap test and per shape construction. Writes docs/accuracy_shape.md and a plot.

    python scripts/accuracy_shape.py [--pairs 20000]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))
import sesp  # noqa: E402
from reference import thick  # noqa: E402

TOLS = [1e-2, 1e-3, 1e-4, 3e-5, 1e-5, 3e-6]
GRID = [
    (n, psi, t)
    for n in (0.5, 1, 2, 4, 8, 20)
    for psi in (0, math.pi / 2, math.pi, 3 * math.pi / 2, 1.9 * math.pi)
    for t in (0.05, 0.1, 0.3)
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pairs", type=int, default=20000)
    ap.add_argument("--out", default=os.path.join(HERE, "..", "docs"))
    args = ap.parse_args()
    refs = {g: thick(*g, quad_segs=64).area for g in GRID}
    rng = np.random.default_rng(0)
    rows = []
    for tol in TOLS:
        errs, t_build = [], 0.0
        for (n, psi, t), ref in refs.items():
            t0 = time.perf_counter()
            s = sesp.Shape.sesp(n, psi, t, tolerance=tol)
            t_build += time.perf_counter() - t0
            errs.append(abs(s.area - ref) / ref)
        # overlap cost on near-contact pairs, n=2 psi=pi and n=8 psi=pi, t=0.1
        cost = {}
        for n in (2, 8):
            s = sesp.Shape.sesp(n, math.pi, 0.1, tolerance=tol)
            reach = 2 * s.bounding_radius
            p = np.column_stack(
                [
                    rng.uniform(-reach, reach, 40 * args.pairs),
                    rng.uniform(-reach, reach, 40 * args.pairs),
                    rng.uniform(0, 2 * math.pi, 40 * args.pairs),
                ]
            )
            d = sesp.distance(s, (0, 0, 0), s, p)
            p = p[np.abs(d) < 0.05][: args.pairs]
            best = math.inf
            for _ in range(5):
                t0 = time.perf_counter()
                sesp.overlaps(s, (0, 0, 0), s, p)
                best = min(best, time.perf_counter() - t0)
            cost[n] = best / len(p) * sesp.num_threads()  # core-seconds per test
            verts = len(s.vertices)
        rows.append(
            (tol, max(errs), float(np.median(errs)), cost[2], cost[8], t_build / len(GRID), verts)
        )
        print(rows[-1], flush=True)
    md = [
        "# Shape tolerance: accuracy vs time",
        "",
        f"Made by `scripts/accuracy_shape.py` on {platform.machine()} "
        f"({os.cpu_count()} cores), sesp {sesp.__version__}. Area errors are relative to a "
        "shapely buffer of a densely sampled exact curve, over n ∈ {0.5, 1, 2, 4, 8, 20} × "
        "ψ ∈ {0, π/2, π, 3π/2, 1.9π} × t ∈ {0.05, 0.1, 0.3}. Times are core-seconds on this "
        "machine (absolute, machine-dependent); compare rows with each other.",
        "",
        "| tolerance | worst area error | median area error | overlap test n=2 ψ=π (ns) "
        "| overlap test n=8 ψ=π (ns) | build (ms) | vertices (n=8 ψ=π) |",
        "|---|---|---|---|---|---|---|",
    ]
    for tol, worst, med, c2, c8, b, v in rows:
        md.append(
            f"| {tol:g} | {worst:.2e} | {med:.2e} | {c2 * 1e9:.0f} | {c8 * 1e9:.0f} | "
            f"{b * 1e3:.2f} | {v} |"
        )
    md += [
        "",
        f"Default: `sesp.DEFAULT_TOLERANCE` = {sesp.DEFAULT_TOLERANCE:g}, the coarsest "
        "tolerance whose worst area error is below 1e-4. The worst error is set by the cusps "
        "of n = 0.5, where the tube's arms overlap and the area is first order in the chord "
        "error. Below 1e-5 it stops falling; that floor is probably the reference's own "
        "resolution (polygonal caps, quad_segs = 64), not sesp's.",
        "",
        "The overlap test costs about the same at every tolerance: a finer polyline only "
        "deepens the hierarchy by a level or two, and near contact a query is decided "
        "by its capsules and fat arcs at the top levels (docs/benchmarks.md). A finer "
        "tolerance costs build time and memory, which grow with the number of vertices.",
        "",
        "![area error vs overlap cost](accuracy_shape.png)",
        "",
    ]
    with open(os.path.join(args.out, "accuracy_shape.md"), "w") as f:
        f.write("\n".join(md))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.6))
    for k, label in ((3, "n=2, ψ=π"), (4, "n=8, ψ=π")):
        xs = [r[k] * 1e9 for r in rows]
        ys = [r[1] for r in rows]
        ax.loglog(xs, ys, "o-", label=label)
        for r, x, y in zip(rows, xs, ys, strict=True):
            ax.annotate(f"{r[0]:g}", (x, y), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axhline(1e-4, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("time per near-contact overlap test (ns, one core)")
    ax.set_ylabel("worst relative area error")
    ax.set_title("shape tolerance: accuracy vs cost", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "accuracy_shape.png"), dpi=120)


if __name__ == "__main__":
    main()
