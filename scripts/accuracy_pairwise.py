"""What pairwise accuracy costs in time. Writes docs/accuracy_pairwise.md and a plot.

For n in {0.5, 2, 8} and psi in {0, pi}:
1. statistical error of A_ex vs samples vs seconds, for the random and the stratified
   sampler, and from it the samples and seconds a 0.1 % error needs;
2. discretisation bias of A_ex vs the shape tolerance vs seconds per sample: each
   tolerance against 1e-7 on the *same* placements (same seed), so the difference is
   measured with the error of the few placements whose verdict changes, not of all.

    python scripts/accuracy_pairwise.py [--max-samples 3000000]
"""

from __future__ import annotations

import argparse
import math
import os
import platform

import numpy as np

import sesp

HERE = os.path.dirname(os.path.abspath(__file__))
SHAPES = [(n, psi) for n in (0.5, 2, 8) for psi in (0.0, math.pi)]
TOLS = [1e-2, 1e-3, 1e-4, 1e-5]
REF_TOL = 1e-7


def run_statistics(max_samples: int):
    sizes = [
        s for s in (32_768, 100_000, 300_000, 1_000_000, 3_000_000, 10_000_000) if s <= max_samples
    ]
    rows = []
    for n, psi in SHAPES:
        shape = sesp.Shape.sesp(n, psi, 0.1)
        for sampler in ("random", "stratified"):
            for k in sizes:
                r = sesp.pairwise(shape, k, seed=1, keep="none", sampler=sampler, progress=False)
                rows.append(
                    (n, psi, sampler, k, r.excluded_area, r.excluded_area_stderr, r.seconds)
                )
    return rows


def run_bias(samples: int):
    rows = []
    for n, psi in SHAPES:
        ref = sesp.pairwise(
            sesp.Shape.sesp(n, psi, 0.1, tolerance=REF_TOL),
            samples,
            seed=3,
            keep="all",
            progress=False,
        )
        o_ref = ref.table["overlap"].to_numpy()
        for tol in TOLS:
            r = sesp.pairwise(
                sesp.Shape.sesp(n, psi, 0.1, tolerance=tol),
                samples,
                seed=3,
                keep="all",
                progress=False,
            )
            o = r.table["overlap"].to_numpy()
            changed = int(np.count_nonzero(o != o_ref))
            bias = r.excluded_area - ref.excluded_area
            err = r.square_area * math.sqrt(changed) / samples
            t = sesp.pairwise(
                sesp.Shape.sesp(n, psi, 0.1, tolerance=tol),
                samples,
                seed=4,
                keep="none",
                progress=False,
            ).seconds
            rows.append((n, psi, tol, ref.excluded_area, bias, err, changed, t / samples))
    return rows


def fit_need(rows, n, psi, sampler, target=1e-3):
    """Samples and seconds for a relative error `target`, from the largest run
    (error ~ N^-1/2 for both samplers at fixed chunk size)."""
    sel = [r for r in rows if r[0] == n and r[1] == psi and r[2] == sampler]
    _, _, _, k, a, e, sec = max(sel, key=lambda r: r[3])
    need = k * (e / a / target) ** 2
    return need, sec / k * need


def write(stats, bias, out: str, threads: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    ax = axes[0]
    for i, (n, psi) in enumerate(SHAPES):
        for sampler, ls in (("random", "-"), ("stratified", "--")):
            sel = [r for r in stats if r[0] == n and r[1] == psi and r[2] == sampler]
            ax.loglog(
                [r[6] for r in sel],
                [r[5] / r[4] for r in sel],
                ls,
                marker="o",
                ms=3,
                color=f"C{i}",
                label=f"n={n:g}, ψ={psi / math.pi:g}π" if ls == "-" else None,
            )
    ax.axhline(1e-3, color="grey", lw=0.8)
    ax.set_xlabel(f"seconds ({threads} threads)")
    ax.set_ylabel("relative standard error of A_ex")
    ax.set_title("statistics: random (solid), stratified (dashed)")
    ax.legend(fontsize=7)
    floor = 1e-7
    for i, (n, psi) in enumerate(SHAPES):
        sel = [r for r in bias if r[0] == n and r[1] == psi]
        tol = [r[2] for r in sel]
        axes[1].errorbar(
            tol,
            [max(abs(r[4]) / r[3], floor) for r in sel],
            yerr=[r[5] / r[3] for r in sel],
            marker="o",
            ms=3,
            capsize=2,
            color=f"C{i}",
            label=f"n={n:g}, ψ={psi / math.pi:g}π",
        )
        axes[2].plot(tol, [r[7] * 1e9 for r in sel], marker="o", ms=3, color=f"C{i}")
    axes[1].set_xscale("log")
    axes[1].set_yscale("log")
    axes[1].set_ylim(floor / 2, None)
    axes[1].axhline(1e-3, color="grey", lw=0.8)
    axes[1].set_xlabel("shape tolerance")
    axes[1].set_ylabel(f"|A_ex(tol) − A_ex({REF_TOL:g})| / A_ex  (± 1σ)")
    axes[1].set_title("discretisation bias")
    axes[2].set_xscale("log")
    axes[2].set_xlabel("shape tolerance")
    axes[2].set_ylabel(f"ns per sample ({threads} threads)")
    axes[2].set_title("cost per sample")
    axes[2].set_ylim(0, None)
    fig.tight_layout()
    png = os.path.join(out, "accuracy_pairwise.png")
    fig.savefig(png, dpi=110)

    lines = [
        "# What pairwise accuracy costs in time",
        "",
        f"Produced by `python scripts/accuracy_pairwise.py` on {platform.machine()}, "
        f"{threads} threads, sesp {sesp.__version__}; thickness 0.1, default tolerance unless "
        "stated. Seconds are wall time of `sesp.pairwise(..., keep='none')`.",
        "",
        "![error vs time](accuracy_pairwise.png)",
        "",
        "## For 0.1 % error on A_ex",
        "",
        "Extrapolated from the largest run with error ∝ N^(-1/2).",
        "",
        "| n | psi | A_ex | random: samples | random: seconds | stratified: samples | "
        "stratified: seconds |",
        "|---|---|---|---|---|---|---|",
    ]
    for n, psi in SHAPES:
        a = max((r for r in stats if r[0] == n and r[1] == psi), key=lambda r: r[3])[4]
        nr, tr = fit_need(stats, n, psi, "random")
        ns, ts = fit_need(stats, n, psi, "stratified")
        lines.append(
            f"| {n:g} | {psi / math.pi:g}π | {a:.4f} | {nr:.2e} | {tr:.2f} | {ns:.2e} | {ts:.2f} |"
        )
    lines += [
        "",
        "## Statistical error vs samples",
        "",
        "| n | psi | sampler | samples | A_ex | stderr | relative | seconds |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for n, psi, sampler, k, a, e, sec in stats:
        lines.append(
            f"| {n:g} | {psi / math.pi:g}π | {sampler} | {k:,} | {a:.4f} | {e:.4f} | "
            f"{e / a:.2e} | {sec:.3f} |"
        )
    lines += [
        "",
        f"## Discretisation bias vs tolerance (same placements, reference tolerance {REF_TOL:g})",
        "",
        "`changed` is the number of placements whose verdict differs from the reference; "
        "the bias's error is (2h)²·√changed / N.",
        "",
        "| n | psi | tolerance | A_ex(1e-7) | bias | ± | relative bias | changed | ns/sample |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for n, psi, tol, a, b, e, ch, tps in bias:
        lines.append(
            f"| {n:g} | {psi / math.pi:g}π | {tol:g} | {a:.4f} | {b:+.2e} | {e:.1e} | "
            f"{b / a:+.1e} | {ch} | {tps * 1e9:.0f} |"
        )
    worst = max(abs(b / a) for _, _, tol, a, b, _, _, _ in bias if tol == 1e-5)
    gain = [
        fit_need(stats, n, psi, "random")[0] / fit_need(stats, n, psi, "stratified")[0]
        for n, psi in SHAPES
    ]
    lines += [
        "",
        f"Reading: at the default tolerance (1e-5) the largest bias here is {worst:.1e} "
        "relative, against the 1e-3 a typical run aims for, so the statistics set the "
        f"error. The stratified sampler needs {min(gain):.1f}–{max(gain):.1f}× fewer samples "
        "than the random one for the same error.",
        "",
    ]
    with open(os.path.join(out, "accuracy_pairwise.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--max-samples", type=int, default=3_000_000)
    ap.add_argument("--bias-samples", type=int, default=2_000_000)
    ap.add_argument("--out", default=os.path.join(HERE, "..", "docs"))
    args = ap.parse_args()
    stats = run_statistics(args.max_samples)
    bias = run_bias(args.bias_samples)
    write(stats, bias, args.out, sesp.num_threads())


if __name__ == "__main__":
    main()
