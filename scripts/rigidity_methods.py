"""Pebble game against the rigidity matrix on real packings: how often the count, which
assumes generic geometry, disagrees with the numerical rank of this geometry.

Contact normals on a circular arc (n = 2) all pass through the arc's centre, so a
body touched only on its arc can turn about that centre whatever the count says; for
n = 8 the curvature varies along the arm and the normals spread. For each shape the
script packs N particles (sesp.pack, defaults) and compares both methods at the
onset of jamming, at RLP and at RCP: zero modes, the largest cluster and spanning.
Writes docs/rigidity_methods.md.

    python scripts/rigidity_methods.py [--n 96] [--seeds 2]
    python scripts/rigidity_methods.py --figure   # docs/img/rigidity_methods.png only

The figure shows the RCP frame of three-quarter rings (n = 2, psi = pi/2, seed 0), its
rigid clusters by each method side by side.
"""

from __future__ import annotations

import argparse
import math
import platform
import time
from pathlib import Path

import sesp

SHAPES = [
    ("bidisperse disks (control)", None),
    ("n=2, psi=pi (semicircle)", (2.0, math.pi)),
    ("n=2, psi=pi/2", (2.0, math.pi / 2)),
    ("n=8, psi=pi", (8.0, math.pi)),
    ("n=8, psi=pi/2", (8.0, math.pi / 2)),
]


def shapes_for(spec, n: int):
    if spec is None:
        return [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)], [n // 2, n - n // 2]
    return sesp.Shape.sesp(spec[0], spec[1], 0.2), n


def figure(n: int, path: str) -> None:
    """Both methods' clusters of one RCP frame of three-quarter rings, side by side."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shapes, counts = shapes_for((2.0, math.pi / 2), n)
    run = sesp.pack(shapes, counts, seed=0, progress=False)
    fig, axes = plt.subplots(1, 2, figsize=(10, 5.2), constrained_layout=True)
    for ax, method in zip(axes, ("pebble", "matrix"), strict=True):
        sesp.plot.rigid_clusters(run.frames["rcp"], run.rigidity("rcp", method=method), ax=ax)
    fig.suptitle(
        f"{n} three-quarter rings (n = 2, ψ = π/2) at RCP: red the largest rigid cluster, "
        "grey in none, white rattlers"
    )
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=96, help="particles per packing")
    ap.add_argument("--seeds", type=int, default=2, help="packings per shape")
    ap.add_argument("--out", default="docs/rigidity_methods.md")
    ap.add_argument("--figure", action="store_true", help="only the figure")
    args = ap.parse_args()
    if args.figure:
        figure(args.n, "docs/img/rigidity_methods.png")
        return
    head = (
        "| shape | seed | frame | phi | bars | pebble zero modes | matrix zero modes | "
        "excess | largest cluster pebble / matrix | spans pebble / matrix | gap | "
        "motion gap | pebble ms | matrix ms |"
    )
    rows = [head, "|" + "---|" * 14]
    t_all = time.perf_counter()
    for name, spec in SHAPES:
        shapes, counts = shapes_for(spec, args.n)
        for seed in range(args.seeds):
            run = sesp.pack(shapes, counts, seed=seed, progress=False)
            for label in ("onset", "rlp", "rcp"):
                if label not in run.contacts:
                    continue
                t = time.perf_counter()
                p = run.rigidity(label)
                tp = time.perf_counter() - t
                t = time.perf_counter()
                m = run.rigidity(label, method="matrix")
                tm = time.perf_counter() - t
                excess = m.game.floppy_modes - p.game.floppy_modes
                rows.append(
                    f"| {name} | {seed} | {label} | {run.frames[label].packing_fraction:.4f} "
                    f"| {len(p.bars)} | {p.game.floppy_modes} | {m.game.floppy_modes} "
                    f"| {excess:+d} | {p.largest_cluster_fraction():.3f} / "
                    f"{m.largest_cluster_fraction():.3f} | {any(p.spans)} / {any(m.spans)} "
                    f"| {m.game.gap[0]:.0e} / {m.game.gap[1]:.0e} "
                    f"| {m.game.motion_gap[0]:.0e} / {m.game.motion_gap[1]:.0e} | {tp * 1e3:.2f} "
                    f"| {tm * 1e3:.0f} |"
                )
                print(rows[-1], flush=True)
    total = time.perf_counter() - t_all
    text = "\n".join(
        [
            "# Pebble game against the rigidity matrix on packings",
            "",
            f"`python scripts/rigidity_methods.py --n {args.n} --seeds {args.seeds}` "
            f"({platform.machine()}, sesp {sesp.__version__}, {total:.0f} s in all). "
            "Packings from `sesp.pack` (defaults, thickness 0.2); frames at the onset "
            "of jamming, at RLP (first spanning rigid cluster, where found) and at RCP. "
            "Zero modes include the trivial ones: the pebble game counts 3 for the "
            "free plane, the matrix on the torus has 2 (translations), so agreement "
            "on a spanning network reads as excess = -1, elsewhere 0. `gap`: the "
            "largest singular value called zero and the smallest called non-zero, "
            "over the largest (tol = 1e-8). `motion gap`: the largest relative motion "
            "of a bar's two bodies called rigid and the smallest called not, over the "
            "zero modes (cut at 1e-6).",
            "",
            *rows,
            "",
        ]
    )
    Path(args.out).write_text(text)
    print(f"wrote {args.out} in {total:.0f} s")


if __name__ == "__main__":
    main()
