"""What RSA saturation costs in time: packing fraction at stop vs the failure budget vs
seconds, and the deficit to the limit extrapolated in the budget. Writes
docs/accuracy_rsa.md and a plot.

    python scripts/accuracy_rsa.py [--seeds 4]

At saturation the acceptance rate falls as t^(-3/2) and the deficit as t^(-1/2)
(Feder's law in 2D), so a run stopped after F consecutive failures is short of the
limit by ~F^(-1/3); the limit is the intercept of phi against F^(-1/3) over the three
largest budgets.
"""

from __future__ import annotations

import argparse
import math
import os
import platform

import numpy as np

import sesp

HERE = os.path.dirname(os.path.abspath(__file__))
RSA_DISK_LIMIT = 0.547069
CASES = [
    ("disks r = 0.5", sesp.Shape.disk(0.5), 25.0, [1e3, 1e4, 1e5, 1e6, 1e7]),
    ("n = 2, ψ = π, t = 0.1", sesp.Shape.sesp(2, math.pi, 0.1), 30.0, [1e3, 1e4, 1e5, 1e6]),
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--out", default=os.path.join(HERE, "..", "docs"))
    args = ap.parse_args()
    results = []
    for label, shape, box, budgets in CASES:
        rows = []
        for f in budgets:
            runs = [
                sesp.disperse(shape, box, max_failures=f, seed=s, progress=False)
                for s in range(args.seeds)
            ]
            phi = np.array([c.packing_fraction for c in runs])
            sec = np.array([c.provenance["seconds"] for c in runs])
            att = np.array([c.attempts for c in runs])
            n = np.array([c.n for c in runs])
            rows.append(
                (
                    f,
                    phi.mean(),
                    phi.std(ddof=1) / math.sqrt(len(phi)),
                    sec.mean(),
                    att.mean(),
                    n.mean(),
                )
            )
            print(label, f, phi.mean(), sec.mean(), flush=True)
        x = np.array([r[0] ** (-1 / 3) for r in rows[-3:]])
        y = np.array([r[1] for r in rows[-3:]])
        slope, limit = np.polyfit(x, y, 1)
        results.append((label, box, rows, limit, slope))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for i, (label, _, rows, limit, slope) in enumerate(results):
        f = np.array([r[0] for r in rows])
        phi = np.array([r[1] for r in rows])
        err = np.array([r[2] for r in rows])
        sec = np.array([r[3] for r in rows])
        axes[0].errorbar(
            f ** (-1 / 3), phi, yerr=err, marker="o", ls="", color=f"C{i}", label=label
        )
        xs = np.linspace(0, f.min() ** (-1 / 3), 50)
        axes[0].plot(xs, limit + slope * xs, color=f"C{i}", lw=0.8)
        axes[1].loglog(sec, np.maximum(limit - phi, 1e-5), marker="o", color=f"C{i}", label=label)
        for fi, s, p in zip(f, sec, phi, strict=True):
            axes[1].annotate(f"F={fi:.0e}", (s, max(limit - p, 1e-5)), fontsize=7)
    axes[0].axhline(RSA_DISK_LIMIT, color="grey", lw=0.8, ls="--")
    axes[0].set_xlabel("F^(-1/3)  (F = failure budget)")
    axes[0].set_ylabel("packing fraction at stop")
    axes[0].set_title("extrapolation in the failure budget")
    axes[0].legend(fontsize=8)
    axes[1].set_xlabel("seconds per run (one thread)")
    axes[1].set_ylabel("deficit to the extrapolated limit")
    axes[1].set_title("saturation deficit vs time")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "accuracy_rsa.png"), dpi=110)

    lines = [
        "# What RSA saturation costs in time",
        "",
        f"Produced by `python scripts/accuracy_rsa.py` on {platform.machine()}, sesp "
        f"{sesp.__version__}; {args.seeds} seeds per budget, one thread (RSA is serial). "
        "The limit is the intercept of φ against F^(-1/3) over the three largest budgets "
        "(Feder's law: the deficit at a stop after F consecutive failures goes as F^(-1/3)).",
        "",
        "![deficit vs time](accuracy_rsa.png)",
        "",
    ]
    for label, box, rows, limit, _ in results:
        lines += [
            f"## {label}, box {box:g}",
            "",
            f"Extrapolated limit: **{limit:.4f}**"
            + (
                f" (known RSA limit for disks {RSA_DISK_LIMIT}: difference "
                f"{limit - RSA_DISK_LIMIT:+.4f})"
                if label.startswith("disk")
                else ""
            ),
            "",
            "| failure budget F | N | φ at stop | ± (seeds) | deficit | attempts | seconds |",
            "|---|---|---|---|---|---|---|",
        ]
        for f, phi, err, sec, att, n in rows:
            lines.append(
                f"| {f:.0e} | {n:.0f} | {phi:.4f} | {err:.4f} | {limit - phi:.4f} | "
                f"{att:,.0f} | {sec:.2f} |"
            )
        lines.append("")
    t_ratio, d_ratio = [], []
    for _, _, rows, limit, _ in results:
        for a, b in zip(rows[1:], rows[2:], strict=False):
            t_ratio.append(b[3] / a[3])
            d_ratio.append((limit - a[1]) / (limit - b[1]))
    lines += [
        f"Reading: from F = 1e4 up, each tenfold budget costs {min(t_ratio):.1f}–"
        f"{max(t_ratio):.1f}× the time and divides the deficit by {min(d_ratio):.1f}–"
        f"{max(d_ratio):.1f} (10^(1/3) = 2.15 expected; the last points are noisy because "
        "the limit is fitted through them). The failure budget is per box, so the same F "
        "saturates a larger box less: scale F with the box area to keep the deficit.",
        "",
    ]
    with open(os.path.join(args.out, "accuracy_rsa.md"), "w") as fh:
        fh.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
